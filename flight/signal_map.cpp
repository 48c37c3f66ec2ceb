#include "flight/signal_map.hpp"

#include <stdexcept>

namespace hfc::flight {

namespace {

struct RoleInfo {
  const char* name;
  const char* unit;
  const char* description;  ///< for people: plot labels, reports
};
// Body axes as in eq. (2.1)-(2.5): x forward (longitudinal), y right (lateral), z of the body.
constexpr RoleInfo kRoles[kRoleCount] = {
    {"u", "m/s", "longitudinal body velocity"},  {"v", "m/s", "lateral body velocity"},
    {"w", "m/s", "vertical body velocity"},      {"p", "rad/s", "roll rate"},
    {"q", "rad/s", "pitch rate"},                {"r", "rad/s", "yaw rate"},
    {"phi", "rad", "roll angle"},                {"theta", "rad", "pitch angle"},
    {"flap_a", "rad", "longitudinal flapping"},  {"flap_b", "rad", "lateral flapping"},
    {"wind_u", "m/s", "longitudinal wind"},      {"wind_v", "m/s", "lateral wind"},
    {"wind_w", "m/s", "vertical wind"}};

bool is_state_role(Role r) { return r <= Role::flap_b; }
bool is_output_role(Role r) { return r == Role::u || r == Role::v || r == Role::w || r == Role::r; }
bool is_wind_role(Role r) { return r >= Role::wind_u; }

}  // namespace

std::optional<Role> role_of(std::string_view name) noexcept {
  for (int i = 0; i < kRoleCount; ++i)
    if (name == kRoles[i].name) return static_cast<Role>(i);
  return std::nullopt;
}
const char* role_name(Role r) noexcept { return kRoles[static_cast<int>(r)].name; }
const char* role_unit(Role r) noexcept { return kRoles[static_cast<int>(r)].unit; }
const char* role_description(Role r) noexcept { return kRoles[static_cast<int>(r)].description; }

std::string human_label(const NamedUnit& s) {
  const auto r = role_of(s.role);
  return r ? std::string(role_description(*r)) + " " + s.name : s.name;
}

SignalMap make_signal_map(const std::vector<SubsystemSignals>& subs, const std::string& what) {
  auto fail = [&](const std::string& m) { throw std::invalid_argument(what + ": " + m); };
  SignalMap m;
  m.state_of.fill(-1);
  if (subs.empty() || subs.size() > static_cast<std::size_t>(kMaxSubsystems))
    fail(std::to_string(subs.size()) + " subsystems; this onboard stack flies 1 to " + std::to_string(kMaxSubsystems));
  m.subsystems = static_cast<int>(subs.size());
  std::array<int, kRoleCount> output_seen{};
  for (std::size_t k = 0; k < subs.size(); ++k) {
    const SubsystemSignals& s = subs[k];
    SignalMap::Subsystem& d = m.subsystem[k];
    const std::string at = "subsystem " + std::to_string(k) + ": ";
    d.state_offset = m.states, d.states = static_cast<int>(s.states->size());
    d.input_offset = m.inputs, d.inputs = static_cast<int>(s.inputs->size());
    d.outputs = static_cast<int>(s.outputs->size());
    d.disturbances = s.disturbances ? static_cast<int>(s.disturbances->size()) : 0;
    m.states += d.states, m.inputs += d.inputs;
    if (m.states > kMaxStates) fail("more than " + std::to_string(kMaxStates) + " states in all");
    if (m.inputs > kMaxInputs) fail("more than " + std::to_string(kMaxInputs) + " inputs in all");
    if (d.outputs > kMaxOutputs) fail(at + "more than " + std::to_string(kMaxOutputs) + " outputs");
    if (d.disturbances > kMaxDisturbances) fail(at + "more than " + std::to_string(kMaxDisturbances) + " disturbances");
    for (int i = 0; i < d.states; ++i) {
      const NamedUnit& x = (*s.states)[static_cast<std::size_t>(i)];
      if (x.role.empty()) continue;
      const auto r = role_of(x.role);
      if (!r || !is_state_role(*r)) fail(at + "state " + x.name + " has role \"" + x.role + "\", which is not a state role");
      std::int8_t& slot = m.state_of[static_cast<std::size_t>(*r)];
      if (slot >= 0) fail("two states have the role \"" + x.role + "\"");
      slot = static_cast<std::int8_t>(d.state_offset + i);
    }
    for (int i = 0; i < d.outputs; ++i) {
      const NamedUnit& y = (*s.outputs)[static_cast<std::size_t>(i)];
      const auto r = role_of(y.role);
      if (!r || !is_output_role(*r))
        fail(at + "output " + y.name + (y.role.empty() ? " has no role" : " has role \"" + y.role + "\"") +
             "; the outer loops control outputs with the roles u, v, w, r");
      if (output_seen[static_cast<int>(*r)]++) fail("two outputs have the role \"" + y.role + "\"");
      d.output_role[static_cast<std::size_t>(i)] = static_cast<std::int8_t>(*r);
    }
    for (int i = 0; i < d.disturbances; ++i) {
      const NamedUnit& w = (*s.disturbances)[static_cast<std::size_t>(i)];
      const auto r = w.role.empty() ? std::nullopt : role_of(w.role);
      if (!w.role.empty() && (!r || !is_wind_role(*r))) fail(at + "disturbance " + w.name + " has role \"" + w.role + "\", not a wind role");
      d.disturbance_role[static_cast<std::size_t>(i)] = r ? static_cast<std::int8_t>(*r) : std::int8_t{-1};
    }
  }
  for (Role r : {Role::u, Role::v, Role::w, Role::r, Role::phi, Role::theta})
    if (m.state(r) < 0) fail(std::string("no state has the role \"") + role_name(r) + "\" (the stack reads it for the envelope and the ground velocity)");
  for (Role r : {Role::u, Role::v, Role::w, Role::r})
    if (!output_seen[static_cast<int>(r)]) fail(std::string("no output has the role \"") + role_name(r) + "\" (the coordination layer commands it)");
  return m;
}

SignalMap signal_map(const VehicleGains& v) {
  std::vector<SubsystemSignals> s;
  for (const SubsystemGains& g : v.subsystems) s.push_back({&g.states, &g.inputs, &g.outputs, nullptr});
  return make_signal_map(s, "vehicle " + v.id);
}

}  // namespace hfc::flight
