#pragma once
// The links between processes (vehicle to vehicle, vehicle to ground station):
// fixed-size binary datagrams over UDP, non-blocking on both ends so that a
// control tick never waits on the network. Each message carries a magic, a
// kind, a sequence number and a CRC-32; anything else is dropped and counted.
#include <cstdint>
#include <optional>
#include <string>

namespace hfc::flight {

struct LinkMessage {
  enum class Kind : std::uint8_t { LeaderState = 1, GroundCommand = 2, Telemetry = 3 };
  enum class Command : std::uint8_t { None = 0, StartMission = 1, Fault = 2 };
  Kind kind = Kind::LeaderState;
  Command command = Command::None;
  std::uint8_t mode = 0, phase = 0, fault = 0;
  std::uint32_t sender = 0;  ///< a small vehicle number (0 = ground station)
  std::uint64_t sequence = 0;
  double time_s = 0;
  double position[3] = {0, 0, 0}, velocity[3] = {0, 0, 0};
};

class UdpLink {
 public:
  /// Binds 127.0.0.1:port (non-blocking). std::nullopt with `error` on failure.
  static std::optional<UdpLink> open(int port, std::string& error);
  UdpLink(UdpLink&& o) noexcept : fd_(o.fd_), rejected_(o.rejected_) { o.fd_ = -1; }
  UdpLink& operator=(UdpLink&&) = delete;
  ~UdpLink();

  /// Real-time safe: one sendto(2) with MSG_DONTWAIT; false if the kernel refused it.
  bool send(int port, const LinkMessage& m) noexcept;
  /// Real-time safe: one non-blocking recv(2); std::nullopt when nothing (valid) is waiting.
  std::optional<LinkMessage> receive() noexcept;
  std::uint64_t rejected() const noexcept { return rejected_; }

 private:
  explicit UdpLink(int fd) : fd_(fd) {}
  int fd_;
  std::uint64_t rejected_ = 0;
};

}  // namespace hfc::flight
