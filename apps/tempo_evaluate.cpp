// tempo-evaluate: checks of trained models. `offline` runs a model teacher-forced on a dataset's validation
// split (lib/eval/offline.h).
#include <CLI/CLI.hpp>
#include <iostream>

#include "core/sha256.h"
#include "core/tool_main.h"
#include "eval/offline.h"

int main(int argc, char** argv) {
  std::string model_file, data_file, out;
  CLI::App* offline = nullptr;
  return tempo::ToolMain(
      argc, argv, "tempo-evaluate",
      "Evaluates trained models. `offline`: the model's teacher-forced predictions of the primary's response on "
      "the validation split of a dataset, with the per-joint RMSE of angle, velocity and torque (HDF5 and a JSON "
      "summary on stdout).",
      [&](CLI::App& app) {
        app.require_subcommand(1);
        offline = app.add_subcommand("offline", "teacher-forced predictions on a dataset's validation split");
        offline->add_option("--model", model_file, "model artifact (model.h5 from tempo-train)")->required();
        offline->add_option("--data", data_file, "prepared dataset (HDF5, from tempo-prepare)")->required();
        offline->add_option("--out", out, "output predictions (HDF5)")->required();
      },
      [&] {
        const tempo::model::ModelArtifact model = tempo::model::ReadModel(model_file);
        const tempo::data::Dataset dataset = tempo::data::ReadDataset(data_file);
        const tempo::eval::OfflineResult result = tempo::eval::PredictOffline(model, model_file, dataset, data_file);
        const nlohmann::json provenance{{"model", model_file}, {"model_sha256", tempo::Sha256OfFile(model_file)},
                                        {"dataset", data_file}, {"dataset_sha256", tempo::Sha256OfFile(data_file)}};
        tempo::eval::WritePredictions(out, result, dataset, provenance);
        nlohmann::json summary = tempo::eval::OfflineSummary(result, dataset);
        summary["out"] = out;
        summary["model"] = model_file;
        summary["variant"] = tempo::model::VariantName(model.spec.variant);
        std::cout << summary.dump(2) << "\n";
        return 0;
      });
}
