// One model step of the paper's model (SI-TL, eight LSTM layers of 50 units and the fully connected layer,
// batch 1, the state kept from step to step): tempo's real-time engine (model/engine.h) against libtorch
// stepping the same weights with torch::nn::LSTM, in one binary. Counters: median and p99 of a step, us.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "artifact_of.h"
#include "model/engine.h"
#include "train/lstm_module.h"

namespace tempo {
namespace {

model::ModelSpec PaperSpec() {
  model::ModelSpec s;
  s.variant = model::Variant::kSITL;
  return s;
}

model::ModelArtifact PaperModel() {
  torch::manual_seed(1);
  train::VariantLstm m(PaperSpec());
  return ArtifactOf(m);
}

void Percentiles(benchmark::State& state, std::vector<double>& us) {
  std::sort(us.begin(), us.end());
  state.counters["median_us"] = us[us.size() / 2];
  state.counters["p99_us"] = us[static_cast<size_t>(0.99 * static_cast<double>(us.size() - 1))];
}

// The engine with the kernels PickKernels() chooses (the one tempo-run uses), and each build this CPU runs.
void EngineSteps(benchmark::State& state, const model::Kernels* kernels) {
  const model::ModelArtifact a = PaperModel();
  model::LstmEngine engine(a, kernels);
  state.SetLabel(engine.kernels_name());
  const float response[9] = {0.5f, 0.4f, 0.6f, 0.5f, 0.5f, 0.5f, 0.3f, 0.7f, 0.5f};
  const float task[3] = {1.0f, 0.0f, 0.0f};
  std::vector<double> us;
  us.reserve(1 << 21);
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(engine.StepNormalised(response, 0.4f, task));
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    if (us.size() % 1000 == 0) engine.Reset();  // rollouts are ~1000 steps
  }
  Percentiles(state, us);
}

void BM_ModelStepTempoEngine(benchmark::State& state) { EngineSteps(state, nullptr); }
BENCHMARK(BM_ModelStepTempoEngine)->MinTime(1.0);

void BM_ModelStepTempoEngineKernels(benchmark::State& state) {
  const auto all = model::AvailableKernels();
  EngineSteps(state, all[static_cast<size_t>(state.range(0)) % all.size()]);
}
BENCHMARK(BM_ModelStepTempoEngineKernels)->DenseRange(0, 2)->MinTime(0.5);

// libtorch: the lower stack, the last layer and the linear layer, stepped one input at a time with their
// (h, c) kept, as a C++ user of torch::nn::LSTM would run the model in a loop.
void BM_ModelStepLibtorch(benchmark::State& state) {
  torch::manual_seed(1);
  const model::ModelSpec s = PaperSpec();
  torch::nn::LSTM lower(
      torch::nn::LSTMOptions(s.first_input_size(), s.hidden).num_layers(s.lower_layers()).batch_first(true));
  torch::nn::LSTM last(torch::nn::LSTMOptions(s.hidden + s.late_command_size(), s.hidden).batch_first(true));
  torch::nn::Linear fc(s.hidden, s.output_features);
  torch::NoGradGuard no_grad;
  const torch::Tensor x = torch::rand({1, 1, s.first_input_size()});
  const torch::Tensor task = torch::tensor({1.0f, 0.0f, 0.0f}).view({1, 1, 3});
  auto zero = [&](int layers) {
    return std::make_tuple(torch::zeros({layers, 1, s.hidden}), torch::zeros({layers, 1, s.hidden}));
  };
  auto state_lower = zero(s.lower_layers());
  auto state_last = zero(1);
  std::vector<double> us;
  us.reserve(1 << 18);
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    auto [h, st] = lower->forward(x, state_lower);
    state_lower = st;
    auto [h2, st2] = last->forward(torch::cat({h, task}, 2), state_last);
    state_last = st2;
    benchmark::DoNotOptimize(fc->forward(h2).data_ptr<float>());
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  Percentiles(state, us);
}
BENCHMARK(BM_ModelStepLibtorch)->MinTime(1.0);

}  // namespace
}  // namespace tempo
BENCHMARK_MAIN();
