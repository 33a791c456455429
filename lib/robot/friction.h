// Joint friction of the plant truth: Coulomb with a Stribeck peak and viscous damping while sliding, and real
// stiction (a joint at rest holds while the torque needed to keep it still stays below breakaway). The
// sticking logic lives in the plant integrator (sim/plant.h), which knows the whole arm's dynamics.
#pragma once

#include "robot/touch_model.h"

namespace tempo::robot {

// Breakaway (static) torque of joint i in N m: static_over_coulomb * Coulomb.
double BreakawayTorque(const FrictionParameters& f, int joint);

// Friction torque of joint i sliding at v rad/s, opposing the motion (N m):
//   -sign(v) (Fc + (Fs - Fc) exp(-(v / vs)^2)) - b v.
// At v = 0 it returns 0: a joint at rest is the integrator's business.
double SlidingFriction(const FrictionParameters& f, int joint, double v);

}  // namespace tempo::robot
