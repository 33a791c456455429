// tempo-run: the replica writes one letter autonomously with a trained model in the loop (lib/run/rollout.h);
// `tempo-run playback`: demonstrations played back at other speeds, as training data (lib/run/playback.h);
// `tempo-run correct`: the record grid with the model in the loop and the operator on the primary
// (lib/run/corrected.h).
#include <CLI/CLI.hpp>
#include <iostream>

#include "core/cli_checks.h"
#include "core/tool_main.h"
#include "core/version.h"
#include "run/stages.h"

int main(int argc, char** argv) {
  std::string config_file = tempo::DataDir() + "/configs/run.json", model_file, task, out;
  double commanded_time_s = 0.0;
  tempo::run::RolloutOptions options;
  CLI::App* playback = nullptr;
  std::string demos_file;
  tempo::run::PlaybackOptions playback_options;
  CLI::App* correct = nullptr;
  std::string correct_model, record_file;
  tempo::run::CorrectionOptions correct_options;
  bool quiet = false;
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
        app.add_option("--model", model_file,
                       "model artifact (model.h5 from tempo-train) or a manifest (.json, schemas/model.md: "
                       "an ensemble, a time map); required");
        app.add_option("--task", task, "letter to write; required")->check(CLI::IsMember({"A", "B", "C"}));
        app.add_option("--time", commanded_time_s,
                       "completion-time command, s (judged at it; a time map tells the model the command "
                       "that writes it); required")
            ->check(tempo::FiniteRange(0.1, 60.0));
        app.add_option("--out", out, "output rollout (HDF5, recording layout); required");
        app.add_flag("--realtime", options.realtime,
                     "pace the loop by the wall clock and report its latency");
        app.add_option("--seed", options.perturbation.seed, "seed of the sensor noise")
            ->capture_default_str()
            ->check(CLI::Range(0.0, 9007199254740992.0));  // 2^53: a JSON number holds it exactly
        playback = app.add_subcommand(
            "playback",
            "Plays demonstrations back on the replica at other completion times (each task's nearest "
            "recorded "
            "time, time-scaled, as tempo-evaluate's baseline), seeded perturbations like the grid's; writes "
            "the playbacks the judge passes as a recording (the command in the primary's place) for "
            "tempo-prepare. Progress on stderr, a JSON summary on stdout.");
        playback->add_option("--demos", demos_file, "the demonstrations (a recording)")->required();
        playback->add_option("--out", out, "output recording of the playbacks (HDF5)")->required();
        playback->add_option("--tasks", playback_options.tasks, "tasks (default: every task of --demos)")
            ->delimiter(',')
            ->check(CLI::IsMember({"A", "B", "C"}));
        playback->add_option("--times", playback_options.times_s, "completion times to play at, s")
            ->delimiter(',')
            ->capture_default_str()
            ->check(tempo::FiniteRange(0.1, 60.0));
        playback->add_option("--per-time", playback_options.per_time, "playbacks of each task at each time")
            ->capture_default_str()
            ->check(CLI::Range(1, 1000));
        playback->add_option("--seed", playback_options.seed, "seed of the perturbations")
            ->capture_default_str()
            ->check(CLI::Range(0, 2147483647));
        playback->add_flag("--keep-failed", playback_options.keep_failed,
                           "keep the playbacks the judge fails too");
        playback
            ->add_option("--min-per-time", playback_options.min_per_time,
                         "write a task and time only with at least this many kept playbacks (tempo-prepare "
                         "splits each into training and validation)")
            ->capture_default_str()
            ->check(CLI::Range(1, 1000));
        playback->add_flag("--quiet", quiet, "no progress on stderr");
        correct = app.add_subcommand(
            "correct",
            "Records the record config's grid again with the model in the loop: the simulated operator "
            "writes on the primary while the replica tracks --share of the model's command and the rest of "
            "the primary's response (DAgger with the operator as the expert; lib/run/corrected.h). Every "
            "demonstration is written, as a recording tempo-prepare takes beside the demonstrations. "
            "Progress on stderr, a JSON summary on stdout.");
        correct
            ->add_option("--model", correct_model,
                         "model artifact (model.h5 from tempo-train) or an ensemble manifest (.json)")
            ->required();
        correct->add_option("--out", out, "output recording (HDF5)")->required();
        correct->add_option("--record", record_file,
                            "record config of the grid, operator and simulator (default: the run config's)");
        correct
            ->add_option("--share", correct_options.model_share, "the model's share of the replica's command")
            ->capture_default_str()
            ->check(tempo::FiniteRange(0.0, 1.0));
        correct
            ->add_option("--seed", correct_options.seed,
                         "seed of the demonstrations (default: the record config's)")
            ->check(CLI::Range(0, 2147483647));
        correct
            ->add_option("--lead", correct_options.lead_s,
                         "the model starts this long before the operator, s")
            ->capture_default_str()
            ->check(tempo::FiniteRange(0.0, 10.0));
        correct->add_flag("--quiet", quiet, "no progress on stderr");
        for (CLI::App* sub : {playback, correct})
          sub->callback([&app, sub] {
            for (const char* o : {"--model", "--task", "--time", "--seed", "--realtime"})
              if (app.count(o) > 0)
                throw CLI::ValidationError(
                    o, "is the rollout's; " + sub->get_name() + " takes no " + std::string(o) + " before it");
          });
      },
      [&] {
        nlohmann::json summary;
        if (playback->parsed()) {
          summary = tempo::run::RunPlaybackStage({config_file, demos_file, out, playback_options, quiet});
        } else if (correct->parsed()) {
          summary = tempo::run::RunCorrectionStage(
              {config_file, correct_model, record_file, out, correct_options, quiet});
        } else {
          for (const auto& [name, missing] :
               {std::pair{"--model", model_file.empty()}, std::pair{"--task", task.empty()},
                std::pair{"--time", commanded_time_s == 0.0}, std::pair{"--out", out.empty()}})
            if (missing) {
              std::cerr << "tempo-run: " << name << " is required (see tempo-run --help)\n";
              return static_cast<int>(tempo::ExitCode::kUsage);
            }
          // A rollout that ended early prints its summary before its error (the file is written).
          try {
            summary =
                tempo::run::RunRolloutStage({config_file, model_file, task, commanded_time_s, out, options});
          } catch (const tempo::run::RolloutEndedEarly& e) {
            std::cout << e.summary.dump(2) << "\n";
            throw;
          }
        }
        std::cout << summary.dump(2) << "\n";
        return 0;
      });
}
