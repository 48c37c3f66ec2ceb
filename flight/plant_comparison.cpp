#include "flight/plant_comparison.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "common/json.hpp"

namespace hfc::flight {

namespace {

struct Figure {
  const char* name;
  double (*of)(const VehicleRunSummary&);
};

double worst_tracking(const VehicleRunSummary& v) {
  double w = -1;
  for (const auto& [mode, e] : v.worst_tracking_error_m) w = std::max(w, e);
  return w;
}

// -1 (or below) means "not applicable" in the run summary; reported as null.
const Figure kFigures[] = {
    {"peak_servo_rad", [](const VehicleRunSummary& v) { return v.peak_servo_rad; }},
    {"saturated_ticks", [](const VehicleRunSummary& v) { return static_cast<double>(v.saturated_ticks); }},
    {"invariant_violation_ticks", [](const VehicleRunSummary& v) { return static_cast<double>(v.invariant_violation_ticks); }},
    {"fault_time_s", [](const VehicleRunSummary& v) { return v.fault_time_s; }},
    {"worst_tracking_error_m", worst_tracking},
    {"time_to_ring1_s", [](const VehicleRunSummary& v) { return v.time_to_ring1_s; }},
    {"worst_true_distance_after_ring1_m", [](const VehicleRunSummary& v) { return v.worst_true_distance_after_ring1_m; }},
    {"final_true_distance_m", [](const VehicleRunSummary& v) { return v.final_true_distance_m; }},
    {"ring1_time_fraction", [](const VehicleRunSummary& v) { return v.ring1_time_fraction; }},
    {"max_tilt_rad", [](const VehicleRunSummary& v) { return v.excursions.max_tilt_rad; }},
    {"max_body_speed_m_s", [](const VehicleRunSummary& v) { return v.excursions.max_body_speed_m_s; }},
    {"max_rate_rad_s", [](const VehicleRunSummary& v) { return v.excursions.max_rate_rad_s; }},
    {"max_linearisation_error", [](const VehicleRunSummary& v) { return v.excursions.max_linearisation_error; }},
};

std::string num(double x) {
  if (!std::isfinite(x) || x < -0.5) return "null";
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}
std::string str(const std::string& s) { return common::json::canonical(common::json::Value(s)); }
std::string list(const std::vector<std::string>& v) {
  std::string o = "[";
  for (std::size_t i = 0; i < v.size(); ++i) o += (i ? ", " : "") + str(v[i]);
  return o + "]";
}
bool follower(const VehicleRunSummary& v) { return v.detections > 0 || v.time_to_ring1_s >= 0 || v.final_distance_m >= 0; }

std::vector<std::string> only_in(const std::vector<std::string>& a, const std::vector<std::string>& b) {
  std::vector<std::string> o;
  for (const std::string& x : a)
    if (std::find(b.begin(), b.end(), x) == b.end()) o.push_back(x);
  return o;
}

}  // namespace

std::vector<std::string> failed_criteria(const VehicleRunSummary& v) {
  std::vector<std::string> f;
  if (v.fault != FaultCause::None) f.push_back("fault");
  if (v.emergency_time_s >= 0) f.push_back("emergency");
  if (v.invariant_violation_ticks > 0) f.push_back("invariant_violation");
  if (v.saturated_ticks > 0) f.push_back("saturated_servo");
  if (follower(v) && v.time_to_ring1_s < 0) f.push_back("never_reached_ring1");
  if (follower(v) && v.left_ring1_after_reaching) f.push_back("left_ring1_after_reaching");
  return f;
}

std::string plant_comparison_json(const RunSummary& lin, const RunSummary& nl) {
  std::string o = "{\n  \"schema\": \"hfc.plant_comparison/1\",\n  \"scenario\": " + str(lin.scenario) + ",\n  \"gain_set_digest\": " +
                  str(lin.gain_set_digest) + ",\n  \"vehicles\": [";
  for (std::size_t i = 0; i < lin.vehicles.size() && i < nl.vehicles.size(); ++i) {
    const VehicleRunSummary &a = lin.vehicles[i], &b = nl.vehicles[i];
    o += std::string(i ? "," : "") + "\n    {\"id\": " + str(a.id) + ",\n     \"figures\": [";
    bool first = true;
    for (const Figure& f : kFigures) {
      const double x = f.of(a), y = f.of(b);
      if (x < -0.5 && y < -0.5) continue;
      o += std::string(first ? "" : ",") + "\n       {\"name\": " + str(f.name) + ", \"linear\": " + num(x) + ", \"nonlinear\": " + num(y) +
           ", \"difference\": " + (x < -0.5 || y < -0.5 ? std::string("null") : num(y - x)) + "}";
      first = false;
    }
    const auto fa = failed_criteria(a), fb = failed_criteria(b);
    o += "],\n     \"failed_linear\": " + list(fa) + ", \"failed_nonlinear\": " + list(fb) + ", \"failed_only_nonlinear\": " + list(only_in(fb, fa)) +
         ", \"failed_only_linear\": " + list(only_in(fa, fb)) + "}";
  }
  return o + "\n  ]\n}\n";
}

std::string plant_comparison_text(const RunSummary& lin, const RunSummary& nl) {
  std::string o = "scenario " + lin.scenario + ": linear (design model) vs nonlinear (rigid body) plant\n";
  char line[160];
  for (std::size_t i = 0; i < lin.vehicles.size() && i < nl.vehicles.size(); ++i) {
    const VehicleRunSummary &a = lin.vehicles[i], &b = nl.vehicles[i];
    o += "  " + a.id + "\n";
    std::snprintf(line, sizeof line, "    %-36s %14s %14s\n", "", "linear", "nonlinear");
    o += line;
    for (const Figure& f : kFigures) {
      const double x = f.of(a), y = f.of(b);
      if (x < -0.5 && y < -0.5) continue;
      auto cell = [](double v) {
        char b[24];
        if (v < -0.5) return std::string("-");
        std::snprintf(b, sizeof b, "%.4g", v);
        return std::string(b);
      };
      std::snprintf(line, sizeof line, "    %-36s %14s %14s\n", f.name, cell(x).c_str(), cell(y).c_str());
      o += line;
    }
    const auto fa = failed_criteria(a), fb = failed_criteria(b), only = only_in(fb, fa);
    o += "    fails only on the nonlinear plant: " + (only.empty() ? std::string("nothing") : list(only)) + "\n";
    if (const auto l = only_in(fa, fb); !l.empty()) o += "    fails only on the linear plant: " + list(l) + "\n";
  }
  return o;
}

}  // namespace hfc::flight
