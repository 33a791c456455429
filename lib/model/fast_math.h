// exp, sigmoid and tanh for float, branch-free so that loops of them vectorise (with -fno-trapping-math).
// Shared by the real-time engine's kernels (lstm_kernel.inc) and the fused training layer
// (train/fused_lstm.cpp). Header-only and internal-linkage, so that each kernel build (generic, AVX2) gets
// its own copy compiled for its instruction set.
#pragma once

#include <cstdint>
#include <cstring>

namespace tempo::fast_math {
namespace {

// exp(x) as Cephes' expf: x = n ln2 + r with |r| <= ln2 / 2, e^r by a degree-6 polynomial, 2^n by the
// exponent bits. Relative error about 2e-7 over [-87, 88].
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

}  // namespace
}  // namespace tempo::fast_math
