// The engine's kernels for any x86-64 (SSE2, 16 registers: blocks of up to 12 vectors), the choice between
// the builds, and the blocked layout they share.
#define TEMPO_KERNEL_SUFFIX Generic
#define TEMPO_KERNEL_NAME "generic"
#define TEMPO_KERNEL_LANES 4
#define TEMPO_KERNEL_MAX_BLOCK 12
#include "model/lstm_kernel.inc"

namespace tempo::model {

const Kernels& KernelsForAvx2();
const Kernels& KernelsForAvx512();

std::vector<const Kernels*> AvailableKernels() {
  std::vector<const Kernels*> all{&KernelsForGeneric()};
#if defined(__x86_64__) && defined(TEMPO_HAVE_SIMD_KERNELS)
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) all.push_back(&KernelsForAvx2());
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("fma")) all.push_back(&KernelsForAvx512());
#endif
  return all;
}

const Kernels& PickKernels() {
  static const Kernels* best = AvailableKernels().back();
  return *best;
}

BlockPlan PlanBlocks(int rows, int lanes, int max_block) {
  BlockPlan p;
  p.lanes = lanes;
  p.vectors = (rows + lanes - 1) / lanes;
  p.blocks = (p.vectors + max_block - 1) / max_block;
  return p;
}

std::vector<float> BlockedWeights(const BlockPlan& plan, int hidden, int input, const float* w_ih,
                                  const float* w_hh, const float* b_ih, const float* b_hh,
                                  std::vector<float>& bias) {
  const int rows = 4 * hidden, K = input + hidden;
  auto scale = [&](int r) { return r >= 2 * hidden && r < 3 * hidden ? 2.0f : 1.0f; };  // g rows doubled
  auto weight = [&](int r, int k) {  // fused [W_ih W_hh], 0 in the padding
    if (r >= rows) return 0.0f;
    return scale(r) * (k < input ? w_ih[r * input + k] : w_hh[r * hidden + (k - input)]);
  };
  std::vector<float> w(static_cast<std::size_t>(plan.rows()) * static_cast<std::size_t>(K));
  std::size_t at = 0;
  int row0 = 0;
  for (int b = 0; b < plan.blocks; ++b) {
    const int n = plan.BlockVectors(b) * plan.lanes;
    for (int k = 0; k < K; ++k)
      for (int r = row0; r < row0 + n; ++r) w[at++] = weight(r, k);
    row0 += n;
  }
  bias.assign(static_cast<std::size_t>(plan.rows()), 0.0f);
  for (int r = 0; r < rows; ++r) bias[static_cast<std::size_t>(r)] = scale(r) * (b_ih[r] + b_hh[r]);
  return w;
}

}  // namespace tempo::model
