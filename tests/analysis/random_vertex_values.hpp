#pragma once
// Random vertex tables for property tests: every vertex value of every entry
// drawn uniformly in angle and in [0.05, 1] m/s of length among those meeting
// its entry's blocked-edge conditions (what the flown tables are validated
// for), and its exit conditions too where asked; a vertex keeps its value when
// no draw of `tries` meets them.
#include <cmath>
#include <random>

#include "synthesis/formation/cell_controllers.hpp"

namespace hfc::formation::testing {

inline void randomise_vertex_values(VertexTable& t, std::mt19937& rng, bool exit_conditions_too, int tries) {
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), radius(0.05, 1.0);
  for (CellLabelEntry& e : t.entries) {
    const CellConstraints cc = cell_constraints(t.partition, e.cell, e.label);
    for (int m = 0; m < 4; ++m)
      for (int k = 0; k < tries; ++k) {
        const double a = angle(rng), r = radius(rng);
        const Eigen::Vector2d u(r * std::cos(a), r * std::sin(a));
        bool inside = true;  // every condition reads c'u < 0 (an exit condition's c is -n)
        for (const VertexConstraint& c : cc.at[static_cast<std::size_t>(m)]) inside &= (c.exit_condition && !exit_conditions_too) || c.c.dot(u) < 0;
        if (inside) {
          e.u[static_cast<std::size_t>(m)] = u;
          break;
        }
      }
  }
}

}  // namespace hfc::formation::testing
