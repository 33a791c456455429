// Variable-speed playback as data (Masuya et al., arXiv 2412.03252; tempo-run playback): the replica,
// alone under its four-channel controller, commanded with a demonstration's primary response time-scaled
// to another completion time (RolloutBaseline), the way a lab plays a demonstration back on its robot. The
// rollouts the judge passes are a recording like the demonstrations' (the command in the primary's place),
// which tempo-prepare turns into training sequences at those commands. They show the command that moves
// the replica along the letter when nothing but the command moves it, which is the loop the model runs in.
//
// Each playback differs by a seeded perturbation of the start pose, the plant's friction and the encoder
// noise, drawn like tempo-evaluate's trials (DrawPerturbation, the default ranges) from its own seed.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "data/recording.h"
#include "run/rollout.h"

namespace tempo::run {

struct PlaybackOptions {
  std::vector<std::string> tasks;  // empty: every task of the recording
  std::vector<double> times_s{2, 3, 4, 5, 6, 7, 8, 9, 10};
  int per_time = 5;          // playbacks of each task at each time (cycling through its demonstrations)
  int64_t seed = 1001;       // of the perturbations
  bool keep_failed = false;  // keep the playbacks the judge fails too
  // A condition (task, time) is written only with at least this many kept playbacks: tempo-prepare puts each
  // condition in both the training and the validation split, which takes two.
  int min_per_time = 2;
};

struct PlaybackResult {
  data::Recording recording;  // source "playback"; each group's commanded_time_s the time it was played at
  int played = 0, passed = 0;
  std::vector<nlohmann::json> failed;   // task, time, trial, reason of each failed playback
  std::vector<nlohmann::json> dropped;  // task, time, kept of each condition with fewer than min_per_time
};

// Throws DataError when the recording has no demonstration of a task.
PlaybackResult PlayBack(const data::Recording& demos, const std::string& demos_file, const RunConfig& config,
                        const PlaybackOptions& options,
                        const std::function<void(int done, int total)>& on_done = nullptr);

// The number of playbacks PlayBack makes of `demos`.
int PlaybackCount(const data::Recording& demos, const PlaybackOptions& options);

}  // namespace tempo::run
