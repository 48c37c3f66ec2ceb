#include "design/campaign_spec.hpp"

#include <cmath>
#include <filesystem>

#include "design/json_io.hpp"
#include "flight/sil_scenario.hpp"
#include "synthesis/state_space.hpp"

namespace hfc::campaign {

using io::json;
using io::Where;

const char* to_string(Criterion c) noexcept {
  switch (c) {
    case Criterion::MinSeparation: return "min_separation_m";
    case Criterion::TimeToRing1: return "time_to_ring1_s";
    case Criterion::KeepingError: return "keeping_error_m";
    case Criterion::VelocityMargin: return "velocity_margin_m_s";
    case Criterion::MinObstacleClearance: return "min_obstacle_clearance_m";
    case Criterion::ReachBoundRatio: return "reach_bound_ratio";
  }
  return "?";
}

namespace {

constexpr double kPi = 3.14159265358979323846;

Criterion criterion(const json& v, const Where& at) {
  const std::string s = io::string(v, at);
  for (Criterion c : {Criterion::MinSeparation, Criterion::TimeToRing1, Criterion::KeepingError, Criterion::VelocityMargin, Criterion::MinObstacleClearance,
                      Criterion::ReachBoundRatio})
    if (s == to_string(c)) return c;
  at.fail("expected \"min_separation_m\", \"time_to_ring1_s\", \"keeping_error_m\", \"velocity_margin_m_s\", \"min_obstacle_clearance_m\" or \"reach_bound_ratio\"");
}

// [lo, hi] with lo <= hi, both within [min, max].
Interval interval(const json& v, const Where& at, double min, double max) {
  if (!v.is_array() || v.size() != 2) at.fail("expected [low, high]");
  Interval r{true, io::number(v[0], at / 0), io::number(v[1], at / 1)};
  if (r.lo > r.hi) at.fail("expected low <= high");
  if (r.lo < min || r.hi > max) at.fail("expected values from " + std::to_string(min) + " to " + std::to_string(max));
  return r;
}

long whole(const json& v, const Where& at, long min, long max) {
  const double x = io::number(v, at);
  if (x != std::floor(x) || x < static_cast<double>(min) || x > static_cast<double>(max))
    at.fail("expected a whole number from " + std::to_string(min) + " to " + std::to_string(max));
  return static_cast<long>(x);
}

// A file named in a scenario, made absolute so the sample's scenario loads from anywhere.
void absolute(json& o, const char* key, const std::string& scenario_file) {
  if (o.is_object() && o.contains(key) && o[key].is_string())
    o[key] = std::filesystem::absolute(io::resolve_path(scenario_file, o[key].get<std::string>())).lexically_normal().string();
}

}  // namespace

CampaignSpec load_campaign_spec(const std::string& file) {
  const json d = io::read_json_file(file);
  const Where root{file, ""};
  io::only_keys(d, root, {"schema", "name", "description", "scenarios", "samples", "seed", "duration_s", "uncertainties", "criteria",
                          "worst", "worst_case_search"});
  if (io::string(io::member(d, root, "schema"), root / "schema") != "hfc.campaign/1") (root / "schema").fail("expected \"hfc.campaign/1\"");
  CampaignSpec c;
  c.file = file;
  c.name = d.contains("name") ? io::string(d["name"], root / "name") : file;
  const json& sc = io::member(d, root, "scenarios");
  if (!sc.is_array() || sc.empty() || sc.size() > 64) (root / "scenarios").fail("expected 1 to 64 scenario files");
  for (std::size_t i = 0; i < sc.size(); ++i) {
    const std::string f = io::resolve_path(file, io::string(sc[i], root / "scenarios" / i));
    const flight::ScenarioLoad s = flight::load_scenario(f);
    if (!s) (root / "scenarios" / i).fail(s.error);
    json j = io::read_json_file(f);
    absolute(j, "model", f);
    if (j.contains("plant")) absolute(j["plant"], "rigid_body", f);
    for (json& v : j["vehicles"]) absolute(v, "mission", f);
    c.scenario_files.push_back(f);
    c.scenarios.push_back(std::move(j));
  }
  c.samples_per_scenario = whole(io::member(d, root, "samples"), root / "samples", 1, kMaxSamples);
  if (c.samples_per_scenario * static_cast<long>(sc.size()) > kMaxSamples)
    (root / "samples").fail("more than " + std::to_string(kMaxSamples) + " samples in all");
  if (d.contains("seed")) c.seed = static_cast<std::uint64_t>(whole(d["seed"], root / "seed", 0, 4294967295L));
  if (d.contains("duration_s")) {
    c.duration_s = io::positive_number(d["duration_s"], root / "duration_s");
    if (*c.duration_s > flight::kMaxScenarioDuration_s) (root / "duration_s").fail("expected at most 86400 s");
  }

  if (d.contains("uncertainties")) {
    const json& u = d["uncertainties"];
    const Where at = root / "uncertainties";
    io::only_keys(u, at, {"model_perturbation", "mass_pct", "inertia_pct", "wind", "turbulence_sigma_m_s", "gps_sigma_scale",
                          "ins_noise_scale", "initial_offset_m", "command_delay_s", "link"});
    Uncertainties& x = c.uncertainties;
    if (u.contains("model_perturbation")) {
      const json& m = u["model_perturbation"];
      const Where mat = at / "model_perturbation";
      io::only_keys(m, mat, {"kind", "bound"});
      const std::string kind = io::string(io::member(m, mat, "kind"), mat / "kind");
      if (kind != "multiplicative" && kind != "additive") (mat / "kind").fail("expected \"multiplicative\" or \"additive\"");
      x.model_kind = kind == "additive" ? flight::ModelPerturbation::Kind::Additive : flight::ModelPerturbation::Kind::Multiplicative;
      x.model_bound = io::number(io::member(m, mat, "bound"), mat / "bound");
      if (!(x.model_bound > 0) || x.model_bound > 1) (mat / "bound").fail("expected more than 0 and at most 1 (a relative size)");
    }
    for (const auto& [key, out] : {std::pair{"mass_pct", &x.mass_pct}, std::pair{"inertia_pct", &x.inertia_pct}})
      if (u.contains(key)) {
        *out = io::number(u[key], at / key);
        // The scenario accepts factors 0.5 to 2: +-50 % is the widest box that keeps every sample loadable.
        if (!(*out > 0) || *out > 50) (at / key).fail("expected more than 0 and at most 50 (%)");
      }
    if (u.contains("wind")) {
      io::only_keys(u["wind"], at / "wind", {"speed_m_s", "time_s"});
      x.wind_speed_m_s = interval(io::member(u["wind"], at / "wind", "speed_m_s"), at / "wind" / "speed_m_s", 0, 50);
      if (u["wind"].contains("time_s")) x.wind_time_s = interval(u["wind"]["time_s"], at / "wind" / "time_s", 0, flight::kMaxScenarioDuration_s);
    }
    if (u.contains("turbulence_sigma_m_s")) x.turbulence_sigma_m_s = interval(u["turbulence_sigma_m_s"], at / "turbulence_sigma_m_s", 0, 20);
    if (u.contains("gps_sigma_scale")) x.gps_sigma_scale = interval(u["gps_sigma_scale"], at / "gps_sigma_scale", 0, 10);
    if (u.contains("ins_noise_scale")) x.ins_noise_scale = interval(u["ins_noise_scale"], at / "ins_noise_scale", 0, 10);
    if (u.contains("initial_offset_m")) {
      x.initial_offset_m = io::number(u["initial_offset_m"], at / "initial_offset_m");
      if (!(x.initial_offset_m > 0) || x.initial_offset_m > 1000) (at / "initial_offset_m").fail("expected more than 0 and at most 1000 m");
    }
    if (u.contains("command_delay_s"))
      x.command_delay_s = interval(u["command_delay_s"], at / "command_delay_s", 0, flight::kMaxTransportDelay_s);
    if (u.contains("link")) {
      io::only_keys(u["link"], at / "link", {"loss_probability", "latency_s"});
      if (u["link"].contains("loss_probability"))
        x.link_loss_probability = interval(u["link"]["loss_probability"], at / "link" / "loss_probability", 0, 0.99);
      if (u["link"].contains("latency_s"))
        x.link_latency_s = interval(u["link"]["latency_s"], at / "link" / "latency_s", 0, flight::kMaxTransportDelay_s);
    }
  }
  if (d.contains("criteria")) {
    const json& k = d["criteria"];
    const Where at = root / "criteria";
    io::only_keys(k, at, {"kept_ring", "confidence", "min_success_rate", "min_separation_m"});
    if (k.contains("kept_ring")) c.kept_ring = static_cast<int>(whole(k["kept_ring"], at / "kept_ring", 1, 1000));
    if (k.contains("confidence")) {
      c.confidence = io::number(k["confidence"], at / "confidence");
      if (!(c.confidence >= 0.5) || !(c.confidence < 1)) (at / "confidence").fail("expected at least 0.5 and less than 1");
    }
    if (k.contains("min_success_rate")) {
      c.min_success_rate = io::number(k["min_success_rate"], at / "min_success_rate");
      if (!(*c.min_success_rate >= 0) || *c.min_success_rate > 1) (at / "min_success_rate").fail("expected 0 to 1");
    }
    if (k.contains("min_separation_m")) c.min_separation_m = io::positive_number(k["min_separation_m"], at / "min_separation_m");
  }
  if (d.contains("worst")) {
    const Where at = root / "worst";
    io::only_keys(d["worst"], at, {"rank_by", "keep"});
    if (d["worst"].contains("rank_by")) c.rank_by = criterion(d["worst"]["rank_by"], at / "rank_by");
    if (d["worst"].contains("keep")) c.worst_kept = static_cast<int>(whole(d["worst"]["keep"], at / "keep", 0, 1000));
  }
  if (d.contains("worst_case_search")) {
    const json& w = d["worst_case_search"];
    const Where at = root / "worst_case_search";
    io::only_keys(w, at, {"criterion", "global", "global_evaluations", "local_evaluations"});
    c.search.enabled = true;
    c.search.criterion = w.contains("criterion") ? criterion(w["criterion"], at / "criterion") : c.rank_by;
    if (w.contains("global")) {
      c.search.global = io::string(w["global"], at / "global");
      if (c.search.global != "crs2" && c.search.global != "isres" && c.search.global != "direct")
        (at / "global").fail("expected \"crs2\", \"isres\" or \"direct\"");
    }
    if (w.contains("global_evaluations"))
      c.search.global_evaluations = static_cast<int>(whole(w["global_evaluations"], at / "global_evaluations", 1, kMaxSearchEvaluations));
    if (w.contains("local_evaluations"))
      c.search.local_evaluations = static_cast<int>(whole(w["local_evaluations"], at / "local_evaluations", 0, kMaxSearchEvaluations));
    if (box_coordinates(c.uncertainties).empty()) at.fail("the campaign declares no uncertainty to search over");
  }
  // The corners of the box must give scenarios the flight loader takes (e.g. a heavier airframe than its rotor lifts).
  const std::size_t d_box = box_coordinates(c.uncertainties).size();
  for (std::size_t i = 0; i < c.scenarios.size(); ++i)
    for (double corner : {0.0, 1.0}) {
      const json s = sample_scenario(c, i, std::vector<double>(d_box, corner), 1, 1, {}, "corner");
      if (const flight::ScenarioLoad l = flight::parse_scenario(s.dump(), c.scenario_files[i]); !l)
        (root / "uncertainties").fail("at the box corner u = " + std::to_string(static_cast<int>(corner)) + " the scenario " +
                                      c.scenario_files[i] + " does not load: " + l.error);
    }
  return c;
}

std::vector<std::string> box_coordinates(const Uncertainties& u) {
  std::vector<std::string> n;
  if (u.model_kind != flight::ModelPerturbation::Kind::None) n.push_back("model_perturbation");
  if (u.mass_pct > 0) n.push_back("mass");
  if (u.inertia_pct > 0) n.push_back("inertia");
  if (u.wind_speed_m_s.declared) n.insert(n.end(), {"wind_speed", "wind_direction"});
  if (u.wind_time_s.declared) n.push_back("wind_time");
  if (u.turbulence_sigma_m_s.declared) n.push_back("turbulence");
  if (u.gps_sigma_scale.declared) n.push_back("gps_sigma");
  if (u.ins_noise_scale.declared) n.push_back("ins_noise");
  if (u.initial_offset_m > 0) n.insert(n.end(), {"offset_radius", "offset_angle"});
  if (u.command_delay_s.declared) n.push_back("command_delay");
  if (u.link_loss_probability.declared) n.push_back("link_loss");
  if (u.link_latency_s.declared) n.push_back("link_latency");
  return n;
}

namespace {

double integration_step(const json& s) { return s.contains("integration_step_s") ? s["integration_step_s"].get<double>() : 0.005; }
double control_rate(const json& s) { return s.contains("control_rate_hz") ? s["control_rate_hz"].get<double>() : 50.0; }
double round_to(double x, double step) { return std::round(x / step) * step; }

// Walks the box coordinates in the order of box_coordinates, giving each its u.
struct BoxWalk {
  const std::vector<double>& u;
  std::size_t next = 0;
  double take() { return next < u.size() ? u[next++] : 0.0; }
};

}  // namespace

std::vector<std::pair<std::string, double>> sample_parameters(const CampaignSpec& c, const std::vector<double>& u, const json& scenario) {
  const Uncertainties& x = c.uncertainties;
  std::vector<std::pair<std::string, double>> p;
  BoxWalk w{u};
  if (x.model_kind != flight::ModelPerturbation::Kind::None) p.emplace_back("model_perturbation_bound", w.take() * x.model_bound);
  if (x.mass_pct > 0) p.emplace_back("mass_scale", 1 + (2 * w.take() - 1) * x.mass_pct / 100);
  if (x.inertia_pct > 0) p.emplace_back("inertia_scale", 1 + (2 * w.take() - 1) * x.inertia_pct / 100);
  if (x.wind_speed_m_s.declared) {
    p.emplace_back("wind_speed_m_s", x.wind_speed_m_s.at(w.take()));
    p.emplace_back("wind_direction_rad", 2 * kPi * w.take());
  }
  if (x.wind_time_s.declared) p.emplace_back("wind_time_s", x.wind_time_s.at(w.take()));
  if (x.turbulence_sigma_m_s.declared) p.emplace_back("turbulence_sigma_m_s", x.turbulence_sigma_m_s.at(w.take()));
  if (x.gps_sigma_scale.declared) p.emplace_back("gps_sigma_scale", x.gps_sigma_scale.at(w.take()));
  if (x.ins_noise_scale.declared) p.emplace_back("ins_noise_scale", x.ins_noise_scale.at(w.take()));
  if (x.initial_offset_m > 0) {
    const double r = x.initial_offset_m * std::sqrt(w.take()), a = 2 * kPi * w.take();  // uniform over the disc
    p.emplace_back("initial_offset_north_m", r * std::cos(a));
    p.emplace_back("initial_offset_east_m", r * std::sin(a));
  }
  if (x.command_delay_s.declared) p.emplace_back("command_delay_s", round_to(x.command_delay_s.at(w.take()), integration_step(scenario)));
  if (x.link_loss_probability.declared) p.emplace_back("link_loss_probability", x.link_loss_probability.at(w.take()));
  if (x.link_latency_s.declared) p.emplace_back("link_latency_s", round_to(x.link_latency_s.at(w.take()), 1 / control_rate(scenario)));
  return p;
}

json sample_scenario(const CampaignSpec& c, std::size_t index, const std::vector<double>& u, std::uint32_t noise_seed,
                     std::uint32_t pattern_seed, const std::vector<std::string>& followers, const std::string& label) {
  json s = c.scenarios.at(index);
  s["seed"] = noise_seed;
  s["name"] = (s.contains("name") ? s["name"].get<std::string>() : std::string("scenario")) + " " + label;
  if (c.duration_s) s["duration_s"] = *c.duration_s;
  double wind_speed = -1, wind_direction = 0, wind_time = 0, offset_north = 0, offset_east = 0;
  for (const auto& [name, v] : sample_parameters(c, u, s)) {
    if (name == "model_perturbation_bound")
      s["plant"]["model_perturbation"] = {{"kind", flight::to_string(c.uncertainties.model_kind)}, {"bound", v}, {"seed", pattern_seed}};
    else if (name == "mass_scale") s["plant"]["airframe_scale"]["mass"] = v;
    else if (name == "inertia_scale") s["plant"]["airframe_scale"]["inertia"] = v;
    else if (name == "wind_speed_m_s") wind_speed = v;
    else if (name == "wind_direction_rad") wind_direction = v;
    else if (name == "wind_time_s") wind_time = v;
    else if (name == "turbulence_sigma_m_s") s["wind"]["turbulence_sigma_m_s"] = v;
    else if (name == "gps_sigma_scale") {
      // The loader's defaults where the scenario states none (sil_plant.hpp: 3 m own, 0 common, 60 s).
      json& g = s["gps"];
      if (!g.contains("own_sigma_m")) g["own_sigma_m"] = 3.0;
      if (!g.contains("common_sigma_m")) g["common_sigma_m"] = 0.0;
      if (!g.contains("correlation_s")) g["correlation_s"] = 60.0;
      g["own_sigma_m"] = g["own_sigma_m"].get<double>() * v;
      g["common_sigma_m"] = g["common_sigma_m"].get<double>() * v;
    } else if (name == "ins_noise_scale") {
      // The SIL's defaults where the scenario states none (sil_plant.hpp: 0.05 m/s, 0.005 rad/s, 0.002 rad).
      json& n = s["ins"];
      for (const auto& [key, fallback] : {std::pair{"velocity_noise_m_s", 0.05}, std::pair{"rate_noise_rad_s", 0.005}, std::pair{"angle_noise_rad", 0.002}})
        n[key] = (n.contains(key) ? n[key].get<double>() : fallback) * v;
    } else if (name == "initial_offset_north_m") offset_north = v;
    else if (name == "initial_offset_east_m") offset_east = v;
    else if (name == "command_delay_s") s["plant"]["command_delay_s"] = v;
    else if (name == "link_loss_probability") s["link"]["loss_probability"] = v;
    else if (name == "link_latency_s") s["link"]["latency_s"] = v;
  }
  if (wind_speed >= 0) {
    // The sampled step replaces the scenario's wind from its time on (the loader takes the last step that has begun).
    s["wind"]["steps"].push_back({{"time_s", wind_time}, {"wind_m_s", {wind_speed * std::cos(wind_direction), wind_speed * std::sin(wind_direction), 0.0}}});
  }
  for (json& v : s["vehicles"])
    for (const std::string& f : followers)
      if (v["id"] == f) {
        v["initial_position_m"][0] = v["initial_position_m"][0].get<double>() + offset_north;
        v["initial_position_m"][1] = v["initial_position_m"][1].get<double>() + offset_east;
      }
  return s;
}

}  // namespace hfc::campaign
