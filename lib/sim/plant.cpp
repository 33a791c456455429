#include "sim/plant.h"

#include <cmath>

#include "robot/friction.h"

namespace tempo::sim {

namespace {

// Solves M ddq = rhs with ddq_i = 0 for held joints. The Touch's M has M12 = M13 = 0 for every pose (the
// turret axis is orthogonal to the arm's plane), so the system splits into joint 1 and the (2, 3) block.
Vec3 SolveWithHeldJoints(const Mat3& M, const Vec3& rhs, const std::array<bool, 3>& held) {
  Vec3 a = Vec3::Zero();
  if (!held[0]) a[0] = rhs[0] / M(0, 0);
  if (!held[1] && !held[2]) {
    const double det = M(1, 1) * M(2, 2) - M(1, 2) * M(1, 2);
    a[1] = (M(2, 2) * rhs[1] - M(1, 2) * rhs[2]) / det;
    a[2] = (M(1, 1) * rhs[2] - M(1, 2) * rhs[1]) / det;
  } else if (!held[1]) {
    a[1] = rhs[1] / M(1, 1);
  } else if (!held[2]) {
    a[2] = rhs[2] / M(2, 2);
  }
  return a;
}

}  // namespace

PlantState MakePlantState(const robot::RobotModel& model, const Vec3& q, const Vec3& dq) {
  PlantState s;
  s.q = q;
  s.dq = dq;
  for (int i = 0; i < robot::kDof; ++i)
    s.stuck[i] = dq[i] == 0.0 && robot::BreakawayTorque(model.params().friction, i) > 0.0;
  return s;
}

Vec3 SaturateTorque(const robot::RobotModel& model, const Vec3& tau, int* saturated_joints) {
  const double limit = model.params().torque_limit_Nm;
  Vec3 out;
  int n = 0;
  for (int i = 0; i < robot::kDof; ++i) {
    out[i] = std::clamp(tau[i], -limit, limit);
    n += out[i] != tau[i];
  }
  if (saturated_joints) *saturated_joints = n;
  return out;
}

void PlantSubstep(const robot::RobotModel& model, const robot::ArmTrig& trig, PlantState& s,
                  const Vec3& tau_motor, const Vec3& tau_ext, double dt) {
  const auto& fr = model.params().friction;
  const Mat3 M = model.MassMatrix(trig);
  const Vec3 tau = tau_motor + tau_ext + model.JointLimitTorque(s.q, s.dq) -
                   model.CoriolisCentrifugal(trig, s.dq) - model.Gravity(trig);
  Vec3 friction = Vec3::Zero();
  Vec3 breakaway;
  for (int i = 0; i < robot::kDof; ++i) {
    breakaway[i] = robot::BreakawayTorque(fr, i);
    if (!s.stuck[i]) friction[i] = robot::SlidingFriction(fr, i, s.dq[i]);
  }

  // Solve with stuck joints held (ddq_i = 0); release the joint whose holding torque most exceeds its
  // breakaway, with friction at breakaway resisting, and solve again. At most three releases.
  Vec3 ddq = Vec3::Zero();
  for (int pass = 0; pass <= robot::kDof; ++pass) {
    ddq = SolveWithHeldJoints(M, tau + friction, s.stuck);
    int release = -1;
    double worst = 1.0;
    double holding_of_release = 0.0;
    for (int i = 0; i < robot::kDof; ++i) {
      if (!s.stuck[i]) continue;
      const double holding = M.row(i).dot(ddq) - tau[i];  // friction torque that keeps joint i still
      const double ratio = std::abs(holding) / breakaway[i];
      if (ratio > worst) {
        worst = ratio;
        release = i;
        holding_of_release = holding;
      }
    }
    if (release < 0) break;
    s.stuck[release] = false;
    friction[release] = std::copysign(breakaway[release], holding_of_release);
  }

  for (int i = 0; i < robot::kDof; ++i) {
    if (s.stuck[i]) {
      s.dq[i] = 0.0;
      continue;
    }
    const double v = s.dq[i] + dt * ddq[i];
    // Stop at a velocity zero crossing (or, just after breakaway, a motion against the driving torque).
    const bool crossed = (s.dq[i] != 0.0) ? v * s.dq[i] < 0.0 : v * friction[i] > 0.0;
    if (breakaway[i] > 0.0 && crossed) {
      s.dq[i] = 0.0;
      s.stuck[i] = true;
    } else {
      s.dq[i] = v;
    }
  }
  s.q += dt * s.dq;
}

double MechanicalEnergy(const robot::RobotModel& model, const PlantState& s) {
  const robot::ArmTrig t(s.q);
  return model.KineticEnergy(t, s.dq) + model.PotentialEnergy(t);
}

}  // namespace tempo::sim
