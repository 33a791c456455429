// Four-channel bilateral control (paper, eqs. 3 and 4) and one robot's control stack.
//
//   tau_ref_p = -J/2 (Kp + Kd s)(q_p - q_r) - Kf/2 (tau_p + tau_r)
//   tau_ref_r = +J/2 (Kp + Kd s)(q_p - q_r) - Kf/2 (tau_p + tau_r)
// with q, dq the responses and tau the reaction torques of the RFOB. In autonomous operation the model's
// prediction of the primary (angle, velocity, torque) takes the primary's place in tau_ref_r: the replica's
// law is the same function, whoever fills its command.
#pragma once

#include "control/observers.h"

namespace tempo::control {

struct BilateralGains {
  double kp = 121.0;  // 1/s^2
  double kd = 22.0;   // 1/s
  double kf = 1.0;    // dimensionless
};

// The response of one robot (theta_res, dtheta_res, tau_res), or a command of the same form.
struct JointResponse {
  Vec3 q = Vec3::Zero();
  Vec3 dq = Vec3::Zero();
  Vec3 tau = Vec3::Zero();
};

Vec3 PrimaryTorqueReference(const Vec3& inertia, const BilateralGains& g, const JointResponse& primary,
                            const JointResponse& replica);
// `command` is the primary's response under bilateral control, the model's prediction in autonomy.
Vec3 ReplicaTorqueReference(const Vec3& inertia, const BilateralGains& g, const JointResponse& command,
                            const JointResponse& replica);

// One robot's control stack: encoder angle -> observers -> response; torque reference -> DOB compensation
// -> saturation -> motor torque. Its memory is RobotControlState.
struct RobotControlState {
  ObserverState observers;
  Vec3 tau_motor = Vec3::Zero();  // applied over the current period, fed to the DOB at the next Sense
  Vec3 tau_dis = Vec3::Zero();
};

class RobotController {
 public:
  RobotController(const Observers& observers, double torque_limit_Nm);

  RobotControlState AtRest(const Vec3& q_measured) const;
  JointResponse Sense(RobotControlState& state, const Vec3& q_measured) const;
  // tau_motor = sat(tau_ref + tau_dis); returns it and counts the saturated joints.
  Vec3 Actuate(RobotControlState& state, const Vec3& tau_ref, int* saturated_joints) const;

  const Observers& observers() const { return observers_; }
  const NominalModel& nominal() const { return observers_.nominal(); }

 private:
  Observers observers_;
  double torque_limit_;
};

}  // namespace tempo::control
