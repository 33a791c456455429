#include "run/replica_device.h"

#include <dlfcn.h>

#include <array>

#include "control/tempo_device.h"
#include "core/error.h"
#include "sim/arm.h"

namespace tempo::run {

namespace {

class InProcess : public ReplicaDevice {
 public:
  explicit InProcess(const ReplicaTrial& t)
      : device_(*t.truth, t.sim->arm, t.sim->rates, t.sim->paper, t.seed) {
    device_.Reset(t.q0);
  }
  Vec3 ReadAngles() override { return device_.ReadAngles(); }
  void WriteTorques(const Vec3& tau) override { device_.WriteTorques(tau); }
  void Advance(double t_s) override { device_.Advance(t_s, nullptr); }
  void ReadPen(Vec3& tip, Vec3& force) override {
    tip = device_.tip_m();
    force = device_.contact_force_N();
  }

 private:
  sim::SimulatedDevice device_;
};

// A loaded library and its table of calls; closes it when the last user goes.
struct Library {
  void* handle = nullptr;
  const tempo_device_api* api = nullptr;
  ~Library() {
    if (handle) dlclose(handle);
  }
};

std::shared_ptr<Library> Load(const DevicePlugin& p) {
  auto lib = std::make_shared<Library>();
  lib->handle = dlopen(p.file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!lib->handle) {
    const char* why = dlerror();
    throw ConfigError(p.file, "/", std::string("cannot load the device library: ") + (why ? why : "unknown"));
  }
  auto entry = reinterpret_cast<tempo_device_entry_fn>(dlsym(lib->handle, "tempo_device_entry"));
  if (!entry) throw ConfigError(p.file, "/", "not a tempo device library (no tempo_device_entry)");
  lib->api = entry();
  if (!lib->api) throw ConfigError(p.file, "/", "tempo_device_entry returned no device");
  if (lib->api->abi != TEMPO_DEVICE_ABI)
    throw ConfigError(p.file, "/",
                      "a device of ABI " + std::to_string(lib->api->abi) + "; this tempo speaks " +
                          std::to_string(TEMPO_DEVICE_ABI) + " (control/tempo_device.h)");
  for (const void* call :
       {reinterpret_cast<const void*>(lib->api->open), reinterpret_cast<const void*>(lib->api->read_angles),
        reinterpret_cast<const void*>(lib->api->write_torques),
        reinterpret_cast<const void*>(lib->api->advance), reinterpret_cast<const void*>(lib->api->error),
        reinterpret_cast<const void*>(lib->api->close)})
    if (!call) throw ConfigError(p.file, "/", "its device table lacks a required call");
  return lib;
}

class Plugin : public ReplicaDevice {
 public:
  Plugin(const DevicePlugin& p, const ReplicaTrial& t) : file_(p.file), truth_(*t.truth), lib_(Load(p)) {
    const nlohmann::json open_config{{"config", p.config},
                                     {"trial",
                                      {{"robot", robot::RobotParametersToJson(t.truth->params())},
                                       {"sim", sim::SimConfigToJson(*t.sim)},
                                       {"seed", t.seed},
                                       {"q0_rad", {t.q0[0], t.q0[1], t.q0[2]}}}}};
    std::array<char, 1024> err{};
    device_ = lib_->api->open(open_config.dump().c_str(), err.data(), err.size());
    if (!device_) throw DataError(file_, "/", std::string("the device did not open: ") + err.data());
  }
  ~Plugin() override {
    if (device_) lib_->api->close(device_);
  }
  Plugin(const Plugin&) = delete;
  Plugin& operator=(const Plugin&) = delete;

  Vec3 ReadAngles() override {
    double q[3];
    Check(lib_->api->read_angles(device_, q), "read its angles");
    last_q_ = Vec3(q[0], q[1], q[2]);
    return last_q_;
  }
  void WriteTorques(const Vec3& tau) override {
    const double t[3] = {tau[0], tau[1], tau[2]};
    Check(lib_->api->write_torques(device_, t), "take its torques");
  }
  void Advance(double t_s) override { Check(lib_->api->advance(device_, t_s), "pass its period"); }
  void ReadPen(Vec3& tip, Vec3& force) override {
    tip = truth_.TipPosition(last_q_);  // without a pen sensor: the tip of the measured angles, no force
    force.setZero();
    if (!lib_->api->read_pen) return;
    double p[3], f[3];
    Check(lib_->api->read_pen(device_, p, f), "read its pen");
    tip = Vec3(p[0], p[1], p[2]);
    force = Vec3(f[0], f[1], f[2]);
  }

 private:
  void Check(int status, const char* what) {
    if (status != 0)
      throw Error(ExitCode::kRuntimeFault,
                  file_ + ": the device failed to " + what + ": " + lib_->api->error(device_));
  }
  std::string file_;
  const robot::RobotModel& truth_;
  std::shared_ptr<Library> lib_;
  tempo_device* device_ = nullptr;
  Vec3 last_q_ = Vec3::Zero();
};

}  // namespace

std::unique_ptr<ReplicaDevice> SimulatedReplica(const ReplicaTrial& t) {
  return std::make_unique<InProcess>(t);
}

std::unique_ptr<ReplicaDevice> PluginReplica(const DevicePlugin& p, const ReplicaTrial& t) {
  return std::make_unique<Plugin>(p, t);
}

void CheckDevicePlugin(const DevicePlugin& p) { Load(p); }

}  // namespace tempo::run
