#pragma once
// The hybrid I/O automata of Chapter 3 as the stack assembles them: each layer
// declares its signature (modes V, continuous states X, inputs U, outputs Y),
// and the stack is their composition (Definition 2) only if they are
// composable (Definition 1): outputs, modes and states pairwise disjoint, and
// every input fed by another automaton's output or from outside. The check
// runs once, when the stack is built.
#include <string>
#include <vector>

namespace hfc::flight {

struct HybridSignature {
  std::string name;                     ///< e.g. "H_R"
  std::vector<std::string> modes;       ///< V
  std::vector<std::string> states;      ///< X (continuous variables)
  std::vector<std::string> inputs;      ///< U
  std::vector<std::string> outputs;     ///< Y
};

/// Empty if composable; otherwise every violation, one per line, naming the
/// automata and the signal ("H_P1 and H_F both output r").
std::string composability_violations(const std::vector<HybridSignature>& automata,
                                     const std::vector<std::string>& external_inputs);

}  // namespace hfc::flight
