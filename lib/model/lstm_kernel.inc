// The kernels of lstm_kernel.h, included by lstm_kernel_generic.cpp, lstm_kernel_avx2.cpp and
// lstm_kernel_avx512.cpp, which define TEMPO_KERNEL_SUFFIX, TEMPO_KERNEL_NAME, TEMPO_KERNEL_LANES and
// TEMPO_KERNEL_MAX_BLOCK. Everything here has internal linkage or carries the suffix, so that the compiled
// versions never stand for one another at link time. The vectors are GCC's vector extensions, so one source
// serves every instruction set.
#include <array>
#include <cstring>
#include <utility>

#include "model/fast_math.h"
#include "model/lstm_kernel.h"

#define TEMPO_CAT2(a, b) a##b
#define TEMPO_CAT(a, b) TEMPO_CAT2(a, b)

namespace tempo::model {
namespace {

using fast_math::Sigmoid;
using fast_math::Tanh;

constexpr int kLanes = TEMPO_KERNEL_LANES;
constexpr int kMaxBlock = TEMPO_KERNEL_MAX_BLOCK;
typedef float Vec __attribute__((vector_size(kLanes * sizeof(float))));

inline Vec Load(const float* p) {
  Vec v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void Store(float* p, const Vec& v) { std::memcpy(p, &v, sizeof v); }
// Every lane = x. Written x - 0, which the compiler may fold to x: `Vec{} + x` may not be folded (-0 + 0 is
// +0), and GCC then emitted a scalar add and a register broadcast on the floating-point pipes for every
// column. x - 0 lets it broadcast straight from memory on a load port (AVX2, AVX-512), which made the
// paper's gate product 1.5x faster on this machine.
inline Vec Broadcast(float x) { return x - Vec{}; }

// out [M vectors] = bias + sum_k w_k z_k over one block's K runs of M vectors.
template <int M>
void BlockProduct(const float* __restrict w, const float* __restrict z, int K, const float* __restrict bias,
                  float* __restrict out) {
  Vec acc[M];
  for (int m = 0; m < M; ++m) acc[m] = Load(bias + m * kLanes);
  for (int k = 0; k < K; ++k) {
    const Vec zk = Broadcast(z[k]);
    const float* col = w + static_cast<std::size_t>(k) * M * kLanes;
    for (int m = 0; m < M; ++m) acc[m] += Load(col + m * kLanes) * zk;
  }
  for (int m = 0; m < M; ++m) Store(out + m * kLanes, acc[m]);
}

using BlockFn = void (*)(const float*, const float*, int, const float*, float*);
template <std::size_t... M>
constexpr auto BlockTable(std::index_sequence<M...>) {
  return std::array<BlockFn, sizeof...(M)>{&BlockProduct<static_cast<int>(M) + 1>...};
}
constexpr auto kBlocks = BlockTable(std::make_index_sequence<kMaxBlock>{});

void LstmStep(const LayerView& l, const float* __restrict z, float* __restrict gates, float* __restrict c,
              float* __restrict h) {
  const float* w = l.w;
  int row = 0;
  for (int b = 0; b < l.plan.blocks; ++b) {
    const int m = l.plan.BlockVectors(b);
    kBlocks[static_cast<std::size_t>(m - 1)](w, z, l.inputs, l.bias + row, gates + row);
    w += static_cast<std::size_t>(l.inputs) * static_cast<std::size_t>(m * kLanes);
    row += m * kLanes;
  }
  // One sigmoid over all rows, whole vectors: the g rows hold 2 g (see LayerView), and tanh(g) is
  // 2 sigmoid(2 g) - 1, the same float as Tanh(g) computes.
  for (int v = 0; v < l.plan.vectors; ++v) {
    float* s = gates + v * kLanes;
    for (int q = 0; q < kLanes; ++q) s[q] = Sigmoid(s[q]);
  }
  const int H = l.hidden;
  for (int j = 0; j < H; ++j) {
    const float i = gates[j], f = gates[H + j], g = 2.0f * gates[2 * H + j] - 1.0f, o = gates[3 * H + j];
    c[j] = f * c[j] + i * g;
    h[j] = o * Tanh(c[j]);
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
  static const Kernels k{&LstmStep, &Linear, TEMPO_KERNEL_NAME, kLanes, kMaxBlock};
  return k;
}

}  // namespace tempo::model
