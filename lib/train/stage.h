// tempo-train's stage as a library call (apps/tempo_train.cpp is its command line): the config read with
// the job's overrides, the outputs checked before the dataset is read, the training (trainer.h) with what
// made it (core/provenance.h), and the JSON summary the tool prints.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "train/trainer.h"

namespace tempo::train {

struct TrainJob {
  std::string config_file, data_file;
  // Over the config's (tempo-train --variant, --iterations, --threads, --seed).
  std::optional<model::Variant> variant;
  std::optional<int> iterations, threads;
  std::optional<int64_t> seed;
  TrainOptions options;  // out_dir, resume, stop_after, quiet; the dataset's fields are the stage's
};

struct TrainStageResult {
  TrainResult result;
  nlohmann::json summary;
};
TrainStageResult RunTrainStage(TrainJob job);

}  // namespace tempo::train
