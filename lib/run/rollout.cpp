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
  JsonReader s = r.Object("safety", Need::kOptional);
  s.Read("output_margin", c.safety.output_margin, Need::kOptional, Range::Closed(0.0, 100.0));
  s.Read("below_paper_m", c.safety.below_paper_m, Need::kOptional, Range::Closed(0.0, 0.2));
  s.Read("saturation_hold_s", c.safety.saturation_hold_s, Need::kOptional, Range{0.0, 60.0, true});
  s.Read("deadline_overrun_periods", c.safety.deadline_overrun_periods, Need::kOptional,
         Range{0.0, 1000.0, true});
  s.Read("velocity_limit_radps", c.safety.velocity_limit_radps, Need::kOptional, Range{0.0, 1000.0, true});
  s.Finish();
  r.Read("duration_margin_s", c.duration_margin_s, Need::kOptional, Range::Closed(0.0, 60.0));
  r.Read("chunk_ensemble_m", c.chunk_ensemble_m, Need::kOptional, Range::Closed(-10.0, 10.0));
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
                                                          : nlohmann::json(c.record_source)},
                   {"safety",
                    {{"output_margin", c.safety.output_margin},
                     {"below_paper_m", c.safety.below_paper_m},
                     {"saturation_hold_s", c.safety.saturation_hold_s},
                     {"deadline_overrun_periods", c.safety.deadline_overrun_periods},
                     {"velocity_limit_radps", c.safety.velocity_limit_radps}}},
                   {"duration_margin_s", c.duration_margin_s},
                   {"chunk_ensemble_m", c.chunk_ensemble_m}};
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

// `step_ticks`: control ticks a model step (a fraction at a scaled rate: step n at the tick nearest n times
// it).
RolloutResult RunLoop(CommandSource& source, double step_ticks, const RunConfig& c, const std::string& task,
                      double T, const RolloutOptions& o) {
  sim::SimConfig sim = c.record.sim;
  const Perturbation& p = o.perturbation;
  if (p.encoder_noise_rad >= 0.0) sim.arm.encoder_noise_rad = p.encoder_noise_rad;
  const TrialRobot robots = TrialRobotOf(sim, p);
  const robot::RobotModel &fitted = robots.fitted, &truth = robots.truth;
  const std::shared_ptr<const LoopFiles> files = c.files ? c.files : ReadLoopFiles(c.record);
  const auto letter = files->letters.find(task);
  if (letter == files->letters.end())
    throw ConfigError(c.record.letters_dir, "/" + task, "no letter '" + task + "' to write (A, B or C)");
  Vec3 q0 = record::StartPose(c.record, truth, letter->second);
  for (int j = 0; j < 3; ++j) q0[j] += p.start_offset_rad[static_cast<size_t>(j)];

  // The replica: its device (the simulator's Touch, or a device library's) under tempo's control stack, whose
  // nominal model is fitted to the unperturbed robot.
  const std::unique_ptr<device::LinkedDevice> device =
      device::Open(c.device, {&truth, &sim, p.seed * 2 + 1, q0, device::Arm::kReplica, nullptr});
  control::ControlledArm replica(*device, sim::ArmController(fitted, truth, sim.arm, sim.rates));
  replica.Reset(sim::Quantise(q0, truth.params().encoder_resolution_rad));
  const Vec3& inertia = replica.controller().nominal().inertia_kgm2;
  const control::BilateralGains& gains = ReplicaGains(c);
  const judge::JudgeConfig& judge_config = c.record.judge;
  const double duration =
      judge_config.time_limit_factor * T + judge_config.time_limit_margin_s + c.duration_margin_s;
  const int64_t ticks = sim.rates.SecondsToTicks(duration);
  const auto saturation_limit =
      static_cast<int64_t>(std::ceil(c.safety.saturation_hold_s * sim.rates.control_hz));
  const double period_s = sim.rates.control_period_s();
  const double floor_m = sim.paper.height_m - c.safety.below_paper_m;

  RolloutResult r;
  r.duration_s = duration;
  data::Demonstration& d = r.log;
  d.task = task;
  d.commanded_time_s = T;
  d.seed = static_cast<int64_t>(p.seed);
  d.contact_lost_ticks = -1;  // no operator's plan to lose contact against
  d.Resize(ticks);
  control::JointResponse command;
  command.q = q0;
  double response[data::kResponseFeatures], prediction[data::kResponseFeatures];
  int64_t saturated_run = 0;
  auto hold = [&](const std::string& reason, double t_s, const Vec3& q) {
    if (r.held) return;
    r.held = true;
    r.hold_reason = reason;
    r.hold_at_s = t_s;
    command.q = q;
    command.dq.setZero();
    command.tau.setZero();
  };
  std::vector<double> latencies_us;
  if (o.realtime) latencies_us.reserve(static_cast<size_t>(ticks));
  const auto wall0 = std::chrono::steady_clock::now();
  int64_t next_step = 0, step = 0;
  for (int64_t k = 0; k < ticks; ++k) {
    const double t_s = sim.rates.TickToSeconds(k);
    // A device that stops answering, or a stop signal, ends the rollout here: the replica held (a device
    // process holds by itself when its ticks stop), the rows before kept.
    auto end_here = [&](const std::string& reason, const std::string& detail) {
      hold(reason, t_s, command.q);
      r.ended_early = {reason, detail, t_s};
      d.KeepFirst(k);
    };
    if (StopRequested()) {
      end_here("interrupted", "stopped by a signal");
      break;
    }
    const auto deadline = wall0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                      std::chrono::duration<double>(t_s));
    if (o.realtime) std::this_thread::sleep_until(deadline);
    try {
      const control::JointResponse now = replica.Sense();
      if (now.dq.cwiseAbs().maxCoeff() > c.safety.velocity_limit_radps) hold("velocity limit", t_s, now.q);
      const bool step_now = k == next_step;
      if (step_now) next_step = std::llround(static_cast<double>(++step) * step_ticks);
      if (step_now && !r.held) {
        ResponseValues(now, response);
        source.Step(response, t_s, prediction);
        ++r.model_steps;
        if (o.inject_at_s >= 0.0 && t_s >= o.inject_at_s)
          for (double& v : prediction) v += o.inject_value;
        if (const char* refused = CheckCommand(source, prediction, truth, floor_m, command))
          hold(refused, t_s, now.q);
      }
      const Vec3 tau_ref = control::ReplicaTorqueReference(inertia, gains, command, now);
      int saturated_joints = 0;
      replica.Actuate(tau_ref, &saturated_joints);
      device->Advance(t_s);
      Vec3 tip_m, contact_force_N;
      device->ReadPen(tip_m, contact_force_N);
      saturated_run = saturated_joints > 0 ? saturated_run + 1 : 0;
      if (saturated_run >= saturation_limit) hold("torque limit", t_s, now.q);
      LogTick(d, k, t_s + period_s, now, tau_ref, command, tip_m, contact_force_N, saturated_joints > 0);
      if (o.realtime) {
        const double late_us =
            std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - deadline).count();
        latencies_us.push_back(late_us);
        if (late_us > period_s * 1e6) ++r.realtime.missed_deadlines;
        if (late_us > c.safety.deadline_overrun_periods * period_s * 1e6)
          hold("deadline overrun", t_s, now.q);
      }
    } catch (const device::DeviceLost& e) {
      end_here("device lost", e.what());
      break;
    }
  }
  r.device = device->stats();
  if (o.realtime) SummariseLatencies(latencies_us, r.realtime);
  const judge::PenTrace trace = record::PenTraceOf(d);
  r.verdict = files->judge.Evaluate(trace, task, T);
  d.measured_time_s = std::isfinite(r.verdict.completion_time_s) ? r.verdict.completion_time_s : -1.0;
  return r;
}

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
                      const std::string& task, double T, const RolloutOptions& o) {
  CheckModelTask(m, model_file, task);
  CheckModelFitsLoop(m, model_file, c);
  const int task_index = static_cast<int>(std::find(m.tasks.begin(), m.tasks.end(), task) - m.tasks.begin());
  const int control_hz = c.record.sim.rates.control_hz;
  // A time map (model/artifact.h) changes what the model is told, never what the trial is judged against.
  const double model_T = model::ModelCommand(m, task, T);
  ModelSource source(m, model_T, task_index, c.safety.output_margin, c.chunk_ensemble_m);
  RolloutResult r = RunLoop(source, ModelStepTicks(m, model_file, control_hz, model_T), c, task, T, o);
  r.model_command_s = model_T;
  return r;
}

const data::Demonstration& BaselineDemonstration(const data::Recording& rec, const std::string& file,
                                                 const std::string& task, double T, int trial) {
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
                              const std::string& task, double T, int trial, const RolloutOptions& o) {
  const data::Demonstration& d = BaselineDemonstration(rec, file, task, T, trial);
  const int control_hz = c.record.sim.rates.control_hz;
  const ModelRates rates;  // the paper's model rate: the baseline's command is held as long as a model's
  PlaybackSource source(d, d.commanded_time_s / T);
  return RunLoop(source, control_hz / rates.model_hz, c, task, T, o);
}

nlohmann::json RolloutSummary(const RolloutResult& r) {
  nlohmann::json j{
      {"task", r.log.task},
      {"commanded_time_s", r.log.commanded_time_s},
      {"verdict", judge::VerdictToJson(r.verdict)},
      {"success", r.verdict.success},
      {"reason", r.verdict.reason},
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
