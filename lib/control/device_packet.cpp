#include "control/device_packet.h"

#include <cstring>
#include <stdexcept>

namespace tempo::control::udp {

namespace {

constexpr uint8_t kMagic[4] = {'T', 'M', 'P', 'D'};

void PutU16(std::vector<uint8_t>& b, uint16_t v) {
  for (int i = 0; i < 2; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
}
void PutU32(std::vector<uint8_t>& b, uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
}
void PutF64(std::vector<uint8_t>& b, double v) {
  uint64_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<uint8_t>(bits >> (8 * i)));
}
void Put3(std::vector<uint8_t>& b, const std::array<double, 3>& v) {
  for (double x : v) PutF64(b, x);
}

uint64_t GetLe(const uint8_t* p, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= static_cast<uint64_t>(p[i]) << (8 * i);
  return v;
}
double GetF64(const uint8_t* p) {
  const uint64_t bits = GetLe(p, 8);
  double v = 0.0;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}
void Get3(const uint8_t* p, std::array<double, 3>& v) {
  for (size_t i = 0; i < 3; ++i) v[i] = GetF64(p + 8 * i);
}

// The body's size by kind; -1: any (text).
long BodyBytes(Kind k) {
  switch (k) {
    case Kind::kOpened:
    case Kind::kTick:
      return 24;
    case Kind::kState:
      return 72;
    case Kind::kClose:
    case Kind::kClosed:
      return 0;
    case Kind::kOpen:
    case Kind::kRefused:
      return -1;
  }
  return -2;  // not a kind
}

}  // namespace

uint32_t Crc32(const uint8_t* data, size_t size) {
  uint32_t crc = 0xFFFFFFFFu;
  for (size_t i = 0; i < size; ++i) {
    crc ^= data[i];
    for (int bit = 0; bit < 8; ++bit) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

std::vector<uint8_t> Encode(const Packet& p) {
  std::vector<uint8_t> b(kMagic, kMagic + 4);
  PutU16(b, kVersion);
  PutU16(b, static_cast<uint16_t>(p.kind));
  PutU32(b, p.seq);
  PutU32(b, p.flags);
  PutF64(b, p.t_s);
  switch (p.kind) {
    case Kind::kOpened:
      Put3(b, p.q_rad);
      break;
    case Kind::kTick:
      Put3(b, p.tau_Nm);
      break;
    case Kind::kState:
      Put3(b, p.q_rad);
      Put3(b, p.tip_m);
      Put3(b, p.force_N);
      break;
    case Kind::kOpen:
    case Kind::kRefused:
      b.insert(b.end(), p.text.begin(), p.text.end());
      break;
    case Kind::kClose:
    case Kind::kClosed:
      break;
  }
  if (b.size() + kTrailerBytes > kMaxPacketBytes)
    throw std::length_error("a " + KindName(p.kind) + " packet of " + std::to_string(b.size()) +
                            " bytes exceeds UDP's " + std::to_string(kMaxPacketBytes));
  PutU32(b, Crc32(b.data(), b.size()));
  return b;
}

std::optional<Packet> Decode(const uint8_t* data, size_t size, std::string* why) {
  auto fail = [&](const std::string& reason) -> std::optional<Packet> {
    if (why) *why = reason;
    return std::nullopt;
  };
  if (size < kHeaderBytes + kTrailerBytes)
    return fail(std::to_string(size) + " bytes, fewer than a packet's " +
                std::to_string(kHeaderBytes + kTrailerBytes));
  if (std::memcmp(data, kMagic, 4) != 0) return fail("not a tempo device packet (no \"TMPD\")");
  const auto version = static_cast<uint16_t>(GetLe(data + 4, 2));
  if (version != kVersion)
    return fail("protocol version " + std::to_string(version) + "; this tempo speaks " +
                std::to_string(kVersion));
  const size_t body = size - kHeaderBytes - kTrailerBytes;
  if (static_cast<uint32_t>(GetLe(data + size - kTrailerBytes, 4)) != Crc32(data, size - kTrailerBytes))
    return fail("checksum mismatch");
  Packet p;
  p.kind = static_cast<Kind>(GetLe(data + 6, 2));
  const long expected = BodyBytes(p.kind);
  if (expected == -2) return fail("unknown kind " + std::to_string(static_cast<int>(p.kind)));
  if (expected >= 0 && body != static_cast<size_t>(expected))
    return fail("a " + KindName(p.kind) + " body of " + std::to_string(body) + " bytes, not " +
                std::to_string(expected));
  p.seq = static_cast<uint32_t>(GetLe(data + 8, 4));
  p.flags = static_cast<uint32_t>(GetLe(data + 12, 4));
  p.t_s = GetF64(data + 16);
  const uint8_t* b = data + kHeaderBytes;
  switch (p.kind) {
    case Kind::kOpened:
      Get3(b, p.q_rad);
      break;
    case Kind::kTick:
      Get3(b, p.tau_Nm);
      break;
    case Kind::kState:
      Get3(b, p.q_rad);
      Get3(b + 24, p.tip_m);
      Get3(b + 48, p.force_N);
      break;
    case Kind::kOpen:
    case Kind::kRefused:
      p.text.assign(reinterpret_cast<const char*>(b), body);
      break;
    case Kind::kClose:
    case Kind::kClosed:
      break;
  }
  return p;
}

std::string KindName(Kind k) {
  switch (k) {
    case Kind::kOpen:
      return "open";
    case Kind::kOpened:
      return "opened";
    case Kind::kTick:
      return "tick";
    case Kind::kState:
      return "state";
    case Kind::kClose:
      return "close";
    case Kind::kClosed:
      return "closed";
    case Kind::kRefused:
      return "refused";
  }
  return "kind " + std::to_string(static_cast<int>(k));
}

}  // namespace tempo::control::udp
