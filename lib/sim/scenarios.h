// Scripted bilateral scenarios: a hand moves the primary through free motion, down onto the paper, along
// a stroke while pressing, and up again. Shared by the tests (bounds on tracking and force errors) and the
// benchmark (simulation speed).
#pragma once

#include <vector>

#include "sim/pair.h"
#include "sim/waypoints.h"

namespace tempo::sim {

struct HandImpedance {
  double stiffness_Npm = 200.0;
  double damping_Nspm = 4.0;
};

// The press-and-stroke path of the primary's tip from the start pose: 0.5 s still, 1 s free lateral move
// of 20 mm, down to press_depth_m below the paper, a 25 mm stroke on the paper, and up again (5.5 s).
WaypointPath PressAndStrokePath(const robot::RobotModel& model, const Vec3& q_start, double paper_height_m,
                                double press_depth_m = 0.003);

struct BilateralMetrics {
  double tracking_rms_free_rad = 0.0;  // RMS over joints and samples of q_p - q_r (true angles)
  double tracking_rms_contact_rad = 0.0;
  double force_sum_rms_free_Nm = 0.0;  // RMS of tau_res_p + tau_res_r
  double force_sum_rms_contact_Nm = 0.0;
  double replica_torque_rms_contact_Nm = 0.0;  // RMS of tau_res_r in contact, the scale of the mirror
  double mirror_correlation = 0.0;    // correlation of tau_res_p with -tau_res_r in contact (all joints)
  double contact_force_mean_N = 0.0;  // mean normal force during the pressed stroke
  double contact_fraction = 0.0;      // of the pressed-stroke samples, the share in contact
  int saturated_ticks = 0;
  int free_samples = 0, contact_samples = 0;
};

// Runs the press-and-stroke scenario on a pair built from `config` and returns its metrics; `samples`
// (optional) receives every tick.
BilateralMetrics RunPressAndStroke(const robot::RobotModel& truth, const SimConfig& config,
                                   const HandImpedance& hand, std::vector<PairSample>* samples = nullptr);

}  // namespace tempo::sim
