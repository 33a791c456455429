// A stack of LSTM layers for training, as torch::nn::LSTM computes it (batch first, zero initial state,
// PyTorch's gate order i, f, g, o and parameter names "weight_ih_l0", ...), but with each layer one autograd
// node of its own forward and backward instead of some twenty small operations per time step:
//  - forward: the input projections of all steps in one matrix product, then per step one product with
//    W_hh and one fused loop for the gates and the cell;
//  - backward: per step (in reverse) one fused loop for the gate gradients and one product with W_hh; the
//    weight gradients and the input gradient of all steps in one matrix product each.
// The batch is split over torch's intra-op threads for the recurrence (rows of a batch are independent), so
// threads meet only at layer boundaries. float32 only. Includes torch: lib/train's sources only.
#pragma once

#include <torch/torch.h>

namespace tempo::train {

// One layer, time major: x [T, B, I] -> h [T, B, H] from a zero state. w_ih [4H, I], w_hh [4H, H], b_ih and
// b_hh [4H]. Differentiable in all five.
torch::Tensor FusedLstmLayer(const torch::Tensor& x, const torch::Tensor& w_ih, const torch::Tensor& w_hh,
                             const torch::Tensor& b_ih, const torch::Tensor& b_hh);

class FusedLstmImpl : public torch::nn::Module {
 public:
  // Parameters registered and initialised as torch::nn::LSTM registers and initialises them (same order,
  // uniform in +-1/sqrt(hidden)), so that under the same seed both start from the same weights.
  FusedLstmImpl(int64_t input_size, int64_t hidden, int64_t layers);

  // x [B, T, I] -> [B, T, H], zero initial state.
  torch::Tensor forward(const torch::Tensor& x);

 private:
  std::vector<torch::Tensor> w_ih_, w_hh_, b_ih_, b_hh_;
};
TORCH_MODULE(FusedLstm);

}  // namespace tempo::train
