#include "train/lstm_module.h"

#include "core/error.h"

namespace tempo::train {

VariantLstmImpl::VariantLstmImpl(const model::ModelSpec& spec, LstmBackend backend) : spec_(spec) {
  const int64_t last_input = spec.hidden + spec.late_command_size();
  if (backend == LstmBackend::kFused) {
    fused_ = register_module("lstm", FusedLstm(spec.first_input_size(), spec.hidden, spec.lower_layers()));
    if (spec.split()) fused_last_ = register_module("lstm_last", FusedLstm(last_input, spec.hidden, 1));
  } else {
    lstm_ =
        register_module("lstm", torch::nn::LSTM(torch::nn::LSTMOptions(spec.first_input_size(), spec.hidden)
                                                    .num_layers(spec.lower_layers())
                                                    .batch_first(true)));
    if (spec.split()) {
      lstm_last_ = register_module(
          "lstm_last", torch::nn::LSTM(torch::nn::LSTMOptions(last_input, spec.hidden).batch_first(true)));
    }
  }
  fc_ = register_module("fc", torch::nn::Linear(spec.hidden, spec.fc_outputs()));
}

torch::Tensor VariantLstmImpl::Stack(int which, const torch::Tensor& x) {
  if (fused_) return which == 0 ? fused_->forward(x) : fused_last_->forward(x);
  return std::get<0>((which == 0 ? lstm_ : lstm_last_)->forward(x));
}

namespace {

// Commands [B, k] held over T steps: [B, T, k].
torch::Tensor Held(const torch::Tensor& command, int64_t steps) {
  return command.unsqueeze(1).expand({command.size(0), steps, command.size(1)});
}

}  // namespace

torch::Tensor VariantLstmImpl::Lower(const torch::Tensor& response, const torch::Tensor& time,
                                     const torch::Tensor& task) {
  const int64_t steps = response.size(1);
  std::vector<torch::Tensor> first{response};
  if (spec_.time_first()) first.push_back(Held(time, steps));
  if (spec_.task_first()) first.push_back(Held(task, steps));
  return Stack(0, torch::cat(first, 2));
}

torch::Tensor VariantLstmImpl::forward(const torch::Tensor& response, const torch::Tensor& time,
                                       const torch::Tensor& task) {
  torch::Tensor h = Lower(response, time, task);
  if (spec_.split()) {
    const int64_t steps = response.size(1);
    std::vector<torch::Tensor> last{h};
    if (!spec_.time_first()) last.push_back(Held(time, steps));
    if (!spec_.task_first()) last.push_back(Held(task, steps));
    h = Stack(1, torch::cat(last, 2));
  }
  return fc_->forward(h);
}

std::map<std::string, model::Tensor> ExportWeights(VariantLstm& module) {
  std::map<std::string, model::Tensor> out;
  torch::NoGradGuard no_grad;
  for (const auto& p : module->named_parameters()) {
    const torch::Tensor t = p.value().detach().to(torch::kFloat32).contiguous();
    model::Tensor w;
    w.shape = t.sizes().vec();
    w.data.assign(t.data_ptr<float>(), t.data_ptr<float>() + t.numel());
    out[p.key()] = std::move(w);
  }
  return out;
}

void ImportWeights(VariantLstm& module, const std::map<std::string, model::Tensor>& weights,
                   const std::string& file) {
  torch::NoGradGuard no_grad;
  for (auto& p : module->named_parameters()) {
    const auto it = weights.find(p.key());
    if (it == weights.end()) throw DataError(file, p.key(), "missing weight");
    if (it->second.shape != p.value().sizes().vec())
      throw DataError(file, p.key(), "weight of another shape");
    std::vector<float> data = it->second.data;
    p.value().copy_(torch::from_blob(data.data(), it->second.shape, torch::kFloat32));
  }
}

}  // namespace tempo::train
