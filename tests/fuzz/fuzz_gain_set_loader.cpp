// libFuzzer target for the flight module's loaders of what reaches a vehicle,
// the gain set and the mission: any bytes must be either accepted or refused
// with a message, never crash, hang or trip AddressSanitizer /
// UndefinedBehaviorSanitizer. Every input goes to both parsers (a mission is
// small and its parse cheap, so the gain set's corpus loses little). Run
// bounded in the test suite (tests/CMakeLists.txt) from seeds exported by
// hfc-design and the shipped missions.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "flight/gain_set.hpp"
#include "flight/mission.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto r = hfc::flight::parse_gain_set(text, "fuzz");
  if (!r && r.error.empty()) __builtin_trap();  // a refusal must say why
  const auto m = hfc::flight::parse_mission(text, "fuzz");
  if (!m && m.error.empty()) __builtin_trap();
  if (m && (m->tasks.empty() || !(m->hold_drag_limit_m >= 0))) __builtin_trap();  // accepted means well-formed
  return 0;
}
