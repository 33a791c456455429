// The hot loop of the real-time engine (model/engine.h): one LSTM layer step and the output layer, in plain
// float loops that the compiler vectorises. Compiled twice, for the baseline x86-64 and for AVX2 with FMA
// (lstm_kernel_generic.cpp, lstm_kernel_avx2.cpp); PickKernels() chooses at run time by what the CPU has.
// No allocation, no exception.
#pragma once

namespace tempo::model {

// One layer's weights, laid out for the step: column k of the fused matrix [W_ih W_hh] (4H rows, gates i, f,
// g, o as PyTorch orders them) is w[k * 4H .. k * 4H + 4H), so that gates = bias + sum_k w_k z_k runs over
// contiguous memory; bias = b_ih + b_hh.
struct LayerView {
  const float* w;
  const float* bias;
  int inputs;  // K = layer input + H
  int hidden;  // H
};

struct Kernels {
  // gates (4H scratch) = bias + W z; c = f c + i g; h = o tanh(c), with z = [x; h_prev] (K values).
  void (*lstm_step)(const LayerView& layer, const float* z, float* gates, float* c, float* h);
  // y (n values) = bias + W x, W row-major n x m.
  void (*linear)(const float* w, const float* bias, int n, int m, const float* x, float* y);
  const char* name;
};

const Kernels& PickKernels();
const Kernels& GenericKernels();

}  // namespace tempo::model
