#include "flight/gain_set_signature.hpp"

#include <sodium.h>

#include "common/read_file.hpp"
#include "common/strict_reader.hpp"

namespace hfc::flight {

namespace json = common::json;
using namespace common::strict;

static_assert(kSigningPublicKeyBytes == crypto_sign_PUBLICKEYBYTES && kSignatureBytes == crypto_sign_BYTES, "libsodium's Ed25519 sizes");

namespace {
bool from_hex(const std::string& hex, unsigned char* out, std::size_t n) {
  std::size_t got = 0;
  return hex.size() == 2 * n && sodium_hex2bin(out, n, hex.data(), hex.size(), nullptr, &got, nullptr) == 0 && got == n;
}
std::string to_hex(const unsigned char* b, std::size_t n) {
  std::string h(2 * n + 1, '\0');
  sodium_bin2hex(h.data(), h.size(), b, n);
  h.pop_back();
  return h;
}
}  // namespace

common::LoadResult<SigningPublicKey> load_signing_public_key(const std::string& path) {
  const auto bytes = common::read_file(path);
  if (!bytes) return common::LoadResult<SigningPublicKey>::refused(common::cannot_read(path));
  const json::ParseResult p = json::parse(*bytes);
  if (!p.value) return common::LoadResult<SigningPublicKey>::refused(path + ": not valid JSON: " + p.error);
  try {
    const At root{""};
    only_keys(*p.value, root, {"schema", "algorithm", "public_key"});
    if (string(member(*p.value, root, "schema"), root / "schema") != "hfc.signing_public_key/1") (root / "schema").fail("expected \"hfc.signing_public_key/1\"");
    if (string(member(*p.value, root, "algorithm"), root / "algorithm") != "ed25519") (root / "algorithm").fail("expected \"ed25519\"");
    SigningPublicKey k{};
    if (!from_hex(string(member(*p.value, root, "public_key"), root / "public_key"), k.data(), k.size()))
      (root / "public_key").fail("expected 64 hex digits");
    return {k, ""};
  } catch (const Refusal& r) {
    return common::LoadResult<SigningPublicKey>::refused(path + ": " + r.what());
  }
}

std::string signing_public_key_document(const SigningPublicKey& k) {
  return "{\n  \"schema\": \"hfc.signing_public_key/1\",\n  \"algorithm\": \"ed25519\",\n  \"public_key\": \"" + to_hex(k.data(), k.size()) + "\"\n}\n";
}

std::string check_gain_set_signature(const GainSet& g, const GainSetTrust& t) {
  if (sodium_init() < 0) return "libsodium failed to initialise";
  if (g.signature.empty()) {
    if (t.development) return "";
    return "/signature: the set is not signed, and this vehicle flies only sets signed by its design station "
           "(sign it with `hfc-design gains sign`, or configure the vehicle for development keys)";
  }
  if (!t.public_key) {
    if (t.development) return "";  // development without a key: a signature cannot be judged, and is not required
    return "/signature: this vehicle holds no public key to verify the set with";
  }
  SigningPublicKey signer{};
  unsigned char sig[kSignatureBytes];
  if (!from_hex(g.signature_public_key, signer.data(), signer.size()) || !from_hex(g.signature, sig, sizeof sig))
    return "/signature: malformed public key or signature";
  if (signer != *t.public_key)
    return "/signature/public_key: signed by " + g.signature_public_key.substr(0, 16) + "..., this vehicle trusts " +
           to_hex(t.public_key->data(), t.public_key->size()).substr(0, 16) + "...";
  const std::string& m = g.document_digest;
  if (crypto_sign_verify_detached(sig, reinterpret_cast<const unsigned char*>(m.data()), m.size(), t.public_key->data()) != 0)
    return "/signature/value: the signature does not verify: the set was changed after it was signed, or the signature is forged";
  return "";
}

}  // namespace hfc::flight
