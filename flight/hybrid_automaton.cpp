#include "flight/hybrid_automaton.hpp"

#include <algorithm>
#include <map>

namespace hfc::flight {

std::string composability_violations(const std::vector<HybridSignature>& h, const std::vector<std::string>& external) {
  std::string out;
  // Condition 1: Y_i, V_i, X_i pairwise disjoint.
  for (const auto& [what, member] : {std::pair{"output", &HybridSignature::outputs}, std::pair{"mode", &HybridSignature::modes},
                                     std::pair{"state", &HybridSignature::states}}) {
    std::map<std::string, std::string> owner;
    for (const auto& a : h)
      for (const auto& s : a.*member) {
        const auto [it, fresh] = owner.emplace(s, a.name);
        if (!fresh) out += it->second + " and " + a.name + " both have the " + what + " " + s + "\n";
      }
  }
  // Condition 2: every input is someone's output or comes from outside.
  for (const auto& a : h)
    for (const auto& u : a.inputs) {
      bool fed = std::find(external.begin(), external.end(), u) != external.end();
      for (const auto& b : h) fed = fed || (&b != &a && std::find(b.outputs.begin(), b.outputs.end(), u) != b.outputs.end());
      if (!fed) out += a.name + " input " + u + " is neither another automaton's output nor an external input\n";
    }
  return out;
}

}  // namespace hfc::flight
