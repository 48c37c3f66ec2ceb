#pragma once
// Who may have made a gain set: the design station signs the set's document
// digest with its Ed25519 secret key (libsodium crypto_sign, `hfc-design gains
// sign`); a vehicle holds only the public key (docs/gain-set.md "Signatures")
// and flies a set only if that key verifies its signature, unless it is
// configured for development, where unsigned sets are accepted (and said so).
// Load time only (allocates).
#include <array>
#include <optional>
#include <string>

#include "common/load_result.hpp"
#include "flight/gain_set.hpp"

namespace hfc::flight {

inline constexpr std::size_t kSigningPublicKeyBytes = 32, kSignatureBytes = 64;
using SigningPublicKey = std::array<unsigned char, kSigningPublicKeyBytes>;

/// What the vehicle trusts: the design station's public key, or development
/// mode (unsigned sets accepted; a signed one must still verify if a key is held).
struct GainSetTrust {
  std::optional<SigningPublicKey> public_key;
  bool development = false;
};

/// The public key file (schema hfc.signing_public_key/1: algorithm "ed25519",
/// public_key as 64 hex digits); refused naming the file and field.
common::LoadResult<SigningPublicKey> load_signing_public_key(const std::string& path);
std::string signing_public_key_document(const SigningPublicKey& k);

/// "" if `t` lets the vehicle fly `g`: its signature verifies with the held key,
/// or it is unsigned and the vehicle is in development mode. Otherwise why not:
/// unsigned, signed by another key, or a signature that does not verify (the
/// set was changed after signing).
std::string check_gain_set_signature(const GainSet& g, const GainSetTrust& t);

}  // namespace hfc::flight
