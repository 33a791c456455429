// tempo-evaluate: the paper's experiment (lib/eval/grid.h): the trial grid of every model, the success table
// (Table II layout), completion time against command; `merge` combines shards; `offline` runs a model
// teacher-forced on a dataset's validation split (lib/eval/offline.h).
#include <CLI/CLI.hpp>
#include <iostream>
#include <sstream>

#include "core/atomic_file.h"
#include "core/cli_checks.h"
#include "core/tool_main.h"
#include "core/version.h"
#include "eval/grid_io.h"
#include "eval/judge_files.h"
#include "eval/stages.h"
#include "record/record_config.h"

namespace {

void PrintTables(const nlohmann::json& aggregate) {
  if (!aggregate.is_null())
    std::cout << tempo::eval::TableMarkdown(aggregate) << "\n" << tempo::eval::CompletionMarkdown(aggregate);
}

}  // namespace

int main(int argc, char** argv) {
  std::string config_file = tempo::DataDir() + "/configs/evaluate.json", out, shard_text = "0/1";
  std::vector<std::string> model_files, parts;
  std::string offline_model, data_file, offline_out, baseline_file;
  bool quiet = false;
  int jobs = 0;
  double save_every_s = 5.0;
  std::vector<std::string> judge_files;
  std::string judge_config = tempo::DataDir() + "/configs/record.json", judge_task;
  double judge_time_s = 0.0;
  CLI::App *offline = nullptr, *merge = nullptr, *judge = nullptr;
  return tempo::ToolMain(
      argc, argv, "tempo-evaluate",
      "Evaluates trained models. Without a subcommand: the config's trial grid (default: A, B, C x 2..10 s x "
      "5 trials, "
      "plus 1, 11, 12 s) for every --model, autonomously and judged; writes trials.json, summary.json, "
      "table.md/.csv "
      "(Table II layout) and completion.md to --out, and the first trial of every condition under rollouts/. "
      "`merge` combines the outputs of --shard runs. `offline`: teacher-forced predictions on a dataset's "
      "validation "
      "split with the per-joint RMSE. `judge`: the letter judge's verdict on every group of recordings.",
      [&](CLI::App& app) {
        app.add_option("--config", config_file, "evaluate config (schemas/evaluate.schema.json)")
            ->capture_default_str();
        app.add_option("--model", model_files,
                       "model artifacts (model.h5) or manifests (.json, schemas/model.md: ensembles, time "
                       "maps), one or more");
        app.add_option("--out", out, "output directory");
        app.add_option(
            "--baseline", baseline_file,
            "also evaluate the baseline without learning: these demonstrations (a recording) played back, "
            "the nearest recorded completion time time-scaled to the command");
        app.add_option("--shard", shard_text,
                       "run part K of N of the grid (K/N, K from 0), then `merge` the parts")
            ->capture_default_str();
        app.add_flag("--quiet", quiet, "no progress on stderr");
        app.add_option("--jobs", jobs, "threads running trials (0: one per hardware thread); same results")
            ->check(CLI::Range(0, 1024))
            ->capture_default_str();
        app.add_option("--save-every", save_every_s,
                       "seconds between saves of the finished trials to --out/trials.json (a rerun resumes)")
            ->check(tempo::FiniteRange(0.0, 1e6))
            ->capture_default_str();
        merge = app.add_subcommand("merge", "combines the --out directories of the shards of one grid");
        merge->add_option("--out", out, "output directory")->required();
        merge->add_option("parts", parts, "the shards' output directories")
            ->required()
            ->check(CLI::ExistingDirectory);
        judge = app.add_subcommand(
            "judge",
            "judges every demonstration or rollout of recordings (tempo-record, tempo-record import, "
            "tempo-run, a grid's rollouts/): one JSON verdict per group on stdout, a count on stderr");
        judge->add_option("files", judge_files, "recordings (HDF5)")->required();
        judge->add_option("--task", judge_task, "judge against this letter (default: each group's task)")
            ->check(CLI::IsMember({"A", "B", "C"}));
        judge
            ->add_option("--time", judge_time_s,
                         "the completion-time command, s (default: each group's commanded_time_s)")
            ->check(tempo::FiniteRange(1e-3, 1e4));
        judge
            ->add_option("--config", judge_config,
                         "record config whose judge settings and letters apply (schemas/record.schema.json)")
            ->capture_default_str();
        offline = app.add_subcommand("offline", "teacher-forced predictions on a dataset's validation split");
        offline->add_option("--model", offline_model, "model artifact (model.h5 from tempo-train)")
            ->required();
        offline->add_option("--data", data_file, "prepared dataset (HDF5, from tempo-prepare)")->required();
        offline->add_option("--out", offline_out, "output predictions (HDF5)")->required();
      },
      [&] {
        if (offline->parsed()) {
          std::cout << tempo::eval::RunOfflineStage({offline_model, data_file, offline_out}).dump(2) << "\n";
          return 0;
        }
        if (judge->parsed()) {
          const tempo::record::RecordConfig record = tempo::record::LoadRecordConfig(judge_config);
          tempo::eval::JudgeFilesOptions options;
          if (!judge_task.empty()) options.task = judge_task;
          if (judge->count("--time") > 0) options.commanded_time_s = judge_time_s;
          const std::vector<tempo::eval::JudgedGroup> judged =
              tempo::eval::JudgeFiles(judge_files, tempo::judge::Judge(record.judge), options);
          size_t passed = 0;
          for (const auto& g : judged) {
            std::cout << tempo::eval::JudgedGroupToJson(g).dump() << "\n";
            passed += g.verdict.success;
          }
          std::cerr << "tempo-evaluate judge: " << passed << " of " << judged.size() << " pass\n";
          return 0;
        }
        if (merge->parsed()) {
          std::vector<std::pair<std::string, std::string>> inputs_named;
          for (const std::string& p : parts) inputs_named.push_back({"parts", p});
          tempo::CheckOutputIsNoInput("--out", out, inputs_named);
          PrintTables(tempo::eval::MergeShards(parts, out));
          return 0;
        }
        if ((model_files.empty() && baseline_file.empty()) || out.empty()) {
          std::cerr << "tempo-evaluate: --model (or --baseline) and --out are required (see tempo-evaluate "
                       "--help)\n";
          return static_cast<int>(tempo::ExitCode::kUsage);
        }
        int shard = 0, shards = 1;
        char slash = 0;
        std::istringstream in(shard_text);
        if (!(in >> shard >> slash >> shards) || slash != '/' || !in.eof() || shards < 1 || shard < 0 ||
            shard >= shards) {
          std::cerr << "tempo-evaluate: --shard: expected K/N with 0 <= K < N, got '" << shard_text
                    << "' (see tempo-evaluate --help)\n";
          return static_cast<int>(tempo::ExitCode::kUsage);
        }
        PrintTables(tempo::eval::RunGridStage(
            {config_file, model_files, baseline_file, {out, shard, shards, quiet, jobs, save_every_s}}));
        return 0;
      });
}
