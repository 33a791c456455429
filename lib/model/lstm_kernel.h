// The hot loop of the real-time engine (model/engine.h): one LSTM layer step and the output layer. Compiled
// three times from lstm_kernel.inc, for the baseline x86-64 (SSE2, 4 lanes), AVX2 with FMA (8 lanes) and
// AVX-512 (16 lanes); PickKernels() chooses at run time by what the CPU has. No allocation, no exception.
//
// The gates' matrix-vector product keeps its outputs in registers: the 4H gate rows are padded to whole
// vectors and cut into blocks of at most max_block vectors; a block's accumulators stay in registers while
// the layer's inputs stream past, so each weight is loaded once and nothing is stored until the block ends.
#pragma once

#include <vector>

namespace tempo::model {

// The row blocks of a layer's gate matrix for a kernel of `lanes` floats a vector and blocks of at most
// `max_block` vectors: `vectors` = ceil(4H / lanes), cut into as few blocks as fit, as even as possible
// (the first `vectors % blocks` one vector longer).
struct BlockPlan {
  int lanes = 0;
  int vectors = 0;
  int blocks = 0;
  int rows() const { return vectors * lanes; }  // 4H padded
  int BlockVectors(int b) const { return vectors / blocks + (b < vectors % blocks ? 1 : 0); }
};
BlockPlan PlanBlocks(int rows, int lanes, int max_block);

// One layer's weights, laid out for the step. With z = [x; h_prev] (K values) and the plan's blocks in
// order, block b's weights are K runs of BlockVectors(b) * lanes rows (column k of the fused matrix
// [W_ih W_hh] restricted to the block's rows, gates i, f, g, o as PyTorch orders them); padded rows are 0.
// bias = b_ih + b_hh, padded to plan.rows(). The rows of g (the cell candidate) hold twice their weights and
// bias, so that the step computes 2 g and gets tanh(g) = 2 sigmoid(2 g) - 1 from the one sigmoid it takes
// over all rows. Doubling is exact in floating point, so the gates are the same floats as without it.
struct LayerView {
  const float* w;
  const float* bias;
  int inputs;  // K = layer input + H
  int hidden;  // H
  BlockPlan plan;
};

struct Kernels {
  // gates (plan.rows() scratch) = bias + W z; c = f c + i g; h = o tanh(c).
  void (*lstm_step)(const LayerView& layer, const float* z, float* gates, float* c, float* h);
  // y (n values) = bias + W x, W row-major n x m.
  void (*linear)(const float* w, const float* bias, int n, int m, const float* x, float* y);
  const char* name;
  int lanes;      // floats a vector
  int max_block;  // vectors a block at most (accumulators in registers)
};

const Kernels& PickKernels();
// Every build this CPU runs, the generic one first (PickKernels() is the last).
std::vector<const Kernels*> AvailableKernels();

// Lays out one layer for `plan` (see LayerView): w_ih [4H, I] and w_hh [4H, H] row-major as PyTorch keeps
// them; returns the blocked weights and writes the padded bias.
std::vector<float> BlockedWeights(const BlockPlan& plan, int hidden, int input, const float* w_ih,
                                  const float* w_hh, const float* b_ih, const float* b_hh,
                                  std::vector<float>& bias);

}  // namespace tempo::model
