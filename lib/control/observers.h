// The controller's view of the robot (paper, section II): a nominal model, velocity by pseudo-
// differentiation, a disturbance observer (DOB) and a reaction-force observer (RFOB).
//
// Each filter is a first-order low pass g/(s+g), discretised exactly at the control period
// (alpha = 1 - exp(-g dt)). All of them are const step functions; their memory is ObserverState.
#pragma once

#include "robot/touch_model.h"

namespace tempo::control {

using robot::Vec3;

// The nominal model: constant diagonal inertia J, gravity g_n(q) = (0, G2 cos q2, G3 sin q3) and friction
// f_n(dq) = Fc tanh(dq / eps) + b dq, as fitted on a real robot; it differs from the plant truth.
struct NominalModel {
  Vec3 inertia_kgm2 = Vec3::Constant(1e-3);
  double gravity_q2_Nm = 0.0;  // G2
  double gravity_q3_Nm = 0.0;  // G3
  Vec3 coulomb_Nm = Vec3::Zero();
  Vec3 viscous_Nms_per_rad = Vec3::Zero();
  double friction_smoothing_radps = 0.02;  // eps

  Vec3 Gravity(const Vec3& q) const;
  Vec3 Friction(const Vec3& dq) const;
};

// Relative errors of the nominal model against the truth (e.g. 0.05 = 5 % too large).
struct NominalMismatch {
  double inertia = 0.05;
  double gravity = -0.05;
  double friction = 0.10;
};

// The nominal model of `truth`: J = diag(M(q_nominal)) (1 + mismatch.inertia), gravity and friction
// coefficients scaled by (1 + mismatch.gravity) and (1 + mismatch.friction).
NominalModel MakeNominalModel(const robot::RobotModel& truth, const NominalMismatch& mismatch,
                              const Vec3& q_nominal);

struct ObserverCutoffs {
  double velocity_radps = 200.0;  // pseudo-differentiation g s / (s + g)
  double dob_radps = 200.0;       // disturbance observer
  double rfob_radps = 100.0;      // reaction-force observer
};

struct ObserverState {
  Vec3 q_filtered = Vec3::Zero();  // low-passed angle; velocity is its difference quotient
  Vec3 dq = Vec3::Zero();          // the last velocity, for the acceleration of the observers
  Vec3 dob_filter = Vec3::Zero();
  Vec3 rfob_filter = Vec3::Zero();
};

// What a robot's sensors and observers say: theta_res, dtheta_res, tau_dis and tau_res of the paper.
struct ObserverOutput {
  Vec3 dq = Vec3::Zero();
  Vec3 tau_dis = Vec3::Zero();  // disturbance estimate, compensated by the DOB
  Vec3 tau_res = Vec3::Zero();  // reaction torque: tau_dis - g_n(q) - f_n(dq) (minus the external torque)
};

class Observers {
 public:
  Observers(const NominalModel& nominal, const ObserverCutoffs& cutoffs, double dt_s);

  // The state of a robot at rest at q whose motor holds it against nominal gravity.
  ObserverState AtRest(const Vec3& q) const;
  // One control period: q is the measured angle now; tau_motor the torque applied over the last period
  // (reference plus compensation, after saturation), as the DOB must see what the motor really got.
  //   dq      = g_v s/(s+g_v) q                          (difference quotient of the low-passed angle)
  //   tau_dis = g_d/(s+g_d) (tau_motor - J s dq)
  //   tau_res = g_r/(s+g_r) (tau_motor - J s dq - g_n(q) - f_n(dq))
  // Continuous-time texts write the DOB as LPF(tau + J g dq) - J g dq; at 1 kHz that form leaves a
  // steady error of g dt / 2 of a ramping disturbance, so the acceleration is differenced explicitly.
  ObserverOutput Step(ObserverState& state, const Vec3& q, const Vec3& tau_motor) const;

  const NominalModel& nominal() const { return nominal_; }
  double dt() const { return dt_; }

 private:
  NominalModel nominal_;
  ObserverCutoffs cutoffs_;
  double dt_;
  double alpha_v_, alpha_d_, alpha_r_;
};

}  // namespace tempo::control
