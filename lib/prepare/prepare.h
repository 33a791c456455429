// tempo-prepare: recordings (1 kHz logs of both robots) into a training set of model-rate sequences
// (data/dataset.h). Paper, section III-A: the model is given the replica's response at step k with the
// completion-time and task commands and learns the primary's response at step k + 1, 20 ms later.
//
// For each demonstration:
//  1. Trim: motion onset is the first sample where either robot's joint angles have left their initial
//     values by more than motion_threshold_rad; motion end is the last sample where they differ from their
//     final values by more than that. The sequence keeps lead_s before the onset (the robot at rest, as at
//     the start of an autonomous run) and tail_s after the end (the writer holding still).
//  2. Downsample: the logs are sampled (not averaged, as the controller samples the replica at run time)
//     every control_hz / model_hz ticks, at phase_offsets different phases spread over one model period;
//     each phase is one sequence (augmentation).
//  3. Pair: inputs are the replica's angle, velocity and reaction torque at tick i, targets the primary's at
//     tick i + lookahead_ticks.
// With rate_reference_s > 0 the model step of a demonstration scales with its command (core/rates.h): a
// letter of T s is sampled every (control_hz / model_hz) T / rate_reference_s ticks, at the tick nearest
// each step, the look-ahead as many of its steps; phases that fall on one tick are kept once.
// Then the demonstrations of every condition (task, completion time) are split, seeded, into training and
// validation, every condition in both; the min-max normalisation is computed on the training split only.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/config_fields.h"
#include "core/json_reader.h"
#include "core/rates.h"
#include "data/dataset.h"
#include "data/recording.h"

namespace tempo::prepare {

struct PrepareConfig {
  int model_hz = 50;
  int lookahead_steps = 1;
  int phase_offsets = 20;
  double rate_reference_s = 0.0;  // > 0: the model rate scales with the command (core/rates.h); 0 fixed
  double motion_threshold_rad = 0.003;
  double lead_s = 0.2;
  double tail_s = 1.0;
  double validation_fraction = 0.2;
  int64_t seed = 1;
  std::vector<double> normalised_range{0.0, 1.0};
  std::vector<std::string> tasks{"A", "B", "C"};
};

// The config's keys described once (core/config_fields.h): the reader, the writer and the schema test use it.
// `tasks` (an array of names, each once) is read and written beside it.
void DescribePrepareConfig(Fields& fields, PrepareConfig& c);
PrepareConfig ReadPrepareConfig(JsonReader reader);
PrepareConfig LoadPrepareConfig(const std::string& file);
nlohmann::json PrepareConfigToJson(const PrepareConfig& c);

// Throws DataError (naming `recording_file`) when the recording does not fit: a rate that is not a multiple
// of model_hz or too low for phase_offsets, a task outside config.tasks, a condition with fewer than two
// demonstrations, a demonstration too short for one model step.
data::Dataset Prepare(const data::Recording& recording, const PrepareConfig& config,
                      const std::string& recording_file);

// One dataset from several recordings (e.g. the imported logs of each condition): the same rate is required,
// and the sequences' demonstration names are "<file>:<group>". Errors name the file of the demonstration.
struct PrepareInput {
  const data::Recording* recording;
  std::string file;
};
data::Dataset Prepare(const std::vector<PrepareInput>& inputs, const PrepareConfig& config);

}  // namespace tempo::prepare
