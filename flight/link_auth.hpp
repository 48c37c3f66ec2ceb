#pragma once
// Judging an authenticated datagram (docs/flight.md "Link authentication"):
// its tag (libsodium crypto_auth, HMAC-SHA-512-256 with the named sender's
// key: a sender is bound to its id), its counter (strictly new within a
// 64-message window per sender: a replay, even of a genuine datagram, is
// refused), its time stamp (within [now - max_age_s, now + max_ahead_s]: a
// message stamped 1e300 s keeps nothing "fresh"), its finiteness, and its
// sender's rate (a token bucket). Each refusal has its cause and is counted.
//
// Real-time safe after construction: no allocation, no exceptions, bounded
// work per datagram (one HMAC, a binary search over the senders).
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "flight/link_keys.hpp"

namespace hfc::flight {

enum class LinkRejection : std::uint8_t { Malformed, UnknownSender, BadTag, NonFinite, Replayed, Stale, Future, RateLimited };
inline constexpr int kLinkRejectionCount = 8;
const char* to_string(LinkRejection r) noexcept;

inline constexpr std::size_t kLinkTagBytes = 32;

struct LinkPolicy {
  double max_age_s = 1.0;     ///< older than now - max_age_s: stale (the formation's link hold)
  double max_ahead_s = 0.25;  ///< later than now + max_ahead_s: from the future (processes tick within a tick of each other)
  double rate_hz = 100;       ///< per sender, sustained (a vehicle sends 60/s: states at 50 Hz, telemetry at 10 Hz)
  double burst = 25;          ///< per sender
};

class LinkAuthenticator {
 public:
  /// `self`: the sender id this process signs as. Throws std::invalid_argument
  /// if `keys` has no key for it or the policy is not positive.
  LinkAuthenticator(const LinkKeys& keys, std::uint32_t self, const LinkPolicy& p = {});
  std::uint32_t self() const noexcept { return self_; }
  /// The tag of `n` bytes, with this process's own key.
  void tag(const unsigned char* bytes, std::size_t n, unsigned char* out) const noexcept;
  /// Judges a datagram whose `n` bytes were tagged as `tag` and which claims to
  /// come from `sender` with `counter` and time stamp `time_s`, received at `now`
  /// (the receiver's mission time). nullopt: accepted (the replay window and the
  /// rate bucket take it). `finite` says whether all its numbers are finite.
  std::optional<LinkRejection> judge(const unsigned char* bytes, std::size_t n, const unsigned char* tag, std::uint32_t sender,
                                     std::uint64_t counter, double time_s, bool finite, double now) noexcept;

 private:
  struct Peer {
    std::uint32_t sender = 0;
    LinkKey key{};
    bool seen = false;
    std::uint64_t highest = 0, window = 0;  // bit d: counter highest - d was accepted
    double tokens = 0, refilled_at = 0;
  };
  Peer* peer(std::uint32_t sender) noexcept;

  std::uint32_t self_;
  LinkKey own_{};
  LinkPolicy policy_;
  std::vector<Peer> peers_;  // sorted by sender, sized at construction
};

}  // namespace hfc::flight
