#include "design/multi_follower_design.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "design/formation_design.hpp"
#include "design/gain_set_export.hpp"
#include "flight/sil_scenario.hpp"
#include "design/json_io.hpp"
#include "synthesis/des/forced_pair_supervisor.hpp"
#include "synthesis/state_space.hpp"

namespace hfc {

using des::MultiFollowerProblem;

namespace {

// The "flight" form: everything the problem needs, from the gain-set spec the
// followers fly and the scenario they fly (docs/des.md "Many followers").
void read_flight_binding(const io::json& f, const io::Where& fw, MultiFollowerSpec& s) {
  io::only_keys(f, fw, {"gain_set_spec", "scenario", "sigmas"});
  FlightBinding b;
  b.gain_set_spec = io::resolve_path(fw.file, io::string(io::member(f, fw, "gain_set_spec"), fw / "gain_set_spec"));
  b.scenario = io::resolve_path(fw.file, io::string(io::member(f, fw, "scenario"), fw / "scenario"));
  if (f.contains("sigmas")) b.sigmas = io::positive_number(f["sigmas"], fw / "sigmas");
  const GainSetSpec g = load_gain_set_spec(b.gain_set_spec);
  if (g.formation_spec_file.empty()) (fw / "gain_set_spec").fail(b.gain_set_spec + " has no followers");
  if (!g.shape) (fw / "gain_set_spec").fail(b.gain_set_spec + ": interface.shape is missing (one desired offset for every follower is no formation of several)");
  const FormationSpec fs = load_formation_spec(g.formation_spec_file);
  if (fs.spherical) (fw / "gain_set_spec").fail(g.formation_spec_file + ": multi-follower supervisors need a polar (2-D) partition");
  s.problem.partition = formation::PolarPartition(fs.R_m, fs.n_r, fs.n_theta, fs.convention);
  s.shape = *g.shape;
  s.problem.offsets = formation::follower_offsets(s.shape);
  b.detection_band_m = g.detection_band_m;
  b.v_max_m_s = fs.bound.v_max;
  b.tau_d_s = g.tau_d_s;

  const flight::ScenarioLoad sc = flight::load_scenario(b.scenario);
  if (!sc) (fw / "scenario").fail(sc.error);
  if (!(sc->separation_m > 0)) (fw / "scenario").fail(b.scenario + ": /separation_m: the scenario declares no separation to keep");
  s.problem.separation_m = sc->separation_m;
  b.gps_own_sigma_m = sc->sil.gps_sigma_m;
  b.sensor_delay_s = sc->sil.sensor_delay_s;
  auto vehicle = [&](const std::string& id) -> const flight::ScenarioVehicle& {
    for (const auto& v : sc->vehicles)
      if (v.id == id && !v.virtual_fixed) return v;
    (fw / "scenario").fail(b.scenario + ": no flying vehicle \"" + id + "\" (the gain-set spec's)");
  };
  const GainSetSpec::Vehicle* leader = nullptr;
  for (const auto& v : g.vehicles)
    if (v.role == "leader" && !leader) leader = &v;
  if (!leader) (fw / "gain_set_spec").fail(b.gain_set_spec + ": no leader");
  const Eigen::Vector2d leader_start = vehicle(leader->id).initial_position.head<2>();
  b.chain = g.chain;
  b.reference_lag_s = 2 * sc->sil.sensor_delay_s + 3 / sc->control_rate_hz;
  b.leader_speed_m_s = std::max({g.coordination.velocity_command_m_s.norm(), g.coordination.ascend_rate_m_s, g.coordination.descend_rate_m_s, g.coordination.zigzag_speed_m_s,
                                 g.coordination.circle_speed_m_s});
  std::map<std::string, std::pair<int, const GainSetSpec::Vehicle*>> follower_of;  // id -> (1-based index, spec vehicle)
  for (const auto& v : g.vehicles)
    if (v.role == "follower") follower_of[v.id] = {static_cast<int>(follower_of.size()) + 1, &v};
  // Where the follower's estimate, against the leader's, may place it at the
  // start: each receiver's own error, sigmas deviations per axis, for two
  // receivers (sqrt 2) in the plane (sqrt 2).
  b.start_error_m = 2 * b.sigmas * b.gps_own_sigma_m;
  const formation::PolarPartition& part = s.problem.partition;
  for (const auto& v : g.vehicles) {
    if (v.role != "follower") continue;
    // Relative to where the reference's start puts the slot (the leader's start, or in a chain the follower ahead's).
    const bool to_leader = v.reference == "leader";
    const Eigen::Vector2d reference_start = to_leader ? leader_start : vehicle(v.reference).initial_position.head<2>();
    const Eigen::Vector2d rel = vehicle(v.id).initial_position.head<2>() - reference_start - v.desired_offset_m.head<2>();
    b.reference.push_back(to_leader ? 0 : follower_of.at(v.reference).first);
    if (!(rel.norm() + b.start_error_m < part.horizon_radius()))
      (fw / "scenario").fail(b.scenario + ": follower \"" + v.id + "\" starts " + std::to_string(rel.norm()) + " m from its slot, and its estimate up to " +
                             std::to_string(b.start_error_m) + " m further: outside its partition's horizon (" +
                             std::to_string(part.horizon_radius()) + " m), which the abstraction does not cover");
    b.ids.push_back(v.id);
    b.start_from_slot.push_back(rel);
    std::vector<formation::CellIndex> regions;
    for (int c = 0; c < part.cell_count(); ++c) {
      const formation::CellIndex cell{c / part.sectors() + 1, c % part.sectors() + 1};
      // distance_to_cell is a lower bound: every cell truly that close is kept (and perhaps a few more).
      if (part.distance_to_cell(cell, rel) <= b.start_error_m) regions.push_back(cell);
    }
    b.starts.push_back(std::move(regions));
  }
  // Each follower's own GPS error (the error common to receivers close together
  // cancels between two followers, as the leader's error does: both read their
  // cells against the same broadcast leader state), the detector's band, and the
  // relative distance flown while a crossing is confirmed and while the
  // estimate lags (the leader's share of that lag is common to both, too).
  s.problem.position_uncertainty_m = b.sigmas * std::sqrt(2.0) * b.gps_own_sigma_m + b.detection_band_m + b.v_max_m_s * (b.tau_d_s + b.sensor_delay_s);
  s.flight = std::move(b);
}

// What the flight form's verdict takes as given: printed with it and in its
// JSON, so that it is never read as covering more (docs/des.md).
std::vector<std::string> flight_assumptions(const FlightBinding& b) {
  std::ostringstream gps;
  gps << "each receiver's own GPS error within " << b.sigmas << " standard deviations per axis (" << b.gps_own_sigma_m << " m each)";
  return {gps.str(),
          "every follower flies against the same leader state: the in-process executive's broadcast, or over UDP (hfc-fly vehicle) the "
          "newest state stamped a playout delay (sensor delay + 2.5 periods) before the tick; a tick at which a follower lacks that "
          "state (lost, or more than two periods late) is counted late in its summary (leader_frame.late_ticks) and not covered",
          "the followers start where the scenario starts them"};
}

// What a chain's verdict takes as given (docs/des.md "A chain").
std::vector<std::string> chain_assumptions(const FlightBinding& b) {
  std::ostringstream gps;
  gps << "each receiver's own GPS error within " << b.sigmas << " standard deviations per axis (" << b.gps_own_sigma_m << " m each)";
  std::ostringstream lag;
  lag << "a reference's state at most " << b.reference_lag_s << " s old when its follower flies it (over UDP a tick counted late is not covered)";
  return {gps.str(),
          "every follower stays within its partition's horizon of where its reference's state puts its slot (the abstraction's runs: "
          "its reference flies the velocity it sends, its commanded one)",
          lag.str(), "the followers start where the scenario starts them"};
}

}  // namespace

MultiFollowerSpec load_multi_follower_spec(const std::string& file) {
  const io::json j = io::read_json_file(file);
  const io::Where root{file, ""};
  io::only_keys(j, root, {"schema", "description", "partition", "shape", "separation_m", "position_uncertainty_m",
                          "flight", "resolution_m", "alarm_memory", "policy", "state_budget", "replay_walks"});
  if (io::string(io::member(j, root, "schema"), root / "schema") != "hfc.multi_follower_spec/1")
    (root / "schema").fail("unsupported schema (this build reads hfc.multi_follower_spec/1)");
  MultiFollowerSpec s;
  s.file = file;
  if (j.contains("flight")) {
    for (const char* k : {"partition", "shape", "separation_m", "position_uncertainty_m"})
      if (j.contains(k)) (root / k).fail("derived from \"flight\" (the gain-set spec and the scenario): leave it out");
    read_flight_binding(j["flight"], root / "flight", s);
  } else {
    FormationSpec partition;
    read_partition(io::member(j, root, "partition"), root / "partition", partition);
    if (partition.spherical) (root / "partition" / "kind").fail("multi-follower supervisors need a polar (2-D) partition");
    s.problem.partition = formation::PolarPartition(partition.R_m, partition.n_r, partition.n_theta, partition.convention);
    s.shape = read_formation_shape(io::member(j, root, "shape"), root / "shape");
    s.problem.offsets = formation::follower_offsets(s.shape);
    s.problem.separation_m = io::positive_number(io::member(j, root, "separation_m"), root / "separation_m");
    // The uncertainty carries where it comes from: a number alone is not accepted.
    const io::Where uw = root / "position_uncertainty_m";
    const io::json& u = io::member(j, root, "position_uncertainty_m");
    io::only_keys(u, uw, {"value", "provenance"});
    s.problem.position_uncertainty_m = io::number(io::member(u, uw, "value"), uw / "value");
    if (s.problem.position_uncertainty_m < 0) (uw / "value").fail("must be >= 0 (m)");
    if (io::string(io::member(u, uw, "provenance"), uw / "provenance").empty()) (uw / "provenance").fail("must say where the value comes from");
  }
  if (j.contains("resolution_m")) s.problem.resolution_m = io::positive_number(j["resolution_m"], root / "resolution_m");
  if (j.contains("alarm_memory")) {
    if (!j["alarm_memory"].is_boolean()) (root / "alarm_memory").fail("must be true or false");
    s.problem.alarm_memory = j["alarm_memory"].get<bool>();
  }
  const std::string policy = io::string(io::member(j, root, "policy"), root / "policy");
  if (policy == "priority") s.problem.policy = MultiFollowerProblem::Policy::Priority;
  else if (policy == "symmetric") s.problem.policy = MultiFollowerProblem::Policy::Symmetric;
  else (root / "policy").fail("must be \"priority\" or \"symmetric\"");
  if (j.contains("state_budget")) {
    const double b = io::number(j["state_budget"], root / "state_budget");
    if (b != std::floor(b) || b < 1000 || b > 1e8) (root / "state_budget").fail("an integer in 1000..1e8");
    s.state_budget = static_cast<std::size_t>(b);
  }
  if (j.contains("replay_walks")) {
    const double w = io::number(j["replay_walks"], root / "replay_walks");
    if (w != std::floor(w) || w < 1 || w > 10000) (root / "replay_walks").fail("an integer in 1..10000");
    s.replay_walks = static_cast<int>(w);
  }
  return s;
}

namespace {

// Nonconflict of the local modular supervisors, decided twice. "" when proved;
// otherwise why not (unproved, undecided or conflicting). Two computations
// that disagree throw: that is a fault of the tool, never a verdict.
std::string decide_nonconflict(const MultiFollowerSpec& spec, MultiFollowerReport& r) {
  const auto comps = r.supervisors.components();
  std::cerr << "[followers] deciding nonconflict (" << comps.size() << " supervisors)\n";
  if (spec.problem.policy == MultiFollowerProblem::Policy::Priority) {
    r.verdict = des::priority_nonconflict(r.supervisors, spec.state_budget);
    if (!r.verdict.proved) return "the priority certificate does not hold: " + r.verdict.reason;
    // The second computation: exact where the product is small, else the strategy on the whole product.
    const des::NonconflictVerdict exact = spec.shape.followers <= 3 ? des::verify_nonconflict(comps, spec.state_budget)
                                                                     : des::NonconflictVerdict{};
    if (exact.proved) {
      r.second_method = "exact compositional verification";
      r.second_result = exact.reason;
      if (!exact.nonconflicting) throw DesignError("the two computations disagree: the certificate holds, the exact check finds a conflict (" + exact.reason + ")");
    } else {
      const des::StrategyReplay replay = des::replay_priority_strategy(r.supervisors, spec.replay_walks, 200, 1);
      r.second_method = "the priority strategy replayed on the whole product (" + std::to_string(spec.replay_walks) + " random walks, seed 1)";
      r.second_result = replay.passed ? "every walk ended with every supervisor marked" : replay.failure;
      if (!replay.passed) throw DesignError("the two computations disagree: the certificate holds, the replay fails: " + replay.failure);
    }
  } else {
    r.verdict = des::verify_nonconflict(comps, spec.state_budget, des::CompositionOrder::SmallestProductFirst);
    const des::NonconflictVerdict other = des::verify_nonconflict(comps, spec.state_budget, des::CompositionOrder::InOrder);
    r.second_method = "exact compositional verification, the other composition order";
    r.second_result = other.reason;
    if (!r.verdict.proved || !other.proved)
      return "nonconflict not decided within the state budget of " + std::to_string(spec.state_budget) +
             " (the symmetric supervisors' exact check is exponential in the chain; try \"policy\": \"priority\")";
    if (r.verdict.nonconflicting != other.nonconflicting) throw DesignError("the two composition orders disagree");
    if (!r.verdict.nonconflicting) return "the supervisors conflict: " + r.verdict.reason;
  }
  return "";
}

}  // namespace

namespace {

// Every pair of a chain, by their horizons along it (MultiFollowerReport::chain).
void judge_chain(const MultiFollowerSpec& spec, MultiFollowerReport& r) {
  const FlightBinding& b = *spec.flight;
  const std::size_t n = b.ids.size();
  auto up = [&](int a) {
    std::set<int> members;
    for (int k = a; k != 0 && members.size() <= n; k = b.reference[static_cast<std::size_t>(k - 1)]) members.insert(k);
    return members;
  };
  auto depth = [&](int k) {  // 0 for the leader
    int d = 0;
    for (; k != 0 && d <= static_cast<int>(n); ++d) k = b.reference[static_cast<std::size_t>(k - 1)];
    return d;
  };
  // Follower j deviates from its reference's position by its horizon and the uncertainty, and its reference
  // moves (the leader's speed plus depth x v_max) while the state it read ages.
  auto deviation = [&](int j) {
    const int ref_depth = depth(b.reference[static_cast<std::size_t>(j - 1)]);
    return spec.problem.partition.horizon_radius() + spec.problem.position_uncertainty_m +
           (b.leader_speed_m_s + ref_depth * b.v_max_m_s) * b.reference_lag_s;
  };
  r.chain_separate = true;
  for (int a = 1; a <= static_cast<int>(n); ++a)
    for (int c = a + 1; c <= static_cast<int>(n); ++c) {
      MultiFollowerReport::ChainPair q;
      q.a = a, q.b = c;
      const std::set<int> ua = up(a), uc = up(c);
      std::set_symmetric_difference(ua.begin(), ua.end(), uc.begin(), uc.end(), std::back_inserter(q.deviating));
      q.slots_apart_m = (spec.problem.offsets[static_cast<std::size_t>(a - 1)] - spec.problem.offsets[static_cast<std::size_t>(c - 1)]).norm();
      q.clearance_m = q.slots_apart_m;
      for (int j : q.deviating) q.clearance_m -= deviation(j);
      q.apart = q.clearance_m >= spec.problem.separation_m;
      r.chain_separate = r.chain_separate && q.apart;
      r.chain.push_back(std::move(q));
    }
}

}  // namespace

MultiFollowerReport run_multi_follower_design(const MultiFollowerSpec& spec) {
  MultiFollowerReport r;
  r.spec = spec;
  if (spec.flight && spec.flight->chain) {
    // The DES pair verdicts read every follower's cells against one leader frame; a chain's do not.
    std::cerr << "[followers] a chain: every pair judged by its horizons along the chain\n";
    judge_chain(spec, r);
    return r;
  }
  std::cerr << "[followers] synthesising the supervisors of " << spec.shape.followers << " followers and their pairs\n";
  try {
    r.supervisors = des::local_modular_supervisors(spec.problem);
  } catch (const std::invalid_argument& e) {
    throw DesignError(spec.file + ": " + e.what());
  }
  if (const std::string why = decide_nonconflict(spec, r); !why.empty()) {
    // What a flown formation relies on is its own supervisors (below); its pair
    // supervisors are not flown, so their nonconflict is reported, not required.
    if (!spec.flight) throw DesignError(why);
    r.pair_supervisors_undecided = why;
  }
  if (spec.flight) {
    std::cerr << "[followers] do the own supervisors keep the pairs apart from the scenario's starts?\n";
    const auto product = des::own_supervisors_separate(spec.problem, r.supervisors, spec.flight->starts, des::SeparationMethod::Product);
    const auto independent = des::own_supervisors_separate(spec.problem, r.supervisors, spec.flight->starts, des::SeparationMethod::Independent);
    bool agree = product.separated == independent.separated && product.pairs.size() == independent.pairs.size();
    for (std::size_t i = 0; agree && i < product.pairs.size(); ++i) agree = product.pairs[i].separated == independent.pairs[i].separated;
    if (!agree) throw DesignError("the two computations of the own supervisors' separation disagree (reachable product against independent reachability)");
    r.own_separation = product;
    std::cerr << "[followers] the flyable pair supervisors (forced commands, given starts)\n";
    for (const auto& pr : product.pairs) {
      const auto& sk = r.supervisors.follower[static_cast<std::size_t>(pr.k - 1)];
      const auto& starts = spec.flight->starts;
      const auto on_alarm = des::forced_pair_supervisor(spec.problem, sk, pr.k, pr.l, starts[static_cast<std::size_t>(pr.k - 1)],
                                                        starts[static_cast<std::size_t>(pr.l - 1)], des::TurnRule::OnAlarm);
      if (on_alarm.certified != pr.separated)
        throw DesignError("followers " + std::to_string(pr.k) + " and " + std::to_string(pr.l) +
                          ": the flyable pair supervisor and the own supervisors' separation disagree (" +
                          (pr.separated ? "separated, but the pair supervisor is not certified: " + on_alarm.witness : "not separated, but certified") + ")");
      const auto free = des::forced_pair_supervisor(spec.problem, sk, pr.k, pr.l, starts[static_cast<std::size_t>(pr.k - 1)],
                                                    starts[static_cast<std::size_t>(pr.l - 1)], des::TurnRule::Free);
      r.flyable_pairs.push_back({pr.k, pr.l, on_alarm.certified, free.certified, free.arena_states, free.choice_states, !free.own_state_policy.empty()});
    }
  }
  return r;
}

nlohmann::json to_json(const MultiFollowerReport& r) {
  nlohmann::json pairs = nlohmann::json::array(), apart = nlohmann::json::array(), followers = nlohmann::json::array();
  for (std::size_t k = 0; k < r.spec.problem.offsets.size(); ++k)
    followers.push_back({{"follower", k + 1},
                         {"offset_m", {r.spec.problem.offsets[k].x(), r.spec.problem.offsets[k].y()}},
                         {"supervisor_states", k < r.supervisors.follower.size() ? nlohmann::json(r.supervisors.follower[k].states()) : nlohmann::json(nullptr)}});
  for (const auto& p : r.supervisors.pairs)
    pairs.push_back({{"followers", {p.k, p.l}},
                     {"supervisor_states", p.supervisor.states()},
                     {"unsafe_cell_pairs", p.unsafe_cell_pairs},
                     {"start_pairs", des::accepted_start_pairs(p)}});
  for (const auto& [k, l] : r.supervisors.apart) apart.push_back({k, l});
  nlohmann::json flight = nullptr;
  if (r.spec.flight && r.spec.flight->chain) {
    const FlightBinding& b = *r.spec.flight;
    nlohmann::json starts = nlohmann::json::array(), chain = nlohmann::json::array();
    for (std::size_t k = 0; k < b.ids.size(); ++k)
      starts.push_back({{"follower", k + 1}, {"id", b.ids[k]}, {"reference", b.reference[k] == 0 ? std::string("leader") : b.ids[static_cast<std::size_t>(b.reference[k] - 1)]},
                        {"from_slot_m", {b.start_from_slot[k].x(), b.start_from_slot[k].y()}}});
    for (const auto& q : r.chain)
      chain.push_back({{"followers", {q.a, q.b}}, {"deviating", q.deviating}, {"slots_apart_m", q.slots_apart_m}, {"clearance_m", q.clearance_m}, {"apart", q.apart}});
    flight = {{"gain_set_spec", b.gain_set_spec},
              {"scenario", b.scenario},
              {"references", "chain"},
              {"uncertainty", {{"position_uncertainty_m", r.spec.problem.position_uncertainty_m}, {"horizon_m", r.spec.problem.partition.horizon_radius()},
                               {"reference_lag_s", b.reference_lag_s}, {"leader_speed_m_s", b.leader_speed_m_s}, {"v_max_m_s", b.v_max_m_s}}},
              {"starts", starts},
              {"assumptions", chain_assumptions(b)},
              {"chain_pairs", chain},
              {"chain_separate", r.chain_separate},
              {"own_supervisors_separate", nullptr}};
  } else if (r.spec.flight && r.own_separation) {
    const FlightBinding& b = *r.spec.flight;
    nlohmann::json starts = nlohmann::json::array(), sep = nlohmann::json::array();
    for (std::size_t k = 0; k < b.ids.size(); ++k)
    {
      nlohmann::json regions = nlohmann::json::array();
      for (const auto& c : b.starts[k]) regions.push_back(des::region_name(c));
      starts.push_back({{"follower", k + 1}, {"id", b.ids[k]}, {"from_slot_m", {b.start_from_slot[k].x(), b.start_from_slot[k].y()}},
                        {"region", des::region_name(r.spec.problem.partition.cell_of(b.start_from_slot[k]))}, {"regions", regions}});
    }
    for (std::size_t i = 0; i < r.own_separation->pairs.size(); ++i) {
      const auto& p = r.own_separation->pairs[i];
      const auto& f = r.flyable_pairs[i];
      sep.push_back({{"followers", {p.k, p.l}}, {"separated", p.separated}, {"product_states", p.states},
                     {"witness", p.witness.empty() ? nlohmann::json(nullptr) : nlohmann::json(p.witness)},
                     {"flyable_pair_supervisor", {{"certified", f.certified_on_alarm},
                                                  {"certified_free_turn", f.certified_free_turn},
                                                  {"arena_states", f.arena_states},
                                                  {"choice_states", f.choice_states},
                                                  {"own_state_policy", f.own_state_policy}}}});
    }
    flight = {{"gain_set_spec", b.gain_set_spec},
              {"scenario", b.scenario},
              {"uncertainty", {{"sigmas", b.sigmas}, {"gps_own_sigma_m", b.gps_own_sigma_m}, {"detection_band_m", b.detection_band_m},
                               {"v_max_m_s", b.v_max_m_s}, {"tau_d_s", b.tau_d_s}, {"sensor_delay_s", b.sensor_delay_s}, {"start_error_m", b.start_error_m}}},
              {"starts", starts},
              {"refused_starts", r.own_separation->refused_starts},
              {"assumptions", flight_assumptions(b)},
              {"own_supervisors_separate", r.own_separation->separated},
              {"pairs", sep}};
  }
  return {{"schema", "hfc.multi_follower_verdict/1"},
          {"spec", r.spec.file},
          {"shape", formation::to_string(r.spec.shape.kind)},
          {"policy", r.spec.problem.policy == MultiFollowerProblem::Policy::Priority ? "priority" : "symmetric"},
          {"separation_m", r.spec.problem.separation_m},
          {"position_uncertainty_m", r.spec.problem.position_uncertainty_m},
          {"followers", followers},
          {"pairs", pairs},
          {"apart", apart},
          {"nonconflicting", r.pair_supervisors_undecided.empty() ? nlohmann::json(r.verdict.nonconflicting) : nlohmann::json(nullptr)},
          {"nonconflict_not_proved", r.pair_supervisors_undecided.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.pair_supervisors_undecided)},
          {"method", r.verdict.reason},
          {"largest_states", r.verdict.largest_states},
          {"second_method", r.second_method},
          {"second_result", r.second_result},
          {"flight", flight}};
}

std::string to_text(const MultiFollowerReport& r) {
  std::ostringstream o;
  const bool prio = r.spec.problem.policy == MultiFollowerProblem::Policy::Priority;
  o << "hfc multi-follower supervisors: " << r.spec.shape.followers << " followers, " << formation::to_string(r.spec.shape.kind)
    << ", " << r.spec.shape.spacing_m << " m spacing, separation " << r.spec.problem.separation_m << " m + 2 x "
    << r.spec.problem.position_uncertainty_m << " m uncertainty, " << (prio ? "priority" : "symmetric") << " policy\n";
  for (std::size_t k = 0; k < r.supervisors.follower.size(); ++k)
    o << "  follower " << k + 1 << " at (" << r.spec.problem.offsets[k].x() << ", " << r.spec.problem.offsets[k].y()
      << ") m: " << r.supervisors.follower[k].states() << " states\n";
  if (r.spec.flight && r.spec.flight->chain) {
    const FlightBinding& b = *r.spec.flight;
    o << "a chain: each follower flies relative to its reference; every pair judged by its horizons along the chain ("
      << r.spec.problem.partition.horizon_radius() << " m + " << r.spec.problem.position_uncertainty_m << " m of uncertainty per deviating follower, and its reference's motion over "
      << b.reference_lag_s << " s at up to " << b.leader_speed_m_s << " m/s + depth x " << b.v_max_m_s << " m/s)\n";
    for (std::size_t k = 0; k < b.ids.size(); ++k)
      o << "  " << b.ids[k] << " (follower " << k + 1 << ") references " << (b.reference[k] == 0 ? std::string("the leader") : b.ids[static_cast<std::size_t>(b.reference[k] - 1)])
        << ", starts (" << b.start_from_slot[k].x() << ", " << b.start_from_slot[k].y() << ") m from where its reference's start puts its slot\n";
    for (const auto& q : r.chain) {
      std::string dev;
      for (int d : q.deviating) dev += (dev.empty() ? "" : ", ") + b.ids[static_cast<std::size_t>(d - 1)];
      o << "  pair " << q.a << "-" << q.b << ": slots " << q.slots_apart_m << " m apart, deviating " << dev << ": clearance " << q.clearance_m << " m"
        << (q.apart ? " (apart)" : " (NOT apart: not judged further)") << "\n";
    }
    for (const std::string& a : chain_assumptions(b)) o << "  assumes " << a << "\n";
    o << "every pair of the chain kept apart: " << (r.chain_separate ? "yes (by their horizons along the chain)" : "NO") << "\n";
    return o.str();
  }
  for (const auto& p : r.supervisors.pairs)
    o << "  pair " << p.k << "-" << p.l << ": " << p.supervisor.states() << " states, " << p.unsafe_cell_pairs
      << " cell pairs too close, takes the two from " << des::accepted_start_pairs(p) << " of "
      << r.spec.problem.partition.cell_count() * r.spec.problem.partition.cell_count() << " pairs of initial regions\n";
  o << "  " << r.supervisors.apart.size() << " pairs whose horizons cannot meet (no supervisor needed)\n";
  if (r.pair_supervisors_undecided.empty()) {
    o << "nonconflicting: yes (" << r.verdict.reason << "; largest automaton " << r.verdict.largest_states << " states)\n";
    o << "confirmed by " << r.second_method << ": " << r.second_result << "\n";
  } else {
    o << "pair supervisors' nonconflict: not proved (" << r.pair_supervisors_undecided << "); they are not flown\n";
  }
  if (r.spec.flight && r.own_separation) {
    const FlightBinding& b = *r.spec.flight;
    o << "flown: " << b.scenario << " with " << b.gain_set_spec << "\n  uncertainty " << r.spec.problem.position_uncertainty_m << " m = "
      << b.sigmas << " x sqrt(2) x " << b.gps_own_sigma_m << " m (own GPS) + " << b.detection_band_m << " m (detection band) + "
      << b.v_max_m_s << " m/s x (" << b.tau_d_s << " + " << b.sensor_delay_s << ") s (detection delay, sensor delay)\n";
    for (std::size_t k = 0; k < b.ids.size(); ++k)
      o << "  " << b.ids[k] << " (follower " << k + 1 << ") starts in " << des::region_name(r.spec.problem.partition.cell_of(b.start_from_slot[k]))
        << ", (" << b.start_from_slot[k].x() << ", " << b.start_from_slot[k].y() << ") m from its slot; its estimate within "
        << b.start_error_m << " m: " << b.starts[k].size() << " start regions\n";
    for (const std::string& a : flight_assumptions(b)) o << "  assumes " << a << "\n";
    for (int f : r.own_separation->refused_starts) o << "  follower " << f << ": its own supervisor does not take it from every region of its start set\n";
    bool free_turn_helps = false;
    for (std::size_t i = 0; i < r.own_separation->pairs.size(); ++i) {
      const auto& p = r.own_separation->pairs[i];
      const auto& f = r.flyable_pairs[i];
      o << "  pair " << p.k << "-" << p.l << ": " << (p.separated ? "kept apart by the own supervisors (" + std::to_string(p.states) + " product states)"
                                                         : "NOT kept apart: " + p.witness + " are reachable together") << "\n";
      o << "    flyable pair supervisor: " << (f.certified_on_alarm ? "certified" : "not certified") << "; with a free turn: "
        << (f.certified_free_turn ? "certified" : "not certified") << " (" << f.choice_states << " of " << f.arena_states
        << " states with a choice" << (f.certified_free_turn ? (f.own_state_policy ? ", a policy of its own state suffices" : ", needs follower " + std::to_string(p.k) + "'s events") : "")
        << ")\n";
      free_turn_helps = free_turn_helps || (!p.separated && f.certified_free_turn);
    }
    o << "own supervisors keep every pair separated from these starts: "
      << (r.own_separation->separated ? "yes (reachable product, confirmed by independent reachability and by the flyable pair supervisors)"
          : free_turn_helps ? "NO; a pair supervisor with a free turn would (not flown: it needs a follower-to-follower link)"
                            : "NO, and no flyable pair supervisor would keep them apart either (nothing a follower may command changes it)")
      << "\n";
  }
  return o.str();
}

}  // namespace hfc
