#pragma once
// Cell controllers over the polar partition (Section 4.3.3): the control labels,
// where the plant allows them (definition of alpha, Section 4.4.1), and the
// admissible sets U_m of Corollaries 2-3 as strict linear inequalities on each
// vertex value.
//
// "For all y on the edge" is treated exactly: a straight (radial) edge has one
// normal; on an arc the outer normal sweeps the directions between those at its
// two ends, and for a sector narrower than pi every such normal is a
// non-negative combination of the two end normals, so the two end inequalities
// imply all the others. A sector of width >= pi makes the strict arc condition
// impossible, and the label is reported infeasible there.
#include <Eigen/Dense>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "synthesis/formation/polar_partition.hpp"

namespace hfc::formation {

/// C_0 (invariant region) and the exit labels C_q^s.
enum class ControlLabel { C0, CrPlus, CrMinus, CthetaPlus, CthetaMinus };
inline constexpr std::array<ControlLabel, 5> kAllLabels = {ControlLabel::C0, ControlLabel::CrPlus, ControlLabel::CrMinus,
                                                           ControlLabel::CthetaPlus, ControlLabel::CthetaMinus};
std::string to_string(ControlLabel l);  ///< "C0", "Cr+", "Cr-", "Ctheta+", "Ctheta-"
/// Inverse of to_string; std::nullopt for an unknown label.
std::optional<ControlLabel> parse_label(const std::string& s);

enum class Edge { RPlus, RMinus, ThetaPlus, ThetaMinus };
std::string to_string(Edge e);
/// The edge an exit label leaves through (C0 has none).
std::optional<Edge> exit_edge(ControlLabel l);

/// The plant's restrictions (alpha): no C_r^- in ring 1, no C_r^+ in the outermost ring.
bool label_allowed(const PolarPartition& p, const CellIndex& c, ControlLabel l);

/// Convex velocity bound U.
struct VelocityBound {
  enum class Kind { Ball, Box } kind = Kind::Ball;
  double v_max = 1.0;  ///< m/s: ||u|| <= v_max, or |u_x|, |u_y| <= v_max
  bool contains(const Eigen::Vector2d& u, double tol = 1e-9) const;
};

/// One strict inequality c'u < 0 on a vertex value (c a unit vector) and where it comes from.
struct VertexConstraint {
  Eigen::Vector2d c;
  Edge edge;
  bool exit_condition;  ///< condition 2 of Theorem 3 (n' u > 0 on the exit edge), else "do not leave here"
};

struct CellConstraints {
  CellIndex cell;
  ControlLabel label;
  std::array<std::vector<VertexConstraint>, 4> at;  ///< per vertex v_m
  std::string infeasible_reason;                    ///< non-empty if geometry alone rules the label out
};

/// Groups of vertex indices that are one point (ring 1: v0 = v2 at the centre).
std::vector<std::vector<int>> coincident_vertices(const PolarPartition& p, const CellIndex& c);

/// The inequalities of Corollary 2 (C0) or 3 (C_q^s) for a cell. Coincident
/// vertices carry the union of their conditions.
CellConstraints cell_constraints(const PolarPartition& p, const CellIndex& c, ControlLabel l);

/// The smallest slack min_k(-c_k'u) / v_max over a vertex's inequalities: the
/// robustness margin (> 0 iff all hold); -infinity if u lies outside U.
double vertex_margin(const std::vector<VertexConstraint>& cs, const Eigen::Vector2d& u, const VelocityBound& U);

/// The direction a secondary objective pushes towards: the exit edge's normal at
/// its middle (exit labels), or zero (C0).
Eigen::Vector2d progress_direction(const PolarPartition& p, const CellIndex& c, ControlLabel l);

/// The vertex-control table: u(v_m) for cells and labels, whoever chose them
/// (the optimiser, or the thesis's closed forms).
struct CellLabelEntry {
  CellIndex cell;
  ControlLabel label;
  std::array<Eigen::Vector2d, 4> u;
  std::array<double, 4> vertex_margin{};
  double margin = 0;      ///< min over the vertices
  bool feasible = false;
  std::string reason;     ///< why not, naming the cell, label and vertex
  double acceleration_bound_m_s2 = 0;  ///< acceleration_bound() of u (feasible entries of an optimised table)
};

struct VertexTable {
  PolarPartition partition;
  VelocityBound bound;
  std::vector<CellLabelEntry> entries;
  double acceleration_max_m_s2 = 0;  ///< the bound the table was designed to (0: none)
  /// Throws std::out_of_range naming the cell and label if absent.
  const CellLabelEntry& at(const CellIndex& c, ControlLabel l) const;
};

}  // namespace hfc::formation
