// Offline prediction (tempo-evaluate offline): the model's teacher-forced predictions on a dataset's
// validation split, the quick check of a model before any rollout. Each validation sequence is run through
// the real-time engine (model/engine.h) from a zero state, fed the recorded replica response at every
// step; the predictions of the primary's response are denormalised and compared with the targets (of a
// model with action chunks, the chunk's first step, the one the targets are of).
//
// Beside the model, the copy predictor: "the primary's response lookahead_steps ahead is the replica's now"
// (angles and velocities copied, torques mirrored, as the bilateral law makes them), the prediction a model
// that has only learnt to copy its inputs makes. A model whose loss is not well below the copy's has
// learnt little else. The lead, q_primary(k + lookahead) - q_replica(k), is what moves the replica in
// autonomy; its R^2 per joint says how much of it the model predicts (1 all, 0 no more than its mean, below 0
// worse than that; the copy predicts a lead of zero).
//
// Output layout (kind "predictions"):
//   /                  tempo_kind, tempo_schema_version, tempo_version, model, model_sha256, dataset,
//                      dataset_sha256, target_names
//   /sequences/        demo_names, task_index, time_command_s, phase_ticks, offset, length   [S]
//     predictions [N, F], targets [N, F]     in the units of target_names
//   /rmse              attributes per_feature [F], q_rad [3], dq_radps [3], tau_res_Nm [3], normalised_mse,
//                      copy_normalised_mse, lead_r2 [3] (the last two for response features only)
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "data/dataset.h"
#include "model/artifact.h"

namespace tempo::eval {

struct OfflineResult {
  std::vector<const data::Sequence*> sequences;  // the validation sequences, in dataset order
  std::vector<data::FeatureMatrix> predictions;  // one per sequence, units
  std::vector<double> rmse;                      // per target feature, units
  double normalised_mse = 0.0;                   // the training loss's units
  // The copy predictor's normalised MSE and the R^2 of the model's angle lead per joint; NaN when the
  // features are not the robot's response (nothing to copy).
  double copy_normalised_mse = 0.0;
  std::vector<double> lead_r2;
};

// Throws DataError when the model does not fit the dataset (feature order, tasks, rates) or the dataset has
// no validation sequence.
OfflineResult PredictOffline(const model::ModelArtifact& model, const std::string& model_file,
                             const data::Dataset& dataset, const std::string& dataset_file);

void WritePredictions(const std::string& path, const OfflineResult& result, const data::Dataset& dataset,
                      const nlohmann::json& provenance);
// Per-joint RMSE of angle, velocity and torque, and the normalised MSE.
nlohmann::json OfflineSummary(const OfflineResult& result, const data::Dataset& dataset);

}  // namespace tempo::eval
