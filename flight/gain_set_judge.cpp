// judge_gain_set (airframe.hpp): a gain set judged against the vehicle's own
// configuration, every number recomputed from the onboard model rather than
// read from the set (a resealed set can say anything about itself).
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>

#include "flight/airframe.hpp"
#include "flight/position_hold.hpp"
#include "flight/small_gain_box.hpp"
#include "synthesis/formation/cell_controllers.hpp"
#include "synthesis/formation/spherical_controllers.hpp"

namespace hfc::flight {

namespace {

std::string num(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", x);
  return b;
}

double max_real_eigenvalue(const Eigen::MatrixXd& M) {
  const Eigen::EigenSolver<Eigen::MatrixXd> es(M, false);
  if (es.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  return es.eigenvalues().real().maxCoeff();
}

// Corollaries 2-3 (2-D) and Theorems 6-7 (3-D) for every entry of the vertex
// table, on the partition rebuilt from the set's parameters, with the cell and
// label each table slot has when flown (formation_interface.cpp's numbering):
// every vertex value strictly inside its admissible set, the label allowed in
// its cell (alpha), and the set's stated margin no larger than what holds.
// A zeroed, negated or reshuffled table within the velocity bound fails here.
std::string judge_cell_conditions(const FormationGains& f, const std::string& af) {
  using namespace formation;
  const CountConvention conv = parse_count_convention(f.convention);  // the loader checked the name
  const std::size_t L = f.labels.size();
  const VelocityBound::Kind kind = f.bound_kind == "box" ? VelocityBound::Kind::Box : VelocityBound::Kind::Ball;
  const VelocityBound U{kind, f.v_max_m_s};
  const std::string at = af + "vertex_table: ";
  auto judged = [&](std::size_t slot, const std::string& cell, double recomputed, const std::string& why) -> std::string {
    const int e = f.entry_of[slot];
    const std::string where = "cell " + cell + " label " + f.labels[slot % L] + " (entry " + std::to_string(e) + ")";
    if (!why.empty()) return at + where + ": " + why;
    if (!(recomputed > 0))
      return at + where + ": the vertex values do not satisfy the cell conditions (Corollaries 2-3; margin " + num(recomputed) + ")";
    const double stated = f.margin[static_cast<std::size_t>(e)];
    if (stated > recomputed * (1 + 1e-6) + 1e-12)
      return at + where + ": states a margin of " + num(stated) + ", the conditions hold with " + num(recomputed);
    return "";
  };
  if (!f.spherical) {
    const PolarPartition p(f.R_m, f.n_r, f.n_theta, conv);
    for (std::size_t slot = 0; slot < f.entry_of.size(); ++slot) {
      const int e = f.entry_of[slot];
      if (e < 0) continue;
      const int cell = static_cast<int>(slot / L);
      const CellIndex c{cell / p.sectors() + 1, cell % p.sectors() + 1};
      const std::string name = "R" + std::to_string(c.ring) + "," + std::to_string(c.sector);
      const std::optional<ControlLabel> l = parse_label(f.labels[slot % L]);
      if (!l) return judged(slot, name, 0, "unknown label");
      if (!label_allowed(p, c, *l)) return judged(slot, name, 0, "a label the plant does not allow in this cell (alpha)");
      const CellConstraints cs = cell_constraints(p, c, *l);
      if (!cs.infeasible_reason.empty()) return judged(slot, name, 0, cs.infeasible_reason);
      double m = std::numeric_limits<double>::infinity();
      for (int v = 0; v < 4; ++v) {
        const double* u = &f.values[(static_cast<std::size_t>(e) * 4 + static_cast<std::size_t>(v)) * 2];
        m = std::min(m, vertex_margin(cs.at[static_cast<std::size_t>(v)], Eigen::Vector2d(u[0], u[1]), U));
      }
      if (std::string r = judged(slot, name, m, ""); !r.empty()) return r;
    }
    return "";
  }
  const SphericalPartition p(f.R_m, f.n_r, f.n_theta, f.n_phi, conv);
  const int S = p.sectors(), K = p.cones();
  // Slots run cell by cell: the cell's facets once for all its labels (measured: building the
  // condition lists per cell and label was most of the judgement, docs/benchmarks.md).
  int facets_of = -1;
  CellFacets3 facets;
  for (std::size_t slot = 0; slot < f.entry_of.size(); ++slot) {
    const int e = f.entry_of[slot];
    if (e < 0) continue;
    const int cell = static_cast<int>(slot / L);
    const SphericalCellIndex c{cell / (S * K) + 1, (cell / K) % S + 1, cell % K + 1};
    const std::string name = "R" + std::to_string(c.ring) + "," + std::to_string(c.sector) + "," + std::to_string(c.cone);
    const auto l = std::find_if(kAllLabels3.begin(), kAllLabels3.end(), [&](Label3 x) { return to_string(x) == f.labels[slot % L]; });
    if (l == kAllLabels3.end()) return judged(slot, name, 0, "unknown label");
    if (!label_allowed(p, c, *l)) return judged(slot, name, 0, "a label the plant does not allow in this cell (alpha)");
    if (facets_of != cell) facets = cell_facets(p, c), facets_of = cell;
    double m = std::numeric_limits<double>::infinity();
    for (int v = 0; v < 8; ++v) {
      const double* u = &f.values[(static_cast<std::size_t>(e) * 8 + static_cast<std::size_t>(v)) * 3];
      m = std::min(m, vertex_margin(facets, *l, v, Eigen::Vector3d(u[0], u[1], u[2]), kind, f.v_max_m_s));
    }
    if (std::string r = judged(slot, name, m, ""); !r.empty()) return r;
  }
  return "";
}

// The validation checks the export makes for every set of this shape (gain_set_export.cpp).
std::vector<std::string> required_checks(const VehicleGains& v) {
  std::vector<std::string> r{"airframe: the onboard stack can fly this model (sizes and roles)"};
  for (const SubsystemGains& s : v.subsystems) r.push_back(s.key + ": inner loop A + B F Hurwitz (eigenvalues and Lyapunov agree)");
  if (v.coordination.hold_axes) r.push_back(kPositionHoldCheck);
  if (v.formation) {
    r.push_back("formation: vertex table");
    r.push_back("supervisor: controllable with respect to the plant");
    r.push_back("supervisor: nonblocking");
  }
  return r;
}

std::string judge_vehicle(const VehicleGains& v, const Airframe& a, const std::string& at, int depth) {
  if (!(v.servo_limit_rad > 0) || v.servo_limit_rad > a.servo_limit_rad)
    return at + "/servo_limit: " + num(v.servo_limit_rad) + " rad, this vehicle's servos allow " + num(a.servo_limit_rad) + " rad";
  const FlightEnvelope &e = v.envelope, &ea = a.envelope;
  const std::string ae = at + "/flight_envelope/";
  if (!(e.altitude_min_m >= ea.altitude_min_m)) return ae + "altitude_min: " + num(e.altitude_min_m) + " m, below this vehicle's " + num(ea.altitude_min_m) + " m";
  if (!(e.velocity_max_m_s > 0) || e.velocity_max_m_s > ea.velocity_max_m_s)
    return ae + "velocity_max: " + num(e.velocity_max_m_s) + " m/s, this vehicle's envelope is " + num(ea.velocity_max_m_s) + " m/s";
  if (!(e.yaw_rate_max_rad_s > 0) || e.yaw_rate_max_rad_s > ea.yaw_rate_max_rad_s)
    return ae + "yaw_rate_max: " + num(e.yaw_rate_max_rad_s) + " rad/s, this vehicle's envelope is " + num(ea.yaw_rate_max_rad_s) + " rad/s";
  if (!(e.angle_max_rad > 0) || e.angle_max_rad > ea.angle_max_rad)
    return ae + "angle_max: " + num(e.angle_max_rad) + " rad, this vehicle's envelope is " + num(ea.angle_max_rad) + " rad";

  for (std::size_t k = 0; k < v.subsystems.size(); ++k) {
    const SubsystemGains& s = v.subsystems[k];
    const AirframeSubsystem* f = a.subsystem(s.key);
    const std::string sk = at + "/subsystems/" + std::to_string(k);
    if (!f) return sk + "/key: no such subsystem on this vehicle";
    const Eigen::MatrixXd Acl = f->A + f->B * s.F;  // the onboard model, not the set's copy
    const double inner = max_real_eigenvalue(Acl);
    if (!(inner < 0)) return sk + "/F: A + B F of this vehicle's model is not Hurwitz (largest real part " + num(inner) + ")";
    const Eigen::MatrixXd DC = f->C * Acl.partialPivLu().solve(f->B);
    const Eigen::MatrixXd G = -DC.fullPivLu().inverse();
    if (!G.allFinite() || (G - s.G).cwiseAbs().maxCoeff() > 1e-6 * std::max(1.0, G.cwiseAbs().maxCoeff()))
      return sk + "/G: not the feedforward of this F on this vehicle's model, -(C (A + B F)^-1 B)^-1 (largest difference " +
             num((G - s.G).cwiseAbs().maxCoeff()) + ")";
    if (s.K_p.size() != f->C.rows() || !(s.K_p.minCoeff() > 0)) return sk + "/K_p: every outer-loop gain must be positive";
    if (s.K_p.maxCoeff() > a.limits.outer_loop_gain_max_1_s)
      return sk + "/K_p: " + num(s.K_p.maxCoeff()) + " 1/s, above this vehicle's outer-loop gain limit " + num(a.limits.outer_loop_gain_max_1_s) + " 1/s";
    // The outer loop as flown in pc mode: v_ref = K_p (r - p), p' = C x.
    const Eigen::Index n = Acl.rows(), p = f->C.rows();
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + p, n + p);
    M.topLeftCorner(n, n) = Acl;
    M.topRightCorner(n, p) = -f->B * s.G * s.K_p.asDiagonal();
    M.bottomLeftCorner(p, n) = f->C;
    const double outer = max_real_eigenvalue(M);
    if (!(outer < 0)) return sk + "/K_p: the outer loop with these gains is unstable on this vehicle's model (largest real part " + num(outer) + ")";
    if (outer > -1 / a.limits.outer_loop_time_constant_max_s)
      return sk + "/K_p: the outer loop's slowest pole (" + num(outer) + " 1/s) is slower than this vehicle allows (time constant at most " +
             num(a.limits.outer_loop_time_constant_max_s) + " s)";
    // The small-gain box (2.23) around the set's k_c, recomputed on this vehicle's model: K_p must lie
    // inside it unless the set was exported with the explicit override (then the eigenvalues above decide).
    if (!s.kp_override) {
      if (!(s.k_p_nominal > 0)) return sk + "/k_p_nominal: a set without the override must state the centre of its ||G22|| box";
      const SmallGainBox box = small_gain_box(Acl, f->B, f->C, s.G, s.k_p_nominal);
      if (!box.nominal_stable)
        return sk + "/k_p_nominal: the loop closed with " + num(s.k_p_nominal) + " I is not stable on this vehicle's model, so the ||G22|| box does not apply";
      const double deviation = (s.K_p.array() - s.k_p_nominal).abs().maxCoeff();
      if (!(deviation < box.radius))
        return sk + "/K_p: ||K_p - " + num(s.k_p_nominal) + " I|| = " + num(deviation) + ", outside the ||G22|| box 1/||G22|| = " + num(box.radius) +
               " on this vehicle's model (eq. 2.23; only a set exported with --override-kp-box may fly outside it)";
    }
  }

  const CoordinationParameters& c = v.coordination;
  const std::string ac = at + "/coordination/";
  const double vmax = e.velocity_max_m_s;
  const std::pair<const char*, double> speeds[] = {{"ascend_rate", c.ascend_rate_m_s}, {"descend_rate", c.descend_rate_m_s},
                                                   {"zigzag_speed", c.zigzag_speed_m_s}, {"circle_speed", c.circle_speed_m_s},
                                                   {"velocity_command", c.velocity_command_m_s.cwiseAbs().maxCoeff()}};
  for (const auto& [name, x] : speeds)
    if (!(x >= 0) || x > vmax) return ac + name + ": " + num(x) + " m/s, beyond the envelope's " + num(vmax) + " m/s";
  if (!(c.circle_radius_m > 0) || !(c.position_capture_m > 0) || !(c.zigzag_leg_m > 0) || !(c.zigzag_width_m >= 0))
    return ac + "circle_radius, position_capture, zigzag_leg: must be positive";
  if (c.hold_axes) {
    // The held axes' loops closed alone (position_hold.hpp), on this vehicle's model.
    if ((c.hold_axes & kHoldPosition) && !(c.hold_band_m > 0)) return ac + "hold_band: must be positive";
    if (c.hold_axes & kHoldHeading) {
      if (!(c.hold_heading_band_rad > 0)) return ac + "hold_heading_band: must be positive";
      const double yaw = heading_hold_yaw_rate_demand(v.subsystems, c.hold_axes, c.hold_heading_band_rad);
      if (!(yaw < e.yaw_rate_max_rad_s))
        return ac + "hold_heading_band: " + num(c.hold_heading_band_rad) + " rad of heading hold demands up to " + num(yaw) +
               " rad/s of yaw rate, not below the envelope's " + num(e.yaw_rate_max_rad_s) + " rad/s";
    }
    for (std::size_t k = 0; k < v.subsystems.size(); ++k) {
      const SubsystemGains& s = v.subsystems[k];
      const std::vector<Eigen::Index> held = held_outputs(s, c.hold_axes);
      if (held.empty()) continue;
      const AirframeSubsystem* f = a.subsystem(s.key);  // present: checked above
      const Eigen::MatrixXd M = position_hold_loop(f->A + f->B * s.F, f->B, s.G, f->C, s.K_p, held);
      const double hold = M.size() ? max_real_eigenvalue(M) : std::numeric_limits<double>::quiet_NaN();
      if (!(hold < 0))
        return ac + "hold_axes: the position-hold loop of " + s.key + " is not stable on this vehicle's model (largest real part " + num(hold) + ")";
    }
    const FormationGains* f = v.formation ? &*v.formation : nullptr;
    const double speed = velocity_mode_speed(c, f ? depth * formation_bound_speed(f->v_max_m_s, f->bound_kind == "box", f->dim) : 0);
    const HoldDemand d = (c.hold_axes & kHoldPosition) ? position_hold_demand(v.subsystems, c.hold_axes, c.hold_band_m, speed) : HoldDemand{};
    const bool demand_within = d.horizontal_m_s < vmax && d.vertical_m_s < vmax;
    if (!demand_within)
      return ac + "hold_band: " + num(c.hold_band_m) + " m of hold on " + num(speed) + " m/s of command demands up to " +
             num(std::max(d.horizontal_m_s, d.vertical_m_s)) + " m/s on a body axis, not below the envelope's " + num(vmax) + " m/s";
    if (c.emergency_hold_band_m > 0) {  // Emergency commands zero velocity: the band's demand alone
      const HoldDemand de = position_hold_demand(v.subsystems, c.hold_axes, c.emergency_hold_band_m, 0);
      if (!(de.horizontal_m_s < vmax && de.vertical_m_s < vmax))
        return ac + "emergency_hold_band: " + num(c.emergency_hold_band_m) + " m of hold demands up to " +
               num(std::max(de.horizontal_m_s, de.vertical_m_s)) + " m/s on a body axis, not below the envelope's " + num(vmax) + " m/s";
    }
  }

  if (v.formation) {
    const FormationGains& f = *v.formation;
    const OnboardLimits& l = a.limits;
    const std::string af = at + "/formation/";
    if (!(f.v_max_m_s > 0) || f.v_max_m_s > vmax)
      return af + "velocity_bound: " + num(f.v_max_m_s) + " m/s, beyond the envelope's " + num(vmax) + " m/s";
    for (std::size_t i = 0; i < f.values.size(); i += static_cast<std::size_t>(f.dim)) {
      double norm2 = 0, worst = 0;
      for (int d = 0; d < f.dim; ++d) norm2 += f.values[i + static_cast<std::size_t>(d)] * f.values[i + static_cast<std::size_t>(d)],
                                         worst = std::max(worst, std::abs(f.values[i + static_cast<std::size_t>(d)]));
      const double size = f.bound_kind == "box" ? worst : std::sqrt(norm2);
      if (!(size <= f.v_max_m_s * (1 + 1e-9)))
        return af + "vertex_table: a vertex value of " + num(size) + " m/s, beyond the velocity bound " + num(f.v_max_m_s) + " m/s";
    }
    if (std::string r = judge_cell_conditions(f, af); !r.empty()) return r;
    // The formation command (the reference's velocity plus the field; in a chain the reference's own field
    // adds in, depth times) is a ground-frame velocity: below velocity_max in norm keeps every body axis below it.
    const double command = velocity_mode_speed(v.coordination, depth * formation_bound_speed(f.v_max_m_s, f.bound_kind == "box", f.dim));
    if (!(command < vmax))
      return af + "velocity_bound: a follower " + std::to_string(depth) + " deep in its chain commands up to " + num(command) +
             " m/s (the leader's fastest coordination speed plus " + std::to_string(depth) + " x the bound), not below the envelope's " + num(vmax) + " m/s";
    const double offset = f.desired_offset_m.norm();
    if (!(offset >= l.formation_offset_min_m) || offset > l.formation_offset_max_m)
      return af + "desired_offset: " + num(offset) + " m from " + (f.reference == kLeaderReference ? std::string("the leader") : "its reference \"" + f.reference + "\"") +
             ", this vehicle allows " + num(l.formation_offset_min_m) + " to " +
             num(l.formation_offset_max_m) + " m";
    if (!(f.tau_d_s >= l.detection_delay_min_s) || f.tau_d_s > l.detection_delay_max_s)
      return af + "tau_d: " + num(f.tau_d_s) + " s, this vehicle allows " + num(l.detection_delay_min_s) + " to " + num(l.detection_delay_max_s) + " s";
    if (!(f.detection_band_m <= l.detection_band_max_m))
      return af + "detection_band: " + num(f.detection_band_m) + " m, this vehicle allows at most " + num(l.detection_band_max_m) + " m";
    if (!(f.smoothing_s >= l.smoothing_min_s) || f.smoothing_s > l.smoothing_max_s)
      return af + "smoothing_time: " + num(f.smoothing_s) + " s, this vehicle allows " + num(l.smoothing_min_s) + " to " + num(l.smoothing_max_s) + " s";
  }
  return "";
}

}  // namespace

std::string judge_gain_set(const GainSet& g, const Airframe& a) {
  for (std::size_t i = 0; i < g.vehicles.size(); ++i)
    if (std::string e = judge_vehicle(g.vehicles[i], a, "/content/vehicles/" + std::to_string(i), chain_depth(g, g.vehicles[i])); !e.empty()) return e;
  // The validation the set carries must be the export's: every check it always makes, each passed.
  for (const VehicleGains& v : g.vehicles)
    for (const std::string& want : required_checks(v)) {
      const auto it = std::find_if(g.validation.begin(), g.validation.end(), [&](const ValidationItem& c) { return c.check == want; });
      if (it == g.validation.end()) return "/content/validation: the check \"" + want + "\" is missing";
      if (!it->passed) return "/content/validation: the check \"" + want + "\" did not pass";
    }
  for (std::size_t i = 0; i < g.validation.size(); ++i)
    if (!g.validation[i].passed) return "/content/validation/" + std::to_string(i) + ": \"" + g.validation[i].check + "\" did not pass";
  return "";
}

}  // namespace hfc::flight
