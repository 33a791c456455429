// One simulated Touch with its sensors and its own control stack: the plant truth, an encoder, the
// observers and the DOB-compensated motor. The tick loop (pair.h, or the autonomous loop) calls, each
// control period: Sense() -> (bilateral law) -> Actuate(tau_ref) -> Advance(external force).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <random>

#include "control/bilateral.h"
#include "core/rates.h"
#include "sim/paper_contact.h"
#include "sim/plant.h"

namespace tempo::sim {

// A force on the stylus tip from outside the robot (the operator's hand), evaluated at every substep.
class StylusForce {
 public:
  virtual ~StylusForce() = default;
  // Force on the tip (N, base frame) at time t from the tip's position (m) and velocity (m/s).
  virtual Vec3 Force(double t_s, const Vec3& tip_m, const Vec3& tip_velocity_mps) = 0;
};

struct ArmConfig {
  control::ObserverCutoffs cutoffs;
  control::NominalMismatch mismatch;
  Vec3 nominal_pose_rad = Vec3(0.0, 0.35, 0.75);  // pose at which the nominal inertia J is taken
  double encoder_noise_rad = 0.0;                 // Gaussian, before quantisation
};

// What one arm did over the last control period, for logs and QA.
struct ArmSample {
  control::JointResponse response;  // measured angle, observed velocity and reaction torque
  Vec3 tau_ref = Vec3::Zero();
  Vec3 tau_motor = Vec3::Zero();
  Vec3 q_true = Vec3::Zero();
  Vec3 dq_true = Vec3::Zero();
  Vec3 tip_m = Vec3::Zero();
  Vec3 contact_force_N = Vec3::Zero();  // paper on the pen (zero for an arm without paper)
  bool in_contact = false;
  int saturated_joints = 0;
};

class SimulatedArm {
 public:
  // The controller's nominal model is fitted to `fitted_to` (by default the truth), off by config.mismatch:
  // a plant changed after the fit (a trial's friction perturbation) passes the robot it was fitted on.
  SimulatedArm(const robot::RobotModel& truth, const ArmConfig& config, const Rates& rates,
               std::optional<PaperParameters> paper, uint64_t noise_seed = 0,
               const robot::RobotModel* fitted_to = nullptr);

  void Reset(const Vec3& q0);
  // Reads the encoder and steps the observers with the torque applied over the last period.
  const control::JointResponse& Sense();
  // Sets the motor torque for the coming period from a torque reference.
  void Actuate(const Vec3& tau_ref);
  // Integrates one control period under the held motor torque, the paper (if any) and `external` (if any).
  void Advance(double t_s, StylusForce* external);

  const ArmSample& sample() const { return sample_; }
  const PlantState& plant() const { return plant_; }
  const robot::RobotModel& truth() const { return truth_; }
  const control::RobotController& controller() const { return controller_; }
  const Rates& rates() const { return rates_; }
  Vec3 MeasureAngle();

 private:
  const robot::RobotModel& truth_;
  ArmConfig config_;
  Rates rates_;
  std::optional<PaperParameters> paper_;
  control::RobotController controller_;
  PlantState plant_;
  control::RobotControlState control_state_;
  PaperContactState contact_;
  ArmSample sample_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_{0.0, 1.0};
};

// Encoder reading: the angle plus noise, quantised to the resolution (round to nearest count).
Vec3 Quantise(const Vec3& q, double resolution_rad);

}  // namespace tempo::sim
