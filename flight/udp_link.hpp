#pragma once
// The links between processes (vehicle to vehicle, vehicle to ground station):
// fixed-size binary datagrams over UDP, non-blocking on both ends so that a
// control tick never waits on the network. Each message carries a magic, a
// kind, its sender, a counter, a CRC-32 and an authentication tag with the
// sender's key (link_auth.hpp); a datagram that is malformed, unauthenticated,
// replayed, stale, from the future, non-finite or over its sender's rate is
// dropped and counted by cause.
#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "flight/link_auth.hpp"

namespace hfc::flight {

struct LinkMessage {
  enum class Kind : std::uint8_t { LeaderState = 1, GroundCommand = 2, Telemetry = 3 };
  enum class Command : std::uint8_t { None = 0, StartMission = 1, Fault = 2 };
  Kind kind = Kind::LeaderState;
  Command command = Command::None;
  std::uint8_t mode = 0, phase = 0, fault = 0;
  std::uint32_t sender = 0;  ///< 0 the ground station, i + 1 the scenario's vehicle i (set by send)
  std::uint64_t sequence = 0;  ///< the sender's counter: strictly increasing over all it sends, restarts included
  double time_s = 0;
  double position[3] = {0, 0, 0}, velocity[3] = {0, 0, 0};
};

class UdpLink {
 public:
  /// Binds 127.0.0.1:port (non-blocking); sends as auth.self(), judges what it
  /// receives with `auth`. std::nullopt with `error` on failure.
  static std::optional<UdpLink> open(int port, LinkAuthenticator auth, std::string& error);
  UdpLink(UdpLink&& o) noexcept : fd_(o.fd_), auth_(std::move(o.auth_)), rejected_(o.rejected_) { o.fd_ = -1; }
  UdpLink& operator=(UdpLink&&) = delete;
  ~UdpLink();

  /// Real-time safe: tags the message as this process's and sends it with one
  /// sendto(2), MSG_DONTWAIT; false if the kernel refused it.
  bool send(int port, LinkMessage m) noexcept;
  /// Real-time safe: non-blocking recv(2)s (at most 64 refused datagrams per
  /// call); the first accepted message at receiver time `now`, or std::nullopt.
  std::optional<LinkMessage> receive(double now) noexcept;
  std::uint64_t rejected() const noexcept;  ///< all causes
  std::uint64_t rejected(LinkRejection cause) const noexcept { return rejected_[static_cast<std::size_t>(cause)]; }
  /// {"malformed": n, "unknown sender": n, ...}: every cause, for the summaries.
  std::string rejections_json() const;

  /// The datagram's size on the wire (tests forge datagrams of it).
  static constexpr std::size_t kWireBytes = 4 + 1 + 1 + 3 + 4 + 8 + 8 + 6 * 8 + 4 + kLinkTagBytes;

 private:
  UdpLink(int fd, LinkAuthenticator auth) : fd_(fd), auth_(std::move(auth)) {}
  int fd_;
  LinkAuthenticator auth_;
  std::array<std::uint64_t, kLinkRejectionCount> rejected_{};
};

}  // namespace hfc::flight
