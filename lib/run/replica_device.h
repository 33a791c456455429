// The replica as the autonomous loop drives it (rollout.h): a device (control/device.h) whose control period
// the loop lets pass, and whose pen the log and the judge read. In process it is the simulator's Touch
// (sim::SimulatedDevice); a run config's "device" puts another behind it: a device library
// ({"plugin": FILE}: control/tempo_device.h, loaded with dlopen) or a device process over UDP
// ({"udp": "HOST:PORT"}: control/device_packet.h, served for the simulator by tempo-device-sim).
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "control/device.h"
#include "core/error.h"
#include "robot/touch_model.h"
#include "sim/sim_config.h"

namespace tempo::run {

using Vec3 = Eigen::Vector3d;

// What the link to a device counted (a device library's or a device process's): exchanges, and over UDP
// the answers that did not come within the timeout (each repeated once), came after it, or came damaged.
struct DeviceStats {
  std::string transport = "sim";  // "sim", "plugin", "udp"
  int64_t exchanges = 0, lost = 0, late = 0, corrupt = 0;
};

// The device stopped answering or failed (a device library's call failed, a device process gave no answer
// to a tick nor to its repeat, refused one): the loop holds the replica and ends the rollout.
class DeviceLost : public Error {
 public:
  explicit DeviceLost(const std::string& message) : Error(ExitCode::kRuntimeFault, message) {}
};

class ReplicaDevice : public control::Device {
 public:
  // One control period passes (a simulated device integrates it). Throws DeviceLost.
  virtual void Advance(double t_s) = 0;
  // The pen's tip (m) and the paper's force on it (N) after the period. Throws DeviceLost.
  virtual void ReadPen(Vec3& tip_m, Vec3& force_N) = 0;
  virtual DeviceStats stats() const { return {}; }
};

// The replica's device as the run config names it: a device library, or a device process over UDP.
struct DeviceLink {
  enum class Transport { kPlugin, kUdp };
  Transport transport = Transport::kPlugin;
  std::string plugin;  // kPlugin: the shared library
  std::string host;    // kUdp: where the device process listens
  int port = 0;
  // kUdp: how long an answer may take before the tick is sent again (once; a second miss loses the device).
  double timeout_ms = 1.0;
  nlohmann::json config = nlohmann::json::object();  // the device's own settings: open()'s "config"
  std::string Name() const;                          // the library's file, or "udp://HOST:PORT"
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
// The linked device, opened for the trial. A device library: throws ConfigError naming the file when it
// cannot be loaded, is no tempo device (no tempo_device_entry) or speaks another ABI, DataError when its
// open() fails. A device process: DataError naming the address when nothing answers the open within a
// second (three tries) or it refuses to open.
std::unique_ptr<ReplicaDevice> LinkedReplica(const DeviceLink& link, const ReplicaTrial& trial);
// A device library loads and speaks tempo's ABI (LinkedReplica's checks before open); for a config's read.
void CheckDeviceLink(const DeviceLink& link);
// The open config a device library's open() and a device process's kOpen get: {"config", "trial"}.
nlohmann::json OpenConfig(const DeviceLink& link, const ReplicaTrial& trial);

}  // namespace tempo::run
