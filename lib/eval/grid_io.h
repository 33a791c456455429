// The files of tempo-evaluate (lib/eval/grid.h runs the trials): loading the models, resuming an interrupted
// run, writing the results, merging shards. Every file is written atomically.
//
// In the output folder:
//   trials.json     {tool, config, models, shard, trials}: shard is "complete", "K/N", or either followed by
//                   " (partial)" while the run is going (saved every few seconds, so that a killed run
//                   resumes)
//   summary.json, table.md, table.csv, completion.md   only for a complete grid (grid.h's Aggregate)
//   rollouts/<model>/<task>_<T>s.h5                    the first trial of every condition
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "eval/grid.h"

namespace tempo::eval {

// The names above, relative to the output folder (a trailing '/' a folder it fills): what no input may be.
std::vector<std::string> OutputNames();
// The folder of a model's kept rollouts: out_dir/rollouts/<model label>.
std::string RolloutsDir(const std::string& out_dir, const std::string& model_label);

// Reads the model artifacts (labels: the variant, "#2", "#3" for repeats) and, if `baseline_file` is not
// empty, adds the baseline on that recording. `models_json` gets what the outputs record of each.
std::vector<ModelEntry> LoadModels(const std::vector<std::string>& files, const std::string& baseline_file,
                                   nlohmann::json& models_json);

// How one tempo-evaluate run runs its grid.
struct GridRun {
  std::string out_dir;
  int shard = 0, shards = 1;  // this run's trials: index % shards == shard
  bool quiet = false;         // no progress on stderr
  int jobs = 0;               // threads (RunTrials; 0: one per hardware thread)
  double save_every_s = 5.0;  // the finished trials saved this often, so that a killed run resumes
};

// Runs shard `run.shard` of `run.shards` into `run.out_dir`, keeping the trials an interrupted run of the
// same grid, models and shard left there (a DataError if the folder holds another grid's). Returns the
// aggregate of a complete grid, else null.
nlohmann::json EvaluateGrid(const EvaluateConfig& config, const std::vector<ModelEntry>& models,
                            const nlohmann::json& models_json, const GridRun& run);

// Combines the output folders of the shards of one grid into `out_dir` (the same result as one run). Refuses,
// before writing anything, parts of other grids or models and a grid with missing or repeated trials.
// Returns the aggregate.
nlohmann::json MergeShards(const std::vector<std::string>& parts, const std::string& out_dir);

}  // namespace tempo::eval
