#include "flight/udp_link.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>

#include "flight/telemetry_log.hpp"

namespace hfc::flight {
namespace {

constexpr std::uint32_t kMagic = 0x48464331;  // "HFC1"
constexpr std::size_t kWire = 4 + 1 + 1 + 3 + 4 + 8 + 8 + 6 * 8 + 4;

void encode(const LinkMessage& m, unsigned char* w) noexcept {
  std::size_t p = 0;
  auto put = [&](const void* v, std::size_t n) { std::memcpy(w + p, v, n), p += n; };
  put(&kMagic, 4);
  put(&m.kind, 1), put(&m.command, 1), put(&m.mode, 1), put(&m.phase, 1), put(&m.fault, 1);
  put(&m.sender, 4), put(&m.sequence, 8), put(&m.time_s, 8), put(m.position, 24), put(m.velocity, 24);
  const std::uint32_t crc = crc32(w, p);
  put(&crc, 4);
}

bool decode(const unsigned char* w, std::size_t n, LinkMessage& m) noexcept {
  if (n != kWire) return false;
  std::uint32_t magic = 0, crc = 0;
  std::memcpy(&magic, w, 4);
  std::memcpy(&crc, w + kWire - 4, 4);
  if (magic != kMagic || crc32(w, kWire - 4) != crc) return false;
  std::size_t p = 4;
  auto get = [&](void* v, std::size_t k) { std::memcpy(v, w + p, k), p += k; };
  get(&m.kind, 1), get(&m.command, 1), get(&m.mode, 1), get(&m.phase, 1), get(&m.fault, 1);
  get(&m.sender, 4), get(&m.sequence, 8), get(&m.time_s, 8), get(m.position, 24), get(m.velocity, 24);
  // A NaN or an infinity in a received number is refused here, before any
  // layer reads it (one such LeaderState made the follower's commands NaN).
  if (!std::isfinite(m.time_s)) return false;
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(m.position[i]) || !std::isfinite(m.velocity[i])) return false;
  return m.kind == LinkMessage::Kind::LeaderState || m.kind == LinkMessage::Kind::GroundCommand || m.kind == LinkMessage::Kind::Telemetry;
}

sockaddr_in loopback(int port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  return a;
}

}  // namespace

std::optional<UdpLink> UdpLink::open(int port, std::string& error) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return error = std::string("socket: ") + std::strerror(errno), std::nullopt;
  const sockaddr_in a = loopback(port);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    error = "bind 127.0.0.1:" + std::to_string(port) + ": " + std::strerror(errno);
    ::close(fd);
    return std::nullopt;
  }
  return UdpLink(fd);
}

UdpLink::~UdpLink() {
  if (fd_ >= 0) ::close(fd_);
}

bool UdpLink::send(int port, const LinkMessage& m) noexcept {
  unsigned char w[kWire];
  encode(m, w);
  const sockaddr_in a = loopback(port);
  return ::sendto(fd_, w, kWire, MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&a), sizeof a) == static_cast<ssize_t>(kWire);
}

std::optional<LinkMessage> UdpLink::receive() noexcept {
  unsigned char w[kWire + 1];
  for (int tries = 0; tries < 64; ++tries) {  // bounded: drop at most 64 bad datagrams per call
    const ssize_t n = ::recv(fd_, w, sizeof w, MSG_DONTWAIT);
    if (n < 0) return std::nullopt;
    LinkMessage m;
    if (decode(w, static_cast<std::size_t>(n), m)) return m;
    ++rejected_;
  }
  return std::nullopt;
}

}  // namespace hfc::flight
