#pragma once
// The keys that authenticate the links (docs/flight.md "Link authentication"):
// one 32-byte secret key per sender (0 the ground station, i + 1 the
// scenario's vehicle i), for libsodium's crypto_auth (HMAC-SHA-512-256). A
// sender tags every datagram with its own key; a receiver verifies with the
// key of the sender the datagram names, so a sender is bound to its id.
// Symmetric, as MAVLink 2's signing: whoever holds a sender's key can speak
// for it, so the key file is the vehicle's secret (refused when group- or
// world-accessible) and is provisioned by `hfc-fly keys`, never kept in the
// repository. Load time only (allocates).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "common/load_result.hpp"

namespace hfc::flight {

inline constexpr std::size_t kLinkKeyBytes = 32;
using LinkKey = std::array<unsigned char, kLinkKeyBytes>;

struct LinkKeys {
  struct Entry {
    std::uint32_t sender = 0;
    LinkKey key{};
  };
  std::vector<Entry> entries;  ///< sorted by sender, no duplicates
  /// The sender's key, or nullptr (an unknown sender).
  const LinkKey* key(std::uint32_t sender) const noexcept;
};

using LinkKeysLoad = common::LoadResult<LinkKeys>;
/// Refuses, naming the file and field: a file readable or writable by group or
/// others, an unknown or missing field, a key that is not 64 hex digits, a
/// duplicate sender.
LinkKeysLoad load_link_keys(const std::string& path);
LinkKeysLoad parse_link_keys(std::string_view text, const std::string& source);
/// Fresh random keys (libsodium's randombytes) for `senders`.
LinkKeys generate_link_keys(const std::vector<std::uint32_t>& senders);
/// The key file's text (schema hfc.link_keys/1).
std::string link_keys_document(const LinkKeys& k);
/// Writes the key file with mode 0600 (atomically: a temporary file renamed). False with `error`.
bool write_link_keys(const std::string& path, const LinkKeys& k, std::string& error);

}  // namespace hfc::flight
