// The engine's kernels for any x86-64 (SSE2), and the choice between them and the AVX2 ones.
#define TEMPO_KERNEL_SUFFIX Generic
#define TEMPO_KERNEL_NAME "generic"
#include "model/lstm_kernel.inc"

namespace tempo::model {

const Kernels& KernelsForAvx2();

const Kernels& GenericKernels() { return KernelsForGeneric(); }

const Kernels& PickKernels() {
#if defined(__x86_64__) && defined(TEMPO_HAVE_AVX2_KERNELS)
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return KernelsForAvx2();
#endif
  return KernelsForGeneric();
}

}  // namespace tempo::model
