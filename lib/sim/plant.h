// The plant: one Touch arm integrated with semi-implicit (symplectic) Euler substeps and exact stiction.
//
// Each substep solves M(q) ddq = tau_motor + tau_ext + tau_limits - C(q, dq) dq - g(q) + tau_friction with
// the joints split into sliding and stuck ones. A stuck joint has ddq = dq = 0 and the friction torque that
// keeps it there; it breaks away when that torque would exceed its breakaway torque. A sliding joint whose
// velocity crosses zero within a substep stops there and becomes stuck, so that a torque below breakaway
// holds a joint still without chatter. Joints with zero breakaway torque never stick (frictionless plant).
#pragma once

#include <array>

#include "robot/touch_model.h"

namespace tempo::sim {

using robot::Mat3;
using robot::Vec3;

struct PlantState {
  Vec3 q = Vec3::Zero();
  Vec3 dq = Vec3::Zero();
  std::array<bool, 3> stuck{false, false, false};
};

// A state at rest or moving; joints at rest start stuck where they can stick.
PlantState MakePlantState(const robot::RobotModel& model, const Vec3& q, const Vec3& dq = Vec3::Zero());

// The motor torque after the amplifier's limit (N m, per joint, symmetric).
Vec3 SaturateTorque(const robot::RobotModel& model, const Vec3& tau, int* saturated_joints = nullptr);

// Advances `state` by dt seconds under tau_motor (already saturated) and tau_ext (external generalised
// torque, e.g. J^T F at the tip). `trig` must be ArmTrig(state.q).
void PlantSubstep(const robot::RobotModel& model, const robot::ArmTrig& trig, PlantState& state,
                  const Vec3& tau_motor, const Vec3& tau_ext, double dt);

// Total mechanical energy T + V (J), for conservation checks.
double MechanicalEnergy(const robot::RobotModel& model, const PlantState& state);

}  // namespace tempo::sim
