#pragma once
// Large numeric arrays in the gain set (the vertex-control table) are stored as
// base64 of little-endian IEEE-754 float64, so a 3-D table of 10^5-10^6 values
// loads in milliseconds and round-trips bit for bit (decimal text needs a
// slow float parser for both). docs/gain-set.md describes the encoding.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hfc::common {

inline constexpr const char* kPackedFloat64 = "base64-float64le";

std::string pack_float64(const std::vector<double>& values);
/// Standard base64 (with padding) of any bytes.
std::string base64(const void* data, std::size_t bytes);
/// std::nullopt if `text` is not canonical base64 of a whole number of float64.
std::optional<std::vector<double>> unpack_float64(std::string_view text);

}  // namespace hfc::common
