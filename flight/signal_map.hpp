#pragma once
// Where the onboard stack finds what it needs in a vehicle's signals: the
// roles of the model (docs/model-format.md) mapped to positions in the
// concatenated state vector, and per subsystem where its states and inputs
// lie and what each output and disturbance is. Built once, at load (it may
// throw); read by the control tick (plain fixed-size data).
//
// The stack flies any airframe whose signals give it: states with the roles
// u, v, w (body velocities), r (yaw rate), phi, theta (attitude); outputs whose
// roles are u, v, w and r, each once over all subsystems (what the outer loops
// control); at most kMaxSubsystems subsystems, kMaxStates states and
// kMaxInputs inputs in all.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "flight/gain_set.hpp"

namespace hfc::flight {

inline constexpr int kMaxSubsystems = 4, kMaxStates = 24, kMaxInputs = 8, kMaxOutputs = 8, kMaxDisturbances = 6;

enum class Role : std::uint8_t { u, v, w, p, q, r, phi, theta, flap_a, flap_b, wind_u, wind_v, wind_w };
inline constexpr int kRoleCount = 13;

std::optional<Role> role_of(std::string_view name) noexcept;
const char* role_name(Role r) noexcept;
const char* role_unit(Role r) noexcept;
/// What the role means to a person ("lateral body velocity", "roll angle").
const char* role_description(Role r) noexcept;
/// A signal's label for people: its role's description and its model name
/// ("lateral body velocity V_yb"), or the name alone where it has no role.
std::string human_label(const NamedUnit& s);

struct SignalMap {
  struct Subsystem {
    int state_offset = 0, states = 0, input_offset = 0, inputs = 0, outputs = 0, disturbances = 0;
    std::array<std::int8_t, kMaxOutputs> output_role{};            ///< Role per output
    std::array<std::int8_t, kMaxDisturbances> disturbance_role{};  ///< Role per disturbance, -1 if none
  };
  int subsystems = 0, states = 0, inputs = 0;
  std::array<Subsystem, kMaxSubsystems> subsystem{};
  std::array<std::int8_t, kRoleCount> state_of{};  ///< per Role: index into the state vector, -1 if absent

  int state(Role r) const noexcept { return state_of[static_cast<int>(r)]; }
};

/// One subsystem's signal lists as the map reads them (from a gain set or an airframe).
struct SubsystemSignals {
  const std::vector<NamedUnit>* states;
  const std::vector<NamedUnit>* inputs;
  const std::vector<NamedUnit>* outputs;
  const std::vector<NamedUnit>* disturbances;  ///< nullptr: none known (a gain set does not carry them)
};

/// Throws std::invalid_argument naming `what` and the role, size or position
/// that the stack cannot fly (see the file comment).
SignalMap make_signal_map(const std::vector<SubsystemSignals>& subsystems, const std::string& what);
SignalMap signal_map(const VehicleGains& v);

}  // namespace hfc::flight
