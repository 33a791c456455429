// A robot arm as tempo's tick loops drive it (the recorder's pair, the autonomous loop): a device
// (control/device.h) whose control period the loop lets pass, and whose pen the log and the judge read.
// In process it is the simulator's Touch (sim::SimulatedDevice, with the operator's forces of the trial:
// simulated.h); a config's "device" puts another behind it: a device library ({"plugin": FILE}:
// control/tempo_device.h, loaded with dlopen) or a device process over UDP ({"udp": "HOST:PORT"}:
// control/device_packet.h, served for the simulator by tempo-device-sim, server.h).
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "control/device.h"
#include "core/error.h"
#include "core/json_reader.h"
#include "robot/touch_model.h"
#include "sim/sim_config.h"
#include "writing/operator_forces.h"

namespace tempo::device {

using Vec3 = Eigen::Vector3d;

// What the link to a device counted (a device library's or a device process's): exchanges, and over UDP
// the answers that did not come within the timeout (each repeated once), came after it, or came damaged.
struct DeviceStats {
  std::string transport = "sim";  // "sim", "plugin", "udp"
  int64_t exchanges = 0, lost = 0, late = 0, corrupt = 0;
};

// The device stopped answering or failed (a device library's call failed, a device process gave no answer
// to a tick nor to its repeat, refused one): the loop holds and ends.
class DeviceLost : public Error {
 public:
  explicit DeviceLost(const std::string& message) : Error(ExitCode::kRuntimeFault, message) {}
};

class LinkedDevice : public control::Device {
 public:
  // One control period passes (a simulated device integrates it). Throws DeviceLost.
  virtual void Advance(double t_s) = 0;
  // The pen's tip (m) and the paper's force on it (N) after the period. Throws DeviceLost.
  virtual void ReadPen(Vec3& tip_m, Vec3& force_N) = 0;
  virtual DeviceStats stats() const { return {}; }
};

// A device as a config names it: a device library, or a device process over UDP.
struct DeviceLink {
  enum class Transport { kPlugin, kUdp };
  Transport transport = Transport::kPlugin;
  std::string plugin;  // kPlugin: the shared library
  std::string host;    // kUdp: where the device process listens
  int port = 0;
  // kUdp: how long an answer may take before the tick is sent again (once; a second miss loses the device).
  double timeout_ms = 1.0;
  nlohmann::json config = nlohmann::json::object();  // the device's own settings: open()'s "config"
  std::string Address() const;  // kUdp: "HOST:PORT" ("[V6]:PORT"), as the config writes it
  std::string Name() const;     // the library's file, or "udp://HOST:PORT"
};

// A config's "device" key: absent or "sim" (in process: nullopt), {"plugin": FILE, "config": {...}} or
// {"udp": "HOST:PORT", "timeout_ms": T, "config": {...}}. A device library is loaded and checked now
// (CheckLink). Throws ConfigError at the key.
std::optional<DeviceLink> ReadLink(JsonReader& r, const char* key);
nlohmann::json LinkToJson(const DeviceLink& link);

// Which arm of the pair a device is: the primary (in the operator's hand, no paper) or the replica (its pen
// on the paper; the only arm in autonomy).
enum class Arm { kPrimary, kReplica };

// What a trial's device starts from: the simulator's plant (its parameters with the trial's friction), the
// sim config (rates, paper, the trial's encoder noise), the noise seed, the start pose, the arm, and the
// operator's forces on it (a recording's; null in autonomy). A real device may ignore all but the arm.
struct Trial {
  const robot::RobotModel* truth = nullptr;
  const sim::SimConfig* sim = nullptr;
  uint64_t seed = 0;
  Vec3 q0 = Vec3::Zero();
  Arm arm = Arm::kReplica;
  const writing::OperatorForces* forces = nullptr;
};

// The simulator's Touch in process.
std::unique_ptr<LinkedDevice> Simulated(const Trial& trial);
// The linked device, opened for the trial. A device library: throws ConfigError naming the file when it
// cannot be loaded, is no tempo device (no tempo_device_entry) or speaks another ABI, DataError when its
// open() fails. A device process: DataError naming the address when nothing answers the open within a
// second (three tries) or it refuses to open.
std::unique_ptr<LinkedDevice> Open(const DeviceLink& link, const Trial& trial);
// The link's device, or the simulator's Touch in process without one.
std::unique_ptr<LinkedDevice> Open(const std::optional<DeviceLink>& link, const Trial& trial);
// A device library loads and speaks tempo's ABI (Open's checks before open); for a config's read.
void CheckLink(const DeviceLink& link);
// The open config a device library's open() and a device process's kOpen get: {"config", "trial"}, the trial
// {"robot", "sim", "seed", "q0_rad", "arm": "primary" | "replica", "operator" (writing/operator_forces.h;
// absent in autonomy)}.
nlohmann::json OpenConfig(const DeviceLink& link, const Trial& trial);

}  // namespace tempo::device
