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

constexpr std::uint32_t kMagic = 0x48464332;  // "HFC2": the authenticated format
constexpr std::size_t kBody = 4 + 1 + 1 + 3 + 4 + 8 + 8 + 6 * 8 + 4;  // tagged; then the tag
constexpr std::size_t kWire = UdpLink::kWireBytes;
static_assert(kWire == kBody + kLinkTagBytes);

void encode(const LinkMessage& m, const LinkAuthenticator& auth, unsigned char* w) noexcept {
  std::size_t p = 0;
  auto put = [&](const void* v, std::size_t n) { std::memcpy(w + p, v, n), p += n; };
  put(&kMagic, 4);
  put(&m.kind, 1), put(&m.command, 1), put(&m.mode, 1), put(&m.phase, 1), put(&m.fault, 1);
  put(&m.sender, 4), put(&m.sequence, 8), put(&m.time_s, 8), put(m.position, 24), put(m.velocity, 24);
  const std::uint32_t crc = crc32(w, p);
  put(&crc, 4);
  auth.tag(w, kBody, w + kBody);
}

// The structure only (size, magic, CRC, kind); authentication and content are judged after.
bool decode(const unsigned char* w, std::size_t n, LinkMessage& m) noexcept {
  if (n != kWire) return false;
  std::uint32_t magic = 0, crc = 0;
  std::memcpy(&magic, w, 4);
  std::memcpy(&crc, w + kBody - 4, 4);
  if (magic != kMagic || crc32(w, kBody - 4) != crc) return false;
  std::size_t p = 4;
  auto get = [&](void* v, std::size_t k) { std::memcpy(v, w + p, k), p += k; };
  std::uint8_t kind = 0, command = 0;
  get(&kind, 1), get(&command, 1), get(&m.mode, 1), get(&m.phase, 1), get(&m.fault, 1);
  get(&m.sender, 4), get(&m.sequence, 8), get(&m.time_s, 8), get(m.position, 24), get(m.velocity, 24);
  if (kind < 1 || kind > 3 || command > 2) return false;  // read as bytes: an enum out of range is never formed
  m.kind = static_cast<LinkMessage::Kind>(kind);
  m.command = static_cast<LinkMessage::Command>(command);
  return true;
}

// A NaN or an infinity in a received number is refused before any layer reads
// it (one such LeaderState made the follower's commands NaN).
bool finite(const LinkMessage& m) noexcept {
  bool ok = std::isfinite(m.time_s);
  for (int i = 0; i < 3; ++i) ok = ok && std::isfinite(m.position[i]) && std::isfinite(m.velocity[i]);
  return ok;
}

sockaddr_in loopback(int port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  return a;
}

}  // namespace

std::optional<UdpLink> UdpLink::open(int port, LinkAuthenticator auth, std::string& error) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return error = std::string("socket: ") + std::strerror(errno), std::nullopt;
  const sockaddr_in a = loopback(port);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    error = "bind 127.0.0.1:" + std::to_string(port) + ": " + std::strerror(errno);
    ::close(fd);
    return std::nullopt;
  }
  return UdpLink(fd, std::move(auth));
}

UdpLink::~UdpLink() {
  if (fd_ >= 0) ::close(fd_);
}

bool UdpLink::send(int port, LinkMessage m) noexcept {
  m.sender = auth_.self();
  unsigned char w[kWire];
  encode(m, auth_, w);
  const sockaddr_in a = loopback(port);
  return ::sendto(fd_, w, kWire, MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&a), sizeof a) == static_cast<ssize_t>(kWire);
}

std::optional<LinkMessage> UdpLink::receive(double now) noexcept {
  unsigned char w[kWire + 1];
  for (int tries = 0; tries < 64; ++tries) {  // bounded: drop at most 64 bad datagrams per call
    const ssize_t n = ::recv(fd_, w, sizeof w, MSG_DONTWAIT);
    if (n < 0) return std::nullopt;
    LinkMessage m;
    if (!decode(w, static_cast<std::size_t>(n), m)) {
      ++rejected_[static_cast<std::size_t>(LinkRejection::Malformed)];
      continue;
    }
    const auto why = auth_.judge(w, kBody, w + kBody, m.sender, m.sequence, m.time_s, finite(m), now);
    if (!why) return m;
    ++rejected_[static_cast<std::size_t>(*why)];
  }
  return std::nullopt;
}

std::uint64_t UdpLink::rejected() const noexcept {
  std::uint64_t n = 0;
  for (std::uint64_t r : rejected_) n += r;
  return n;
}

std::string UdpLink::rejections_json() const {
  std::string o = "{";
  for (int i = 0; i < kLinkRejectionCount; ++i)
    o += std::string(i ? ", " : "") + "\"" + to_string(static_cast<LinkRejection>(i)) + "\": " + std::to_string(rejected_[static_cast<std::size_t>(i)]);
  return o + "}";
}

}  // namespace hfc::flight
