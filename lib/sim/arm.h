// One simulated Touch under tempo's control stack. The device (SimulatedDevice, control/device.h's
// boundary): the plant truth, the paper under its pen, an encoder (noise, quantisation) and the motors.
// Above it, the same stack that runs over any device (control::ControlledArm): the observers and the
// DOB-compensated torque. The tick loop (pair.h, or the autonomous loop) calls, each control period:
// Sense() -> (bilateral law) -> Actuate(tau_ref) -> Advance(external force).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <random>

#include "control/bilateral.h"
#include "control/device.h"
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

// The simulated device: what a real Touch would be beside tempo's stack. It reads its encoder (the plant's
// angle, noise, quantisation to the resolution), holds the torque written for the period and integrates the
// plant over it (Advance), with the paper (if any) and an external force on the stylus. Its plant state,
// tip and contact force are the simulator's truth, for logs and the judge.
class SimulatedDevice : public control::Device {
 public:
  SimulatedDevice(const robot::RobotModel& truth, const ArmConfig& config, const Rates& rates,
                  std::optional<PaperParameters> paper, uint64_t noise_seed);

  // At rest at q0, off the paper, no torque.
  void Reset(const Vec3& q0);
  Vec3 ReadAngles() override;
  void WriteTorques(const Vec3& tau_Nm) override { tau_motor_ = tau_Nm; }
  // Integrates one control period under the torque written, the paper (if any) and `external` (if any).
  void Advance(double t_s, StylusForce* external);

  const PlantState& plant() const { return plant_; }
  Vec3 tip_m() const { return truth_.TipPosition(plant_.q); }  // the pen's tip, base frame
  const Vec3& contact_force_N() const { return contact_force_N_; }
  bool in_contact() const { return contact_.in_contact; }

 private:
  const robot::RobotModel& truth_;
  double encoder_noise_rad_;
  Rates rates_;
  std::optional<PaperParameters> paper_;
  PlantState plant_;
  PaperContactState contact_;
  Vec3 tau_motor_ = Vec3::Zero();
  Vec3 contact_force_N_ = Vec3::Zero();
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_{0.0, 1.0};
};

// The simulated device under tempo's control stack (control::ControlledArm), with what it did each period.
class SimulatedArm {
 public:
  // The controller's nominal model is fitted to `fitted_to` (by default the truth), off by config.mismatch:
  // a plant changed after the fit (a trial's friction perturbation) passes the robot it was fitted on.
  SimulatedArm(const robot::RobotModel& truth, const ArmConfig& config, const Rates& rates,
               std::optional<PaperParameters> paper, uint64_t noise_seed = 0,
               const robot::RobotModel* fitted_to = nullptr);
  SimulatedArm(const SimulatedArm&) = delete;  // the stack holds the device by reference
  SimulatedArm& operator=(const SimulatedArm&) = delete;

  void Reset(const Vec3& q0);
  // Reads the encoder and steps the observers with the torque applied over the last period.
  const control::JointResponse& Sense();
  // Sets the motor torque for the coming period from a torque reference.
  void Actuate(const Vec3& tau_ref);
  // Integrates one control period under the held motor torque, the paper (if any) and `external` (if any).
  void Advance(double t_s, StylusForce* external);

  const ArmSample& sample() const { return sample_; }
  const PlantState& plant() const { return device_.plant(); }
  const robot::RobotModel& truth() const { return truth_; }
  const control::RobotController& controller() const { return arm_.controller(); }
  const Rates& rates() const { return rates_; }

 private:
  const robot::RobotModel& truth_;
  Rates rates_;
  SimulatedDevice device_;
  control::ControlledArm arm_;  // over device_
  ArmSample sample_;
};

// tempo's controller of a simulated Touch: observers at the config's cut-offs over the nominal model fitted
// to `fitted` (off by config.mismatch), the torque limit of `truth`.
control::RobotController ArmController(const robot::RobotModel& fitted, const robot::RobotModel& truth,
                                       const ArmConfig& config, const Rates& rates);

// Encoder reading: the angle plus noise, quantised to the resolution (round to nearest count).
Vec3 Quantise(const Vec3& q, double resolution_rad);

}  // namespace tempo::sim
