// The real-time inference engine: one model step of a trained model (model/artifact.h) in float32 Eigen, with
// every buffer allocated at construction. Step() allocates nothing and throws nothing, so that it can run in
// the 1 kHz control loop of tempo-run; it computes what torch.nn.LSTM and torch.nn.Linear compute:
//   gates = W_ih x + b_ih + W_hh h + b_hh,  (i, f, g, o) = (sigmoid, sigmoid, tanh, sigmoid)(gates)
//   c = f * c + i * g,  h = o * tanh(c),    y = W_fc h_last + b_fc
// with the commands entering where the variant says (model/model_spec.h). The state starts at zero, as in
// training, and is kept from step to step until Reset().
#pragma once

#include <vector>

#include <Eigen/Core>

#include "model/artifact.h"

namespace tempo::model {

class LstmEngine {
 public:
  explicit LstmEngine(const ModelArtifact& model);

  // Zero hidden and cell state of every layer.
  void Reset();

  // One step in normalised units: `response` has spec.response_features values, `task_one_hot` spec.tasks.
  // Returns the normalised outputs (spec.output_features values), valid until the next call.
  const float* StepNormalised(const float* response, float time, const float* task_one_hot);

  // One step in the units of the dataset: the replica's response, the completion-time command in seconds
  // and the task's index; writes the predicted primary response in its units to `out`.
  void Step(const double* response, double time_command_s, int task_index, double* out);

  const ModelSpec& spec() const { return spec_; }
  const data::Normalisation& normalisation() const { return norm_; }
  // The hidden state (output) of LSTM layer `l` after the last step.
  const Eigen::VectorXf& LayerOutput(int l) const { return layers_[static_cast<size_t>(l)].h; }

 private:
  struct Layer {
    Eigen::MatrixXf w_ih, w_hh;
    Eigen::VectorXf bias, h, c, gates, input;  // input is used by the first and, if split, the last layer
  };

  ModelSpec spec_;
  data::Normalisation norm_;
  std::vector<Layer> layers_;
  Eigen::MatrixXf fc_w_;
  Eigen::VectorXf fc_b_, out_, response_, task_;
};

}  // namespace tempo::model
