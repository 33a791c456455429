#include "control/bilateral.h"

#include <algorithm>

namespace tempo::control {

namespace {
Vec3 PositionTerm(const Vec3& inertia, const BilateralGains& g, const JointResponse& p,
                  const JointResponse& r) {
  return 0.5 * inertia.cwiseProduct(g.kp * (p.q - r.q) + g.kd * (p.dq - r.dq));
}
}  // namespace

Vec3 PrimaryTorqueReference(const Vec3& inertia, const BilateralGains& g, const JointResponse& primary,
                            const JointResponse& replica) {
  return -PositionTerm(inertia, g, primary, replica) - 0.5 * g.kf * (primary.tau + replica.tau);
}

Vec3 ReplicaTorqueReference(const Vec3& inertia, const BilateralGains& g, const JointResponse& command,
                            const JointResponse& replica) {
  return PositionTerm(inertia, g, command, replica) - 0.5 * g.kf * (command.tau + replica.tau);
}

RobotController::RobotController(const Observers& observers, double torque_limit_Nm)
    : observers_(observers), torque_limit_(torque_limit_Nm) {}

RobotControlState RobotController::AtRest(const Vec3& q_measured) const {
  RobotControlState s;
  s.observers = observers_.AtRest(q_measured);
  s.tau_motor = nominal().Gravity(q_measured);
  s.tau_dis = s.tau_motor;
  return s;
}

JointResponse RobotController::Sense(RobotControlState& s, const Vec3& q_measured) const {
  const ObserverOutput o = observers_.Step(s.observers, q_measured, s.tau_motor);
  s.tau_dis = o.tau_dis;
  return {q_measured, o.dq, o.tau_res};
}

Vec3 RobotController::Actuate(RobotControlState& s, const Vec3& tau_ref, int* saturated_joints) const {
  const Vec3 wanted = tau_ref + s.tau_dis;
  int n = 0;
  for (int i = 0; i < robot::kDof; ++i) {
    s.tau_motor[i] = std::clamp(wanted[i], -torque_limit_, torque_limit_);
    n += s.tau_motor[i] != wanted[i];
  }
  if (saturated_joints) *saturated_joints = n;
  return s.tau_motor;
}

}  // namespace tempo::control
