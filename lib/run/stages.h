// tempo-run's three stages as library calls (apps/tempo_run.cpp is their command line): each loads what its
// job names, checks that its output can be written before the work, runs, writes the recording atomically
// with what made it (core/provenance.h), and returns the JSON summary the tool prints.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "run/corrected.h"
#include "run/playback.h"
#include "run/rollout.h"

namespace tempo::run {

// One autonomous rollout (rollout.h): the replica writes `task` in `time_s` with the model in the loop.
struct RolloutJob {
  std::string config_file;  // the run config
  std::string model_file;   // a model.h5 or a manifest (an ensemble, a time map)
  std::string task;
  double commanded_time_s = 0.0;  // judged at it; a time map tells the model the command that writes it
  std::string out;
  RolloutOptions options;
};
// A rollout that ended early (the device lost, a signal): written, and then this says why in one line, with
// the summary the tool prints all the same. Exit 1, or 130 for a signal.
class RolloutEndedEarly : public Error {
 public:
  RolloutEndedEarly(ExitCode code, const std::string& message, nlohmann::json s)
      : Error(code, message), summary(std::move(s)) {}
  nlohmann::json summary;
};
// SIGINT and SIGTERM end the rollout at its next tick. Throws RolloutEndedEarly after writing.
nlohmann::json RunRolloutStage(const RolloutJob& job);

// Demonstrations played back at other completion times (playback.h), kept where the judge passes them.
struct PlaybackJob {
  std::string config_file, demos_file, out;
  PlaybackOptions options;
  bool quiet = false;  // no progress on stderr
};
// Throws DataError when no condition keeps min_per_time playbacks (nothing is written).
nlohmann::json RunPlaybackStage(const PlaybackJob& job);

// The record config's grid recorded again with the model in the loop (corrected.h).
struct CorrectionJob {
  std::string config_file, model_file;
  std::string record_file;  // another record config than the run config's; empty: the run config's
  std::string out;
  CorrectionOptions options;
  bool quiet = false;
};
nlohmann::json RunCorrectionStage(const CorrectionJob& job);

}  // namespace tempo::run
