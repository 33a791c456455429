// Simulation speed: the bilateral pair in simulated seconds per wall second, and one plant substep.
#include <benchmark/benchmark.h>

#include "sim/scenarios.h"

namespace tempo::sim {
namespace {

// The whole press-and-stroke scenario (5.5 s simulated): both arms, their controllers, the hand and the
// paper, at the default rates (1 kHz control, 4 plant substeps). Reported as a real-time factor.
void BM_BilateralPairRealtimeFactor(benchmark::State& state) {
  SimConfig config;
  config.rates.plant_substeps = static_cast<int>(state.range(0));
  const robot::RobotModel truth(LoadRobotOf(config));
  double simulated_s = 0.0;
  for (auto _ : state) {
    const BilateralMetrics m = RunPressAndStroke(truth, config, HandImpedance{});
    benchmark::DoNotOptimize(m);
    simulated_s += 5.5;
  }
  state.counters["realtime_factor"] = benchmark::Counter(simulated_s, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_BilateralPairRealtimeFactor)->Arg(4)->Arg(10)->Unit(benchmark::kMillisecond)->MinTime(1.0);

// One substep of one arm with friction, in contact-free motion.
void BM_PlantSubstep(benchmark::State& state) {
  SimConfig config;
  const robot::RobotModel truth(LoadRobotOf(config));
  PlantState s = MakePlantState(truth, Vec3(0.0, 0.4, 0.9), Vec3(0.3, -0.2, 0.4));
  const Vec3 tau(0.02, 0.08, 0.02);
  for (auto _ : state) {
    PlantSubstep(truth, robot::ArmTrig(s.q), s, tau, Vec3::Zero(), 2.5e-4);
    benchmark::DoNotOptimize(s);
    if (std::abs(s.q[1]) > 1.0) s = MakePlantState(truth, Vec3(0.0, 0.4, 0.9), Vec3(0.3, -0.2, 0.4));
  }
}
BENCHMARK(BM_PlantSubstep);

}  // namespace
}  // namespace tempo::sim

BENCHMARK_MAIN();
