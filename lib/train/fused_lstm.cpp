#include "train/fused_lstm.h"

#include <cblas.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "model/fast_math.h"

namespace tempo::train {

namespace {

using fast_math::Sigmoid;
using fast_math::Tanh;
using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

// C (m x n) = A' B' + beta C, all row-major; A' = A or its transpose (ta), B' likewise.
void Gemm(bool ta, bool tb, int64_t m, int64_t n, int64_t k, const float* a, int64_t lda, const float* b,
          int64_t ldb, float beta, float* c, int64_t ldc) {
  if (m == 0 || n == 0) return;
  cblas_sgemm(CblasRowMajor, ta ? CblasTrans : CblasNoTrans, tb ? CblasTrans : CblasNoTrans,
              static_cast<int>(m), static_cast<int>(n), static_cast<int>(k), 1.0f, a, static_cast<int>(lda),
              b, static_cast<int>(ldb), beta, c, static_cast<int>(ldc));
}

// The number of chunks ForChunks cuts `rows` into: one per intra-op thread, each at least min_rows long.
int64_t Chunks(int64_t rows, int64_t min_rows) {
  return std::max<int64_t>(1, std::min<int64_t>(at::get_num_threads(), rows / min_rows));
}

// Runs f(chunk, r0, r1) for the Chunks(rows, min_rows) chunks of [0, rows), in parallel.
template <class F>
void ForChunks(int64_t rows, int64_t min_rows, const F& f) {
  const int64_t chunks = Chunks(rows, min_rows);
  if (chunks == 1) {
    f(int64_t{0}, int64_t{0}, rows);
    return;
  }
  at::parallel_for(0, chunks, 1, [&](int64_t c0, int64_t c1) {
    for (int64_t c = c0; c < c1; ++c) f(c, rows * c / chunks, rows * (c + 1) / chunks);
  });
}

// Rows of a batch the recurrence gives to one thread at least: below this a thread's share of a step's
// product is too small to pay for the split.
constexpr int64_t kMinRowsPerThread = 16;

// The gate loops are most of the layer's time outside the matrix products: compiled for AVX-512, for AVX2
// with FMA and for the baseline, and picked at load time by what the CPU has (GCC's target_clones).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define TEMPO_GATE_CLONES __attribute__((target_clones("avx512f", "avx2,fma", "default")))
#else
#define TEMPO_GATE_CLONES
#endif

// One row of one step, forward: the gates' pre-activations g [4H] (i, f, g, o; without the bias) become
// their activations; c = f c_prev + i g, tc = tanh(c), h = o tc.
TEMPO_GATE_CLONES void GatesForward(int64_t H, float* g, const float* __restrict bias,
                                    const float* __restrict c_prev, float* __restrict c, float* __restrict tc,
                                    float* __restrict h) {
  float* __restrict gi = g;
  float* __restrict gf = g + H;
  float* __restrict gg = g + 2 * H;
  float* __restrict go = g + 3 * H;
  for (int64_t j = 0; j < H; ++j) {
    const float i = Sigmoid(gi[j] + bias[j]), f = Sigmoid(gf[j] + bias[H + j]),
                cell = Tanh(gg[j] + bias[2 * H + j]), o = Sigmoid(go[j] + bias[3 * H + j]);
    gi[j] = i;
    gf[j] = f;
    gg[j] = cell;
    go[j] = o;
    const float cv = f * c_prev[j] + i * cell;
    const float tv = Tanh(cv);
    c[j] = cv;
    tc[j] = tv;
    h[j] = o * tv;
  }
}

// One row of one step, backward: from the activated gates a [4H], c_prev, tanh(c), the output's gradient dy
// and the carried dh (from the next step) and dc, the gates' pre-activation gradients dg [4H]; dc becomes
// the gradient of c_prev; db [4H] accumulates dg. dh is overwritten by the caller (dg W_hh).
TEMPO_GATE_CLONES void GatesBackward(int64_t H, const float* a, const float* __restrict c_prev,
                                     const float* __restrict tc, const float* __restrict dy,
                                     const float* __restrict dh, float* __restrict dc, float* dg,
                                     float* __restrict db) {
  const float* __restrict ai = a;
  const float* __restrict af = a + H;
  const float* __restrict ag = a + 2 * H;
  const float* __restrict ao = a + 3 * H;
  float* __restrict di = dg;
  float* __restrict df = dg + H;
  float* __restrict dgg = dg + 2 * H;
  float* __restrict d_o = dg + 3 * H;
  for (int64_t j = 0; j < H; ++j) {
    const float i = ai[j], f = af[j], cell = ag[j], o = ao[j], tv = tc[j];
    const float dht = dy[j] + dh[j];
    const float dct = dc[j] + dht * o * (1.0f - tv * tv);
    di[j] = dct * cell * i * (1.0f - i);
    df[j] = dct * c_prev[j] * f * (1.0f - f);
    dgg[j] = dct * i * (1.0f - cell * cell);
    d_o[j] = dht * tv * o * (1.0f - o);
    dc[j] = dct * f;
  }
  for (int64_t j = 0; j < 4 * H; ++j) db[j] += dg[j];
}

struct LayerFunction : public torch::autograd::Function<LayerFunction> {
  // Saved for backward: x, the weights, the activated gates [T, B, 4H], c and tanh(c) [T, B, H], h.
  static torch::Tensor forward(AutogradContext* ctx, const torch::Tensor& x_in, const torch::Tensor& w_ih_in,
                               const torch::Tensor& w_hh_in, const torch::Tensor& b_ih,
                               const torch::Tensor& b_hh) {
    TORCH_CHECK(x_in.dim() == 3 && x_in.scalar_type() == torch::kFloat32,
                "FusedLstmLayer: x [T, B, I] float32");
    const torch::Tensor x = x_in.contiguous(), w_ih = w_ih_in.contiguous(), w_hh = w_hh_in.contiguous();
    const int64_t T = x.size(0), B = x.size(1), I = x.size(2), H = w_hh.size(1), G = 4 * H;
    TORCH_CHECK(w_ih.size(0) == G && w_ih.size(1) == I && w_hh.size(0) == G, "FusedLstmLayer: weight shapes");

    const torch::Tensor bias = (b_ih + b_hh).contiguous();
    torch::Tensor gates = torch::empty({T, B, G}, x.options());
    torch::Tensor c = torch::empty({T, B, H}, x.options());
    torch::Tensor tc = torch::empty({T, B, H}, x.options());
    torch::Tensor h = torch::empty({T, B, H}, x.options());
    float* pg = gates.data_ptr<float>();
    float* pc = c.data_ptr<float>();
    float* ptc = tc.data_ptr<float>();
    float* ph = h.data_ptr<float>();
    const float* px = x.data_ptr<float>();
    const float* pwih = w_ih.data_ptr<float>();
    const float* pwhh = w_hh.data_ptr<float>();
    const float* pbias = bias.data_ptr<float>();

    // The input projections of all steps: gates = x W_ih^T (the bias joins in the gate loop).
    ForChunks(T * B, kMinRowsPerThread, [&](int64_t, int64_t r0, int64_t r1) {
      Gemm(false, true, r1 - r0, G, I, px + r0 * I, I, pwih, I, 0.0f, pg + r0 * G, G);
    });
    const std::vector<float> zeros(static_cast<size_t>(H), 0.0f);  // c before the first step
    ForChunks(B, kMinRowsPerThread, [&](int64_t, int64_t r0, int64_t r1) {
      const int64_t n = r1 - r0;
      for (int64_t t = 0; t < T; ++t) {
        float* g = pg + (t * B + r0) * G;
        if (t > 0) Gemm(false, true, n, G, H, ph + ((t - 1) * B + r0) * H, H, pwhh, H, 1.0f, g, G);
        for (int64_t b = 0; b < n; ++b) {
          const int64_t row = (t * B + r0 + b) * H;
          GatesForward(H, g + b * G, pbias, t > 0 ? pc + row - B * H : zeros.data(), pc + row, ptc + row,
                       ph + row);
        }
      }
    });
    ctx->save_for_backward({x, w_ih, w_hh, gates, c, tc, h});
    return h;
  }

  // One function, as forward is: backpropagation through time is one loop over the saved gates, its
  // buffers shared by every step; split, the pieces would pass a dozen tensors and pointers between them.
  static variable_list backward(AutogradContext* ctx, variable_list grad_out) {
    const variable_list saved = ctx->get_saved_variables();
    const torch::Tensor &x = saved[0], &w_ih = saved[1], &w_hh = saved[2], &gates = saved[3], &c = saved[4],
                        &tc = saved[5], &h = saved[6];
    const int64_t T = x.size(0), B = x.size(1), I = x.size(2), H = w_hh.size(1), G = 4 * H;
    const torch::Tensor dy = grad_out[0].contiguous();
    torch::Tensor dgates = torch::empty({T, B, G}, x.options());
    const float* pdy = dy.data_ptr<float>();
    const float* pg = gates.data_ptr<float>();
    const float* pc = c.data_ptr<float>();
    const float* ptc = tc.data_ptr<float>();
    const float* ph = h.data_ptr<float>();
    const float* px = x.data_ptr<float>();
    const float* pwih = w_ih.data_ptr<float>();
    const float* pwhh = w_hh.data_ptr<float>();
    float* pdg = dgates.data_ptr<float>();

    // Through time, in reverse: dh (from the next step) and dc are carried per row; each chunk of rows sums
    // its bias gradient apart, and the chunks' sums are added in chunk order (so that a run on N threads
    // gives the same bits every time).
    const std::vector<float> zeros(static_cast<size_t>(H), 0.0f);
    std::vector<std::vector<float>> db_chunks(static_cast<size_t>(Chunks(B, kMinRowsPerThread)),
                                              std::vector<float>(static_cast<size_t>(G), 0.0f));
    ForChunks(B, kMinRowsPerThread, [&](int64_t chunk, int64_t r0, int64_t r1) {
      const int64_t n = r1 - r0;
      std::vector<float> dh(static_cast<size_t>(n * H), 0.0f), dc(static_cast<size_t>(n * H), 0.0f);
      std::vector<float>& db_rows = db_chunks[static_cast<size_t>(chunk)];
      for (int64_t t = T - 1; t >= 0; --t) {
        float* dg = pdg + (t * B + r0) * G;
        for (int64_t b = 0; b < n; ++b) {
          const int64_t row = (t * B + r0 + b) * H;
          GatesBackward(H, pg + (t * B + r0 + b) * G, t > 0 ? pc + row - B * H : zeros.data(), ptc + row,
                        pdy + row, dh.data() + b * H, dc.data() + b * H, dg + b * G, db_rows.data());
        }
        // dh of the previous step: dgates W_hh.
        if (t > 0) Gemm(false, false, n, H, G, dg, G, pwhh, H, 0.0f, dh.data(), H);
      }
    });
    torch::Tensor db = torch::zeros({G}, x.options());
    float* pdb = db.data_ptr<float>();
    for (const std::vector<float>& part : db_chunks)
      for (int64_t j = 0; j < G; ++j) pdb[j] += part[static_cast<size_t>(j)];

    // Weight gradients of all steps at once, split over the gate rows: dW_ih = dgates^T x,
    // dW_hh = dgates[1:]^T h[:-1].
    torch::Tensor dw_ih = torch::empty_like(w_ih), dw_hh = torch::empty_like(w_hh);
    float* pdwih = dw_ih.data_ptr<float>();
    float* pdwhh = dw_hh.data_ptr<float>();
    ForChunks(G, 8, [&](int64_t, int64_t r0, int64_t r1) {
      Gemm(true, false, r1 - r0, I, T * B, pdg + r0, G, px, I, 0.0f, pdwih + r0 * I, I);
      if (T > 1)
        Gemm(true, false, r1 - r0, H, (T - 1) * B, pdg + B * G + r0, G, ph, H, 0.0f, pdwhh + r0 * H, H);
      else
        std::fill(pdwhh + r0 * H, pdwhh + r1 * H, 0.0f);
    });
    torch::Tensor dx;
    if (ctx->needs_input_grad(0)) {
      dx = torch::empty_like(x);
      float* pdx = dx.data_ptr<float>();
      ForChunks(T * B, kMinRowsPerThread, [&](int64_t, int64_t r0, int64_t r1) {
        Gemm(false, false, r1 - r0, I, G, pdg + r0 * G, G, pwih, I, 0.0f, pdx + r0 * I, I);
      });
    }
    // One tensor each: autograd may keep a returned gradient as the parameter's .grad.
    return {dx, dw_ih, dw_hh, db, db.clone()};
  }
};

}  // namespace

torch::Tensor FusedLstmLayer(const torch::Tensor& x, const torch::Tensor& w_ih, const torch::Tensor& w_hh,
                             const torch::Tensor& b_ih, const torch::Tensor& b_hh) {
  return LayerFunction::apply(x, w_ih, w_hh, b_ih, b_hh);
}

FusedLstmImpl::FusedLstmImpl(int64_t input_size, int64_t hidden, int64_t layers) {
  for (int64_t l = 0; l < layers; ++l) {
    const int64_t in = l == 0 ? input_size : hidden;
    const std::string s = std::to_string(l);
    w_ih_.push_back(register_parameter("weight_ih_l" + s, torch::empty({4 * hidden, in})));
    w_hh_.push_back(register_parameter("weight_hh_l" + s, torch::empty({4 * hidden, hidden})));
    b_ih_.push_back(register_parameter("bias_ih_l" + s, torch::empty({4 * hidden})));
    b_hh_.push_back(register_parameter("bias_hh_l" + s, torch::empty({4 * hidden})));
  }
  torch::NoGradGuard no_grad;
  const double stdv = 1.0 / std::sqrt(static_cast<double>(hidden));
  for (auto& p : parameters()) p.uniform_(-stdv, stdv);
}

torch::Tensor FusedLstmImpl::forward(const torch::Tensor& x) {
  torch::Tensor y = x.transpose(0, 1).contiguous();
  for (size_t l = 0; l < w_ih_.size(); ++l) y = FusedLstmLayer(y, w_ih_[l], w_hh_[l], b_ih_[l], b_hh_[l]);
  return y.transpose(0, 1);
}

}  // namespace tempo::train
