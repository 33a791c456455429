// tempo's fused LSTM layers (train/fused_lstm.h) against torch::nn::LSTM: the same initial weights under the
// same seed, the same outputs, and the same gradients of every parameter and of the input, for every
// variant at the paper's size, single- and multi-threaded, and at the edges (one step, one row).
#include <gtest/gtest.h>

#include "train/fused_lstm.h"
#include "train/lstm_module.h"

namespace tempo {
namespace {

model::ModelSpec Spec(model::Variant v, int layers, int hidden) {
  model::ModelSpec s;
  s.variant = v;
  s.layers = layers;
  s.hidden = hidden;
  return s;
}

// Largest |a - b| over the largest |b| (so 1e-4 means 1e-4 of the tensor's scale).
double RelativeDifference(const torch::Tensor& a, const torch::Tensor& b) {
  const double scale = std::max(b.abs().max().item<double>(), 1e-30);
  return (a - b).abs().max().item<double>() / scale;
}

struct Case {
  model::Variant variant;
  int threads;
};

class FusedAgainstLibtorch : public testing::TestWithParam<Case> {};

TEST_P(FusedAgainstLibtorch, SameWeightsOutputsAndGradientsAtThePapersSize) {
  const Case c = GetParam();
  torch::set_num_threads(c.threads);
  const model::ModelSpec spec = Spec(c.variant, 8, 50);
  torch::manual_seed(11);
  train::VariantLstm fused(spec, train::LstmBackend::kFused);
  torch::manual_seed(11);
  train::VariantLstm reference(spec, train::LstmBackend::kLibtorch);
  const auto pf = fused->named_parameters(), pr = reference->named_parameters();
  ASSERT_EQ(pf.size(), pr.size());
  for (size_t i = 0; i < pf.size(); ++i) {
    ASSERT_EQ(pf[i].key(), pr[i].key());
    EXPECT_TRUE(torch::equal(pf[i].value(), pr[i].value())) << pf[i].key() << ": another initial weight";
  }

  torch::manual_seed(5);
  const int64_t B = 37, T = 60;  // B odd, so that the threads' shares differ
  const torch::Tensor x = torch::rand({B, T, 9}), time = torch::rand({B, 1});
  const torch::Tensor task = torch::one_hot(torch::randint(0, 3, {B}), 3).to(torch::kFloat32);
  const torch::Tensor weight = torch::randn({B, T, 9});  // a loss that weighs every output differently
  const torch::Tensor of = fused->forward(x, time, task), orf = reference->forward(x, time, task);
  EXPECT_LT(RelativeDifference(of, orf), 1e-5);
  (of * weight).sum().backward();
  (orf * weight).sum().backward();
  for (size_t i = 0; i < pf.size(); ++i) {
    ASSERT_TRUE(pf[i].value().grad().defined()) << pf[i].key();
    EXPECT_LT(RelativeDifference(pf[i].value().grad(), pr[i].value().grad()), 1e-4) << pf[i].key();
  }
  torch::set_num_threads(1);
}

INSTANTIATE_TEST_SUITE_P(Variants, FusedAgainstLibtorch,
                         testing::Values(Case{model::Variant::kSITI, 1}, Case{model::Variant::kSLTL, 1},
                                         Case{model::Variant::kSITL, 1}, Case{model::Variant::kSLTI, 1},
                                         Case{model::Variant::kSITL, 2}),
                         [](const testing::TestParamInfo<Case>& param) {
                           std::string name = model::VariantName(param.param.variant);
                           name.erase(std::remove(name.begin(), name.end(), '-'), name.end());
                           return name + "_" + std::to_string(param.param.threads) + "threads";
                         });

// One layer with the input's gradient too, at the edges of the shapes.
TEST(FusedLstmLayer, InputGradientAndEdgeShapesMatchLibtorch) {
  for (const auto& [T, B] : std::vector<std::pair<int64_t, int64_t>>{{1, 1}, {1, 40}, {25, 1}, {30, 64}}) {
    for (const int threads : {1, 2}) {
      torch::set_num_threads(threads);
      torch::manual_seed(static_cast<uint64_t>(T * 100 + B));
      torch::nn::LSTM ref(torch::nn::LSTMOptions(7, 12));  // time major
      const torch::Tensor x0 = torch::randn({T, B, 7});
      const torch::Tensor xf = x0.clone().requires_grad_(true), xr = x0.clone().requires_grad_(true);
      auto p = ref->named_parameters();
      const torch::Tensor w_ih = p["weight_ih_l0"].detach().clone().requires_grad_(true);
      const torch::Tensor w_hh = p["weight_hh_l0"].detach().clone().requires_grad_(true);
      const torch::Tensor b_ih = p["bias_ih_l0"].detach().clone().requires_grad_(true);
      const torch::Tensor b_hh = p["bias_hh_l0"].detach().clone().requires_grad_(true);
      const torch::Tensor yf = train::FusedLstmLayer(xf, w_ih, w_hh, b_ih, b_hh);
      const torch::Tensor yr = std::get<0>(ref->forward(xr));
      const std::string where =
          "T=" + std::to_string(T) + " B=" + std::to_string(B) + " threads=" + std::to_string(threads);
      EXPECT_LT(RelativeDifference(yf, yr), 1e-5) << where;
      const torch::Tensor weight = torch::randn({T, B, 12});
      (yf * weight).sum().backward();
      (yr * weight).sum().backward();
      EXPECT_LT(RelativeDifference(xf.grad(), xr.grad()), 1e-4) << where;
      EXPECT_LT(RelativeDifference(w_ih.grad(), p["weight_ih_l0"].grad()), 1e-4) << where;
      EXPECT_LT(RelativeDifference(w_hh.grad(), p["weight_hh_l0"].grad()), 1e-4) << where;
      EXPECT_LT(RelativeDifference(b_ih.grad(), p["bias_ih_l0"].grad()), 1e-4) << where;
      EXPECT_LT(RelativeDifference(b_hh.grad(), p["bias_hh_l0"].grad()), 1e-4) << where;
    }
  }
  torch::set_num_threads(1);
}

// A training step on several threads gives the same bits every time (so that --resume and reruns end at
// the same weights there too).
TEST(FusedLstmLayer, TwoThreadsGiveTheSameGradientsEveryTime) {
  torch::set_num_threads(2);
  torch::manual_seed(21);
  torch::nn::LSTM ref(torch::nn::LSTMOptions(9, 50));
  auto p = ref->named_parameters();
  const torch::Tensor x = torch::randn({40, 100, 9}), weight = torch::randn({40, 100, 50});
  std::vector<torch::Tensor> first;
  for (int run = 0; run < 3; ++run) {
    std::vector<torch::Tensor> w;
    for (const char* name : {"weight_ih_l0", "weight_hh_l0", "bias_ih_l0", "bias_hh_l0"})
      w.push_back(p[name].detach().clone().requires_grad_(true));
    (train::FusedLstmLayer(x, w[0], w[1], w[2], w[3]) * weight).sum().backward();
    for (size_t i = 0; i < w.size(); ++i) {
      if (run == 0)
        first.push_back(w[i].grad());
      else
        EXPECT_TRUE(torch::equal(w[i].grad(), first[i])) << "parameter " << i << ", run " << run;
    }
  }
  torch::set_num_threads(1);
}

}  // namespace
}  // namespace tempo
