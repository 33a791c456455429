#include "sim/waypoints.h"

#include <algorithm>
#include <cassert>

namespace tempo::sim {

double MinimumJerk(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
}

WaypointPath::WaypointPath(std::vector<Waypoint> waypoints) : waypoints_(std::move(waypoints)) {
  assert(!waypoints_.empty());
}

Eigen::Vector3d WaypointPath::operator()(double t) const {
  if (t <= waypoints_.front().t_s) return waypoints_.front().p_m;
  for (size_t i = 1; i < waypoints_.size(); ++i) {
    const Waypoint& a = waypoints_[i - 1];
    const Waypoint& b = waypoints_[i];
    if (t < b.t_s) return a.p_m + MinimumJerk((t - a.t_s) / (b.t_s - a.t_s)) * (b.p_m - a.p_m);
  }
  return waypoints_.back().p_m;
}

}  // namespace tempo::sim
