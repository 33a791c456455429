// One model step of the paper's model (SI-TL, eight LSTM layers of 50 units and the fully connected layer,
// batch 1, the state kept from step to step): tempo's real-time engine (model/engine.h) against libtorch
// stepping the same weights with torch::nn::LSTM, in one binary, and the memory bound of a step (reading
// its weights once). Counters: median and p99 of a step, us.
#include <benchmark/benchmark.h>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <chrono>
#include <string>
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

#if defined(__x86_64__)
__attribute__((target("avx512f"))) float SumAvx512(const float* w, std::size_t n) {
  __m512 s[16];
  for (__m512& v : s) v = _mm512_set1_ps(0.0f);
  for (std::size_t i = 0; i + 256 <= n; i += 256)
    for (int j = 0; j < 16; ++j) s[j] = _mm512_add_ps(s[j], _mm512_load_ps(w + i + 16 * j));
  for (int j = 1; j < 16; ++j) s[0] = _mm512_add_ps(s[0], s[j]);
  alignas(64) float lanes[16];
  _mm512_store_ps(lanes, s[0]);
  float total = 0.0f;
  for (float x : lanes) total += x;
  return total;
}

// The memory bound of a step: reading the engine's weights once with independent vector sums (no product,
// no gates), from a buffer of the same size and alignment. A step cannot beat it while the weights do not
// fit in L1.
void BM_ModelWeightsRead(benchmark::State& state) {
  if (!__builtin_cpu_supports("avx512f")) {
    state.SkipWithError("needs AVX-512");
    return;
  }
  const std::size_t n = model::LstmEngine(PaperModel()).weight_bytes() / sizeof(float);
  std::vector<float, model::CacheLineAllocator<float>> w(n, 1e-3f);
  state.SetLabel(std::to_string(n * sizeof(float) / 1024) + " kB, AVX-512");
  std::vector<double> us;
  us.reserve(1 << 21);
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(SumAvx512(w.data(), n));
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  Percentiles(state, us);
}
BENCHMARK(BM_ModelWeightsRead)->MinTime(1.0);
#endif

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
