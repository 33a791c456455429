#include "device/server.h"

#include <array>
#include <nlohmann/json.hpp>

#include "control/device_packet.h"
#include "core/error.h"
#include "core/json_reader.h"
#include "sim/sim_config.h"

namespace tempo::device {

namespace udp = control::udp;

DeviceServer::DeviceServer(const DeviceServerOptions& options)
    : options_(options), socket_(UdpSocket::Bind(options.host, options.port)) {}

bool DeviceServer::Serve(const std::function<bool()>& stop) {
  std::vector<uint8_t> buffer;
  size_t length = 0;
  UdpPeer from;
  while (!stop() && !silent_)
    if (socket_.Wait(buffer, length, 0.02, &from) == UdpSocket::Receive::kData)
      Handle(buffer.data(), length, from);
  return silent_;
}

void DeviceServer::Refuse(const UdpPeer& to, uint32_t seq, const std::string& why) {
  ++stats_.refused;
  udp::Packet p;
  p.kind = udp::Kind::kRefused;
  p.seq = seq;
  p.text = why;
  Answer(udp::Encode(p), to);
}

void DeviceServer::Handle(const uint8_t* bytes, size_t length, const UdpPeer& from) {
  std::string why;
  const std::optional<udp::Packet> in = udp::Decode(bytes, length, &why);
  if (!in) {  // not ours, or damaged on the way: the client repeats what it misses
    ++stats_.malformed;
    return;
  }
  switch (in->kind) {
    case udp::Kind::kOpen:
      return HandleOpen(*in, from);
    case udp::Kind::kTick:
      return HandleTick(*in, from);
    case udp::Kind::kClose: {
      sessions_.erase(from.Name());
      udp::Packet out;
      out.kind = udp::Kind::kClosed;
      out.seq = in->seq;
      return Answer(udp::Encode(out), from);
    }
    default:
      return Refuse(from, in->seq, "a device takes open, tick and close, not " + udp::KindName(in->kind));
  }
}

void DeviceServer::HandleOpen(const udp::Packet& in, const UdpPeer& from) {
  const std::string peer = from.Name();
  sessions_.erase(peer);
  try {
    Session s{std::make_unique<OpenedDevice>(in.text, "open config"), in.seq, {}};
    udp::Packet out;
    out.kind = udp::Kind::kOpened;
    out.seq = in.seq;
    const Eigen::Vector3d q = s.opened->device().ReadAngles();
    out.q_rad = {q[0], q[1], q[2]};
    s.last_answer = udp::Encode(out);
    Answer(s.last_answer, from);
    sessions_.emplace(peer, std::move(s));
    ++stats_.sessions;
  } catch (const std::exception& e) {
    Refuse(from, in.seq, e.what());
  }
}

void DeviceServer::HandleTick(const udp::Packet& in, const UdpPeer& from) {
  const auto it = sessions_.find(from.Name());
  if (it == sessions_.end())
    return Refuse(from, in.seq, "no open device for " + from.Name() + "; open first");
  Session& s = it->second;
  if (in.seq == s.last_seq) {  // our answer went missing: the same again, the torques not applied twice
    ++stats_.repeats;
    return Answer(s.last_answer, from);
  }
  if (in.seq != s.last_seq + 1)
    return Refuse(
        from, in.seq,
        "tick " + std::to_string(in.seq) + " out of order: expected " + std::to_string(s.last_seq + 1));
  if (options_.silent_after_ticks >= 0 && stats_.ticks >= options_.silent_after_ticks) {
    silent_ = true;
    return;
  }
  sim::SimulatedDevice& d = s.opened->device();
  d.WriteTorques(Eigen::Vector3d(in.tau_Nm[0], in.tau_Nm[1], in.tau_Nm[2]));
  s.opened->Advance(in.t_s);
  udp::Packet out;
  out.kind = udp::Kind::kState;
  out.seq = in.seq;
  out.t_s = in.t_s;
  out.flags = udp::kHasPen;
  const Eigen::Vector3d q = d.ReadAngles(), tip = d.tip_m(), f = d.contact_force_N();
  out.q_rad = {q[0], q[1], q[2]};
  out.tip_m = {tip[0], tip[1], tip[2]};
  out.force_N = {f[0], f[1], f[2]};
  s.last_seq = in.seq;
  s.last_answer = udp::Encode(out);
  ++stats_.ticks;
  if (options_.drop_every > 0 && stats_.ticks % options_.drop_every == 0) {
    ++stats_.dropped;
    return;
  }
  Answer(s.last_answer, from);
}

}  // namespace tempo::device
