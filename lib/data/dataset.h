// The prepared-dataset layout (schemas/dataset.md): model-rate sequences cut from recordings, ready for
// training. Written by tempo-prepare, read by tempo-train and tempo-evaluate offline.
//
//   /                  tempo_kind = "dataset", tempo_schema_version, tempo_version, config (JSON text),
//                      inputs (recording path and sha256), control_hz, model_hz, lookahead_steps,
//                      input_names, target_names, tasks
//   /sequences/        one row per sequence, all [S]:
//     demo_names, demo_index, task_index, time_command_s, phase_ticks, start_tick, validation, offset, length
//     inputs   [N, F]  replica response at model step k (units of input_names), rows offset ..
//     offset+length-1 targets  [N, F]  primary response at model step k + lookahead_steps
//   /normalisation/    attributes input_min, input_max, target_min, target_max (per feature), time_min_s,
//                      time_max_s, range [lo, hi], computed_on ("training split")
//
// Values are stored in their units; the min-max normalisation maps [min, max] of each feature, computed on
// the training sequences only, to `range`.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "core/rates.h"

namespace tempo::h5 {
class Writer;
class Reader;
}  // namespace tempo::h5

namespace tempo::data {

constexpr const char* kDatasetKind = "dataset";
constexpr int64_t kDatasetSchemaVersion = 1;

// Feature order of the model's inputs (the replica) and targets (the primary): angle, velocity and reaction
// torque of joints 1 to 3.
const std::vector<std::string>& ResponseFeatureNames(const std::string& robot);  // "replica" or "primary"
constexpr int kResponseFeatures = 9;

using FeatureMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Min-max normalisation of every feature: v -> lo + (hi - lo) (v - min) / (max - min). A feature that is
// constant on the training data (max == min) maps to the middle of the range.
struct Normalisation {
  std::vector<double> input_min, input_max, target_min, target_max;
  double time_min_s = 0.0, time_max_s = 1.0;
  double lo = 0.0, hi = 1.0;

  static double Apply(double v, double min, double max, double lo, double hi);
  static double Invert(double n, double min, double max, double lo, double hi);
  double Input(int f, double v) const { return Apply(v, input_min[f], input_max[f], lo, hi); }
  double Target(int f, double v) const { return Apply(v, target_min[f], target_max[f], lo, hi); }
  double TargetUnits(int f, double n) const { return Invert(n, target_min[f], target_max[f], lo, hi); }
  double Time(double t_s) const { return Apply(t_s, time_min_s, time_max_s, lo, hi); }
};

struct Sequence {
  std::string demo;        // group name in the recording, e.g. "demo_4"
  int64_t demo_index = 0;  // position in the recording
  int task_index = 0;      // into Dataset::tasks
  double time_command_s = 0.0;
  int64_t phase_ticks = 0;  // downsampling phase offset, control ticks
  int64_t start_tick = 0;   // the recording sample of model step 0
  bool validation = false;
  FeatureMatrix inputs;   // [length, F]
  FeatureMatrix targets;  // [length, F]

  Eigen::Index length() const { return inputs.rows(); }
};

struct Dataset {
  ModelRates rates;
  std::vector<std::string> input_names, target_names, tasks;
  Normalisation normalisation;
  std::vector<Sequence> sequences;
  std::string config_json = "{}";
  std::vector<std::string> inputs;  // "path sha256" of the input files

  size_t CountSplit(bool validation) const;
};

// The /normalisation group of datasets and model artifacts (`features` values per statistic).
void WriteNormalisation(h5::Writer& writer, const std::string& group, const Normalisation& n);
Normalisation ReadNormalisation(const h5::Reader& reader, const std::string& group, size_t inputs,
                                size_t targets);

// Writes atomically (temporary file, then rename). Throws IoError.
void WriteDataset(const std::string& path, const Dataset& dataset);
// Reads and checks a dataset: kind and schema version (a recording gets "expected a tempo dataset file, got
// 'recording'"), shapes, names, finite values, normalisation. Throws DataError naming the file and field.
Dataset ReadDataset(const std::string& path);

}  // namespace tempo::data
