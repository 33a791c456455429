// The simulated Touch opened from the config a device library's open() and a device process's kOpen get
// (link.h, OpenConfig): the plant's parameters, the sim config, the noise seed, the start pose, the arm and
// the operator's forces on it. The same SimulatedDevice as in process (link.h, Simulated), so that a
// recording or a rollout through a device library or over UDP is the in-process one bit for bit.
#pragma once

#include <memory>
#include <string>

#include "robot/touch_model.h"
#include "sim/arm.h"
#include "writing/operator_forces.h"

namespace tempo::device {

class OpenedDevice {
 public:
  // From the open config's JSON text {"config": {} (the simulated device takes no settings), "trial": {...}}.
  // Throws InputError naming `where` and the field.
  OpenedDevice(const std::string& config_json, const std::string& where);
  sim::SimulatedDevice& device() { return *device_; }
  // One period under the held torque, the paper (the replica's) and the operator's force on this arm.
  void Advance(double t_s) { device_->Advance(t_s, external_.get()); }

 private:
  std::unique_ptr<robot::RobotModel> truth_;
  std::unique_ptr<writing::OperatorForces> forces_;
  std::unique_ptr<sim::StylusForce> external_;  // holds a reference to *forces_
  std::unique_ptr<sim::SimulatedDevice> device_;
};

}  // namespace tempo::device
