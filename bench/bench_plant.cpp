// The arm's plant against MuJoCo stepping the same arm (tests/mujoco_arm.h, the model of the cross-check
// test), in one binary: the time to simulate 1 ms, and how far each is from a reference trajectory after 1 s.
//
// The motion is the cross-check's: frictionless and unforced from q = (0.1, 0.5, 1.0) rad,
// dq = (0.8, 0.5, -0.6) rad/s (MuJoCo has no model of the Touch's stiction). The reference is MuJoCo with
// RK4 at 1e-5 s. tempo's plant runs as the simulator runs it: 4 substeps of 0.25 ms a millisecond
// (semi-implicit Euler), with the trigonometry advanced between substeps. MuJoCo runs its default
// integrator (semi-implicit Euler) at 1 ms (its usual step) and at 0.25 ms (tempo's substep, so the same
// accuracy). Counters: realtime_factor (simulated over wall time) and tip_error_um after 1 s.
#include <benchmark/benchmark.h>

#include "mujoco_arm.h"
#include "sim/plant.h"

namespace tempo {
namespace {

using mjref::MjArm;
using robot::Vec3;

const Vec3 kQ0(0.1, 0.5, 1.0), kDq0(0.8, 0.5, -0.6);

robot::RobotParameters Arm() { return mjref::WithoutElbowRotor(/*frictionless=*/true); }

// tempo's plant: `ms` milliseconds from the start state, 4 substeps each.
Vec3 TempoTip(const robot::RobotModel& model, sim::PlantState& s, int ms) {
  const double h = 2.5e-4;
  for (int k = 0; k < ms; ++k) {
    robot::ArmTrig trig(s.q);
    Vec3 before = s.q;
    for (int j = 0; j < 4; ++j) {
      if (j > 0) {
        trig.Advance(s.q - before);
        before = s.q;
      }
      sim::PlantSubstep(model, trig, s, Vec3::Zero(), Vec3::Zero(), h);
    }
  }
  return model.TipPosition(s.q);
}

void Start(MjArm& arm, double dt, mjtIntegrator integrator) {
  arm.m()->opt.timestep = dt;
  arm.m()->opt.integrator = integrator;
  mj_resetData(arm.m(), arm.d());
  arm.Set(mjref::ToMuJoCo(kQ0), mjref::ToMuJoCo(kDq0));
  mj_forward(arm.m(), arm.d());
}

Vec3 MuJoCoTip(MjArm& arm, int steps) {
  for (int k = 0; k < steps; ++k) mj_step(arm.m(), arm.d());
  mj_kinematics(arm.m(), arm.d());
  return arm.Tip();
}

// The reference tip after 1 s.
const Vec3& ReferenceTip() {
  static const Vec3 tip = [] {
    MjArm arm(Arm());
    Start(arm, 1e-5, mjINT_RK4);
    return MuJoCoTip(arm, 100000);
  }();
  return tip;
}

void BM_PlantTempo(benchmark::State& state) {
  const robot::RobotModel model(Arm());
  sim::PlantState s = sim::MakePlantState(model, kQ0, kDq0);
  const double error_m = (TempoTip(model, s, 1000) - ReferenceTip()).norm();
  s = sim::MakePlantState(model, kQ0, kDq0);
  int ms = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(TempoTip(model, s, 1));
    if (++ms == 1000) {  // restart every simulated second, to stay on the measured trajectory
      s = sim::MakePlantState(model, kQ0, kDq0);
      ms = 0;
    }
  }
  state.counters["realtime_factor"] =
      benchmark::Counter(1e-3 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["tip_error_um"] = error_m * 1e6;
}
BENCHMARK(BM_PlantTempo);

// MuJoCo stepping 1 ms at `range(0)` microseconds a step.
void BM_PlantMuJoCo(benchmark::State& state) {
  const double dt = 1e-6 * static_cast<double>(state.range(0));
  const int steps = static_cast<int>(std::lround(1e-3 / dt));
  MjArm arm(Arm());
  if (!arm.ok()) {
    state.SkipWithError(arm.error().c_str());
    return;
  }
  Start(arm, dt, mjINT_EULER);
  const double error_m = (MuJoCoTip(arm, 1000 * steps) - ReferenceTip()).norm();
  Start(arm, dt, mjINT_EULER);
  int ms = 0;
  for (auto _ : state) {
    for (int k = 0; k < steps; ++k) mj_step(arm.m(), arm.d());
    benchmark::DoNotOptimize(arm.d()->qpos[0]);
    if (++ms == 1000) {
      Start(arm, dt, mjINT_EULER);
      ms = 0;
    }
  }
  state.counters["realtime_factor"] =
      benchmark::Counter(1e-3 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["tip_error_um"] = error_m * 1e6;
}
BENCHMARK(BM_PlantMuJoCo)->Arg(250)->Arg(1000);

}  // namespace
}  // namespace tempo
BENCHMARK_MAIN();
