// tempo-evaluate: the paper's experiment (lib/eval/grid.h): the trial grid of every model, the success table
// (Table II layout), completion time against command; `merge` combines shards; `offline` runs a model
// teacher-forced on a dataset's validation split (lib/eval/offline.h).
#include <CLI/CLI.hpp>
#include <chrono>
#include <filesystem>
#include <functional>
#include <iostream>

#include "core/atomic_file.h"
#include "core/progress.h"
#include "core/sha256.h"
#include "core/tool_main.h"
#include "core/version.h"
#include "eval/grid.h"
#include "eval/offline.h"

namespace {

namespace fs = std::filesystem;

// Aggregates first (a grid with missing trials is refused before anything is written), then writes.
void WriteResults(const std::string& dir, const tempo::eval::EvaluateConfig& config, const nlohmann::json& models,
                  const nlohmann::json& trials, const std::string& shard, const std::string& where,
                  const std::function<void()>& before_writing = nullptr) {
  const bool complete = shard == "complete";
  const nlohmann::json aggregate = complete ? tempo::eval::Aggregate(config, models, trials, where) : nlohmann::json();
  fs::create_directories(dir);
  if (before_writing) before_writing();
  tempo::WriteTextFileAtomically(dir + "/trials.json",
                                 nlohmann::json{{"tool", tempo::ToolVersion()}, {"config", tempo::eval::EvaluateConfigToJson(config)},
                                                {"models", models}, {"shard", shard}, {"trials", trials}}.dump(1) + "\n");
  if (!complete) return;
  tempo::WriteTextFileAtomically(dir + "/summary.json", aggregate.dump(2) + "\n");
  tempo::WriteTextFileAtomically(dir + "/table.md", tempo::eval::TableMarkdown(aggregate));
  tempo::WriteTextFileAtomically(dir + "/table.csv", tempo::eval::TableCsv(aggregate));
  tempo::WriteTextFileAtomically(dir + "/completion.md", tempo::eval::CompletionMarkdown(aggregate));
  std::cout << tempo::eval::TableMarkdown(aggregate) << "\n" << tempo::eval::CompletionMarkdown(aggregate);
}

}  // namespace

int main(int argc, char** argv) {
  std::string config_file = tempo::DataDir() + "/configs/evaluate.json", out, shard_text = "0/1";
  std::vector<std::string> model_files, parts;
  std::string offline_model, data_file, offline_out, baseline_file;
  bool quiet = false;
  CLI::App *offline = nullptr, *merge = nullptr;
  return tempo::ToolMain(
      argc, argv, "tempo-evaluate",
      "Evaluates trained models. Without a subcommand: the config's trial grid (default: A, B, C x 2..10 s x 5 trials, "
      "plus 1, 11, 12 s) for every --model, autonomously and judged; writes trials.json, summary.json, table.md/.csv "
      "(Table II layout) and completion.md to --out, and the first trial of every condition under rollouts/. "
      "`merge` combines the outputs of --shard runs. `offline`: teacher-forced predictions on a dataset's validation "
      "split with the per-joint RMSE.",
      [&](CLI::App& app) {
        app.add_option("--config", config_file, "evaluate config (schemas/evaluate.schema.json)")->capture_default_str();
        app.add_option("--model", model_files, "model artifacts (model.h5), one or more");
        app.add_option("--out", out, "output directory");
        app.add_option("--baseline", baseline_file,
                       "also evaluate the baseline without learning: these demonstrations (a recording) played back, "
                       "the nearest recorded completion time time-scaled to the command");
        app.add_option("--shard", shard_text, "run part K of N of the grid (K/N, K from 0), then `merge` the parts")
            ->capture_default_str();
        app.add_flag("--quiet", quiet, "no progress on stderr");
        merge = app.add_subcommand("merge", "combines the --out directories of the shards of one grid");
        merge->add_option("--out", out, "output directory")->required();
        merge->add_option("parts", parts, "the shards' output directories")->required()->check(CLI::ExistingDirectory);
        offline = app.add_subcommand("offline", "teacher-forced predictions on a dataset's validation split");
        offline->add_option("--model", offline_model, "model artifact (model.h5 from tempo-train)")->required();
        offline->add_option("--data", data_file, "prepared dataset (HDF5, from tempo-prepare)")->required();
        offline->add_option("--out", offline_out, "output predictions (HDF5)")->required();
      },
      [&] {
        if (offline->parsed()) {
          const tempo::model::ModelArtifact model = tempo::model::ReadModel(offline_model);
          const tempo::data::Dataset dataset = tempo::data::ReadDataset(data_file);
          const tempo::eval::OfflineResult result = tempo::eval::PredictOffline(model, offline_model, dataset, data_file);
          const nlohmann::json provenance{{"model", offline_model}, {"model_sha256", tempo::Sha256OfFile(offline_model)},
                                          {"dataset", data_file}, {"dataset_sha256", tempo::Sha256OfFile(data_file)}};
          tempo::eval::WritePredictions(offline_out, result, dataset, provenance);
          nlohmann::json summary = tempo::eval::OfflineSummary(result, dataset);
          summary["out"] = offline_out;
          summary["model"] = offline_model;
          summary["variant"] = tempo::model::VariantName(model.spec.variant);
          std::cout << summary.dump(2) << "\n";
          return 0;
        }
        if (merge->parsed()) {
          nlohmann::json first, trials = nlohmann::json::array();
          // Parts made on different machines name the same model by different paths: compare what they are.
          auto identity = [](const nlohmann::json& models) {
            nlohmann::json id = nlohmann::json::array();
            for (const auto& m : models) id.push_back({m.at("label"), m.at("variant"), m.at("sha256")});
            return id;
          };
          for (const std::string& part : parts) {
            const std::string file = part + "/trials.json";
            const nlohmann::json j = tempo::JsonReader::ParseFile(file);
            if (!j.contains("config") || !j.contains("models") || !j.contains("trials"))
              throw tempo::DataError(file, "/", "not the trials.json of tempo-evaluate");
            if (first.is_null()) {
              first = j;
            } else if (j["config"] != first["config"]) {
              throw tempo::DataError(file, "/config", "another grid than " + parts.front() + "'s");
            } else if (identity(j["models"]) != identity(first["models"])) {
              throw tempo::DataError(file, "/models", "other models than " + parts.front() + "'s");
            }
            for (const auto& t : j["trials"]) trials.push_back(t);
          }
          auto copy_rollouts = [&] {
            for (const std::string& part : parts)
              if (fs::exists(part + "/rollouts"))
                fs::copy(part + "/rollouts", out + "/rollouts", fs::copy_options::recursive | fs::copy_options::overwrite_existing);
          };
          const tempo::eval::EvaluateConfig config = tempo::eval::ReadEvaluateConfig(tempo::JsonReader(first["config"], parts.front() + "/trials.json", "/config"));
          std::sort(trials.begin(), trials.end(), [](const auto& a, const auto& b) { return a["index"] < b["index"]; });
          WriteResults(out, config, first["models"], trials, "complete", "the parts " + parts.front() + " ...", copy_rollouts);
          return 0;
        }
        if ((model_files.empty() && baseline_file.empty()) || out.empty()) {
          std::cerr << "tempo-evaluate: --model (or --baseline) and --out are required (see tempo-evaluate --help)\n";
          return static_cast<int>(tempo::ExitCode::kUsage);
        }
        int shard = 0, shards = 1;
        char slash = 0;
        std::istringstream in(shard_text);
        if (!(in >> shard >> slash >> shards) || slash != '/' || !in.eof() || shards < 1 || shard < 0 || shard >= shards) {
          std::cerr << "tempo-evaluate: --shard: expected K/N with 0 <= K < N, got '" << shard_text << "'\n";
          return static_cast<int>(tempo::ExitCode::kUsage);
        }
        const tempo::eval::EvaluateConfig config = tempo::eval::LoadEvaluateConfig(config_file);
        std::vector<tempo::eval::ModelEntry> models;
        nlohmann::json model_json = nlohmann::json::array();
        for (const std::string& f : model_files) {
          tempo::eval::ModelEntry e;
          e.file = f;
          e.artifact = tempo::model::ReadModel(f);
          e.label = tempo::model::VariantName(e.artifact.spec.variant);
          e.sha256 = tempo::Sha256OfFile(f);
          int same = 0;
          for (const auto& m : models) same += m.label.rfind(e.label, 0) == 0;
          if (same > 0) e.label += "#" + std::to_string(same + 1);
          model_json.push_back({{"label", e.label}, {"file", f}, {"variant", tempo::model::VariantName(e.artifact.spec.variant)},
                                {"sha256", e.sha256}, {"trained_times", e.artifact.trained_times}});
          models.push_back(std::move(e));
        }
        if (!baseline_file.empty()) {
          tempo::eval::ModelEntry e = tempo::eval::BaselineEntry(baseline_file);
          e.sha256 = tempo::Sha256OfFile(baseline_file);
          model_json.push_back({{"label", e.label}, {"file", baseline_file}, {"variant", "baseline"},
                                {"sha256", e.sha256}, {"trained_times", e.artifact.trained_times}});
          models.push_back(std::move(e));
        }
        // A killed run resumes: the trials in --out's trials.json of the same grid, models and shard are kept.
        const std::string shard_label = shards == 1 ? "complete" : shard_text;
        nlohmann::json finished = nlohmann::json::array();
        const std::string previous = out + "/trials.json";
        if (fs::exists(previous)) {
          const nlohmann::json j = tempo::JsonReader::ParseFile(previous);
          std::string shard_of;
          if (const auto it = j.find("shard"); it != j.end() && it->is_string()) shard_of = *it->get_ptr<const std::string*>();
          if (j.value("config", nlohmann::json()) != tempo::eval::EvaluateConfigToJson(config) || j.value("models", nlohmann::json()) != model_json ||
              (shard_of != shard_label && shard_of != shard_label + " (partial)"))
            throw tempo::DataError(previous, "/config", "--out holds the trials of another grid, other models or another shard; "
                                                        "choose another --out or remove it");
          finished = j.value("trials", nlohmann::json::array());
        }
        const size_t total = tempo::eval::ExpandTrials(config, models.size()).size();
        tempo::Progress progress("tempo-evaluate", static_cast<long>((total + static_cast<size_t>(shards) - 1 - static_cast<size_t>(shard)) / static_cast<size_t>(shards)), quiet);
        auto last_save = std::chrono::steady_clock::now();
        const nlohmann::json trials = tempo::eval::RunTrials(
            config, models, shard, shards, out, finished, [&](size_t done, size_t, const nlohmann::json& so_far) {
              progress.Update(static_cast<long>(done));
              if (std::chrono::steady_clock::now() - last_save > std::chrono::seconds(5)) {
                WriteResults(out, config, model_json, so_far, shard_label + " (partial)", out);
                last_save = std::chrono::steady_clock::now();
              }
            });
        progress.Finish();
        WriteResults(out, config, model_json, trials, shard_label, out);
        return 0;
      });
}
