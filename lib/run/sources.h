// What commands the replica at every model step of a loop: a trained model (its prediction, or the temporal
// ensemble of its action chunks) or a demonstration played back. Used by the autonomous loop (rollout.h)
// and by the loop with the operator's hand on the primary (corrected.h).
#pragma once

#include "data/dataset.h"
#include "data/recording.h"
#include "model/artifact.h"
#include "model/engine.h"
#include "run/ensemble.h"

namespace tempo::run {

class CommandSource {
 public:
  virtual ~CommandSource() = default;
  // The command (q, dq, tau of the primary, units) at model step time t_s from the replica's response.
  virtual void Step(const double* response, double t_s, double* out) = 0;
  // Whether a command lies within what the source may produce (the model: its training range and margin).
  virtual bool InRange(const double* out) const = 0;
};

// The model's command: its prediction, or for a model with action chunks the temporal ensemble of its
// chunks (run/ensemble.h). `margin`: how far beyond the training range (a fraction of it) a command is in
// range.
class ModelSource : public CommandSource {
 public:
  ModelSource(const model::ModelArtifact& m, double T, int task_index, double margin, double ensemble_m);
  void Step(const double* response, double t_s, double* out) override;
  bool InRange(const double* out) const override;

 private:
  model::LstmEngine engine_;
  data::Normalisation norm_;
  double T_;
  int task_;
  TemporalEnsemble ensemble_;
  double lo_ = 0.0, hi_ = 1.0;
};

// The primary's response of a demonstration, time-scaled by `speed` (> 1 plays it faster): q(t) = q_d(speed
// t), dq(t) = speed dq_d(speed t), tau(t) = tau_d(speed t), linearly interpolated, the last sample held.
class PlaybackSource : public CommandSource {
 public:
  PlaybackSource(const data::Demonstration& d, double speed) : d_(d), speed_(speed) {}
  void Step(const double* response, double t_s, double* out) override;
  bool InRange(const double*) const override { return true; }

 private:
  const data::Demonstration& d_;
  double speed_;
};

}  // namespace tempo::run
