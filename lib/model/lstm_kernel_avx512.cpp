// The engine's kernels for CPUs with AVX-512 (compiled with -mavx512f -mfma; 32 registers: blocks of up to
// 24 vectors, so that the paper's 200 gate rows are one block). PickKernels() calls it only where the CPU
// has AVX-512F.
#define TEMPO_KERNEL_SUFFIX Avx512
#define TEMPO_KERNEL_NAME "avx512"
#define TEMPO_KERNEL_LANES 16
#define TEMPO_KERNEL_MAX_BLOCK 24
#include "model/lstm_kernel.inc"
