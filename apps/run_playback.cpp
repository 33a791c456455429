// `tempo-run playback`: demonstrations played back at other speeds, as training data (lib/run/playback.h).
#include <iostream>
#include <memory>

#include "commands.h"
#include "core/cli_checks.h"
#include "run/stages.h"

namespace tempo {

Command AddPlaybackCommand(CLI::App& app, const std::string& config_file) {
  auto job = std::make_shared<run::PlaybackJob>();
  CLI::App* sub = app.add_subcommand(
      "playback",
      "Plays demonstrations back on the replica at other completion times (each task's nearest recorded "
      "time, time-scaled, as tempo-evaluate's baseline), seeded perturbations like the grid's; writes the "
      "playbacks the judge passes as a recording (the command in the primary's place) for tempo-prepare. "
      "Progress on stderr, a JSON summary on stdout.");
  run::PlaybackOptions& o = job->options;
  sub->add_option("--demos", job->demos_file, "the demonstrations (a recording)")->required();
  sub->add_option("--out", job->out, "output recording of the playbacks (HDF5)")->required();
  sub->add_option("--tasks", o.tasks, "tasks (default: every task of --demos)")
      ->delimiter(',')
      ->check(CLI::IsMember({"A", "B", "C"}));
  sub->add_option("--times", o.times_s, "completion times to play at, s")
      ->delimiter(',')
      ->capture_default_str()
      ->check(FiniteRange(0.1, 60.0));
  sub->add_option("--per-time", o.per_time, "playbacks of each task at each time")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  sub->add_option("--seed", o.seed, "seed of the perturbations")
      ->capture_default_str()
      ->check(CLI::Range(0, 2147483647));
  sub->add_flag("--keep-failed", o.keep_failed, "keep the playbacks the judge fails too");
  sub->add_option("--min-per-time", o.min_per_time,
                  "write a task and time only with at least this many kept playbacks (tempo-prepare splits "
                  "each into training and validation)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  sub->add_flag("--quiet", job->quiet, "no progress on stderr");
  return {sub, [job, &config_file] {
            job->config_file = config_file;
            std::cout << run::RunPlaybackStage(*job).dump(2) << "\n";
            return 0;
          }};
}

}  // namespace tempo
