// SHA-256 against the FIPS 180-4 example vectors, and the hardware (SHA-NI)
// path against the portable one on every length around the block boundaries.
#include <gtest/gtest.h>

#include <random>

#include "common/sha256.hpp"

namespace hfc::common {
namespace {

std::string hex(const std::array<std::uint8_t, 32>& d) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string h;
  for (auto b : d) h += kHex[b >> 4], h += kHex[b & 15];
  return h;
}

TEST(Sha256, FipsExampleVectors) {
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  for (bool hardware : {false, true}) {
    Sha256 s(hardware);
    const std::string chunk(1000, 'a');
    for (int i = 0; i < 1000; ++i) s.update(chunk);  // one million 'a'
    EXPECT_EQ(hex(s.digest()), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0") << hardware;
  }
}

TEST(Sha256, HardwareAndPortablePathsAgreeOnEveryLengthAndSplit) {
  std::mt19937 rng(7);
  std::string data(600, '\0');
  for (auto& c : data) c = static_cast<char>(rng());
  for (std::size_t n = 0; n <= data.size(); ++n) {
    Sha256 hw(true), sw(false), split(false);
    hw.update(data.data(), n);
    sw.update(data.data(), n);
    const std::size_t cut = n / 3;
    split.update(data.data(), cut);
    split.update(data.data() + cut, n - cut);
    const auto a = sw.digest();
    EXPECT_EQ(hw.digest(), a) << n;
    EXPECT_EQ(split.digest(), a) << n;
  }
  if (!Sha256::hardware_accelerated()) GTEST_SKIP() << "no SHA extensions on this CPU: only the portable path was exercised";
}

}  // namespace
}  // namespace hfc::common
