#pragma once
// Automata figures through Graphviz (issue 7, part 2): the DOT text of
// synthesis/des/export.hpp laid out by Graphviz's `dot` where it is installed.
// A formation automaton of a real partition has hundreds of states, which no
// drawing makes legible; region_neighbourhood cuts out the part around a few
// cells, which is what the thesis's automaton figures show.
#include <set>
#include <string>

#include "synthesis/des/automaton.hpp"

namespace hfc::plots {

/// Whether Graphviz's `dot` can be run (found on PATH).
bool graphviz_available();

/// Lays out `dot_text` with `dot` into `file` (written atomically), in the
/// format its extension names: .png, .svg or .pdf. Returns an empty string on
/// success, else why not (another extension, Graphviz missing, its error
/// output); nothing is left at `file` on failure.
std::string render_dot(const std::string& dot_text, const std::string& file);

/// The sub-automaton on the states all of whose regions lie in `cells`: a
/// state's regions are every R(...) in its name and both ends of every
/// detection element d(a>b) (des/formation_supervisors.hpp names); `cells`
/// holds the index text inside R(...), e.g. "2,1" or "2,1,5". Initial and
/// marked flags and every transition between kept states are kept.
des::Automaton region_neighbourhood(const des::Automaton& g, const std::set<std::string>& cells);

}  // namespace hfc::plots
