// libFuzzer target (make fuzz): the bytes as a datagram of tempo's UDP device protocol
// (control/device_packet.h), as tempo-run and tempo-device-sim receive them. Decode must return a packet or
// refuse it with a reason; a packet it returns must encode back to the same bytes; an open's config must open
// a simulated device or throw tempo's InputError (sim/device_server.h). Anything else is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "control/device_packet.h"
#include "core/error.h"
#include "device/server.h"

namespace {

void Check(const std::uint8_t* data, std::size_t size) {
  namespace udp = tempo::control::udp;
  std::string why;
  const std::optional<udp::Packet> p = udp::Decode(data, size, &why);
  if (!p) {
    if (why.empty()) std::abort();  // a refusal without a reason
    return;
  }
  const std::vector<uint8_t> again = udp::Encode(*p);
  if (again.size() != size || !std::equal(again.begin(), again.end(), data)) std::abort();
  if (p->kind == udp::Kind::kOpen) {
    try {
      tempo::device::OpenedDevice(p->text, "open config");
    } catch (const tempo::InputError&) {
    }
  }
}

}  // namespace

// The bytes as they came, and resealed (their last 4 bytes replaced by the CRC-32 of the rest), so that the
// mutations reach the bodies and the open config past the checksum.
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Check(data, size);
  if (size >= 4) {
    std::vector<uint8_t> sealed(data, data + size - 4);
    const uint32_t crc = tempo::control::udp::Crc32(sealed.data(), sealed.size());
    for (int i = 0; i < 4; ++i) sealed.push_back(static_cast<uint8_t>(crc >> (8 * i)));
    Check(sealed.data(), sealed.size());
  }
  return 0;
}
