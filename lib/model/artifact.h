// The model artifact, model.h5 (schemas/model.md): everything tempo-run needs to run a trained model.
//
//   /                  tempo_kind = "model", tempo_schema_version, tempo_version, variant, layers, hidden,
//                      response_features, output_features, input_names, target_names, tasks, control_hz,
//                      model_hz, lookahead_steps, dataset, dataset_sha256, config (train config, JSON text),
//                      training (JSON text: iterations, losses), trained_times (JSON text: the completion
//                      times of the training split per task, {"A": [3, 6, 9], ...})
//   /weights/lstm/     weight_ih_l0 [4H, in], weight_hh_l0 [4H, H], bias_ih_l0 [4H], bias_hh_l0 [4H], ...
//   l(n-1) /weights/lstm_last/  the same for the last layer (l0), in variants with late commands /weights/fc/
//   weight [outputs, H], bias [outputs] /normalisation/    as in datasets (data/dataset.h)
//
// Weights are float32 (as trained and as the engine runs them), stored as float64 datasets, which hold them
// exactly. Weight names and layouts are PyTorch's (torch.nn.LSTM, gates in the order i, f, g, o;
// torch.nn.Linear), so `lstm.weight_ih_l0` loads into a torch.nn.LSTM's state_dict as it is.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/rates.h"
#include "data/dataset.h"
#include "model/model_spec.h"

namespace tempo::model {

constexpr const char* kModelKind = "model";
constexpr int64_t kModelSchemaVersion = 1;

// A row-major float32 array (a weight matrix or a bias vector).
struct Tensor {
  std::vector<int64_t> shape;
  std::vector<float> data;

  int64_t rows() const { return shape.empty() ? 0 : shape[0]; }
  int64_t cols() const { return shape.size() < 2 ? 1 : shape[1]; }
};

// A command calibration (a manifest's "time_map", schemas/model.md): for one task, the model's command
// against the completion time it writes in the loop, as a calibration grid measured it
// (scripts/fit_time_map.py). Knots, both strictly increasing.
struct TimeMap {
  std::vector<double> command_s;  // the completion time asked for
  std::vector<double> model_s;    // the command the model is given for it
};

struct ModelArtifact {
  ModelSpec spec;
  ModelRates rates;
  data::Normalisation normalisation;
  std::vector<std::string> input_names, target_names, tasks;
  std::map<std::string, Tensor> weights;                     // "lstm.weight_ih_l0", ..., "fc.bias"
  std::map<std::string, std::vector<double>> trained_times;  // per task, the commands trained on
  std::string dataset, dataset_sha256;
  std::string config_json = "{}";
  std::string training_json = "{}";
  // An ensemble (a manifest, ReadModel): every member, the first of which the fields above are, but for
  // `weights`, empty in an ensemble (its members hold them). Its command is the mean of the members'
  // predictions (run/sources.h). Empty for a single model.
  std::vector<ModelArtifact> members;
  std::vector<std::string> member_files;  // their files, as the manifest's folder and entries make them
  // A manifest's command calibration, per task (ModelCommand); empty: every task commanded as asked.
  std::map<std::string, TimeMap> time_maps;
  std::string time_map_source;  // what measured it (the manifest's "time_map"/"source")
};

// The command the model is given for a completion time of T s of `task`: T itself when the model has no
// time map for the task; else linear between the knots, and outside them the nearest knot's (the fastest
// or slowest letter the calibration wrote reliably: the model is never asked for a command it was not seen
// to write).
double ModelCommand(const ModelArtifact& model, const std::string& task, double T);

// The names and shapes of every weight a spec has, in PyTorch's state_dict order.
std::vector<std::pair<std::string, std::vector<int64_t>>> ExpectedWeights(const ModelSpec& spec);

// Writes atomically. Throws IoError.
void WriteModel(const std::string& path, const ModelArtifact& model);
// Reads and checks: kind and version, a known variant, every weight present with its expected shape and
// finite, names and normalisation of the right sizes. Throws DataError naming the file and the field.
//
// A path ending in .json is an ensemble manifest: {"tempo_kind":
// "ensemble", "members": ["s1/model.h5", "s2/model.h5", ...]}, member paths relative to the manifest's
// folder, at least one, each a model file of the same variant, features, tasks, rates, action chunk and
// normalisation (models of one dataset; schemas/model.md, "Ensembles"), and optionally a "time_map".
// Returns the first member with `members` holding all of them.
ModelArtifact ReadModel(const std::string& path);
// An ensemble's member files as inputs named by `option` (e.g. {"--model", "s1/model.h5"}), for a tool's
// check that its output is none of its inputs (core/atomic_file.h); empty for a single model.
std::vector<std::pair<std::string, std::string>> MemberInputs(const ModelArtifact& model,
                                                              const std::string& option);

// Throws DataError (naming `model_file`) unless the model fits the dataset: the same feature names and order,
// tasks and model rate and look-ahead.
void CheckModelFitsDataset(const ModelArtifact& model, const std::string& model_file,
                           const data::Dataset& dataset, const std::string& dataset_file);

}  // namespace tempo::model
