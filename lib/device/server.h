// The simulated Touch served over tempo's UDP device protocol (control/device_packet.h), as tempo-device-sim
// serves it: one simulated device (simulated.h) per client, opened from what the client sends.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "control/device_packet.h"
#include "core/udp.h"
#include "device/simulated.h"

namespace tempo::device {

struct DeviceServerOptions {
  std::string host = "127.0.0.1";
  int port = 0;  // 0: a free port (DeviceServer::port())
  // Test hooks: every drop_every-th first answer to a tick is not sent (0: none); after silent_after_ticks
  // ticks (counted over every session) the server answers nothing more (< 0: never).
  int64_t drop_every = 0;
  int64_t silent_after_ticks = -1;
};

struct DeviceServerStats {
  int64_t sessions = 0, ticks = 0, repeats = 0, dropped = 0, refused = 0, malformed = 0;
};

// Serves sessions, one per client address: kOpen opens a simulated device (kOpened with its angles at rest,
// or kRefused with why), kTick n applies the torques and answers kState, a repeated kTick n is answered
// again from memory, kClose forgets the session.
class DeviceServer {
 public:
  explicit DeviceServer(const DeviceServerOptions& options);  // binds; throws Error(kIo) naming the address
  int port() const { return socket_.port(); }
  // Serves until `stop()` says so (asked every 20 ms at least) or, with silent_after_ticks, until it falls
  // silent. Returns whether it fell silent.
  bool Serve(const std::function<bool()>& stop);
  const DeviceServerStats& stats() const { return stats_; }
  size_t open_sessions() const { return sessions_.size(); }  // opened and not closed

 private:
  struct Session {
    std::unique_ptr<OpenedDevice> opened;
    uint32_t last_seq = 0;
    std::vector<uint8_t> last_answer;
  };
  void Handle(const uint8_t* bytes, size_t length, const UdpPeer& from);
  void HandleOpen(const control::udp::Packet& in, const UdpPeer& from);
  void HandleTick(const control::udp::Packet& in, const UdpPeer& from);
  void Answer(const std::vector<uint8_t>& bytes, const UdpPeer& to) { socket_.SendTo(bytes, to); }
  void Refuse(const UdpPeer& to, uint32_t seq, const std::string& why);

  DeviceServerOptions options_;
  UdpSocket socket_;
  std::map<std::string, Session> sessions_;
  DeviceServerStats stats_;
  bool silent_ = false;
};

}  // namespace tempo::device
