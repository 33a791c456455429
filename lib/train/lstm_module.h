// The four variants as a libtorch module (model/model_spec.h says where the commands enter). Includes torch:
// only lib/train's sources and torch tests include this header.
//
// Submodules are registered as "lstm", "lstm_last" and "fc", so named_parameters() gives PyTorch's names
// ("lstm.weight_ih_l0", ..., "fc.bias"), the names of the model artifact.
#pragma once

#include <torch/torch.h>

#include "model/artifact.h"
#include "model/model_spec.h"
#include "train/fused_lstm.h"
#include "train/train_config.h"

namespace tempo::train {

class VariantLstmImpl : public torch::nn::Module {
 public:
  explicit VariantLstmImpl(const model::ModelSpec& spec, LstmBackend backend = LstmBackend::kFused);

  // response [B, T, response_features] (+ 1 column, the phase, with spec.phase_input), time [B, 1], task
  // [B, tasks] (one-hot); the commands are held over the T steps. From a zero state. Returns
  // [B, T, spec.fc_outputs()].
  torch::Tensor forward(const torch::Tensor& response, const torch::Tensor& time, const torch::Tensor& task);
  // The output of the lower stack (the first lower_layers() layers), [B, T, hidden].
  torch::Tensor Lower(const torch::Tensor& response, const torch::Tensor& time, const torch::Tensor& task);

  const model::ModelSpec& spec() const { return spec_; }

 private:
  // x [B, T, I] through one of the stacks.
  torch::Tensor Stack(int which, const torch::Tensor& x);

  model::ModelSpec spec_;
  FusedLstm fused_{nullptr}, fused_last_{nullptr};
  torch::nn::LSTM lstm_{nullptr}, lstm_last_{nullptr};
  torch::nn::Linear fc_{nullptr};
};
TORCH_MODULE(VariantLstm);

// Weights to and from the artifact's form (float32, PyTorch's names and layouts).
std::map<std::string, model::Tensor> ExportWeights(VariantLstm& module);
// Throws DataError (naming `file`) when a weight is missing or of another shape.
void ImportWeights(VariantLstm& module, const std::map<std::string, model::Tensor>& weights,
                   const std::string& file);

}  // namespace tempo::train
