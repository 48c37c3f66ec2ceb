#include "flight/airframe.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/read_file.hpp"
#include "common/sha256.hpp"
#include "common/strict_reader.hpp"
#include "flight/signal_map.hpp"

namespace hfc::flight {

namespace json = common::json;
using common::read_file;
using common::sha256_hex;

using json::Value;
using namespace common::strict;

namespace {

std::vector<NamedUnit> airframe_signals(const Value& v, const At& at) {
  std::vector<NamedUnit> s;
  const Value::Array& a = array(v, at);
  if (a.empty()) at.fail("expected at least one signal");
  for (std::size_t i = 0; i < a.size(); ++i) {
    only_keys(a[i], at / i, {"name", "unit", "role"});
    NamedUnit n{string(member(a[i], at / i, "name"), at / i / "name"), string(member(a[i], at / i, "unit"), at / i / "unit"), ""};
    if (const Value* r = a[i].find("role")) n.role = string(*r, at / i / "role");
    if (const std::string e = role_error(n); !e.empty()) (at / i).fail(e);
    for (std::size_t j = 0; j < i; ++j)
      if (s[j].name == n.name) (at / i / "name").fail("\"" + n.name + "\" appears twice");
    s.push_back(std::move(n));
  }
  return s;
}

// A matrix as the model file writes it: a bare array of rows.
Eigen::MatrixXd bare_matrix(const Value& v, const At& at, Eigen::Index rows, Eigen::Index cols) {
  const Value::Array& r = array(v, at, static_cast<std::size_t>(rows));
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const Value::Array& row = array(r[i], at / i, static_cast<std::size_t>(cols));
    for (Eigen::Index j = 0; j < cols; ++j) m(i, j) = number(row[j], at / i / j);
  }
  return m;
}

// The members of `o` named in `keys`, as a new object (for the digest).
Value subset(const Value& o, std::initializer_list<const char*> keys) {
  Value::Object out;
  for (const char* k : keys)
    if (const Value* v = o.find(k)) out.push_back({k, *v});
  return Value(std::move(out));
}

Airframe read_airframe(const Value& doc, const std::string& source) {
  const At root{""};
  Airframe a;
  a.model_file = source;
  a.name = string(member(doc, root, "name"), root / "name");
  a.servo_limit_rad = number(member(doc, root, "servo_limit_rad"), root / "servo_limit_rad");
  if (!(a.servo_limit_rad > 0)) (root / "servo_limit_rad").fail("must be positive");
  if (const Value* t = doc.find("trim_attitude_rad")) {  // optional: level by default
    const At at = root / "trim_attitude_rad";
    only_keys(*t, at, {"phi", "theta"});
    a.trim_phi_rad = number(member(*t, at, "phi"), at / "phi");
    a.trim_theta_rad = number(member(*t, at, "theta"), at / "theta");
    // 0.5 rad: a hover trim; beyond it the linearisation (and the stack's level heading frame) is not a hover's.
    if (!(std::abs(a.trim_phi_rad) <= 0.5)) (at / "phi").fail("must lie within 0.5 rad (a hover trim)");
    if (!(std::abs(a.trim_theta_rad) <= 0.5)) (at / "theta").fail("must lie within 0.5 rad (a hover trim)");
  }
  const Value& env = member(doc, root, "flight_envelope");
  const At ae = root / "flight_envelope";
  a.envelope.altitude_min_m = number(member(env, ae, "altitude_min_m"), ae / "altitude_min_m");
  a.envelope.velocity_max_m_s = number(member(env, ae, "velocity_max_m_s"), ae / "velocity_max_m_s");
  a.envelope.yaw_rate_max_rad_s = number(member(env, ae, "yaw_rate_max_rad_s"), ae / "yaw_rate_max_rad_s");
  a.envelope.angle_max_rad = number(member(env, ae, "angle_max_rad"), ae / "angle_max_rad");
  {
    const At al = root / "onboard_limits";
    const Value& l = member(doc, root, "onboard_limits");
    only_keys(l, al, {"source", "outer_loop_time_constant_max_s", "outer_loop_gain_max_1_s", "formation_offset_min_m", "formation_offset_max_m", "detection_delay_min_s",
                      "detection_delay_max_s", "detection_band_max_m", "smoothing_min_s", "smoothing_max_s"});
    string(member(l, al, "source"), al / "source");
    OnboardLimits& o = a.limits;
    auto positive = [&](const char* k) {
      const double x = number(member(l, al, k), al / k);
      if (!(x > 0)) (al / k).fail("must be positive");
      return x;
    };
    o.outer_loop_time_constant_max_s = positive("outer_loop_time_constant_max_s");
    o.outer_loop_gain_max_1_s = positive("outer_loop_gain_max_1_s");
    o.formation_offset_min_m = positive("formation_offset_min_m"), o.formation_offset_max_m = positive("formation_offset_max_m");
    o.detection_delay_min_s = positive("detection_delay_min_s"), o.detection_delay_max_s = positive("detection_delay_max_s");
    o.detection_band_max_m = positive("detection_band_max_m");
    o.smoothing_min_s = positive("smoothing_min_s"), o.smoothing_max_s = positive("smoothing_max_s");
    if (o.formation_offset_min_m > o.formation_offset_max_m || o.detection_delay_min_s > o.detection_delay_max_s || o.smoothing_min_s > o.smoothing_max_s)
      al.fail("each minimum must be at most its maximum");
  }
  const Value& subs = member(doc, root, "subsystems");
  const At as = root / "subsystems";
  if (!subs.is_object() || subs.as_object().empty()) as.fail("expected an object of subsystems");
  Value::Object digest_subsystems;
  for (const json::Member& m : subs.as_object()) {
    const At at = as / m.key;
    AirframeSubsystem s;
    s.key = m.key;
    s.states = airframe_signals(member(m.value, at, "states"), at / "states");
    s.inputs = airframe_signals(member(m.value, at, "inputs"), at / "inputs");
    s.outputs = airframe_signals(member(m.value, at, "outputs"), at / "outputs");
    s.disturbances = airframe_signals(member(m.value, at, "disturbances"), at / "disturbances");
    const auto n = static_cast<Eigen::Index>(s.states.size());
    s.A = bare_matrix(member(m.value, at, "A"), at / "A", n, n);
    s.B = bare_matrix(member(m.value, at, "B"), at / "B", n, static_cast<Eigen::Index>(s.inputs.size()));
    s.E = bare_matrix(member(m.value, at, "E"), at / "E", n, static_cast<Eigen::Index>(s.disturbances.size()));
    s.C = bare_matrix(member(m.value, at, "C"), at / "C", static_cast<Eigen::Index>(s.outputs.size()), n);
    a.subsystems.push_back(std::move(s));
    digest_subsystems.push_back({m.key, subset(m.value, {"states", "inputs", "outputs", "disturbances", "A", "B", "E", "C"})});
  }
  Value::Object defining;
  defining.push_back({"servo_limit_rad", *doc.find("servo_limit_rad")});
  defining.push_back({"flight_envelope", subset(env, {"altitude_min_m", "velocity_max_m_s", "yaw_rate_max_rad_s", "angle_max_rad"})});
  // Only when declared, so the level models' digests (and the gain sets bound to them) stay as they were.
  if (const Value* t = doc.find("trim_attitude_rad")) defining.push_back({"trim_attitude_rad", *t});
  defining.push_back({"subsystems", Value(std::move(digest_subsystems))});
  a.model_digest = sha256_hex(json::canonical(Value(std::move(defining))));
  return a;
}

std::string list(const std::vector<NamedUnit>& s) {
  std::string o;
  for (std::size_t i = 0; i < s.size(); ++i) o += (i ? ", " : "") + s[i].name + (s[i].role.empty() ? "" : " [" + s[i].role + "]");
  return o;
}

}  // namespace

const char* role_unit(const std::string& role) noexcept {
  const auto r = role_of(role);
  return r ? role_unit(*r) : nullptr;
}

std::string role_error(const NamedUnit& s) {
  if (s.role.empty()) return "";
  const char* unit = role_unit(s.role);
  if (!unit) return "role \"" + s.role + "\" of " + s.name + " is not a known role (docs/model-format.md lists them)";
  if (s.unit != unit) return "role \"" + s.role + "\" is read in " + unit + ", but " + s.name + " is in \"" + s.unit + "\"";
  return "";
}

const AirframeSubsystem* Airframe::subsystem(const std::string& key) const {
  for (const auto& s : subsystems)
    if (s.key == key) return &s;
  return nullptr;
}

AirframeLoad parse_airframe(std::string_view text, const std::string& source) {
  const json::ParseResult p = json::parse(text);
  if (!p.value) return {std::nullopt, source + ": not valid JSON: " + p.error};
  try {
    return {read_airframe(*p.value, source), ""};
  } catch (const Refusal& r) {
    return {std::nullopt, source + ": " + r.what()};
  } catch (const std::exception& e) {  // e.g. bad_alloc on absurd sizes: a refusal, never a crash
    return {std::nullopt, source + ": " + e.what()};
  }
}

AirframeLoad load_airframe(const std::string& model_file) {
  const auto bytes = read_file(model_file);
  if (!bytes) return {std::nullopt, common::cannot_read(model_file)};
  return parse_airframe(*bytes, model_file);
}

std::string check_airframe_fits_stack(const Airframe& a) {
  std::vector<SubsystemSignals> s;
  for (const AirframeSubsystem& k : a.subsystems) s.push_back({&k.states, &k.inputs, &k.outputs, &k.disturbances});
  try {
    make_signal_map(s, a.model_file);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return check_tracked_outputs_at_trim(a);
}

// Why: the outer loops integrate these outputs into the ground-frame position
// and turn the velocity demand by psi alone. A trimmed model whose C gave the
// body velocities would be flown on a climb rate it does not measure (the
// Lynx's 1 m/s line tracking body w climbed 6.8 m in 2 min: u sin theta0).
std::string check_tracked_outputs_at_trim(const Airframe& a) {
  const double sf = std::sin(a.trim_phi_rad), cf = std::cos(a.trim_phi_rad), st = std::sin(a.trim_theta_rad),
               ct = std::cos(a.trim_theta_rad);
  // Each tracked role's row over the state roles (model frame: x forward, y right, z up).
  struct Term {
    Role state;
    double coefficient;
  };
  auto row_of = [&](Role output) -> std::vector<Term> {
    switch (output) {
      case Role::u: return {{Role::u, ct}, {Role::v, st * sf}, {Role::w, -st * cf}};
      case Role::v: return {{Role::v, cf}, {Role::w, sf}};
      case Role::w: return {{Role::u, st}, {Role::v, -ct * sf}, {Role::w, ct * cf}};
      case Role::r: return {{Role::q, sf / ct}, {Role::r, cf / ct}};
      default: return {};
    }
  };
  auto meaning = [](Role output) {
    return output == Role::u ? "the forward velocity in the heading frame" : output == Role::v ? "the rightward velocity in the heading frame"
           : output == Role::w                                           ? "the climb rate"
                                                                         : "the heading rate psi'";
  };
  constexpr double kTolerance = 1e-6;
  char trim[96];
  std::snprintf(trim, sizeof trim, "phi0 %.6g rad, theta0 %.6g rad", a.trim_phi_rad, a.trim_theta_rad);
  for (const AirframeSubsystem& s : a.subsystems)
    for (std::size_t i = 0; i < s.outputs.size(); ++i) {
      const auto out = role_of(s.outputs[i].role);
      if (!out || (*out != Role::u && *out != Role::v && *out != Role::w && *out != Role::r)) continue;
      const std::vector<Term> want = row_of(*out);
      const std::string at = a.model_file + ": /subsystems/" + s.key + "/C/" + std::to_string(i);
      const std::string what = "output " + s.outputs[i].name + " (role " + s.outputs[i].role + ") is read as " + meaning(*out) +
                               " at the model's trim attitude (" + trim + ", trim_attitude_rad; level if absent)";
      // Every term the kinematics need must be a state of this subsystem.
      for (const Term& t : want) {
        if (std::abs(t.coefficient) <= kTolerance) continue;
        bool here = false;
        for (const NamedUnit& x : s.states) here = here || x.role == role_name(t.state);
        if (!here)
          return at + ": " + what + ", which needs the state of role " + role_name(t.state) + " (coefficient " +
                 std::to_string(t.coefficient) + ") in this subsystem";
      }
      for (std::size_t j = 0; j < s.states.size(); ++j) {
        double expected = 0;
        for (const Term& t : want)
          if (s.states[j].role == role_name(t.state)) expected = t.coefficient;
        const double got = s.C(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
        if (!(std::abs(got - expected) <= kTolerance)) {
          char nums[96];
          std::snprintf(nums, sizeof nums, "expected %.9g, the model has %.9g", expected, got);
          return at + "/" + std::to_string(j) + ": " + what + "; on state " + s.states[j].name + " " + nums;
        }
      }
    }
  return "";
}

std::string check_flight_binding(const GainSet& g, const std::string& model_file) {
  const AirframeLoad a = load_airframe(model_file);
  if (!a) return a.error;
  if (std::string e = check_airframe_fits_stack(*a); !e.empty()) return e;
  if (std::string e = bind_gain_set(g, *a); !e.empty())
    return "gain set " + g.digest.substr(0, 16) + "... refused for airframe " + model_file + ": " + e;
  return "";
}

std::string bind_gain_set(const GainSet& g, const Airframe& a) {
  if (g.schema == kGainSetSchemaV1)
    return "/schema: " + g.schema + " carries no model digest or signal roles: it cannot be bound to the airframe; re-export it";
  for (std::size_t i = 0; i < g.vehicles.size(); ++i) {
    const VehicleGains& v = g.vehicles[i];
    const std::string at = "/content/vehicles/" + std::to_string(i);
    if (v.model_digest != a.model_digest)
      return at + "/airframe/model_digest: the set was designed on model \"" + v.airframe + "\" (" + v.model_digest.substr(0, 16) +
             "...), this vehicle flies \"" + a.name + "\" (" + a.model_digest.substr(0, 16) + "..., " + a.model_file + ")";
    if (v.subsystems.size() != a.subsystems.size())
      return at + "/subsystems: " + std::to_string(v.subsystems.size()) + " subsystems, the airframe has " +
             std::to_string(a.subsystems.size());
    for (std::size_t k = 0; k < v.subsystems.size(); ++k) {
      const SubsystemGains& s = v.subsystems[k];
      const std::string sk = at + "/subsystems/" + std::to_string(k);
      const AirframeSubsystem* f = a.subsystem(s.key);
      if (!f) return sk + "/key: \"" + s.key + "\" is no subsystem of the airframe";
      auto same = [&](const std::vector<NamedUnit>& got, const std::vector<NamedUnit>& want, const char* field) -> std::string {
        const std::string fa = sk + "/" + field;
        if (got.size() != want.size())
          return fa + ": " + std::to_string(got.size()) + " " + field + " (" + list(got) + "), the airframe has " +
                 std::to_string(want.size()) + " (" + list(want) + ")";
        for (std::size_t j = 0; j < got.size(); ++j) {
          const std::string fj = fa + "/" + std::to_string(j);
          if (got[j].name != want[j].name) return fj + "/name: \"" + got[j].name + "\", the airframe has \"" + want[j].name + "\"";
          if (got[j].unit != want[j].unit)
            return fj + "/unit: " + got[j].name + " in \"" + got[j].unit + "\", the airframe has \"" + want[j].unit + "\"";
          if (got[j].role != want[j].role)
            return fj + "/role: " + got[j].name + " as \"" + got[j].role + "\", the airframe has \"" + want[j].role + "\"";
        }
        return "";
      };
      for (const std::string& e : {same(s.states, f->states, "states"), same(s.inputs, f->inputs, "inputs"),
                                   same(s.outputs, f->outputs, "outputs")})
        if (!e.empty()) return e;
      // The digests agree, so these can differ only if the set lies about its own model.
      if (s.A != f->A || s.B != f->B || s.C != f->C) return sk + ": A, B or C differ from the airframe's model";
    }
  }
  return judge_gain_set(g, a);  // bound: now judged against this vehicle's own configuration
}

}  // namespace hfc::flight
