// The judge passes the default demonstrations and fails deliberately broken traces, naming the reason.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <tuple>

#include "core/version.h"
#include "judge/judge.h"
#include "record/recorder.h"
#include "writing/plan.h"

namespace tempo::judge {
namespace {

class JudgeOnDemonstrations : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // The minimum-jerk operator's demonstrations (record-paper.json), the ones people labelled.
    config_ = new record::RecordConfig(record::LoadRecordConfig(DataDir() + "/configs/record-paper.json"));
    recording_ = new data::Recording(record::RecordGrid(*config_, nullptr));
    judge_ = new Judge(config_->judge);
  }
  static void TearDownTestSuite() {
    delete judge_;
    delete recording_;
    delete config_;
  }
  static const data::Demonstration& Demo(const std::string& task, double time, int trial = 0) {
    for (const auto& d : recording_->demos)
      if (d.task == task && d.commanded_time_s == time && d.trial == trial) return d;
    throw std::runtime_error("no such demonstration");
  }
  static Verdict Check(const PenTrace& trace, const std::string& task, double time) {
    return judge_->Evaluate(trace, task, time);
  }
  static record::RecordConfig* config_;
  static data::Recording* recording_;
  static Judge* judge_;
};
record::RecordConfig* JudgeOnDemonstrations::config_ = nullptr;
data::Recording* JudgeOnDemonstrations::recording_ = nullptr;
Judge* JudgeOnDemonstrations::judge_ = nullptr;

// The calibrated judge, like the people it was fitted to (docs/judge.md), sees the minimum-jerk operator's
// demonstrations at slow commands stop inside strokes (stick-slip): people failed 11 of the 54 labelled
// demonstrations, all for stopping. Every demonstration is recognisable and in order; every one at the
// trained commands up to 7 s passes; those that fail, fail as stalls, at 5 s and slower.
TEST_F(JudgeOnDemonstrations, PassesTheFastDemonstrationsAndFailsTheOthersOnlyForStalls) {
  ASSERT_EQ(recording_->demos.size(), 90u);
  int passed = 0;
  for (const auto& d : recording_->demos) {
    const Verdict v = Check(record::PenTraceOf(d), d.task, d.commanded_time_s);
    passed += v.success;
    EXPECT_TRUE(v.recognisable && v.in_order)
        << d.task << " " << d.commanded_time_s << " s trial " << d.trial;
    if (d.commanded_time_s <= 4.0 || (d.task != "C" && d.commanded_time_s <= 7.0)) {
      EXPECT_TRUE(v.success) << d.task << " " << d.commanded_time_s << " s trial " << d.trial << ": "
                             << v.detail;
    }
    if (!v.success) {
      EXPECT_EQ(v.reason, judge::Reason::kStall)
          << d.task << " " << d.commanded_time_s << " s trial " << d.trial;
      EXPECT_GE(d.commanded_time_s, 5.0);
    }
  }
  RecordProperty("passed", passed);
  std::cout << passed << " of 90 minimum-jerk demonstrations pass\n";
}

// The default demonstrations (data/configs/record.json: the steady operator, who pushes through the stick
// phases, docs/results/study-steady.md) all pass, at every command.
TEST(JudgeOnTheDefaultDemonstrations, PassesEveryOne) {
  const record::RecordConfig config = record::LoadRecordConfig(DataDir() + "/configs/record.json");
  const data::Recording recording = record::RecordGrid(config, nullptr);
  ASSERT_EQ(recording.demos.size(), 90u);
  const Judge judge(config.judge);
  for (const auto& d : recording.demos) {
    const Verdict v = judge.Evaluate(record::PenTraceOf(d), d.task, d.commanded_time_s);
    EXPECT_TRUE(v.success) << d.task << " " << d.commanded_time_s << " s trial " << d.trial << ": "
                           << ReasonName(v.reason) << ", " << v.detail;
  }
}

TEST_F(JudgeOnDemonstrations, MeasuresTheCompletionTimeWithinFifteenPercentOfTheCommand) {
  for (const auto& d : recording_->demos)
    EXPECT_NEAR(d.measured_time_s, d.commanded_time_s, 0.15 * d.commanded_time_s)
        << d.task << " " << d.commanded_time_s;
}

TEST_F(JudgeOnDemonstrations, FailsATraceWithItsStrokesSwapped) {
  for (const auto& [task, time] : {std::pair<std::string, double>{"A", 3.0}, {"B", 4.0}}) {
    const PenTrace t = record::PenTraceOf(Demo(task, time));
    const auto strokes = SegmentStrokes(t, config_->judge);
    ASSERT_EQ(strokes.size(), 2u);
    // Rebuild the trace with stroke 2 written first, then stroke 1.
    PenTrace swapped;
    double clock = 0.0;
    for (const Stroke* s : {&strokes[1], &strokes[0]}) {
      for (int gap = 0; gap < 200; ++gap) {  // 0.2 s pen-up between them
        swapped.t_s.push_back(clock += 1e-3);
        swapped.tip_m.push_back(t.tip_m[s->begin] + Eigen::Vector3d(0, 0, 0.004));
        swapped.normal_force_N.push_back(0.0);
      }
      for (size_t k = s->begin; k < s->end; ++k) {
        swapped.t_s.push_back(clock += 1e-3);
        swapped.tip_m.push_back(t.tip_m[k]);
        swapped.normal_force_N.push_back(t.normal_force_N[k]);
      }
    }
    const Verdict v = Check(swapped, task, time);
    EXPECT_FALSE(v.success);
    EXPECT_EQ(v.reason, judge::Reason::kWrongOrder) << task << ": " << v.detail;
  }
}

TEST_F(JudgeOnDemonstrations, FailsATraceWithAStrokeWrittenBackwardsAsTheWrongOrder) {
  for (const auto& [task, time, which] :
       {std::tuple<std::string, double, size_t>{"A", 6.0, 1}, {"B", 7.0, 0}, {"C", 5.0, 0}}) {
    PenTrace t = record::PenTraceOf(Demo(task, time));
    const auto strokes = SegmentStrokes(t, config_->judge);
    ASSERT_GT(strokes.size(), which);
    // The stroke's path reversed in place: the same ink, drawn from its end to its start.
    std::reverse(t.tip_m.begin() + static_cast<std::ptrdiff_t>(strokes[which].begin),
                 t.tip_m.begin() + static_cast<std::ptrdiff_t>(strokes[which].end));
    const Verdict v = Check(t, task, time);
    EXPECT_FALSE(v.success) << task;
    EXPECT_FALSE(v.in_order) << task;
    EXPECT_TRUE(v.recognisable) << task << ": the letter still looks the same (" << v.shape_distance << ")";
    EXPECT_EQ(v.reason, judge::Reason::kWrongOrder) << task << ": " << v.detail;
  }
}

// The closest-point distance does not care in which direction the ink was laid down (the order
// check does), and it grows with a smooth wobble of the letter.
TEST_F(JudgeOnDemonstrations, MeasuresTheShapeWhateverTheDirectionOfAStrokeAndGrowsWithAWobble) {
  const PenTrace t = record::PenTraceOf(Demo("A", 6.0));
  const auto strokes = SegmentStrokes(t, config_->judge);
  ASSERT_EQ(strokes.size(), 2u);
  PenTrace swapped = t;  // the crossbar drawn backwards: the same ink
  std::reverse(swapped.tip_m.begin() + static_cast<std::ptrdiff_t>(strokes[1].begin),
               swapped.tip_m.begin() + static_cast<std::ptrdiff_t>(strokes[1].end));
  const Verdict v = Check(t, "A", 6.0), w = Check(swapped, "A", 6.0);
  EXPECT_NEAR(w.shape_distance, v.shape_distance, 0.01);
  double last = v.shape_distance;
  for (double amplitude_mm : {1.0, 3.0, 6.0}) {
    PenTrace wobbly = t;
    for (size_t k = 0; k < wobbly.tip_m.size(); ++k)
      wobbly.tip_m[k].x() += amplitude_mm * 1e-3 * std::sin(2.0 * M_PI * static_cast<double>(k) / 1500.0);
    const double d = Check(wobbly, "A", 6.0).shape_distance;
    EXPECT_GT(d, last) << amplitude_mm << " mm";
    last = d;
  }
}

TEST_F(JudgeOnDemonstrations, FailsTheTraceOfAnotherLetterAsTheWrongLetter) {
  for (const auto& [written, commanded] :
       {std::pair<std::string, std::string>{"B", "A"}, {"C", "B"}, {"A", "C"}}) {
    const Verdict v = Check(record::PenTraceOf(Demo(written, written == "A"   ? 6.0
                                                             : written == "B" ? 7.0
                                                                              : 5.0)),
                            commanded, 6.0);
    EXPECT_FALSE(v.success);
    EXPECT_EQ(v.reason, judge::Reason::kWrongLetter)
        << written << " judged as " << commanded << ": " << v.detail;
    EXPECT_EQ(v.nearest_letter, written);
  }
}

TEST_F(JudgeOnDemonstrations, FailsATraceFrozenForASecondInMidStrokeAsAStall) {
  for (const auto& [task, time] : {std::pair<std::string, double>{"A", 6.0}, {"B", 7.0}, {"C", 2.0}}) {
    const PenTrace t = record::PenTraceOf(Demo(task, time));
    const auto strokes = SegmentStrokes(t, config_->judge);
    const size_t mid = (strokes[0].begin + strokes[0].end) / 2;
    PenTrace frozen;
    for (size_t k = 0; k < t.t_s.size(); ++k) {
      const int copies = k == mid ? 1001 : 1;  // the pen holds still on the paper for 1 s
      for (int c = 0; c < copies; ++c) {
        frozen.t_s.push_back(frozen.t_s.empty() ? t.t_s[0] : frozen.t_s.back() + 1e-3);
        frozen.tip_m.push_back(t.tip_m[k]);
        frozen.normal_force_N.push_back(t.normal_force_N[k]);
      }
    }
    EXPECT_TRUE(Check(t, task, time).success) << task << " " << time << ": " << Check(t, task, time).detail;
    const Verdict v = Check(frozen, task, time);
    EXPECT_EQ(v.reason, judge::Reason::kStall) << task << " " << time << ": " << v.detail;
  }
}

// The stall window is 20 ms of time, not 20 samples: the same trace logged at 100 Hz (every tenth sample)
// measures the same longest slow stretch, within a sample at either end, and a freeze of 0.5 s at T = 5 s
// (0.4 s allowed) is a stall at either rate.
TEST_F(JudgeOnDemonstrations, MeasuresAStallTheSameAtALowerLogRate) {
  const PenTrace t = record::PenTraceOf(Demo("C", 5.0));
  const auto strokes = SegmentStrokes(t, config_->judge);
  const size_t mid = (strokes[0].begin + strokes[0].end) / 2;
  PenTrace frozen, slow;
  for (size_t k = 0; k < t.t_s.size(); ++k) {
    const int copies = k == mid ? 501 : 1;
    for (int c = 0; c < copies; ++c) {
      frozen.t_s.push_back(frozen.t_s.empty() ? t.t_s[0] : frozen.t_s.back() + 1e-3);
      frozen.tip_m.push_back(t.tip_m[k]);
      frozen.normal_force_N.push_back(t.normal_force_N[k]);
    }
  }
  for (size_t k = 0; k < frozen.t_s.size(); k += 10) {
    slow.t_s.push_back(frozen.t_s[k]);
    slow.tip_m.push_back(frozen.tip_m[k]);
    slow.normal_force_N.push_back(frozen.normal_force_N[k]);
  }
  const Verdict at_1k = Check(frozen, "C", 5.0), at_100 = Check(slow, "C", 5.0);
  EXPECT_EQ(at_1k.reason, judge::Reason::kStall) << at_1k.detail;
  EXPECT_EQ(at_100.reason, judge::Reason::kStall) << at_100.detail;
  EXPECT_NEAR(at_100.longest_slow_s, at_1k.longest_slow_s, 0.021);  // a 100 Hz sample at either end
}

TEST_F(JudgeOnDemonstrations, FailsATraceWhoseLastStrokeIsCutOffAsUnfinished) {
  for (const auto& [task, time] : {std::pair<std::string, double>{"A", 3.0}, {"B", 7.0}, {"C", 2.0}}) {
    PenTrace t = record::PenTraceOf(Demo(task, time));
    const auto strokes = SegmentStrokes(t, config_->judge);
    const Stroke& last = strokes.back();
    // The pen leaves the paper a third of the way through the last stroke and the trace ends there.
    const size_t cut = last.begin + (last.end - last.begin) / 3;
    t.t_s.resize(cut);
    t.tip_m.resize(cut);
    t.normal_force_N.resize(cut);
    const Verdict v = Check(t, task, time);
    EXPECT_FALSE(v.success) << task;
    // A letter of several strokes is unfinished; a C cut short is a fragment, as people see it.
    EXPECT_EQ(v.reason, task == "C" ? judge::Reason::kNotRecognisable : judge::Reason::kUnfinished)
        << task << ": " << v.detail;
  }
  // A letter with its last stroke missing entirely.
  PenTrace t = record::PenTraceOf(Demo("A", 6.0));
  const auto strokes = SegmentStrokes(t, config_->judge);
  for (size_t k = strokes.back().begin; k < t.t_s.size(); ++k) t.normal_force_N[k] = 0.0;
  EXPECT_EQ(Check(t, "A", 6.0).reason, judge::Reason::kUnfinished);
}

TEST_F(JudgeOnDemonstrations, FailsATraceScaledIntoAScribbleAsNotRecognisable) {
  for (const auto& [task, time] : {std::pair<std::string, double>{"A", 9.0}, {"B", 4.0}, {"C", 5.0}}) {
    PenTrace t = record::PenTraceOf(Demo(task, time));
    const Eigen::Vector3d c = t.tip_m[t.tip_m.size() / 2];
    for (auto& p : t.tip_m) p.head<2>() = c.head<2>() + 0.2 * (p - c).head<2>();  // a 6 mm scrawl
    const Verdict v = Check(t, task, time);
    EXPECT_EQ(v.reason, judge::Reason::kNotRecognisable) << task << ": " << v.detail;
  }
  // Full size but with the shape destroyed: each pen-down sample thrown a few millimetres about.
  PenTrace t = record::PenTraceOf(Demo("C", 5.0));
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 0.004);
  for (auto& p : t.tip_m) p += Eigen::Vector3d(n(rng), n(rng), 0.0);
  EXPECT_EQ(Check(t, "C", 5.0).reason, judge::Reason::kNotRecognisable);
}

TEST_F(JudgeOnDemonstrations, FailsATraceThatNeverTouchesThePaper) {
  PenTrace t = record::PenTraceOf(Demo("B", 4.0));
  std::fill(t.normal_force_N.begin(), t.normal_force_N.end(), 0.0);
  EXPECT_EQ(Check(t, "B", 4.0).reason, judge::Reason::kUnfinished);
}

// The steady time law: from 0 to 1, never backwards, smooth; a long segment is one steady speed between a
// start and a stop of start_stop_s, a short one (up to twice that) a single symmetric bell.
TEST(SteadyProgress, StartsAndStopsInItsTimeAndKeepsASteadySpeedBetween) {
  const double start_stop = 0.25, dt = 1e-4;
  for (const double duration : {0.3, 0.5, 2.0, 6.0}) {
    EXPECT_EQ(writing::SteadyProgress(0.0, duration, start_stop), 0.0);
    EXPECT_EQ(writing::SteadyProgress(duration, duration, start_stop), 1.0);
    double last = 0.0, fastest = 0.0;
    for (double t = dt; t < duration; t += dt) {
      const double s = writing::SteadyProgress(t, duration, start_stop);
      EXPECT_GE(s, last - 1e-12) << duration << " s at " << t;
      fastest = std::max(fastest, (s - last) / dt);
      last = s;
    }
    const double ramp = std::min(start_stop, 0.5 * duration);
    EXPECT_NEAR(fastest, 1.0 / (duration - ramp), 1e-3 / (duration - ramp)) << duration;
    EXPECT_NEAR(writing::SteadyProgress(0.5 * duration, duration, start_stop), 0.5, 1e-12) << duration;
  }
  // A 6 s segment: at the steady speed from 0.25 s to 5.75 s, slower only in the start and the stop.
  const double v = 1.0 / (6.0 - start_stop);
  const auto done = [&](double t) { return writing::SteadyProgress(t, 6.0, start_stop); };
  const auto speed = [&](double t) { return (done(t + dt) - done(t - dt)) / (2.0 * dt); };
  for (const double t : {0.25, 1.0, 3.0, 5.75}) EXPECT_NEAR(speed(t), v, 1e-6) << t;
  EXPECT_LT(speed(0.02), 0.1 * v);
  EXPECT_LT(writing::SteadyProgress(0.1, 6.0, start_stop), 0.1 * v);
  // The speed's rise is smooth: continuous at the ramp's end (no kink in the path done).
  const double before = writing::SteadyProgress(start_stop - dt, 6.0, start_stop);
  const double at = writing::SteadyProgress(start_stop, 6.0, start_stop);
  const double after = writing::SteadyProgress(start_stop + dt, 6.0, start_stop);
  EXPECT_NEAR(after - at, at - before, 1e-9);
}

// A letter under either law goes through the same points at the same segment times; the steady law writes a
// slow letter's strokes at a steady pace where minimum jerk is still slow a second into a stroke.
TEST(WritingPlan, TheSteadyLawKeepsASlowStrokeMovingAndEndsWhereMinimumJerkDoes) {
  const record::RecordConfig c = record::LoadRecordConfig(DataDir() + "/configs/record.json");
  const auto letter = writing::LoadLetter(c.letters_dir, "C");
  writing::OperatorConfig steady_op = c.op, jerk_op = c.op;
  steady_op.time_law = writing::TimeLaw::kSteady;
  jerk_op.time_law = writing::TimeLaw::kMinimumJerk;
  const writing::Vec3 start(0.2, 0.0, 0.05);
  std::mt19937_64 rng_a(7), rng_b(7);
  const writing::WritingPlan jerk = writing::PlanLetter(letter, 8.0, jerk_op, 0.0, start, rng_a);
  const writing::WritingPlan steady = writing::PlanLetter(letter, 8.0, steady_op, 0.0, start, rng_b);
  ASSERT_EQ(jerk.segments().size(), steady.segments().size());
  // Just inside each segment's two ends both laws are within a micrometre of its first and last points.
  for (const auto& s : jerk.segments()) {
    for (const double t : {s.t0_s + 1e-6, s.t1_s - 1e-6}) {
      EXPECT_LT((jerk.Target(t) - steady.Target(t)).norm(), 1e-6) << t;
    }
    EXPECT_LT((steady.Target(s.t1_s - 1e-6) - s.path.back()).norm(), 1e-6);
    EXPECT_LT((steady.Target(s.t0_s + 1e-6) - s.path.front()).norm(), 1e-6);
  }
  const writing::PlanSegment* stroke = nullptr;
  for (const auto& s : steady.segments())
    if (s.pen_down) stroke = &s;
  ASSERT_NE(stroke, nullptr);
  const double mean_speed = stroke->arc_m.back() / (stroke->t1_s - stroke->t0_s);
  const auto speed = [&](const writing::WritingPlan& p, double t) {
    return (p.Target(t + 1e-3) - p.Target(t - 1e-3)).norm() / 2e-3;
  };
  const double t = stroke->t0_s + 0.3;
  EXPECT_GT(speed(steady, t), 0.9 * mean_speed);
  EXPECT_LT(speed(jerk, t), 0.3 * mean_speed);
}

TEST(Recorder, SameSeedAndConfigGiveTheSameDemonstration) {
  record::RecordConfig c = record::LoadRecordConfig(DataDir() + "/configs/record.json");
  const robot::RobotModel truth(sim::LoadRobotOf(c.sim));
  const auto letter = writing::LoadLetter(c.letters_dir, "B");
  const auto spec = record::ExpandGrid(c)[35];
  const data::Demonstration a = record::RecordDemonstration(c, truth, letter, spec);
  const data::Demonstration b = record::RecordDemonstration(c, truth, letter, spec);
  EXPECT_EQ(a.replica.q_rad, b.replica.q_rad);
  EXPECT_EQ(a.primary.tau_res_Nm, b.primary.tau_res_Nm);
  EXPECT_EQ(a.measured_time_s, b.measured_time_s);
  record::DemoSpec other = spec;
  other.seed += 1;
  const data::Demonstration d = record::RecordDemonstration(c, truth, letter, other);
  EXPECT_NE(
      a.replica.q_rad.rows() == d.replica.q_rad.rows() ? (a.replica.q_rad - d.replica.q_rad).norm() : 1.0,
      0.0);
}

// Disturbed demonstrations (DART): the same plan and draws as undisturbed until the first push (none before
// the first stroke's onset), then pushes that move the pen by millimetres, not centimetres; the letter is
// still the operator's.
TEST(Recorder, DisturbedDemonstrationsPushTheReplicaAfterOnsetOnly) {
  record::RecordConfig c = record::LoadRecordConfig(DataDir() + "/configs/record.json");
  const robot::RobotModel truth(sim::LoadRobotOf(c.sim));
  const auto letter = writing::LoadLetter(c.letters_dir, "A");
  const auto spec = record::ExpandGrid(c)[0];  // A at 3 s
  const data::Demonstration calm = record::RecordDemonstration(c, truth, letter, spec);
  c.op.disturbance.force_N = 0.5;
  const data::Demonstration pushed = record::RecordDemonstration(c, truth, letter, spec);
  ASSERT_EQ(calm.size(), pushed.size());
  const Eigen::Index onset = static_cast<Eigen::Index>(c.op.idle_before_s * 1000.0);
  EXPECT_EQ(calm.pen_tip_m.topRows(onset), pushed.pen_tip_m.topRows(onset));
  double largest_mm = 0.0;
  for (Eigen::Index i = 0; i < calm.size(); ++i)
    largest_mm = std::max(largest_mm, 1e3 * (calm.pen_tip_m.row(i) - pushed.pen_tip_m.row(i)).norm());
  EXPECT_GT(largest_mm, 0.5);
  EXPECT_LT(largest_mm, 10.0);
  const Judge judge(c.judge);
  EXPECT_TRUE(judge.Evaluate(record::PenTraceOf(pushed), "A", 3.0).recognisable);
}

}  // namespace
}  // namespace tempo::judge
