#include "sim/arm.h"

#include <cmath>

namespace tempo::sim {

Vec3 Quantise(const Vec3& q, double resolution) {
  if (resolution <= 0.0) return q;
  return (q / resolution).array().round().matrix() * resolution;
}

SimulatedDevice::SimulatedDevice(const robot::RobotModel& truth, const ArmConfig& config, const Rates& rates,
                                 std::optional<PaperParameters> paper, uint64_t noise_seed)
    : truth_(truth),
      encoder_noise_rad_(config.encoder_noise_rad),
      rates_(rates),
      paper_(paper),
      rng_(noise_seed) {
  Reset(config.nominal_pose_rad);
}

void SimulatedDevice::Reset(const Vec3& q0) {
  plant_ = MakePlantState(truth_, q0);
  contact_ = PaperContactState{};
  tau_motor_.setZero();
  contact_force_N_.setZero();
}

Vec3 SimulatedDevice::ReadAngles() {
  Vec3 q = plant_.q;
  if (encoder_noise_rad_ > 0.0)
    for (int i = 0; i < robot::kDof; ++i) q[i] += encoder_noise_rad_ * noise_(rng_);
  return Quantise(q, truth_.params().encoder_resolution_rad);
}

void SimulatedDevice::Advance(double t_s, StylusForce* external) {
  const double h = rates_.substep_s();
  Vec3 contact = Vec3::Zero();
  Vec3 q_before = plant_.q;
  robot::ArmTrig trig(plant_.q);
  for (int k = 0; k < rates_.plant_substeps; ++k) {
    if (k > 0) {
      const Vec3 delta = plant_.q - q_before;
      if (delta.cwiseAbs().maxCoeff() < 0.01)
        trig.Advance(delta);
      else
        trig = robot::ArmTrig(plant_.q);
    }
    q_before = plant_.q;
    Vec3 force = Vec3::Zero();
    if (paper_ || external) {
      const Vec3 tip = truth_.TipPosition(trig);
      const Mat3 J = truth_.TipJacobian(trig);
      const Vec3 v = J * plant_.dq;
      if (paper_) {
        contact = PaperContactForce(*paper_, contact_, tip, v);
        force += contact;
      }
      if (external) force += external->Force(t_s + k * h, tip, v);
      PlantSubstep(truth_, trig, plant_, tau_motor_, J.transpose() * force, h);
    } else {
      PlantSubstep(truth_, trig, plant_, tau_motor_, Vec3::Zero(), h);
    }
  }
  contact_force_N_ = contact;
}

control::RobotController ArmController(const robot::RobotModel& fitted, const robot::RobotModel& truth,
                                       const ArmConfig& config, const Rates& rates) {
  return control::RobotController(
      control::Observers(control::MakeNominalModel(fitted, config.mismatch, config.nominal_pose_rad),
                         config.cutoffs, rates.control_period_s()),
      truth.params().torque_limit_Nm);
}

SimulatedArm::SimulatedArm(const robot::RobotModel& truth, const ArmConfig& config, const Rates& rates,
                           std::optional<PaperParameters> paper, uint64_t noise_seed,
                           const robot::RobotModel* fitted_to)
    : truth_(truth),
      rates_(rates),
      device_(truth, config, rates, paper, noise_seed),
      arm_(device_, ArmController(fitted_to ? *fitted_to : truth, truth, config, rates)) {
  Reset(config.nominal_pose_rad);
}

void SimulatedArm::Reset(const Vec3& q0) {
  device_.Reset(q0);
  const Vec3 q_measured = Quantise(q0, truth_.params().encoder_resolution_rad);
  arm_.Reset(q_measured);
  sample_ = ArmSample{};
  sample_.q_true = q0;
  sample_.tip_m = truth_.TipPosition(q0);
  sample_.response.q = q_measured;
}

const control::JointResponse& SimulatedArm::Sense() {
  sample_.response = arm_.Sense();
  return sample_.response;
}

void SimulatedArm::Actuate(const Vec3& tau_ref) {
  sample_.tau_ref = tau_ref;
  sample_.tau_motor = arm_.Actuate(tau_ref, &sample_.saturated_joints);
}

void SimulatedArm::Advance(double t_s, StylusForce* external) {
  device_.Advance(t_s, external);
  const PlantState& plant = device_.plant();
  sample_.q_true = plant.q;
  sample_.dq_true = plant.dq;
  sample_.tip_m = device_.tip_m();
  sample_.contact_force_N = device_.contact_force_N();
  sample_.in_contact = device_.in_contact();
}

}  // namespace tempo::sim
