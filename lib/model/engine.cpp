#include "model/engine.h"

#include <cassert>
#include <cmath>

namespace tempo::model {

namespace {

Eigen::MatrixXf MatrixOf(const Tensor& t) {
  Eigen::MatrixXf m(t.rows(), t.cols());
  for (int64_t r = 0; r < t.rows(); ++r)
    for (int64_t c = 0; c < t.cols(); ++c) m(r, c) = t.data[static_cast<size_t>(r * t.cols() + c)];
  return m;
}

Eigen::VectorXf VectorOf(const Tensor& t) {
  return Eigen::Map<const Eigen::VectorXf>(t.data.data(), static_cast<Eigen::Index>(t.data.size()));
}

}  // namespace

LstmEngine::LstmEngine(const ModelArtifact& m) : spec_(m.spec), norm_(m.normalisation) {
  const int H = spec_.hidden;
  for (int l = 0; l < spec_.layers; ++l) {
    const bool last_stack = spec_.split() && l == spec_.layers - 1;
    const std::string prefix = last_stack ? "lstm_last" : "lstm";
    const std::string k = std::to_string(last_stack ? 0 : l);
    Layer layer;
    layer.w_ih = MatrixOf(m.weights.at(prefix + ".weight_ih_l" + k));
    layer.w_hh = MatrixOf(m.weights.at(prefix + ".weight_hh_l" + k));
    layer.bias = VectorOf(m.weights.at(prefix + ".bias_ih_l" + k)) + VectorOf(m.weights.at(prefix + ".bias_hh_l" + k));
    layer.h = Eigen::VectorXf::Zero(H);
    layer.c = Eigen::VectorXf::Zero(H);
    layer.gates = Eigen::VectorXf::Zero(4 * H);
    layer.input = Eigen::VectorXf::Zero(spec_.layer_input_size(l));
    layers_.push_back(std::move(layer));
  }
  fc_w_ = MatrixOf(m.weights.at("fc.weight"));
  fc_b_ = VectorOf(m.weights.at("fc.bias"));
  out_ = Eigen::VectorXf::Zero(spec_.output_features);
  response_ = Eigen::VectorXf::Zero(spec_.response_features);
  task_ = Eigen::VectorXf::Zero(spec_.tasks);
}

void LstmEngine::Reset() {
  for (Layer& l : layers_) {
    l.h.setZero();
    l.c.setZero();
  }
}

const float* LstmEngine::StepNormalised(const float* response, float time, const float* task_one_hot) {
  const int H = spec_.hidden;
  // Inputs of the first layer: response, then the early commands.
  Layer& first = layers_.front();
  int n = 0;
  for (int i = 0; i < spec_.response_features; ++i) first.input[n++] = response[i];
  if (spec_.time_first()) first.input[n++] = time;
  if (spec_.task_first())
    for (int i = 0; i < spec_.tasks; ++i) first.input[n++] = task_one_hot[i];
  for (size_t l = 0; l < layers_.size(); ++l) {
    Layer& layer = layers_[l];
    const bool last_stack = spec_.split() && l + 1 == layers_.size();
    if (last_stack) {
      // Inputs of the last layer: the lower stack's output, then the late commands.
      int m = 0;
      for (int i = 0; i < H; ++i) layer.input[m++] = layers_[l - 1].h[i];
      if (!spec_.time_first()) layer.input[m++] = time;
      if (!spec_.task_first())
        for (int i = 0; i < spec_.tasks; ++i) layer.input[m++] = task_one_hot[i];
    }
    const Eigen::VectorXf& x = (l == 0 || last_stack) ? layer.input : layers_[l - 1].h;
    layer.gates.noalias() = layer.w_ih * x;
    layer.gates.noalias() += layer.w_hh * layer.h;
    layer.gates += layer.bias;
    auto g = layer.gates.array();
    for (int i = 0; i < H; ++i) {
      const float in = 1.0f / (1.0f + std::exp(-g[i]));
      const float forget = 1.0f / (1.0f + std::exp(-g[H + i]));
      const float cell = std::tanh(g[2 * H + i]);
      const float out = 1.0f / (1.0f + std::exp(-g[3 * H + i]));
      layer.c[i] = forget * layer.c[i] + in * cell;
      layer.h[i] = out * std::tanh(layer.c[i]);
    }
  }
  out_.noalias() = fc_w_ * layers_.back().h;
  out_ += fc_b_;
  return out_.data();
}

void LstmEngine::Step(const double* response, double time_command_s, int task_index, double* out) {
  for (int f = 0; f < spec_.response_features; ++f) response_[f] = static_cast<float>(norm_.Input(f, response[f]));
  task_.setZero();
  if (task_index >= 0 && task_index < spec_.tasks) task_[task_index] = 1.0f;
  const float* y = StepNormalised(response_.data(), static_cast<float>(norm_.Time(time_command_s)), task_.data());
  for (int f = 0; f < spec_.output_features; ++f) out[f] = norm_.TargetUnits(f, static_cast<double>(y[f]));
}

}  // namespace tempo::model
