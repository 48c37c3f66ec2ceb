#pragma once
// The compact form of a supervisor for the flight module: its transitions in
// compressed-row form (state x's transitions are edge_event/edge_next over
// [offset[x], offset[x+1]), sorted by event, so a step is one binary search
// and the table grows with the transitions, not states x events) and, per
// state, the one command the supervisor issues there. Built at design time
// from the closed-loop automaton.
#include <string>
#include <vector>

#include "synthesis/des/automaton.hpp"

namespace hfc::des {

struct DecisionTable {
  int states = 0, events = 0;
  std::vector<int> offset;                ///< states + 1 entries
  std::vector<int> edge_event, edge_next; ///< one per transition
  std::vector<int> command;  ///< per state: the controllable event enabled there, -1 if none
  std::vector<int> initial;  ///< initial states
  std::vector<std::string> state_names, event_names;
  std::vector<bool> controllable;
};

/// Throws std::invalid_argument naming the state if the supervisor enables more
/// than one command in a state (the flight module needs one decision per state).
DecisionTable decision_table(const Automaton& closed_loop);

}  // namespace hfc::des
