// tempo-evaluate's subcommands: `merge` combines the shards of one grid (lib/eval/grid_io.h), `judge` gives
// the letter judge's verdict on every group of recordings (lib/eval/judge_files.h), `offline` runs a model
// teacher-forced on a dataset's validation split (lib/eval/offline.h).
#include <iostream>
#include <memory>

#include "commands.h"
#include "core/atomic_file.h"
#include "core/cli_checks.h"
#include "core/version.h"
#include "eval/grid.h"
#include "eval/grid_io.h"
#include "eval/judge_files.h"
#include "eval/stages.h"
#include "record/record_config.h"

namespace tempo {

void PrintTables(const nlohmann::json& aggregate) {
  if (!aggregate.is_null())
    std::cout << eval::TableMarkdown(aggregate) << "\n" << eval::CompletionMarkdown(aggregate);
}

Command AddMergeCommand(CLI::App& app) {
  struct Merge {
    std::string out;
    std::vector<std::string> parts;
  };
  auto m = std::make_shared<Merge>();
  CLI::App* sub = app.add_subcommand("merge", "combines the --out directories of the shards of one grid");
  sub->add_option("--out", m->out, "output directory")->required();
  sub->add_option("parts", m->parts, "the shards' output directories")
      ->required()
      ->check(CLI::ExistingDirectory);
  return {sub, [m] {
            std::vector<std::pair<std::string, std::string>> inputs_named;
            for (const std::string& p : m->parts) inputs_named.push_back({"parts", p});
            CheckOutputIsNoInput("--out", m->out, inputs_named);
            PrintTables(eval::MergeShards(m->parts, m->out));
            return 0;
          }};
}

Command AddJudgeCommand(CLI::App& app) {
  struct Judging {
    std::vector<std::string> files;
    std::string config = DataDir() + "/configs/record.json", task;
    double commanded_time_s = 0.0;
  };
  auto j = std::make_shared<Judging>();
  CLI::App* sub = app.add_subcommand(
      "judge",
      "judges every demonstration or rollout of recordings (tempo-record, tempo-record import, tempo-run, a "
      "grid's rollouts/): one JSON verdict per group on stdout, a count on stderr");
  sub->add_option("files", j->files, "recordings (HDF5)")->required();
  sub->add_option("--task", j->task, "judge against this letter (default: each group's task)")
      ->check(CLI::IsMember({"A", "B", "C"}));
  sub->add_option("--time", j->commanded_time_s,
                  "the completion-time command, s (default: each group's commanded_time_s)")
      ->check(FiniteRange(1e-3, 1e4));
  sub->add_option("--config", j->config,
                  "record config whose judge settings and letters apply (schemas/record.schema.json)")
      ->capture_default_str();
  return {sub, [j, sub] {
            const record::RecordConfig record = record::LoadRecordConfig(j->config);
            eval::JudgeFilesOptions options;
            if (!j->task.empty()) options.task = j->task;
            if (sub->count("--time") > 0) options.commanded_time_s = j->commanded_time_s;
            size_t passed = 0;
            const auto judged = eval::JudgeFiles(j->files, judge::Judge(record.judge), options);
            for (const eval::JudgedGroup& g : judged) {
              std::cout << eval::JudgedGroupToJson(g).dump() << "\n";
              passed += g.verdict.success;
            }
            std::cerr << "tempo-evaluate judge: " << passed << " of " << judged.size() << " pass\n";
            return 0;
          }};
}

Command AddOfflineCommand(CLI::App& app) {
  auto job = std::make_shared<eval::OfflineJob>();
  CLI::App* sub = app.add_subcommand("offline", "teacher-forced predictions on a dataset's validation split");
  sub->add_option("--model", job->model_file, "model artifact (model.h5 from tempo-train)")->required();
  sub->add_option("--data", job->data_file, "prepared dataset (HDF5, from tempo-prepare)")->required();
  sub->add_option("--out", job->out, "output predictions (HDF5)")->required();
  return {sub, [job] {
            std::cout << eval::RunOfflineStage(*job).dump(2) << "\n";
            return 0;
          }};
}

}  // namespace tempo
