#include "design/gain_set_tools.hpp"

#include "design/gain_set_reach_time.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <sstream>

#include "common/json.hpp"
#include "common/packed_array.hpp"

namespace hfc {
namespace {

std::string num(double x) {
  std::ostringstream s;
  s << std::setprecision(6) << x;
  return s.str();
}

std::string relative(double a, double b) {
  if (a == b) return "unchanged";
  if (a == 0) return "was 0";
  std::ostringstream s;
  s << std::showpos << std::setprecision(3) << 100 * (b - a) / std::abs(a) << " %";
  return s.str();
}

void matrix(std::ostringstream& o, const std::string& name, const Eigen::MatrixXd& m) {
  o << "    " << name << " (" << m.rows() << "x" << m.cols() << "):\n";
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    o << "      ";
    for (Eigen::Index j = 0; j < m.cols(); ++j) o << " " << std::setw(12) << num(m(i, j));
    o << "\n";
  }
}

using common::json::Value;

// A diff of two gain-set content trees, every field (issue 13: the typed diff
// skipped C, the envelope, the coordination parameters and the offset). Paths
// are printed as an engineer reads them: a vehicle by its id, a subsystem by
// its key, the value of a {value, unit} quantity under the quantity's name,
// matrix entries as (row,col) and vector entries as (i), counting from 1.
struct TreeDiff {
  std::vector<GainSetDiff::Change>& out;

  static bool is_packed(const Value& v) { return v.is_object() && v.find("encoding") && v.find("data"); }
  static bool numbers(const Value::Array& a) {
    return std::all_of(a.begin(), a.end(), [](const Value& x) { return x.is_number(); });
  }
  static std::string text(const Value& v) {
    if (v.is_number()) return num(v.as_double());
    if (v.is_string()) return "\"" + v.as_string() + "\"";
    if (v.is_bool()) return v.as_bool() ? "true" : "false";
    return common::json::canonical(v);
  }
  static std::string label(const Value& element, std::size_t i) {
    for (const char* k : {"id", "key", "check"})
      if (const Value* n = element.find(k); n && n->is_string()) return n->as_string();
    return "[" + std::to_string(i) + "]";
  }
  static std::string join(const std::string& path, const std::string& part) { return path.empty() ? part : path + "." + part; }

  void line(const std::string& path, const std::string& what) { out.push_back({path, what}); }

  void packed(const std::string& path, const Value& a, const Value& b) {
    const auto va = common::unpack_float64(a.find("data")->as_string()), vb = common::unpack_float64(b.find("data")->as_string());
    if (!va || !vb) return line(path, "packed values unreadable");
    if (va->size() != vb->size()) return line(path, std::to_string(va->size()) + " -> " + std::to_string(vb->size()) + " values");
    std::size_t moved = 0;
    double worst = 0;
    for (std::size_t i = 0; i < va->size(); ++i)
      if ((*va)[i] != (*vb)[i]) ++moved, worst = std::max(worst, std::abs((*vb)[i] - (*va)[i]));
    const Value* unit = a.find("unit");
    if (moved)
      line(path, std::to_string(moved) + " of " + std::to_string(va->size()) + " values changed, largest by " + num(worst) +
                     (unit && unit->is_string() ? " " + unit->as_string() : std::string()));
  }

  void walk(const std::string& path, const Value& a, const Value& b) {
    if (is_packed(a) && is_packed(b)) return packed(path, a, b);
    if (a.is_object() && b.is_object()) {
      const bool quantity = a.find("value") && a.find("unit") && a.as_object().size() == 2;
      for (const auto& m : a.as_object()) {
        const Value* other = b.find(m.key);
        const std::string p = quantity && m.key == "value" ? path : join(path, m.key);
        if (!other) line(p, "only in a");
        else walk(p, m.value, *other);
      }
      for (const auto& m : b.as_object())
        if (!a.find(m.key)) line(join(path, m.key), "only in b");
      return;
    }
    if (a.is_array() && b.is_array()) {
      const auto &x = a.as_array(), &y = b.as_array();
      if (x.size() != y.size()) return line(path, std::to_string(x.size()) + " -> " + std::to_string(y.size()) + " elements");
      const bool matrix = !x.empty() && std::all_of(x.begin(), x.end(), [](const Value& r) { return r.is_array() && numbers(r.as_array()); });
      if (numbers(x) && numbers(y) && x.size() > 16) {  // long tables (supervisor, entry_of): one line
        std::size_t moved = 0;
        for (std::size_t i = 0; i < x.size(); ++i) moved += x[i].as_double() != y[i].as_double();
        if (moved) line(path, std::to_string(moved) + " of " + std::to_string(x.size()) + " entries differ");
        return;
      }
      for (std::size_t i = 0; i < x.size(); ++i) {
        if (matrix && y[i].is_array() && y[i].as_array().size() == x[i].as_array().size()) {
          for (std::size_t j = 0; j < x[i].as_array().size(); ++j)
            scalar(path + "(" + std::to_string(i + 1) + "," + std::to_string(j + 1) + ")", x[i].as_array()[j], y[i].as_array()[j]);
        } else if (x[i].is_number()) {
          scalar(path + "(" + std::to_string(i + 1) + ")", x[i], y[i]);
        } else {
          // An element named by its id or key stands for the array: "follower.subsystem_1", not "...subsystems.subsystem_1".
          const std::string l = label(x[i], i);
          const auto dot = path.rfind('.');
          const std::string base = l[0] == '[' ? path : dot == std::string::npos ? std::string() : path.substr(0, dot);
          walk(l[0] == '[' ? path + l : join(base, l), x[i], y[i]);
        }
      }
      return;
    }
    scalar(path, a, b);
  }

  void scalar(const std::string& path, const Value& a, const Value& b) {
    if (a.is_number() && b.is_number()) {
      if (a.as_double() != b.as_double())
        line(path, num(a.as_double()) + " -> " + num(b.as_double()) + " (" + relative(a.as_double(), b.as_double()) + ")");
      return;
    }
    if (common::json::canonical(a) != common::json::canonical(b)) line(path, text(a) + " -> " + text(b));
  }
};

}  // namespace

std::string gain_set_verify_text(const std::string& path, const flight::GainSetLoad& load, const ReachTimeRecheck* rederived) {
  std::ostringstream o;
  if (!load) {
    o << "REFUSED " << load.error << "\n";
    return o.str();
  }
  const flight::GainSet& g = *load;
  o << "ACCEPTED " << path << "\n  digest sha256 " << g.digest << "\n  created " << g.created_utc << ", workbench "
    << g.workbench_commit << "\n  vehicles:";
  for (const auto& v : g.vehicles) o << " " << v.id << " (" << v.role << ")";
  o << "\n  schema " << g.schema;
  if (g.schema == flight::kGainSetSchemaV1)
    o << ": carries no model digest or signal roles, so a vehicle refuses to fly it (re-export it with this workbench)";
  else
    for (const auto& v : g.vehicles) o << "\n  " << v.id << " designed on airframe \"" << v.airframe << "\", model digest " << v.model_digest;
  o << "\n  loader re-checks passed: schema, fields, dimensions, finite values, digest, A+BF Hurwitz, vertex values within the "
       "velocity bound, supervisor table well formed and nonblocking\n  design validation summary:\n";
  for (const auto& c : g.validation) o << "    [" << (c.passed ? "pass" : "FAIL") << "] " << c.check << ": " << c.figure << "\n";
  if (rederived && rederived->judged) {
    const ReachTimeRecheck& r = *rederived;
    o << "  re-derived from this file: time to ring 1 ";
    if (r.certified) o << "within " << r.bound_s << " s from every start (worst from " << r.worst_start << ")";
    else o << "not bounded (" << r.why_not << ")";
    o << (!r.sealed ? "; the set seals no such check (exported before it)" : r.agrees ? "; agrees with the sealed figure" : "; DISAGREES with the sealed figure")
      << "\n";
  }
  return o.str();
}

nlohmann::json gain_set_verify_json(const std::string& path, const flight::GainSetLoad& load, const std::string& airframe,
                                    const std::string& binding_error, const ReachTimeRecheck* rederived) {
  nlohmann::json j = {{"schema", "hfc.gain_set_verdict/1"}, {"file", path}, {"verdict", load ? "accepted" : "refused"}};
  if (!load) {
    j["reason"] = load.error;
    return j;
  }
  const flight::GainSet& g = *load;
  j["digest"] = g.digest;
  j["gain_set_schema"] = g.schema;
  j["created_utc"] = g.created_utc;
  j["workbench_commit"] = g.workbench_commit;
  j["signed"] = !g.signature.empty();
  j["vehicles"] = nlohmann::json::array();
  for (const auto& v : g.vehicles)
    j["vehicles"].push_back({{"id", v.id}, {"role", v.role}, {"airframe", v.airframe}, {"model_digest", v.model_digest}});
  j["validation"] = nlohmann::json::array();
  for (const auto& c : g.validation) j["validation"].push_back({{"check", c.check}, {"figure", c.figure}, {"passed", c.passed}});
  if (rederived && rederived->judged) {
    const ReachTimeRecheck& r = *rederived;
    j["rederived"] = {{"check", "formation: time to ring 1 bounded (abstraction)"},
                      {"certified", r.certified},
                      {"bound_s", r.certified ? nlohmann::json(r.bound_s) : nlohmann::json(nullptr)},
                      {"worst_start", r.worst_start},
                      {"sealed", r.sealed},
                      {"agrees", r.agrees}};
    if (!r.agrees) j["verdict"] = "refused", j["reason"] = "the re-derived time-to-ring-1 bound disagrees with the sealed figure";
  }
  if (!airframe.empty()) {
    j["binding"] = {{"airframe", airframe}, {"bound", binding_error.empty()}};
    if (!binding_error.empty()) j["binding"]["reason"] = binding_error;
  }
  return j;
}

namespace {
// How many cells have an entry for label l, and the smallest margin among them.
std::pair<int, double> label_census(const flight::FormationGains& f, std::size_t l) {
  int n = 0;
  double lo = INFINITY;
  for (int c = 0; c < f.cells; ++c) {
    const int e = f.entry_of[static_cast<std::size_t>(c) * f.labels.size() + l];
    if (e >= 0) ++n, lo = std::min(lo, f.margin[static_cast<std::size_t>(e)]);
  }
  return {n, lo};
}
}  // namespace

std::string gain_set_show_text(const flight::GainSet& g) {
  std::ostringstream o;
  o << "gain set " << g.digest.substr(0, 16) << "... created " << g.created_utc << "\n";
  for (const auto& v : g.vehicles) {
    o << "\nvehicle " << v.id << " (" << v.role << "): servo limit " << num(v.servo_limit_rad) << " rad; envelope: z > "
      << num(v.envelope.altitude_min_m) << " m, |V| < " << num(v.envelope.velocity_max_m_s) << " m/s, |omega_z| < "
      << num(v.envelope.yaw_rate_max_rad_s) << " rad/s, angles < " << num(v.envelope.angle_max_rad) << " rad\n";
    for (const auto& s : v.subsystems) {
      o << "  " << s.key << ": gamma " << num(s.gamma) << " (gamma* " << num(s.gamma_star) << "), K_p = diag(";
      for (Eigen::Index i = 0; i < s.K_p.size(); ++i) o << (i ? ", " : "") << num(s.K_p(i));
      o << ")" << (s.kp_override ? " [outside the ||G22|| box, override]" : "") << "\n    states:";
      for (const auto& x : s.states) o << " " << x.name << " [" << x.unit << "]";
      o << "\n";
      matrix(o, "F", s.F);
      matrix(o, "G", s.G);
    }
    if (!v.formation) continue;
    const auto& f = *v.formation;
    o << "  formation: " << (f.spherical ? "spherical" : "polar") << " partition R_m = " << num(f.R_m) << " m, n_r = " << f.n_r
      << ", n_theta = " << f.n_theta;
    if (f.spherical) o << ", n_phi = " << f.n_phi;
    o << " (" << f.convention << "), " << f.cells << " cells; |u| <= " << num(f.v_max_m_s) << " m/s (" << f.bound_kind
      << "); tau_d " << num(f.tau_d_s) << " s, detection band " << num(f.detection_band_m) << " m, smoothing " << num(f.smoothing_s) << " s\n";
    for (std::size_t l = 0; l < f.labels.size(); ++l) {
      const auto [n, lo] = label_census(f, l);
      o << "    " << std::left << std::setw(8) << f.labels[l] << std::right << n << " cells";
      if (n) o << ", smallest margin " << num(lo);
      o << "\n";
    }
    o << "  supervisor: " << f.supervisor.states() << " states, " << f.supervisor.events() << " events, "
      << f.supervisor.edge_event.size() << " transitions\n";
  }
  return o.str();
}

nlohmann::json gain_set_show_json(const flight::GainSet& g) {
  auto rows = [](const Eigen::MatrixXd& m) {
    nlohmann::json r = nlohmann::json::array();
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      nlohmann::json row = nlohmann::json::array();
      for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
      r.push_back(row);
    }
    return r;
  };
  nlohmann::json vehicles = nlohmann::json::array();
  for (const auto& v : g.vehicles) {
    nlohmann::json subsystems = nlohmann::json::array();
    for (const auto& s : v.subsystems) {
      nlohmann::json states = nlohmann::json::array(), kp = nlohmann::json::array();
      for (const auto& x : s.states) states.push_back({{"name", x.name}, {"unit", x.unit}});
      for (Eigen::Index i = 0; i < s.K_p.size(); ++i) kp.push_back(s.K_p(i));
      subsystems.push_back({{"key", s.key}, {"gamma", s.gamma}, {"gamma_star", s.gamma_star}, {"K_p", kp},
                            {"kp_override", s.kp_override}, {"states", states}, {"F", rows(s.F)}, {"G", rows(s.G)}});
    }
    nlohmann::json veh = {{"id", v.id},
                          {"role", v.role},
                          {"servo_limit_rad", v.servo_limit_rad},
                          {"envelope",
                           {{"altitude_min_m", v.envelope.altitude_min_m},
                            {"velocity_max_m_s", v.envelope.velocity_max_m_s},
                            {"yaw_rate_max_rad_s", v.envelope.yaw_rate_max_rad_s},
                            {"angle_max_rad", v.envelope.angle_max_rad}}},
                          {"subsystems", subsystems},
                          {"formation", nullptr}};
    if (v.formation) {
      const auto& f = *v.formation;
      nlohmann::json labels = nlohmann::json::array();
      for (std::size_t l = 0; l < f.labels.size(); ++l) {
        const auto [n, lo] = label_census(f, l);
        labels.push_back({{"label", f.labels[l]}, {"cells", n}, {"smallest_margin", n ? nlohmann::json(lo) : nlohmann::json(nullptr)}});
      }
      veh["formation"] = {{"partition", f.spherical ? "spherical" : "polar"},
                          {"R_m_m", f.R_m},
                          {"n_r", f.n_r},
                          {"n_theta", f.n_theta},
                          {"n_phi", f.spherical ? nlohmann::json(f.n_phi) : nlohmann::json(nullptr)},
                          {"count_convention", f.convention},
                          {"cells", f.cells},
                          {"v_max_m_s", f.v_max_m_s},
                          {"velocity_bound", f.bound_kind},
                          {"tau_d_s", f.tau_d_s},
                          {"detection_band_m", f.detection_band_m},
                          {"smoothing_s", f.smoothing_s},
                          {"labels", labels},
                          {"supervisor", {{"states", f.supervisor.states()}, {"events", f.supervisor.events()},
                                          {"transitions", f.supervisor.edge_event.size()}}}};
    }
    vehicles.push_back(veh);
  }
  return {{"schema", "hfc.gain_set_summary/1"}, {"digest", g.digest}, {"created_utc", g.created_utc}, {"vehicles", vehicles}};
}

GainSetDiff gain_set_diff(const flight::GainSet& a, const flight::GainSet& b, const common::json::Value& content_a,
                          const common::json::Value& content_b) {
  GainSetDiff d;
  d.digest_a = a.digest;
  d.digest_b = b.digest;
  const Value empty{Value::Array{}};
  auto member = [&](const Value& c, const char* k) -> const Value& {
    const Value* v = c.find(k);
    return v ? *v : empty;
  };
  TreeDiff{d.gains}.walk("", member(content_a, "vehicles"), member(content_b, "vehicles"));
  TreeDiff{d.provenance}.walk("provenance", member(content_a, "provenance"), member(content_b, "provenance"));
  // A check may be listed once per channel or loop under one name: match the
  // k-th occurrence of a name in a with the k-th in b.
  auto keyed = [](const std::vector<flight::ValidationItem>& v) {
    std::map<std::string, int> seen;
    std::vector<std::pair<std::string, const flight::ValidationItem*>> out;
    for (const auto& c : v) out.emplace_back(c.check + "#" + std::to_string(seen[c.check]++), &c);
    return out;
  };
  const auto ka = keyed(a.validation), kb = keyed(b.validation);
  auto find = [](const auto& list, const std::string& key) -> const flight::ValidationItem* {
    for (const auto& [k, c] : list)
      if (k == key) return c;
    return nullptr;
  };
  for (const auto& [key, cb] : kb) {
    const flight::ValidationItem* ca = find(ka, key);
    if (!ca) d.checks.push_back({"new", cb->check, "", cb->figure});
    else if (ca->figure != cb->figure) d.checks.push_back({"moved", cb->check, ca->figure, cb->figure});
  }
  for (const auto& [key, ca] : ka)
    if (!find(kb, key)) d.checks.push_back({"dropped", ca->check, ca->figure, ""});
  return d;
}

std::string gain_set_diff_text(const GainSetDiff& d) {
  std::ostringstream o;
  o << "a: " << d.digest_a.substr(0, 16) << "...  b: " << d.digest_b.substr(0, 16) << "...\n";
  for (const auto& c : d.gains) o << "  " << c.path << ": " << c.what << "\n";
  if (!d.provenance.empty()) {
    o << "provenance (not counted):\n";
    for (const auto& c : d.provenance) o << "  " << c.path << ": " << c.what << "\n";
  }
  o << "validation figures:\n";
  for (const auto& c : d.checks) {
    if (c.kind == "new") o << "  new check: " << c.check << ": " << c.b << "\n";
    else if (c.kind == "moved") o << "  " << c.check << ":\n    a: " << c.a << "\n    b: " << c.b << "\n";
    else o << "  check dropped: " << c.check << "\n";
  }
  if (d.checks.empty()) o << "  none moved\n";
  o << (d.gains.empty() ? std::string("gains identical") : std::to_string(d.gains.size()) + " gain entries differ") << "\n";
  return o.str();
}

nlohmann::json gain_set_diff_json(const GainSetDiff& d) {
  auto changes = [](const std::vector<GainSetDiff::Change>& v) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& c : v) a.push_back({{"path", c.path}, {"change", c.what}});
    return a;
  };
  nlohmann::json checks = nlohmann::json::array();
  for (const auto& c : d.checks) checks.push_back({{"kind", c.kind}, {"check", c.check}, {"a", c.a}, {"b", c.b}});
  return {{"schema", "hfc.gain_set_diff/1"}, {"digest_a", d.digest_a},           {"digest_b", d.digest_b},
          {"gains", changes(d.gains)},       {"provenance", changes(d.provenance)}, {"validation", checks},
          {"gains_identical", d.gains.empty()}};
}

}  // namespace hfc
