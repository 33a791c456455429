// The plant integrator: energy conservation of the frictionless arm, convergence in the substep, stiction.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/version.h"
#include "robot/friction.h"
#include "sim/plant.h"

namespace tempo::sim {
namespace {

using robot::RobotModel;
using robot::RobotParameters;

RobotParameters Frictionless() {
  // No friction and no end stops: a conservative system.
  const nlohmann::json patch = {
      {"friction", {{"coulomb_Nm", {0, 0, 0}}, {"viscous_Nms_per_rad", {0, 0, 0}}}},
      {"joint_limits", {{"stiffness_Nm_per_rad", 0.0}, {"damping_Nms_per_rad", 0.0}}}};
  return robot::LoadRobotParameters(DataDir() + "/robots/touch.json", &patch);
}

// Worst absolute energy error (J) over `duration_s` of free, unforced motion from a fast swing
// (about 2 rad/s per joint, kinetic energy 5.1 mJ, total 22.9 mJ).
double WorstEnergyError(const RobotModel& m, double dt, double duration_s) {
  PlantState s = MakePlantState(m, Vec3(0.0, 0.5, 1.0), Vec3(1.5, 1.0, -2.0));
  const double e0 = MechanicalEnergy(m, s);
  const int steps = static_cast<int>(duration_s / dt + 0.5);
  double worst = 0.0;
  for (int k = 0; k < steps; ++k) {
    PlantSubstep(m, robot::ArmTrig(s.q), s, Vec3::Zero(), Vec3::Zero(), dt);
    worst = std::max(worst, std::abs(MechanicalEnergy(m, s) - e0));
  }
  return worst;
}

TEST(Plant, FrictionlessUnforcedArmConservesEnergyOverTenSeconds) {
  const RobotModel m(Frictionless());
  // At the default 10 kHz substeps semi-implicit Euler keeps the error bounded: measured 1.6e-4 J worst
  // over 10 s (0.7 % of the total energy). The bound leaves room for platform differences only.
  const double error = WorstEnergyError(m, 1e-4, 10.0);
  RecordProperty("energy_error_J", std::to_string(error));
  EXPECT_LT(error, 2.5e-4);
}

TEST(Plant, EnergyErrorShrinksLinearlyAsTheSubstepShrinks) {
  // First order: halving the substep about halves the error (measured ratios 0.50 over 2 s).
  const RobotModel m(Frictionless());
  double previous = WorstEnergyError(m, 2e-4, 2.0);
  for (double dt : {1e-4, 5e-5, 2.5e-5}) {
    const double e = WorstEnergyError(m, dt, 2.0);
    EXPECT_LT(e, 0.6 * previous) << "dt " << dt;
    EXPECT_GT(e, 0.4 * previous) << "dt " << dt;
    previous = e;
  }
}

// Holds joint `joint` of a gravity-compensated arm with an extra torque `extra` and returns how far it moved.
double MotionUnderTorque(int joint, double extra, double duration_s = 1.0) {
  const RobotModel m(robot::LoadRobotParameters(DataDir() + "/robots/touch.json"));
  PlantState s = MakePlantState(m, Vec3(0.1, 0.4, 0.9));
  const Vec3 q0 = s.q;
  const double dt = 1e-4;
  for (int k = 0; k < static_cast<int>(duration_s / dt); ++k) {
    const robot::ArmTrig t(s.q);
    Vec3 tau = m.Gravity(t);
    tau[joint] += extra;
    PlantSubstep(m, t, s, tau, Vec3::Zero(), dt);
  }
  return (s.q - q0).cwiseAbs().maxCoeff();
}

TEST(Plant, ATorqueBelowBreakawayKeepsEachJointExactlyStill) {
  const auto f = robot::LoadRobotParameters(DataDir() + "/robots/touch.json").friction;
  for (int j = 0; j < robot::kDof; ++j) {
    const double breakaway = robot::BreakawayTorque(f, j);
    EXPECT_EQ(MotionUnderTorque(j, 0.9 * breakaway), 0.0) << "joint " << j + 1;
    EXPECT_EQ(MotionUnderTorque(j, -0.9 * breakaway), 0.0) << "joint " << j + 1;
  }
}

TEST(Plant, ATorqueAboveBreakawayMovesTheJoint) {
  const auto f = robot::LoadRobotParameters(DataDir() + "/robots/touch.json").friction;
  for (int j = 0; j < robot::kDof; ++j) {
    const double breakaway = robot::BreakawayTorque(f, j);
    EXPECT_GT(MotionUnderTorque(j, 1.1 * breakaway, 0.2), 1e-3) << "joint " << j + 1;
    EXPECT_GT(MotionUnderTorque(j, -1.1 * breakaway, 0.2), 1e-3) << "joint " << j + 1;
  }
}

TEST(Plant, ASlidingJointComesToRestAndStaysWithoutChatter) {
  // Joint 1 spun up and left to friction alone must stop and then not move at all.
  const RobotModel m(robot::LoadRobotParameters(DataDir() + "/robots/touch.json"));
  PlantState s = MakePlantState(m, Vec3(0.0, 0.4, 0.9), Vec3(0.5, 0.0, 0.0));
  const double dt = 1e-4;
  for (int k = 0; k < 10000; ++k) {
    const robot::ArmTrig t(s.q);
    PlantSubstep(m, t, s, m.Gravity(t), Vec3::Zero(), dt);
  }
  EXPECT_TRUE(s.stuck[0]);
  const double q1 = s.q[0];
  int sign_changes = 0;
  double last_dq = 0.0;
  for (int k = 0; k < 10000; ++k) {
    const robot::ArmTrig t(s.q);
    PlantSubstep(m, t, s, m.Gravity(t), Vec3::Zero(), dt);
    sign_changes += (s.dq[0] * last_dq < 0.0);
    last_dq = s.dq[0];
  }
  EXPECT_EQ(s.q[0], q1);
  EXPECT_EQ(sign_changes, 0);
}

TEST(Plant, SaturationClampsEachJointToTheTorqueLimit) {
  const RobotModel m(robot::LoadRobotParameters(DataDir() + "/robots/touch.json"));
  int n = 0;
  const Vec3 t = SaturateTorque(m, Vec3(1.0, -0.2, -0.9), &n);
  EXPECT_EQ(t, Vec3(0.35, -0.2, -0.35));
  EXPECT_EQ(n, 2);
}

}  // namespace
}  // namespace tempo::sim
