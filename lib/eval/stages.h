// tempo-evaluate's stages as library calls (apps/tempo_evaluate.cpp is their command line): each checks that
// its outputs are none of its inputs before reading them, runs, writes atomically, and returns what the tool
// prints.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "eval/grid_io.h"

namespace tempo::eval {

// The trial grid of models (and the baseline) into run.out_dir, or this run's shard of it (grid_io.h).
// Returns the aggregate of a complete grid, else null.
struct GridJob {
  std::string config_file;
  std::vector<std::string> model_files;
  std::string baseline_file;  // a recording; empty: no baseline
  GridRun run;
};
nlohmann::json RunGridStage(const GridJob& job);

// A model's teacher-forced predictions over a dataset (offline.h). Returns the summary.
struct OfflineJob {
  std::string model_file, data_file, out;
};
nlohmann::json RunOfflineStage(const OfflineJob& job);

}  // namespace tempo::eval
