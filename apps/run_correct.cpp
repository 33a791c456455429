// `tempo-run correct`: the record grid with the model in the loop and the operator on the primary
// (lib/run/corrected.h).
#include <iostream>
#include <memory>

#include "commands.h"
#include "core/cli_checks.h"
#include "run/stages.h"

namespace tempo {

Command AddCorrectCommand(CLI::App& app, const std::string& config_file) {
  auto job = std::make_shared<run::CorrectionJob>();
  CLI::App* sub = app.add_subcommand(
      "correct",
      "Records the record config's grid again with the model in the loop: the simulated operator writes on "
      "the primary while the replica tracks --share of the model's command and the rest of the primary's "
      "response (DAgger with the operator as the expert; lib/run/corrected.h). Every demonstration is "
      "written, as a recording tempo-prepare takes beside the demonstrations. Progress on stderr, a JSON "
      "summary on stdout.");
  run::CorrectionOptions& o = job->options;
  sub->add_option("--model", job->model_file,
                  "model artifact (model.h5 from tempo-train) or an ensemble manifest (.json)")
      ->required();
  sub->add_option("--out", job->out, "output recording (HDF5)")->required();
  sub->add_option("--record", job->record_file,
                  "record config of the grid, operator and simulator (default: the run config's)");
  sub->add_option("--share", o.model_share, "the model's share of the replica's command")
      ->capture_default_str()
      ->check(FiniteRange(0.0, 1.0));
  sub->add_option("--seed", o.seed, "seed of the demonstrations (default: the record config's)")
      ->check(CLI::Range(0, 2147483647));
  sub->add_option("--lead", o.lead_s, "the model starts this long before the operator, s")
      ->capture_default_str()
      ->check(FiniteRange(0.0, 10.0));
  sub->add_flag("--quiet", job->quiet, "no progress on stderr");
  return {sub, [job, &config_file] {
            job->config_file = config_file;
            std::cout << run::RunCorrectionStage(*job).dump(2) << "\n";
            return 0;
          }};
}

}  // namespace tempo
