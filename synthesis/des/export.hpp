#pragma once
// Exports of automata: DOT for Graphviz figures, and JSON (documented in
// docs/des.md) for the gain set.
#include <nlohmann/json.hpp>
#include <string>

#include "synthesis/des/automaton.hpp"

namespace hfc::des {

/// Graphviz DOT: states as rounded boxes (composed state names are long),
/// initial states get an entering arrow, marked states a double outline,
/// uncontrollable events dashed edges.
std::string to_dot(const Automaton& g, const std::string& graph_name = "G");

/// {"events": [{"name", "controllable"}], "states": [{"name", "initial", "marked"}],
///  "transitions": [[from, event, to], ...]} (indices into the two arrays).
nlohmann::json to_json(const Automaton& g);
/// The inverse; throws std::invalid_argument naming the bad item (unknown
/// index, a state or event defined twice, nondeterminism, no initial state).
Automaton automaton_from_json(const nlohmann::json& j);

}  // namespace hfc::des
