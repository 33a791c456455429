#include "record/recorder.h"

#include <cmath>
#include <map>
#include <optional>
#include <random>

#include "core/error.h"
#include "core/random.h"
#include "device/link.h"
#include "sim/arm.h"
#include "sim/pair_log.h"
#include "writing/operator_forces.h"

namespace tempo::record {

using robot::Vec3;

int64_t DemoSeed(int64_t base_seed, const std::string& task, double commanded_time_s, int64_t trial) {
  uint64_t h = SplitMix64(static_cast<uint64_t>(base_seed));
  for (char ch : task) h = SplitMix64(h ^ static_cast<unsigned char>(ch));
  h = SplitMix64(h ^ static_cast<uint64_t>(std::llround(commanded_time_s * 1000.0)));
  h = SplitMix64(h ^ static_cast<uint64_t>(trial));
  return static_cast<int64_t>(h >> 11);  // 53 bits: exact in JSON and HDF5 doubles alike
}

std::vector<DemoSpec> ExpandGrid(const RecordConfig& c) {
  std::vector<DemoSpec> out;
  for (const GridEntry& g : c.grid)
    for (double t : g.completion_times_s)
      for (int k = 0; k < c.repetitions; ++k) out.push_back({g.task, t, k, DemoSeed(c.seed, g.task, t, k)});
  return out;
}

judge::PenTrace PenTraceOf(const data::Demonstration& d) {
  judge::PenTrace p;
  p.t_s = d.t_s;
  p.tip_m.reserve(d.t_s.size());
  p.normal_force_N.reserve(d.t_s.size());
  for (Eigen::Index i = 0; i < d.size(); ++i) {
    p.tip_m.push_back(d.pen_tip_m.row(i).transpose());
    p.normal_force_N.push_back(d.contact_force_N(i, 2));
  }
  return p;
}

Vec3 StartPose(const RecordConfig& c, const robot::RobotModel& truth, const writing::LetterTemplate& letter) {
  const writing::Point2 first = letter.strokes.front().front();
  const Vec3 hover = writing::PaperToBase(first, c.op.letter_center_m,
                                          c.sim.paper.height_m + 1e-3 * (c.op.lift_height_mm + 6.0));
  Vec3 q0;
  if (!truth.InverseKinematics(hover, q0) || !truth.WithinLimits(q0))
    throw ConfigError("record config", "/operator/letter_center_m",
                      "the start point above the letter is out of the robot's reach or joint limits");
  return q0;
}

data::Demonstration RecordDemonstration(const RecordConfig& c, const robot::RobotModel& truth,
                                        const writing::LetterTemplate& letter, const DemoSpec& spec,
                                        sim::ReplicaCommand* replica_command) {
  std::mt19937_64 rng(static_cast<uint64_t>(spec.seed));
  std::normal_distribution<double> normal(0.0, 1.0);
  // Start at rest with the stylus hovering above the first stroke, the pose varied as a person's would be.
  const double paper = c.sim.paper.height_m;
  Vec3 q0 = StartPose(c, truth, letter);
  for (int j = 0; j < 3; ++j) q0[j] += c.op.variability.start_pose_rad * normal(rng);
  const writing::WritingPlan plan =
      writing::PlanLetter(letter, spec.commanded_time_s, c.op, paper, truth.TipPosition(q0), rng);

  // The pair: two devices (the simulator's in process, or the config's link), the operator's hand on the
  // primary's stylus and any pushes on the replica's, each under tempo's control stack.
  const auto seed = static_cast<uint64_t>(spec.seed);
  const writing::OperatorForces forces = writing::OperatorForcesOf(plan, c.op, seed);
  const std::unique_ptr<device::LinkedDevice> primary_device =
      device::Open(c.device, {&truth, &c.sim, seed, q0, device::Arm::kPrimary, &forces});
  const std::unique_ptr<device::LinkedDevice> replica_device =
      device::Open(c.device, {&truth, &c.sim, seed + 1, q0, device::Arm::kReplica, &forces});
  control::ControlledArm primary(*primary_device, sim::ArmController(truth, truth, c.sim.arm, c.sim.rates));
  control::ControlledArm replica(*replica_device, sim::ArmController(truth, truth, c.sim.arm, c.sim.rates));
  const Vec3 q_measured = sim::Quantise(q0, truth.params().encoder_resolution_rad);
  primary.Reset(q_measured);
  replica.Reset(q_measured);
  const Vec3& Jp = primary.controller().nominal().inertia_kgm2;
  const Vec3& Jr = replica.controller().nominal().inertia_kgm2;
  const control::BilateralGains& gains = c.sim.gains;

  const int64_t ticks = c.sim.rates.SecondsToTicks(plan.duration_s());
  data::Demonstration d;
  d.task = spec.task;
  d.commanded_time_s = spec.commanded_time_s;
  d.trial = spec.trial;
  d.seed = spec.seed;
  d.Resize(ticks);
  sim::PairSample s;  // what both arms did each tick, in the recording layout (sim/pair_log.h)
  for (int64_t k = 0; k < ticks; ++k) {
    const double t0 = c.sim.rates.TickToSeconds(k);
    s.primary.response = primary.Sense();
    s.replica.response = replica.Sense();
    const control::JointResponse &p = s.primary.response, &r = s.replica.response;
    s.primary.tau_ref = control::PrimaryTorqueReference(Jp, gains, p, r);
    s.replica.tau_ref = control::ReplicaTorqueReference(
        Jr, gains, replica_command ? replica_command->Command(k, p, r) : p, r);
    s.primary.tau_motor = primary.Actuate(s.primary.tau_ref, &s.primary.saturated_joints);
    s.replica.tau_motor = replica.Actuate(s.replica.tau_ref, &s.replica.saturated_joints);
    primary_device->Advance(t0);
    replica_device->Advance(t0);
    replica_device->ReadPen(s.replica.tip_m, s.replica.contact_force_N);
    s.tick = k + 1;
    s.t_s = c.sim.rates.TickToSeconds(k + 1);
    sim::LogPairSample(s, k, d);
    // Contact lost (the paper pushes the pen no more) while the plan holds the pen down, past the first
    // 100 ms of a stroke (touch-down).
    if (plan.PenDownAt(t0) && plan.PenDownAt(t0 - 0.1) && !(s.replica.contact_force_N.z() > 0.0))
      ++d.contact_lost_ticks;
  }
  d.measured_time_s = MeasuredTime(d, c.judge);
  return d;
}

double MeasuredTime(const data::Demonstration& d, const judge::JudgeConfig& c) {
  const judge::PenTrace trace = PenTraceOf(d);
  const double t = judge::MeasureCompletionTime(trace, judge::SegmentStrokes(trace, c), c);
  return std::isfinite(t) ? t : -1.0;  // no stroke reached the paper
}

data::Recording RecordGrid(const RecordConfig& c,
                           const std::function<void(size_t, const data::Demonstration&)>& on_done) {
  const robot::RobotModel truth(sim::LoadRobotOf(c.sim));
  std::map<std::string, writing::LetterTemplate> letters;
  data::Recording rec;
  rec.rate_hz = c.sim.rates.control_hz;
  rec.source = "simulation";
  const std::vector<DemoSpec> specs = ExpandGrid(c);
  rec.demos.reserve(specs.size());
  for (size_t i = 0; i < specs.size(); ++i) {
    const DemoSpec& s = specs[i];
    if (!letters.count(s.task)) letters[s.task] = writing::LoadLetter(c.letters_dir, s.task);
    rec.demos.push_back(RecordDemonstration(c, truth, letters[s.task], s));
    if (on_done) on_done(i, rec.demos.back());
  }
  return rec;
}

nlohmann::json ConditionSummary(const data::Recording& rec, const judge::Judge& judge) {
  std::map<std::pair<std::string, double>, std::vector<const data::Demonstration*>> by;
  for (const auto& d : rec.demos) by[{d.task, d.commanded_time_s}].push_back(&d);
  nlohmann::json conditions = nlohmann::json::array();
  for (const auto& [key, demos] : by) {
    // A demonstration without a completion time (-1: the pen never wrote) is counted apart, not averaged.
    double sum = 0, worst = 0;
    int64_t sat = 0, lost = 0, judged_ok = 0, timed = 0;
    nlohmann::json failed = nlohmann::json::object();  // the judge's reasons, counted
    for (const auto* d : demos) {
      const judge::Verdict v = judge.Evaluate(PenTraceOf(*d), d->task, d->commanded_time_s);
      judged_ok += v.success;
      if (!v.success) failed[judge::ReasonName(v.reason)] = failed.value(judge::ReasonName(v.reason), 0) + 1;
      sat += d->saturation_ticks;
      lost += d->contact_lost_ticks;
      if (d->measured_time_s < 0.0) continue;
      ++timed;
      sum += d->measured_time_s;
      worst = std::max(worst, std::abs((d->measured_time_s - d->commanded_time_s) / d->commanded_time_s));
    }
    conditions.push_back({{"task", key.first},
                          {"commanded_time_s", key.second},
                          {"demos", demos.size()},
                          {"untimed_demos", static_cast<int64_t>(demos.size()) - timed},
                          {"measured_time_mean_s",
                           timed > 0 ? nlohmann::json(sum / static_cast<double>(timed)) : nlohmann::json()},
                          {"worst_relative_error", timed > 0 ? nlohmann::json(worst) : nlohmann::json()},
                          {"saturation_ticks", sat},
                          {"contact_lost_ticks", lost},
                          {"judged_ok", judged_ok},
                          {"judged_failed", failed}});
  }
  return conditions;
}

}  // namespace tempo::record
