// Pen-on-paper contact of the replica: a horizontal sheet at z = height_m (base frame).
//
// Normal: penalty spring-damper on the penetration d = height - z_tip > 0,
//   F_n = max(0, k_n d - c_n dz_tip).
// Tangential: dry friction with stick-slip through an anchor (stick) point a on the paper. While sticking
// the pen tip is held by a stiff spring-damper, F_t = -k_t (p_xy - a) - c_t v_xy; when |F_t| exceeds
// mu_static F_n the tip slips: the force drops to mu_kinetic F_n along the pull and the anchor is dragged
// along so that the spring alone carries that force; it sticks again once the pull falls below
// mu_kinetic F_n. Static above kinetic friction is what makes slow strokes stick and slip.
#pragma once

#include <Eigen/Core>

namespace tempo::sim {

struct PaperParameters {
  double height_m = -0.07;
  double normal_stiffness_Npm = 5000.0;
  double normal_damping_Nspm = 10.0;
  double friction_static = 0.30;
  double friction_kinetic = 0.25;
  double tangential_stiffness_Npm = 5000.0;
  double tangential_damping_Nspm = 10.0;
};

struct PaperContactState {
  bool in_contact = false;
  bool slipping = false;
  Eigen::Vector2d anchor = Eigen::Vector2d::Zero();
};

// Force of the paper on the pen tip (N, base frame); updates the stick/slip state.
Eigen::Vector3d PaperContactForce(const PaperParameters& paper, PaperContactState& state,
                                  const Eigen::Vector3d& tip_m, const Eigen::Vector3d& tip_velocity_mps);

}  // namespace tempo::sim
