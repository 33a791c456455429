#include "device/link.h"

#include <dlfcn.h>

#include <array>
#include <chrono>
#include <sstream>

#include "control/device_packet.h"
#include "control/tempo_device.h"
#include "core/error.h"
#include "core/udp.h"
#include "device/simulated.h"
#include "sim/arm.h"

namespace tempo::device {

namespace {

class InProcess : public LinkedDevice {
 public:
  explicit InProcess(const Trial& t) : arm_(t) {}
  Vec3 ReadAngles() override { return arm_.device().ReadAngles(); }
  void WriteTorques(const Vec3& tau) override { arm_.device().WriteTorques(tau); }
  void Advance(double t_s) override { arm_.Advance(t_s); }
  void ReadPen(Vec3& tip, Vec3& force) override {
    tip = arm_.device().tip_m();
    force = arm_.device().contact_force_N();
  }

 private:
  SimulatedArmDevice arm_;
};

// A loaded library and its table of calls; closes it when the last user goes.
struct Library {
  void* handle = nullptr;
  const tempo_device_api* api = nullptr;
  ~Library() {
    if (handle) dlclose(handle);
  }
};

std::shared_ptr<Library> Load(const DeviceLink& link) {
  const std::string& file = link.plugin;
  auto lib = std::make_shared<Library>();
  lib->handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!lib->handle) {
    const char* why = dlerror();
    throw ConfigError(file, "/", std::string("cannot load the device library: ") + (why ? why : "unknown"));
  }
  auto entry = reinterpret_cast<tempo_device_entry_fn>(dlsym(lib->handle, "tempo_device_entry"));
  if (!entry) throw ConfigError(file, "/", "not a tempo device library (no tempo_device_entry)");
  lib->api = entry();
  if (!lib->api) throw ConfigError(file, "/", "tempo_device_entry returned no device");
  if (lib->api->abi != TEMPO_DEVICE_ABI)
    throw ConfigError(file, "/",
                      "a device of ABI " + std::to_string(lib->api->abi) + "; this tempo speaks " +
                          std::to_string(TEMPO_DEVICE_ABI) + " (control/tempo_device.h)");
  for (const void* call :
       {reinterpret_cast<const void*>(lib->api->open), reinterpret_cast<const void*>(lib->api->read_angles),
        reinterpret_cast<const void*>(lib->api->write_torques),
        reinterpret_cast<const void*>(lib->api->advance), reinterpret_cast<const void*>(lib->api->error),
        reinterpret_cast<const void*>(lib->api->close)})
    if (!call) throw ConfigError(file, "/", "its device table lacks a required call");
  return lib;
}

class Plugin : public LinkedDevice {
 public:
  Plugin(const DeviceLink& link, const Trial& t) : file_(link.plugin), truth_(*t.truth), lib_(Load(link)) {
    std::array<char, 1024> err{};
    device_ = lib_->api->open(OpenConfig(link, t).dump().c_str(), err.data(), err.size());
    if (!device_) throw DataError(file_, "/", std::string("the device did not open: ") + err.data());
  }
  ~Plugin() override {
    if (device_) lib_->api->close(device_);
  }
  Plugin(const Plugin&) = delete;
  Plugin& operator=(const Plugin&) = delete;

  Vec3 ReadAngles() override {
    double q[3];
    ++exchanges_;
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
  DeviceStats stats() const override { return {"plugin", exchanges_, 0, 0, 0}; }

 private:
  void Check(int status, const char* what) {
    if (status != 0)
      throw DeviceLost(file_ + ": the device failed to " + what + ": " + lib_->api->error(device_));
  }
  int64_t exchanges_ = 0;
  std::string file_;
  const robot::RobotModel& truth_;
  std::shared_ptr<Library> lib_;
  tempo_device* device_ = nullptr;
  Vec3 last_q_ = Vec3::Zero();
};

namespace udp = control::udp;

// A device process over UDP (control/device_packet.h): the angles of a period come with the answer to the
// period before (the first with the answer to the open); Advance sends the torques and waits for the answer.
class Udp : public LinkedDevice {
 public:
  Udp(const DeviceLink& link, const Trial& t)
      : name_(link.Name()), truth_(*t.truth), timeout_s_(link.timeout_ms * 1e-3), socket_(Connected(link)) {
    udp::Packet open;
    open.kind = udp::Kind::kOpen;
    open.text = OpenConfig(link, t).dump();
    std::vector<uint8_t> bytes;
    try {
      bytes = udp::Encode(open);
    } catch (const std::length_error& e) {  // an open config larger than a datagram
      throw DataError(name_, "/", std::string("the device did not open: ") + e.what());
    }
    for (int attempt = 0; attempt < 3; ++attempt) {
      if (!socket_.Send(bytes)) continue;
      const std::optional<udp::Packet> answer = Await(0, 1.0 / 3.0);
      if (!answer) continue;
      if (answer->kind == udp::Kind::kRefused)
        throw DataError(name_, "/", "the device did not open: " + answer->text);
      if (answer->kind != udp::Kind::kOpened) continue;
      q_ = Vec3(answer->q_rad[0], answer->q_rad[1], answer->q_rad[2]);
      tip_ = truth_.TipPosition(q_);
      return;
    }
    throw DataError(name_, "/",
                    refused_ ? "the device did not open: nothing listens there"
                             : "the device did not open: no answer within 1 s (three tries)");
  }
  ~Udp() override {
    udp::Packet close;
    close.kind = udp::Kind::kClose;
    close.seq = seq_ + 1;
    socket_.Send(udp::Encode(close));  // best effort: a device process holds when its ticks stop
  }
  Udp(const Udp&) = delete;
  Udp& operator=(const Udp&) = delete;

  Vec3 ReadAngles() override { return q_; }
  void WriteTorques(const Vec3& tau) override { tau_ = tau; }
  void Advance(double t_s) override {
    udp::Packet tick;
    tick.kind = udp::Kind::kTick;
    tick.seq = ++seq_;
    tick.t_s = t_s;
    tick.tau_Nm = {tau_[0], tau_[1], tau_[2]};
    const std::vector<uint8_t> bytes = udp::Encode(tick);
    ++exchanges_;
    std::optional<udp::Packet> answer;
    for (int attempt = 0; attempt < 2 && !answer; ++attempt) {  // a missing answer: the same tick once more
      socket_.Send(bytes);
      answer = Await(seq_, timeout_s_);
      if (!answer) ++lost_;
    }
    if (!answer) {
      std::ostringstream why;
      why << name_ << ": the device " << (refused_ ? "is gone (nothing listens there)" : "stopped answering")
          << ": no answer to tick " << seq_ << " (t = " << t_s << " s) nor to its repeat within "
          << timeout_s_ * 1e3 << " ms";
      throw DeviceLost(why.str());
    }
    if (answer->kind == udp::Kind::kRefused)
      throw DeviceLost(name_ + ": the device refused tick " + std::to_string(seq_) + ": " + answer->text);
    q_ = Vec3(answer->q_rad[0], answer->q_rad[1], answer->q_rad[2]);
    has_pen_ = (answer->flags & udp::kHasPen) != 0;
    tip_ = has_pen_ ? Vec3(answer->tip_m[0], answer->tip_m[1], answer->tip_m[2]) : truth_.TipPosition(q_);
    force_ = Vec3(answer->force_N[0], answer->force_N[1], answer->force_N[2]);
  }
  void ReadPen(Vec3& tip, Vec3& force) override {
    tip = tip_;  // without a pen sensor: the tip of the measured angles, no force
    force = has_pen_ ? force_ : Vec3::Zero();
  }
  DeviceStats stats() const override { return {"udp", exchanges_, lost_, late_, corrupt_}; }

 private:
  static UdpSocket Connected(const DeviceLink& link) {
    try {
      return UdpSocket::Connect(link.host, link.port);
    } catch (const Error& e) {
      throw DataError(link.Name(), "/", std::string("the device did not open: ") + e.what());
    }
  }
  // The answer to `seq` (kState, kOpened or kRefused of that seq) within timeout_s, or nullopt; answers to
  // earlier ticks are late, damaged packets corrupt, and both are skipped.
  std::optional<udp::Packet> Await(uint32_t seq, double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    for (;;) {
      const double left_s = std::chrono::duration<double>(end - std::chrono::steady_clock::now()).count();
      if (left_s <= 0.0) return std::nullopt;
      size_t length = 0;
      switch (socket_.Wait(buffer_, length, left_s)) {
        case UdpSocket::Receive::kTimeout:
          return std::nullopt;
        case UdpSocket::Receive::kRefused:
          refused_ = true;
          return std::nullopt;
        case UdpSocket::Receive::kData:
          break;
      }
      std::optional<udp::Packet> p = udp::Decode(buffer_.data(), length, nullptr);
      if (!p) {
        ++corrupt_;
        continue;
      }
      if (p->seq == seq) return p;
      ++late_;
    }
  }

  std::string name_;
  const robot::RobotModel& truth_;
  double timeout_s_;
  UdpSocket socket_;
  std::vector<uint8_t> buffer_;
  uint32_t seq_ = 0;
  Vec3 q_ = Vec3::Zero(), tau_ = Vec3::Zero(), tip_ = Vec3::Zero(), force_ = Vec3::Zero();
  bool has_pen_ = false, refused_ = false;
  int64_t exchanges_ = 0, lost_ = 0, late_ = 0, corrupt_ = 0;
};

}  // namespace

std::unique_ptr<LinkedDevice> Simulated(const Trial& t) { return std::make_unique<InProcess>(t); }

std::unique_ptr<LinkedDevice> Open(const DeviceLink& link, const Trial& t) {
  if (link.transport == DeviceLink::Transport::kUdp) return std::make_unique<Udp>(link, t);
  return std::make_unique<Plugin>(link, t);
}

std::unique_ptr<LinkedDevice> Open(const std::optional<DeviceLink>& link, const Trial& t) {
  return link ? Open(*link, t) : Simulated(t);
}

void CheckLink(const DeviceLink& link) {
  if (link.transport == DeviceLink::Transport::kPlugin) Load(link);
}

std::string DeviceLink::Address() const {
  return (host.find(':') != std::string::npos ? "[" + host + "]" : host) + ":" + std::to_string(port);
}

std::string DeviceLink::Name() const {
  return transport == Transport::kPlugin ? plugin : "udp://" + Address();
}

nlohmann::json OpenConfig(const DeviceLink& link, const Trial& t) {
  nlohmann::json trial{{"robot", robot::RobotParametersToJson(t.truth->params())},
                       {"sim", sim::SimConfigToJson(*t.sim)},
                       {"seed", t.seed},
                       {"q0_rad", {t.q0[0], t.q0[1], t.q0[2]}},
                       {"arm", t.arm == Arm::kPrimary ? "primary" : "replica"}};
  if (t.forces) trial["operator"] = writing::OperatorForcesToJson(*t.forces);
  return {{"config", link.config}, {"trial", trial}};
}

std::optional<DeviceLink> ReadLink(JsonReader& r, const char* key) {
  const nlohmann::json* d = r.Raw(key, Need::kOptional);
  if (!d || *d == "sim") return std::nullopt;
  if (!d->is_object() || (d->contains("plugin") == d->contains("udp")))
    r.Fail(key,
           "expected \"sim\", {\"plugin\": FILE, ...} or {\"udp\": \"HOST:PORT\", ...}, got " + Excerpt(*d));
  JsonReader dr(*d, r.file(), r.PathOf(key));
  DeviceLink link;
  if (d->contains("plugin")) {
    dr.Read("plugin", link.plugin, Need::kRequired);
  } else {
    link.transport = DeviceLink::Transport::kUdp;
    std::string address;
    dr.Read("udp", address, Need::kRequired);
    if (!ParseHostPort(address, link.host, link.port))
      dr.Fail("udp", "expected \"HOST:PORT\" (a port of 1 to 65535), got \"" + address + "\"");
    dr.Read("timeout_ms", link.timeout_ms, Need::kOptional, Range{0.0, 10000.0, true});
  }
  if (const nlohmann::json* own = dr.Raw("config", Need::kOptional)) {
    if (!own->is_object()) dr.Fail("config", "expected an object, got " + Excerpt(*own));
    link.config = *own;
  }
  dr.Finish();
  try {
    CheckLink(link);  // a missing or foreign library is this config's mistake, found now
  } catch (const InputError& e) {
    throw InputError(e, " (named by " + r.file() + ": " + dr.PathOf("plugin") + ")");
  }
  return link;
}

nlohmann::json LinkToJson(const DeviceLink& link) {
  if (link.transport == DeviceLink::Transport::kPlugin)
    return {{"plugin", link.plugin}, {"config", link.config}};
  return {{"udp", link.Address()}, {"timeout_ms", link.timeout_ms}, {"config", link.config}};
}

}  // namespace tempo::device
