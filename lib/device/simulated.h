// The simulator's Touch as one arm of a trial (link.h's Trial): the same SimulatedDevice with the paper under
// the replica's pen and the operator's force on the arm's stylus (the hand on the primary, any pushes on the
// replica), whether tempo drives it in process (link.h, Simulated) or it is opened from the config a device
// library's open() and a device process's kOpen get (OpenedDevice: the device library and tempo-device-sim),
// so that a recording or a rollout through the boundary is the in-process one bit for bit.
#pragma once

#include <memory>
#include <string>

#include "device/link.h"
#include "robot/touch_model.h"
#include "sim/arm.h"
#include "writing/operator_forces.h"

namespace tempo::device {

class SimulatedArmDevice {
 public:
  // `t.truth`, `t.sim` and `t.forces` must outlive it.
  explicit SimulatedArmDevice(const Trial& t);
  sim::SimulatedDevice& device() { return device_; }
  // One period under the held torque, the paper (the replica's) and the operator's force on this arm.
  void Advance(double t_s) { device_.Advance(t_s, external_.get()); }

 private:
  sim::SimulatedDevice device_;
  std::unique_ptr<sim::StylusForce> external_;  // the operator's hand on the primary, pushes on the replica
};

// A simulated arm opened from an open config's JSON text {"config": {} (the simulated device takes no
// settings), "trial": {...}}, owning what the trial describes.
class OpenedDevice {
 public:
  // Throws InputError naming `where` and the field.
  OpenedDevice(const std::string& config_json, const std::string& where);
  sim::SimulatedDevice& device() { return arm_->device(); }
  void Advance(double t_s) { arm_->Advance(t_s); }

 private:
  std::unique_ptr<robot::RobotModel> truth_;
  std::unique_ptr<sim::SimConfig> sim_;
  std::unique_ptr<writing::OperatorForces> forces_;
  std::unique_ptr<SimulatedArmDevice> arm_;  // over *truth_, *sim_ and *forces_
};

}  // namespace tempo::device
