// The training loop of tempo-train (no torch in this header): batches of normalised sequences as the config
// says (train/train_config.h), MSE loss on the normalised targets, Adam (PyTorch's update rule), validation
// loss at a set interval, checkpoints, and the model artifact at the end.
//
// Files in the output directory:
//   checkpoint_last.h5  weights, Adam moments, step, sampler state, losses so far (every checkpoint_every
//                       iterations, at a stop and at the end); --resume continues from it and ends at the
//                       same weights as an uninterrupted run with the same config and seed
//   checkpoint_best.h5  the same at the lowest validation loss so far
//   log.csv             iteration, train_loss (mean since the previous row), validation_loss, elapsed_s
//   model.h5            the final model (model/artifact.h); model_best.h5 the best by validation loss
//   snapshots/          model_<iteration>.h5 every snapshot_every iterations (when set): the models to
//                       choose from by closed-loop success
// Every file is written atomically. SIGINT and SIGTERM stop the run after the current iteration with a
// checkpoint, so that a batch job can be preempted and resumed.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "data/dataset.h"
#include "model/artifact.h"
#include "train/train_config.h"

namespace tempo::train {

// The files above, relative to the output directory (a trailing '/' a folder it fills): what no input may be.
std::vector<std::string> OutputNames();

struct TrainOptions {
  std::string out_dir;
  std::string dataset_file, dataset_sha256;
  std::string config_json = "{}";  // what made the run, recorded in the outputs
  bool resume = false;
  int64_t stop_after = 0;  // > 0: stop after this iteration, with a checkpoint, as if interrupted
  bool quiet = false;
};

struct TrainResult {
  int64_t iteration = 0;  // iterations done
  bool finished = false;  // all iterations done and model.h5 written
  bool interrupted = false;
  double train_loss = 0.0;  // mean over the last logging interval
  double validation_loss = 0.0;
  double best_validation_loss = 0.0;
  int64_t best_iteration = 0;
  // Batch, forward, backward and update, without validation and files: the mean over this run's iterations
  // after its first (which also grows the heap to the working set), and the first apart.
  double seconds_per_iteration = 0.0;
  double first_iteration_seconds = 0.0;
  // The checkpoint's iteration this run continued from (--resume); 0: from the start.
  int64_t resumed_from = 0;
  // The process's peak resident memory so far (getrusage): what a batch job asks for.
  double max_rss_mb = 0.0;
  std::string model_file;
};

// Throws ConfigError/DataError for a config that does not fit the dataset (no training or no validation
// sequence, a resume whose checkpoint was made by another config or dataset), IoError for outputs.
TrainResult Train(const TrainConfig& config, const data::Dataset& dataset, const TrainOptions& options);

// The teacher-forced validation loss of a model artifact on a dataset's validation split (normalised MSE,
// the training loss's units), from a zero state over whole sequences.
double ValidationLoss(const model::ModelArtifact& model, const data::Dataset& dataset);

}  // namespace tempo::train
