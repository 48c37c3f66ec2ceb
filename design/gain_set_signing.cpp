#include "design/gain_set_signing.hpp"

#include <sodium.h>
#include <sys/stat.h>

#include <nlohmann/json.hpp>

#include "common/atomic_write.hpp"
#include "common/read_file.hpp"
#include "design/json_io.hpp"
#include "synthesis/state_space.hpp"
#include "flight/gain_set.hpp"
#include "flight/gain_set_signature.hpp"

namespace hfc {

namespace {

void init() {
  if (sodium_init() < 0) throw DesignError("libsodium failed to initialise");
}
std::string hex(const unsigned char* b, std::size_t n) {
  std::string h(2 * n + 1, '\0');
  sodium_bin2hex(h.data(), h.size(), b, n);
  h.pop_back();
  return h;
}
void write(const std::string& path, const std::string& text, unsigned mode) {
  if (std::string e; !common::write_file_atomically(path, text, e, mode)) throw DesignError(e);
}

}  // namespace

void write_signing_key_pair(const std::string& prefix) {
  init();
  unsigned char pk[crypto_sign_PUBLICKEYBYTES], sk[crypto_sign_SECRETKEYBYTES];
  crypto_sign_keypair(pk, sk);
  nlohmann::json secret = {{"schema", "hfc.signing_secret_key/1"},
                           {"algorithm", "ed25519"},
                           {"secret_key", hex(sk, sizeof sk)},
                           {"public_key", hex(pk, sizeof pk)}};
  sodium_memzero(sk, sizeof sk);
  write(prefix + ".secret.json", secret.dump(1) + "\n", 0600);
  flight::SigningPublicKey k;
  std::copy(pk, pk + sizeof pk, k.begin());
  write(prefix + ".public.json", flight::signing_public_key_document(k), 0644);
}

void sign_gain_set(const std::string& set_file, const std::string& secret_key_file, const std::string& out) {
  init();
  struct stat st {};
  if (::stat(secret_key_file.c_str(), &st) == 0 && (st.st_mode & 077) != 0)
    throw DesignError(secret_key_file + ": the secret key is readable or writable by group or others: chmod 600 it, and make a new key pair if others may have read it");
  const nlohmann::json key = io::read_json_file(secret_key_file);
  const io::Where root{secret_key_file, ""};
  io::only_keys(key, root, {"schema", "algorithm", "secret_key", "public_key"});
  if (io::string(io::member(key, root, "schema"), root / "schema") != "hfc.signing_secret_key/1") (root / "schema").fail("expected \"hfc.signing_secret_key/1\"");
  unsigned char sk[crypto_sign_SECRETKEYBYTES], pk[crypto_sign_PUBLICKEYBYTES];
  const std::string sk_hex = io::string(io::member(key, root, "secret_key"), root / "secret_key");
  std::size_t n = 0;
  if (sk_hex.size() != 2 * sizeof sk || sodium_hex2bin(sk, sizeof sk, sk_hex.data(), sk_hex.size(), nullptr, &n, nullptr) != 0 || n != sizeof sk)
    (root / "secret_key").fail("expected " + std::to_string(2 * sizeof sk) + " hex digits");
  crypto_sign_ed25519_sk_to_pk(pk, sk);

  const auto text = common::read_file(set_file);
  if (!text) throw DesignError(common::cannot_read(set_file));
  const flight::GainSetLoad set = flight::parse_gain_set(*text, set_file);
  if (!set) throw DesignError("refused to sign: " + set.error);
  unsigned char sig[crypto_sign_BYTES];
  const std::string& m = set->document_digest;
  crypto_sign_detached(sig, nullptr, reinterpret_cast<const unsigned char*>(m.data()), m.size(), sk);
  sodium_memzero(sk, sizeof sk);
  nlohmann::json doc = nlohmann::json::parse(*text);
  doc["signature"] = {{"algorithm", "ed25519"}, {"public_key", hex(pk, sizeof pk)}, {"value", hex(sig, sizeof sig)}};
  const std::string signed_text = doc.dump(1, ' ', true) + "\n";
  // What we write must verify as a vehicle holding the public key would verify it.
  const flight::GainSetLoad back = flight::parse_gain_set(signed_text, out);
  flight::GainSetTrust trust;
  trust.public_key.emplace();
  std::copy(pk, pk + sizeof pk, trust.public_key->begin());
  if (!back) throw DesignError("internal: the signed gain set does not load: " + back.error);
  if (const std::string e = flight::check_gain_set_signature(*back, trust); !e.empty()) throw DesignError("internal: the signed gain set does not verify: " + e);
  if (back->digest != set->digest) throw DesignError("internal: signing changed the set's content digest");
  write(out, signed_text, 0644);
}

}  // namespace hfc
