// A UDP socket for the device protocol (control/device_packet.h): datagrams to and from one peer or many,
// with a receive that waits at most a given time. IPv4 and IPv6 via getaddrinfo.
#pragma once

#include <sys/socket.h>

#include <cstdint>
#include <string>
#include <vector>

namespace tempo {

// Where a datagram came from (or goes to).
struct UdpPeer {
  sockaddr_storage address{};
  socklen_t size = 0;
  std::string Name() const;  // "127.0.0.1:5500"
};

// "HOST:PORT" (or "[V6]:PORT") split; false when it is not one (no colon, a port outside 1..65535, or 0
// when `allow_any_port`).
bool ParseHostPort(const std::string& text, std::string& host, int& port, bool allow_any_port = false);

class UdpSocket {
 public:
  enum class Receive { kData, kTimeout, kRefused };

  // Bound to host:port for serving (port 0: a free one, see port()). Throws Error(kIo) naming the address.
  static UdpSocket Bind(const std::string& host, int port);
  // Connected to host:port for one peer (an unused local port). Throws Error(kIo) naming the address.
  static UdpSocket Connect(const std::string& host, int port);

  UdpSocket(UdpSocket&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }
  UdpSocket& operator=(UdpSocket&& other) noexcept;
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;
  ~UdpSocket();

  int port() const;  // the local port
  // To the connected peer; false when the datagram could not be sent (the peer refused an earlier one).
  bool Send(const std::vector<uint8_t>& bytes);
  bool SendTo(const std::vector<uint8_t>& bytes, const UdpPeer& to);
  // Waits up to timeout_s for one datagram: its bytes are the first `length` of `buffer` (grown once to the
  // largest datagram and kept, so that a tick's receive writes no more than the datagram). kRefused: a
  // connected socket's peer has no socket there (ICMP port unreachable: the process is gone).
  Receive Wait(std::vector<uint8_t>& buffer, size_t& length, double timeout_s, UdpPeer* from = nullptr);

 private:
  explicit UdpSocket(int fd) : fd_(fd) {}
  int fd_ = -1;
};

}  // namespace tempo
