// What commands the replica at every model step of a loop: a trained model (its prediction, or the temporal
// ensemble of its action chunks) or a demonstration played back. Used by the autonomous loop (rollout.h)
// and by the loop with the operator's hand on the primary (corrected.h).
#pragma once

#include "control/bilateral.h"
#include "data/dataset.h"
#include "data/recording.h"
#include "model/artifact.h"
#include "model/engine.h"
#include "robot/touch_model.h"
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
// chunks (run/ensemble.h). An ensemble of models (model/artifact.h, `members`) steps every member with the
// same response and commands the mean of their predictions (of their chunks, before the temporal
// ensemble). `margin`: how far beyond the training range (a fraction of it) a command is in range.
class ModelSource : public CommandSource {
 public:
  ModelSource(const model::ModelArtifact& m, double model_command_s, int task_index, double margin,
              double ensemble_m);
  void Step(const double* response, double t_s, double* out) override;
  bool InRange(const double* out) const override;

 private:
  std::vector<model::LstmEngine> engines_;  // one per member (one for a single model)
  std::vector<double> member_out_;          // a member's chunk, before the mean
  data::Normalisation norm_;
  double model_command_s_;  // what the model is told (a time map's, or the trial's command)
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

// The replica's response as the 9 values a source steps with (angle, velocity, torque of the 3 joints).
void ResponseValues(const control::JointResponse& response, double* out);

// A source's command checked as every loop with the replica checks it: nullptr when the replica may track
// it (`command` is then set from it), else the reason it may not: "non-finite prediction", "prediction out
// of range" (source.InRange), "command outside the workspace" (outside the joint limits of `truth`, or the
// tip below floor_m).
const char* CheckCommand(const CommandSource& source, const double* prediction,
                         const robot::RobotModel& truth, double floor_m, control::JointResponse& command);

}  // namespace tempo::run
