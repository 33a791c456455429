#include "sim/paper_contact.h"

#include <algorithm>

namespace tempo::sim {

Eigen::Vector3d PaperContactForce(const PaperParameters& paper, PaperContactState& state,
                                  const Eigen::Vector3d& tip, const Eigen::Vector3d& tip_velocity_mps) {
  PaperContactState& s = state;
  const Eigen::Vector3d& v = tip_velocity_mps;
  const double depth = paper.height_m - tip.z();
  if (depth <= 0.0) {
    s.in_contact = false;
    s.slipping = false;
    return Eigen::Vector3d::Zero();
  }
  const Eigen::Vector2d p = tip.head<2>();
  if (!s.in_contact) {
    s.in_contact = true;
    s.slipping = false;
    s.anchor = p;
  }
  const double fn = std::max(0.0, paper.normal_stiffness_Npm * depth - paper.normal_damping_Nspm * v.z());
  Eigen::Vector2d ft =
      -paper.tangential_stiffness_Npm * (p - s.anchor) - paper.tangential_damping_Nspm * v.head<2>();
  const double limit = (s.slipping ? paper.friction_kinetic : paper.friction_static) * fn;
  const double norm = ft.norm();
  if (norm > limit) {
    s.slipping = true;
    const double kinetic = paper.friction_kinetic * fn;
    ft *= (norm > 0.0 ? kinetic / norm : 0.0);
    s.anchor = p + ft / paper.tangential_stiffness_Npm;
  } else if (s.slipping && norm < paper.friction_kinetic * fn) {
    s.slipping = false;
  }
  return Eigen::Vector3d(ft.x(), ft.y(), fn);
}

}  // namespace tempo::sim
