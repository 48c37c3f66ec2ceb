#include "common/packed_array.hpp"

#include <array>
#include <bit>
#include <cstring>

namespace hfc::common {
namespace {

constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

constexpr std::array<std::int8_t, 256> decode_table() {
  std::array<std::int8_t, 256> t{};
  for (auto& v : t) v = -1;
  for (int i = 0; i < 64; ++i) t[static_cast<unsigned char>(kAlphabet[i])] = static_cast<std::int8_t>(i);
  return t;
}
constexpr auto kDecode = decode_table();

static_assert(std::endian::native == std::endian::little, "packed arrays assume a little-endian host");

}  // namespace

std::string base64(const void* data, std::size_t n) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  for (std::size_t i = 0; i < n; i += 3) {
    const std::uint32_t b0 = bytes[i], b1 = i + 1 < n ? bytes[i + 1] : 0, b2 = i + 2 < n ? bytes[i + 2] : 0;
    const std::uint32_t v = (b0 << 16) | (b1 << 8) | b2;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < n ? kAlphabet[(v >> 6) & 63] : '=';
    out += i + 2 < n ? kAlphabet[v & 63] : '=';
  }
  return out;
}

std::string pack_float64(const std::vector<double>& values) { return base64(values.data(), values.size() * sizeof(double)); }

std::optional<std::vector<double>> unpack_float64(std::string_view s) {
  if (s.size() % 4 != 0) return std::nullopt;
  std::size_t pad = 0;
  if (!s.empty() && s.back() == '=') pad = (s.size() >= 2 && s[s.size() - 2] == '=') ? 2 : 1;
  const std::size_t n = s.size() / 4 * 3 - pad;
  if (n % sizeof(double) != 0) return std::nullopt;
  std::vector<unsigned char> bytes(n);
  std::size_t o = 0;
  for (std::size_t i = 0; i < s.size(); i += 4) {
    std::uint32_t v = 0;
    for (std::size_t k = 0; k < 4; ++k) {
      const bool padding = i + 4 == s.size() && k >= 4 - pad;
      const std::int8_t d = padding ? 0 : kDecode[static_cast<unsigned char>(s[i + k])];
      if (d < 0) return std::nullopt;
      v = (v << 6) | static_cast<std::uint32_t>(d);
    }
    for (int k = 2; k >= 0 && o < n; --k, ++o) bytes[o] = static_cast<unsigned char>(v >> (8 * k));
    // Canonical: the bits dropped by the padding must be zero.
    if (i + 4 == s.size() && pad > 0 && (v & ((1u << (8 * pad)) - 1)) != 0) return std::nullopt;
  }
  std::vector<double> out(n / sizeof(double));
  if (n > 0) std::memcpy(out.data(), bytes.data(), n);  // empty vectors may hold null pointers (memcpy must not see them)
  return out;
}

}  // namespace hfc::common
