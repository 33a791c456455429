// Where the hardware ends: a device is what a robot gives a program through its SDK each control period,
// the encoder's angles to read and the motors' torques to write (OpenHaptics' hdGetDoublev /
// hdSetDoublev). Everything above it, the pseudo-differentiator, the DOB, the RFOB, the four-channel law,
// the model, safety and the logs, is tempo's and runs the same over every device: ControlledArm is the
// control stack over one device. The simulated Touch is one device (sim/arm.h, SimulatedDevice).
#pragma once

#include "control/bilateral.h"

namespace tempo::control {

class Device {
 public:
  virtual ~Device() = default;
  // The encoder's angles this period (rad), as the device measures them (quantised, noisy).
  virtual Vec3 ReadAngles() = 0;
  // The motors' torques for the coming period (N m; the stack has saturated them at the torque limit).
  virtual void WriteTorques(const Vec3& tau_Nm) = 0;
};

// tempo's control stack over one device. Each control period: Sense() reads the device's angles and steps
// the observers (velocity, DOB, RFOB) with the torque written the period before; Actuate(tau_ref) adds the
// DOB's compensation, saturates at the torque limit and writes the motor torque to the device.
class ControlledArm {
 public:
  ControlledArm(Device& device, RobotController controller)
      : device_(device), controller_(std::move(controller)) {}
  ControlledArm(const ControlledArm&) = delete;
  ControlledArm& operator=(const ControlledArm&) = delete;

  // At rest at `q_measured` (the angles the device reads at rest), without reading the device.
  void Reset(const Vec3& q_measured) { state_ = controller_.AtRest(q_measured); }
  JointResponse Sense() { return controller_.Sense(state_, device_.ReadAngles()); }
  // Returns the motor torque written; `saturated_joints` the joints at the limit.
  Vec3 Actuate(const Vec3& tau_ref, int* saturated_joints) {
    const Vec3 tau_motor = controller_.Actuate(state_, tau_ref, saturated_joints);
    device_.WriteTorques(tau_motor);
    return tau_motor;
  }

  const RobotController& controller() const { return controller_; }

 private:
  Device& device_;
  RobotController controller_;
  RobotControlState state_;
};

}  // namespace tempo::control
