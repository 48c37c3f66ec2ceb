#include "design/obstacle_certificate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <sstream>

#include "design/gain_set_export.hpp"
#include "design/json_io.hpp"
#include "design/plant_model.hpp"
#include "flight/position_hold.hpp"
#include "flight/sil_scenario.hpp"
#include "synthesis/state_space.hpp"

namespace hfc {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool same_task(const flight::MissionTask& a, const flight::MissionTask& b) {
  return a.mode == b.mode && a.duration_s == b.duration_s && a.has_offset == b.has_offset && (a.offset_m - b.offset_m).norm() < 1e-9 &&
         a.until_ring1 == b.until_ring1;
}
bool same_tasks(const std::vector<flight::MissionTask>& a, const std::vector<flight::MissionTask>& b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), same_task);
}

constexpr const char* kAssumes =
    "every receiver's GPS error within `sigmas` standard deviations per axis (own and common errors together); no fault (the envelope "
    "then bounds every vehicle's speed by sqrt 2 velocity_max); the leader at its initial position until its mission starts, and its hold "
    "reference dragged by the band at most leader_drag_tolerance_m off its nominal track (the GPS error drags it a little, a wind "
    "beyond the hold's authority far: the leader's mission written with the certificate limits it, the fault HoldDrag then stops the "
    "leader where it is, and what follows is not certified); the followers' supervisors' runs as the abstraction describes them (no off-model detection: a follower's ring "
    "never grows within a stage); and each step's timing as the plan states it (on ring 1: every step's time to ring 1 within the reach "
    "barrier's bound, or the stage unbounded in time; on time: each step begins with ring 1 kept, as the plan's certificate assumes)";

// What the two certificates share: the scenario checked against the flight
// binding (its followers flying `mission_ok`'s missions from the binding's
// starts about `slots`, one leader), the leader's nominal track and the
// margins, then every vehicle judged. `windows(k, tm)` gives follower k's
// stages (window, slot, cells' reach without the margin), its mission
// starting at tm.
using MissionCheck = std::function<std::string(std::size_t k, const flight::Mission& m)>;  // "" or why not
using StageWindows = std::function<std::vector<analysis::ClearanceWindow>(std::size_t k, double tm)>;

ObstacleCertificate certify(const FlightBinding& b, const std::vector<Eigen::Vector2d>& slots, const std::string& scenario_file,
                            const MissionCheck& mission_ok, const StageWindows& windows) {
  const flight::ScenarioLoad sl = flight::load_scenario(scenario_file);
  if (!sl) throw DesignError(sl.error);
  const flight::Scenario& sc = *sl;
  auto fail = [&](const std::string& why) { throw DesignError(scenario_file + ": " + why); };
  if (sc.obstacles.empty()) fail("/obstacles: none declared, nothing to certify");
  if (!(sc.separation_m > 0)) fail("/separation_m: the scenario declares no clearance to keep");
  if (sc.sil.gps_sigma_m != b.gps_own_sigma_m || sc.sil.sensor_delay_s != b.sensor_delay_s)
    fail("/gps, /sensor_delay_s: differ from the flight binding's scenario " + b.scenario + " (the starts and the uncertainty come from it)");
  ObstacleCertificate c;
  c.scenario = scenario_file;
  c.separation_m = sc.separation_m;
  c.assumes = kAssumes;
  for (const flight::WindStep& w : sc.sil.wind_steps) c.scenario_wind_m_s = std::max(c.scenario_wind_m_s, w.wind_m_s.head<2>().norm());

  // The vehicles: the binding's followers flying the missions judged, and one leader.
  const std::size_t n = b.ids.size();
  std::vector<const flight::ScenarioVehicle*> follower(n, nullptr);
  const flight::ScenarioVehicle* leader = nullptr;
  for (const auto& v : sc.vehicles) {
    const auto it = std::find(b.ids.begin(), b.ids.end(), v.id);
    if (it != b.ids.end()) follower[static_cast<std::size_t>(it - b.ids.begin())] = &v;
    else if (leader) fail("/vehicles: " + leader->id + " and " + v.id + " are both outside the formation: one leader expected");
    else leader = &v;
  }
  if (!leader) fail("/vehicles: no leader (every vehicle is one of the formation's followers)");
  for (std::size_t k = 0; k < n; ++k) {
    if (!follower[k]) fail("/vehicles: follower " + b.ids[k] + " of the formation is missing");
    if (const std::string why = mission_ok(k, follower[k]->mission); !why.empty())
      fail("/vehicles: " + b.ids[k] + "'s mission " + follower[k]->mission_file + " " + why);
    const Eigen::Vector2d from_slot = (follower[k]->initial_position - leader->initial_position).head<2>() - slots[k];
    if ((from_slot - b.start_from_slot[k]).norm() > 1e-6)
      fail("/vehicles: " + b.ids[k] + " starts elsewhere relative to its slot than in the flight binding's scenario " + b.scenario);
  }

  // The margins (docs/des.md "Obstacles").
  const GainSetSpec g = load_gain_set_spec(b.gain_set_spec);
  const flight::CoordinationParameters& cp = g.coordination;
  const PlantModel model = load_plant_model(sc.model_file);
  ObstacleCertificate::Margins& m = c.margins;
  const double period = 1.0 / sc.control_rate_hz, sensing = sc.sil.sensor_delay_s + sc.sil.sensor_period_s;
  const double coordination_step = sc.stack.coordination_every * period, task_slack = (sc.stack.supervision_every + 1) * period;
  m.speed_bound_m_s = std::sqrt(2.0) * model.envelope.velocity_max_m_s;
  m.gps_m = b.sigmas * std::sqrt(2.0) * std::hypot(sc.sil.gps_sigma_m, sc.gps_common_sigma_m);
  const Eigen::Vector2d v_cmd = cp.velocity_command_m_s.head<2>();
  if (leader->virtual_fixed) {
    c.leader_track = {{0, kInf, leader->initial_position.head<2>(), Eigen::Vector2d::Zero()}};  // it stands still, exactly
  } else {
    for (const auto& t : leader->mission.tasks)
      if (t.mode != flight::CoordinationMode::Vel)
        fail("/vehicles: the leader " + leader->id + "'s mission " + leader->mission_file + " flies " + flight::to_string(t.mode) +
             ": only Vel tasks have a nominal track the hold band bounds");
    if (leader->mission.tasks.empty()) fail("/vehicles: the leader " + leader->id + " has an empty mission");
    if ((cp.hold_axes & (flight::kHoldX | flight::kHoldY)) != (flight::kHoldX | flight::kHoldY) || !(cp.hold_band_m > 0))
      fail("the leader's gain set (" + b.gain_set_spec + ") holds no horizontal position: nothing bounds its track from the commanded one");
    m.leader_entries = static_cast<int>(leader->mission.tasks.size());
    c.leader_hold_wind_m_s = position_hold_wind_authority(build_gain_set_candidate(g)).steady_wind_m_s;
    m.hold_band_m = std::sqrt(2.0) * cp.hold_band_m;
    const double t0 = leader->start_mission_s;
    c.leader_track = {{0, t0, leader->initial_position.head<2>(), Eigen::Vector2d::Zero()}, {t0, kInf, leader->initial_position.head<2>(), v_cmd}};
    if (!(t0 > 0)) c.leader_track.erase(c.leader_track.begin()), c.leader_track.front().t0_s = 0;
    // The hold reference starts at the entry estimate (a from the initial position, late by up to the task
    // slack and the sensing delay at the commanded speed); each later entry restarts it at the estimate, up to the
    // band further; between coordination steps the estimate moves on at up to V.
    m.leader_estimate_m = m.gps_m + v_cmd.norm() * (task_slack + sensing) + m.leader_entries * (m.hold_band_m + m.speed_bound_m_s * coordination_step);
  }
  m.leader_true_m = m.leader_estimate_m + (leader->virtual_fixed ? 0 : m.gps_m + m.speed_bound_m_s * sensing);
  // A follower: its truth from its estimate (a, the sensing delay at V), its estimate from the cells of its
  // partition (the detection band and v_max tau_d before a crossing is confirmed), the partition's centre (the
  // leader's state as received, up to the reference lag old, at up to V) from the leader's nominal track.
  m.follower_m = m.gps_m + m.speed_bound_m_s * sensing + b.detection_band_m + b.v_max_m_s * b.tau_d_s + m.leader_estimate_m +
                 m.speed_bound_m_s * (2 * sc.sil.sensor_delay_s + 3 * period);

  auto judge = [&](ObstacleCertificate::Entry e, const analysis::ClearanceWindow& w, const flight::Obstacle& o) {
    try {
      e.clearance = analysis::window_clearance(c.leader_track, w, {o.center_m, o.radius_m});
    } catch (const std::logic_error& x) {
      throw DesignError(std::string("internal: ") + x.what() + " (" + e.vehicle + ", " + o.id + "): no verdict printed");
    }
    e.from_s = w.from_s, e.to_s = w.to_s, e.reach_m = w.reach_m, e.obstacle = o.id;
    e.clear = e.clearance.closed_m > sc.separation_m;  // strictly: a certified plan leaves the leader a drag tolerance > 0
    return e;
  };
  for (const flight::Obstacle& o : sc.obstacles) {  // a virtual leader does not fly (the flight judges flying vehicles only)
    if (leader->virtual_fixed) break;
    ObstacleCertificate::Entry e;
    e.vehicle = leader->id;
    c.entries.push_back(judge(e, {0, kInf, Eigen::Vector2d::Zero(), m.leader_true_m}, o));
  }
  for (std::size_t k = 0; k < n; ++k) {
    ObstacleCertificate::Entry worst;
    bool any = false;
    c.windows.push_back(windows(k, follower[k]->start_mission_s));
    for (std::size_t s = 0; s < c.windows.back().size(); ++s) {
      analysis::ClearanceWindow& w = c.windows.back()[s];
      w.reach_m += m.follower_m;
      for (const flight::Obstacle& o : sc.obstacles) {
        ObstacleCertificate::Entry e;
        e.vehicle = b.ids[k], e.stage = static_cast<int>(s);
        e = judge(e, w, o);
        if (!any || e.clearance.closed_m < worst.clearance.closed_m) worst = e, any = true;
      }
    }
    c.entries.push_back(worst);
  }
  c.certified = std::all_of(c.entries.begin(), c.entries.end(), [](const auto& e) { return e.clear; });
  c.leader_drag_tolerance_m = kInf;
  for (const auto& e : c.entries) c.leader_drag_tolerance_m = std::min(c.leader_drag_tolerance_m, e.clearance.closed_m - sc.separation_m);
  if (c.certified && !leader->virtual_fixed) {
    // The mission file as flown (its tasks are the nominal track), with the tolerance as its limit.
    c.leader_id = leader->id;
    c.leader_mission = io::read_json_file(leader->mission_file);
    char why[96];
    std::snprintf(why, sizeof why, " Hold drag limited to the obstacle certificate's tolerance, %.3f m, for ", c.leader_drag_tolerance_m);
    c.leader_mission["description"] = c.leader_mission.value("description", leader->mission_file) + why + scenario_file + ".";
    c.leader_mission["hold_drag_limit_m"] = c.leader_drag_tolerance_m;
    const flight::MissionLoad back = flight::parse_mission(c.leader_mission.dump(), leader->mission_file);
    if (!back || !same_tasks(back->tasks, leader->mission.tasks))
      throw DesignError("internal: the leader's mission with its limit does not load as flown: " + back.error);
  }
  return c;
}

// The cells a follower's supervisor may take it to from `starts`: the outer radius of their outermost ring
// (the region rule never moves it outwards).
double starts_reach(const formation::PolarPartition& p, const std::vector<formation::CellIndex>& starts) {
  double r = 0;
  for (const formation::CellIndex& c : starts) r = std::max(r, p.r(c.ring + 1));
  return r;
}

}  // namespace

ObstacleCertificate certify_obstacle_clearance(const ReconfigurationReport& plan, const std::string& scenario_file) {
  const FlightBinding& b = *plan.spec.followers.flight;
  const MissionCheck mission_ok = [&](std::size_t k, const flight::Mission& flown) -> std::string {
    const flight::MissionLoad m = flight::parse_mission(plan.missions[k].dump(), scenario_file);
    if (!m) throw DesignError("internal: the plan's mission for " + b.ids[k] + " does not load: " + m.error);
    return same_tasks(flown.tasks, m->tasks) ? "" : "is not the plan's (hfc-design reconfigure " + plan.spec.file + " --out DIR writes it)";
  };
  // Stage s is flown from its step's earliest time to the next step's latest. A step comes its task's time after
  // the last (on ring 1: at most the larger of that and the stage's bound to ring 1), plus a supervision step and
  // a tick; stage 0 from the start of the flight.
  const flight::ScenarioLoad sl = flight::load_scenario(scenario_file);
  if (!sl) throw DesignError(sl.error);
  const double task_slack = (sl->stack.supervision_every + 1) / sl->control_rate_hz;
  const bool on_ring1 = plan.spec.advance == ReconfigurationSpec::Advance::OnRing1;
  const int last = static_cast<int>(plan.stages.size()) - 1;
  const StageWindows windows = [&](std::size_t k, double tm) {
    std::vector<analysis::ClearanceWindow> out;
    double earliest = 0, latest = tm;
    for (int s = 0; s <= last; ++s) {
      const double task = s == 0 ? plan.spec.at_s : s == last ? kInf : s == plan.plan.steps && plan.spec.return_after_s > 0 ? plan.spec.return_after_s : plan.spec.step_s;
      const auto& bounds = plan.reach_barrier.stage_bound_s;
      const double bound = static_cast<std::size_t>(s) < bounds.size() ? bounds[static_cast<std::size_t>(s)] : kInf;
      const double next_earliest = (s == 0 ? tm : earliest) + task;
      const double next_latest = latest + (on_ring1 ? std::max(task, bound) : task) + task_slack;
      out.push_back({earliest, s == last ? kInf : next_latest, plan.stages[static_cast<std::size_t>(s)][k], plan.stage_reach_m[static_cast<std::size_t>(s)][k]});
      earliest = next_earliest, latest = next_latest;
    }
    return out;
  };
  return certify(b, plan.stages[0], scenario_file, mission_ok, windows);
}

ObstacleCertificate certify_obstacle_clearance(const MultiFollowerReport& formation, const std::string& scenario_file) {
  const MultiFollowerSpec& spec = formation.spec;
  if (!spec.flight) throw DesignError(spec.file + ": no \"flight\" binding: an obstacle clearance is certified for a formation that flies");
  const FlightBinding& b = *spec.flight;
  if (b.chain)
    throw DesignError(spec.file + ": a chain (interface.references \"chain\"): its followers' deviations add up along it, which the obstacle certificate does not bound");
  // A formation keeping its gain set's slots: Formation tasks that move no slot, for the whole flight.
  const MissionCheck mission_ok = [&](std::size_t k, const flight::Mission& m) -> std::string {
    if (m.tasks.empty()) return "is empty";
    for (const flight::MissionTask& t : m.tasks)
      if (t.mode != flight::CoordinationMode::FormationVel || (t.has_offset && (t.offset_m.head<2>() - spec.problem.offsets[k]).norm() > 1e-9))
        return "flies other than Formation at its gain set's slot (a reconfiguration is certified by hfc-design reconfigure --obstacles)";
    return "";
  };
  const StageWindows windows = [&](std::size_t k, double) {
    return std::vector<analysis::ClearanceWindow>{{0, kInf, spec.problem.offsets[k], starts_reach(spec.problem.partition, b.starts[k])}};
  };
  return certify(b, spec.problem.offsets, scenario_file, mission_ok, windows);
}

nlohmann::json to_json(const ObstacleCertificate& c) {
  nlohmann::json entries = nlohmann::json::array();
  auto time = [](double t) { return std::isfinite(t) ? nlohmann::json(t) : nlohmann::json(nullptr); };
  for (const auto& e : c.entries)
    entries.push_back({{"vehicle", e.vehicle}, {"obstacle", e.obstacle}, {"stage", e.stage < 0 ? nlohmann::json(nullptr) : nlohmann::json(e.stage)},
                       {"from_s", e.from_s}, {"to_s", time(e.to_s)}, {"reach_m", e.reach_m}, {"clearance_m", e.clearance.closed_m},
                       {"at_s", e.clearance.t_s}, {"sampled_clearance_m", e.clearance.sampled_m}, {"resolution_m", e.clearance.resolution_m},
                       {"clear", e.clear}});
  const auto& m = c.margins;
  return {{"scenario", c.scenario},
          {"separation_m", c.separation_m},
          {"margins", {{"gps_m", m.gps_m}, {"hold_band_m", m.hold_band_m}, {"leader_entries", m.leader_entries}, {"speed_bound_m_s", m.speed_bound_m_s},
                       {"leader_estimate_m", m.leader_estimate_m}, {"leader_true_m", m.leader_true_m}, {"follower_m", m.follower_m}}},
          {"entries", entries},
          {"leader_drag_tolerance_m", c.leader_drag_tolerance_m},
          {"leader_hold_wind_m_s", std::isfinite(c.leader_hold_wind_m_s) ? nlohmann::json(c.leader_hold_wind_m_s) : nlohmann::json(nullptr)},
          {"scenario_wind_m_s", c.scenario_wind_m_s},
          {"leader_mission", c.leader_mission},
          {"certified", c.certified},
          {"assumes", c.assumes}};
}

std::string write_leader_mission(const ObstacleCertificate& c, const std::string& dir) {
  if (c.leader_mission.is_null()) return "";
  const std::string path = (std::filesystem::path(dir) / (c.leader_id + ".json")).string();
  io::write_file_atomically(path, c.leader_mission.dump(1) + "\n");
  return path;
}

std::string to_text(const ObstacleCertificate& c) {
  std::ostringstream o;
  char buf[320];
  const auto& m = c.margins;
  std::snprintf(buf, sizeof buf,
                "obstacles (%s): the leader within %.2f m of its nominal track (GPS %.2f m twice, hold band %.2f m x %d, delays at %.2f m/s); "
                "a follower within its cells + %.2f m of the track + its slot\n",
                c.scenario.c_str(), m.leader_true_m, m.gps_m, m.hold_band_m, m.leader_entries, m.speed_bound_m_s, m.follower_m);
  o << buf;
  for (const auto& e : c.entries) {
    std::snprintf(buf, sizeof buf, "  %s from %s: at least %.2f m clear (sampled %.2f m; %s, %.0f to %s s, reach %.2f m): %s\n", e.vehicle.c_str(),
                  e.obstacle.c_str(), e.clearance.closed_m, e.clearance.sampled_m,
                  e.stage < 0 || (e.from_s == 0 && !std::isfinite(e.to_s)) ? "whole flight" : ("step " + std::to_string(e.stage)).c_str(),
                  e.from_s, std::isfinite(e.to_s) ? std::to_string(static_cast<long>(e.to_s)).c_str() : "end", e.reach_m,
                  e.clear ? "clear" : "NOT CLEAR of the separation");
    o << buf;
  }
  if (c.certified && m.leader_entries == 0) {  // a virtual leader stands exactly where it is: no hold, no drag
    std::snprintf(buf, sizeof buf, "obstacle clearance certified against %g m about a virtual leader (%.2f m to spare)", c.separation_m, c.leader_drag_tolerance_m);
    o << buf;
  } else if (c.certified) {
    std::snprintf(buf, sizeof buf, "obstacle clearance certified against %g m for a leader hold drag up to %.2f m ", c.separation_m, c.leader_drag_tolerance_m);
    o << buf;
    if (std::isfinite(c.leader_hold_wind_m_s)) {
      std::snprintf(buf, sizeof buf, "(its hold settles without drag in steady winds up to %.2f m/s)", c.leader_hold_wind_m_s);
      o << buf;
    } else {
      o << "(no wind reaches its held outputs in the model)";
    }
  } else {
    o << "obstacle clearance NOT CERTIFIED against " << c.separation_m << " m";
  }
  if (m.leader_entries > 0 && c.scenario_wind_m_s > c.leader_hold_wind_m_s) {
    std::snprintf(buf, sizeof buf,
                  "; the scenario's steady wind, %.2f m/s, exceeds what the leader's hold rejects (%.2f m/s): its drag grows while it blows, "
                  "and past the limit the flight ends in HoldDrag",
                  c.scenario_wind_m_s, c.leader_hold_wind_m_s);
    o << buf;
  }
  o << "; assumes " << c.assumes << "\n";
  return o.str();
}

}  // namespace hfc
