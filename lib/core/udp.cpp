#include "core/udp.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>

#include "core/error.h"

namespace tempo {

namespace {

struct AddressList {
  addrinfo* list = nullptr;
  ~AddressList() {
    if (list) freeaddrinfo(list);
  }
};

std::string Where(const std::string& host, int port) { return host + ":" + std::to_string(port); }

// The first address of host:port that a UDP socket opens on, bound (serve) or connected.
int OpenSocket(const std::string& host, int port, bool serve) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_DGRAM;
  hints.ai_flags = serve ? AI_PASSIVE : 0;
  AddressList addresses;
  const std::string service = std::to_string(port);
  if (const int rc = getaddrinfo(host.c_str(), service.c_str(), &hints, &addresses.list); rc != 0)
    throw Error(ExitCode::kIo, Where(host, port) + ": " + gai_strerror(rc));
  std::string why = "no address";
  for (addrinfo* a = addresses.list; a; a = a->ai_next) {
    const int fd = socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) {
      why = std::strerror(errno);
      continue;
    }
    if ((serve ? bind(fd, a->ai_addr, a->ai_addrlen) : connect(fd, a->ai_addr, a->ai_addrlen)) == 0)
      return fd;
    why = std::strerror(errno);
    close(fd);
  }
  throw Error(ExitCode::kIo, Where(host, port) + ": cannot " + (serve ? "bind" : "connect") + ": " + why);
}

}  // namespace

std::string UdpPeer::Name() const {
  char host[INET6_ADDRSTRLEN] = "?";
  int port = 0;
  if (address.ss_family == AF_INET) {
    const auto* a = reinterpret_cast<const sockaddr_in*>(&address);
    inet_ntop(AF_INET, &a->sin_addr, host, sizeof host);
    port = ntohs(a->sin_port);
  } else if (address.ss_family == AF_INET6) {
    const auto* a = reinterpret_cast<const sockaddr_in6*>(&address);
    inet_ntop(AF_INET6, &a->sin6_addr, host, sizeof host);
    port = ntohs(a->sin6_port);
  }
  return std::string(host) + ":" + std::to_string(port);
}

bool ParseHostPort(const std::string& text, std::string& host, int& port, bool allow_any_port) {
  const size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size()) return false;
  host = text.substr(0, colon);
  if (host.size() > 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  const std::string digits = text.substr(colon + 1);
  if (digits.size() > 5 || digits.find_first_not_of("0123456789") != std::string::npos) return false;
  port = std::stoi(digits);
  return port <= 65535 && (port > 0 || allow_any_port);
}

UdpSocket UdpSocket::Bind(const std::string& host, int port) {
  return UdpSocket(OpenSocket(host, port, true));
}
UdpSocket UdpSocket::Connect(const std::string& host, int port) {
  return UdpSocket(OpenSocket(host, port, false));
}

UdpSocket& UdpSocket::operator=(UdpSocket&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) close(fd_);
    fd_ = other.fd_;
    other.fd_ = -1;
  }
  return *this;
}

UdpSocket::~UdpSocket() {
  if (fd_ >= 0) close(fd_);
}

int UdpSocket::port() const {
  sockaddr_storage a{};
  socklen_t size = sizeof a;
  if (getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &size) != 0) return 0;
  return a.ss_family == AF_INET6 ? ntohs(reinterpret_cast<const sockaddr_in6*>(&a)->sin6_port)
                                 : ntohs(reinterpret_cast<const sockaddr_in*>(&a)->sin_port);
}

bool UdpSocket::Send(const std::vector<uint8_t>& bytes) {
  return send(fd_, bytes.data(), bytes.size(), 0) == static_cast<ssize_t>(bytes.size());
}

bool UdpSocket::SendTo(const std::vector<uint8_t>& bytes, const UdpPeer& to) {
  return sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&to.address),
                to.size) == static_cast<ssize_t>(bytes.size());
}

UdpSocket::Receive UdpSocket::Wait(std::vector<uint8_t>& buffer, size_t& length, double timeout_s,
                                   UdpPeer* from) {
  using Clock = std::chrono::steady_clock;
  const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(std::max(timeout_s, 0.0)));
  for (;;) {
    const double left_s = std::chrono::duration<double>(end - Clock::now()).count();
    pollfd p{fd_, POLLIN, 0};
    const timespec wait{static_cast<time_t>(std::max(left_s, 0.0)),
                        static_cast<long>(std::fmod(std::max(left_s, 0.0), 1.0) * 1e9)};
    const int ready = ppoll(&p, 1, &wait, nullptr);
    if (ready < 0 && errno == EINTR) {
      if (Clock::now() >= end) return Receive::kTimeout;
      continue;
    }
    if (ready <= 0) return Receive::kTimeout;
    if (buffer.size() < 65536) buffer.resize(65536);
    UdpPeer peer;
    peer.size = sizeof peer.address;
    const ssize_t n = recvfrom(fd_, buffer.data(), buffer.size(), 0,
                               reinterpret_cast<sockaddr*>(&peer.address), &peer.size);
    if (n < 0) {
      if (errno == ECONNREFUSED) return Receive::kRefused;
      if (errno == EINTR || errno == EAGAIN) continue;
      return Receive::kTimeout;
    }
    length = static_cast<size_t>(n);
    if (from) *from = peer;
    return Receive::kData;
  }
}

}  // namespace tempo
