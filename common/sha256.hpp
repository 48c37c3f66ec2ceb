#pragma once
// SHA-256 (FIPS 180-4), for the gain set's integrity digest. Self-contained so
// that the flight module needs no crypto library; checked against the FIPS
// test vectors and Python's hashlib in tests/flight.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace hfc::common {

class Sha256 {
 public:
  /// allow_hardware = false forces the portable code (to test one against the other).
  explicit Sha256(bool allow_hardware = true) noexcept;
  /// Whether this CPU has the x86 SHA extensions that the hash then uses.
  static bool hardware_accelerated() noexcept;
  void update(const void* data, std::size_t bytes) noexcept;
  void update(std::string_view s) noexcept { update(s.data(), s.size()); }
  /// Finishes the hash; the object must not be updated afterwards.
  std::array<std::uint8_t, 32> digest() noexcept;

 private:
  void compress(const std::uint8_t* block) noexcept;
  bool hardware_;
  std::array<std::uint32_t, 8> h_;
  std::array<std::uint8_t, 64> buffer_{};
  std::size_t buffered_ = 0;
  std::uint64_t total_bytes_ = 0;
};

/// Lower-case hex of SHA-256(bytes).
std::string sha256_hex(std::string_view bytes);

}  // namespace hfc::common
