// The kernels of lstm_kernel.h, included by lstm_kernel_generic.cpp and lstm_kernel_avx2.cpp, which define
// TEMPO_KERNEL_SUFFIX. Everything here has internal linkage or carries the suffix, so that the two compiled
// versions never stand for one another at link time.
#include <cstdint>
#include <cstring>

#include "model/lstm_kernel.h"

#define TEMPO_CAT2(a, b) a##b
#define TEMPO_CAT(a, b) TEMPO_CAT2(a, b)

namespace tempo::model {
namespace {

// exp(x) for float, as Cephes' expf: x = n ln2 + r with |r| <= ln2 / 2, e^r by a degree-6 polynomial, 2^n by
// the exponent bits. Relative error about 2e-7 over [-87, 88]; written branch-free so that loops of it
// vectorise.
inline float Exp(float x) {
  x = x > 88.0f ? 88.0f : x;
  x = x < -87.0f ? -87.0f : x;
  // Round to nearest by the 1.5 x 2^23 trick (no libm call, so the loop vectorises on SSE2 too).
  const float n = (x * 1.44269504088896341f + 12582912.0f) - 12582912.0f;
  float r = x - n * 0.693359375f;
  r = r - n * -2.12194440e-4f;
  float p = 1.9875691500e-4f;
  p = p * r + 1.3981999507e-3f;
  p = p * r + 8.3334519073e-3f;
  p = p * r + 4.1665795894e-2f;
  p = p * r + 1.6666665459e-1f;
  p = p * r + 5.0000001201e-1f;
  p = p * r * r + r + 1.0f;
  const int32_t bits = (static_cast<int32_t>(n) + 127) << 23;
  float scale;
  std::memcpy(&scale, &bits, sizeof scale);
  return p * scale;
}

inline float Sigmoid(float x) { return 1.0f / (1.0f + Exp(-x)); }
// tanh(x) = 2 sigmoid(2x) - 1; absolute error about 2e-7.
inline float Tanh(float x) { return 2.0f / (1.0f + Exp(-2.0f * x)) - 1.0f; }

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
