// Simulation speed: the bilateral pair in simulated seconds per wall second, one plant substep, and one
// control tick of the replica over each way of reaching its device (in process, a device library, UDP).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>
#include <thread>
#include <vector>

#include "device/link.h"
#include "device/server.h"
#include "sim/arm.h"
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

// One control tick of the replica as the autonomous loop runs it (run/rollout.cpp): read the device's angles
// and step the observers, the DOB-compensated torque written, the period passed, the pen read; the replica
// commanded to hold a pose in the air. Arg 0: the simulator's Touch in process; 1: the same through its
// device library (control/tempo_device.h, dlopen); 2: the same over UDP on 127.0.0.1, a round trip per tick
// to a device server (sim/device_server.h, as tempo-device-sim serves it) on its own thread. Besides the
// mean, the counters p50_us, p99_us and max_us of the ticks' times, against the control period of 1000 us.
void BM_ReplicaTick(benchmark::State& state) {
  const SimConfig config;
  const robot::RobotModel truth(LoadRobotOf(config));
  const Vec3 q0(0.0, 0.3, 0.8);
  const device::Trial trial{&truth, &config, 7, q0};
  std::atomic<bool> stop{false};
  std::unique_ptr<device::DeviceServer> server;
  std::thread serving;
  device::DeviceLink link;
  link.plugin = TEMPO_SIM_DEVICE;
  if (state.range(0) == 2) {
    server = std::make_unique<device::DeviceServer>(device::DeviceServerOptions{});
    serving = std::thread([&] { server->Serve([&] { return stop.load(); }); });
    link.transport = device::DeviceLink::Transport::kUdp;
    link.host = "127.0.0.1";
    link.port = server->port();
    link.timeout_ms = 100.0;
  }
  {
    const std::unique_ptr<device::LinkedDevice> device =
        state.range(0) == 0 ? device::Simulated(trial) : device::Open(link, trial);
    control::ControlledArm arm(*device, ArmController(truth, truth, config.arm, config.rates));
    arm.Reset(Quantise(q0, truth.params().encoder_resolution_rad));
    const control::BilateralGains gains = config.gains;
    control::JointResponse command;
    command.q = q0;
    const Vec3& inertia = arm.controller().nominal().inertia_kgm2;
    double t_s = 0.0;
    Vec3 tip, force;
    std::vector<double> tick_us;
    tick_us.reserve(1 << 20);
    for (auto _ : state) {
      const auto start = std::chrono::steady_clock::now();
      const control::JointResponse now = arm.Sense();
      int saturated = 0;
      arm.Actuate(control::ReplicaTorqueReference(inertia, gains, command, now), &saturated);
      device->Advance(t_s);
      device->ReadPen(tip, force);
      benchmark::DoNotOptimize(tip);
      t_s += 1e-3;
      tick_us.push_back(
          std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count());
    }
    std::sort(tick_us.begin(), tick_us.end());
    auto at = [&](double q) {
      return tick_us[static_cast<size_t>(q * static_cast<double>(tick_us.size() - 1))];
    };
    state.counters["p50_us"] = at(0.5);
    state.counters["p99_us"] = at(0.99);
    state.counters["max_us"] = tick_us.back();
  }
  stop = true;
  if (serving.joinable()) serving.join();
  state.SetLabel(state.range(0) == 0   ? "in process"
                 : state.range(0) == 1 ? "device library"
                                       : "UDP 127.0.0.1");
}
BENCHMARK(BM_ReplicaTick)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace tempo::sim

BENCHMARK_MAIN();
