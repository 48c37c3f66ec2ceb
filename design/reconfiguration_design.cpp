#include "design/reconfiguration_design.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>

#include "analysis/reach_time.hpp"
#include "design/formation_design.hpp"
#include "design/gain_set_export.hpp"
#include "analysis/des_verification.hpp"
#include "design/json_io.hpp"
#include "synthesis/des/multi_follower.hpp"
#include "synthesis/state_space.hpp"

namespace hfc {

namespace {

// The second computation of a path distance: both segments sampled at m + 1
// points. An upper bound on the closed form, above it by at most one step.
double sampled_distance(const Eigen::Vector2d& a0, const Eigen::Vector2d& a1, const Eigen::Vector2d& b0, const Eigen::Vector2d& b1, int m) {
  double d = INFINITY;
  for (int i = 0; i <= m; ++i) {
    const Eigen::Vector2d a = a0 + (a1 - a0) * (static_cast<double>(i) / m);
    for (int j = 0; j <= m; ++j) d = std::min(d, (a - (b0 + (b1 - b0) * (static_cast<double>(j) / m))).norm());
  }
  return d;
}

constexpr int kSamples = 400;

// What a certificate takes as given, printed with it.
constexpr const char* kAssumesOnTime =
    "each step begins with every follower's supervisor keeping ring 1 of its previous slot (its estimate within ring 1's radius + the "
    "detection band + v_max tau_d of it): the mission steps on time, not on that condition, so the flight measures it; and every follower "
    "steps at once (one mission clock: exact in process, over UDP within the spread of StartMission's arrival)";
// The cells of p within `radius` of `at` (partition frame): where a step may start a follower (a lower bound of
// the distance, so every cell that near is in).
std::vector<formation::CellIndex> cells_near(const formation::PolarPartition& p, const Eigen::Vector2d& at, double radius) {
  std::vector<formation::CellIndex> out;
  for (int c = 0; c < p.cell_count(); ++c) {
    const formation::CellIndex cell{c / p.sectors() + 1, c % p.sectors() + 1};
    if (p.distance_to_cell(cell, at) <= radius) out.push_back(cell);
  }
  return out;
}

// The reach barrier (ReconfigurationReport::ReachBarrier): the gain set's formation design, its supervisor's
// decision table, and per stage the bound from every region a follower's estimate may begin it in (stage 0: the
// binding's starts; later: within `start_radius` of the previous slot), against the time its task gives it.
ReconfigurationReport::ReachBarrier reach_barrier(const ReconfigurationSpec& spec, const ReconfigurationReport& r, double start_radius) {
  const FlightBinding& b = *spec.followers.flight;
  ReconfigurationReport::ReachBarrier out;
  out.judged = true;
  const GainSetCandidate c = build_gain_set_candidate(load_gain_set_spec(b.gain_set_spec));
  if (!c.formation || !c.formation->table) {
    out.worst = "the gain set's formation design failed: " + c.formation_error;
    return out;
  }
  const formation::PolarPartition& p = c.formation->table->partition;
  const formation::PolarPartition& q = spec.followers.problem.partition;
  if (p.rings() != q.rings() || p.sectors() != q.sectors() || p.horizon_radius() != q.horizon_radius())
    throw DesignError("internal: " + b.gain_set_spec + "'s formation design and the flight binding's partition differ");
  const des::DecisionTable table = des::decision_table(c.closed_loop);
  std::map<std::string, formation::ReachTimeBound> by_leader;  // the bound depends on the slot only through the leader's cell
  const int steps = r.plan.steps, last = static_cast<int>(r.stages.size()) - 1;
  for (int s = 0; s <= last; ++s) {
    double bound = 0;
    std::string worst;
    for (std::size_t k = 0; k < r.stages[static_cast<std::size_t>(s)].size(); ++k) {
      const Eigen::Vector2d slot = r.stages[static_cast<std::size_t>(s)][k];
      const Eigen::Vector2d leader = -slot;
      const std::string key = leader.norm() < p.horizon_radius() * (1 - 1e-9) ? des::region_name(p.cell_of(leader)) : "beyond";
      auto it = by_leader.find(key);
      if (it == by_leader.end())
        it = by_leader.emplace(key, formation::reach_time_bound(table, c.cells, *c.formation->table, c.tau_d_s, c.smoothing_s, c.detection_band_m, leader)).first;
      const formation::ReachTimeBound& rb = it->second;
      auto unbounded = [&](const std::string& why) {
        out.first_late = b.ids[k] + " at step " + std::to_string(s) + ": " + why;
        if (s == 0) out.worst = out.first_late, out.bound_s = std::numeric_limits<double>::infinity();
        return out;
      };
      if (!rb.certified()) return unbounded("not bounded: " + (rb.unbounded.empty() ? rb.first_over : rb.unbounded));
      const std::vector<formation::CellIndex> starts =
          s == 0 ? b.starts[k] : cells_near(p, r.stages[static_cast<std::size_t>(s - 1)][k] - slot, start_radius);
      for (const formation::CellIndex& cell : starts) {
        const auto from = rb.by_start.find(des::region_name(cell));
        if (cell.ring > 1 && from == rb.by_start.end()) return unbounded("the supervisor has no start in " + des::region_name(cell));
        const double t = cell.ring == 1 ? 0 : from->second;
        if (t > bound || worst.empty()) bound = std::max(bound, t), worst = b.ids[k] + " from " + des::region_name(cell);
      }
    }
    out.stage_bound_s.push_back(bound);
    // The time its task gives the stage: at_s, step_s, the return's hold; the last is held to the end.
    const double given = s == 0 ? spec.at_s : s == last ? std::numeric_limits<double>::infinity() : s == steps && spec.return_after_s > 0 ? spec.return_after_s : spec.step_s;
    if (s == 0) out.bound_s = bound, out.worst = worst, out.holds = bound <= given;
    if (!(bound <= given) && out.first_late.empty())
      out.first_late = "step " + std::to_string(s) + ": " + worst + " may need " + std::to_string(bound) + " s, its task gives " + std::to_string(given) + " s";
  }
  out.every_stage = out.first_late.empty();
  return out;
}

constexpr const char* kAssumesEveryStage =
    "; that start is bounded for the abstraction's runs: every follower reaches ring 1 of each step's slot within the time its task gives "
    "it, from wherever the previous step may leave it (reach_barrier, analysis/reach_time.hpp)";
constexpr const char* kAssumesBarrier =
    "; and no follower leaves its first slot before every follower has reached ring 1 of it: at_s is at least the bound on the time to ring "
    "1 from every start region (reach_barrier: the abstraction's runs, analysis/reach_time.hpp), so out of step a follower at step 0 is "
    "judged formed and the approach is step 0's own verdict";
constexpr const char* kAssumesOnRing1 =
    "each follower takes a step only once its estimate is in ring 1 of the slot it leaves (enforced onboard: the mission's tasks end "
    "\"until\": \"ring_1\"), so within ring 1's radius of it, inside the certificate's starts (ring 1's radius + the detection band + "
    "v_max tau_d); followers may fly different steps, and every interacting pair at every two steps is judged";

}  // namespace

ReconfigurationSpec load_reconfiguration_spec(const std::string& file) {
  const io::json j = io::read_json_file(file);
  const io::Where root{file, ""};
  io::only_keys(j, root, {"schema", "description", "followers", "to", "at_s", "step_max_m", "step_s", "advance", "return_after_s"});
  if (io::string(io::member(j, root, "schema"), root / "schema") != "hfc.reconfiguration_spec/1")
    (root / "schema").fail("unsupported schema (this build reads hfc.reconfiguration_spec/1)");
  ReconfigurationSpec s;
  s.file = file;
  const std::string followers = io::resolve_path(file, io::string(io::member(j, root, "followers"), root / "followers"));
  s.followers = load_multi_follower_spec(followers);
  if (s.followers.flight && s.followers.flight->chain)
    (root / "followers").fail(followers + ": a chain (interface.references \"chain\"): reconfiguration is planned and certified for followers referenced to the leader only");
  if (!s.followers.flight)
    (root / "followers").fail(followers + " has no \"flight\" binding: a reconfiguration is planned for a formation that flies");
  s.to = read_formation_shape(io::member(j, root, "to"), root / "to", s.followers.shape.followers);
  s.at_s = io::positive_number(io::member(j, root, "at_s"), root / "at_s");
  s.step_max_m = io::positive_number(io::member(j, root, "step_max_m"), root / "step_max_m");
  s.step_s = io::positive_number(io::member(j, root, "step_s"), root / "step_s");
  if (j.contains("advance")) {
    const std::string a = io::string(j["advance"], root / "advance");
    if (a == "on_ring_1") s.advance = ReconfigurationSpec::Advance::OnRing1;
    else if (a != "on_time") (root / "advance").fail("expected \"on_time\" or \"on_ring_1\", got \"" + a + "\"");
  }
  if (j.contains("return_after_s")) s.return_after_s = io::positive_number(j["return_after_s"], root / "return_after_s");
  return s;
}

ReconfigurationReport run_reconfiguration_design(const ReconfigurationSpec& spec) {
  ReconfigurationReport r;
  r.spec = spec;
  const des::MultiFollowerProblem& p = spec.followers.problem;
  const FlightBinding& b = *spec.followers.flight;
  r.from = p.offsets;
  r.to = formation::follower_offsets(spec.to);
  // Between steps a follower is anywhere in ring 1 of a slot on its path (radius r_2), its true position within u
  // of where its supervisor places it: two paths must be the separation + 2 (r_2 + u) apart, a path and the leader as much.
  r.clearance_m = p.separation_m + 2 * (p.partition.r(2) + p.position_uncertainty_m);
  try {
    r.plan = formation::plan_reconfiguration(r.from, r.to, spec.step_max_m, r.clearance_m);
  } catch (const std::invalid_argument& e) {
    throw DesignError(spec.file + ": /to: " + e.what());
  }
  // The second computation: every pair's and every path's distance to the leader, sampled.
  r.sampled_least_pair_m = r.sampled_least_leader_m = INFINITY;
  const std::size_t n = r.from.size();
  auto end = [&](std::size_t k) { return r.to[static_cast<std::size_t>(r.plan.slot_of[k])]; };
  double resolution = 0;
  for (std::size_t k = 0; k < n; ++k) {
    resolution = std::max(resolution, (end(k) - r.from[k]).norm() / kSamples);
    r.sampled_least_leader_m = std::min(r.sampled_least_leader_m, sampled_distance(Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), r.from[k], end(k), kSamples));
    for (std::size_t l = k + 1; l < n; ++l)
      r.sampled_least_pair_m = std::min(r.sampled_least_pair_m, sampled_distance(r.from[k], end(k), r.from[l], end(l), kSamples));
  }
  auto agree = [&](double closed, double sampled) { return sampled >= closed - 1e-9 && sampled <= closed + resolution + 1e-9; };
  if ((n > 1 && !agree(r.plan.least_pair_distance_m, r.sampled_least_pair_m)) || !agree(r.plan.least_leader_distance_m, r.sampled_least_leader_m))
    throw DesignError("internal: the path distances disagree (closed form " + std::to_string(r.plan.least_pair_distance_m) + " / " +
                      std::to_string(r.plan.least_leader_distance_m) + " m, sampled " + std::to_string(r.sampled_least_pair_m) + " / " +
                      std::to_string(r.sampled_least_leader_m) + " m): no plan printed");
  // Each step starts a follower anywhere in ring 1 of its last slot, its estimate up to the start error further:
  // all of it inside the new slot's horizon, or the abstraction does not cover the step.
  r.stages.push_back(r.from);
  for (const auto& step : r.plan.offsets) r.stages.push_back(step);
  if (spec.return_after_s > 0) {  // back along the same paths: the assignment's clearance holds either way
    for (int s = r.plan.steps - 2; s >= 0; --s) r.stages.push_back(r.plan.offsets[static_cast<std::size_t>(s)]);
    r.stages.push_back(r.from);
  }
  for (std::size_t s = 1; s < r.stages.size(); ++s)
    for (std::size_t k = 0; k < n; ++k) r.largest_step_m = std::max(r.largest_step_m, (r.stages[s][k] - r.stages[s - 1][k]).norm());
  r.horizon_need_m = r.largest_step_m + p.partition.r(2) + b.start_error_m;
  if (!(r.horizon_need_m < p.partition.horizon_radius()))
    throw DesignError(spec.file + ": /step_max_m: a step of " + std::to_string(r.largest_step_m) + " m from anywhere in ring 1 (" +
                      std::to_string(p.partition.r(2)) + " m) with the estimate's start error (" + std::to_string(b.start_error_m) +
                      " m) may leave a follower outside its new partition's horizon (" + std::to_string(p.partition.horizon_radius()) + " m)");
  // Each step as the own supervisors fly it (docs/des.md "Reconfiguration"). A step starts a follower whose
  // supervisor keeps ring 1 of its previous slot: its estimate (the frame the cells are read in; u then covers the
  // truth) in ring 1, or up to the detection band and v_max tau_d beyond it before a crossing is confirmed. On
  // ring 1 the step waits for the estimate itself in ring 1, within these starts.
  const double start_radius = p.partition.r(2) + b.detection_band_m + b.v_max_m_s * b.tau_d_s;
  // Step 0 is the formation before the first move: the gain set's slots from the scenario's starts (the start
  // sets of the flight binding, as `hfc-design followers` judges them).
  r.certified = true;
  const bool on_ring1 = spec.advance == ReconfigurationSpec::Advance::OnRing1;
  std::cerr << "[reconfigure] the time to ring 1 of every step's slot (the gain set's formation design)\n";
  r.reach_barrier = reach_barrier(spec, r, start_radius);
  std::vector<des::MultiFollowerProblem> stages;
  std::vector<des::LocalModularSupervisors> stage_own;
  std::vector<std::vector<std::vector<formation::CellIndex>>> stage_starts;
  const int last_stage = static_cast<int>(r.stages.size()) - 1;
  for (int s = 0; s <= last_stage; ++s) {
    std::cerr << "[reconfigure] step " << s << " of " << last_stage << ": do the own supervisors keep the pairs apart?\n";
    des::MultiFollowerProblem ps = p;
    ps.offsets = r.stages[static_cast<std::size_t>(s)];
    const std::vector<Eigen::Vector2d>& prev = r.stages[static_cast<std::size_t>(std::max(0, s - 1))];
    std::vector<std::vector<formation::CellIndex>> starts(n);
    if (s == 0) starts = b.starts;
    for (std::size_t k = 0; s > 0 && k < n; ++k) starts[k] = cells_near(ps.partition, prev[k] - ps.offsets[k], start_radius);
    std::vector<double>& reach = r.stage_reach_m.emplace_back(n, 0.0);
    for (std::size_t k = 0; k < n; ++k)
      for (const formation::CellIndex& c : starts[k]) reach[k] = std::max(reach[k], ps.partition.r(c.ring + 1));
    // With the barrier, out of step a follower at step 0 is one in ring 1 of its slot (it steps on no sooner).
    std::vector<std::vector<formation::CellIndex>> formed(n);
    for (std::size_t k = 0; s == 0 && r.reach_barrier.holds && k < n; ++k) formed[k] = cells_near(ps.partition, Eigen::Vector2d::Zero(), start_radius);
    des::LocalModularSupervisors own;
    try {
      own = des::own_supervisors(ps);
    } catch (const std::invalid_argument& e) {
      throw DesignError(spec.file + ": step " + std::to_string(s) + ": " + e.what());
    }
    const auto product = des::own_supervisors_separate(ps, own, starts, des::SeparationMethod::Product);
    const auto independent = des::own_supervisors_separate(ps, own, starts, des::SeparationMethod::Independent);
    bool agree = product.separated == independent.separated && product.pairs.size() == independent.pairs.size();
    for (std::size_t i = 0; agree && i < product.pairs.size(); ++i) agree = product.pairs[i].separated == independent.pairs[i].separated;
    if (!agree) throw DesignError("internal: step " + std::to_string(s) + ": the two computations of the own supervisors' separation disagree");
    ReconfigurationReport::Step v;
    v.step = s;
    v.separated = product.separated;
    v.pairs = static_cast<int>(product.pairs.size());
    v.apart = static_cast<int>(own.apart.size());
    for (const auto& pr : product.pairs) {
      v.product_states += pr.states;
      if (!pr.separated && v.witness.empty()) v.witness = pr.witness;
    }
    if (!product.refused_starts.empty()) v.witness = "follower " + std::to_string(product.refused_starts.front()) + "'s supervisor refuses a start region";
    r.certified = r.certified && v.separated;
    r.step_verdicts.push_back(std::move(v));
    if (on_ring1)
      stages.push_back(std::move(ps)), stage_own.push_back(std::move(own)),
          stage_starts.push_back(s == 0 && r.reach_barrier.holds ? std::move(formed) : std::move(starts));
  }
  if (on_ring1) {
    std::cerr << "[reconfigure] followers out of step: every pair at every two of the " << stages.size() << " stages\n";
    const auto product = des::own_supervisors_separate_out_of_step(stages, stage_own, stage_starts, des::SeparationMethod::Product);
    const auto independent = des::own_supervisors_separate_out_of_step(stages, stage_own, stage_starts, des::SeparationMethod::Independent);
    bool agree = product.separated == independent.separated && product.pairs.size() == independent.pairs.size() && product.apart == independent.apart;
    for (std::size_t i = 0; agree && i < product.pairs.size(); ++i) agree = product.pairs[i].separated == independent.pairs[i].separated;
    if (!agree) throw DesignError("internal: the two computations of the out-of-step separation disagree");
    auto& o = r.out_of_step;
    o.judged = true;
    o.separated = product.separated;
    o.apart = product.apart;
    o.combinations = static_cast<int>(product.pairs.size()) + product.apart;
    for (const auto& pr : product.pairs) {
      o.product_states += pr.states;
      if (!pr.separated && o.witness.empty())
        o.witness = pr.witness + " (follower " + std::to_string(pr.k) + " at step " + std::to_string(pr.stage_k) + ", follower " +
                    std::to_string(pr.l) + " at step " + std::to_string(pr.stage_l) + ")";
    }
    if (!product.refused_starts.empty())
      o.witness = "follower " + std::to_string(product.refused_starts.front().second) + "'s supervisor refuses a start region at step " +
                  std::to_string(product.refused_starts.front().first);
    r.certified = r.certified && o.separated;
  }
  // One mission per follower: the gain set's slot until at_s, then a step every step_s (on ring 1: at least), the
  // last held (with a return: the new shape held return_after_s, then the steps back, the gain set's slot held).
  for (std::size_t k = 0; k < n; ++k) {
    io::json tasks = io::json::array();
    tasks.push_back({{"mode", "Formation"}, {"duration_s", spec.at_s}});
    if (on_ring1) tasks.back()["until"] = "ring_1";
    for (std::size_t s = 1; s < r.stages.size(); ++s) {
      io::json t = {{"mode", "Formation"}, {"offset_m", {r.stages[s][k].x(), r.stages[s][k].y(), 0.0}}};
      if (s + 1 < r.stages.size()) {
        t["duration_s"] = s == static_cast<std::size_t>(r.plan.steps) ? spec.return_after_s : spec.step_s;  // the new shape held, then back
        if (on_ring1) t["until"] = "ring_1";
      }
      tasks.push_back(t);
    }
    std::ostringstream d;
    d << "Generated by hfc-design reconfigure " << spec.file << ": follower " << b.ids[k] << " keeps its slot of the gain set for "
      << spec.at_s << " s, then moves to slot " << r.plan.slot_of[k] + 1 << " of the " << formation::to_string(spec.to.kind) << " in "
      << r.plan.steps << " steps of " << spec.step_s << " s"
      << (on_ring1 ? " or more: each once its estimate is in ring 1 of the slot it leaves" : "");
    if (spec.return_after_s > 0) d << ", holds it " << spec.return_after_s << " s and steps back to its slot of the gain set the same way";
    d << " (docs/des.md, Reconfiguration).";
    r.missions.push_back({{"schema", "hfc.mission/1"}, {"name", "reconfigure_" + b.ids[k]}, {"description", d.str()}, {"tasks", tasks}});
  }
  return r;
}

io::json to_json(const ReconfigurationReport& r) {
  const FlightBinding& b = *r.spec.followers.flight;
  io::json followers = io::json::array();
  for (std::size_t k = 0; k < r.from.size(); ++k) {
    const Eigen::Vector2d& to = r.to[static_cast<std::size_t>(r.plan.slot_of[k])];
    followers.push_back({{"id", b.ids[k]}, {"from_m", {r.from[k].x(), r.from[k].y()}}, {"slot", r.plan.slot_of[k] + 1},
                         {"to_m", {to.x(), to.y()}}, {"path_m", (to - r.from[k]).norm()}});
  }
  auto who = [&](int k) { return k < 0 ? std::string("leader") : b.ids[static_cast<std::size_t>(k)]; };
  io::json steps = io::json::array();
  for (const auto& v : r.step_verdicts)
    steps.push_back({{"step", v.step}, {"separated", v.separated}, {"pairs", v.pairs}, {"apart", v.apart}, {"product_states", v.product_states},
                     {"witness", v.witness.empty() ? io::json(nullptr) : io::json(v.witness)}});
  return {{"schema", "hfc.reconfiguration_plan/1"},
          {"spec", r.spec.file},
          {"from", formation::to_string(r.spec.followers.shape.kind)},
          {"to", formation::to_string(r.spec.to.kind)},
          {"clearance_m", r.clearance_m},
          {"separation_m", r.spec.followers.problem.separation_m},
          {"position_uncertainty_m", r.spec.followers.problem.position_uncertainty_m},
          {"ring1_radius_m", r.spec.followers.problem.partition.r(2)},
          {"followers", followers},
          {"longest_path_m", r.plan.longest_path_m},
          {"total_path_m", r.plan.total_path_m},
          {"least_pair_distance_m", r.plan.least_pair_distance_m},
          {"least_leader_distance_m", r.plan.least_leader_distance_m},
          {"closest", {who(r.plan.closest_k), who(r.plan.closest_l)}},
          {"sampled", {{"least_pair_distance_m", r.sampled_least_pair_m}, {"least_leader_distance_m", r.sampled_least_leader_m}, {"samples", kSamples}}},
          {"steps", r.plan.steps},
          {"return_after_s", r.spec.return_after_s > 0 ? io::json(r.spec.return_after_s) : io::json(nullptr)},
          {"stages", r.stages.size()},
          {"step_s", r.spec.step_s},
          {"at_s", r.spec.at_s},
          {"largest_step_m", r.largest_step_m},
          {"horizon_need_m", r.horizon_need_m},
          {"horizon_m", r.spec.followers.problem.partition.horizon_radius()},
          {"step_verdicts", steps},
          {"advance", r.out_of_step.judged ? "on_ring_1" : "on_time"},
          {"out_of_step", !r.out_of_step.judged ? io::json(nullptr)
                                                : io::json{{"separated", r.out_of_step.separated},
                                                           {"combinations", r.out_of_step.combinations},
                                                           {"apart", r.out_of_step.apart},
                                                           {"product_states", r.out_of_step.product_states},
                                                           {"witness", r.out_of_step.witness.empty() ? io::json(nullptr) : io::json(r.out_of_step.witness)}}},
          {"reach_barrier", !r.reach_barrier.judged ? io::json(nullptr)
                                                     : io::json{{"bound_s", std::isfinite(r.reach_barrier.bound_s) ? io::json(r.reach_barrier.bound_s) : io::json(nullptr)},
                                                                {"worst", r.reach_barrier.worst},
                                                                {"holds", r.reach_barrier.holds},
                                                                {"stage_bounds_s", r.reach_barrier.stage_bound_s},
                                                                {"every_stage", r.reach_barrier.every_stage},
                                                                {"first_late", r.reach_barrier.first_late.empty() ? io::json(nullptr) : io::json(r.reach_barrier.first_late)}}},
          {"certified", r.certified},
          {"assumes", !r.out_of_step.judged ? std::string(kAssumesOnTime) + (r.reach_barrier.every_stage ? kAssumesEveryStage : "")
                                            : std::string(kAssumesOnRing1) + (r.reach_barrier.holds ? kAssumesBarrier : "")}};
}

std::string to_text(const ReconfigurationReport& r) {
  const FlightBinding& b = *r.spec.followers.flight;
  std::ostringstream o;
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "reconfiguration: %s -> %s, %zu followers; clearance %.2f m = separation %.2f m + 2 x (ring 1 %.2f m + uncertainty %.2f m)\n",
                formation::to_string(r.spec.followers.shape.kind).c_str(), formation::to_string(r.spec.to.kind).c_str(), r.from.size(),
                r.clearance_m, r.spec.followers.problem.separation_m, r.spec.followers.problem.partition.r(2),
                r.spec.followers.problem.position_uncertainty_m);
  o << buf;
  for (std::size_t k = 0; k < r.from.size(); ++k) {
    const Eigen::Vector2d& to = r.to[static_cast<std::size_t>(r.plan.slot_of[k])];
    std::snprintf(buf, sizeof buf, "  %s: (%.2f, %.2f) -> slot %d (%.2f, %.2f), path %.2f m\n", b.ids[k].c_str(), r.from[k].x(), r.from[k].y(),
                  r.plan.slot_of[k] + 1, to.x(), to.y(), (to - r.from[k]).norm());
    o << buf;
  }
  std::snprintf(buf, sizeof buf, "paths: two at least %.2f m apart (sampled %.2f m), at least %.2f m from the leader (sampled %.2f m): clear of %.2f m\n",
                r.plan.least_pair_distance_m, r.sampled_least_pair_m, r.plan.least_leader_distance_m, r.sampled_least_leader_m, r.clearance_m);
  o << buf;
  std::snprintf(buf, sizeof buf,
                "steps: %d every %g s from %g s, each at most %.2f m (+ ring 1 %.2f m + start error %.2f m = %.2f m, inside the %.2f m horizon)\n",
                r.plan.steps, r.spec.step_s, r.spec.at_s, r.largest_step_m, r.spec.followers.problem.partition.r(2),
                r.spec.followers.flight->start_error_m, r.horizon_need_m, r.spec.followers.problem.partition.horizon_radius());
  o << buf;
  if (r.spec.return_after_s > 0)
    o << "return: the new shape held " << r.spec.return_after_s << " s, then " << r.plan.steps
      << " steps back along the same paths to the gain set's slots (steps " << r.plan.steps + 1 << " to " << r.stages.size() - 1 << ")\n";
  for (const auto& v : r.step_verdicts) {
    o << "  step " << v.step << ": " << v.pairs << " interacting pairs (" << v.apart << " apart), " << v.product_states << " product states: "
      << (v.separated ? "kept apart by the own supervisors" : "NOT kept apart: " + v.witness) << "\n";
  }
  const auto& x = r.out_of_step;
  if (x.judged)
    o << "  out of step (a follower at one step, another at a different one): " << x.combinations - x.apart << " interacting combinations ("
      << x.apart << " apart), " << x.product_states << " product states: "
      << (x.separated ? "kept apart by the own supervisors" : "NOT kept apart: " + x.witness) << "\n";
  if (const auto& g = r.reach_barrier; g.judged) {
    o << "  time to ring 1 from the starts: ";
    if (std::isfinite(g.bound_s)) {
      std::snprintf(buf, sizeof buf, "at most %.1f s (%s)", g.bound_s, g.worst.c_str());
      o << buf << (g.holds ? ", before the first step at " : ", after the first step at ") << r.spec.at_s << " s"
        << (!x.judged ? "\n" : g.holds ? ": step 0 judged formed out of step\n" : ": step 0 judged from the starts out of step\n");
    } else {
      o << "not bounded (" << g.worst << ")" << (x.judged ? ": step 0 judged from the starts out of step" : "") << "\n";
    }
    if (g.stage_bound_s.size() > 1) {
      const double later = *std::max_element(g.stage_bound_s.begin() + 1, g.stage_bound_s.end());
      std::snprintf(buf, sizeof buf, "  time to ring 1 of each later step's slot: at most %.1f s; ", later);
      o << buf << (g.every_stage ? "every step within its task (each begins formed, for the abstraction's runs)\n" : "not within its task: " + g.first_late + "\n");
    }
  }
  o << (r.certified ? std::string("certified: the own supervisors keep every pair apart in every step") +
                          (x.judged ? " and at every two steps" : "") + " (reachable product, confirmed by independent reachability)"
                    : std::string("NOT CERTIFIED: a step's own supervisors may bring two followers closer than the separation"))
    << (x.judged ? std::string("; assumes each follower steps only once its estimate is in ring 1 of the slot it leaves (enforced: the missions' "
                               "tasks end \"until\": \"ring_1\")") +
                       (r.reach_barrier.holds ? ", and, for step 0, that every follower reaches ring 1 within the bound (the abstraction's runs)\n" : "\n")
                 : std::string("; assumes each step begins with every follower keeping ring 1 of its previous slot (the mission steps on time: ") +
                       (r.reach_barrier.every_stage ? "within the bound for the abstraction's runs, " : "") +
                       "measured in flight) and every follower steps at once (one mission clock)\n");
  return o.str();
}

std::vector<std::string> write_reconfiguration_missions(const ReconfigurationReport& r, const std::string& dir) {
  std::vector<std::string> written;
  const FlightBinding& b = *r.spec.followers.flight;
  for (std::size_t k = 0; k < r.missions.size(); ++k) {
    const std::string path = (std::filesystem::path(dir) / (b.ids[k] + ".json")).string();
    try {
      io::write_file_atomically(path, r.missions[k].dump(1) + "\n");
    } catch (const std::exception&) {
      for (const std::string& w : written) std::filesystem::remove(w);
      throw;
    }
    written.push_back(path);
  }
  return written;
}

}  // namespace hfc
