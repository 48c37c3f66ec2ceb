#include "design/gain_set_export.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "analysis/des_verification.hpp"
#include "analysis/gain_certificate.hpp"
#include "analysis/loops.hpp"
#include "analysis/switch_blends.hpp"
#include "analysis/reach_time.hpp"
#include "analysis/tuning_margin.hpp"
#include "common/packed_array.hpp"
#include "common/read_file.hpp"
#include "common/sha256.hpp"
#include "design/campaign.hpp"
#include "design/campaign_report.hpp"
#include "design/json_io.hpp"
#include "flight/gain_set_schema.hpp"
#include "flight/position_hold.hpp"
#include "flight/sil_scenario.hpp"
#include "synthesis/des/decision_table.hpp"

namespace hfc {

using io::json;
using io::Where;

namespace {

std::string figure(double x, int digits = 4) {
  std::ostringstream s;
  s.precision(digits);
  s << x;
  return s.str();
}

std::string file_sha256(const std::string& path) {
  const auto bytes = common::read_file(path);
  if (!bytes) throw DesignError(path + ": cannot read the file to hash it");
  return common::sha256_hex(*bytes);
}

json q(double value, const char* unit) { return {{"value", value}, {"unit", unit}}; }
json qm(const Eigen::MatrixXd& m, const std::string& unit) { return {{"value", io::to_json(m)}, {"unit", unit}}; }
json qv(const Eigen::VectorXd& v, const std::string& unit) { return {{"value", io::to_json(v)}, {"unit", unit}}; }

json signals(const std::vector<flight::NamedUnit>& s) {
  json a = json::array();
  for (const auto& x : s) {
    json j = {{"name", x.name}, {"unit", x.unit}};
    if (!x.role.empty()) j["role"] = x.role;
    a.push_back(std::move(j));
  }
  return a;
}

std::string now_utc() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// The plant region a closed-loop state lies in: "R(..)|S_F:..|S_C:.." -> the cell; detection elements -> -1.
int region_of(const std::string& state, const std::map<std::string, int>& cell_index) {
  const std::string plant = state.substr(0, state.find('|'));
  const auto it = cell_index.find(plant);
  return it == cell_index.end() ? -1 : it->second;
}

std::map<std::string, int> cell_index_of(const des::CellGraph& g) {
  std::map<std::string, int> m;
  for (std::size_t c = 0; c < g.names.size(); ++c) m[g.names[c]] = static_cast<int>(c);
  return m;
}

// The closed loop's initial states with the plant's (both are indexed by region).
std::vector<std::pair<int, int>> plant_coupling(const des::Automaton& plant, const des::Automaton& cl) {
  std::vector<std::pair<int, int>> u;
  for (int y = 0; y < cl.states(); ++y) {
    if (!cl.initial(y)) continue;
    const std::string& name = cl.state_name(y);
    if (const auto x = plant.state(name.substr(0, name.find('|')))) u.emplace_back(*x, y);
  }
  return u;
}

}  // namespace

flight::FormationGains formation_gains(const GainSetCandidate& c) {
  flight::FormationGains v;
  const FormationSpec& f = *c.formation_spec;
  v.spherical = f.spherical;
  v.R_m = f.R_m;
  v.n_r = f.n_r, v.n_theta = f.n_theta, v.n_phi = f.n_phi;
  v.convention = f.convention == formation::CountConvention::Cells ? "cells" : "curves";
  v.bound_kind = f.bound.kind == formation::VelocityBound::Kind::Ball ? "ball" : "box";
  v.v_max_m_s = f.bound.v_max;
  v.cells = static_cast<int>(c.cells.names.size());
  v.labels = c.cells.labels;
  const std::map<std::string, int> index = cell_index_of(c.cells);
  const auto L = v.labels.size();
  v.entry_of.assign(static_cast<std::size_t>(v.cells) * L, -1);
  auto label_index = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(v.labels.begin(), v.labels.end(), name) - v.labels.begin());
  };
  // Collect (slot, entry pointer) first, then number the entries in slot order.
  std::vector<std::pair<std::size_t, std::vector<double>>> rows;
  std::vector<double> margins_by_row;
  if (c.formation->table) {
    v.dim = 2, v.vertices = 4;
    const auto& t = *c.formation->table;
    for (std::size_t k = 0; k < t.entries.size(); ++k) {
      const auto& e = t.entries[k];
      if (!e.feasible || !c.formation->verdicts[k].holds) continue;
      std::vector<double> u;
      for (const auto& x : e.u) u.insert(u.end(), {x.x(), x.y()});
      rows.emplace_back(index.at(des::region_name(e.cell)) * L + label_index(formation::to_string(e.label)), std::move(u));
      margins_by_row.push_back(e.margin);
    }
  } else {
    v.dim = 3, v.vertices = 8;
    for (const auto& e : c.formation->table3->entries) {
      if (!e.feasible || !(e.margin > 0)) continue;
      std::vector<double> u;
      for (const auto& x : e.u) u.insert(u.end(), {x.x(), x.y(), x.z()});
      rows.emplace_back(index.at(des::region_name(e.cell)) * L + label_index(formation::to_string(e.label)), std::move(u));
      margins_by_row.push_back(e.margin);
    }
  }
  std::vector<std::size_t> order(rows.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return rows[a].first < rows[b].first; });
  for (std::size_t i : order) {
    v.entry_of[rows[i].first] = static_cast<int>(v.margin.size());
    v.values.insert(v.values.end(), rows[i].second.begin(), rows[i].second.end());
    v.margin.push_back(margins_by_row[i]);
  }
  return v;
}

GainSetSpec load_gain_set_spec(const std::string& file) {
  const json j = io::read_json_file(file);
  const Where root{file, ""};
  io::only_keys(j, root, {"schema", "description", "design", "formation", "vehicles", "coordination", "interface", "campaign"});
  if (io::string(io::member(j, root, "schema"), root / "schema") != "hfc.gain_set_spec/1")
    (root / "schema").fail("expected \"hfc.gain_set_spec/1\"");
  GainSetSpec s;
  s.file = file;
  s.design_spec_file = io::resolve_path(file, io::string(io::member(j, root, "design"), root / "design"));
  if (j.contains("formation")) s.formation_spec_file = io::resolve_path(file, io::string(j["formation"], root / "formation"));
  const Where vw = root / "vehicles";
  const json& vs = io::member(j, root, "vehicles");
  if (!vs.is_array() || vs.empty()) vw.fail("expected a non-empty array of {id, role}");
  if (vs.size() > flight::kMaxScenarioVehicles)  // what a scenario may fly (flight/sil_scenario.hpp)
    vw.fail(std::to_string(vs.size()) + " vehicles, more than the " + std::to_string(flight::kMaxScenarioVehicles) + " a set may carry");
  bool follower = false;
  for (std::size_t k = 0; k < vs.size(); ++k) {
    io::only_keys(vs[k], vw / k, {"id", "role"});
    GainSetSpec::Vehicle v{io::string(io::member(vs[k], vw / k, "id"), vw / k / "id"),
                           io::string(io::member(vs[k], vw / k, "role"), vw / k / "role")};
    if (v.role != "leader" && v.role != "follower") (vw / k / "role").fail("must be \"leader\" or \"follower\"");
    for (const auto& w : s.vehicles)
      if (w.id == v.id) (vw / k / "id").fail("duplicate vehicle id \"" + v.id + "\"");
    follower = follower || v.role == "follower";
    s.vehicles.push_back(v);
  }
  if (follower && s.formation_spec_file.empty()) (root / "formation").fail("a follower needs a formation spec");
  const Where cw = root / "coordination";
  const json& c = io::member(j, root, "coordination");
  io::only_keys(c, cw, {"provenance", "ascend_rate_m_s", "descend_rate_m_s", "zigzag_speed_m_s", "zigzag_leg_m", "zigzag_width_m",
                        "circle_radius_m", "circle_speed_m_s", "velocity_command_m_s", "position_capture_m", "position_hold"});
  auto& k = s.coordination;
  k.ascend_rate_m_s = io::positive_number(io::member(c, cw, "ascend_rate_m_s"), cw / "ascend_rate_m_s");
  k.descend_rate_m_s = io::positive_number(io::member(c, cw, "descend_rate_m_s"), cw / "descend_rate_m_s");
  k.zigzag_speed_m_s = io::positive_number(io::member(c, cw, "zigzag_speed_m_s"), cw / "zigzag_speed_m_s");
  k.zigzag_leg_m = io::positive_number(io::member(c, cw, "zigzag_leg_m"), cw / "zigzag_leg_m");
  k.zigzag_width_m = io::positive_number(io::member(c, cw, "zigzag_width_m"), cw / "zigzag_width_m");
  k.circle_radius_m = io::positive_number(io::member(c, cw, "circle_radius_m"), cw / "circle_radius_m");
  k.circle_speed_m_s = io::positive_number(io::member(c, cw, "circle_speed_m_s"), cw / "circle_speed_m_s");
  k.velocity_command_m_s = io::vector(io::member(c, cw, "velocity_command_m_s"), cw / "velocity_command_m_s", 3);
  k.position_capture_m = io::positive_number(io::member(c, cw, "position_capture_m"), cw / "position_capture_m");
  if (c.contains("position_hold")) {
    const Where hw = cw / "position_hold";
    const json& h = c["position_hold"];
    io::only_keys(h, hw, {"provenance", "axes", "band_m", "emergency_band_m", "heading_band_rad"});
    const std::string axes = io::string(io::member(h, hw, "axes"), hw / "axes");
    k.hold_axes = flight::parse_hold_axes(axes);
    if (!k.hold_axes) (hw / "axes").fail("\"" + axes + "\": expected the held axes in order, e.g. \"z\", \"xy\", \"xyz\" or \"xyzh\"");
    const bool position = k.hold_axes & flight::kHoldPosition, heading = k.hold_axes & flight::kHoldHeading;
    // Each band with its axes (as the loader reads the set): band_m for x, y, z; heading_band_rad for h.
    if (position) k.hold_band_m = io::positive_number(io::member(h, hw, "band_m"), hw / "band_m");
    else if (h.contains("band_m")) (hw / "band_m").fail("a position band without a held position axis");
    if (heading) k.hold_heading_band_rad = io::positive_number(io::member(h, hw, "heading_band_rad"), hw / "heading_band_rad");
    else if (h.contains("heading_band_rad")) (hw / "heading_band_rad").fail("a heading band without \"h\" in axes");
    if (h.contains("emergency_band_m")) {
      if (!position) (hw / "emergency_band_m").fail("an emergency band needs a held position axis");
      k.emergency_hold_band_m = io::positive_number(h["emergency_band_m"], hw / "emergency_band_m");
    }
  }
  const Where iw = root / "interface";
  const json& i = io::member(j, root, "interface");
  io::only_keys(i, iw, {"provenance", "tau_d_s", "smoothing_time_s", "desired_offset_m", "shape", "references", "detection_band", "max_time_to_ring1_s"});
  s.tau_d_s = io::positive_number(io::member(i, iw, "tau_d_s"), iw / "tau_d_s");
  if (i.contains("detection_band")) {
    const Where bw = iw / "detection_band";
    const json& b = i["detection_band"];
    io::only_keys(b, bw, {"provenance", "relative_error_sigma_m", "correlation_s", "sigmas"});
    GainSetSpec::DetectionBand d;
    d.relative_error_sigma_m = io::positive_number(io::member(b, bw, "relative_error_sigma_m"), bw / "relative_error_sigma_m");
    d.correlation_s = io::positive_number(io::member(b, bw, "correlation_s"), bw / "correlation_s");
    d.sigmas = io::positive_number(io::member(b, bw, "sigmas"), bw / "sigmas");
    s.detection_band = d;
    s.detection_band_m = detection_band_width(d, s.tau_d_s);
  }
  s.smoothing_s = io::positive_number(io::member(i, iw, "smoothing_time_s"), iw / "smoothing_time_s");
  if (i.contains("max_time_to_ring1_s")) s.max_time_to_ring1_s = io::positive_number(i["max_time_to_ring1_s"], iw / "max_time_to_ring1_s");
  // Where the followers fly: one offset for every follower, or a shape's slots in the order the followers are listed.
  if (i.contains("desired_offset_m") == i.contains("shape")) iw.fail("needs exactly one of desired_offset_m and shape");
  const int followers = static_cast<int>(std::count_if(s.vehicles.begin(), s.vehicles.end(), [](const auto& v) { return v.role == "follower"; }));
  std::vector<Eigen::Vector3d> offsets;
  if (i.contains("shape")) {
    if (followers == 0) (iw / "shape").fail("a shape needs followers");
    s.shape = read_formation_shape(i["shape"], iw / "shape", followers);
    for (const Eigen::Vector2d& o : formation::follower_offsets(*s.shape)) offsets.emplace_back(o.x(), o.y(), 0.0);
  } else {
    offsets.assign(static_cast<std::size_t>(followers), io::vector(i["desired_offset_m"], iw / "desired_offset_m", 3));
  }
  std::size_t next_slot = 0;
  for (auto& v : s.vehicles)
    if (v.role == "follower") v.slot_m = v.desired_offset_m = offsets[next_slot++];
  if (i.contains("references")) {
    const std::string r = io::string(i["references"], iw / "references");
    if (r == "chain") {
      // Each follower after the first flies relative to the one listed before it (issue 18's chain).
      if (!i.contains("shape")) (iw / "references").fail("a chain needs a shape (one offset for every follower would put them all on one point)");
      const GainSetSpec::Vehicle* before = nullptr;
      for (auto& v : s.vehicles) {
        if (v.role != "follower") continue;
        if (before) v.reference = before->id, v.desired_offset_m = v.slot_m - before->slot_m;
        before = &v;
      }
      s.chain = true;
    } else if (r != "leader") {
      (iw / "references").fail("\"" + r + "\": expected \"leader\" or \"chain\"");
    }
  }
  if (j.contains("campaign")) {
    const Where gw = root / "campaign";
    const json& g = j["campaign"];
    io::only_keys(g, gw, {"spec", "min_success_rate", "min_separation_m"});
    GainSetSpec::CampaignGate gate;
    gate.spec_file = io::resolve_path(file, io::string(io::member(g, gw, "spec"), gw / "spec"));
    if (g.contains("min_success_rate")) {
      gate.min_success_rate = io::number(g["min_success_rate"], gw / "min_success_rate");
      if (!(*gate.min_success_rate >= 0) || *gate.min_success_rate > 1) (gw / "min_success_rate").fail("expected 0 to 1");
    }
    if (g.contains("min_separation_m")) gate.min_separation_m = io::positive_number(g["min_separation_m"], gw / "min_separation_m");
    if (!gate.min_success_rate && !gate.min_separation_m) gw.fail("a gate requires min_success_rate, min_separation_m or both");
    campaign::load_campaign_spec(gate.spec_file);  // refused now, not after the design ran
    s.campaign = gate;
  }
  return s;
}

double detection_band_width(const GainSetSpec::DetectionBand& b, double tau_d_s) {
  return b.sigmas * b.relative_error_sigma_m * std::sqrt(2 * (1 - std::exp(-tau_d_s / b.correlation_s)));
}

GainSetCandidate build_gain_set_candidate(const GainSetSpec& spec, const std::function<void(const std::string&)>& progress) {
  GainSetCandidate c;
  c.detection_band_m = spec.detection_band_m;
  c.tau_d_s = spec.tau_d_s;
  c.smoothing_s = spec.smoothing_s;
  c.max_time_to_ring1_s = spec.max_time_to_ring1_s;
  for (const auto& v : spec.vehicles)
    if (v.role == "follower") c.follower_offsets_m.push_back(v.desired_offset_m);
  // With interface.references "chain" the k-th follower listed is k deep.
  for (const auto& v : spec.vehicles)
    if (v.role == "follower") c.chain_depth = spec.chain ? c.chain_depth + 1 : 1;
  c.coordination = spec.coordination;
  c.design_spec = load_design_spec(spec.design_spec_file);
  c.model = load_plant_model(c.design_spec.model_file);
  c.airframe = flight::load_airframe(c.design_spec.model_file);
  c.design = run_design(c.design_spec, c.model, progress);
  for (std::size_t k = 0; k < c.design.subsystems.size(); ++k) {
    const SubsystemReport& r = c.design.subsystems[k];
    const PlantSubsystem& p = c.model.subsystem(r.key);
    flight::SubsystemGains g;
    g.key = r.key;
    g.states = p.states, g.inputs = p.inputs, g.outputs = p.outputs;
    g.A = p.A, g.B = p.B, g.C = p.C, g.F = r.hinf.F, g.G = r.G;
    g.K_p = c.design_spec.subsystems[k].K_p;
    g.gamma = r.hinf.gamma, g.gamma_star = r.hinf.gamma_star;
    c.subsystems.push_back(std::move(g));
    c.k_p_nominal.push_back(c.design_spec.subsystems[k].k_p_nominal);
  }
  if (!spec.formation_spec_file.empty()) attach_formation(c, load_formation_spec(spec.formation_spec_file), progress);
  return c;
}

void attach_formation(GainSetCandidate& c, const FormationSpec& spec, const std::function<void(const std::string&)>& progress) {
  auto say = [&](const std::string& m) {
    if (progress) progress(m);
  };
  c.formation_spec = spec;
  c.formation.reset();
  c.formation_error.clear();
  const FormationSpec& f = *c.formation_spec;
  say("formation: optimising, validating and simulating the vertex table of " + f.file);
  try {
    c.formation = run_formation_design(f);
  } catch (const DesignError& e) {
    c.formation_error = e.what();
  }
  say("formation: plant, supervisors and closed loop");
  c.supervisor_error.clear();
  try {
    c.cells = f.spherical ? des::cell_graph(formation::SphericalPartition(f.R_m, f.n_r, f.n_theta, f.n_phi, f.convention))
                          : des::cell_graph(formation::PolarPartition(f.R_m, f.n_r, f.n_theta, f.convention));
    c.plant = des::formation_plant(c.cells);
    c.closed_loop = des::formation_closed_loop(c.cells);
  } catch (const std::invalid_argument& e) {  // e.g. two sectors: both turns lead to one neighbour
    c.supervisor_error = e.what();
  }
}

analysis::HoldWindAuthority position_hold_wind_authority(const GainSetCandidate& c) {
  const flight::CoordinationParameters& p = c.coordination;
  std::vector<analysis::HoldLoop> loops;
  for (const flight::SubsystemGains& g : c.subsystems) {
    const auto m = std::find_if(c.model.subsystems.begin(), c.model.subsystems.end(), [&](const PlantSubsystem& s) { return s.key == g.key; });
    if (m == c.model.subsystems.end()) throw DesignError("position hold: the model has no subsystem " + g.key);
    analysis::HoldLoop l;
    l.key = g.key;
    l.A = g.A, l.B = g.B, l.E = m->E, l.C = g.C, l.F = g.F, l.G = g.G, l.K_p = g.K_p;
    l.held = flight::held_outputs(g, static_cast<std::uint8_t>(p.hold_axes & (flight::kHoldX | flight::kHoldY | flight::kHoldZ)));
    for (std::size_t o = 0; o < g.outputs.size(); ++o) {
      if (g.outputs[o].role == "u") l.out_u = static_cast<Eigen::Index>(o);
      if (g.outputs[o].role == "v") l.out_v = static_cast<Eigen::Index>(o);
    }
    for (std::size_t d = 0; d < m->disturbances.size(); ++d) {
      if (m->disturbances[d].role == "wind_u") l.wind_u = static_cast<Eigen::Index>(d);
      if (m->disturbances[d].role == "wind_v") l.wind_v = static_cast<Eigen::Index>(d);
    }
    loops.push_back(std::move(l));
  }
  if (!(p.hold_band_m > 0)) return {};
  try {
    return analysis::hold_wind_authority(loops, p.hold_band_m, p.velocity_command_m_s.head<2>().norm());
  } catch (const std::invalid_argument& e) {
    throw DesignError(std::string("position hold: ") + e.what());
  }
}

namespace {
// The position-hold loops (flight/position_hold.hpp) judged twice per
// subsystem: the loop's matrix by eigenvalues and Lyapunov (certify_hurwitz),
// and the gains k K_E along the ray through the flown ones by the loop's
// pencils (eigenvalue_gain_certificate of G_in,E K_E, k in (0, 10]), which
// must contain k = 1 exactly when the first says stable.
std::string position_hold_figure(const GainSetCandidate& c, bool& passed) {
  const flight::CoordinationParameters& p = c.coordination;
  const double v_max = c.model.envelope.velocity_max_m_s;
  std::string fig = "axes " + flight::hold_axes_text(p.hold_axes) + ", band " + figure(p.hold_band_m) + " m";
  std::uint8_t covered = 0;
  bool all = true;
  for (const flight::SubsystemGains& g : c.subsystems) {
    const std::vector<Eigen::Index> held = flight::held_outputs(g, p.hold_axes);
    if (held.empty()) continue;
    Eigen::MatrixXd E = Eigen::MatrixXd::Zero(g.C.rows(), static_cast<Eigen::Index>(held.size()));
    std::string names;
    for (std::size_t j = 0; j < held.size(); ++j) {
      const Eigen::Index l = held[j];
      const std::string& role = g.outputs[static_cast<std::size_t>(l)].role;
      covered = static_cast<std::uint8_t>(covered | (role == "u"   ? flight::kHoldX
                                                     : role == "v" ? flight::kHoldY
                                                     : role == "w" ? flight::kHoldZ
                                                                   : flight::kHoldHeading));
      E(l, static_cast<Eigen::Index>(j)) = g.K_p(l);
      names += (j ? ", " : "") + g.outputs[static_cast<std::size_t>(l)].name;
    }
    try {
      const HurwitzCertificate h = certify_hurwitz(flight::position_hold_loop(g.A + g.B * g.F, g.B, g.G, g.C, g.K_p, held));
      const StateSpace inner = closed_inner_loop(g.A, g.B, g.C, g.F, g.G);  // the held demands to their outputs, the others zero
      const StateSpace loop = append_integrator({inner.A, inner.B * E, E.cwiseSign().transpose() * inner.C,
                                                 Eigen::MatrixXd::Zero(E.cols(), E.cols())});
      const GainCertificate ray = eigenvalue_gain_certificate(loop, 10);
      fig += "; " + g.key + " (" + names + "): " + h.text() + "; stable for k K_p with k in " + ray.stabilising_set();
      if (!h.agree() || !ray.valid || ray.stable_at(1) != h.hurwitz()) {
        fig += " (the computations disagree: not certified)";
        all = false;
      }
      all = all && h.hurwitz();
    } catch (const DesignError& e) {
      fig += "; " + g.key + ": " + e.what();
      all = false;
    }
  }
  // The demand hold adds to the largest commanded speed must stay inside the envelope.
  double formation_speed = 0;  // a set with a formation: its followers command the most
  if (c.formation_spec) {
    const formation::VelocityBound& u = c.formation_spec->bound;
    formation_speed = std::max(1, c.chain_depth) *
                      flight::formation_bound_speed(u.v_max, u.kind == formation::VelocityBound::Kind::Box, c.formation_spec->spherical ? 3 : 2);
  }
  const double speed = flight::velocity_mode_speed(p, formation_speed);
  const flight::HoldDemand d = flight::position_hold_demand(c.subsystems, p.hold_axes, p.hold_band_m, speed);
  fig += "; demand up to " + figure(std::max(d.horizontal_m_s, d.vertical_m_s)) + " m/s on a body axis (" + figure(speed) + " m/s commanded)";
  if (!(d.horizontal_m_s < v_max) || !(d.vertical_m_s < v_max)) {
    fig += ", not below the envelope's velocity_max " + figure(v_max) + " m/s";
    all = false;
  }
  if (p.emergency_hold_band_m > 0) {  // Emergency commands zero velocity: the band's demand alone, as the onboard judge takes it
    const flight::HoldDemand e = flight::position_hold_demand(c.subsystems, p.hold_axes, p.emergency_hold_band_m, 0);
    fig += "; emergency band " + figure(p.emergency_hold_band_m) + " m: demand up to " + figure(std::max(e.horizontal_m_s, e.vertical_m_s)) + " m/s";
    if (!(e.horizontal_m_s < v_max) || !(e.vertical_m_s < v_max)) {
      fig += ", not below the envelope's velocity_max " + figure(v_max) + " m/s";
      all = false;
    }
  }
  if (p.hold_axes & flight::kHoldHeading) {  // the velocity modes command no yaw rate: the band's correction alone
    const double yaw = flight::heading_hold_yaw_rate_demand(c.subsystems, p.hold_axes, p.hold_heading_band_rad);
    const double r_max = c.model.envelope.yaw_rate_max_rad_s;
    fig += "; heading band " + figure(p.hold_heading_band_rad) + " rad: yaw-rate demand up to " + figure(yaw) + " rad/s";
    if (!(yaw < r_max)) {
      fig += ", not below the envelope's yaw_rate_max " + figure(r_max) + " rad/s";
      all = false;
    }
  }
  if (covered != p.hold_axes) {
    const std::uint8_t missing = static_cast<std::uint8_t>(p.hold_axes & ~covered);
    fig += "; no output with role " +
           std::string((missing & flight::kHoldX) ? "u" : (missing & flight::kHoldY) ? "v" : (missing & flight::kHoldZ) ? "w" : "r") + " for a held axis";
    all = false;
  }
  passed = all;
  return fig;
}
}  // namespace

std::vector<flight::ValidationItem> check_gain_set_candidate(const GainSetCandidate& c, const ExportOptions& o) {
  std::vector<flight::ValidationItem> checks;
  auto add = [&](std::string name, std::string fig, bool ok) { checks.push_back({std::move(name), std::move(fig), ok}); };
  const double limit = c.model.servo_limit_rad;
  {  // the model as the vehicle will read it: it loads there, and this onboard stack can fly it
    std::string why = c.airframe ? flight::check_airframe_fits_stack(*c.airframe) : c.airframe.error;
    const std::string fig = why.empty() ? "model digest " + c.airframe->model_digest.substr(0, 16) + "..., " +
                                              std::to_string(c.airframe->subsystems.size()) + " subsystems, roles in place"
                                        : why;
    add("airframe: the onboard stack can fly this model (sizes and roles)", fig, why.empty());
  }
  for (std::size_t k = 0; k < c.subsystems.size(); ++k) {
    const flight::SubsystemGains& g = c.subsystems[k];
    bool hurwitz = false;
    try {
      const HurwitzCertificate h = certify_hurwitz(g.A + g.B * g.F);
      hurwitz = h.hurwitz();
      add(g.key + ": inner loop A + B F Hurwitz (eigenvalues and Lyapunov agree)", h.text(), hurwitz);
    } catch (const DesignError& e) {  // beyond the dense Lyapunov check's size: not certified, so not passed
      add(g.key + ": inner loop A + B F Hurwitz (eigenvalues and Lyapunov agree)", e.what(), false);
    }
    if (!hurwitz) {
      add(g.key + ": outer-loop K_p", "not judged: the inner loop is unstable", false);
      continue;
    }
    const StateSpace g_in = append_integrator(closed_inner_loop(g.A, g.B, g.C, g.F, g.G));
    try {
      const TuningMargin m = tuning_margin(g_in, c.k_p_nominal[k]);
      const KpVerdict v = assess_kp(g_in, m, g.K_p);
      const std::string fig = "||K_p - " + figure(m.k_p) + " I|| = " + figure(v.max_deviation) + " against 1/||G22|| = " +
                              figure(m.admissible_delta) + "; closed-loop abscissa " + figure(v.closed_loop_abscissa) + " 1/s";
      if (v.inside_guaranteed_box) add(g.key + ": outer-loop K_p inside the ||G22|| guaranteed box", fig, true);
      else if (o.kp_override) add(g.key + ": outer-loop K_p outside the box, accepted by override as stable by eigenvalues", fig, v.stable);
      else add(g.key + ": outer-loop K_p inside the ||G22|| guaranteed box", fig + " (outside; --override-kp-box accepts it if stable)", false);
    } catch (const DesignError& e) {
      add(g.key + ": outer-loop K_p", e.what(), false);
    }
  }
  if (c.coordination.hold_axes) {
    bool passed = false;
    std::string fig = position_hold_figure(c, passed);  // before add(): its arguments' order is unspecified
    add(flight::kPositionHoldCheck, std::move(fig), passed);
  }
  for (const SubsystemReport& r : c.design.subsystems) {
    add(r.key + ": peak servo, initial deviation and gust", figure(r.inner.peak_servo_rad) + " rad against " + figure(limit) + " rad",
        r.inner.within_servo_limit);
    add(r.key + ": peak servo, reference step", figure(r.outer.peak_servo_rad) + " rad against " + figure(limit) + " rad",
        r.outer.within_servo_limit);
    // The spec's gates (DesignGates); the first failure also carries the
    // numbers that guide the next try.
    bool guided = false;
    for (const GateResult& g : r.gates) {
      std::string fig = g.figure + " against " + figure(g.limit);
      if (!g.passed && !guided) {
        fig += " [next try: " + r.guide() + "]";
        guided = true;
      }
      add(r.key + ": gate " + g.gate, fig, g.passed);
    }
  }
  if (!c.formation_spec) return checks;

  std::optional<flight::FormationGains> table_rows;  // built once: the 3-D table has 20 000 entries
  if (!c.formation) {
    add("formation: vertex table", c.formation_error, false);
  } else {
    table_rows = formation_gains(c);
    add("formation: vertex table", std::to_string(table_rows->margin.size()) + " validated cell/label entries", !table_rows->margin.empty());
  }
  if (!c.supervisor_error.empty()) {
    add("supervisor: built for the partition", c.supervisor_error, false);
    return checks;
  }
  // The supervisor: controllable w.r.t. the plant, nonblocking, one decision per state.
  const auto verdict = des::check_controllability(c.plant, c.closed_loop, plant_coupling(c.plant, c.closed_loop));
  add("supervisor: controllable with respect to the plant",
      verdict.controllable ? std::to_string(c.closed_loop.states()) + " closed-loop states"
                           : std::to_string(verdict.violations.size()) + " violations, first: " + verdict.violations.front(),
      verdict.controllable);
  const bool nonblocking = des::is_nonblocking(c.closed_loop);
  add("supervisor: nonblocking", nonblocking ? "every reachable state reaches ring 1" : "a reachable state cannot reach ring 1", nonblocking);
  std::optional<des::DecisionTable> table;
  try {
    table = des::decision_table(c.closed_loop);
    add("supervisor: one command per state", std::to_string(table->states) + " states", true);
  } catch (const std::invalid_argument& e) {
    add("supervisor: one command per state", e.what(), false);
  }
  {
    // The band delays each confirmation until the estimate is b past the crossed edge; beyond half a ring the
    // confirmation would come nearer the next edge than this one.
    const FormationSpec& f = *c.formation_spec;
    const int rings = f.convention == formation::CountConvention::Cells ? f.n_r : f.n_r - 1;
    const double half_ring = 0.5 * f.R_m / std::max(rings, 1);
    add("formation: detection band within half a ring",
        figure(c.detection_band_m) + " m against " + figure(half_ring) + " m", c.detection_band_m >= 0 && c.detection_band_m < half_ring);
  }
  if (c.chain_depth >= 2) {
    // A follower k deep commands its reference's velocity plus its field: the leader's speed plus k bounds
    // (the onboard judge refuses the same, flight::chain_depth).
    const formation::VelocityBound& u = c.formation_spec->bound;
    const double bound = flight::formation_bound_speed(u.v_max, u.kind == formation::VelocityBound::Kind::Box, c.formation_spec->spherical ? 3 : 2);
    const double speed = flight::velocity_mode_speed(c.coordination, c.chain_depth * bound);
    const double v_max = c.model.envelope.velocity_max_m_s;
    add("formation: a chain's command speed within the envelope",
        "the deepest follower, " + std::to_string(c.chain_depth) + " deep, commands up to " + figure(speed) + " m/s (the leader's fastest coordination speed plus " +
            std::to_string(c.chain_depth) + " x " + figure(bound) + " m/s) against velocity_max " + figure(v_max) + " m/s",
        speed < v_max);
  }
  if (!c.formation || !table) return checks;
  // Every cell/label the supervisor can command: validated with a positive margin and simulated.
  const std::map<std::string, int> index = cell_index_of(c.cells);
  std::set<std::pair<int, std::string>> commanded;
  for (int x = 0; x < table->states; ++x)
    if (table->command[x] >= 0) commanded.emplace(region_of(table->state_names[x], index), table->event_names[table->command[x]]);
  int ok = 0;
  double worst = INFINITY;
  std::string first_failure;
  const flight::FormationGains& rows = *table_rows;
  // (region, label) -> its simulation check's failure ("" if it passed).
  std::map<std::pair<std::string, std::string>, std::string> simulated;
  for (const auto& s : c.formation->simulations) simulated[{des::region_name(s.cell), formation::to_string(s.label)}] = s.ok() ? "" : s.first_failure;
  for (const auto& s : c.formation->simulations3) simulated[{des::region_name(s.cell), formation::to_string(s.label)}] = s.ok() ? "" : s.first_failure;
  for (const auto& [cell, label] : commanded) {
    std::string failure;
    const std::size_t l = static_cast<std::size_t>(std::find(rows.labels.begin(), rows.labels.end(), label) - rows.labels.begin());
    const int entry = cell < 0 || l == rows.labels.size() ? -1 : rows.entry_of[static_cast<std::size_t>(cell) * rows.labels.size() + l];
    if (entry < 0) failure = "no validated entry";
    else worst = std::min(worst, rows.margin[static_cast<std::size_t>(entry)]);
    if (failure.empty()) {
      const auto it = cell < 0 ? simulated.end() : simulated.find({c.cells.names[cell], label});
      if (it == simulated.end()) failure = "not simulated (a label the supervisor commands must be a required label of the formation spec)";
      else failure = it->second;
    }
    if (failure.empty()) ++ok;
    else if (first_failure.empty()) first_failure = c.cells.names[cell < 0 ? 0 : cell] + " " + label + ": " + failure;
  }
  const int n = static_cast<int>(commanded.size());
  add("formation: every cell/label the supervisor commands validated and simulated",
      std::to_string(ok) + " of " + std::to_string(n) + " passed" + (ok == n ? ", smallest margin " + figure(worst) : "; first failure: " + first_failure),
      n > 0 && ok == n);
  double blend_rate_m_s2 = -1;  // the kept blends' largest vertex turn rate, when each blend completes (for the acceleration figure)
  {
    // Theorem 9: every switch's blend keeps the facets the new entry blocks blocked (analysis/switch_blends.hpp).
    const formation::SwitchBlendCheck b =
        c.formation->table ? formation::check_switch_blends(*table, c.cells, *c.formation->table, c.tau_d_s, c.smoothing_s)
                           : formation::check_switch_blends(*table, c.cells, *c.formation->table3, c.tau_d_s, c.smoothing_s);
    std::string fig = std::to_string(b.switches) + " switches, " + std::to_string(b.shared_starts) + " shared-vertex starts" +
                      (b.blends_complete ? " (Delta t <= tau_d: each blend ends before the next switch)"
                                         : " (Delta t > tau_d: every value an interrupted blend can reach)");
    if (b.missing > 0) fig += "; " + std::to_string(b.missing) + " into a cell/label without an entry, first: " + b.first_missing;
    else if (b.sampled_violations > 0) fig += "; a sampled blend leaves a blocked facet's condition (not certified): " + b.first_sampled_violation;
    else if (!b.rates_agree())
      fig += "; a sampled blend turns faster (" + figure(b.sampled_blend_rate_m_s2) + " m/s^2) than its bound " + figure(b.largest_blend_rate_m_s2) +
             " (not certified)";
    else if (b.switches > 0)
      fig += ": " + std::to_string(b.sampled) + " sampled points of the kept blends inside; " +
             (b.starts_cut == 0 ? "every start blends continuously, smallest slack " + figure(b.smallest_slack)
                                : std::to_string(b.starts_cut) + " starts take the new value at once (continuity given up there), first: " + b.first_cut) +
             (b.blends_complete ? "; a kept blend turns a vertex value at most " + figure(b.largest_blend_rate_m_s2) + " m/s^2 (sampled " +
                                      figure(b.sampled_blend_rate_m_s2) + "), beside the in-cell rate"
                                : "");
    add("formation: switch blends keep the blocked facets (Theorem 9)", fig, b.certified());
    if (b.certified() && b.blends_complete && b.switches > 0) blend_rate_m_s2 = b.largest_blend_rate_m_s2;
  }
  {
    // Liveness with a time: every run the abstraction describes reaches ring 1 within the bound
    // (analysis/reach_time.hpp), judged with the leader where each follower's partition has it
    // (2-D: minus the offset's north and east; 3-D: in the partition's NED frame).
    std::map<std::string, formation::ReachTimeBound> by_leader_cell;
    for (const Eigen::Vector3d& o : c.follower_offsets_m) {
      std::string key;
      if (c.formation->table) {
        const formation::PolarPartition& p = c.formation->table->partition;
        const Eigen::Vector2d leader = -o.head<2>();
        key = leader.norm() < p.horizon_radius() * (1 - 1e-9) ? des::region_name(p.cell_of(leader)) : "beyond the horizon";
        if (!by_leader_cell.count(key))
          by_leader_cell[key] = formation::reach_time_bound(*table, c.cells, *c.formation->table, c.tau_d_s, c.smoothing_s, c.detection_band_m, leader);
      } else {
        const formation::SphericalPartition& p = c.formation->table3->partition;
        const Eigen::Vector3d leader(-o.x(), -o.y(), o.z());
        key = leader.norm() < p.horizon_radius() * (1 - 1e-9) ? des::region_name(p.cell_of(leader)) : "beyond the horizon";
        if (!by_leader_cell.count(key))
          by_leader_cell[key] = formation::reach_time_bound(*table, c.cells, *c.formation->table3, c.tau_d_s, c.smoothing_s, c.detection_band_m, leader);
      }
    }
    const formation::ReachTimeBound* worst = nullptr;
    std::string leader_at;
    for (const auto& [key, r] : by_leader_cell)
      if (!worst || !r.certified() || (worst->certified() && r.bound_s > worst->bound_s)) worst = &r, leader_at = key;
    std::string fig;
    if (!worst) fig = "no follower";
    else if (!worst->unbounded.empty()) fig = "not bounded (leader " + leader_at + "): " + worst->unbounded;
    else if (worst->simulated_over > 0) fig = "an integrated start stays longer than its bound (not certified): " + worst->first_over;
    else
      fig = "within " + figure(worst->bound_s) + " s from every start (worst from " + worst->worst_start + ": " + worst->worst_path + "; leader " + leader_at +
            "), for runs in the model (estimate = truth, velocity = command); " + std::to_string(worst->entries) + " entries commanded on those paths, each leaves its band-widened cell within " +
            figure(worst->longest_entry_s) + " s (integrated: at most " + figure(100 * worst->tightest_ratio) + " % of its bound)";
    const bool in_time = !c.max_time_to_ring1_s || (worst && worst->bound_s <= *c.max_time_to_ring1_s);
    if (c.max_time_to_ring1_s) fig += std::string(in_time ? "; within" : "; exceeds") + " the spec's max_time_to_ring1_s " + figure(*c.max_time_to_ring1_s) + " s";
    add("formation: time to ring 1 bounded (abstraction)", fig, worst && worst->certified() && in_time);
  }
  if (const double a_max = c.formation_spec->options.acceleration_max_m_s2; a_max > 0) {
    // Every validated entry (2-D or 3-D) was judged against the bound, and its samples against its
    // own bound (formation_validator); the figure says by how much, and over how many entries.
    const WorstAcceleration w = worst_acceleration(*c.formation);
    // The switches are not in this check: a complete blend turns a vertex value at a rate proportional to
    // 1 / Delta t (the same arc over Delta t), so the figure says what Delta t that term alone would need.
    std::string beside;
    if (blend_rate_m_s2 > a_max)
      beside = "; not covered: at a switch a blend turns a vertex value at up to " + figure(blend_rate_m_s2) + " m/s^2 over Delta t = " +
               figure(c.smoothing_s) + " s (the switch-blend check), which Delta t >= " + figure(c.smoothing_s * blend_rate_m_s2 / a_max) +
               " s would bring within the bound on its own";
    add("formation: in-cell command rate within the acceleration bound",
        "at most " + figure(w.bound) + " m/s^2 (largest sampled " + figure(w.sampled) + ") over " + std::to_string(w.judged) + " entries against " +
            figure(a_max) + " m/s^2" + beside,
        w.judged > 0 && w.bound <= a_max);
  }
  return checks;
}

std::string gain_set_document(const GainSetSpec& spec, const GainSetCandidate& c,
                              const std::vector<flight::ValidationItem>& checks, const ExportOptions& o) {
  if (!c.airframe) throw DesignError("internal: a gain set document for a model the flight side cannot read: " + c.airframe.error);
  json provenance = {
      {"workbench_commit", c.design.workbench_commit},
      {"gain_set_spec", {{"file", spec.file}, {"sha256", file_sha256(spec.file)}}},
      {"design_spec", {{"file", c.design_spec.file}, {"sha256", file_sha256(c.design_spec.file)}}},
      {"model", {{"name", c.model.name}, {"file", c.model.file}, {"sha256", file_sha256(c.model.file)}}},
  };
  if (c.formation_spec)
    provenance["formation_spec"] = {{"file", c.formation_spec->file}, {"sha256", file_sha256(c.formation_spec->file)}};
  const PlantModel& m = c.model;
  json subsystems = json::array();
  for (std::size_t k = 0; k < c.subsystems.size(); ++k) {
    const flight::SubsystemGains& g = c.subsystems[k];
    bool inside = true;
    for (const auto& ch : checks)
      if (ch.check.rfind(g.key + ": outer-loop K_p outside", 0) == 0) inside = false;
    subsystems.push_back({{"key", g.key}, {"states", signals(g.states)}, {"inputs", signals(g.inputs)}, {"outputs", signals(g.outputs)},
                          {"A", qm(g.A, "1/s (state units per state unit)")}, {"B", qm(g.B, "state unit/s per rad")},
                          {"C", qm(g.C, "output unit per state unit")}, {"F", qm(g.F, "rad per state unit")},
                          {"G", qm(g.G, "rad per output unit")}, {"K_p", qv(g.K_p, flight::kKpUnit)},
                          {"k_p_nominal", q(c.k_p_nominal[k], flight::kKpUnit)}, {"gamma", q(g.gamma, "1")}, {"gamma_star", q(g.gamma_star, "1")}, {"kp_override", !inside}});
  }
  // The flat objects through the schema's tables (flight/gain_set_schema.hpp), as the loader reads them.
  json coordination = json::object(), envelope = json::object();
  for (const auto& x : flight::schema::kCoordination) coordination[x.key] = q(spec.coordination.*x.field, x.unit);
  coordination[flight::schema::kVelocityCommand] = qv(spec.coordination.velocity_command_m_s, flight::schema::kVelocityCommandUnit);
  if (spec.coordination.hold_axes) {
    if (spec.coordination.hold_axes & flight::kHoldPosition)
      coordination[flight::schema::kHoldBand.key] = q(spec.coordination.hold_band_m, flight::schema::kHoldBand.unit);
    if (spec.coordination.hold_axes & flight::kHoldHeading)
      coordination[flight::schema::kHoldHeadingBand.key] = q(spec.coordination.hold_heading_band_rad, flight::schema::kHoldHeadingBand.unit);
    coordination[flight::schema::kHoldAxes] = flight::hold_axes_text(spec.coordination.hold_axes);
    if (spec.coordination.emergency_hold_band_m > 0)
      coordination[flight::schema::kEmergencyHoldBand.key] = q(spec.coordination.emergency_hold_band_m, flight::schema::kEmergencyHoldBand.unit);
  }
  for (const auto& x : flight::schema::kFlightEnvelope) envelope[x.key] = q(m.envelope.*x.field, x.unit);
  json formation_part;
  if (c.formation) {
    const FormationSpec& f = *c.formation_spec;
    const flight::FormationGains rows = formation_gains(c);
    const des::DecisionTable t = des::decision_table(c.closed_loop);
    const std::map<std::string, int> index = cell_index_of(c.cells);
    std::map<std::string, std::pair<int, int>> detection;
    for (const des::DetectionEvent& d : des::detection_events(c.cells)) detection[d.name] = {d.from, d.to};
    json events = json::array();
    for (int e = 0; e < t.events; ++e) {
      const std::string& name = t.event_names[e];
      const auto l = std::find(rows.labels.begin(), rows.labels.end(), name);
      if (l != rows.labels.end()) events.push_back({{"name", name}, {"kind", "command"}, {"label", l - rows.labels.begin()}});
      else if (name == "C") events.push_back({{"name", name}, {"kind", "alarm"}});
      else events.push_back({{"name", name}, {"kind", "detection"}, {"from", detection.at(name).first}, {"to", detection.at(name).second}});
    }
    std::vector<int> region(t.states), marked(t.states), initial_by_cell(c.cells.names.size(), -1);
    for (int x = 0; x < t.states; ++x) {
      region[x] = region_of(t.state_names[x], index);
      marked[x] = c.closed_loop.marked(x) ? 1 : 0;
    }
    for (int x : t.initial) initial_by_cell.at(static_cast<std::size_t>(region[x])) = x;
    json partition = {{"kind", f.spherical ? "spherical" : "polar"}, {"R_m", q(f.R_m, "m")}, {"n_r", f.n_r}, {"n_theta", f.n_theta},
                      {"count_convention", f.convention == formation::CountConvention::Cells ? "cells" : "curves"}};
    if (f.spherical) partition["n_phi"] = f.n_phi;
    const std::vector<std::size_t> shape = {rows.margin.size(), static_cast<std::size_t>(rows.vertices), static_cast<std::size_t>(rows.dim)};
    formation_part = {
        {"partition", partition},
        {"velocity_bound", {{"kind", f.bound.kind == formation::VelocityBound::Kind::Ball ? "ball" : "box"}, {"v_max", q(f.bound.v_max, "m/s")}}},
        {"tau_d", q(spec.tau_d_s, "s")},
        {"detection_band", q(spec.detection_band_m, "m")},
        {"smoothing_time", q(spec.smoothing_s, "s")},
        {"labels", rows.labels},
        {"vertex_table",
         {{"cells", rows.cells}, {"vertices", rows.vertices}, {"entry_of", rows.entry_of},
          {"values", {{"unit", "m/s"}, {"encoding", common::kPackedFloat64}, {"shape", shape}, {"data", common::pack_float64(rows.values)}}},
          {"margin", {{"unit", "1"}, {"encoding", common::kPackedFloat64}, {"shape", {rows.margin.size()}}, {"data", common::pack_float64(rows.margin)}}}}},
        {"supervisor",
         {{"states", t.state_names}, {"marked", marked}, {"region", region}, {"events", events}, {"offset", t.offset},
          {"edge_event", t.edge_event}, {"edge_next", t.edge_next}, {"command", t.command}, {"initial_by_cell", initial_by_cell}}}};
  }
  json vehicles = json::array();
  for (const auto& v : spec.vehicles) {
    json j = {{"id", v.id}, {"role", v.role},
              {"airframe", {{"name", c.airframe->name}, {"model_digest", c.airframe->model_digest}}},
              {"servo_limit", q(m.servo_limit_rad, "rad")}, {"flight_envelope", envelope},
              {"coordination", coordination}, {"subsystems", subsystems}};
    if (v.role == "follower") {
      j["formation"] = formation_part;
      j["formation"]["desired_offset"] = qv(v.desired_offset_m, "m");
      j["formation"]["reference"] = v.reference;
    }
    vehicles.push_back(std::move(j));
  }
  json validation = json::array();
  for (const auto& ch : checks) validation.push_back({{"check", ch.check}, {"figure", ch.figure}, {"passed", ch.passed}});
  const json content = {{"provenance", provenance}, {"vehicles", vehicles}, {"validation", validation}};
  json doc = {{"schema", flight::kGainSetSchema},
              {"created_utc", o.created_utc.empty() ? now_utc() : o.created_utc},
              {"content", content}};
  // The digest is defined on the flight side's canonical form; take it there so the two can never disagree.
  const common::json::ParseResult parsed = common::json::parse(doc.dump(-1, ' ', true));
  if (!parsed.value) throw DesignError("internal: the gain set does not parse back: " + parsed.error);
  doc["digest"] = {{"algorithm", "sha256"},
                   {"value", *flight::gain_set_digest(*parsed.value)},
                   {"document", *flight::gain_set_document_digest(*parsed.value)}};
  return doc.dump(1, ' ', true) + "\n";
}

ExportResult export_gain_set(const GainSetSpec& spec, const GainSetCandidate& c, const std::string& out, const ExportOptions& o) {
  ExportResult r;
  r.checks = check_gain_set_candidate(c, o);
  if (!std::all_of(r.checks.begin(), r.checks.end(), [](const auto& ch) { return ch.passed; })) return r;
  const std::string text = gain_set_document(spec, c, r.checks, o);
  // What we write must be what a vehicle accepts: load it back before it replaces anything.
  const flight::GainSetLoad back = flight::parse_gain_set(text, out);
  if (!back) throw DesignError("internal: the exported gain set does not load: " + back.error);
  // The vehicle judges the set against its own configuration (flight/airframe.hpp,
  // judge_gain_set); the export refuses what the vehicle would, as a failed check.
  if (const std::string e = flight::judge_gain_set(*back, *c.airframe); !e.empty()) {
    r.checks.push_back({"onboard: the vehicle's own configuration accepts the set", e, false});
    return r;
  }
  if (const std::string e = flight::bind_gain_set(*back, *c.airframe); !e.empty())
    throw DesignError("internal: the exported gain set does not bind to its own model: " + e);
  if (!spec.campaign) {
    io::write_file_atomically(out, text);
    r.written = true;
    r.digest = back->digest;
    return r;
  }
  // The gate: the campaign flies the set as it stands (what a vehicle would load); its checks then join the validation.
  const std::size_t before = r.checks.size();
  for (flight::ValidationItem& ch : campaign_gate_checks(spec, *back, o.campaign_dir.empty() ? out + ".campaign" : o.campaign_dir, o.progress))
    r.checks.push_back(std::move(ch));
  if (!std::all_of(r.checks.begin() + static_cast<std::ptrdiff_t>(before), r.checks.end(), [](const auto& ch) { return ch.passed; })) return r;
  const std::string gated = gain_set_document(spec, c, r.checks, o);
  const flight::GainSetLoad gated_back = flight::parse_gain_set(gated, out);
  if (!gated_back) throw DesignError("internal: the gated gain set does not load: " + gated_back.error);
  if (const std::string e = flight::judge_gain_set(*gated_back, *c.airframe); !e.empty())
    throw DesignError("internal: the gated gain set is refused onboard: " + e);
  io::write_file_atomically(out, gated);
  r.written = true;
  r.digest = gated_back->digest;
  return r;
}

std::vector<flight::ValidationItem> campaign_gate_checks(const GainSetSpec& spec, const flight::GainSet& g, const std::string& dir,
                                                         const std::function<void(const std::string&)>& progress) {
  const GainSetSpec::CampaignGate& gate = *spec.campaign;
  campaign::CampaignSpec c = campaign::load_campaign_spec(gate.spec_file);
  c.min_success_rate = gate.min_success_rate;  // the gate's requirements, not the campaign file's own
  c.min_separation_m = gate.min_separation_m;
  campaign::CampaignOptions o;
  o.out_dir = dir;
  o.progress = progress;
  const campaign::CampaignResult r = campaign::run_campaign(c, g, o);
  if (!r.complete) throw DesignError("the gate's campaign did not finish (" + dir + " keeps what was flown)");
  const campaign::Aggregate a = campaign::aggregate(c, r.rows);
  campaign::write_results(c, g, r, a, std::nullopt, dir);
  campaign::write_campaign_report(c, g, r, a, dir);  // for the reviewer; hfc-design report --campaign embeds it
  const std::string what = "campaign " + c.name + " (" + std::to_string(a.samples) + " samples, digest " + r.digest + ", flown on the set without this check, digest " +
                           g.digest + ")";
  std::vector<flight::ValidationItem> checks;
  auto pct = [](double x) {
    char b[32];
    std::snprintf(b, sizeof b, "%.2f", 100 * x);
    return std::string(b);
  };
  if (gate.min_success_rate) {
    char conf[16];
    std::snprintf(conf, sizeof conf, "%g", 100 * c.confidence);
    checks.push_back({"campaign: success rate, lower " + std::string(conf) + " % Clopper-Pearson bound >= " + pct(*gate.min_success_rate) + " %",
                      std::to_string(a.success.successes) + " of " + std::to_string(a.samples) + " succeeded, interval [" + pct(a.success.lo) + ", " +
                          pct(a.success.hi) + "] %; " + what,
                      a.success.lo >= *gate.min_success_rate});
  }
  if (gate.min_separation_m) {
    char need[32], got[32];
    std::snprintf(need, sizeof need, "%g", *gate.min_separation_m);
    if (std::isnan(a.worst_separation_m)) std::snprintf(got, sizeof got, "lost (not a number)");
    else std::snprintf(got, sizeof got, "%.3f", a.worst_separation_m);
    checks.push_back({std::string("campaign: worst true separation >= ") + need + " m",
                      std::string(got) + " m (sample " + std::to_string(a.worst_separation_index) + "); " + what,
                      a.worst_separation_m >= *gate.min_separation_m});
  }
  return checks;
}

}  // namespace hfc
