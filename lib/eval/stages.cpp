#include "eval/stages.h"

#include "core/atomic_file.h"
#include "core/sha256.h"
#include "eval/offline.h"

namespace tempo::eval {

nlohmann::json RunGridStage(const GridJob& job) {
  std::vector<std::pair<std::string, std::string>> inputs{{"--config", job.config_file}};
  for (const std::string& m : job.model_files) inputs.push_back({"--model", m});
  if (!job.baseline_file.empty()) inputs.push_back({"--baseline", job.baseline_file});
  CheckOutputsAreNoInputs("--out", job.run.out_dir, OutputNames(), inputs);
  const EvaluateConfig config = LoadEvaluateConfig(job.config_file);
  nlohmann::json models_json;
  const std::vector<ModelEntry> models = LoadModels(job.model_files, job.baseline_file, models_json);
  // An ensemble's members are inputs too (the rest were checked before anything was read).
  std::vector<std::pair<std::string, std::string>> members;
  for (const ModelEntry& m : models)
    for (auto& member : model::MemberInputs(m.artifact, "--model")) members.push_back(member);
  if (!members.empty()) CheckOutputsAreNoInputs("--out", job.run.out_dir, OutputNames(), members);
  return EvaluateGrid(config, models, models_json, job.run);
}

nlohmann::json RunOfflineStage(const OfflineJob& job) {
  CheckOutputIsNoInput("--out", job.out, {{"--model", job.model_file}, {"--data", job.data_file}});
  const model::ModelArtifact model = model::ReadModel(job.model_file);
  if (!model.members.empty())
    throw ConfigError(
        job.model_file, "/members",
        "an ensemble runs in the loop only (tempo-run, tempo-evaluate); judge its members offline "
        "one by one");
  const data::Dataset dataset = data::ReadDataset(job.data_file);
  CheckCanCreate(job.out);  // now, not after the predictions
  const OfflineResult result = PredictOffline(model, job.model_file, dataset, job.data_file);
  const nlohmann::json provenance{{"model", job.model_file},
                                  {"model_sha256", Sha256OfFile(job.model_file)},
                                  {"dataset", job.data_file},
                                  {"dataset_sha256", Sha256OfFile(job.data_file)}};
  WritePredictions(job.out, result, dataset, provenance);
  nlohmann::json summary = OfflineSummary(result, dataset);
  summary["out"] = job.out;
  summary["model"] = job.model_file;
  summary["variant"] = model::VariantName(model.spec.variant);
  return summary;
}

}  // namespace tempo::eval
