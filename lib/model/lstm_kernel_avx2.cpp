// The engine's kernels for CPUs with AVX2 and FMA (compiled with -mavx2 -mfma; 16 registers: blocks of up
// to 12 vectors). PickKernels() calls it only where the CPU has both.
#define TEMPO_KERNEL_SUFFIX Avx2
#define TEMPO_KERNEL_NAME "avx2+fma"
#define TEMPO_KERNEL_LANES 8
#define TEMPO_KERNEL_MAX_BLOCK 12
#include "model/lstm_kernel.inc"
