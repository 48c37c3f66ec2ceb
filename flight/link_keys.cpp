#include "flight/link_keys.hpp"

#include <sodium.h>
#include <sys/stat.h>

#include <algorithm>
#include <stdexcept>

#include "common/atomic_write.hpp"
#include "common/read_file.hpp"
#include "common/strict_reader.hpp"

namespace hfc::flight {

namespace json = common::json;
using json::Value;
using namespace common::strict;

namespace {
void init_sodium() {
  if (sodium_init() < 0) throw std::runtime_error("libsodium failed to initialise");
}
}  // namespace

const LinkKey* LinkKeys::key(std::uint32_t sender) const noexcept {
  const auto it = std::lower_bound(entries.begin(), entries.end(), sender, [](const Entry& e, std::uint32_t s) { return e.sender < s; });
  return it != entries.end() && it->sender == sender ? &it->key : nullptr;
}

LinkKeysLoad parse_link_keys(std::string_view text, const std::string& source) {
  const json::ParseResult p = json::parse(text);
  if (!p.value) return LinkKeysLoad::refused(source + ": not valid JSON: " + p.error);
  try {
    const At root{""};
    only_keys(*p.value, root, {"schema", "algorithm", "keys"});
    if (string(member(*p.value, root, "schema"), root / "schema") != "hfc.link_keys/1") (root / "schema").fail("expected \"hfc.link_keys/1\"");
    if (string(member(*p.value, root, "algorithm"), root / "algorithm") != "crypto_auth_hmacsha512256")
      (root / "algorithm").fail("expected \"crypto_auth_hmacsha512256\"");
    LinkKeys k;
    const Value::Array& a = array(member(*p.value, root, "keys"), root / "keys");
    if (a.empty()) (root / "keys").fail("expected at least one key");
    for (std::size_t i = 0; i < a.size(); ++i) {
      const At at = root / "keys" / i;
      only_keys(a[i], at, {"sender", "key"});
      LinkKeys::Entry e;
      e.sender = static_cast<std::uint32_t>(integer(member(a[i], at, "sender"), at / "sender", 0, 1 << 20));
      const std::string hex = string(member(a[i], at, "key"), at / "key");
      std::size_t bin_len = 0;
      if (hex.size() != 2 * kLinkKeyBytes ||
          sodium_hex2bin(e.key.data(), e.key.size(), hex.data(), hex.size(), nullptr, &bin_len, nullptr) != 0 || bin_len != kLinkKeyBytes)
        (at / "key").fail("expected " + std::to_string(2 * kLinkKeyBytes) + " hex digits");
      for (const auto& o : k.entries)
        if (o.sender == e.sender) (at / "sender").fail("sender " + std::to_string(e.sender) + " has two keys");
      k.entries.push_back(e);
    }
    std::sort(k.entries.begin(), k.entries.end(), [](const auto& x, const auto& y) { return x.sender < y.sender; });
    return {std::move(k), ""};
  } catch (const Refusal& r) {
    return LinkKeysLoad::refused(source + ": " + r.what());
  }
}

LinkKeysLoad load_link_keys(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return LinkKeysLoad::refused(path + ": cannot open the file");
  if (!S_ISREG(st.st_mode)) return LinkKeysLoad::refused(path + ": not a regular file");
  if ((st.st_mode & 077) != 0)
    return LinkKeysLoad::refused(path + ": the key file is readable or writable by group or others (mode " +
                                 std::to_string((st.st_mode >> 6) & 7) + std::to_string((st.st_mode >> 3) & 7) + std::to_string(st.st_mode & 7) +
                                 "): chmod 600 it, and provision new keys if others may have read it");
  const auto bytes = common::read_file(path);
  if (!bytes) return LinkKeysLoad::refused(common::cannot_read(path));
  return parse_link_keys(*bytes, path);
}

LinkKeys generate_link_keys(const std::vector<std::uint32_t>& senders) {
  init_sodium();
  LinkKeys k;
  for (std::uint32_t s : senders) {
    if (k.key(s)) continue;
    LinkKeys::Entry e;
    e.sender = s;
    crypto_auth_keygen(e.key.data());
    k.entries.push_back(e);
    std::sort(k.entries.begin(), k.entries.end(), [](const auto& x, const auto& y) { return x.sender < y.sender; });
  }
  return k;
}

std::string link_keys_document(const LinkKeys& k) {
  std::string o = "{\n  \"schema\": \"hfc.link_keys/1\",\n  \"algorithm\": \"crypto_auth_hmacsha512256\",\n  \"keys\": [";
  for (std::size_t i = 0; i < k.entries.size(); ++i) {
    char hex[2 * kLinkKeyBytes + 1];
    sodium_bin2hex(hex, sizeof hex, k.entries[i].key.data(), k.entries[i].key.size());
    o += std::string(i ? "," : "") + "\n    {\"sender\": " + std::to_string(k.entries[i].sender) + ", \"key\": \"" + hex + "\"}";
  }
  return o + "\n  ]\n}\n";
}

bool write_link_keys(const std::string& path, const LinkKeys& k, std::string& error) {
  return common::write_file_atomically(path, link_keys_document(k), error, 0600);
}

}  // namespace hfc::flight
