#pragma once
// The compact form of a supervisor for the flight module: a dense next-state
// table over (state, event) and, per state, the one command the supervisor
// issues there. Built at design time from the closed-loop automaton.
#include <string>
#include <vector>

#include "synthesis/des/automaton.hpp"

namespace hfc::des {

struct DecisionTable {
  int states = 0, events = 0;
  std::vector<int> next;     ///< next[state * events + event]: the next state, or -1 (not expected)
  std::vector<int> command;  ///< per state: the controllable event enabled there, -1 if none
  std::vector<int> initial;  ///< initial states
  std::vector<std::string> state_names, event_names;
  std::vector<bool> controllable;
};

/// Throws std::invalid_argument naming the state if the supervisor enables more
/// than one command in a state (the flight module needs one decision per state).
DecisionTable decision_table(const Automaton& closed_loop);

}  // namespace hfc::des
