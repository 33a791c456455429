// Recording demonstrations: the simulated operator writes a letter on the primary while the replica writes
// it on the paper under four-channel bilateral control; every 1 kHz tick of both robots is logged.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "data/recording.h"
#include "record/record_config.h"
#include "sim/pair.h"
#include "writing/letters.h"

namespace tempo::record {

struct DemoSpec {
  std::string task;
  double commanded_time_s = 0.0;
  int64_t trial = 0;
  int64_t seed = 0;  // drawn from the config's seed, the task, the time and the trial
};

// The grid in order: tasks, their times, then repetitions.
std::vector<DemoSpec> ExpandGrid(const RecordConfig& c);

// Seed of one demonstration, reproducible from the config's seed and the condition alone.
int64_t DemoSeed(int64_t base_seed, const std::string& task, double commanded_time_s, int64_t trial);

// The pose a letter starts from, at rest: the stylus hovering (lift height + 6 mm) above the first point of
// the letter's first stroke, placed as the operator config says. Throws ConfigError when it is out of reach.
Eigen::Vector3d StartPose(const RecordConfig& c, const robot::RobotModel& truth,
                          const writing::LetterTemplate& letter);

// Records one demonstration. `truth` must be the model of c.sim. With `replica_command` the replica tracks
// it instead of the primary's response (sim::ReplicaCommand; a model in the loop, run/corrected.h).
data::Demonstration RecordDemonstration(const RecordConfig& c, const robot::RobotModel& truth,
                                        const writing::LetterTemplate& letter, const DemoSpec& spec,
                                        sim::ReplicaCommand* replica_command = nullptr);

// Records the whole grid; `on_done(k, demo)` after each (for progress).
data::Recording RecordGrid(const RecordConfig& c,
                           const std::function<void(size_t, const data::Demonstration&)>& on_done);

// The pen trace of a demonstration, for the judge.
judge::PenTrace PenTraceOf(const data::Demonstration& d);
// A demonstration's measured completion time (judge::MeasureCompletionTime under `c`); -1 without a stroke.
double MeasuredTime(const data::Demonstration& d, const judge::JudgeConfig& c);

// tempo-record's summary of a recording, per condition (task x command): the demonstrations, the measured
// completion time's mean and worst relative error (those without one counted apart), the QA counters and
// how many `judge` passes, with its reasons for the others.
nlohmann::json ConditionSummary(const data::Recording& rec, const judge::Judge& judge);

}  // namespace tempo::record
