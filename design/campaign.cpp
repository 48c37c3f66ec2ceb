#include "design/campaign.hpp"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>
#include <thread>

#include <nlopt.hpp>

#include "common/read_file.hpp"
#include "common/sha256.hpp"
#include "design/gain_set_reach_time.hpp"
#include "design/json_io.hpp"
#include "flight/sil_scenario.hpp"
#include "synthesis/des/formation_supervisors.hpp"
#include "synthesis/state_space.hpp"

namespace hfc::campaign {

using io::json;

namespace {

// SplitMix64 (Steele, Lea and Flood 2014): a sample's seed from the campaign's
// seed and its index, well mixed and independent of any library's generator.
std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
// Uniform in [0, 1) from 53 random bits (the same on every standard library, unlike std::uniform_real_distribution).
double unit(std::uint64_t& state) { return static_cast<double>((state = splitmix64(state)) >> 11) * 0x1.0p-53; }

std::string num(double x) {
  if (!std::isfinite(x)) return "";
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}
std::string hex(const std::array<std::uint8_t, 32>& d) {
  static const char* digits = "0123456789abcdef";
  std::string o;
  for (std::uint8_t b : d) o += digits[b >> 4], o += digits[b & 15];
  return o;
}
json maybe(double x) { return x < 0 ? json(nullptr) : json(x); }
double or_minus_one(const json& j, const char* key) { return j.at(key).is_null() ? -1.0 : j.at(key).get<double>(); }

std::vector<std::string> followers(const flight::GainSet& g, const json& scenario) {
  std::vector<std::string> f;
  for (const json& v : scenario.at("vehicles")) {
    const flight::VehicleGains* vg = g.vehicle(v.at("id").get<std::string>());
    if (vg && vg->role == "follower") f.push_back(vg->id);
  }
  return f;
}

}  // namespace

Point monte_carlo_point(const CampaignSpec& c, long index) {
  Point p;
  p.index = index;
  p.scenario = static_cast<std::size_t>(index / c.samples_per_scenario);
  p.seed = splitmix64(splitmix64(c.seed) ^ static_cast<std::uint64_t>(index));
  std::uint64_t state = p.seed;
  p.u.resize(box_coordinates(c.uncertainties).size());
  for (double& x : p.u) x = unit(state);
  return p;
}

double SampleResult::objective(Criterion c) const {
  switch (c) {
    case Criterion::MinSeparation: return separation_lost ? -kLostSeparationObjective : min_true_separation_m < 0 ? 1e9 : min_true_separation_m;
    case Criterion::TimeToRing1: return reached ? -time_to_ring1_s : -2 * duration_s;
    case Criterion::KeepingError: return reached ? -keeping_error_m : -1e3;
    case Criterion::VelocityMargin: return std::isnan(velocity_margin_m_s) ? 0.0 : velocity_margin_m_s;
    case Criterion::MinObstacleClearance:
      return obstacle_clearance_lost ? -kLostSeparationObjective : std::min(min_obstacle_clearance_m, 1e9);
    case Criterion::ReachBoundRatio: return reach_bound_ratio < 0 ? 0.0 : -reach_bound_ratio;
  }
  return 0;
}

json SampleResult::to_json() const {
  json params = json::array();
  for (const auto& [n, v] : parameters) params.push_back({n, v});
  return {{"index", point.index}, {"scenario", point.scenario}, {"seed", point.seed}, {"u", point.u}, {"parameters", params},
          {"reached", reached}, {"kept", kept}, {"fault", fault}, {"success", success}, {"time_to_ring1_s", maybe(time_to_ring1_s)},
          {"min_true_separation_m", maybe(min_true_separation_m)}, {"separation_lost", separation_lost}, {"obstacle_violations", obstacle_violations},
          {"min_obstacle_clearance_m", std::isfinite(min_obstacle_clearance_m) ? json(min_obstacle_clearance_m) : json(nullptr)},
          {"obstacle_clearance_lost", obstacle_clearance_lost}, {"leader_hold_drag_m", leader_hold_drag_m}, {"keeping_error_m", maybe(keeping_error_m)},
          {"velocity_margin_m_s", std::isnan(velocity_margin_m_s) ? json(nullptr) : json(velocity_margin_m_s)},
          {"saturation_share", saturation_share}, {"invariant_violation_ticks", invariant_violation_ticks}, {"detections", detections},
          {"off_model_detections", off_model_detections}, {"blend_cuts", blend_cuts}, {"reach_bound_ratio", maybe(reach_bound_ratio)},
          {"reach_bound_s", maybe(reach_bound_s)}, {"duration_s", duration_s}};
}

SampleResult SampleResult::from_json(const json& j) {
  try {
    SampleResult r;
    r.point.index = j.at("index").get<long>();
    r.point.scenario = j.at("scenario").get<std::size_t>();
    r.point.seed = j.at("seed").get<std::uint64_t>();
    r.point.u = j.at("u").get<std::vector<double>>();
    for (const json& p : j.at("parameters")) r.parameters.emplace_back(p.at(0).get<std::string>(), p.at(1).get<double>());
    r.reached = j.at("reached").get<bool>();
    r.kept = j.at("kept").get<bool>();
    r.fault = j.at("fault").get<std::string>();
    r.success = j.at("success").get<bool>();
    r.time_to_ring1_s = or_minus_one(j, "time_to_ring1_s");
    r.min_true_separation_m = or_minus_one(j, "min_true_separation_m");
    r.separation_lost = j.at("separation_lost").get<bool>();
    r.obstacle_violations = j.at("obstacle_violations").get<int>();
    r.min_obstacle_clearance_m = j.at("min_obstacle_clearance_m").is_null() ? std::numeric_limits<double>::infinity() : j["min_obstacle_clearance_m"].get<double>();
    r.obstacle_clearance_lost = j.at("obstacle_clearance_lost").get<bool>();
    r.leader_hold_drag_m = j.at("leader_hold_drag_m").get<double>();
    r.keeping_error_m = or_minus_one(j, "keeping_error_m");
    r.velocity_margin_m_s = j.at("velocity_margin_m_s").is_null() ? std::numeric_limits<double>::quiet_NaN() : j["velocity_margin_m_s"].get<double>();
    r.saturation_share = j.at("saturation_share").get<double>();
    r.invariant_violation_ticks = j.at("invariant_violation_ticks").get<long>();
    r.detections = j.at("detections").get<long>();
    r.off_model_detections = j.at("off_model_detections").get<long>();
    r.blend_cuts = j.at("blend_cuts").get<long>();
    r.reach_bound_ratio = or_minus_one(j, "reach_bound_ratio");
    r.reach_bound_s = or_minus_one(j, "reach_bound_s");
    r.duration_s = j.at("duration_s").get<double>();
    return r;
  } catch (const json::exception& e) {
    throw DesignError(std::string("a sample row: ") + e.what());
  }
}

namespace {

// The abstraction's time-to-ring-1 bound for where the follower's formation started (0: in ring 1; -1: not
// known: no formation, no start, or no finite bound). One bound per set, follower and slot, computed once
// (a 3-D set's takes about a second) and shared by the campaign's threads.
double start_bound(const flight::GainSet& g, const flight::VehicleRunSummary& v) {
  const flight::VehicleGains* vg = g.vehicle(v.id);
  if (!vg || !vg->formation || v.formation_start_cell < 0) return -1;
  const flight::FormationGains& f = *vg->formation;
  static std::mutex mutex;
  static std::map<std::string, std::shared_ptr<const formation::ReachTimeBound>> cache;
  const Eigen::Vector3d& o = v.formation_start_offset_m;
  const std::string key = g.digest + "|" + v.id + "|" + num(o.x()) + "," + num(o.y()) + "," + num(o.z());
  std::shared_ptr<const formation::ReachTimeBound> bound;
  {
    std::lock_guard<std::mutex> lock(mutex);
    auto& slot = cache[key];
    if (!slot) slot = std::make_shared<const formation::ReachTimeBound>(reach_time_bound_of(f, o));
    bound = slot;
  }
  if (!bound->certified()) return -1;
  const int c = v.formation_start_cell, S = f.n_theta, K = f.spherical ? f.n_phi : 1;
  if (c / (S * K) == 0) return 0;  // ring 1
  const std::string region = f.spherical ? des::region_name(formation::SphericalCellIndex{c / (S * K) + 1, (c / K) % S + 1, c % K + 1})
                                         : des::region_name(formation::CellIndex{c / S + 1, c % S + 1});
  const auto it = bound->by_start.find(region);
  return it == bound->by_start.end() ? -1 : it->second;
}

}  // namespace

json point_scenario(const CampaignSpec& c, const flight::GainSet& g, const Point& p) {
  const std::string label = p.index >= 0 ? "sample " + std::to_string(p.index) : "search evaluation " + std::to_string(-p.index);
  return sample_scenario(c, p.scenario, p.u, p.noise_seed(), p.pattern_seed(), followers(g, c.scenarios.at(p.scenario)), label);
}

SampleResult fly_point(const CampaignSpec& c, const flight::GainSet& g, const Point& p, const std::string& log_dir) {
  const json sj = point_scenario(c, g, p);
  const flight::ScenarioLoad s = flight::parse_scenario(sj.dump(), c.scenario_files.at(p.scenario));
  if (!s) throw DesignError("sample " + std::to_string(p.index) + ": " + s.error);
  flight::RunOptions ro;
  ro.write_logs = !log_dir.empty();
  flight::RunSummary run;
  try {
    run = flight::run_scenario(*s, g, log_dir.empty() ? "." : log_dir, {}, ro);
  } catch (const std::invalid_argument& e) {
    throw DesignError("sample " + std::to_string(p.index) + ": " + e.what());
  }
  SampleResult r;
  r.point = p;
  r.parameters = sample_parameters(c, p.u, sj);
  r.duration_s = s->duration_s;
  r.reached = r.kept = true;  // over the followers below (vacuous where there is none)
  double first_fault = std::numeric_limits<double>::infinity();
  const std::vector<std::string> fs = followers(g, c.scenarios.at(p.scenario));
  // A NaN distance is kept as "lost", never skipped: skipping it let a diverged
  // sample's separation vanish from the aggregate and the export gate.
  auto take_separation = [&r](double d) {
    if (std::isnan(d)) r.separation_lost = true;
    else if (d >= 0 && std::isfinite(d)) r.min_true_separation_m = r.min_true_separation_m < 0 ? d : std::min(r.min_true_separation_m, d);
  };
  for (const flight::PairSeparation& ps : run.pairs) take_separation(ps.min_true_separation_m);
  for (const flight::VehicleRunSummary& v : run.vehicles) {
    if (v.fault != flight::FaultCause::None && v.fault_time_s < first_fault) first_fault = v.fault_time_s, r.fault = flight::to_string(v.fault);
    if (v.ticks > 0) r.saturation_share = std::max(r.saturation_share, static_cast<double>(v.saturated_ticks) / static_cast<double>(v.ticks));
    r.invariant_violation_ticks += v.invariant_violation_ticks;
    if (std::find(fs.begin(), fs.end(), v.id) == fs.end()) {
      r.leader_hold_drag_m = std::max(r.leader_hold_drag_m, v.hold_reference_drag_m);
      continue;
    }
    r.detections += v.detections, r.off_model_detections += v.resynchronisations, r.blend_cuts += v.blend_cuts;
    if (v.time_to_ring1_s < 0) r.reached = false;
    else r.time_to_ring1_s = std::max(r.time_to_ring1_s, v.time_to_ring1_s);
    // Not reached (yet): judged once the flight has outlasted the bound, the ratio then a lower bound of the true one.
    const double bound = start_bound(g, v), elapsed = v.time_to_ring1_s >= 0 ? v.time_to_ring1_s : r.duration_s - v.formation_start_s;
    if (bound > 0 && (v.time_to_ring1_s >= 0 || (v.formation_start_s >= 0 && elapsed > bound)) && elapsed / bound > r.reach_bound_ratio)
      r.reach_bound_ratio = elapsed / bound, r.reach_bound_s = bound;
    // Every slot a reconfiguration moved the follower to must be reached too: "kept" counts only once ring 1 is
    // reached, so a follower that never reached its new slot (flown away in a wind, say) had looked kept.
    for (const auto& moved : v.reconfigurations)
      if (moved.time_to_ring1_s < 0) r.reached = false;
    take_separation(v.min_true_separation_m);
    r.keeping_error_m = std::max(r.keeping_error_m, v.worst_true_distance_after_ring1_m);
    if (v.max_ring_after_ring1 > c.kept_ring) r.kept = false;
    if (!std::isnan(v.velocity_bound_margin_m_s) && !(v.velocity_bound_margin_m_s >= r.velocity_margin_m_s))
      r.velocity_margin_m_s = v.velocity_bound_margin_m_s;  // a NaN held so far (none yet) is replaced
  }
  if (!r.reached) r.time_to_ring1_s = -1, r.keeping_error_m = -1, r.kept = false;
  r.obstacle_violations = run.obstacle_violations();
  for (const flight::ObstacleClearance& oc : run.clearances) {
    if (oc.lost()) r.obstacle_clearance_lost = true;
    else r.min_obstacle_clearance_m = std::min(r.min_obstacle_clearance_m, oc.min_clearance_m);
  }
  r.success = r.reached && r.kept && r.fault == "none" && !r.separation_lost && r.obstacle_violations == 0;
  return r;
}

// ---------------------------------------------------------------------------
// Clopper-Pearson through the regularised incomplete beta function I_x(a, b):
// the lower bound is the alpha/2 quantile of Beta(k, n - k + 1), the upper the
// 1 - alpha/2 quantile of Beta(k + 1, n - k).

namespace {

// Continued fraction for I_x(a, b) (modified Lentz), valid for x < (a + 1) / (a + b + 2).
double beta_continued_fraction(double a, double b, double x) {
  constexpr double tiny = 1e-300;
  double c = 1, d = 1 - (a + b) * x / (a + 1);
  if (std::fabs(d) < tiny) d = tiny;
  d = 1 / d;
  double h = d;
  for (int m = 1; m <= 100000; ++m) {  // converges in O(sqrt(max(a, b))) terms
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((a + m2 - 1) * (a + m2));
    d = 1 + aa * d, c = 1 + aa / c;
    if (std::fabs(d) < tiny) d = tiny;
    if (std::fabs(c) < tiny) c = tiny;
    d = 1 / d, h *= d * c;
    aa = -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1));
    d = 1 + aa * d, c = 1 + aa / c;
    if (std::fabs(d) < tiny) d = tiny;
    if (std::fabs(c) < tiny) c = tiny;
    d = 1 / d;
    const double del = d * c;
    h *= del;
    if (std::fabs(del - 1) < 1e-15) break;
  }
  return h;
}

double incomplete_beta(double a, double b, double x) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  const double front = std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x));
  if (x < (a + 1) / (a + b + 2)) return front * beta_continued_fraction(a, b, x) / a;
  return 1 - front * beta_continued_fraction(b, a, 1 - x) / b;
}

// The q quantile of Beta(a, b) by bisection (I_x is increasing in x): 200 halvings reach the double's resolution.
double beta_quantile(double q, double a, double b) {
  double lo = 0, hi = 1;
  for (int i = 0; i < 200 && hi - lo > 1e-16; ++i) {
    const double mid = 0.5 * (lo + hi);
    (incomplete_beta(a, b, mid) < q ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

Proportion clopper_pearson(long k, long n, double confidence) {
  Proportion p;
  p.successes = k, p.trials = n;
  if (n <= 0) return p;
  const double alpha = 1 - confidence, kd = static_cast<double>(k), nd = static_cast<double>(n);
  p.rate = kd / nd;
  p.lo = k == 0 ? 0.0 : beta_quantile(alpha / 2, kd, nd - kd + 1);
  p.hi = k == n ? 1.0 : beta_quantile(1 - alpha / 2, kd + 1, nd - kd);
  return p;
}

namespace {

// Nearest-rank quantile of sorted values.
double quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return -1;
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(sorted.size())));
  return sorted[std::min(sorted.size() - 1, rank == 0 ? 0 : rank - 1)];
}

}  // namespace

Aggregate aggregate(const CampaignSpec& c, const std::vector<SampleResult>& rows) {
  Aggregate a;
  a.samples = static_cast<long>(rows.size());
  long successes = 0;
  std::vector<double> times;
  for (const SampleResult& r : rows) {
    successes += r.success;
    if (r.reached) ++a.reached, times.push_back(r.time_to_ring1_s);
    if (r.fault != "none") ++a.faults, ++a.faults_by_cause[r.fault];
    if (std::isnan(a.worst_separation_m)) {
      // a lost separation is the worst; the first (in index order) stays
    } else if (r.separation_lost) {
      a.worst_separation_m = std::numeric_limits<double>::quiet_NaN(), a.worst_separation_index = r.point.index;
    } else if (r.min_true_separation_m >= 0 && (a.worst_separation_m < 0 || r.min_true_separation_m < a.worst_separation_m)) {
      a.worst_separation_m = r.min_true_separation_m, a.worst_separation_index = r.point.index;
    }
    if (std::isnan(a.worst_obstacle_clearance_m)) {
      // lost, as the separation's: the first stays
    } else if (r.obstacle_clearance_lost) {
      a.worst_obstacle_clearance_m = std::numeric_limits<double>::quiet_NaN(), a.worst_obstacle_clearance_index = r.point.index;
    } else if (r.min_obstacle_clearance_m < a.worst_obstacle_clearance_m) {
      a.worst_obstacle_clearance_m = r.min_obstacle_clearance_m, a.worst_obstacle_clearance_index = r.point.index;
    }
    if (r.leader_hold_drag_m > a.worst_leader_hold_drag_m) a.worst_leader_hold_drag_m = r.leader_hold_drag_m, a.worst_leader_hold_drag_index = r.point.index;
    if (!std::isnan(r.velocity_margin_m_s) && !(r.velocity_margin_m_s >= a.worst_velocity_margin_m_s))
      a.worst_velocity_margin_m_s = r.velocity_margin_m_s, a.worst_velocity_margin_index = r.point.index;
    a.saturation_share_mean += r.saturation_share / static_cast<double>(rows.size());
    a.saturation_share_max = std::max(a.saturation_share_max, r.saturation_share);
    a.detections += r.detections, a.off_model_detections += r.off_model_detections, a.blend_cuts += r.blend_cuts;
    a.samples_with_blend_cuts += r.blend_cuts > 0;
    if (r.reach_bound_ratio >= 0) {
      ++a.reach_bound_judged;
      a.reach_bound_over += r.reach_bound_ratio > 1;
      if (r.reach_bound_ratio > a.worst_reach_bound_ratio) a.worst_reach_bound_ratio = r.reach_bound_ratio, a.worst_reach_bound_index = r.point.index;
    }
  }
  a.success = clopper_pearson(successes, a.samples, c.confidence);
  std::sort(times.begin(), times.end());
  a.time_to_ring1_p50_s = quantile(times, 0.5);
  a.time_to_ring1_p90_s = quantile(times, 0.9);
  a.time_to_ring1_max_s = times.empty() ? -1 : times.back();
  std::vector<std::size_t> order(rows.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return rows[x].rank(c.rank_by) < rows[y].rank(c.rank_by); });
  for (std::size_t i = 0; i < order.size() && static_cast<int>(i) < c.worst_kept; ++i) a.worst.push_back(rows[order[i]].point.index);
  return a;
}

std::string criteria_verdict(const CampaignSpec& c, const Aggregate& a) {
  std::string why;
  if (c.min_success_rate && a.success.lo < *c.min_success_rate)
    why += "the success rate's lower " + num(100 * c.confidence) + " % confidence bound " + num(a.success.lo) + " is below the required " +
           num(*c.min_success_rate) + " (" + std::to_string(a.success.successes) + " of " + std::to_string(a.success.trials) + " samples succeeded)";
  // Written as "not at least": a NaN (a lost separation) must not pass.
  if (c.min_separation_m && !(a.worst_separation_m >= *c.min_separation_m))
    why += std::string(why.empty() ? "" : "; ") +
           (std::isnan(a.worst_separation_m) ? "the true separation was lost (not a number) in sample " + std::to_string(a.worst_separation_index)
            : a.worst_separation_m < 0      ? std::string("no sample had two vehicles whose separation could be judged")
                                            : "the worst true separation " + num(a.worst_separation_m) + " m (sample " +
                                                  std::to_string(a.worst_separation_index) + ") is below the required " + num(*c.min_separation_m) + " m");
  return why;
}

// ---------------------------------------------------------------------------

std::string campaign_spec_digest(const CampaignSpec& c, const flight::GainSet& g) {
  common::Sha256 h;
  auto add = [&](std::string_view what, std::string_view bytes) {
    const std::string head = std::string(what) + " " + std::to_string(bytes.size()) + "\n";
    h.update(head), h.update(bytes);
  };
  auto add_file = [&](const std::string& f) {
    const auto b = common::read_file(f);
    add(f, b ? *b : std::string("(unreadable)"));
  };
  add_file(c.file);
  add("gain_set", g.digest);
  for (std::size_t i = 0; i < c.scenarios.size(); ++i) {
    const json& s = c.scenarios[i];
    add(c.scenario_files[i], s.dump());
    add_file(s.at("model").get<std::string>());
    const std::string model_dir = std::filesystem::path(s.at("model").get<std::string>()).parent_path().string();
    add_file(s.contains("plant") && s["plant"].contains("rigid_body") ? s["plant"]["rigid_body"].get<std::string>() : model_dir + "/rigid_body.json");
    for (const json& v : s.at("vehicles"))
      if (v.contains("mission")) add_file(v["mission"].get<std::string>());
  }
  return hex(h.digest());
}

namespace {

// /2: rows carry separation_lost, and min_true_separation_m covers every pair of
// vehicles (in /1 a follower and its leader only), so /1 rows are not resumed.
// /3: rows carry the obstacle clearance.
constexpr const char* kJournalSchema = "hfc.campaign_journal/4";

// Reads the journal: its rows, keyed by index. A torn last line (the process
// killed while writing it) is cut off; a bad line elsewhere is refused.
// `own`: this process's journal (its torn line is cut; another rank's is only skipped).
void read_journal(const std::string& path, const std::string& spec_digest, long total, bool own, std::map<long, SampleResult>& rows) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return;
  std::string line;
  std::uintmax_t good_end = 0, pos = 0;
  long number = 0;
  bool torn = false;
  while (std::getline(in, line)) {
    ++number;
    const bool complete_line = !in.eof();
    pos += line.size() + (complete_line ? 1 : 0);
    json j;
    try {
      if (!complete_line) throw std::runtime_error("no end of line");
      j = json::parse(line);
    } catch (const std::exception&) {
      if (in.peek() == EOF) {
        torn = true;
        break;
      }
      throw DesignError(path + ": line " + std::to_string(number) + ": not a journal row (the journal is damaged; move it away to start again)");
    }
    if (number == 1) {
      if (!j.is_object() || !j.contains("schema") || !j["schema"].is_string() || j["schema"].get<std::string>().rfind("hfc.campaign_journal/", 0) != 0)
        throw DesignError(path + ": line 1: not a campaign journal");
      if (j["schema"] != kJournalSchema)
        throw DesignError(path + ": line 1: a journal of schema " + j["schema"].get<std::string>() + ", this build writes " + kJournalSchema +
                          " (its rows carry other figures); use another --out, or remove it to start again");
      if (j.value("spec_digest", "") != spec_digest)
        throw DesignError(path + ": the journal is of another campaign (its spec, scenario files or gain set changed); "
                          "use another --out, or remove it to start again");
    } else {
      SampleResult r = SampleResult::from_json(j);
      if (r.point.index < 0 || r.point.index >= total || rows.count(r.point.index))
        throw DesignError(path + ": line " + std::to_string(number) + ": sample index " + std::to_string(r.point.index) +
                          " out of range or repeated");
      rows.emplace(r.point.index, std::move(r));
    }
    good_end = pos;
  }
  in.close();
  if (torn && own) std::filesystem::resize_file(path, good_end);
}

std::string eta_text(double s) {
  if (!std::isfinite(s)) return "?";
  const long t = std::lround(s);
  return t >= 3600 ? std::to_string(t / 3600) + " h " + std::to_string(t % 3600 / 60) + " min"
         : t >= 60 ? std::to_string(t / 60) + " min " + std::to_string(t % 60) + " s"
                   : std::to_string(t) + " s";
}

}  // namespace

CampaignResult run_campaign(const CampaignSpec& c, const flight::GainSet& g, const CampaignOptions& o) {
  if (o.out_dir.empty()) throw DesignError("the campaign needs an output folder (--out)");
  if (o.ranks < 1 || o.rank < 0 || o.rank >= o.ranks) throw DesignError("rank " + std::to_string(o.rank) + " of " + std::to_string(o.ranks));
  std::error_code ec;
  std::filesystem::create_directories(o.out_dir, ec);
  if (!std::filesystem::is_directory(o.out_dir)) throw DesignError(o.out_dir + ": cannot create the output folder");
  const long total = c.samples_per_scenario * static_cast<long>(c.scenarios.size());
  CampaignResult result;
  result.spec_digest = campaign_spec_digest(c, g);
  const std::string journal = o.out_dir + (o.ranks > 1 ? "/samples.rank" + std::to_string(o.rank) + ".jsonl" : "/samples.jsonl");
  // Every journal in the folder counts (a campaign may resume with another number of ranks).
  std::map<long, SampleResult> done;
  for (const auto& e : std::filesystem::directory_iterator(o.out_dir)) {
    const std::string f = e.path().filename().string();
    if (f.rfind("samples", 0) == 0 && f.size() > 6 && f.substr(f.size() - 6) == ".jsonl")
      read_journal(e.path().string(), result.spec_digest, total, e.path() == std::filesystem::path(journal), done);
  }
  result.resumed = static_cast<long>(done.size());

  std::vector<long> pending;
  for (long i = o.rank; i < total; i += o.ranks)
    if (!done.count(i)) pending.push_back(i);
  if (o.max_new_samples >= 0 && static_cast<long>(pending.size()) > o.max_new_samples) pending.resize(static_cast<std::size_t>(o.max_new_samples));

  std::FILE* jf = std::fopen(journal.c_str(), "ab");
  if (!jf) throw DesignError(journal + ": cannot open the journal for writing");
  if (std::ftell(jf) == 0) {
    const std::string head = json{{"schema", kJournalSchema}, {"spec_digest", result.spec_digest}, {"campaign", c.name}}.dump() + "\n";
    std::fwrite(head.data(), 1, head.size(), jf);
    std::fflush(jf);
  }

  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const int threads = static_cast<int>(std::min<std::size_t>(o.threads > 0 ? static_cast<unsigned>(o.threads) : hw, std::max<std::size_t>(1, pending.size())));
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex m;
  std::string error;
  const auto t0 = std::chrono::steady_clock::now();
  auto last_report = t0;
  auto worker = [&] {
    while (!stop) {
      const std::size_t k = next++;
      if (k >= pending.size()) return;
      try {
        SampleResult r = fly_point(c, g, monte_carlo_point(c, pending[k]));
        const std::string line = r.to_json().dump() + "\n";
        std::lock_guard<std::mutex> lock(m);
        // One write per row and a flush: a kill leaves whole rows and at most one torn last line.
        std::fwrite(line.data(), 1, line.size(), jf);
        std::fflush(jf);
        done.emplace(r.point.index, std::move(r));
        ++result.flown;
        const auto now = std::chrono::steady_clock::now();
        if (o.progress && (now - last_report > std::chrono::seconds(1) || result.flown == static_cast<long>(pending.size()))) {
          last_report = now;
          const double el = std::chrono::duration<double>(now - t0).count(), rate = static_cast<double>(result.flown) / el;
          const long todo = static_cast<long>(pending.size());
          o.progress(c.name + ": " + std::to_string(result.flown) + "/" + std::to_string(todo) + " samples (" +
                     std::to_string(100 * result.flown / std::max(1L, todo)) + " %" +
                     (result.resumed ? ", " + std::to_string(result.resumed) + " resumed from the journal" : std::string()) + "), " +
                     num(std::round(rate * 10) / 10) + " samples/s, ETA " + eta_text(static_cast<double>(todo - result.flown) / rate));
        }
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(m);
        if (error.empty()) error = e.what();
        stop = true;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  std::fclose(jf);
  if (!error.empty()) throw DesignError(error + " (the samples flown so far are kept in " + journal + ")");

  result.rows.reserve(done.size());
  for (auto& [i, r] : done) result.rows.push_back(std::move(r));
  seal(c, result);
  return result;
}

void seal(const CampaignSpec& c, CampaignResult& r) {
  std::stable_sort(r.rows.begin(), r.rows.end(), [](const SampleResult& a, const SampleResult& b) { return a.point.index < b.point.index; });
  r.rows.erase(std::unique(r.rows.begin(), r.rows.end(), [](const SampleResult& a, const SampleResult& b) { return a.point.index == b.point.index; }),
               r.rows.end());
  r.complete = static_cast<long>(r.rows.size()) == c.samples_per_scenario * static_cast<long>(c.scenarios.size());
  common::Sha256 h;
  h.update(r.spec_digest);
  for (const SampleResult& row : r.rows) h.update(row.to_json().dump() + "\n");
  r.digest = hex(h.digest());
}

// ---------------------------------------------------------------------------

SearchResult worst_case_search(const CampaignSpec& c, const flight::GainSet& g, const std::vector<SampleResult>& monte_carlo,
                               const std::function<void(const std::string&)>& progress) {
  const std::size_t d = box_coordinates(c.uncertainties).size();
  if (d == 0) throw DesignError(c.file + ": /worst_case_search: the campaign declares no uncertainty to search over");
  SearchResult out;
  out.global_method = c.search.global;
  // One noise realisation for every evaluation, so the criterion is a function of u alone.
  const std::uint64_t search_seed = splitmix64(splitmix64(c.seed) ^ 0x5EA5C4ull);
  bool have = false;
  const Criterion crit = c.search.criterion;
  int limit = 0;  // the running phase's budget, enforced here (NLopt's CRS2 may ask past maxeval while it seeds its population)
  auto evaluate = [&](const std::vector<double>& u) {
    if (out.evaluations >= limit) throw nlopt::forced_stop();
    // The worst over the scenarios at this point of the box.
    SampleResult worst;
    for (std::size_t s = 0; s < c.scenarios.size(); ++s) {
      Point p;
      p.index = -(out.evaluations + 1);
      p.scenario = s;
      p.seed = search_seed;
      p.u = u;
      for (double& x : p.u) x = std::clamp(x, 0.0, 1.0);
      SampleResult r = fly_point(c, g, p);
      if (s == 0 || r.rank(crit) < worst.rank(crit)) worst = std::move(r);
    }
    ++out.evaluations;
    if (!have || worst.rank(crit) < out.worst.rank(crit)) out.worst = worst, have = true;
    if (progress && out.evaluations % 8 == 0)
      progress(c.name + ": worst-case search, " + std::to_string(out.evaluations) + " evaluations, worst " + to_string(crit) + " " +
               num(out.worst.objective(crit)) + (out.worst.success ? "" : " (a failure)"));
    return worst.rank(crit);
  };
  auto minimise = [&](nlopt::algorithm alg, int budget, std::vector<double> x, std::vector<double> step) {
    if (budget <= 0) return;
    limit = out.evaluations + budget;
    nlopt::opt opt(alg, static_cast<unsigned>(d));
    opt.set_lower_bounds(std::vector<double>(d, 0.0));
    opt.set_upper_bounds(std::vector<double>(d, 1.0));
    opt.set_maxeval(budget);
    if (alg == nlopt::GN_CRS2_LM || alg == nlopt::GN_ISRES)
      opt.set_population(static_cast<unsigned>(std::clamp<int>(budget / 2, static_cast<int>(d) + 2, 10 * (static_cast<int>(d) + 1))));
    if (!step.empty()) opt.set_initial_step(step);
    // nlopt's C++ wrapper rethrows what the objective throws (a sample that cannot fly).
    std::function<double(const std::vector<double>&)> f = evaluate;
    opt.set_min_objective(
        [](const std::vector<double>& xs, std::vector<double>&, void* data) { return (*static_cast<std::function<double(const std::vector<double>&)>*>(data))(xs); },
        &f);
    double best = 0;
    try {
      opt.optimize(x, best);
    } catch (const nlopt::forced_stop&) {  // the budget is spent; `evaluate` keeps the worst point so far
    } catch (const nlopt::roundoff_limited&) {
    }
  };
  nlopt::srand(search_seed);
  const nlopt::algorithm global = c.search.global == "isres" ? nlopt::GN_ISRES : c.search.global == "direct" ? nlopt::GN_DIRECT_L : nlopt::GN_CRS2_LM;
  minimise(global, c.search.global_evaluations, std::vector<double>(d, 0.5), {});
  // Subplex (a Nelder-Mead variant): no gradients, and robust to the criterion's steps (a region crossing more or less).
  minimise(nlopt::LN_SBPLX, c.search.local_evaluations, out.worst.point.u, std::vector<double>(d, 0.05));

  // The Monte-Carlo worst on the same budget: the first `evaluations` samples of each scenario.
  bool first = true;
  for (const SampleResult& r : monte_carlo)
    if (r.point.index % c.samples_per_scenario < out.evaluations && (first || r.rank(crit) < out.monte_carlo_worst))
      out.monte_carlo_worst = r.rank(crit), out.monte_carlo_worst_index = r.point.index, first = false;
  return out;
}

// ---------------------------------------------------------------------------

namespace {

std::string csv(const std::vector<SampleResult>& rows) {
  std::string o = "index,scenario,seed";
  const std::vector<std::pair<std::string, double>> names =
      rows.empty() ? std::vector<std::pair<std::string, double>>{} : rows.front().parameters;
  for (const auto& [n, v] : names) o += "," + n;
  o += ",success,reached,kept,fault,time_to_ring1_s,min_true_separation_m,separation_lost,obstacle_violations,min_obstacle_clearance_m,obstacle_clearance_lost,leader_hold_drag_m,keeping_error_m,velocity_margin_m_s,saturation_share,invariant_violation_ticks,detections,off_model_detections,blend_cuts,reach_bound_ratio,reach_bound_s\n";
  for (const SampleResult& r : rows) {
    o += std::to_string(r.point.index) + "," + std::to_string(r.point.scenario) + "," + std::to_string(r.point.seed);
    for (const auto& [n, v] : r.parameters) o += "," + num(v);
    o += std::string(",") + (r.success ? "1" : "0") + "," + (r.reached ? "1" : "0") + "," + (r.kept ? "1" : "0") + "," + r.fault + "," +
         (r.time_to_ring1_s < 0 ? "" : num(r.time_to_ring1_s)) + "," + (r.min_true_separation_m < 0 ? "" : num(r.min_true_separation_m)) + "," + (r.separation_lost ? "1" : "0") + "," + std::to_string(r.obstacle_violations) + "," +
         num(r.min_obstacle_clearance_m) + "," + (r.obstacle_clearance_lost ? "1" : "0") + "," + num(r.leader_hold_drag_m) + "," + (r.keeping_error_m < 0 ? "" : num(r.keeping_error_m)) + "," + num(r.velocity_margin_m_s) + "," + num(r.saturation_share) + "," + std::to_string(r.invariant_violation_ticks) + "," + std::to_string(r.detections) + "," +
         std::to_string(r.off_model_detections) + "," + std::to_string(r.blend_cuts) + "," + (r.reach_bound_ratio < 0 ? "" : num(r.reach_bound_ratio)) + "," +
         (r.reach_bound_s < 0 ? "" : num(r.reach_bound_s)) + "\n";
  }
  return o;
}

}  // namespace

void write_results(const CampaignSpec& c, const flight::GainSet& g, const CampaignResult& r, const Aggregate& a,
                   const std::optional<SearchResult>& search, const std::string& out_dir) {
  std::error_code ec;
  std::filesystem::create_directories(out_dir + "/worst", ec);
  json rows = json::array();
  for (const SampleResult& s : r.rows) rows.push_back(s.to_json());
  io::write_file_atomically(out_dir + "/samples.csv", csv(r.rows));
  io::write_file_atomically(out_dir + "/samples.json", json{{"schema", "hfc.campaign_samples/1"}, {"rows", rows}}.dump(1) + "\n");

  json worst = json::array();
  auto replay = [&](const SampleResult& s, const std::string& name) {
    const std::string file = "worst/" + name + ".json";
    io::write_file_atomically(out_dir + "/" + file, point_scenario(c, g, s.point).dump(1) + "\n");
    return file;
  };
  for (long i : a.worst) {
    const auto it = std::find_if(r.rows.begin(), r.rows.end(), [&](const SampleResult& s) { return s.point.index == i; });
    if (it == r.rows.end()) continue;
    worst.push_back({{"index", i}, {"seed", it->point.seed}, {"success", it->success}, {"fault", it->fault},
                     {"objective", it->objective(c.rank_by)}, {"rank", it->rank(c.rank_by)},
                     {"scenario", replay(*it, "sample_" + std::to_string(i))}});
  }
  json doc = {{"schema", "hfc.campaign_result/1"},
              {"campaign", c.name},
              {"spec", c.file},
              {"spec_digest", r.spec_digest},
              {"digest", r.digest},
              {"gain_set_digest", g.digest},
              {"complete", r.complete},
              {"samples", a.samples},
              {"success", {{"successes", a.success.successes}, {"rate", a.success.rate}, {"lo", a.success.lo}, {"hi", a.success.hi},
                           {"confidence", c.confidence}, {"interval", "Clopper-Pearson"}}},
              {"reached", a.reached},
              {"time_to_ring1_s", {{"p50", maybe(a.time_to_ring1_p50_s)}, {"p90", maybe(a.time_to_ring1_p90_s)}, {"max", maybe(a.time_to_ring1_max_s)}}},
              {"worst_separation", {{"m", std::isnan(a.worst_separation_m) ? json(nullptr) : maybe(a.worst_separation_m)},
                                    {"index", a.worst_separation_index}, {"lost", std::isnan(a.worst_separation_m)}}},
              {"worst_obstacle_clearance", {{"m", std::isfinite(a.worst_obstacle_clearance_m) ? json(a.worst_obstacle_clearance_m) : json(nullptr)},
                                            {"index", a.worst_obstacle_clearance_index}, {"lost", std::isnan(a.worst_obstacle_clearance_m)}}},
              {"worst_leader_hold_drag", {{"m", a.worst_leader_hold_drag_m}, {"index", a.worst_leader_hold_drag_index}}},
              {"worst_velocity_margin", {{"m_s", std::isnan(a.worst_velocity_margin_m_s) ? json(nullptr) : json(a.worst_velocity_margin_m_s)},
                                         {"index", a.worst_velocity_margin_index}}},
              {"saturation_share", {{"mean", a.saturation_share_mean}, {"max", a.saturation_share_max}}},
              {"detections", {{"total", a.detections}, {"off_model", a.off_model_detections}}},
              {"blend_cuts", {{"total", a.blend_cuts}, {"samples", a.samples_with_blend_cuts}}},
              {"reach_bound", {{"judged", a.reach_bound_judged}, {"over", a.reach_bound_over}, {"worst_ratio", maybe(a.worst_reach_bound_ratio)},
                               {"worst_index", a.worst_reach_bound_index}}},
              {"faults", a.faults},
              {"faults_by_cause", a.faults_by_cause},
              {"worst", worst},
              {"ranked_by", to_string(c.rank_by)}};
  if (search) {
    const SearchResult& s = *search;
    json params = json::object();
    for (const auto& [n, v] : s.worst.parameters) params[n] = v;
    doc["worst_case_search"] = {{"criterion", to_string(c.search.criterion)},
                                {"global", s.global_method},
                                {"local", "sbplx"},
                                {"evaluations", s.evaluations},
                                {"worst", {{"objective", s.worst.objective(c.search.criterion)}, {"rank", s.worst.rank(c.search.criterion)},
                                           {"u", s.worst.point.u}, {"parameters", params},
                                           {"success", s.worst.success}, {"fault", s.worst.fault}, {"scenario_index", s.worst.point.scenario},
                                           {"scenario", replay(s.worst, "search")}}},
                                {"monte_carlo_same_budget", {{"rank", s.monte_carlo_worst_index < 0 ? json(nullptr) : json(s.monte_carlo_worst)},
                                                             {"index", s.monte_carlo_worst_index}}}};
  } else {
    doc["worst_case_search"] = nullptr;
  }
  json criteria = {{"kept_ring", c.kept_ring}};
  if (c.min_success_rate) criteria["min_success_rate"] = *c.min_success_rate;
  if (c.min_separation_m) criteria["min_separation_m"] = *c.min_separation_m;
  const std::string why = criteria_verdict(c, a);
  criteria["met"] = why.empty();
  criteria["why_not"] = why;
  doc["criteria"] = criteria;
  io::write_file_atomically(out_dir + "/campaign.json", doc.dump(1) + "\n");
}

}  // namespace hfc::campaign
