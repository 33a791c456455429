// The observers against closed-form cases.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "control/observers.h"
#include "core/version.h"
#include "sim/arm.h"

namespace tempo::control {
namespace {

// A frictionless, gravity-free double integrator per joint with inertia J, integrated exactly over each
// zero-order-held period: J ddq = tau - tau_d.
struct DoubleIntegrator {
  Vec3 J, q = Vec3::Zero(), dq = Vec3::Zero();
  void Step(const Vec3& tau, double dt) {
    const Vec3 a = tau.cwiseQuotient(J);
    q += dq * dt + 0.5 * a * dt * dt;
    dq += a * dt;
  }
};

NominalModel PureInertia(const Vec3& J) {
  NominalModel n;
  n.inertia_kgm2 = J;
  return n;
}

TEST(PseudoDifferentiator, RecoversTheSlopeOfARampAfterItsTransient) {
  const double dt = 1e-3, g = 200.0;
  const Observers obs(PureInertia(Vec3::Constant(1e-3)), ObserverCutoffs{g, 200.0, 100.0}, dt);
  ObserverState s = obs.AtRest(Vec3::Zero());
  const Vec3 slope(0.5, -1.0, 2.0);
  ObserverOutput out;
  for (int k = 1; k <= 50; ++k) out = obs.Step(s, slope * (k * dt), Vec3::Zero());
  // After 50 ms = 10 time constants the first-order transient has decayed to e^-10.
  EXPECT_LT((out.dq - slope).norm(), 1e-3 * slope.norm());
}

TEST(DisturbanceObserver, RecoversAStepDisturbanceWithTheFirstOrderResponseOfItsCutoff) {
  const double dt = 1e-3, g_dob = 200.0;
  const Vec3 J(1.2e-3, 1.5e-3, 7e-4);
  // A fast velocity filter isolates the DOB's own dynamics: tau_dis_hat = g/(s+g) tau_d.
  const Observers obs(PureInertia(J), ObserverCutoffs{5000.0, g_dob, 100.0}, dt);
  ObserverState s = obs.AtRest(Vec3::Zero());
  DoubleIntegrator plant{J};
  const Vec3 tau_d(0.05, -0.03, 0.02);
  double worst = 0.0;
  for (int k = 1; k <= 40; ++k) {
    plant.Step(-tau_d, dt);  // open loop: tau_motor = 0
    const ObserverOutput out = obs.Step(s, plant.q, Vec3::Zero());
    const double t = k * dt;
    // The estimate at tick k is the filter of the disturbance held over the previous period.
    const Vec3 expected = tau_d * (1.0 - std::exp(-g_dob * t));
    worst = std::max(worst, (out.tau_dis - expected).cwiseAbs().maxCoeff() / tau_d.cwiseAbs().maxCoeff());
  }
  // Discretisation (one period of delay at 200 rad/s) and the velocity filter stay within 20 % of the step at
  // the start and vanish at steady state.
  EXPECT_LT(worst, 0.2);
  for (int k = 0; k < 100; ++k) {
    plant.Step(-tau_d, dt);
    obs.Step(s, plant.q, Vec3::Zero());
  }
  plant.Step(-tau_d, dt);
  EXPECT_LT((obs.Step(s, plant.q, Vec3::Zero()).tau_dis - tau_d).norm(), 1e-3 * tau_d.norm());
}

TEST(DisturbanceObserver, ReachesSixtyThreePercentOfTheStepAtOneTimeConstant) {
  const double dt = 1e-3, g_dob = 100.0;
  const Vec3 J = Vec3::Constant(1e-3);
  const Observers obs(PureInertia(J), ObserverCutoffs{5000.0, g_dob, 100.0}, dt);
  ObserverState s = obs.AtRest(Vec3::Zero());
  DoubleIntegrator plant{J};
  const Vec3 tau_d = Vec3::Constant(0.04);
  Vec3 at_tau = Vec3::Zero();
  for (int k = 1; k <= 10; ++k) {  // 10 ms = 1 / g
    plant.Step(-tau_d, dt);
    at_tau = obs.Step(s, plant.q, Vec3::Zero()).tau_dis;
  }
  EXPECT_NEAR(at_tau[0] / tau_d[0], 1.0 - std::exp(-1.0), 0.03);
}

// A trial's plant friction (tempo-evaluate's perturbation) is a change the controller's fitted model does
// not know: with fitted_to, the nominal model is the unperturbed robot's, off by the configured mismatch.
TEST(SimulatedArm, FitsTheNominalModelToTheRobotItIsGivenNotToThePerturbedPlant) {
  const robot::RobotModel fitted(robot::LoadRobotParameters(DataDir() + "/robots/touch.json"));
  robot::RobotParameters perturbed = fitted.params();
  perturbed.friction.coulomb_Nm *= 1.5;
  perturbed.friction.viscous_Nms_per_rad *= 1.5;
  const robot::RobotModel truth(perturbed);
  sim::ArmConfig config;
  const Rates rates;
  const NominalModel expected = MakeNominalModel(fitted, config.mismatch, config.nominal_pose_rad);
  const sim::SimulatedArm arm(truth, config, rates, std::nullopt, 0, &fitted);
  EXPECT_EQ(arm.controller().nominal().coulomb_Nm, expected.coulomb_Nm);
  EXPECT_EQ(arm.controller().nominal().viscous_Nms_per_rad, expected.viscous_Nms_per_rad);
  // Without it, the nominal model is the plant's own.
  const sim::SimulatedArm own(truth, config, rates, std::nullopt);
  EXPECT_EQ(own.controller().nominal().coulomb_Nm,
            MakeNominalModel(truth, config.mismatch, config.nominal_pose_rad).coulomb_Nm);
  EXPECT_NE(own.controller().nominal().coulomb_Nm, expected.coulomb_Nm);
}

// The reaction-force observer of a real arm, holding still under a PD law, against a known external force
// at the tip, with the nominal model 5 % off in inertia and gravity and 10 % off in friction.
Vec3 RfobErrorUnderExternalForce(const nlohmann::json& patch) {
  const robot::RobotModel truth(robot::LoadRobotParameters(DataDir() + "/robots/touch.json", &patch));
  sim::ArmConfig config;
  config.mismatch = NominalMismatch{0.05, -0.05, 0.10};
  Rates rates;
  sim::SimulatedArm arm(truth, config, rates, std::nullopt);
  const Vec3 q0(0.1, 0.4, 0.9);
  arm.Reset(q0);
  struct Push : sim::StylusForce {
    Vec3 Force(double, const Vec3&, const Vec3&) override { return Vec3(0.3, -0.2, 0.25); }
  } push;
  const Vec3 J = arm.controller().nominal().inertia_kgm2;
  Vec3 tau_res = Vec3::Zero();
  for (int k = 0; k < 2000; ++k) {
    const JointResponse r = arm.Sense();
    tau_res = r.tau;
    // Stiff position hold so that the arm stays near q0 while pushed.
    arm.Actuate(J.cwiseProduct(400.0 * (q0 - r.q) - 40.0 * r.dq));
    arm.Advance(rates.TickToSeconds(k), &push);
  }
  const Vec3 tau_ext = truth.TipJacobian(arm.plant().q).transpose() * Vec3(0.3, -0.2, 0.25);
  // tau_res = tau_dis - g_n - f_n estimates the reaction torque, i.e. minus the external torque.
  return tau_res + tau_ext;
}

TEST(ReactionForceObserver, RecoversAKnownExternalTorqueUnderGravityMismatch) {
  const nlohmann::json frictionless = {
      {"friction", {{"coulomb_Nm", {0, 0, 0}}, {"viscous_Nms_per_rad", {0, 0, 0}}}}};
  const Vec3 err = RfobErrorUnderExternalForce(frictionless);
  // At rest the only model error left is the 5 % gravity mismatch: at most 0.05 * 0.072 = 3.6 mN m.
  EXPECT_LT(err.cwiseAbs().maxCoeff(), 4e-3) << err.transpose();
}

TEST(ReactionForceObserver, ErrorAtRestStaysWithinStictionPlusGravityMismatch) {
  const Vec3 err = RfobErrorUnderExternalForce(nlohmann::json::object());
  // A stuck joint's friction holds part of the push and no observer can tell it from a reaction torque:
  // the bound is the breakaway torque (1.4 x 12 mN m at worst) plus the gravity mismatch.
  EXPECT_LT(err.cwiseAbs().maxCoeff(), 1.4 * 0.012 + 4e-3) << err.transpose();
}

}  // namespace
}  // namespace tempo::control
