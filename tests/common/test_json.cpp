// The flight module's strict JSON reader, its canonical writer and the packed
// float64 arrays: what is accepted, what is refused (with a position), and
// that numbers and packed values survive bit for bit.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>

#include "common/json.hpp"
#include "common/packed_array.hpp"

namespace hfc::common {
namespace {

TEST(FlightJson, ParsesAndWritesCanonically) {
  const auto r = json::parse(" {\"b\": [1, -2.5e-3, true, null, \"x\\n\\u0041\"], \"a\": {}}\n");
  ASSERT_TRUE(r.value) << r.error;
  EXPECT_EQ(json::canonical(*r.value), "{\"a\":{},\"b\":[1,-0.0025,true,null,\"x\\nA\"]}");
  EXPECT_TRUE(r.value->find("b")->as_array()[0].is_integer());
  EXPECT_FALSE(r.value->find("b")->as_array()[1].is_integer());
  EXPECT_EQ(r.value->find("c"), nullptr);
}

TEST(FlightJson, DoublesWrittenByNlohmannComeBackBitForBit) {
  std::mt19937_64 rng(3);
  std::vector<double> xs = {0.1, 1e-300, 5e-324, 1.7976931348623157e308, -0.0, 100.0, 1.0 / 3.0};
  for (int i = 0; i < 2000; ++i) {
    double d;
    do d = std::bit_cast<double>(rng()); while (!std::isfinite(d));
    xs.push_back(d);
  }
  const auto r = json::parse(nlohmann::json(xs).dump());
  ASSERT_TRUE(r.value) << r.error;
  const auto& a = r.value->as_array();
  ASSERT_EQ(a.size(), xs.size());
  for (std::size_t i = 0; i < xs.size(); ++i)
    EXPECT_EQ(std::bit_cast<std::uint64_t>(a[i].as_double()), std::bit_cast<std::uint64_t>(xs[i])) << xs[i];
  // And the canonical form parses back to the same doubles.
  const auto again = json::parse(json::canonical(*r.value));
  ASSERT_TRUE(again.value);
  for (std::size_t i = 0; i < xs.size(); ++i)
    EXPECT_EQ(std::bit_cast<std::uint64_t>(again.value->as_array()[i].as_double()), std::bit_cast<std::uint64_t>(xs[i]));
}

TEST(FlightJson, RefusesWhatIsNotStrictJsonWithAPosition) {
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"{\"a\": 1", "truncated"},
      {"{\"a\": 1,}", "expected a key string"},
      {"[1, 2", "truncated"},
      {"{\"a\": 1, \"a\": 2}", "duplicate key \"a\""},
      {"[NaN]", "invalid value"},
      {"[1e999]", "number out of range"},
      {"[01]", "expected ',' or ']'"},
      {"[+1]", "invalid value"},
      {"[.5]", "invalid value"},
      {"[1.]", "expected a digit after '.'"},
      {"\"caf\xc3\xa9\"", "non-ASCII"},
      {"\"\\u00e9\"", "beyond ASCII"},
      {"\"tab\there\"", "control character"},
      {"[1] [2]", "unexpected text after the document"},
      {"", "unexpected end"},
      {std::string(100, '[') + std::string(100, ']'), "nested deeper than 64"},
  };
  for (const auto& [text, what] : bad) {
    const auto r = json::parse(text);
    EXPECT_FALSE(r.value) << text;
    EXPECT_NE(r.error.find(what), std::string::npos) << text << " -> " << r.error;
    EXPECT_EQ(r.error.rfind("line ", 0), 0u) << r.error;
  }
  const auto nested = json::parse(std::string(60, '[') + std::string(60, ']'));
  EXPECT_TRUE(nested.value) << nested.error;
}

TEST(PackedFloat64, RoundTripsEveryBitPatternAndRefusesNonCanonicalText) {
  std::mt19937_64 rng(5);
  for (std::size_t n : {0u, 1u, 2u, 3u, 7u, 100u}) {
    std::vector<double> v(n);
    for (auto& d : v) d = std::bit_cast<double>(rng());  // NaN payloads included: the codec is bit-exact
    const std::string text = pack_float64(v);
    const auto back = unpack_float64(text);
    ASSERT_TRUE(back.has_value()) << n;
    ASSERT_EQ(back->size(), n);
    for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(std::bit_cast<std::uint64_t>((*back)[i]), std::bit_cast<std::uint64_t>(v[i]));
  }
  const std::string one = pack_float64({1.0});  // 8 bytes: 12 characters, one '='
  ASSERT_EQ(one.size(), 12u);
  EXPECT_FALSE(unpack_float64(one.substr(0, 11)));         // not a multiple of 4
  EXPECT_FALSE(unpack_float64(one.substr(0, 8)));          // 6 bytes: not whole float64s
  std::string bad = one;
  bad[3] = '*';
  EXPECT_FALSE(unpack_float64(bad));                        // outside the alphabet
  const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string loose = one;
  loose[10] = alphabet[alphabet.find(loose[10]) ^ 1];       // a non-zero bit under the padding
  EXPECT_FALSE(unpack_float64(loose));
}

}  // namespace
}  // namespace hfc::common
