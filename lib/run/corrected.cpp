#include "run/corrected.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "judge/judge.h"
#include "record/recorder.h"
#include "run/sources.h"
#include "sim/sim_config.h"

namespace tempo::run {

namespace {

// The replica's command: the primary's response until the model starts, then the share of the model's
// command held over each model period, until a prediction fails the loop's checks.
class SharedCommand : public sim::ReplicaCommand {
 public:
  SharedCommand(CommandSource& model, int64_t start_tick, double step_ticks, double share,
                const robot::RobotModel& truth, double paper_height_m, const SafetyConfig& safety,
                double period_s)
      : model_(model),
        start_tick_(start_tick),
        next_step_(start_tick),
        step_ticks_(step_ticks),
        share_(share),
        truth_(truth),
        floor_m_(paper_height_m - safety.below_paper_m),
        period_s_(period_s) {}

  control::JointResponse Command(int64_t tick, const control::JointResponse& p,
                                 const control::JointResponse& r) override {
    if (!handed_back_ && tick == next_step_) {
      next_step_ = start_tick_ + std::llround(static_cast<double>(++steps_) * step_ticks_);
      double response[data::kResponseFeatures], prediction[data::kResponseFeatures];
      ResponseValues(r, response);
      const double t_s = static_cast<double>(tick) * period_s_;
      model_.Step(response, t_s, prediction);
      if (const char* refused = CheckCommand(model_, prediction, truth_, floor_m_, model_command_)) {
        handed_back_ = true;
        hand_back_s_ = t_s;
        reason_ = refused;
      } else {
        started_ = true;
      }
    }
    if (handed_back_ || !started_) return p;
    control::JointResponse c;
    c.q = share_ * model_command_.q + (1.0 - share_) * p.q;
    c.dq = share_ * model_command_.dq + (1.0 - share_) * p.dq;
    c.tau = share_ * model_command_.tau + (1.0 - share_) * p.tau;
    return c;
  }

  bool handed_back() const { return handed_back_; }
  double hand_back_s() const { return hand_back_s_; }
  const std::string& reason() const { return reason_; }

 private:
  CommandSource& model_;
  int64_t start_tick_, next_step_;
  double step_ticks_, share_;
  const robot::RobotModel& truth_;
  double floor_m_, period_s_;
  int64_t steps_ = 0;
  bool started_ = false, handed_back_ = false;
  double hand_back_s_ = -1.0;
  std::string reason_;
  control::JointResponse model_command_;
};

}  // namespace

int CorrectionCount(const RunConfig& c) { return static_cast<int>(record::ExpandGrid(c.record).size()); }

CorrectionResult RecordCorrected(const model::ModelArtifact& m, const std::string& model_file,
                                 const RunConfig& c, const CorrectionOptions& o,
                                 const std::function<void(int, int)>& on_done) {
  record::RecordConfig rc = c.record;
  if (o.seed >= 0) rc.seed = o.seed;
  CheckModelFitsLoop(m, model_file, c);
  const std::vector<record::DemoSpec> specs = record::ExpandGrid(rc);
  for (const record::DemoSpec& s : specs) CheckModelTask(m, model_file, s.task);

  const robot::RobotModel truth(sim::LoadRobotOf(rc.sim));
  // The letters and the judge are the run config's record config's (rc differs from it in the seed only).
  const std::shared_ptr<const LoopFiles> files = c.files ? c.files : ReadLoopFiles(rc);
  CorrectionResult r;
  r.recording.rate_hz = rc.sim.rates.control_hz;
  r.recording.source = "corrected";
  const double period_s = rc.sim.rates.control_period_s();
  const int64_t start_tick =
      std::max<int64_t>(0, rc.sim.rates.SecondsToTicks(rc.op.idle_before_s - o.lead_s));
  for (const record::DemoSpec& s : specs) {
    const int task_index =
        static_cast<int>(std::find(m.tasks.begin(), m.tasks.end(), s.task) - m.tasks.begin());
    const double model_T = model::ModelCommand(m, s.task, s.commanded_time_s);  // as in autonomy
    ModelSource source(m, model_T, task_index, c.safety.output_margin, c.chunk_ensemble_m);
    SharedCommand command(source, start_tick, ModelStepTicks(m, model_file, rc.sim.rates.control_hz, model_T),
                          o.model_share, truth, rc.sim.paper.height_m, c.safety, period_s);
    data::Demonstration d = record::RecordDemonstration(rc, truth, files->letters.at(s.task), s, &command);
    const judge::Verdict v = files->judge.Evaluate(record::PenTraceOf(d), s.task, s.commanded_time_s);
    ++r.recorded;
    r.passed += v.success ? 1 : 0;
    if (command.handed_back())
      r.holds.push_back({{"task", s.task},
                         {"time_s", s.commanded_time_s},
                         {"trial", s.trial},
                         {"at_s", command.hand_back_s()},
                         {"reason", command.reason()}});
    r.recording.demos.push_back(std::move(d));
    if (on_done) on_done(r.recorded, static_cast<int>(specs.size()));
  }
  return r;
}

}  // namespace tempo::run
