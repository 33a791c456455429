// tempo-train: one LSTM variant on a prepared dataset (lib/train/trainer.h), ending in DIR/model.h5.
#include <CLI/CLI.hpp>
#include <iostream>

#include "core/tool_main.h"
#include "core/version.h"
#include "train/stage.h"

int main(int argc, char** argv) {
  tempo::train::TrainJob job;
  job.config_file = tempo::DataDir() + "/configs/train.json";
  std::string variant;
  int iterations = 0, threads = -1;
  int64_t seed = -1;
  return tempo::ToolMain(
      argc, argv, "tempo-train",
      "Trains one LSTM variant (SI-TI, SL-TL, SI-TL, SL-TI) on a prepared dataset: MSE on the normalised "
      "targets, Adam, validation loss at intervals, checkpoints (last and best) and, at the end, "
      "DIR/model.h5 (and model_best.h5). Progress with the loss and an ETA on stderr, a JSON summary on "
      "stdout. SIGINT/SIGTERM stop with a checkpoint; --resume continues.",
      [&](CLI::App& app) {
        app.add_option("--config", job.config_file, "train config (schemas/train.schema.json)")
            ->capture_default_str();
        app.add_option("--data", job.data_file, "prepared dataset (HDF5, from tempo-prepare)")->required();
        app.add_option("--out", job.options.out_dir, "output directory (created)")->required();
        app.add_option("--variant", variant, "overrides the config's variant")
            ->check(CLI::IsMember({"SI-TI", "SL-TL", "SI-TL", "SL-TI"}));
        app.add_option("--iterations", iterations, "overrides the config's iterations")
            ->check(CLI::Range(1, 10000000));
        app.add_option("--seed", seed, "overrides the config's seed (initial weights, batches, noise)")
            ->check(CLI::Range(int64_t{0}, int64_t{2147483647}));
        app.add_option("--threads", threads, "overrides the config's torch threads (0: torch's default)")
            ->check(CLI::Range(0, 256));
        app.add_flag("--resume", job.options.resume, "continue from DIR/checkpoint_last.h5");
        app.add_option("--stop-after", job.options.stop_after,
                       "stop after this iteration with a checkpoint (time-sliced jobs)")
            ->check(CLI::Range(int64_t{1}, int64_t{10000000}));
        app.add_flag("--quiet", job.options.quiet, "no progress on stderr");
      },
      [&] {
        if (!variant.empty()) job.variant = tempo::model::ParseVariant(variant);
        if (iterations > 0) job.iterations = iterations;
        if (threads >= 0) job.threads = threads;
        if (seed >= 0) job.seed = seed;
        const tempo::train::TrainStageResult r = tempo::train::RunTrainStage(job);
        std::cout << r.summary.dump(2) << "\n";
        if (r.result.interrupted) {
          std::cerr << "tempo-train: interrupted after iteration " << r.result.iteration
                    << "; continue with --resume\n";
          return static_cast<int>(tempo::ExitCode::kInterrupted);
        }
        return 0;
      });
}
