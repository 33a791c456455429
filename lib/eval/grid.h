// The paper's experiment (section IV, docs/design.md "Evaluation"): every model writes every task at every
// completion-time command, several trials each, autonomously (run/rollout.h), judged by the letter judge.
// Default grid: A, B, C x 2 to 10 s x 5 trials (135 per model) plus extrapolation at 1, 11 and 12 s.
//
// Trials differ by seeded perturbations drawn uniformly within the config's ranges: an offset of the start
// pose per joint, a scale of the plant's friction, the encoder noise. A trial's perturbation depends on the
// config's seed, the task, the command and the trial index only, so every model meets the same ones.
//
// A command is "trained" when the model's training split holds it for that task, "extrapolated" when it is
// one of the config's extrapolation commands, "untrained" otherwise.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/config_fields.h"
#include "core/json_reader.h"
#include "data/recording.h"
#include "judge/judge.h"
#include "model/artifact.h"
#include "run/rollout.h"

namespace tempo::eval {

using run::PerturbationRanges;

struct EvaluateConfig {
  run::RunConfig run;
  std::string run_source = "configs/run.json";
  std::vector<std::string> tasks{"A", "B", "C"};
  std::vector<double> completion_times_s{2, 3, 4, 5, 6, 7, 8, 9, 10};
  std::vector<double> extrapolation_times_s{1, 11, 12};
  int trials = 5;
  int64_t seed = 1;
  PerturbationRanges perturbation;
  bool keep_rollouts = true;  // the first trial of every condition, as rollouts/<model>/<task>_<T>s.h5
};

// The config's keys described once (core/config_fields.h); `run` (a file or inline), `tasks` and the two
// lists of commands (checked against each other) are read and written beside it.
void DescribeEvaluateConfig(Fields& fields, EvaluateConfig& c);
EvaluateConfig ReadEvaluateConfig(JsonReader reader);
EvaluateConfig LoadEvaluateConfig(const std::string& file);
nlohmann::json EvaluateConfigToJson(const EvaluateConfig& c);

struct TrialSpec {
  size_t index = 0;  // in the full grid (models x tasks x commands x trials), for sharding
  size_t model = 0;
  std::string task;
  double commanded_time_s = 0.0;
  int trial = 0;
};

// The full grid in order: models, tasks, commands (grid then extrapolation), trials.
std::vector<TrialSpec> ExpandTrials(const EvaluateConfig& c, size_t models);
run::Perturbation TrialPerturbation(const EvaluateConfig& c, const std::string& task, double commanded_time_s,
                                    int trial);
enum class CommandKind { kTrained, kUntrained, kExtrapolated };
const char* KindName(CommandKind kind);  // "trained", "untrained", "extrapolated"
CommandKind KindOf(const EvaluateConfig& c, const model::ModelArtifact& m, const std::string& task,
                   double commanded_time_s);

// One trial, as trials.json holds it (TrialToJson, ReadTrial).
struct Trial {
  size_t index = 0;   // in the full grid (TrialSpec)
  std::string model;  // the model's label
  std::string variant, task;
  double commanded_time_s = 0.0;
  int trial = 0;
  CommandKind kind = CommandKind::kUntrained;
  bool success = false;
  judge::Reason reason = judge::Reason::kUnfinished;
  std::string detail;
  std::optional<double> completion_time_s;  // none without a stroke
  std::optional<double> relative_error;     // of the completion time against the command
  std::optional<double> model_command_s;    // what the model was told (its time map's); none: the baseline
  double simulated_s = 0.0;
  // The judge's diagnostics (judge/judge.h, Verdict).
  double rest_pen_down_s = 0.0, peak_force_N = 0.0, progress_at_command = 0.0, progress_end = 0.0;
  struct Hold {
    std::string reason;
    double at_s = 0.0;
  };
  std::optional<Hold> safe_hold;
  std::array<double, 3> start_offset_rad{0, 0, 0};  // the trial's perturbation
  double friction_scale = 1.0, encoder_noise_rad = 0.0;
};

nlohmann::json TrialToJson(const Trial& t);
// A trial object of a trials.json (`where` its JSON path): the index and the fields the summary reads
// (model, task, kind, commanded_time_s, success, relative_error) required, the others as written or their
// defaults. Throws DataError naming the file and the field.
Trial ReadTrial(const nlohmann::json& j, const std::string& file, const std::string& where);

struct ModelEntry {
  std::string label;  // the variant, made unique; "baseline" for the baseline
  std::string file, sha256;
  model::ModelArtifact artifact;  // of a model; for the baseline only trained_times (the recorded commands)
  std::shared_ptr<const data::Recording>
      baseline;  // set: the baseline without learning on these demonstrations
};

// The baseline's entry: demonstrations played back (run/rollout.h, RolloutBaseline).
ModelEntry BaselineEntry(const std::string& recording_file);

// Runs the trials of shard `shard` of `shards` (index % shards == shard), writing kept rollouts under
// out_dir/rollouts/, and skipping those already in `finished` (the trials of an interrupted run, which are
// kept). Returns one trial per index of the shard, in index order. `on_done(done, total, trials)` after each
// trial, with the trials so far in index order (to save them), one call at a time.
// `jobs` threads run the trials (0: one per hardware thread); every trial has its own seeds, so the result
// does not depend on it.
std::vector<Trial> RunTrials(const EvaluateConfig& c, const std::vector<ModelEntry>& models, int shard,
                             int shards, const std::string& out_dir, const std::vector<Trial>& finished,
                             const std::function<void(size_t, size_t, const std::vector<Trial>&)>& on_done,
                             int jobs = 1);

// The Wilson score interval of a success rate, 95 % (z = 1.96): {low, high} in [0, 1]; {0, 1} for no trials.
// Two success rates differ only where their intervals do not overlap.
std::pair<double, double> Wilson95(int successes, int trials);

// Aggregates of complete trial lists: success per model x task x command, success rates over the grid
// (extrapolation apart) with their Wilson 95 % intervals ("*_wilson95": [low, high]), completion-time error
// per model x task x kind. Throws DataError when trials are missing or repeated (`where` names the inputs).
nlohmann::json Aggregate(const EvaluateConfig& c, const nlohmann::json& models,
                         const std::vector<Trial>& trials, const std::string& where);
// The paper's Table II layout: one row per model and task, one column per command, "k/n" per cell, trained
// commands marked (bold in Markdown, "*" in CSV), and the model's success over the grid; every rate with its
// Wilson 95 % interval (Markdown "33.3% [25.9-41.7]", CSV columns success, success_low, success_high).
std::string TableMarkdown(const nlohmann::json& aggregate);
std::string TableCsv(const nlohmann::json& aggregate);
// Completion time against command: per model, task and kind, mean and worst relative error.
std::string CompletionMarkdown(const nlohmann::json& aggregate);

}  // namespace tempo::eval
