// The engine's kernels for CPUs with AVX2 and FMA (this file is compiled with -mavx2 -mfma; PickKernels()
// calls it only where the CPU has both).
#define TEMPO_KERNEL_SUFFIX Avx2
#define TEMPO_KERNEL_NAME "avx2+fma"
#include "model/lstm_kernel.inc"
