#include "model/engine.h"

#include <algorithm>
#include <cassert>

namespace tempo::model {

LstmEngine::LstmEngine(const ModelArtifact& m, const Kernels* kernels)
    : spec_(m.spec), norm_(m.normalisation), kernels_(kernels ? kernels : &PickKernels()), rates_(m.rates) {
  const int H = spec_.hidden;
  const int rows = 4 * H;
  for (int l = 0; l < spec_.layers; ++l) {
    const bool last_stack = spec_.split() && l == spec_.layers - 1;
    const std::string prefix = last_stack ? "lstm_last" : "lstm";
    const std::string k = std::to_string(last_stack ? 0 : l);
    const Tensor& w_ih = m.weights.at(prefix + ".weight_ih_l" + k);
    const Tensor& w_hh = m.weights.at(prefix + ".weight_hh_l" + k);
    const Tensor& b_ih = m.weights.at(prefix + ".bias_ih_l" + k);
    const Tensor& b_hh = m.weights.at(prefix + ".bias_hh_l" + k);
    Layer layer;
    layer.input = spec_.layer_input_size(l);
    const int K = layer.input + H;
    layer.plan = PlanBlocks(rows, kernels_->lanes, kernels_->max_block);
    const std::vector<float> w =
        BlockedWeights(layer.plan, H, layer.input, w_ih.data.data(), w_hh.data.data(), b_ih.data.data(),
                       b_hh.data.data(), layer.bias);
    layer.w_at = weights_.size();
    weights_.insert(weights_.end(), w.begin(), w.end());
    layer.z.assign(static_cast<size_t>(K), 0.0f);
    layer.c.assign(static_cast<size_t>(H), 0.0f);
    layer.gates.assign(static_cast<size_t>(layer.plan.rows()), 0.0f);
    layers_.push_back(std::move(layer));
  }
  fc_w_ = m.weights.at("fc.weight").data;
  fc_b_ = m.weights.at("fc.bias").data;
  out_.assign(static_cast<size_t>(spec_.fc_outputs()), 0.0f);
  response_.assign(static_cast<size_t>(spec_.response_features), 0.0f);
  task_.assign(static_cast<size_t>(spec_.tasks), 0.0f);
}

void LstmEngine::Reset() {
  steps_ = 0;
  for (Layer& l : layers_) {
    std::fill(l.z.begin(), l.z.end(), 0.0f);
    std::fill(l.c.begin(), l.c.end(), 0.0f);
  }
}

const float* LstmEngine::LayerOutput(int l) const {
  const Layer& layer = layers_[static_cast<size_t>(l)];
  return layer.z.data() + layer.input;
}

const float* LstmEngine::StepNormalised(const float* response, float time, const float* task_one_hot,
                                        float phase) {
  const int H = spec_.hidden;
  // Inputs of the first layer: response, then the early commands.
  float* first = layers_.front().z.data();
  int n = 0;
  for (int i = 0; i < spec_.response_features; ++i) first[n++] = response[i];
  if (spec_.phase_input) first[n++] = phase;
  if (spec_.time_first()) first[n++] = time;
  if (spec_.task_first())
    for (int i = 0; i < spec_.tasks; ++i) first[n++] = task_one_hot[i];
  for (size_t l = 0; l < layers_.size(); ++l) {
    Layer& layer = layers_[l];
    if (l > 0) {
      // The layer below's new h is this layer's input; the last layer of a split model appends the late
      // commands.
      std::copy_n(LayerOutput(static_cast<int>(l) - 1), H, layer.z.data());
      if (spec_.split() && l + 1 == layers_.size()) {
        int m = H;
        if (!spec_.time_first()) layer.z[static_cast<size_t>(m++)] = time;
        if (!spec_.task_first())
          for (int i = 0; i < spec_.tasks; ++i) layer.z[static_cast<size_t>(m++)] = task_one_hot[i];
      }
    }
    const LayerView view{weights_.data() + layer.w_at, layer.bias.data(), layer.input + H, H, layer.plan};
    // h is written into the recurrent part of z: the next step's input of this layer.
    kernels_->lstm_step(view, layer.z.data(), layer.gates.data(), layer.c.data(),
                        layer.z.data() + layer.input);
  }
  kernels_->linear(fc_w_.data(), fc_b_.data(), spec_.fc_outputs(), H, LayerOutput(spec_.layers - 1),
                   out_.data());
  return out_.data();
}

void LstmEngine::Step(const double* response, double time_command_s, int task_index, double* out) {
  for (int f = 0; f < spec_.response_features; ++f)
    response_[static_cast<size_t>(f)] = static_cast<float>(norm_.Input(f, response[f]));
  std::fill(task_.begin(), task_.end(), 0.0f);
  if (task_index >= 0 && task_index < spec_.tasks) task_[static_cast<size_t>(task_index)] = 1.0f;
  const float phase =
      static_cast<float>(PhaseAt(steps_++, rates_.StepSeconds(time_command_s), time_command_s));
  const float* y =
      StepNormalised(response_.data(), static_cast<float>(norm_.Time(time_command_s)), task_.data(), phase);
  const int F = spec_.output_features;
  for (int o = 0; o < spec_.fc_outputs(); ++o) out[o] = norm_.TargetUnits(o % F, static_cast<double>(y[o]));
}

}  // namespace tempo::model
