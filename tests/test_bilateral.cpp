// Four-channel bilateral control of the simulated pair: a scripted hand moves the primary through free
// motion and a pressed stroke on the paper; the replica must follow and the operator must feel the paper.
#include <gtest/gtest.h>

#include "control/bilateral.h"
#include "sim/pair.h"
#include "sim/scenarios.h"

namespace tempo::sim {
namespace {

TEST(BilateralLaw, MatchesEquationsThreeAndFourOfThePaper) {
  const Vec3 J(1e-3, 2e-3, 3e-3);
  const control::BilateralGains g{121.0, 22.0, 1.0};
  control::JointResponse p{Vec3(0.1, 0.2, 0.3), Vec3(1.0, 0.0, -1.0), Vec3(0.01, 0.02, 0.03)};
  control::JointResponse r{Vec3(0.0, 0.25, 0.3), Vec3(0.5, 0.5, 0.0), Vec3(-0.02, 0.0, 0.01)};
  const Vec3 pos = 0.5 * J.cwiseProduct(121.0 * (p.q - r.q) + 22.0 * (p.dq - r.dq));
  const Vec3 force = 0.5 * (p.tau + r.tau);
  EXPECT_LT((control::PrimaryTorqueReference(J, g, p, r) - (-pos - force)).norm(), 1e-15);
  EXPECT_LT((control::ReplicaTorqueReference(J, g, p, r) - (pos - force)).norm(), 1e-15);
}

class PressAndStroke : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const SimConfig config;  // the defaults of data/configs/sim.json
    const robot::RobotModel truth(LoadRobotOf(config));
    metrics_ = RunPressAndStroke(truth, config, HandImpedance{});
  }
  static BilateralMetrics metrics_;
};
BilateralMetrics PressAndStroke::metrics_;

// Bounds: measured values (docs/simulator.md, "Control") with about 50 % headroom. The 1-DOF prototype of the
// design (docs/design.md, "Control") tracked to 0.5 mrad RMS in free motion with a force-sum error of about 6
// mN m in contact.
TEST_F(PressAndStroke, ReplicaTracksThePrimaryInFreeMotion) {
  RecordProperty("tracking_rms_free_mrad", std::to_string(metrics_.tracking_rms_free_rad * 1e3));
  EXPECT_GT(metrics_.free_samples, 900);
  EXPECT_LT(metrics_.tracking_rms_free_rad, 0.6e-3);
}

TEST_F(PressAndStroke, ReplicaTracksThePrimaryWhilePressingThePaper) {
  RecordProperty("tracking_rms_contact_mrad", std::to_string(metrics_.tracking_rms_contact_rad * 1e3));
  EXPECT_LT(metrics_.tracking_rms_contact_rad, 2.8e-3);
}

TEST_F(PressAndStroke, ForceSumStaysSmallInFreeMotionAndInContact) {
  RecordProperty("force_sum_rms_free_mNm", std::to_string(metrics_.force_sum_rms_free_Nm * 1e3));
  RecordProperty("force_sum_rms_contact_mNm", std::to_string(metrics_.force_sum_rms_contact_Nm * 1e3));
  EXPECT_LT(metrics_.force_sum_rms_free_Nm, 8e-3);
  EXPECT_LT(metrics_.force_sum_rms_contact_Nm, 8.5e-3);
}

TEST_F(PressAndStroke, ThePenStaysOnThePaperWithAFewTenthsOfANewton) {
  EXPECT_GT(metrics_.contact_fraction, 0.99);
  EXPECT_GT(metrics_.contact_force_mean_N, 0.3);
  EXPECT_LT(metrics_.contact_force_mean_N, 1.0);
}

TEST_F(PressAndStroke, TheOperatorFeelsThePaperThroughThePrimary) {
  // The primary's reaction torque mirrors the replica's: highly correlated with -tau_r, and their sum is a
  // small fraction of the replica's torque.
  EXPECT_GT(metrics_.mirror_correlation, 0.95);
  EXPECT_LT(metrics_.force_sum_rms_contact_Nm, 0.15 * metrics_.replica_torque_rms_contact_Nm);
}

TEST_F(PressAndStroke, NoMotorSaturates) { EXPECT_EQ(metrics_.saturated_ticks, 0); }

TEST(PressAndStrokeWithoutForceFeedback, LosesTheForceMirror) {
  // With Kf = 0 the pair is position-only: the operator no longer feels the paper, so the force sum grows.
  // This shows the force test above can fail.
  SimConfig config;
  config.gains.kf = 0.0;
  const robot::RobotModel truth(LoadRobotOf(config));
  const BilateralMetrics m = RunPressAndStroke(truth, config, HandImpedance{});
  EXPECT_GT(m.force_sum_rms_contact_Nm, 0.3 * m.replica_torque_rms_contact_Nm);
}

// The operator's lag push: while the stylus lags a still target, the push in the paper's plane grows by
// K e / lag_correction_s a second up to its cap; the press (z) stays the impedance's; off, nothing grows.
TEST(ImpedanceHand, PushesHarderInThePlaneWhileTheStylusLagsUpToItsCap) {
  const Vec3 target(0.002, -0.001, -0.003);  // 2 mm ahead, 1 mm aside, 3 mm below the tip
  const auto still = [&](double) { return target; };
  sim::ImpedanceHand<decltype(still)> plain(still, 200.0, 4.0);
  sim::ImpedanceHand<decltype(still)> pushing(still, 200.0, 4.0, 0.5, 0.3);
  const Vec3 tip = Vec3::Zero(), v = Vec3::Zero();
  const Vec3 impedance = 200.0 * target;
  for (int k = 0; k <= 100; ++k) {  // 0.1 s at 1 ms: 200 / 0.5 x 0.1 s x (2, -1) mm = (0.08, -0.04) N
    EXPECT_EQ(plain.Force(1e-3 * k, tip, v), impedance);
    pushing.Force(1e-3 * k, tip, v);
  }
  const Vec3 pushed = pushing.Force(0.1, tip, v) - impedance;  // a call at the same time adds nothing
  EXPECT_NEAR(pushed.x(), 0.08, 1e-9);
  EXPECT_NEAR(pushed.y(), -0.04, 1e-9);
  EXPECT_EQ(pushed.z(), 0.0);
  for (int k = 101; k <= 2000; ++k) pushing.Force(1e-3 * k, tip, v);
  EXPECT_NEAR(pushing.lag_push().norm(), 0.3, 1e-12);  // capped, in the direction of the lag
  EXPECT_NEAR(pushing.lag_push().x() / pushing.lag_push().y(), -2.0, 1e-9);
}

}  // namespace
}  // namespace tempo::sim
