// A path through timed waypoints with a minimum-jerk blend between consecutive ones: the scripted target
// of a hand in tests and benchmarks.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace tempo::sim {

struct Waypoint {
  double t_s;
  Eigen::Vector3d p_m;
};

// Minimum-jerk time law on [0, 1]: 10 s^3 - 15 s^4 + 6 s^5 (zero velocity and acceleration at both ends).
double MinimumJerk(double s);

class WaypointPath {
 public:
  // Waypoints in increasing time; before the first and after the last the path holds still.
  explicit WaypointPath(std::vector<Waypoint> waypoints);
  Eigen::Vector3d operator()(double t_s) const;
  double duration_s() const { return waypoints_.back().t_s; }

 private:
  std::vector<Waypoint> waypoints_;
};

}  // namespace tempo::sim
