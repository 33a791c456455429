// tempo-run: the replica writes one letter autonomously with a trained model in the loop (lib/run/rollout.h).
#include <CLI/CLI.hpp>
#include <iostream>

#include "core/atomic_file.h"
#include "core/cli_checks.h"
#include "core/sha256.h"
#include "core/tool_main.h"
#include "core/version.h"
#include "run/rollout.h"

int main(int argc, char** argv) {
  std::string config_file = tempo::DataDir() + "/configs/run.json", model_file, task, out;
  double time_s = 0.0;
  tempo::run::RolloutOptions options;
  return tempo::ToolMain(
      argc, argv, "tempo-run",
      "Runs the replica autonomously: the model predicts the primary's response from the replica's, the "
      "completion-"
      "time command and the task, and its prediction commands the replica's four-channel controller. The "
      "same plant, "
      "paper and sensors as the demonstrations. Writes the rollout in the recording layout and prints a JSON "
      "summary "
      "(the judge's verdict, completion time, any safe hold).",
      [&](CLI::App& app) {
        app.add_option("--config", config_file, "run config (schemas/run.schema.json)")
            ->capture_default_str();
        app.add_option("--model", model_file, "model artifact (model.h5 from tempo-train)")->required();
        app.add_option("--task", task, "letter to write")->required()->check(CLI::IsMember({"A", "B", "C"}));
        app.add_option("--time", time_s, "completion-time command, s")
            ->required()
            ->check(tempo::FiniteRange(0.1, 60.0));
        app.add_option("--out", out, "output rollout (HDF5, recording layout)")->required();
        app.add_flag("--realtime", options.realtime,
                     "pace the loop by the wall clock and report its latency");
        app.add_option("--seed", options.perturbation.seed, "seed of the sensor noise")
            ->capture_default_str()
            ->check(CLI::Range(0.0, 9007199254740992.0));  // 2^53: a JSON number holds it exactly
      },
      [&] {
        const tempo::run::RunConfig config = tempo::run::LoadRunConfig(config_file);
        const tempo::model::ModelArtifact model = tempo::model::ReadModel(model_file);
        tempo::CheckCanCreate(out);
        tempo::run::RolloutResult r = tempo::run::Rollout(model, model_file, config, task, time_s, options);
        nlohmann::json summary = tempo::run::RolloutSummary(r);
        summary["out"] = out;
        summary["model"] = model_file;
        tempo::data::Recording rec;
        rec.rate_hz = config.record.sim.rates.control_hz;
        rec.source = "rollout";
        rec.config_json = nlohmann::json{
            {"tool", "tempo-run"},
            {"config_file", config_file},
            {"config", tempo::run::RunConfigToJson(config)},
            {"record_config", tempo::record::RecordConfigToJson(config.record)},
            {"task", task},
            {"time_s", time_s},
            {"seed", options.perturbation.seed},
            {"realtime", options.realtime},
            {"summary",
             summary}}.dump();
        // The files the rollout read: the model, the run config, and the robot and letter files its record
        // config names (whose values are in record_config).
        rec.inputs = {model_file + " " + tempo::Sha256OfFile(model_file),
                      config_file + " " + tempo::Sha256OfFile(config_file)};
        for (const std::string& named : tempo::run::NamedFiles(config, {task}))
          rec.inputs.push_back(named + " " + tempo::Sha256OfFile(tempo::ResolveDataPath(named)));
        rec.demos.push_back(std::move(r.log));
        tempo::data::WriteRecording(out, rec);
        std::cout << summary.dump(2) << "\n";
        return 0;
      });
}
