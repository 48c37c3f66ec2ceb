#include "design/formation_design.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "design/json_io.hpp"
#include "synthesis/formation/acceleration_bound.hpp"
#include "synthesis/state_space.hpp"

namespace hfc {

using namespace formation;

namespace {
std::string cell_name(const CellIndex& c) {
  return "R_{" + std::to_string(c.ring) + "," + std::to_string(c.sector) + "}";
}
int integer(const io::json& v, const io::Where& at) {
  const double d = io::number(v, at);
  if (d != std::floor(d)) at.fail("expected an integer, got " + v.dump());
  if (!(std::abs(d) <= 1e9)) at.fail("expected an integer of at most 1e9 in size, got " + v.dump());
  return static_cast<int>(d);
}
}  // namespace

formation::FormationShape read_formation_shape(const io::json& sh, const io::Where& sw, int followers) {
  io::only_keys(sh, sw, {"kind", "followers", "spacing_m", "heading_rad"});
  formation::FormationShape shape;
  try {
    shape.kind = formation::parse_shape_kind(io::string(io::member(sh, sw, "kind"), sw / "kind"));
  } catch (const std::invalid_argument& e) {
    (sw / "kind").fail(e.what());
  }
  if (followers < 1 || sh.contains("followers")) {
    const double n = io::number(io::member(sh, sw, "followers"), sw / "followers");
    if (n != std::floor(n) || n < 1 || n > 64) (sw / "followers").fail("an integer in 1..64");
    if (followers >= 1 && n != followers)
      (sw / "followers").fail(std::to_string(static_cast<int>(n)) + " followers, but " + std::to_string(followers) + " are declared");
    shape.followers = static_cast<int>(n);
  } else {
    shape.followers = followers;
  }
  shape.spacing_m = io::positive_number(io::member(sh, sw, "spacing_m"), sw / "spacing_m");
  if (sh.contains("heading_rad")) shape.heading_rad = io::number(sh["heading_rad"], sw / "heading_rad");
  return shape;
}

PartitionCounts read_partition(const io::json& p, const io::Where& pw, FormationSpec& s) {
  io::only_keys(p, pw, {"kind", "R_m_m", "n_r", "n_theta", "n_phi", "count_convention"});
  const std::string pkind = io::string(io::member(p, pw, "kind"), pw / "kind");
  if (pkind != "polar" && pkind != "spherical") (pw / "kind").fail("must be \"polar\" or \"spherical\"");
  s.spherical = pkind == "spherical";
  s.R_m = io::number(io::member(p, pw, "R_m_m"), pw / "R_m_m");
  s.n_r = integer(io::member(p, pw, "n_r"), pw / "n_r");
  s.n_theta = integer(io::member(p, pw, "n_theta"), pw / "n_theta");
  if (s.spherical) s.n_phi = integer(io::member(p, pw, "n_phi"), pw / "n_phi");
  long rings = 0, sectors = 0, cells = 0;
  try {
    s.convention = parse_count_convention(io::string(io::member(p, pw, "count_convention"), pw / "count_convention"));
    if (s.spherical) {
      const SphericalPartition q(s.R_m, s.n_r, s.n_theta, s.n_phi, s.convention);  // validates
      rings = q.rings(), sectors = q.sectors(), cells = q.cell_count();
    } else {
      const PolarPartition q(s.R_m, s.n_r, s.n_theta, s.convention);
      rings = q.rings(), sectors = q.sectors(), cells = q.cell_count();
    }
  } catch (const std::invalid_argument& e) {
    pw.fail(e.what());
  }
  // Limits checked before any work (docs/formation.md "Limits"): what the design
  // can finish in minutes and the DES model can name.
  if (sectors < 3)
    (pw / "n_theta").fail("at least 3 sectors: with 2, a cell meets the same neighbour across both of its sector edges, and the "
                          "DES model's detection events between them would coincide");
  if (cells > kMaxFormationCells)
    pw.fail(std::to_string(cells) + " cells, more than the " + std::to_string(kMaxFormationCells) + " a design handles");
  return {rings, sectors, cells};
}

FormationSpec load_formation_spec(const std::string& file) {
  const io::json j = io::read_json_file(file);
  const io::Where root{file, ""};
  io::only_keys(j, root, {"schema", "description", "partition", "velocity_bound", "acceleration_bound", "turn_rate_bound", "solver",
                          "secondary_slack", "required_labels", "simulation"});
  if (io::string(io::member(j, root, "schema"), root / "schema") != "hfc.formation_spec/1")
    (root / "schema").fail("unsupported schema (this build reads hfc.formation_spec/1)");
  FormationSpec s;
  s.file = file;
  const auto [rings, sectors, cells] = read_partition(io::member(j, root, "partition"), root / "partition", s);
  const io::Where bw = root / "velocity_bound";
  const io::json& b = io::member(j, root, "velocity_bound");
  io::only_keys(b, bw, {"kind", "v_max_m_s"});
  const std::string kind = io::string(io::member(b, bw, "kind"), bw / "kind");
  if (kind != "ball" && kind != "box") (bw / "kind").fail("must be \"ball\" or \"box\"");
  s.bound.kind = kind == "ball" ? VelocityBound::Kind::Ball : VelocityBound::Kind::Box;
  s.bound.v_max = io::positive_number(io::member(b, bw, "v_max_m_s"), bw / "v_max_m_s");
  if (j.contains("acceleration_bound")) {
    const io::Where aw = root / "acceleration_bound";
    const io::json& a = j["acceleration_bound"];
    io::only_keys(a, aw, {"a_max_m_s2"});
    s.acceleration_bound_m_s2 = io::positive_number(io::member(a, aw, "a_max_m_s2"), aw / "a_max_m_s2");
    if (s.acceleration_bound_m_s2 > kMaxAccelerationBound)
      (aw / "a_max_m_s2").fail("at most " + std::to_string(static_cast<int>(kMaxAccelerationBound)) + " m/s^2 (a helicopter's command, not a unit slip)");
    s.options.acceleration_max_m_s2 = s.acceleration_bound_m_s2;
  }
  if (j.contains("turn_rate_bound")) {
    const io::Where tw = root / "turn_rate_bound";
    const io::json& tr = j["turn_rate_bound"];
    io::only_keys(tr, tw, {"omega_max_rad_s", "leader_speed_min_m_s"});
    s.turn_rate_max_rad_s = io::positive_number(io::member(tr, tw, "omega_max_rad_s"), tw / "omega_max_rad_s");
    if (s.turn_rate_max_rad_s > kMaxTurnRateBound)
      (tw / "omega_max_rad_s").fail("at most " + std::to_string(static_cast<int>(kMaxTurnRateBound)) + " rad/s");
    s.leader_speed_min_m_s = io::positive_number(io::member(tr, tw, "leader_speed_min_m_s"), tw / "leader_speed_min_m_s");
    // The largest horizontal relative speed (a 3-D box's horizontal part is a 2-D box): in 3-D the
    // turn rate is the heading rate of the horizontal ground velocity, the leader's speed its horizontal speed.
    const double largest = s.bound.kind == VelocityBound::Kind::Ball ? s.bound.v_max : std::sqrt(2.0) * s.bound.v_max;
    if (!(s.leader_speed_min_m_s > largest))
      (tw / "leader_speed_min_m_s").fail("must exceed the largest relative speed " + io::json(largest).dump() +
                                         " m/s the velocity bound allows: slower, the follower's ground speed can vanish and its turn rate has no bound");
    s.turn_rate_acceleration_m_s2 = acceleration_for_turn_rate(s.turn_rate_max_rad_s, s.leader_speed_min_m_s, largest);
    s.options.acceleration_max_m_s2 =
        s.options.acceleration_max_m_s2 > 0 ? std::min(s.options.acceleration_max_m_s2, s.turn_rate_acceleration_m_s2) : s.turn_rate_acceleration_m_s2;
  }
  const std::string solver = io::string(io::member(j, root, "solver"), root / "solver");
  if (solver != "ipopt" && solver != "nlopt") (root / "solver").fail("must be \"ipopt\" or \"nlopt\"");
  s.options.solver = solver == "ipopt" ? Solver::Ipopt : Solver::NLopt;
  s.options.secondary_slack = io::number(io::member(j, root, "secondary_slack"), root / "secondary_slack");
  if (!(s.options.secondary_slack >= 0 && s.options.secondary_slack < 1))
    (root / "secondary_slack").fail("must lie in [0, 1)");
  const io::Where rw = root / "required_labels";
  const io::json& req = io::member(j, root, "required_labels");
  if (!req.is_array()) rw.fail("expected an array of {label, rings}");
  for (std::size_t k = 0; k < req.size(); ++k) {
    io::only_keys(req[k], rw / k, {"label", "rings"});
    const std::string name = io::string(io::member(req[k], rw / k, "label"), rw / k / "label");
    bool known = parse_label(name).has_value();
    for (Label3 l : kAllLabels3) known = known || (s.spherical && to_string(l) == name);
    if (!known)
      (rw / k / "label").fail("unknown label \"" + name + "\" (known: C0, Cr+, Cr-, Ctheta+, Ctheta-" +
                              std::string(s.spherical ? ", Cphi+, Cphi-" : "") + ")");
    std::vector<int> rings;
    if (req[k].contains("rings")) {
      const Eigen::VectorXd r = io::vector(req[k]["rings"], rw / k / "rings");
      for (Eigen::Index q = 0; q < r.size(); ++q) rings.push_back(static_cast<int>(r[q]));
    }
    s.required.emplace_back(name, rings);
  }
  const io::Where sw = root / "simulation";
  const io::json& sim = io::member(j, root, "simulation");
  io::only_keys(sim, sw, {"samples_per_axis", "dt_s"});
  s.simulation.samples_per_axis = integer(io::member(sim, sw, "samples_per_axis"), sw / "samples_per_axis");
  if (s.simulation.samples_per_axis < 1 || s.simulation.samples_per_axis > kMaxSamplesPerAxis)
    (sw / "samples_per_axis").fail("must lie in 1.." + std::to_string(kMaxSamplesPerAxis));
  const double starts = std::pow(static_cast<double>(s.simulation.samples_per_axis), s.spherical ? 3 : 2) * static_cast<double>(cells);
  if (starts > kMaxSimulationStarts)
    (sw / "samples_per_axis").fail(io::json(starts).dump() + " simulated starting points (samples_per_axis^dim x cells), more than " +
                                   std::to_string(static_cast<long>(kMaxSimulationStarts)));
  s.simulation.dt_s = io::positive_number(io::member(sim, sw, "dt_s"), sw / "dt_s");
  // Each start is followed for 20 cell-crossing times: a step far below the crossing time only burns time.
  const double crossing_s = (s.R_m / static_cast<double>(rings)) / s.bound.v_max;
  if (!(s.simulation.dt_s >= 1e-3 * crossing_s) || s.simulation.dt_s > 0.5 * crossing_s)
    (sw / "dt_s").fail("must lie in [1e-3, 0.5] x the ring-crossing time " + io::json(crossing_s).dump() + " s, got " + io::json(s.simulation.dt_s).dump());
  return s;
}

namespace {

void run_3d(const FormationSpec& spec, FormationReport& r) {
  const SphericalPartition p(spec.R_m, spec.n_r, spec.n_theta, spec.n_phi, spec.convention);
  r.table3 = optimise_vertex_table_3d(p, spec.bound, spec.options);
  // The optimiser's bound judged again, beside the rate sampled from the field: an entry that fails is not flown.
  r.accelerations3 = validate_accelerations_3d(*r.table3);
  for (const AccelerationVerdict3& v : r.accelerations3)
    if (!v.holds)
      for (CellLabelEntry3& e : r.table3->entries)
        if (e.cell == v.cell && e.label == v.label) e.feasible = false, e.reason = v.reason;
  auto required = [&](const CellLabelEntry3& e) {
    for (const auto& [name, rings] : spec.required)
      if (to_string(e.label) == name && (rings.empty() || std::find(rings.begin(), rings.end(), e.cell.ring) != rings.end())) return true;
    return false;
  };
  // The labels the supervisor needs are simulated in every cell; the others in
  // sector 1 (their other sectors are exact rotations for a ball bound), which
  // keeps the 20 000-entry table's check to seconds.
  for (const auto& e : r.table3->entries) {
    if (required(e) && !e.feasible) throw DesignError(spec.file + ": required label infeasible: " + e.reason);
    if (!e.feasible || (!required(e) && e.cell.sector != 1)) continue;
    r.simulations3.push_back(simulate_entry_3d(p, spec.bound, e, spec.simulation));
    if (required(e) && !r.simulations3.back().ok())
      throw DesignError(spec.file + ": fails the simulation check: " + r.simulations3.back().first_failure);
  }
  r.continuity3 = optimise_jointly_3d(p, spec.bound, spec.options, [](const SphericalCellIndex& c) {
    return c.ring == 1 ? Label3::C0 : Label3::CrMinus;
  });
}

}  // namespace

FormationReport run_formation_design(const FormationSpec& spec) {
  FormationReport r;
  r.spec = spec;
  if (spec.spherical) {
    run_3d(spec, r);
    return r;
  }
  const PolarPartition p(spec.R_m, spec.n_r, spec.n_theta, spec.convention);
  r.table = optimise_vertex_table(p, spec.bound, spec.options);
  r.verdicts = validate_vertex_table(*r.table);
  for (std::size_t k = 0; k < r.table->entries.size(); ++k)
    if (r.verdicts[k].holds) r.simulations.push_back(simulate_entry(p, spec.bound, r.table->entries[k], spec.simulation));
  r.continuity = optimise_jointly(p, spec.bound, spec.options, [](const CellIndex& c) {
    return c.ring == 1 ? ControlLabel::C0 : ControlLabel::CrMinus;
  });
  for (const auto& [name, rings] : spec.required) {
    const auto label = parse_label(name);
    for (int i = 1; i <= p.rings(); ++i) {
      if (!rings.empty() && std::find(rings.begin(), rings.end(), i) == rings.end()) continue;
      for (int j = 1; j <= p.sectors(); ++j) {
        const CellIndex c{i, j};
        if (!label_allowed(p, c, *label)) {
          if (!rings.empty())
            throw DesignError(spec.file + ": required label " + name + " in " + cell_name(c) +
                              ": not allowed by the plant (alpha)");
          continue;
        }
        const CellLabelEntry& e = r.table->at(c, *label);
        if (!e.feasible) throw DesignError(spec.file + ": required label infeasible: " + e.reason);
        const LabelVerdict& v = r.verdicts[static_cast<std::size_t>(&e - r.table->entries.data())];
        if (!v.holds) throw DesignError(spec.file + ": required label fails validation: " + v.reason);
        const auto it = std::find_if(r.simulations.begin(), r.simulations.end(),
                                     [&](const SimulationCheck& s) { return s.cell == c && s.label == *label; });
        if (it == r.simulations.end() || !it->ok())
          throw DesignError(spec.file + ": " + cell_name(c) + " " + name + " fails the simulation check: " +
                            (it == r.simulations.end() ? std::string("not simulated") : it->first_failure));
      }
    }
  }
  return r;
}

namespace {

template <class Check>
io::json simulation_summary(const std::vector<Check>& checks) {
  std::map<std::string, std::tuple<int, int, double, double, int>> per_label;  // samples, passed, worst, sum mean, n
  for (const auto& s : checks) {
    auto& [samples, passed, worst, mean_sum, n] = per_label[to_string(s.label)];
    samples += s.samples;
    passed += s.passed;
    worst = std::max(worst, s.worst_exit_time_s);
    mean_sum += s.mean_exit_time_s;
    ++n;
  }
  io::json sims = io::json::object();
  for (const auto& [label, v] : per_label) {
    const auto& [samples, passed, worst, mean_sum, n] = v;
    sims[label] = {{"cells", n}, {"samples", samples}, {"passed", passed}, {"worst_exit_time_s", worst},
                   {"mean_exit_time_s", n ? mean_sum / n : 0.0}};
  }
  return sims;
}

io::json bound_json(const FormationSpec& s) {
  return {{"kind", s.bound.kind == VelocityBound::Kind::Ball ? "ball" : "box"}, {"v_max_m_s", s.bound.v_max}};
}

// One table row: the cell's indices come in `row`; vertex values (m/s, all
// components) and margins when feasible, else the reason.
template <class Entry>
io::json entry_json(const Entry& e, io::json row) {
  row["label"] = to_string(e.label);
  row["feasible"] = e.feasible;
  if (!e.feasible) {
    row["reason"] = e.reason;
    return row;
  }
  io::json u = io::json::array();
  for (const auto& v : e.u) u.push_back(std::vector<double>(v.data(), v.data() + v.size()));
  row["u_m_s"] = u;
  row["vertex_margin"] = e.vertex_margin;
  row["margin"] = e.margin;
  return row;
}

io::json acceleration_json(const FormationReport& r) {
  const WorstAcceleration w = worst_acceleration(r);
  const FormationSpec& s = r.spec;
  const double a_max = s.options.acceleration_max_m_s2;
  io::json j = {{"a_max_m_s2", a_max > 0 ? io::json(a_max) : io::json(nullptr)},
                {"spec_a_max_m_s2", s.acceleration_bound_m_s2 > 0 ? io::json(s.acceleration_bound_m_s2) : io::json(nullptr)},
                {"worst_bound_m_s2", w.bound},
                {"worst_sampled_m_s2", a_max > 0 ? io::json(w.sampled) : io::json(nullptr)},
                {"turn_rate", nullptr}};
  if (s.turn_rate_max_rad_s > 0)
    j["turn_rate"] = {{"omega_max_rad_s", s.turn_rate_max_rad_s},
                      {"leader_speed_min_m_s", s.leader_speed_min_m_s},
                      {"implied_a_max_m_s2", s.turn_rate_acceleration_m_s2},
                      {"worst_turn_rate_rad_s", w.bound * s.turn_rate_max_rad_s / s.turn_rate_acceleration_m_s2}};
  return j;
}

io::json to_json_3d(const FormationReport& r) {
  io::json j;
  j["schema"] = "hfc.vertex_table/1";
  j["spec"] = r.spec.file;
  const SphericalPartition& p = r.table3->partition;
  j["partition"] = {{"kind", "spherical"}, {"R_m_m", p.horizon_radius()}, {"n_r", r.spec.n_r},
                    {"n_theta", r.spec.n_theta}, {"n_phi", r.spec.n_phi},
                    {"count_convention", r.spec.convention == CountConvention::Cells ? "cells" : "curves"},
                    {"rings", p.rings()}, {"sectors", p.sectors()}, {"cones", p.cones()}};
  j["velocity_bound"] = bound_json(r.spec);
  j["solver"] = to_string(r.spec.options.solver);
  io::json entries = io::json::array();
  std::size_t k = 0;  // accelerations3 follows the entries' order
  for (const auto& e : r.table3->entries) {
    io::json row = entry_json(e, {{"ring", e.cell.ring}, {"sector", e.cell.sector}, {"cone", e.cell.cone}});
    if (k < r.accelerations3.size() && r.accelerations3[k].cell == e.cell && r.accelerations3[k].label == e.label) {
      if (e.feasible) row["acceleration_m_s2"] = {{"bound", r.accelerations3[k].bound_m_s2}, {"sampled", r.accelerations3[k].sampled_m_s2}};
      ++k;
    }
    entries.push_back(std::move(row));
  }
  j["entries"] = entries;
  j["simulation_check"] = simulation_summary(r.simulations3);
  if (r.spec.options.acceleration_max_m_s2 > 0) j["acceleration_bound"] = acceleration_json(r);
  if (r.continuity3) {
    io::json bad = io::json::array();
    for (const auto& v : r.continuity3->vertices)
      if (!v.feasible) bad.push_back({{"position_m", io::to_json(Eigen::VectorXd(v.position))}, {"best_joint_margin", v.margin}});
    j["continuity"] = {{"pattern", "C0 in ring 1, Cr- elsewhere"},
                       {"vertices", r.continuity3->vertices.size()},
                       {"continuous_at", r.continuity3->vertices.size() - r.continuity3->infeasible},
                       {"not_continuous_at", bad}};
  }
  return j;
}

}  // namespace

WorstAcceleration worst_acceleration(const FormationReport& r) {
  WorstAcceleration w;
  for (const LabelVerdict& v : r.verdicts)
    if (v.holds) w.bound = std::max(w.bound, v.acceleration_bound_m_s2), w.sampled = std::max(w.sampled, v.sampled_acceleration_m_s2), ++w.judged;
  for (const AccelerationVerdict3& v : r.accelerations3)
    if (v.holds) w.bound = std::max(w.bound, v.bound_m_s2), w.sampled = std::max(w.sampled, v.sampled_m_s2), ++w.judged;
  return w;
}

nlohmann::json to_json(const FormationReport& r) {
  if (r.table3) return to_json_3d(r);
  io::json j;
  j["schema"] = "hfc.vertex_table/1";
  j["spec"] = r.spec.file;
  const PolarPartition& p = r.table->partition;
  j["partition"] = {{"kind", "polar"}, {"R_m_m", p.horizon_radius()}, {"n_r", r.spec.n_r}, {"n_theta", r.spec.n_theta},
                    {"count_convention", r.spec.convention == CountConvention::Cells ? "cells" : "curves"},
                    {"rings", p.rings()}, {"sectors", p.sectors()}};
  j["velocity_bound"] = bound_json(r.spec);
  j["solver"] = to_string(r.spec.options.solver);
  io::json entries = io::json::array();
  for (std::size_t k = 0; k < r.table->entries.size(); ++k) {
    const CellLabelEntry& e = r.table->entries[k];
    io::json row = entry_json(e, {{"ring", e.cell.ring}, {"sector", e.cell.sector}, {"holds", r.verdicts[k].holds}});
    if (r.verdicts[k].holds) {
      row["acceleration_m_s2"] = {{"bound", r.verdicts[k].acceleration_bound_m_s2}};
      if (r.spec.options.acceleration_max_m_s2 > 0) row["acceleration_m_s2"]["sampled"] = r.verdicts[k].sampled_acceleration_m_s2;
    }
    entries.push_back(std::move(row));
  }
  j["entries"] = entries;
  j["acceleration_bound"] = acceleration_json(r);
  j["simulation_check"] = simulation_summary(r.simulations);
  if (r.continuity) {
    io::json bad = io::json::array();
    for (const auto& v : r.continuity->vertices)
      if (!v.feasible) bad.push_back({{"ring_curve", v.ring_curve}, {"ray", v.ray}, {"best_joint_margin", v.margin}});
    j["continuity"] = {{"pattern", "C0 in ring 1, Cr- elsewhere"},
                       {"vertices", r.continuity->vertices.size()},
                       {"continuous_at", r.continuity->vertices.size() - r.continuity->infeasible},
                       {"not_continuous_at", bad}};
  }
  return j;
}

namespace {
// The in-cell command rate, and the turn rate it implies, without the line's end.
void acceleration_line(std::ostream& o, const FormationReport& r) {
  const WorstAcceleration w = worst_acceleration(r);
  o << "  in-cell command rate along the motion: at most " << w.bound << " m/s^2";
  if (r.spec.options.acceleration_max_m_s2 > 0)
    o << " (largest sampled " << w.sampled << " m/s^2), designed to at most " << r.spec.options.acceleration_max_m_s2 << " m/s^2";
  if (r.spec.turn_rate_max_rad_s > 0)
    o << "; turn rate at most " << w.bound * r.spec.turn_rate_max_rad_s / r.spec.turn_rate_acceleration_m_s2 << " rad/s (bound "
      << r.spec.turn_rate_max_rad_s << " rad/s) with the leader at " << r.spec.leader_speed_min_m_s << " m/s or faster"
      << (r.table3 ? " horizontally" : "");
}

void continuity_line(std::ostream& o, std::size_t vertices, int infeasible) {
  o << "  continuity for the pattern C0 (ring 1) / Cr- (elsewhere): one value possible at " << vertices - static_cast<std::size_t>(infeasible)
    << " of " << vertices << " vertices (elsewhere the Theorem 9 blend is needed)\n";
}
}  // namespace

std::string to_text(const FormationReport& r) {
  std::ostringstream o;
  if (r.table3) {
    const SphericalPartition& p = r.table3->partition;
    o << "hfc formation vertex table\n  partition: spherical, R_m = " << p.horizon_radius() << " m, " << p.rings()
      << " rings x " << p.sectors() << " sectors x " << p.cones() << " cones\n";
    for (Label3 l : kAllLabels3) {
      int n = 0, feasible = 0, sims = 0, sims_ok = 0;
      double worst = 1e300;
      for (const auto& e : r.table3->entries)
        if (e.label == l) {
          ++n;
          if (e.feasible) ++feasible, worst = std::min(worst, e.margin);
        }
      for (const auto& s : r.simulations3)
        if (s.label == l) ++sims, sims_ok += s.ok();
      o << "  " << to_string(l) << ": " << feasible << "/" << n << " cells feasible (exact margins)";
      if (feasible) o << ", smallest margin " << worst;
      o << "; simulation " << sims_ok << "/" << sims << " cells pass" << (sims < feasible ? " (required cells all, the rest in sector 1: the others are its rotations)" : "") << "\n";
    }
    if (r.spec.options.acceleration_max_m_s2 > 0) {
      acceleration_line(o, r);
      o << " (entries over it scaled down)\n";
    }
    if (r.continuity3) continuity_line(o, r.continuity3->vertices.size(), r.continuity3->infeasible);
    return o.str();
  }
  const PolarPartition& p = r.table->partition;
  o << "hfc formation vertex table\n  partition: polar, R_m = " << p.horizon_radius() << " m, " << p.rings()
    << " rings x " << p.sectors() << " sectors (n_r = " << r.spec.n_r << ", n_theta = " << r.spec.n_theta << ", counted as "
    << (r.spec.convention == CountConvention::Cells ? "cells" : "curves") << ")\n  velocity bound: "
    << (r.spec.bound.kind == VelocityBound::Kind::Ball ? "ball" : "box") << " v_max = " << r.spec.bound.v_max
    << " m/s, solver " << to_string(r.spec.options.solver) << "\n";
  for (ControlLabel l : kAllLabels) {
    int n = 0, feasible = 0, sims_ok = 0, sims = 0;
    double worst_margin = 1e300, worst_exit = 0;
    for (std::size_t k = 0; k < r.table->entries.size(); ++k) {
      const auto& e = r.table->entries[k];
      if (e.label != l) continue;
      ++n;
      if (r.verdicts[k].holds) {
        ++feasible;
        worst_margin = std::min(worst_margin, r.verdicts[k].margin);
      }
    }
    for (const auto& s : r.simulations)
      if (s.label == l) {
        ++sims;
        sims_ok += s.ok();
        worst_exit = std::max(worst_exit, s.worst_exit_time_s);
      }
    o << "  " << to_string(l) << ": " << feasible << "/" << n << " cells feasible and validated";
    if (feasible) o << ", smallest margin " << worst_margin;
    o << "; simulation " << sims_ok << "/" << sims << " cells pass";
    if (exit_edge(l) && sims) o << ", worst exit time " << worst_exit << " s";
    o << "\n";
  }
  acceleration_line(o, r);
  o << "\n";
  if (r.continuity) continuity_line(o, r.continuity->vertices.size(), r.continuity->infeasible);
  return o.str();
}

}  // namespace hfc
