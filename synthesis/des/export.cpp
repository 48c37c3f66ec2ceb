#include "synthesis/des/export.hpp"

#include <cstdint>
#include <sstream>
#include <stdexcept>

namespace hfc::des {
namespace {
std::string quoted(const std::string& s) {
  std::string q = "\"";
  for (char c : s) q += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
  return q + "\"";
}
}  // namespace

std::string to_dot(const Automaton& g, const std::string& name) {
  std::ostringstream o;
  o << "digraph " << quoted(name) << " {\n  rankdir=LR;\n  node [shape=box, style=rounded, fontsize=11];\n";
  for (int x = 0; x < g.states(); ++x) {
    o << "  s" << x << " [label=" << quoted(g.state_name(x)) << (g.marked(x) ? ", peripheries=2" : "") << "];\n";
    if (g.initial(x)) o << "  i" << x << " [shape=point]; i" << x << " -> s" << x << ";\n";
  }
  for (int x = 0; x < g.states(); ++x)
    for (const auto& [e, y] : g.out(x))
      o << "  s" << x << " -> s" << y << " [label=" << quoted(g.event_info(e).name)
        << (g.event_info(e).controllable ? "" : ", style=dashed") << "];\n";
  o << "}\n";
  return o.str();
}

nlohmann::json to_json(const Automaton& g) {
  nlohmann::json j;
  j["events"] = nlohmann::json::array();
  for (int e = 0; e < g.events(); ++e)
    j["events"].push_back({{"name", g.event_info(e).name}, {"controllable", g.event_info(e).controllable}});
  j["states"] = nlohmann::json::array();
  for (int x = 0; x < g.states(); ++x)
    j["states"].push_back({{"name", g.state_name(x)}, {"initial", g.initial(x)}, {"marked", g.marked(x)}});
  j["transitions"] = nlohmann::json::array();
  for (int x = 0; x < g.states(); ++x)
    for (const auto& [e, y] : g.out(x)) j["transitions"].push_back({x, e, y});
  return j;
}

Automaton automaton_from_json(const nlohmann::json& j) {
  auto need = [&](const char* key) -> const nlohmann::json& {
    if (!j.is_object() || !j.contains(key) || !j[key].is_array())
      throw std::invalid_argument(std::string("automaton: missing array \"") + key + "\"");
    return j[key];
  };
  Automaton g;
  for (const auto& e : need("events")) {
    if (!e.is_object() || !e.contains("name") || !e["name"].is_string() || !e.contains("controllable") ||
        !e["controllable"].is_boolean())
      throw std::invalid_argument("automaton: an event needs a string \"name\" and a boolean \"controllable\": " + e.dump());
    g.add_event(e["name"].get<std::string>(), e["controllable"].get<bool>());
  }
  bool any_initial = false;
  for (const auto& s : need("states")) {
    if (!s.is_object() || !s.contains("name") || !s["name"].is_string())
      throw std::invalid_argument("automaton: a state needs a string \"name\": " + s.dump());
    auto flag = [&](const char* key) {
      if (!s.contains(key)) return false;
      if (!s[key].is_boolean()) throw std::invalid_argument(std::string("automaton: a state's \"") + key + "\" must be true or false: " + s.dump());
      return s[key].get<bool>();
    };
    const bool init = flag("initial"), mark = flag("marked");
    any_initial = any_initial || init;
    g.add_state(s["name"].get<std::string>(), init, mark);
  }
  if (!any_initial) throw std::invalid_argument("automaton: the initial set is empty");
  for (const auto& t : need("transitions")) {
    if (!t.is_array() || t.size() != 3 || !t[0].is_number_integer() || !t[1].is_number_integer() ||
        !t[2].is_number_integer())
      throw std::invalid_argument("automaton: a transition is [from, event, to] (integers): " + t.dump());
    // Read at full width and range-checked before narrowing: 4294967296 is an unknown state, not state 0.
    auto index = [&](std::size_t k, int count) {
      const nlohmann::json& v = t[k];
      if (v.is_number_unsigned()) return v.get<std::uint64_t>() < static_cast<std::uint64_t>(count) ? static_cast<int>(v.get<std::uint64_t>()) : -1;
      const std::int64_t x = v.get<std::int64_t>();
      return x >= 0 && x < count ? static_cast<int>(x) : -1;
    };
    const int from = index(0, g.states()), e = index(1, g.events()), to = index(2, g.states());
    if (from < 0 || to < 0) throw std::invalid_argument("automaton: transition " + t.dump() + " names an unknown state");
    if (e < 0) throw std::invalid_argument("automaton: transition " + t.dump() + " names an unknown event");
    g.add_transition(from, e, to);
  }
  return g;
}

}  // namespace hfc::des
