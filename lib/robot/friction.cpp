#include "robot/friction.h"

#include <cmath>

namespace tempo::robot {

double BreakawayTorque(const FrictionParameters& f, int joint) {
  return f.static_over_coulomb * f.coulomb_Nm[joint];
}

double SlidingFriction(const FrictionParameters& f, int joint, double v) {
  if (v == 0.0) return 0.0;
  const double fc = f.coulomb_Nm[joint];
  const double fs = BreakawayTorque(f, joint);
  const double x = v / f.stribeck_velocity_radps;
  // Past 6 Stribeck velocities the peak term is below 1e-15 of itself: skip the exponential.
  const double magnitude = fc + (x * x < 36.0 ? (fs - fc) * std::exp(-x * x) : 0.0);
  return (v > 0.0 ? -magnitude : magnitude) - f.viscous_Nms_per_rad[joint] * v;
}

}  // namespace tempo::robot
