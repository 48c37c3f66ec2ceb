#include "flight/link_auth.hpp"

#include <sodium.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace hfc::flight {

static_assert(kLinkKeyBytes == crypto_auth_KEYBYTES && kLinkTagBytes == crypto_auth_BYTES, "libsodium's crypto_auth sizes");

const char* to_string(LinkRejection r) noexcept {
  switch (r) {
    case LinkRejection::Malformed: return "malformed";
    case LinkRejection::UnknownSender: return "unknown sender";
    case LinkRejection::BadTag: return "bad authentication tag";
    case LinkRejection::NonFinite: return "non-finite number";
    case LinkRejection::Replayed: return "replayed";
    case LinkRejection::Stale: return "stale";
    case LinkRejection::Future: return "stamped in the future";
    case LinkRejection::RateLimited: return "rate limited";
  }
  return "?";
}

LinkAuthenticator::LinkAuthenticator(const LinkKeys& keys, std::uint32_t self, const LinkPolicy& p) : self_(self), policy_(p) {
  if (sodium_init() < 0) throw std::invalid_argument("libsodium failed to initialise");
  const LinkKey* own = keys.key(self);
  if (!own) throw std::invalid_argument("the link keys have no key for this process (sender " + std::to_string(self) + "): it could not sign");
  own_ = *own;
  if (!(p.max_age_s > 0) || !(p.max_ahead_s >= 0) || !(p.rate_hz > 0) || !(p.burst >= 1))
    throw std::invalid_argument("link policy: max_age_s, rate_hz must be positive, max_ahead_s not negative, burst at least 1");
  for (const auto& e : keys.entries) peers_.push_back({e.sender, e.key, false, 0, 0, p.burst, 0});
}

void LinkAuthenticator::tag(const unsigned char* bytes, std::size_t n, unsigned char* out) const noexcept {
  crypto_auth(out, bytes, n, own_.data());
}

LinkAuthenticator::Peer* LinkAuthenticator::peer(std::uint32_t sender) noexcept {
  const auto it = std::lower_bound(peers_.begin(), peers_.end(), sender, [](const Peer& p, std::uint32_t s) { return p.sender < s; });
  return it != peers_.end() && it->sender == sender ? &*it : nullptr;
}

std::optional<LinkRejection> LinkAuthenticator::judge(const unsigned char* bytes, std::size_t n, const unsigned char* tag, std::uint32_t sender,
                                                      std::uint64_t counter, double time_s, bool finite, double now) noexcept {
  Peer* p = peer(sender);
  if (!p) return LinkRejection::UnknownSender;
  if (crypto_auth_verify(tag, bytes, n, p->key.data()) != 0) return LinkRejection::BadTag;
  if (!finite || !std::isfinite(time_s)) return LinkRejection::NonFinite;
  // Replay: strictly new, or within the window and not yet seen.
  std::uint64_t bit = 0;
  if (p->seen && counter <= p->highest) {
    const std::uint64_t d = p->highest - counter;
    if (d >= 64 || (p->window >> d & 1u)) return LinkRejection::Replayed;
    bit = std::uint64_t{1} << d;
  }
  if (time_s < now - policy_.max_age_s) return LinkRejection::Stale;
  if (time_s > now + policy_.max_ahead_s) return LinkRejection::Future;
  // Rate: a token bucket refilled at rate_hz up to burst (receiver time).
  if (now > p->refilled_at) {
    p->tokens = std::fmin(policy_.burst, p->tokens + (now - p->refilled_at) * policy_.rate_hz);
    p->refilled_at = now;
  }
  if (p->tokens < 1) return LinkRejection::RateLimited;
  p->tokens -= 1;
  if (!p->seen || counter > p->highest) {
    const std::uint64_t shift = p->seen ? counter - p->highest : 64;
    p->window = shift >= 64 ? 1 : (p->window << shift) | 1;
    p->highest = counter;
    p->seen = true;
  } else {
    p->window |= bit;
  }
  return std::nullopt;
}

}  // namespace hfc::flight
