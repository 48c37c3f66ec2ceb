#pragma once
// The design station's signature on a gain set (docs/gain-set.md
// "Signatures"): an Ed25519 key pair (libsodium crypto_sign) whose secret half
// stays on the design station and whose public half is provisioned to each
// vehicle (flight/gain_set_signature.hpp verifies with it).
#include <string>

namespace hfc {

/// Writes PREFIX.secret.json (hfc.signing_secret_key/1, mode 0600) and
/// PREFIX.public.json (hfc.signing_public_key/1). Throws DesignError.
void write_signing_key_pair(const std::string& prefix);

/// Signs the gain set in `set_file` with the secret key in `secret_key_file`
/// and writes it to `out` (atomically): the set must load and bind as it is,
/// the signature covers its document digest (content, created_utc, schema),
/// and the written file is verified with the key pair's public half before it
/// replaces anything. Throws DesignError naming the file and the reason.
void sign_gain_set(const std::string& set_file, const std::string& secret_key_file, const std::string& out);

}  // namespace hfc
