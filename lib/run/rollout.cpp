#include "run/rollout.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>
#include <tuple>

#include "core/error.h"
#include "core/random.h"
#include "core/stop_signal.h"
#include "core/version.h"
#include "data/dataset.h"
#include "model/engine.h"
#include "record/recorder.h"
#include "run/sources.h"
#include "sim/arm.h"
#include "sim/sim_config.h"

namespace tempo::run {

using Vec3 = Eigen::Vector3d;

void DescribeSafetyConfig(Fields& f, SafetyConfig& c) {
  f.Number("output_margin", c.output_margin, Range::Closed(0.0, 100.0));
  f.Number("below_paper_m", c.below_paper_m, Range::Closed(0.0, 0.2));
  f.Number("saturation_hold_s", c.saturation_hold_s, Range{0.0, 60.0, true});
  f.Number("deadline_overrun_periods", c.deadline_overrun_periods, Range{0.0, 1000.0, true});
  f.Number("velocity_limit_radps", c.velocity_limit_radps, Range{0.0, 1000.0, true});
}

void DescribeRunConfig(Fields& f, RunConfig& c) {
  f.Number("duration_margin_s", c.duration_margin_s, Range::Closed(0.0, 60.0));
  f.Number("chunk_ensemble_m", c.chunk_ensemble_m, Range::Closed(-10.0, 10.0));
  f.Object("safety", [&](Fields& s) { DescribeSafetyConfig(s, c.safety); });
}

RunConfig ReadRunConfig(JsonReader r) {
  RunConfig c;
  const std::string source = r.FileOrInline(
      "record", "record config",
      [&](const std::string& f) { c.record = record::LoadRecordConfig(ResolveDataPath(f)); },
      [&](JsonReader inline_config) { c.record = record::ReadRecordConfig(inline_config); });
  if (source.empty()) {
    c.record = record::LoadRecordConfig(ResolveDataPath(c.record_source));
  } else {
    c.record_source = source;
  }
  FieldReader fields(r);
  DescribeRunConfig(fields, c);
  if (r.Has("replica_gains")) {  // a key left out keeps the simulator's
    control::BilateralGains gains = c.record.sim.gains;
    JsonReader g = r.Object("replica_gains", Need::kRequired);
    g.Read("kp", gains.kp, Need::kOptional, Range::Closed(0.0, 1e4));
    g.Read("kd", gains.kd, Need::kOptional, Range::Closed(0.0, 1e3));
    g.Read("kf", gains.kf, Need::kOptional, Range::Closed(0.0, 10.0));
    g.Finish();
    c.replica_gains = gains;
  }
  c.device = device::ReadLink(r, "device");
  r.Finish();
  try {
    c.files = ReadLoopFiles(c.record);
  } catch (const InputError&) {  // a rollout reads them again and says why
  }
  return c;
}

std::shared_ptr<const LoopFiles> ReadLoopFiles(const record::RecordConfig& c) {
  std::map<std::string, writing::LetterTemplate> letters;
  for (const char* task : {"A", "B", "C"}) letters[task] = writing::LoadLetter(c.letters_dir, task);
  judge::Judge judge(c.judge, {letters["A"], letters["B"], letters["C"]});
  return std::make_shared<const LoopFiles>(LoopFiles{std::move(letters), std::move(judge)});
}

void ReplaceRecordConfig(RunConfig& c, record::RecordConfig record, const std::string& source) {
  c.record = std::move(record);
  c.record_source = source;
  c.files = ReadLoopFiles(c.record);
}

const control::BilateralGains& ReplicaGains(const RunConfig& c) {
  return c.replica_gains ? *c.replica_gains : c.record.sim.gains;
}

RunConfig LoadRunConfig(const std::string& file) {
  const nlohmann::json j = JsonReader::ParseFile(file);
  return ReadRunConfig(JsonReader(j, file));
}

std::vector<std::string> NamedFiles(const RunConfig& c, const std::vector<std::string>& tasks) {
  std::vector<std::string> files{c.record.sim.robot_file};
  for (const std::string& task : tasks) files.push_back(c.record.letters_dir + "/" + task + ".json");
  return files;
}

nlohmann::json RunConfigToJson(const RunConfig& c) {
  nlohmann::json j{{"record", c.record_source == "inline" ? record::RecordConfigToJson(c.record)
                                                          : nlohmann::json(c.record_source)}};
  FieldWriter fields(j);
  RunConfig copy = c;
  DescribeRunConfig(fields, copy);
  if (const auto& g = c.replica_gains) j["replica_gains"] = {{"kp", g->kp}, {"kd", g->kd}, {"kf", g->kf}};
  if (c.device) j["device"] = device::LinkToJson(*c.device);
  return j;
}

namespace {

// The trial's robot: `fitted` the robot file's (the controller's nominal model is fitted to it, off by the
// configured mismatch: docs/design.md, "Control"), `truth` the plant with the trial's friction, so that the
// RFOB does not subtract a friction it could not know.
struct TrialRobot {
  robot::RobotModel fitted, truth;
};
TrialRobot TrialRobotOf(const sim::SimConfig& sim, const Perturbation& p) {
  const robot::RobotModel fitted(sim::LoadRobotOf(sim));
  robot::RobotParameters params = fitted.params();
  params.friction.coulomb_Nm *= p.friction_scale;
  params.friction.viscous_Nms_per_rad *= p.friction_scale;
  return {fitted, robot::RobotModel(params)};
}

// Row k of the rollout's log: the replica as measured, the model's command in the primary's place (no
// primary: no bilateral torque reference, schemas/recording.md), the pen.
void LogTick(data::Demonstration& d, int64_t k, double t_end_s, const control::JointResponse& replica,
             const Vec3& tau_ref, const control::JointResponse& command, const Vec3& tip_m,
             const Vec3& contact_force_N, bool saturated) {
  d.t_s[static_cast<size_t>(k)] = t_end_s;
  d.replica.q_rad.row(k) = replica.q.transpose();
  d.replica.dq_radps.row(k) = replica.dq.transpose();
  d.replica.tau_res_Nm.row(k) = replica.tau.transpose();
  d.replica.tau_ref_Nm.row(k) = tau_ref.transpose();
  d.primary.q_rad.row(k) = command.q.transpose();
  d.primary.dq_radps.row(k) = command.dq.transpose();
  d.primary.tau_res_Nm.row(k) = command.tau.transpose();
  d.primary.tau_ref_Nm.row(k).setZero();
  d.pen_tip_m.row(k) = tip_m.transpose();
  d.contact_force_N.row(k) = contact_force_N.transpose();
  d.saturation_ticks += saturated;
}

// The loop's lateness per tick (from the tick's deadline to the end of its work), summarised.
void SummariseLatencies(std::vector<double>& latencies_us, RealtimeStats& stats) {
  if (latencies_us.empty()) return;
  stats.enabled = true;
  std::sort(latencies_us.begin(), latencies_us.end());
  stats.max_latency_us = latencies_us.back();
  stats.p99_latency_us =
      latencies_us[static_cast<size_t>(0.99 * static_cast<double>(latencies_us.size() - 1))];
}

// One rollout, in its phases: the trial set up (the robot with the trial's perturbation, the start pose, the
// replica's device under tempo's control stack, the limits), each tick (sense, the model's step, safety,
// actuate, the period, the log), and the end (the device's counts, the latencies, the judge). `step_ticks`:
// control ticks a model step (a fraction at a scaled rate: step n at the tick nearest n times it).
class Loop {
 public:
  Loop(CommandSource& source, double step_ticks, const RunConfig& c, const std::string& task, double T,
       const RolloutOptions& o)
      : source_(source),
        step_ticks_(step_ticks),
        c_(c),
        o_(o),
        sim_(TrialSim(c, o.perturbation)),
        robots_(TrialRobotOf(sim_, o.perturbation)),
        files_(c.files ? c.files : ReadLoopFiles(c.record)),
        q0_(StartOf(c, *files_, robots_.truth, task, o.perturbation)),
        // The replica: its device (the simulator's Touch, or a linked one) under tempo's control stack, whose
        // nominal model is fitted to the unperturbed robot.
        device_(device::Open(c.device, {&robots_.truth, &sim_, o.perturbation.seed * 2 + 1, q0_,
                                        device::Arm::kReplica, nullptr})),
        replica_(*device_, sim::ArmController(robots_.fitted, robots_.truth, sim_.arm, sim_.rates)),
        gains_(ReplicaGains(c)),
        period_s_(sim_.rates.control_period_s()),
        floor_m_(sim_.paper.height_m - c.safety.below_paper_m),
        saturation_limit_(
            static_cast<int64_t>(std::ceil(c.safety.saturation_hold_s * sim_.rates.control_hz))) {
    replica_.Reset(sim::Quantise(q0_, robots_.truth.params().encoder_resolution_rad));
    const judge::JudgeConfig& judge = c.record.judge;
    r_.duration_s = judge.time_limit_factor * T + judge.time_limit_margin_s + c.duration_margin_s;
    ticks_ = sim_.rates.SecondsToTicks(r_.duration_s);
    data::Demonstration& d = r_.log;
    d.task = task;
    d.commanded_time_s = T;
    d.seed = static_cast<int64_t>(o.perturbation.seed);
    d.contact_lost_ticks = -1;  // no operator's plan to lose contact against
    d.Resize(ticks_);
    command_.q = q0_;
    if (o.realtime) latencies_us_.reserve(static_cast<size_t>(ticks_));
  }

  RolloutResult Run() {
    const auto wall0 = std::chrono::steady_clock::now();
    for (int64_t k = 0; k < ticks_; ++k) {
      const double t_s = sim_.rates.TickToSeconds(k);
      // A stop signal, or a device that stops answering, ends the rollout here: the replica held (a device
      // process holds by itself when its ticks stop), the rows before kept.
      if (StopRequested()) {
        EndEarly("interrupted", "stopped by a signal", k, t_s);
        break;
      }
      const auto deadline = wall0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                        std::chrono::duration<double>(t_s));
      if (o_.realtime) std::this_thread::sleep_until(deadline);
      try {
        const control::JointResponse now = Tick(k, t_s);
        if (o_.realtime) CheckDeadline(deadline, t_s, now.q);
      } catch (const device::DeviceLost& e) {
        EndEarly("device lost", e.what(), k, t_s);
        break;
      }
    }
    r_.device = device_->stats();
    if (o_.realtime) SummariseLatencies(latencies_us_, r_.realtime);
    const std::string& task = r_.log.task;
    r_.verdict = files_->judge.Evaluate(record::PenTraceOf(r_.log), task, r_.log.commanded_time_s);
    r_.log.measured_time_s =
        std::isfinite(r_.verdict.completion_time_s) ? r_.verdict.completion_time_s : -1.0;
    return std::move(r_);
  }

 private:
  static sim::SimConfig TrialSim(const RunConfig& c, const Perturbation& p) {
    sim::SimConfig sim = c.record.sim;
    if (p.encoder_noise_rad >= 0.0) sim.arm.encoder_noise_rad = p.encoder_noise_rad;
    return sim;
  }
  static Vec3 StartOf(const RunConfig& c, const LoopFiles& files, const robot::RobotModel& truth,
                      const std::string& task, const Perturbation& p) {
    const auto letter = files.letters.find(task);
    if (letter == files.letters.end())
      throw ConfigError(c.record.letters_dir, "/" + task, "no letter '" + task + "' to write (A, B or C)");
    Vec3 q0 = record::StartPose(c.record, truth, letter->second);
    for (int j = 0; j < 3; ++j) q0[j] += p.start_offset_rad[static_cast<size_t>(j)];
    return q0;
  }

  // The replica held where it is (the command: the angle at the fault, zero velocity and torque), once.
  void Hold(const std::string& reason, double t_s, const Vec3& q) {
    if (r_.held) return;
    r_.held = true;
    r_.hold_reason = reason;
    r_.hold_at_s = t_s;
    command_.q = q;
    command_.dq.setZero();
    command_.tau.setZero();
  }
  void EndEarly(const std::string& reason, const std::string& detail, int64_t k, double t_s) {
    Hold(reason, t_s, command_.q);
    r_.ended_early = {reason, detail, t_s};
    r_.log.KeepFirst(k);
  }

  // Tick k: sense, the model's step when due, the safety checks, actuate, the period, the log. Throws
  // DeviceLost.
  control::JointResponse Tick(int64_t k, double t_s) {
    const control::JointResponse now = replica_.Sense();
    if (now.dq.cwiseAbs().maxCoeff() > c_.safety.velocity_limit_radps) Hold("velocity limit", t_s, now.q);
    const bool step_now = k == next_step_;
    if (step_now) next_step_ = std::llround(static_cast<double>(++step_) * step_ticks_);
    if (step_now && !r_.held) {
      double response[data::kResponseFeatures], prediction[data::kResponseFeatures];
      ResponseValues(now, response);
      source_.Step(response, t_s, prediction);
      ++r_.model_steps;
      if (o_.inject_at_s >= 0.0 && t_s >= o_.inject_at_s)
        for (double& v : prediction) v += o_.inject_value;
      if (const char* refused = CheckCommand(source_, prediction, robots_.truth, floor_m_, command_))
        Hold(refused, t_s, now.q);
    }
    const Vec3 tau_ref =
        control::ReplicaTorqueReference(replica_.controller().nominal().inertia_kgm2, gains_, command_, now);
    int saturated_joints = 0;
    replica_.Actuate(tau_ref, &saturated_joints);
    device_->Advance(t_s);
    Vec3 tip_m, contact_force_N;
    device_->ReadPen(tip_m, contact_force_N);
    saturated_run_ = saturated_joints > 0 ? saturated_run_ + 1 : 0;
    if (saturated_run_ >= saturation_limit_) Hold("torque limit", t_s, now.q);
    LogTick(r_.log, k, t_s + period_s_, now, tau_ref, command_, tip_m, contact_force_N, saturated_joints > 0);
    return now;
  }

  // In real-time mode: the tick's lateness, a missed deadline, and the hold past deadline_overrun_periods.
  void CheckDeadline(std::chrono::steady_clock::time_point deadline, double t_s, const Vec3& q) {
    const double late_us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - deadline).count();
    latencies_us_.push_back(late_us);
    if (late_us > period_s_ * 1e6) ++r_.realtime.missed_deadlines;
    if (late_us > c_.safety.deadline_overrun_periods * period_s_ * 1e6) Hold("deadline overrun", t_s, q);
  }

  CommandSource& source_;
  const double step_ticks_;
  const RunConfig& c_;
  const RolloutOptions& o_;
  const sim::SimConfig sim_;
  const TrialRobot robots_;
  const std::shared_ptr<const LoopFiles> files_;
  const Vec3 q0_;
  const std::unique_ptr<device::LinkedDevice> device_;
  control::ControlledArm replica_;
  const control::BilateralGains& gains_;
  const double period_s_, floor_m_;
  const int64_t saturation_limit_;
  int64_t ticks_ = 0, next_step_ = 0, step_ = 0, saturated_run_ = 0;
  control::JointResponse command_;
  std::vector<double> latencies_us_;
  RolloutResult r_;
};

}  // namespace

void CheckModelFitsLoop(const model::ModelArtifact& m, const std::string& model_file, const RunConfig& c) {
  if (m.spec.response_features != data::kResponseFeatures ||
      m.spec.output_features != data::kResponseFeatures)
    throw DataError(model_file, "/response_features",
                    "expected " + std::to_string(data::kResponseFeatures) +
                        " response features in and out (angle, velocity, torque of 3 joints), got " +
                        std::to_string(m.spec.response_features) + " in and " +
                        std::to_string(m.spec.output_features) + " out");
  // The loop feeds the replica's q, dq, tau_res and reads the primary's, in data::ResponseFeatureNames'
  // order: a model trained on features in another order would get them crossed.
  for (const auto& [names, robot, path] : {std::tuple{&m.input_names, "replica", "/input_names"},
                                           std::tuple{&m.target_names, "primary", "/target_names"}}) {
    const std::vector<std::string>& expected = data::ResponseFeatureNames(robot);
    for (size_t f = 0; f < expected.size(); ++f)
      if (f >= names->size() || (*names)[f] != expected[f])
        throw DataError(model_file, std::string(path) + "/" + std::to_string(f),
                        "feature '" + (f < names->size() ? (*names)[f] : std::string("(none)")) +
                            "' where the control loop has '" + expected[f] + "'");
  }
  const int control_hz = c.record.sim.rates.control_hz;
  if (control_hz % m.rates.model_hz != 0)
    throw DataError(model_file, "/model_hz",
                    "a " + std::to_string(m.rates.model_hz) + " Hz model cannot run in a " +
                        std::to_string(control_hz) + " Hz control loop");
}

void CheckModelTask(const model::ModelArtifact& m, const std::string& model_file, const std::string& task) {
  if (std::find(m.tasks.begin(), m.tasks.end(), task) == m.tasks.end())
    throw DataError(model_file, "/tasks", "the model was not trained for task '" + task + "'");
  if (!m.trained_times.empty() && !m.trained_times.count(task))
    throw DataError(model_file, "/trained_times",
                    "the model was not trained for task '" + task + "' (no training data for it)");
}

Perturbation DrawPerturbation(const PerturbationRanges& ranges, uint64_t seed) {
  Perturbation p;
  p.seed = seed;
  uint64_t h = seed;
  for (double& q : p.start_offset_rad) q = ranges.start_pose_rad * (2.0 * SplitMixUniform(h) - 1.0);
  p.friction_scale = 1.0 + ranges.friction_fraction * (2.0 * SplitMixUniform(h) - 1.0);
  p.encoder_noise_rad = ranges.encoder_noise_rad * SplitMixUniform(h);
  return p;
}

double ModelStepTicks(const model::ModelArtifact& m, const std::string& model_file, int control_hz,
                      double T) {
  ModelRates rates = m.rates;
  rates.control_hz = control_hz;
  if (rates.StepTicks(T) < 1.0)
    throw DataError(model_file, "/rate_reference_s",
                    "at a rate scaled to " + std::to_string(rates.rate_reference_s) + " s a command of " +
                        std::to_string(T) + " s steps the model faster than the control loop");
  return rates.StepTicks(T);
}

RolloutResult Rollout(const model::ModelArtifact& m, const std::string& model_file, const RunConfig& c,
                      const std::string& task, double commanded_time_s, const RolloutOptions& o) {
  const double T = commanded_time_s;
  CheckModelTask(m, model_file, task);
  CheckModelFitsLoop(m, model_file, c);
  const int task_index = static_cast<int>(std::find(m.tasks.begin(), m.tasks.end(), task) - m.tasks.begin());
  const int control_hz = c.record.sim.rates.control_hz;
  // A time map (model/artifact.h) changes what the model is told, never what the trial is judged against.
  const double model_T = model::ModelCommand(m, task, T);
  ModelSource source(m, model_T, task_index, c.safety.output_margin, c.chunk_ensemble_m);
  RolloutResult r = Loop(source, ModelStepTicks(m, model_file, control_hz, model_T), c, task, T, o).Run();
  r.model_command_s = model_T;
  return r;
}

const data::Demonstration& BaselineDemonstration(const data::Recording& rec, const std::string& file,
                                                 const std::string& task, double commanded_time_s,
                                                 int trial) {
  const double T = commanded_time_s;
  double nearest = std::numeric_limits<double>::infinity();
  for (const auto& d : rec.demos)
    if (d.task == task && std::abs(d.commanded_time_s - T) < std::abs(nearest - T))
      nearest = d.commanded_time_s;
  std::vector<const data::Demonstration*> same;
  for (const auto& d : rec.demos)
    if (d.task == task && d.commanded_time_s == nearest) same.push_back(&d);
  if (same.empty())
    throw DataError(file, "/data", "no demonstration of task '" + task + "' for the baseline");
  return *same[static_cast<size_t>(trial) % same.size()];
}

RolloutResult RolloutBaseline(const data::Recording& rec, const std::string& file, const RunConfig& c,
                              const std::string& task, double commanded_time_s, int trial,
                              const RolloutOptions& o) {
  const double T = commanded_time_s;
  const data::Demonstration& d = BaselineDemonstration(rec, file, task, T, trial);
  const int control_hz = c.record.sim.rates.control_hz;
  const ModelRates rates;  // the paper's model rate: the baseline's command is held as long as a model's
  PlaybackSource source(d, d.commanded_time_s / T);
  return Loop(source, control_hz / rates.model_hz, c, task, T, o).Run();
}

nlohmann::json RolloutSummary(const RolloutResult& r) {
  nlohmann::json j{
      {"task", r.log.task},
      {"commanded_time_s", r.log.commanded_time_s},
      {"verdict", judge::VerdictToJson(r.verdict)},
      {"success", r.verdict.success},
      {"reason", judge::ReasonName(r.verdict.reason)},
      {"completion_time_s", std::isfinite(r.verdict.completion_time_s)
                                ? nlohmann::json(r.verdict.completion_time_s)
                                : nlohmann::json()},
      {"duration_s", r.duration_s},
      {"model_steps", r.model_steps},
      {"model_command_s", r.model_command_s > 0.0 ? nlohmann::json(r.model_command_s) : nlohmann::json()},
      {"saturation_ticks", r.log.saturation_ticks},
      {"safe_hold",
       r.held ? nlohmann::json{{"reason", r.hold_reason}, {"at_s", r.hold_at_s}} : nlohmann::json()}};
  if (r.EndedEarly())
    j["ended_early"] = {
        {"reason", r.ended_early.reason}, {"at_s", r.ended_early.at_s}, {"detail", r.ended_early.detail}};
  if (r.device.transport != "sim")
    j["device"] = {{"transport", r.device.transport}, {"exchanges", r.device.exchanges}};
  if (r.device.transport == "udp")
    for (const auto& [key, value] : {std::pair{"lost", r.device.lost}, std::pair{"late", r.device.late},
                                     std::pair{"corrupt", r.device.corrupt}})
      j["device"][key] = value;
  if (r.realtime.enabled)
    j["realtime"] = {{"max_latency_us", r.realtime.max_latency_us},
                     {"p99_latency_us", r.realtime.p99_latency_us},
                     {"missed_deadlines", r.realtime.missed_deadlines}};
  return j;
}

}  // namespace tempo::run
