#include "control/observers.h"

#include <cassert>
#include <cmath>

namespace tempo::control {

Vec3 NominalModel::Gravity(const Vec3& q) const {
  return Vec3(0.0, gravity_q2_Nm * std::cos(q[1]), gravity_q3_Nm * std::sin(q[2]));
}

Vec3 NominalModel::Friction(const Vec3& dq) const {
  Vec3 f;
  for (int i = 0; i < robot::kDof; ++i)
    f[i] = coulomb_Nm[i] * std::tanh(dq[i] / friction_smoothing_radps) + viscous_Nms_per_rad[i] * dq[i];
  return f;
}

NominalModel MakeNominalModel(const robot::RobotModel& truth, const NominalMismatch& m,
                              const Vec3& q_nominal) {
  NominalModel n;
  n.inertia_kgm2 = truth.MassMatrix(q_nominal).diagonal() * (1.0 + m.inertia);
  // The truth's gravity is exactly (0, G2 cos q2, G3 sin q3); read its coefficients at q2 = 0, q3 = pi/2.
  const Vec3 g = truth.Gravity(Vec3(0.0, 0.0, M_PI / 2));
  n.gravity_q2_Nm = g[1] * (1.0 + m.gravity);
  n.gravity_q3_Nm = g[2] * (1.0 + m.gravity);
  n.coulomb_Nm = truth.params().friction.coulomb_Nm * (1.0 + m.friction);
  n.viscous_Nms_per_rad = truth.params().friction.viscous_Nms_per_rad * (1.0 + m.friction);
  return n;
}

Observers::Observers(const NominalModel& nominal, const ObserverCutoffs& cutoffs, double dt_s)
    : nominal_(nominal), cutoffs_(cutoffs), dt_(dt_s) {
  assert(dt_s > 0.0);
  alpha_v_ = 1.0 - std::exp(-cutoffs.velocity_radps * dt_s);
  alpha_d_ = 1.0 - std::exp(-cutoffs.dob_radps * dt_s);
  alpha_r_ = 1.0 - std::exp(-cutoffs.rfob_radps * dt_s);
}

ObserverState Observers::AtRest(const Vec3& q) const {
  ObserverState s;
  s.q_filtered = q;
  s.dob_filter = nominal_.Gravity(q);  // at rest the only disturbance is gravity, held by the motor
  s.rfob_filter = Vec3::Zero();
  return s;
}

ObserverOutput Observers::Step(ObserverState& s, const Vec3& q, const Vec3& tau_motor) const {
  ObserverOutput out;
  const Vec3 previous = s.q_filtered;
  s.q_filtered += alpha_v_ * (q - s.q_filtered);
  out.dq = (s.q_filtered - previous) / dt_;

  const Vec3 inertia_torque = nominal_.inertia_kgm2.cwiseProduct(out.dq - s.dq) / dt_;
  s.dq = out.dq;
  s.dob_filter += alpha_d_ * (tau_motor - inertia_torque - s.dob_filter);
  out.tau_dis = s.dob_filter;
  const Vec3 u = tau_motor - inertia_torque - nominal_.Gravity(q) - nominal_.Friction(out.dq);
  s.rfob_filter += alpha_r_ * (u - s.rfob_filter);
  out.tau_res = s.rfob_filter;
  return out;
}

}  // namespace tempo::control
