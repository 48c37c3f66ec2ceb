// libFuzzer target for the flight module's gain-set loader: any bytes must be
// either accepted or refused with a message, never crash, hang or trip
// AddressSanitizer / UndefinedBehaviorSanitizer. Run bounded in the test suite
// (tests/CMakeLists.txt) from seeds exported by hfc-design.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "flight/gain_set.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto r = hfc::flight::parse_gain_set(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz");
  if (!r && r.error.empty()) __builtin_trap();  // a refusal must say why
  return 0;
}
