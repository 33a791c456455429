// The operator corrects the model (`tempo-run correct`): DAgger (Ross, Gordon, Bagnell 2011) with the
// operator as the expert, through the bilateral pair as in HG-DAgger's shared control. The grid of a record
// config is recorded again with a trained model in the loop: the simulated operator writes on the primary as
// in a demonstration, while the replica's four-channel law tracks
//     share x (the model's command) + (1 - share) x (the primary's response)
// (q, dq and tau alike), the model stepped at its rate with the replica's measured response, its hidden
// state and clock started lead_s before the operator's onset (as a prepared sequence starts lead_s before
// the motion, and a rollout at rest). With share = 1 the model alone moves the replica; the primary, coupled
// to the replica by its own law, goes where the operator's hand takes it, so the primary's response, the
// label tempo-prepare pairs with the replica's response as for any demonstration, is the operator's answer to
// the states the model leads to. On a real pair a person holds the primary while the model runs the
// replica; in this simulator the operator is the simulated one (a sim-only remedy until done with people).
//
// A prediction that fails the autonomous loop's checks (non-finite, beyond the training range by more than
// the safety margin, outside the joint limits or below the paper) hands the replica back to the operator
// (share 0) for the rest of the demonstration; counted in the result.
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "data/recording.h"
#include "model/artifact.h"
#include "run/rollout.h"

namespace tempo::run {

struct CorrectionOptions {
  double model_share = 1.0;  // of the replica's command, in [0, 1]
  int64_t seed = -1;         // the demonstrations' seed (start pose, operator, sensors); < 0: the config's
  double lead_s = 0.2;       // the model starts this long before the operator's onset
};

struct CorrectionResult {
  data::Recording recording;  // source "corrected": the record config's grid, every demonstration kept
  int recorded = 0;
  int passed = 0;                     // of the replica's letters, by the record config's judge
  std::vector<nlohmann::json> holds;  // task, time, trial, at_s, reason of each hand-back to the operator
};

// The number of demonstrations RecordCorrected records (the record config's grid).
int CorrectionCount(const RunConfig& config);

// Throws ConfigError/DataError when the model cannot run here (CheckModelTask, CheckModelFitsLoop) or a
// task's letter is missing.
CorrectionResult RecordCorrected(const model::ModelArtifact& model, const std::string& model_file,
                                 const RunConfig& config, const CorrectionOptions& options,
                                 const std::function<void(int done, int total)>& on_done = nullptr);

}  // namespace tempo::run
