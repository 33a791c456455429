#include "train/stage.h"

#include "core/atomic_file.h"
#include "core/provenance.h"
#include "core/sha256.h"

namespace tempo::train {

TrainStageResult RunTrainStage(TrainJob job) {
  TrainConfig config = LoadTrainConfig(job.config_file, job.variant);
  if (job.iterations) config.iterations = *job.iterations;
  if (job.threads) config.threads = *job.threads;
  if (job.seed) config.seed = *job.seed;
  TrainOptions& options = job.options;
  CheckOutputsAreNoInputs("--out", options.out_dir, OutputNames(),
                          {{"--data", job.data_file}, {"--config", job.config_file}});
  CheckCanCreateDirectory(options.out_dir);  // now, not after reading the dataset
  const data::Dataset dataset = data::ReadDataset(job.data_file);
  options.dataset_file = job.data_file;
  options.dataset_sha256 = Sha256OfFile(job.data_file);
  options.config_json =
      Provenance("tempo-train", {{"config_file", job.config_file}, {"config", TrainConfigToJson(config)}})
          .made_by.dump();
  const TrainResult r = Train(config, dataset, options);
  nlohmann::json summary{{"out", options.out_dir},
                         {"variant", model::VariantName(config.variant)},
                         {"iteration", r.iteration},
                         {"iterations", config.iterations},
                         {"finished", r.finished},
                         {"train_loss", r.train_loss},
                         {"validation_loss", r.validation_loss},
                         {"best_validation_loss", r.best_validation_loss},
                         {"best_iteration", r.best_iteration},
                         {"seconds_per_iteration", r.seconds_per_iteration},
                         {"first_iteration_seconds", r.first_iteration_seconds},
                         {"resumed_from", r.resumed_from},
                         {"max_rss_mb", r.max_rss_mb},
                         {"model", r.model_file}};
  return {r, std::move(summary)};
}

}  // namespace tempo::train
