// Autonomous operation (paper, section III-A-3): the replica writes by itself with a trained model in the
// loop. The replica runs under its four-channel controller at the control rate, with the same plant, paper
// contact and sensors as the demonstrations (the run config names the record config they were recorded
// with). Every model period (core/rates.h: fixed, or scaled with the command) the model is stepped with the
// replica's measured response and the commands, its hidden state kept from the start; its prediction of the
// primary's response (angle, velocity, torque) is held as the replica's command until the next step, in place
// of the primary. A model that predicts action chunks is commanded with the temporal ensemble of its chunks
// (run/ensemble.h).
//
// The loop owns safety (STYLE.md, habit 3). It holds the replica where it is (command: the angle at the
// fault, zero velocity, zero torque) for the rest of the rollout, and logs why, when
//  - a prediction is not finite ("non-finite prediction"),
//  - a prediction lies beyond the training range by more than output_margin of it ("prediction out of
//  range"),
//  - the commanded angle leaves the joint limits or puts the pen deeper than below_paper_m under the paper
//    ("command outside the workspace"),
//  - a motor torque stays at its limit for saturation_hold_s ("torque limit"),
//  - a joint's measured velocity exceeds velocity_limit_radps ("velocity limit"),
//  - in real-time mode, a tick's work ends more than deadline_overrun_periods periods after the tick's start
//    ("deadline overrun"; at the default 1 that is a tick that ran into the next one).
// It holds and ends the rollout at the tick, keeping the ticks before, when the device stops answering or
// fails ("device lost": a device library's call failed, a device process answered neither a tick nor its
// repeat) and on SIGINT or SIGTERM while a StopSignals lives ("interrupted"); the device is closed either
// way. The rollout is written in the recording layout whatever happens.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "control/bilateral.h"
#include "core/config_fields.h"
#include "data/recording.h"
#include "device/link.h"
#include "judge/judge.h"
#include "model/artifact.h"
#include "record/record_config.h"

namespace tempo::run {

struct SafetyConfig {
  double output_margin = 0.5;      // of the normalised range, beyond it on either side
  double below_paper_m = 0.02;     // commanded pen depth under the paper
  double saturation_hold_s = 0.2;  // continuous torque saturation
  double deadline_overrun_periods = 1.0;
  // Measured joint velocity; the demonstrations' fastest joint moves at about 1.6 rad/s.
  double velocity_limit_radps = 10.0;
};

// The safety keys described once (core/config_fields.h): the run config's reader, writer and schema test.
void DescribeSafetyConfig(Fields& fields, SafetyConfig& c);

// The files a rollout reads beside its configs, read once: the letters' templates (A, B, C of the record
// config's letters_dir) and the judge over them. (The robot file is the sim config's: sim::SimConfig::robot.)
struct LoopFiles {
  std::map<std::string, writing::LetterTemplate> letters;
  judge::Judge judge;
};
// Throws InputError naming a letter file that is missing or bad.
std::shared_ptr<const LoopFiles> ReadLoopFiles(const record::RecordConfig& c);

struct RunConfig {
  record::RecordConfig record;  // the simulator, the start pose (operator), the judge and the letters
  std::string record_source = "configs/record.json";
  SafetyConfig safety;
  double duration_margin_s = 0.5;  // a rollout lasts the judge's time limit (factor x T + margin) plus this
  // A model with action chunks: the temporal ensemble's m (run/ensemble.h; ACT's w_i = exp(-m i),
  // i = 0 the oldest prediction of the step); 0 = the mean of every chunk's prediction.
  double chunk_ensemble_m = 0.0;
  // The replica's four-channel gains when it runs alone (rollouts, and the baseline's playbacks); the record
  // config's simulator gains (the demonstrations', the paper's) unless set. In teleoperation the primary is
  // pulled toward the replica by the other half of the position term; in autonomy the command does not move,
  // so the replica alone closes the error, with half the pair's stiffness and damping (docs/autonomy.md).
  std::optional<control::BilateralGains> replica_gains;
  // The replica's device: the simulator's Touch in process unless set (device/link.h).
  std::optional<device::DeviceLink> device;
  // Read with the config (ReadRunConfig) and shared by its copies, so that a grid of trials reads them once;
  // null for a config built in code or when they could not be read (a rollout then reads them, and says why).
  std::shared_ptr<const LoopFiles> files;
};

// Puts another record config in `c` (tempo-run correct --record), with the files it names (`c.files`) read
// again so that they stay its.
void ReplaceRecordConfig(RunConfig& c, record::RecordConfig record, const std::string& source);

// The gains the replica runs under alone: the run config's replica_gains, or the simulator's.
const control::BilateralGains& ReplicaGains(const RunConfig& c);

// The run config's own keys described once (core/config_fields.h): duration_margin_s, chunk_ensemble_m and
// safety. `record` (a file or inline), `replica_gains` (defaults from the simulator's, written only where
// set) and `device` are read and written beside them.
void DescribeRunConfig(Fields& fields, RunConfig& c);
RunConfig ReadRunConfig(JsonReader reader);
RunConfig LoadRunConfig(const std::string& file);
nlohmann::json RunConfigToJson(const RunConfig& c);
// The files a rollout of `tasks` reads beside its configs, as the record config names them (relative to the
// data folder unless absolute): the robot parameters and the tasks' letter templates. For provenance.
std::vector<std::string> NamedFiles(const RunConfig& c, const std::vector<std::string>& tasks);

// Seeded differences between trials (tempo-evaluate); zero by default.
struct Perturbation {
  uint64_t seed = 0;                                // of the sensor noise
  std::array<double, 3> start_offset_rad{0, 0, 0};  // added to the start pose
  double friction_scale = 1.0;                      // on the plant's Coulomb and viscous friction
  double encoder_noise_rad = -1;                    // standard deviation; < 0 keeps the sim config's
};

// The ranges trials are perturbed within (tempo-evaluate's config, tempo-run playback's defaults).
struct PerturbationRanges {
  double start_pose_rad = 0.01;     // offset per joint, uniform in [-x, x]
  double friction_fraction = 0.10;  // scale uniform in [1 - x, 1 + x]
  double encoder_noise_rad = 2e-4;  // standard deviation uniform in [0, x]
};

// A perturbation drawn within `ranges` from `seed` (SplitMix64, the same on every platform); the seed is
// also the sensor noise's.
Perturbation DrawPerturbation(const PerturbationRanges& ranges, uint64_t seed);

struct RolloutOptions {
  bool realtime = false;  // pace by the wall clock
  Perturbation perturbation;
  // Test hooks: added to every prediction in units (e.g. NaN), from `inject_at_s` on.
  double inject_at_s = -1.0;
  double inject_value = 0.0;
};

struct RealtimeStats {
  bool enabled = false;
  double max_latency_us = 0.0, p99_latency_us = 0.0;  // from the tick's deadline to the end of its work
  int64_t missed_deadlines = 0;
};

struct RolloutResult {
  data::Demonstration log;  // primary = the model's command
  judge::Verdict verdict;
  bool held = false;
  std::string hold_reason;
  double hold_at_s = -1.0;
  int64_t model_steps = 0;
  double model_command_s = -1.0;  // the completion time the model was told (its time map's); < 0: no model
  double duration_s = 0.0;
  RealtimeStats realtime;
  device::DeviceStats device;
  // Why the rollout ended before its duration: "device lost" or "interrupted" (empty: it ran to the end),
  // when, and in words.
  struct EndedEarly {
    std::string reason, detail;
    double at_s = -1.0;
  } ended_early;
  bool EndedEarly() const { return !ended_early.reason.empty(); }
};

// Throws DataError when the model cannot run in this loop: a response size other than the robot's, features
// in another order than the loop feeds and reads (data::ResponseFeatureNames), a model rate that does not
// divide the control rate.
void CheckModelFitsLoop(const model::ModelArtifact& model, const std::string& model_file, const RunConfig& c);

// Throws DataError when the model was not trained for the task: not among its tasks, or, when the model
// records them, without training data for it.
void CheckModelTask(const model::ModelArtifact& model, const std::string& model_file,
                    const std::string& task);

// Control ticks per model step of a command of T s in a control_hz loop (fixed, or scaled with the command:
// core/rates.h). Throws DataError when the model would step faster than the loop.
double ModelStepTicks(const model::ModelArtifact& model, const std::string& model_file, int control_hz,
                      double T);

// Throws ConfigError/DataError when the model cannot run here: CheckModelTask's or CheckModelFitsLoop's
// reasons, or ModelStepTicks'.
RolloutResult Rollout(const model::ModelArtifact& model, const std::string& model_file,
                      const RunConfig& config, const std::string& task, double commanded_time_s,
                      const RolloutOptions& options);

// The baseline without learning (tempo-evaluate --baseline): the replica commanded with the primary's
// response of a demonstration of the task at the nearest recorded completion time (trial k takes the k-th
// demonstration of that condition, cyclically), time-scaled to the command T and held at the model rate,
// in the same loop, with the same safety. Throws DataError when the recording has no demonstration of the
// task.
const data::Demonstration& BaselineDemonstration(const data::Recording& recording, const std::string& file,
                                                 const std::string& task, double commanded_time_s, int trial);
RolloutResult RolloutBaseline(const data::Recording& recording, const std::string& file,
                              const RunConfig& config, const std::string& task, double commanded_time_s,
                              int trial, const RolloutOptions& options);

nlohmann::json RolloutSummary(const RolloutResult& r);

}  // namespace tempo::run
