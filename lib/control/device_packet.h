// tempo's device protocol over UDP, version 1: a device process (a real-time kernel beside the robot, a PC
// with the vendor's SDK, tempo-device-sim) serves one device; tempo exchanges one datagram with it per
// control period. The packets are fixed little-endian layouts (docs/devices.md, "UDP"), here encoded and
// decoded without sockets, so that the layout can be tested and fuzzed alone.
//
//   header (24 bytes)  magic "TMPD" (4), version u16, kind u16, seq u32, flags u32, t_s f64
//   body               by kind (below)
//   trailer (4 bytes)  CRC-32 (IEEE 802.3, as zlib's crc32) of every byte before it, u32
//
// An exchange: tempo sends kTick {seq n, t_s, the motor torques}; the device applies them for one period
// from t_s and answers kState {seq n, the angles it reads after the period, the pen}. A kTick whose seq is
// the last one answered is a repeat (tempo's reply went missing): the device sends its answer again and does
// not apply the torques twice.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace tempo::control::udp {

inline constexpr uint16_t kVersion = 1;
inline constexpr size_t kHeaderBytes = 24;
inline constexpr size_t kTrailerBytes = 4;
inline constexpr size_t kMaxPacketBytes = 65507;  // the largest UDP payload over IPv4

enum class Kind : uint16_t {
  kOpen = 1,     // tempo -> device; body: the open config (JSON text, as a device library's open() gets it)
  kOpened = 2,   // device -> tempo; body: the angles read at rest (3 f64, rad)
  kTick = 3,     // tempo -> device; body: the motor torques for the period (3 f64, N m)
  kState = 4,    // device -> tempo; body: angles (3 f64, rad), pen tip (3 f64, m), pen force (3 f64, N)
  kClose = 5,    // tempo -> device; no body: the device holds and forgets the session
  kClosed = 6,   // device -> tempo; no body
  kRefused = 7,  // device -> tempo; body: why (text): a failed open, a tick out of order, no session
};

inline constexpr uint32_t kHasPen = 1u;  // flags of kState: the device measures the pen (tip and force)

struct Packet {
  Kind kind = Kind::kTick;
  uint32_t seq = 0;
  uint32_t flags = 0;
  double t_s = 0.0;
  std::array<double, 3> tau_Nm{};   // kTick
  std::array<double, 3> q_rad{};    // kOpened, kState
  std::array<double, 3> tip_m{};    // kState
  std::array<double, 3> force_N{};  // kState
  std::string text;                 // kOpen, kRefused
};

uint32_t Crc32(const uint8_t* data, size_t size);

// Throws std::length_error when the packet would exceed kMaxPacketBytes (an open config that large).
std::vector<uint8_t> Encode(const Packet& p);

// The packet, or nullopt with `why` set when the bytes are not one of this protocol: too short, another
// magic or version, an unknown kind, a body of the wrong size, a checksum that does not match.
std::optional<Packet> Decode(const uint8_t* data, size_t size, std::string* why);

std::string KindName(Kind k);

}  // namespace tempo::control::udp
