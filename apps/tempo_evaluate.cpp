// tempo-evaluate: the paper's experiment (lib/eval/grid.h): the trial grid of every model, the success table
// (Table II layout), completion time against command; `merge` combines shards; `offline` runs a model
// teacher-forced on a dataset's validation split (lib/eval/offline.h).
#include <CLI/CLI.hpp>
#include <iostream>
#include <sstream>
#include <vector>

#include "commands.h"
#include "core/cli_checks.h"
#include "core/tool_main.h"
#include "core/version.h"
#include "eval/stages.h"

int main(int argc, char** argv) {
  std::string config_file = tempo::DataDir() + "/configs/evaluate.json", out, shard_text = "0/1";
  tempo::eval::GridJob job;
  std::vector<tempo::Command> commands;
  return tempo::ToolMain(
      argc, argv, "tempo-evaluate",
      "Evaluates trained models. Without a subcommand: the config's trial grid (default: A, B, C x 2..10 s x "
      "5 trials, plus 1, 11, 12 s) for every --model, autonomously and judged; writes trials.json, "
      "summary.json, table.md/.csv (Table II layout) and completion.md to --out, and the first trial of "
      "every condition under rollouts/. `merge` combines the outputs of --shard runs. `offline`: "
      "teacher-forced predictions on a dataset's validation split with the per-joint RMSE. `judge`: the "
      "letter judge's verdict on every group of recordings.",
      [&](CLI::App& app) {
        app.add_option("--config", config_file, "evaluate config (schemas/evaluate.schema.json)")
            ->capture_default_str();
        app.add_option("--model", job.model_files,
                       "model artifacts (model.h5) or manifests (.json, schemas/model.md: ensembles, time "
                       "maps), one or more");
        app.add_option("--out", out, "output directory");
        app.add_option("--baseline", job.baseline_file,
                       "also evaluate the baseline without learning: these demonstrations (a recording) "
                       "played back, the nearest recorded completion time time-scaled to the command");
        app.add_option("--shard", shard_text,
                       "run part K of N of the grid (K/N, K from 0), then `merge` the parts")
            ->capture_default_str();
        app.add_flag("--quiet", job.run.quiet, "no progress on stderr");
        app.add_option("--jobs", job.run.jobs,
                       "threads running trials (0: one per hardware thread); same results")
            ->check(CLI::Range(0, 1024))
            ->capture_default_str();
        app.add_option("--save-every", job.run.save_every_s,
                       "seconds between saves of the finished trials to --out/trials.json (a rerun resumes)")
            ->check(tempo::FiniteRange(0.0, 1e6))
            ->capture_default_str();
        commands = {tempo::AddMergeCommand(app), tempo::AddJudgeCommand(app), tempo::AddOfflineCommand(app)};
      },
      [&] {
        for (const tempo::Command& c : commands)
          if (c.sub->parsed()) return c.run();
        if ((job.model_files.empty() && job.baseline_file.empty()) || out.empty()) {
          std::cerr << "tempo-evaluate: --model (or --baseline) and --out are required (see tempo-evaluate "
                       "--help)\n";
          return static_cast<int>(tempo::ExitCode::kUsage);
        }
        char slash = 0;
        std::istringstream in(shard_text);
        if (!(in >> job.run.shard >> slash >> job.run.shards) || slash != '/' || !in.eof() ||
            job.run.shards < 1 || job.run.shard < 0 || job.run.shard >= job.run.shards) {
          std::cerr << "tempo-evaluate: --shard: expected K/N with 0 <= K < N, got '" << shard_text
                    << "' (see tempo-evaluate --help)\n";
          return static_cast<int>(tempo::ExitCode::kUsage);
        }
        job.config_file = config_file;
        job.run.out_dir = out;
        tempo::PrintTables(tempo::eval::RunGridStage(job));
        return 0;
      });
}
