// The kernels of lstm_kernel.h, included by lstm_kernel_generic.cpp and lstm_kernel_avx2.cpp, which define
// TEMPO_KERNEL_SUFFIX. Everything here has internal linkage or carries the suffix, so that the two compiled
// versions never stand for one another at link time.
#include "model/fast_math.h"
#include "model/lstm_kernel.h"

#define TEMPO_CAT2(a, b) a##b
#define TEMPO_CAT(a, b) TEMPO_CAT2(a, b)

namespace tempo::model {
namespace {

using fast_math::Exp;
using fast_math::Sigmoid;
using fast_math::Tanh;

void LstmStep(const LayerView& l, const float* __restrict z, float* __restrict gates, float* __restrict c,
              float* __restrict h) {
  const int rows = 4 * l.hidden;
  for (int r = 0; r < rows; ++r) gates[r] = l.bias[r];
  for (int k = 0; k < l.inputs; ++k) {
    const float zk = z[k];
    const float* __restrict col = l.w + static_cast<std::size_t>(k) * static_cast<std::size_t>(rows);
    for (int r = 0; r < rows; ++r) gates[r] += col[r] * zk;
  }
  const int H = l.hidden;
  for (int j = 0; j < H; ++j) {
    gates[j] = Sigmoid(gates[j]);                  // input
    gates[H + j] = Sigmoid(gates[H + j]);          // forget
    gates[2 * H + j] = Tanh(gates[2 * H + j]);     // cell
    gates[3 * H + j] = Sigmoid(gates[3 * H + j]);  // output
  }
  for (int j = 0; j < H; ++j) {
    c[j] = gates[H + j] * c[j] + gates[j] * gates[2 * H + j];
    h[j] = gates[3 * H + j] * Tanh(c[j]);
  }
}

void Linear(const float* __restrict w, const float* __restrict bias, int n, int m, const float* __restrict x,
            float* __restrict y) {
  for (int i = 0; i < n; ++i) {
    float s = bias[i];
    const float* row = w + static_cast<std::size_t>(i) * static_cast<std::size_t>(m);
    for (int k = 0; k < m; ++k) s += row[k] * x[k];
    y[i] = s;
  }
}

}  // namespace

const Kernels& TEMPO_CAT(KernelsFor, TEMPO_KERNEL_SUFFIX)() {
  static const Kernels k{&LstmStep, &Linear, TEMPO_KERNEL_NAME};
  return k;
}

}  // namespace tempo::model
