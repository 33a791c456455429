// The replica as the autonomous loop drives it (rollout.h): a device (control/device.h) whose control period
// the loop lets pass, and whose pen the log and the judge read. In process it is the simulator's Touch
// (sim::SimulatedDevice); a run config's "device" {"plugin": FILE, "config": {...}} puts a device library
// behind it instead (control/tempo_device.h), loaded with dlopen.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "control/device.h"
#include "robot/touch_model.h"
#include "sim/sim_config.h"

namespace tempo::run {

using Vec3 = Eigen::Vector3d;

class ReplicaDevice : public control::Device {
 public:
  // One control period passes (a simulated device integrates it).
  virtual void Advance(double t_s) = 0;
  // The pen's tip (m) and the paper's force on it (N) after the period.
  virtual void ReadPen(Vec3& tip_m, Vec3& force_N) = 0;
};

// A device library as the run config names it.
struct DevicePlugin {
  std::string file;                                  // the shared library
  nlohmann::json config = nlohmann::json::object();  // passed to its open() as "config"
};

// What a trial's device starts from: the simulator's plant (its parameters with the trial's friction), the
// sim config (rates, paper, the trial's encoder noise), the noise seed and the start pose.
struct ReplicaTrial {
  const robot::RobotModel* truth = nullptr;
  const sim::SimConfig* sim = nullptr;
  uint64_t seed = 0;
  Vec3 q0 = Vec3::Zero();
};

// The simulator's Touch in process.
std::unique_ptr<ReplicaDevice> SimulatedReplica(const ReplicaTrial& trial);
// The device library's, opened for the trial. Throws ConfigError naming the file when it cannot be loaded,
// is no tempo device (no tempo_device_entry) or speaks another ABI, DataError when its open() fails.
std::unique_ptr<ReplicaDevice> PluginReplica(const DevicePlugin& plugin, const ReplicaTrial& trial);
// The library loads and speaks tempo's ABI (the checks of PluginReplica before open); for a config's read.
void CheckDevicePlugin(const DevicePlugin& plugin);

}  // namespace tempo::run
