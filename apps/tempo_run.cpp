// tempo-run: the replica writes one letter autonomously with a trained model in the loop (lib/run/rollout.h);
// `tempo-run playback`: demonstrations played back at other speeds, as training data (lib/run/playback.h);
// `tempo-run correct`: the record grid with the model in the loop and the operator on the primary
// (lib/run/corrected.h).
#include <CLI/CLI.hpp>
#include <iostream>
#include <vector>

#include "commands.h"
#include "core/cli_checks.h"
#include "core/tool_main.h"
#include "core/version.h"
#include "run/stages.h"

int main(int argc, char** argv) {
  std::string config_file = tempo::DataDir() + "/configs/run.json";
  tempo::run::RolloutJob job;
  std::vector<tempo::Command> commands;
  return tempo::ToolMain(
      argc, argv, "tempo-run",
      "Runs the replica autonomously: the model predicts the primary's response from the replica's, the "
      "completion-time command and the task, and its prediction commands the replica's four-channel "
      "controller. The same plant, paper and sensors as the demonstrations. Writes the rollout in the "
      "recording layout and prints a JSON summary (the judge's verdict, completion time, any safe hold).",
      [&](CLI::App& app) {
        app.add_option("--config", config_file, "run config (schemas/run.schema.json)")
            ->capture_default_str();
        app.add_option("--model", job.model_file,
                       "model artifact (model.h5 from tempo-train) or a manifest (.json, schemas/model.md: "
                       "an ensemble, a time map); required");
        app.add_option("--task", job.task, "letter to write; required")
            ->check(CLI::IsMember({"A", "B", "C"}));
        app.add_option("--time", job.commanded_time_s,
                       "completion-time command, s (judged at it; a time map tells the model the command "
                       "that writes it); required")
            ->check(tempo::FiniteRange(0.1, 60.0));
        app.add_option("--out", job.out, "output rollout (HDF5, recording layout); required");
        app.add_flag("--realtime", job.options.realtime,
                     "pace the loop by the wall clock and report its latency");
        app.add_option("--seed", job.options.perturbation.seed, "seed of the sensor noise")
            ->capture_default_str()
            ->check(CLI::Range(0.0, 9007199254740992.0));  // 2^53: a JSON number holds it exactly
        commands = {tempo::AddPlaybackCommand(app, config_file), tempo::AddCorrectCommand(app, config_file)};
        for (const tempo::Command& c : commands)
          c.sub->callback([&app, sub = c.sub] {
            for (const char* o : {"--model", "--task", "--time", "--seed", "--realtime"})
              if (app.count(o) > 0)
                throw CLI::ValidationError(
                    o, "is the rollout's; " + sub->get_name() + " takes no " + std::string(o) + " before it");
          });
      },
      [&] {
        for (const tempo::Command& c : commands)
          if (c.sub->parsed()) return c.run();
        for (const auto& [name, missing] :
             {std::pair{"--model", job.model_file.empty()}, std::pair{"--task", job.task.empty()},
              std::pair{"--time", job.commanded_time_s == 0.0}, std::pair{"--out", job.out.empty()}})
          if (missing) {
            std::cerr << "tempo-run: " << name << " is required (see tempo-run --help)\n";
            return static_cast<int>(tempo::ExitCode::kUsage);
          }
        job.config_file = config_file;
        try {  // a rollout that ended early prints its summary before its error (the file is written)
          std::cout << tempo::run::RunRolloutStage(job).dump(2) << "\n";
        } catch (const tempo::run::RolloutEndedEarly& e) {
          std::cout << e.summary.dump(2) << "\n";
          throw;
        }
        return 0;
      });
}
