// Kinematics and Lagrangian dynamics of the Touch against finite differences and closed-form properties.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>
#include <random>

#include "core/error.h"
#include "core/version.h"
#include "robot/touch_model.h"

namespace tempo::robot {
namespace {

RobotModel DefaultModel() { return RobotModel(LoadRobotParameters(DataDir() + "/robots/touch.json")); }

// Random poses inside the joint limits, and velocities of a few rad/s.
std::vector<std::pair<Vec3, Vec3>> Samples(const RobotModel& m, int n) {
  std::mt19937 rng(7);
  const auto& L = m.params().limits;
  std::uniform_real_distribution<double> u(0.0, 1.0), v(-3.0, 3.0);
  std::vector<std::pair<Vec3, Vec3>> out;
  while (static_cast<int>(out.size()) < n) {
    const double q1 = L.q1_rad[0] + u(rng) * (L.q1_rad[1] - L.q1_rad[0]);
    const double q2 = L.q2_rad[0] + u(rng) * (L.q2_rad[1] - L.q2_rad[0]);
    const double e = L.q3_minus_q2_rad[0] + u(rng) * (L.q3_minus_q2_rad[1] - L.q3_minus_q2_rad[0]);
    out.push_back({Vec3(q1, q2, q2 + e), Vec3(v(rng), v(rng), v(rng))});
  }
  return out;
}

TEST(TouchKinematics, MatchesTheOpenHapticsFormulaAtAKnownPose) {
  const RobotModel m = DefaultModel();
  // q2 = 0, q3 = pi/2: both links horizontal and forward, so the tip is at x = l1 + l2, z = 0.
  const Vec3 tip = m.TipPosition(Vec3(0.0, 0.0, M_PI / 2));
  EXPECT_NEAR(tip.x(), 0.134 + 0.1325, 1e-12);
  EXPECT_NEAR(tip.y(), 0.0, 1e-12);
  EXPECT_NEAR(tip.z(), 0.0, 1e-12);
  // q3 = 0: the lower arm hangs straight down.
  EXPECT_NEAR(m.TipPosition(Vec3(0.0, 0.0, 0.0)).z(), -0.1325, 1e-12);
}

TEST(TouchKinematics, JacobianAgreesWithFiniteDifferences) {
  const RobotModel m = DefaultModel();
  const double h = 1e-6;
  for (const auto& [q, dq] : Samples(m, 50)) {
    const Mat3 J = m.TipJacobian(q);
    for (int k = 0; k < kDof; ++k) {
      const Vec3 e = Vec3::Unit(k) * h;
      const Vec3 fd = (m.TipPosition(Vec3(q + e)) - m.TipPosition(Vec3(q - e))) / (2 * h);
      EXPECT_LT((J.col(k) - fd).norm(), 1e-8) << "column " << k;
    }
  }
}

TEST(ArmTrig, AdvancingBySmallAnglesMatchesTheLibraryToRounding) {
  for (const auto& [q, dq] : Samples(DefaultModel(), 50)) {
    ArmTrig t(q);
    Vec3 qk = q;
    for (int k = 0; k < 4; ++k) {  // a tick's substeps at 3 rad/s
      const Vec3 delta = dq * 2.5e-4;
      t.Advance(delta);
      qk += delta;
    }
    const ArmTrig exact(qk);
    for (double e : {t.s1 - exact.s1, t.c1 - exact.c1, t.s2 - exact.s2, t.c2 - exact.c2, t.s3 - exact.s3,
                     t.c3 - exact.c3, t.s32 - exact.s32, t.c32 - exact.c32})
      EXPECT_LT(std::abs(e), 2e-15);
  }
}

TEST(TouchKinematics, InverseKinematicsInvertsForwardKinematicsInsideTheLimits) {
  const RobotModel m = DefaultModel();
  for (const auto& [q, dq] : Samples(m, 200)) {
    Vec3 back;
    ASSERT_TRUE(m.InverseKinematics(m.TipPosition(q), back));
    EXPECT_LT((back - q).norm(), 1e-9) << q.transpose();
  }
  Vec3 unused;
  EXPECT_FALSE(m.InverseKinematics(Vec3(0.5, 0.0, 0.0), unused));
}

TEST(TouchDynamics, MassMatrixIsSymmetricPositiveDefiniteAcrossTheWorkspace) {
  const RobotModel m = DefaultModel();
  for (const auto& [q, dq] : Samples(m, 500)) {
    const Mat3 M = m.MassMatrix(q);
    EXPECT_LT((M - M.transpose()).norm(), 1e-15);
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(M);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 1e-4) << "M(q) must stay well conditioned, q = " << q.transpose();
  }
}

TEST(TouchDynamics, MassMatrixDerivativesAgreeWithFiniteDifferences) {
  const RobotModel m = DefaultModel();
  const double h = 1e-6;
  for (const auto& [q, dq] : Samples(m, 50)) {
    const auto d = m.MassMatrixDerivatives(ArmTrig(q));
    for (int k = 0; k < kDof; ++k) {
      const Vec3 e = Vec3::Unit(k) * h;
      const Mat3 fd = (m.MassMatrix(Vec3(q + e)) - m.MassMatrix(Vec3(q - e))) / (2 * h);
      EXPECT_LT((d[k] - fd).norm(), 1e-9) << "dM/dq" << k + 1;
    }
  }
}

TEST(TouchDynamics, GravityIsTheGradientOfThePotential) {
  const RobotModel m = DefaultModel();
  const double h = 1e-6;
  for (const auto& [q, dq] : Samples(m, 50)) {
    for (int k = 0; k < kDof; ++k) {
      const Vec3 e = Vec3::Unit(k) * h;
      const double fd = (m.PotentialEnergy(ArmTrig(q + e)) - m.PotentialEnergy(ArmTrig(q - e))) / (2 * h);
      EXPECT_NEAR(m.Gravity(q)[k], fd, 1e-9);
    }
  }
  // docs/design.md ("The robot and its simulator"): about 0.07 N m on joint 2 and 0.03 N m on joint 3 at
  // worst.
  EXPECT_NEAR(m.Gravity(Vec3(0, 0, 0))[1], 0.072, 0.003);
  EXPECT_NEAR(m.Gravity(Vec3(0, 0, M_PI / 2))[2], 0.031, 0.002);
}

TEST(TouchDynamics, ClosedFormCoriolisEqualsTheChristoffelMatrixTimesVelocity) {
  const RobotModel m = DefaultModel();
  for (const auto& [q, dq] : Samples(m, 100)) {
    const ArmTrig t(q);
    EXPECT_LT((m.CoriolisCentrifugal(t, dq) - m.CoriolisMatrix(t, dq) * dq).norm(), 1e-12);
  }
}

TEST(TouchDynamics, MassMatrixRateMinusTwiceCoriolisIsSkewSymmetric) {
  const RobotModel m = DefaultModel();
  for (const auto& [q, dq] : Samples(m, 100)) {
    const ArmTrig t(q);
    const auto d = m.MassMatrixDerivatives(t);
    const Mat3 Mdot = d[0] * dq[0] + d[1] * dq[1] + d[2] * dq[2];
    const Mat3 N = Mdot - 2.0 * m.CoriolisMatrix(t, dq);
    EXPECT_LT((N + N.transpose()).norm(), 1e-12);
  }
}

TEST(TouchDynamics, JointLimitTorquePushesBackOnlyBeyondTheLimits) {
  const RobotModel m = DefaultModel();
  EXPECT_EQ(m.JointLimitTorque(Vec3(0.0, 0.5, 0.8), Vec3::Zero()), Vec3::Zero());
  EXPECT_LT(m.JointLimitTorque(Vec3(1.1, 0.5, 0.8), Vec3::Zero())[0], 0.0);
  // Elbow beyond its upper limit (q3 - q2 > 1.25): pushes q3 down and q2 up.
  const Vec3 t = m.JointLimitTorque(Vec3(0.0, 0.2, 1.6), Vec3::Zero());
  EXPECT_LT(t[2], 0.0);
  EXPECT_GT(t[1], 0.0);
}

TEST(RobotParameters, RoundTripThroughJson) {
  const RobotParameters p = LoadRobotParameters(DataDir() + "/robots/touch.json");
  const RobotParameters q = RobotParametersFromJson(RobotParametersToJson(p), "roundtrip");
  EXPECT_EQ(RobotParametersToJson(p), RobotParametersToJson(q));
}

TEST(RobotParameters, OverridesApplyAsAMergePatch) {
  const nlohmann::json patch = {{"friction", {{"coulomb_Nm", {0, 0, 0}}}}};
  const RobotParameters p = LoadRobotParameters(DataDir() + "/robots/touch.json", &patch);
  EXPECT_EQ(p.friction.coulomb_Nm, Vec3::Zero());
  EXPECT_EQ(p.friction.viscous_Nms_per_rad[0], 1.5e-3);
}

std::string LoadError(const nlohmann::json& patch) {
  try {
    LoadRobotParameters(DataDir() + "/robots/touch.json", &patch);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(RobotParameters, RejectBadValuesNamingTheFieldAndValue) {
  EXPECT_NE(LoadError({{"friction", {{"coulomb_Nm", {0.01, -0.01, 0}}}}})
                .find("/friction/coulomb_Nm/1: expected a number >= 0, got -0.01"),
            std::string::npos);
  EXPECT_NE(LoadError({{"kinematics", {{"l1_m", "long"}}}})
                .find("/kinematics/l1_m: expected a number, got \"long\""),
            std::string::npos);
  EXPECT_NE(LoadError({{"actuator", {{"torque_limt_Nm", 1}}}}).find("/actuator/torque_limt_Nm: unknown key"),
            std::string::npos);
  EXPECT_NE(
      LoadError({{"kinematics", {{"l2_m", nullptr}}}}).find("/kinematics/l2_m: required key is missing"),
      std::string::npos);
  EXPECT_NE(LoadError({{"joint_limits", {{"q2_rad", {1.0, 0.5}}}}}).find("low < high"), std::string::npos);
}

}  // namespace
}  // namespace tempo::robot
