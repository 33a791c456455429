// An independent check of the Touch's rigid-body dynamics: the same arm, built from the same parameter file,
// as a MuJoCo model (Debian's libmujoco-dev 2.2.2). Kinematics, M(q), the bias forces C(q, dq) dq + g(q)
// and a frictionless trajectory must agree.
//
// MuJoCo's joints are (q1, q2, theta3) with theta3 = q3 - q2 the elbow angle RELATIVE to the upper arm (a
// kinematic tree has relative joints), while tempo uses OpenHaptics' absolute q3. With p = (q1, q2, theta3),
// q = A p with A = [[1,0,0],[0,1,0],[0,1,1]], so dq = A dp, and by the chain rule on the Lagrangian
// M_mj(p) = A^T M_tempo(q) A and bias_mj = A^T (C(q, dq) dq + g(q)).
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/version.h"
#include "mujoco_arm.h"
#include "robot/touch_model.h"
#include "sim/plant.h"

namespace tempo {
namespace {

using robot::Mat3;
using robot::RobotModel;
using robot::RobotParameters;
using robot::Vec3;
using namespace mjref;

constexpr int kPoses = 50;

// A number for RecordProperty with its significant digits (std::to_string prints 0.000000 for 1e-17).
std::string Sci(double x) {
  std::ostringstream s;
  s.precision(3);
  s << std::scientific << x;
  return s.str();
}

// Uniform random poses within the joint limits of the parameter file (tempo coordinates, absolute q3).
std::vector<Vec3> RandomPoses(const RobotParameters& p, unsigned seed) {
  std::mt19937 rng(seed);
  const auto& L = p.limits;
  std::uniform_real_distribution<double> u1(L.q1_rad[0], L.q1_rad[1]), u2(L.q2_rad[0], L.q2_rad[1]),
      ue(L.q3_minus_q2_rad[0], L.q3_minus_q2_rad[1]);
  std::vector<Vec3> poses;
  for (int k = 0; k < kPoses; ++k) {
    const double q1 = u1(rng), q2 = u2(rng), e = ue(rng);
    poses.emplace_back(q1, q2, q2 + e);
  }
  return poses;
}

// Random joint velocities (tempo coordinates) with |dq| up to 3 rad/s.
Vec3 RandomVelocity(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> speed(0.0, 3.0);
  Vec3 v(n(rng), n(rng), n(rng));
  return speed(rng) * v.normalized();
}

TEST(MuJoCoCrossCheck, TheModelLoadsWithTheParametersOfTheFile) {
  const RobotParameters p = FileParameters();
  MjArm arm(p);
  ASSERT_TRUE(arm.ok()) << arm.error();
  EXPECT_EQ(arm.m()->nq, 3);
  EXPECT_EQ(arm.m()->nv, 3);
  EXPECT_EQ(arm.m()->opt.integrator, mjINT_RK4);
  EXPECT_EQ(arm.m()->opt.gravity[0], 0.0);
  EXPECT_EQ(arm.m()->opt.gravity[1], 0.0);
  EXPECT_EQ(arm.m()->opt.gravity[2], -p.gravity_mps2);
  // The compiler kept the masses as given (no boundmass or rebalancing), so the models are the same arm.
  EXPECT_DOUBLE_EQ(arm.m()->body_mass[2], p.link1.mass_kg);
  EXPECT_DOUBLE_EQ(arm.m()->body_mass[3], p.link2.mass_kg);
  EXPECT_DOUBLE_EQ(arm.m()->body_inertia[3 * 1 + 2], p.turret_inertia_kgm2);
}

TEST(MuJoCoCrossCheck, TheTipPositionAgreesAtFiftyRandomPosesWithinTheJointLimits) {
  const RobotParameters p = FileParameters();
  const RobotModel model(p);
  MjArm arm(p);
  ASSERT_TRUE(arm.ok()) << arm.error();
  // Both are a few products of double-precision sines and cosines: expected agreement about 1e-17 m; 1e-9 m
  // (a nanometre) catches any geometric difference (a sign, an axis, a length) by many orders of magnitude.
  double worst = 0.0;
  for (const Vec3& q : RandomPoses(p, 1)) {
    ASSERT_TRUE(model.WithinLimits(q));
    arm.Set(ToMuJoCo(q), Vec3::Zero());
    mj_kinematics(arm.m(), arm.d());
    const double error = (model.TipPosition(q) - arm.Tip()).norm();
    worst = std::max(worst, error);
    EXPECT_LT(error, 1e-9) << "q " << q.transpose() << " tempo " << model.TipPosition(q).transpose()
                           << " mujoco " << arm.Tip().transpose();
  }
  RecordProperty("worst_tip_error_m", Sci(worst));
}

TEST(MuJoCoCrossCheck, TheMassMatrixAgreesAtFiftyRandomPoses) {
  const RobotParameters p = FileParameters();
  const RobotModel model(p);
  MjArm arm(p);
  ASSERT_TRUE(arm.ok()) << arm.error();
  const Mat3 A = AbsoluteFromRelative();
  // tempo's rotor of the absolute q3 is not in the MuJoCo model (no armature can represent it on the relative
  // elbow joint), so compare against tempo's M minus diag(0, 0, rotor[2]).
  Mat3 elbow_rotor = Mat3::Zero();
  elbow_rotor(2, 2) = p.rotor_inertia_kgm2[2];
  // Both are exact closed forms (tempo's Lagrangian, MuJoCo's composite rigid bodies) in double precision:
  // expected relative error about 1e-15. 1e-6 is far above rounding and far below any modelling error (the
  // smallest inertia in the file, 1e-6 kg m^2 axial, is about 1e-3 of |M|).
  double worst = 0.0;
  for (const Vec3& q : RandomPoses(p, 2)) {
    arm.Set(ToMuJoCo(q), Vec3::Zero());
    mj_forward(arm.m(), arm.d());
    const Mat3 expected = A.transpose() * (model.MassMatrix(q) - elbow_rotor) * A;
    const Mat3 actual = arm.FullM();
    const double relative = (actual - expected).norm() / expected.norm();
    worst = std::max(worst, relative);
    EXPECT_LT(relative, 1e-6) << "q " << q.transpose() << "\ntempo (MuJoCo coordinates)\n"
                              << expected << "\nmujoco\n"
                              << actual;
  }
  RecordProperty("worst_mass_matrix_relative_error", Sci(worst));
}

TEST(MuJoCoCrossCheck, TheBiasForcesAgreeAtFiftyRandomPosesAndVelocities) {
  const RobotParameters p = WithoutElbowRotor(/*frictionless=*/false);
  const RobotModel model(p);
  MjArm arm(p);
  ASSERT_TRUE(arm.ok()) << arm.error();
  ASSERT_EQ(arm.m()->opt.gravity[2], -p.gravity_mps2);
  const Mat3 A = AbsoluteFromRelative();
  std::mt19937 rng(3);
  // qfrc_bias holds only C dq + g (friction, damping and end stops are passive forces, absent here anyway).
  // The bias forces are up to about 0.07 N m (gravity on joint 2); in double precision both sides agree to
  // about 1e-17 N m, so 1e-8 N m (1e-7 of the largest torque) leaves room for rounding only.
  double worst = 0.0;
  for (const Vec3& q : RandomPoses(p, 3)) {
    const Vec3 dq = RandomVelocity(rng);
    const Vec3 dp = ToMuJoCo(dq);  // A^-1 dq, the same linear map as for the angles
    ASSERT_LT((A * dp - dq).norm(), 1e-15);
    arm.Set(ToMuJoCo(q), dp);
    mj_forward(arm.m(), arm.d());
    const robot::ArmTrig t(q);
    const Vec3 expected = A.transpose() * (model.CoriolisCentrifugal(t, dq) + model.Gravity(t));
    const Vec3 actual = arm.Bias();
    const double error = (actual - expected).cwiseAbs().maxCoeff();
    worst = std::max(worst, error);
    EXPECT_LT(error, 1e-8) << "q " << q.transpose() << " dq " << dq.transpose() << "\ntempo "
                           << expected.transpose() << "\nmujoco " << actual.transpose();
  }
  RecordProperty("worst_bias_error_Nm", Sci(worst));
}

struct TrajectoryDiscrepancy {
  double worst_tip_m = 0.0;
  Vec3 final_q_error = Vec3::Zero();  // tempo minus MuJoCo, tempo coordinates
};

// 2 s of frictionless, unforced motion from q = (0.1, 0.5, 1.0), dq = (0.8, 0.5, -0.6): MuJoCo with RK4 at
// 1e-4 s (the reference: fourth order, its own error far below tempo's) against tempo's plant at
// `plant_dt`; tips compared every 1e-4 s.
TrajectoryDiscrepancy CompareTrajectories(double plant_dt) {
  const RobotParameters p = WithoutElbowRotor(/*frictionless=*/true);
  const RobotModel model(p);
  MjArm arm(p);
  EXPECT_TRUE(arm.ok()) << arm.error();
  if (!arm.ok()) return {1e9, Vec3::Constant(1e9)};
  const double mj_dt = 1e-4, duration = 2.0;
  arm.m()->opt.timestep = mj_dt;
  arm.m()->opt.integrator = mjINT_RK4;
  const Vec3 q0(0.1, 0.5, 1.0), dq0(0.8, 0.5, -0.6);
  arm.Set(ToMuJoCo(q0), ToMuJoCo(dq0));
  mj_forward(arm.m(), arm.d());
  sim::PlantState s = sim::MakePlantState(model, q0, dq0);
  const int substeps = static_cast<int>(std::lround(mj_dt / plant_dt));
  const int steps = static_cast<int>(std::lround(duration / mj_dt));
  TrajectoryDiscrepancy out;
  for (int k = 0; k < steps; ++k) {
    mj_step(arm.m(), arm.d());
    for (int j = 0; j < substeps; ++j)
      sim::PlantSubstep(model, robot::ArmTrig(s.q), s, Vec3::Zero(), Vec3::Zero(), plant_dt);
    mj_kinematics(arm.m(), arm.d());  // site_xpos at the new qpos (mj_step leaves the pre-step positions)
    out.worst_tip_m = std::max(out.worst_tip_m, (model.TipPosition(s.q) - arm.Tip()).norm());
  }
  out.final_q_error = s.q - ToTempo(arm.Qpos());
  return out;
}

TEST(MuJoCoCrossCheck, AFrictionlessUnforcedTrajectoryOfTwoSecondsAgrees) {
  // tempo's semi-implicit Euler is first order: its global error is about T dt |ddq| / 2, with accelerations
  // of order 100 rad/s^2 here about 1e-3 rad at 1e-5 s substeps over T = 2 s, i.e. a few tenths of a
  // millimetre at the tip. MuJoCo's RK4 at 1e-4 s is far more accurate (fourth order), so the discrepancy is
  // tempo's integration error (the next test shows that). Measured: worst tip distance 0.223 mm over the
  // 2 s, final joint angles within 0.85 mrad (q - q_mujoco = (2.7e-5, -6.6e-4, 8.5e-4) rad). The tolerances
  // are about 2.3x above; the discrepancy is deterministic (the same arithmetic on every platform up to
  // rounding), and a wrong dynamics term parts the trajectories by far more within 2 s.
  const TrajectoryDiscrepancy d = CompareTrajectories(1e-5);
  RecordProperty("worst_tip_discrepancy_m", Sci(d.worst_tip_m));
  RecordProperty("final_joint_discrepancy_rad", Sci(d.final_q_error.cwiseAbs().maxCoeff()));
  EXPECT_LT(d.worst_tip_m, 0.5e-3);
  EXPECT_LT(d.final_q_error.cwiseAbs().maxCoeff(), 2e-3) << d.final_q_error.transpose();
}

TEST(MuJoCoCrossCheck, TheTrajectoryDiscrepancyIsTempoFirstOrderIntegrationErrorThatVanishesWithTheSubstep) {
  // If the two models are the same arm, the discrepancy e(dt) = a dt + O(dt^2) comes from tempo's integrator
  // alone: halving the substep halves it, and the Richardson extrapolation 2 e(dt/2) - e(dt) (the
  // discrepancy at dt -> 0) is second order, far below e(dt). A dynamics difference would leave a part that
  // does not shrink with dt. Measured: tip ratio 0.4999; extrapolated final joint discrepancy 9.2e-6 rad from
  // (2e-5, 1e-5), 2.3e-6 rad from (1e-5, 5e-6) and 5.7e-7 rad from (5e-6, 2.5e-6), shrinking 4x per
  // halving as O(dt^2) does, against 8.5e-4 rad unextrapolated at 1e-5. Bounds: ratio within 0.5 +- 0.05,
  // extrapolated discrepancy below 1e-5 rad (about 4x the measured 2.3e-6 and about 1 % of e(1e-5)).
  const TrajectoryDiscrepancy coarse = CompareTrajectories(1e-5);
  const TrajectoryDiscrepancy fine = CompareTrajectories(5e-6);
  const double tip_ratio = fine.worst_tip_m / coarse.worst_tip_m;
  const Vec3 extrapolated = 2.0 * fine.final_q_error - coarse.final_q_error;
  RecordProperty("tip_discrepancy_ratio", Sci(tip_ratio));
  RecordProperty("extrapolated_final_joint_discrepancy_rad", Sci(extrapolated.cwiseAbs().maxCoeff()));
  EXPECT_GT(tip_ratio, 0.45);
  EXPECT_LT(tip_ratio, 0.55);
  for (int i = 0; i < 3; ++i) {
    const double ratio = fine.final_q_error[i] / coarse.final_q_error[i];
    EXPECT_GT(ratio, 0.45) << "joint " << i;
    EXPECT_LT(ratio, 0.55) << "joint " << i;
  }
  EXPECT_LT(extrapolated.cwiseAbs().maxCoeff(), 1e-5) << extrapolated.transpose();
}

}  // namespace
}  // namespace tempo
