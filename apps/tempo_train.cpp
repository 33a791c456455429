// tempo-train: one LSTM variant on a prepared dataset (lib/train/trainer.h), ending in DIR/model.h5.
#include <CLI/CLI.hpp>
#include <iostream>

#include "core/atomic_file.h"
#include "core/sha256.h"
#include "core/tool_main.h"
#include "core/version.h"
#include "train/trainer.h"

int main(int argc, char** argv) {
  std::string config_file = tempo::DataDir() + "/configs/train.json", data_file, variant;
  tempo::train::TrainOptions options;
  int iterations = 0, threads = -1;
  int64_t seed = -1;
  return tempo::ToolMain(
      argc, argv, "tempo-train",
      "Trains one LSTM variant (SI-TI, SL-TL, SI-TL, SL-TI) on a prepared dataset: MSE on the normalised "
      "targets, "
      "Adam, validation loss at intervals, checkpoints (last and best) and, at the end, DIR/model.h5 (and "
      "model_best.h5). Progress with the loss and an ETA on stderr, a JSON summary on stdout. SIGINT/SIGTERM "
      "stop "
      "with a checkpoint; --resume continues.",
      [&](CLI::App& app) {
        app.add_option("--config", config_file, "train config (schemas/train.schema.json)")
            ->capture_default_str();
        app.add_option("--data", data_file, "prepared dataset (HDF5, from tempo-prepare)")->required();
        app.add_option("--out", options.out_dir, "output directory (created)")->required();
        app.add_option("--variant", variant, "overrides the config's variant")
            ->check(CLI::IsMember({"SI-TI", "SL-TL", "SI-TL", "SL-TI"}));
        app.add_option("--iterations", iterations, "overrides the config's iterations")
            ->check(CLI::Range(1, 10000000));
        app.add_option("--seed", seed, "overrides the config's seed (initial weights, batches, noise)")
            ->check(CLI::Range(int64_t{0}, int64_t{2147483647}));
        app.add_option("--threads", threads, "overrides the config's torch threads (0: torch's default)")
            ->check(CLI::Range(0, 256));
        app.add_flag("--resume", options.resume, "continue from DIR/checkpoint_last.h5");
        app.add_option("--stop-after", options.stop_after,
                       "stop after this iteration with a checkpoint (time-sliced jobs)")
            ->check(CLI::Range(int64_t{1}, int64_t{10000000}));
        app.add_flag("--quiet", options.quiet, "no progress on stderr");
      },
      [&] {
        tempo::train::TrainConfig config = tempo::train::LoadTrainConfig(
            config_file, variant.empty() ? std::nullopt : tempo::model::ParseVariant(variant));
        if (iterations > 0) config.iterations = iterations;
        if (threads >= 0) config.threads = threads;
        if (seed >= 0) config.seed = seed;
        tempo::CheckOutputsAreNoInputs("--out", options.out_dir, tempo::train::OutputNames(),
                                       {{"--data", data_file}, {"--config", config_file}});
        tempo::CheckCanCreateDirectory(options.out_dir);  // now, not after reading the dataset
        const tempo::data::Dataset dataset = tempo::data::ReadDataset(data_file);
        options.dataset_file = data_file;
        options.dataset_sha256 = tempo::Sha256OfFile(data_file);
        options.config_json = nlohmann::json{{"tool", "tempo-train"},
                                             {"config_file", config_file},
                                             {"config", tempo::train::TrainConfigToJson(config)}}
                                  .dump();
        const tempo::train::TrainResult r = tempo::train::Train(config, dataset, options);
        std::cout << nlohmann::json{{"out", options.out_dir},
                                    {"variant", tempo::model::VariantName(config.variant)},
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
                                    {"model", r.model_file}}
                         .dump(2)
                  << "\n";
        if (r.interrupted) {
          std::cerr << "tempo-train: interrupted after iteration " << r.iteration
                    << "; continue with --resume\n";
          return static_cast<int>(tempo::ExitCode::kInterrupted);
        }
        return 0;
      });
}
