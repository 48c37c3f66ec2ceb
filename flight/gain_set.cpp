#include "flight/gain_set.hpp"

#include <array>
#include <cmath>
#include <span>
#include <sstream>
#include <stdexcept>

#include "common/packed_array.hpp"
#include "common/read_file.hpp"
#include "common/sha256.hpp"
#include "common/strict_reader.hpp"
#include "flight/airframe.hpp"
#include "flight/gain_set_schema.hpp"
#include "synthesis/formation/polar_partition.hpp"
#include "synthesis/formation/spherical_partition.hpp"

namespace hfc::flight {

std::uint8_t parse_hold_axes(std::string_view text) noexcept {
  static constexpr char kAxes[] = "xyzh";
  std::uint8_t mask = 0;
  int next = 0;  // the axes must come in order, each once
  for (const char ch : text) {
    int a = next;
    while (a < 4 && kAxes[a] != ch) ++a;
    if (a == 4) return 0;
    mask = static_cast<std::uint8_t>(mask | (1u << a));
    next = a + 1;
  }
  return mask;
}

std::string hold_axes_text(std::uint8_t axes) {
  std::string s;
  for (int a = 0; a < 4; ++a)
    if (axes & (1u << a)) s += "xyzh"[a];
  return s;
}

namespace json = common::json;
using common::read_file;
using common::Sha256;
using common::kPackedFloat64;
using common::unpack_float64;
using common::base64;

using json::Value;

namespace {

using namespace common::strict;

// A flat object of {"value", "unit"} members read through its schema table
// (gain_set_schema.hpp): exactly the table's keys (and `more`, read by the
// caller), each in its unit, positive where the table says so.
template <class T, std::size_t N>
void read_quantities(const Value& o, const At& at, const std::array<schema::Quantity<T>, N>& table, T& out,
                     std::span<const char* const> more = {}) {
  const std::array<const char*, N> keys = schema::keys_of(table);
  only_keys(o, at, keys, more);
  for (const schema::Quantity<T>& q : table)
    out.*q.field = q.positive ? positive_quantity(member(o, at, q.key), at / q.key, q.unit) : quantity(member(o, at, q.key), at / q.key, q.unit);
}

// Schema /2 signals may carry a role (airframe.hpp), /1 signals do not.
std::vector<NamedUnit> signals(const Value& v, const At& at, bool v2) {
  std::vector<NamedUnit> s;
  const Value::Array& a = array(v, at);
  if (a.empty()) at.fail("expected at least one signal");
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (v2) only_keys(a[i], at / i, schema::kSignal);
    else only_keys(a[i], at / i, schema::kSignalV1);
    NamedUnit n{string(member(a[i], at / i, "name"), at / i / "name"), string(member(a[i], at / i, "unit"), at / i / "unit"), ""};
    if (const Value* r = a[i].find("role")) n.role = string(*r, at / i / "role");
    if (const std::string e = role_error(n); !e.empty()) (at / i).fail(e);
    s.push_back(std::move(n));
  }
  return s;
}

std::vector<int> int_array(const Value& v, const At& at, std::size_t size, long lo, long hi) {
  const Value::Array& a = array(v, at, size);
  std::vector<int> out;
  out.reserve(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Value& e = a[i];  // the fast path first: this runs over every supervisor edge
    if (!e.is_integer()) (at / i).fail("expected an integer");
    const std::int64_t x = e.as_int();
    if (x < lo || x > hi) (at / i).fail("integer " + std::to_string(x) + " outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    out.push_back(static_cast<int>(x));
  }
  return out;
}

std::vector<double> packed(const Value& o, const At& at, const char* unit, std::size_t count) {
  only_keys(o, at, schema::kPackedArray);
  const std::string u = string(member(o, at, "unit"), at / "unit");
  if (u != unit) (at / "unit").fail("expected unit \"" + std::string(unit) + "\", found \"" + u + "\"");
  if (string(member(o, at, "encoding"), at / "encoding") != kPackedFloat64)
    (at / "encoding").fail(std::string("expected \"") + kPackedFloat64 + "\"");
  const Value::Array& shape = array(member(o, at, "shape"), at / "shape");
  std::size_t product = 1;
  for (std::size_t i = 0; i < shape.size(); ++i) product *= static_cast<std::size_t>(integer(shape[i], at / "shape" / i, 0, 1L << 30));
  if (product != count) (at / "shape").fail("holds " + std::to_string(product) + " values, expected " + std::to_string(count));
  auto values = unpack_float64(string(member(o, at, "data"), at / "data"));
  if (!values) (at / "data").fail("not valid base64 of float64 values");
  if (values->size() != count)
    (at / "data").fail("decodes to " + std::to_string(values->size()) + " values, expected " + std::to_string(count));
  for (std::size_t i = 0; i < values->size(); ++i)
    if (!std::isfinite((*values)[i])) (at / "data").fail("value " + std::to_string(i) + " is not finite");
  return std::move(*values);
}

double spectral_abscissa(const Eigen::MatrixXd& M) {
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(M, false).eigenvalues();
  double a = -INFINITY;
  for (Eigen::Index i = 0; i < ev.size(); ++i) a = std::max(a, ev(i).real());
  return a;
}

std::string figure(double x) {
  std::ostringstream s;
  s.precision(4);
  s << x;
  return s.str();
}

SubsystemGains read_subsystem(const Value& o, const At& at, bool v2) {
  only_keys(o, at, schema::kSubsystem);
  SubsystemGains s;
  s.key = string(member(o, at, "key"), at / "key");
  s.states = signals(member(o, at, "states"), at / "states", v2);
  s.inputs = signals(member(o, at, "inputs"), at / "inputs", v2);
  s.outputs = signals(member(o, at, "outputs"), at / "outputs", v2);
  const auto n = static_cast<Eigen::Index>(s.states.size()), m = static_cast<Eigen::Index>(s.inputs.size()),
             p = static_cast<Eigen::Index>(s.outputs.size());
  s.A = matrix(member(o, at, "A"), at / "A", n, n);
  s.B = matrix(member(o, at, "B"), at / "B", n, m);
  s.C = matrix(member(o, at, "C"), at / "C", p, n);
  s.F = matrix(member(o, at, "F"), at / "F", m, n);
  s.G = matrix(member(o, at, "G"), at / "G", m, p);
  s.K_p = vector(member(o, at, "K_p"), at / "K_p", p);
  if (v2) s.k_p_nominal = positive_quantity(member(o, at, "k_p_nominal"), at / "k_p_nominal", kKpUnit);
  else if (o.find("k_p_nominal")) (at / "k_p_nominal").fail("not part of hfc.gain_set/1");
  s.gamma = positive_quantity(member(o, at, "gamma"), at / "gamma", "1");
  s.gamma_star = positive_quantity(member(o, at, "gamma_star"), at / "gamma_star", "1");
  if (s.gamma < s.gamma_star) (at / "gamma").fail("gamma " + figure(s.gamma) + " is below gamma_star " + figure(s.gamma_star));
  s.kp_override = boolean(member(o, at, "kp_override"), at / "kp_override");
  // Re-check what is cheap to re-check: the inner loop must be Hurwitz on the model it was designed for.
  const double abscissa = spectral_abscissa(s.A + s.B * s.F);
  if (!(abscissa < 0))
    (at / "F").fail("A + B F is not Hurwitz: largest real part of its eigenvalues " + figure(abscissa) + " >= 0");
  for (Eigen::Index i = 0; i < p; ++i)
    if (!(s.K_p(i) > 0)) (at / "K_p" / "value" / static_cast<std::size_t>(i)).fail("K_p entries must be positive");
  return s;
}

SupervisorTable read_supervisor(const Value& o, const At& at, const FormationGains& f) {
  only_keys(o, at, schema::kSupervisor);
  SupervisorTable t;
  const Value::Array& names = array(member(o, at, "states"), at / "states");
  if (names.empty()) (at / "states").fail("the supervisor has no states");
  for (std::size_t i = 0; i < names.size(); ++i) t.state_names.push_back(string(names[i], at / "states" / i));
  const std::size_t X = names.size();
  const long Xl = static_cast<long>(X);
  const Value::Array& events = array(member(o, at, "events"), at / "events");
  if (events.empty()) (at / "events").fail("the supervisor has no events");
  for (std::size_t e = 0; e < events.size(); ++e) {
    const At ae = at / "events" / e;
    const Value& ev = events[e];
    if (!ev.is_object()) ae.fail("expected an object");
    t.event_names.push_back(string(member(ev, ae, "name"), ae / "name"));
    const std::string kind = string(member(ev, ae, "kind"), ae / "kind");
    int label = -1, from = -1, to = -1;
    if (kind == "command") {
      only_keys(ev, ae, schema::kCommandEvent);
      label = integer(member(ev, ae, "label"), ae / "label", 0, static_cast<long>(f.labels.size()) - 1);
      t.event_kind.push_back(SupervisorTable::EventKind::Command);
    } else if (kind == "alarm") {
      only_keys(ev, ae, schema::kAlarmEvent);
      t.event_kind.push_back(SupervisorTable::EventKind::Alarm);
    } else if (kind == "detection") {
      only_keys(ev, ae, schema::kDetectionEvent);
      // from = -1: from any other cell of ring 1, while keeping the formation (d(*>1,j), docs/des.md).
      from = integer(member(ev, ae, "from"), ae / "from", -1, f.cells - 1);
      to = integer(member(ev, ae, "to"), ae / "to", 0, f.cells - 1);
      const int rings = f.convention == "cells" ? f.n_r : f.n_r - 1;  // flat cell indices run ring by ring
      if (from < 0 && to >= f.cells / rings) (ae / "to").fail("a crossing from any cell (from = -1) must enter a cell of ring 1");
      t.event_kind.push_back(SupervisorTable::EventKind::Detection);
    } else {
      (ae / "kind").fail("expected \"command\", \"alarm\" or \"detection\", found \"" + kind + "\"");
    }
    t.event_label.push_back(label);
    t.detection_from.push_back(from);
    t.detection_to.push_back(to);
  }
  const long E = static_cast<long>(events.size());
  const std::vector<int> marked = int_array(member(o, at, "marked"), at / "marked", X, 0, 1);
  t.marked.assign(marked.begin(), marked.end());
  t.region = int_array(member(o, at, "region"), at / "region", X, -1, f.cells - 1);
  t.offset = int_array(member(o, at, "offset"), at / "offset", X + 1, 0, 1L << 30);
  if (t.offset.front() != 0) (at / "offset" / 0).fail("must be 0");
  for (std::size_t x = 0; x < X; ++x)
    if (t.offset[x + 1] < t.offset[x]) (at / "offset" / (x + 1)).fail("offsets must not decrease");
  const auto edges = static_cast<std::size_t>(t.offset.back());
  t.edge_event = int_array(member(o, at, "edge_event"), at / "edge_event", edges, 0, E - 1);
  t.edge_next = int_array(member(o, at, "edge_next"), at / "edge_next", edges, 0, Xl - 1);
  t.command = int_array(member(o, at, "command"), at / "command", X, -1, E - 1);
  t.initial_by_cell = int_array(member(o, at, "initial_by_cell"), at / "initial_by_cell", static_cast<std::size_t>(f.cells), 0, Xl - 1);
  for (std::size_t x = 0; x < X; ++x) {
    const At ax = at / "states" / x;
    for (int k = t.offset[x] + 1; k < t.offset[x + 1]; ++k)
      if (t.edge_event[k] <= t.edge_event[k - 1]) ax.fail("transitions not sorted by event, or an event twice (nondeterministic)");
    const int c = t.command[x];
    if (c < 0) continue;
    if (t.event_kind[c] != SupervisorTable::EventKind::Command) ax.fail("its command \"" + t.event_names[c] + "\" is not a command event");
    bool enabled = false;
    for (int k = t.offset[x]; k < t.offset[x + 1]; ++k) enabled = enabled || t.edge_event[k] == c;
    if (!enabled) ax.fail("its command \"" + t.event_names[c] + "\" has no transition there");
    if (t.region[x] < 0) ax.fail("a command on a detection element");
    if (f.entry_of[static_cast<std::size_t>(t.region[x]) * f.labels.size() + t.event_label[c]] < 0)
      ax.fail("commands \"" + t.event_names[c] + "\" but the vertex table has no validated entry for that cell and label");
  }
  for (int c = 0; c < f.cells; ++c)
    if (t.region[t.initial_by_cell[c]] != c) (at / "initial_by_cell" / static_cast<std::size_t>(c)).fail("state is not in that cell");
  // Nonblocking re-check: every state reachable from an initial state reaches a marked one.
  std::vector<unsigned char> reach(X, 0), coreach(X, 0);
  std::vector<int> stack(t.initial_by_cell.begin(), t.initial_by_cell.end());
  for (int x : stack) reach[x] = 1;
  while (!stack.empty()) {
    const int x = stack.back();
    stack.pop_back();
    for (int k = t.offset[x]; k < t.offset[x + 1]; ++k)
      if (!reach[t.edge_next[k]]) reach[t.edge_next[k]] = 1, stack.push_back(t.edge_next[k]);
  }
  std::vector<int> in_offset(X + 1, 0), in_from(edges);
  for (std::size_t k = 0; k < edges; ++k) ++in_offset[t.edge_next[k] + 1];
  for (std::size_t x = 0; x < X; ++x) in_offset[x + 1] += in_offset[x];
  std::vector<int> fill(in_offset.begin(), in_offset.end() - 1);
  for (std::size_t x = 0; x < X; ++x)
    for (int k = t.offset[x]; k < t.offset[x + 1]; ++k) in_from[fill[t.edge_next[k]]++] = static_cast<int>(x);
  for (std::size_t x = 0; x < X; ++x)
    if (t.marked[x]) coreach[x] = 1, stack.push_back(static_cast<int>(x));
  while (!stack.empty()) {
    const int y = stack.back();
    stack.pop_back();
    for (int k = in_offset[y]; k < in_offset[y + 1]; ++k)
      if (!coreach[in_from[k]]) coreach[in_from[k]] = 1, stack.push_back(in_from[k]);
  }
  for (std::size_t x = 0; x < X; ++x)
    if (reach[x] && !coreach[x]) (at / "states" / x).fail("blocking: reachable but cannot reach a marked state");
  return t;
}

FormationGains read_formation(const Value& o, const At& at, int version) {
  const bool v3 = version >= 3;
  if (version >= 4) only_keys(o, at, schema::kFormation);
  else if (v3) only_keys(o, at, schema::kFormationV3);
  else only_keys(o, at, schema::kFormationV2);
  FormationGains f;
  const At ap = at / "partition";
  const Value& p = member(o, at, "partition");
  only_keys(p, ap, schema::kPartition);
  const std::string kind = string(member(p, ap, "kind"), ap / "kind");
  if (kind != "polar" && kind != "spherical") (ap / "kind").fail("expected \"polar\" or \"spherical\"");
  f.spherical = kind == "spherical";
  f.R_m = positive_quantity(member(p, ap, "R_m"), ap / "R_m", "m");
  f.n_r = integer(member(p, ap, "n_r"), ap / "n_r", 1, 10000);
  f.n_theta = integer(member(p, ap, "n_theta"), ap / "n_theta", 1, 10000);
  f.n_phi = f.spherical ? integer(member(p, ap, "n_phi"), ap / "n_phi", 1, 10000) : 0;
  if (!f.spherical && p.find("n_phi")) (ap / "n_phi").fail("only for a spherical partition");
  f.convention = string(member(p, ap, "count_convention"), ap / "count_convention");
  if (f.convention != "cells" && f.convention != "curves") (ap / "count_convention").fail("expected \"cells\" or \"curves\"");
  const At ab = at / "velocity_bound";
  const Value& b = member(o, at, "velocity_bound");
  only_keys(b, ab, schema::kVelocityBound);
  f.bound_kind = string(member(b, ab, "kind"), ab / "kind");
  if (f.bound_kind != "ball" && f.bound_kind != "box") (ab / "kind").fail("expected \"ball\" or \"box\"");
  f.v_max_m_s = positive_quantity(member(b, ab, "v_max"), ab / "v_max", "m/s");
  f.tau_d_s = positive_quantity(member(o, at, "tau_d"), at / "tau_d", "s");
  if (v3) {
    f.detection_band_m = quantity(member(o, at, "detection_band"), at / "detection_band", "m");
    // A band as wide as a ring would let the estimate cross the next ring's edge before the first crossing is confirmed.
    const int rings = f.convention == "cells" ? f.n_r : f.n_r - 1;
    if (!(f.detection_band_m >= 0) || !(f.detection_band_m < f.R_m / std::max(rings, 1)))
      (at / "detection_band" / "value").fail("must be at least 0 and less than the ring width " + figure(f.R_m / std::max(rings, 1)) + " m");
  }
  f.smoothing_s = positive_quantity(member(o, at, "smoothing_time"), at / "smoothing_time", "s");
  f.dim = f.spherical ? 3 : 2;
  const Eigen::VectorXd off = vector(member(o, at, "desired_offset"), at / "desired_offset", 3);
  f.desired_offset_m = off;
  if (version >= 4) {
    f.reference = string(member(o, at, "reference"), at / "reference");
    if (f.reference.empty()) (at / "reference").fail("expected \"leader\" or a follower's id");
  }
  const Value::Array& labels = array(member(o, at, "labels"), at / "labels", f.spherical ? 7 : 5);
  for (std::size_t i = 0; i < labels.size(); ++i) f.labels.push_back(string(labels[i], at / "labels" / i));

  const At av = at / "vertex_table";
  const Value& v = member(o, at, "vertex_table");
  only_keys(v, av, schema::kVertexTable);
  f.cells = integer(member(v, av, "cells"), av / "cells", 1, 1L << 24);
  long expected = 0;
  try {
    const auto conv = formation::parse_count_convention(f.convention);
    expected = f.spherical ? formation::SphericalPartition(f.R_m, f.n_r, f.n_theta, f.n_phi, conv).cell_count()
                           : formation::PolarPartition(f.R_m, f.n_r, f.n_theta, conv).cell_count();
  } catch (const std::invalid_argument& e) {
    ap.fail(e.what());
  }
  if (f.cells != expected) (av / "cells").fail(std::to_string(f.cells) + " cells, the partition has " + std::to_string(expected));
  f.vertices = integer(member(v, av, "vertices"), av / "vertices", 4, 8);
  if (f.vertices != (1 << f.dim)) (av / "vertices").fail("must be 2^dim");
  const std::size_t L = f.labels.size();
  f.entry_of = int_array(member(v, av, "entry_of"), av / "entry_of", static_cast<std::size_t>(f.cells) * L, -1, 1L << 30);
  std::size_t entries = 0;
  for (std::size_t i = 0; i < f.entry_of.size(); ++i)
    if (f.entry_of[i] >= 0) {
      if (static_cast<std::size_t>(f.entry_of[i]) != entries) (av / "entry_of" / i).fail("entries must be numbered in order");
      ++entries;
    }
  f.values = packed(member(v, av, "values"), av / "values", "m/s", entries * static_cast<std::size_t>(f.vertices * f.dim));
  f.margin = packed(member(v, av, "margin"), av / "margin", "1", entries);
  const double tol = 1e-9 * f.v_max_m_s;
  for (std::size_t e = 0; e < entries; ++e) {
    if (!(f.margin[e] > 0)) (av / "margin").fail("entry " + std::to_string(e) + " has no positive validated margin");
    for (int m = 0; m < f.vertices; ++m) {
      const double* u = &f.values[(e * f.vertices + m) * f.dim];
      double norm = 0, inf = 0;
      for (int d = 0; d < f.dim; ++d) norm += u[d] * u[d], inf = std::max(inf, std::abs(u[d]));
      const double size = f.bound_kind == "ball" ? std::sqrt(norm) : inf;
      if (size > f.v_max_m_s + tol)
        (av / "values").fail("entry " + std::to_string(e) + " vertex " + std::to_string(m) + ": |u| = " + figure(size) +
                             " m/s exceeds the velocity bound " + figure(f.v_max_m_s) + " m/s");
    }
  }
  f.supervisor = read_supervisor(member(o, at, "supervisor"), at / "supervisor", f);
  return f;
}

VehicleGains read_vehicle(const Value& o, const At& at, int version) {
  const bool v2 = version >= 2, v3 = version >= 3;
  if (v2) only_keys(o, at, schema::kVehicle);
  else only_keys(o, at, schema::kVehicleV1);
  VehicleGains v;
  v.id = string(member(o, at, "id"), at / "id");
  if (v2) {
    const At aa = at / "airframe";
    const Value& a = member(o, at, "airframe");
    only_keys(a, aa, schema::kAirframe);
    v.airframe = string(member(a, aa, "name"), aa / "name");
    v.model_digest = string(member(a, aa, "model_digest"), aa / "model_digest");
    if (v.model_digest.size() != 64 || v.model_digest.find_first_not_of("0123456789abcdef") != std::string::npos)
      (aa / "model_digest").fail("expected 64 lowercase hex digits (SHA-256)");
  }
  v.role = string(member(o, at, "role"), at / "role");
  if (v.role != "leader" && v.role != "follower") (at / "role").fail("expected \"leader\" or \"follower\"");
  v.servo_limit_rad = positive_quantity(member(o, at, "servo_limit"), at / "servo_limit", "rad");
  const At ae = at / "flight_envelope";
  const Value& e = member(o, at, "flight_envelope");
  read_quantities(e, ae, schema::kFlightEnvelope, v.envelope);
  const At ac = at / "coordination";
  const Value& c = member(o, at, "coordination");
  static constexpr std::array<const char*, 5> coordination_more = {schema::kVelocityCommand, schema::kHoldBand.key, schema::kHoldAxes,
                                                                  schema::kEmergencyHoldBand.key, schema::kHoldHeadingBand.key};
  read_quantities(c, ac, schema::kCoordination, v.coordination, std::span<const char* const>(coordination_more.data(), v3 ? 5 : 1));
  v.coordination.velocity_command_m_s =
      vector(member(c, ac, schema::kVelocityCommand), ac / schema::kVelocityCommand, 3, schema::kVelocityCommandUnit);
  const Value* band = c.find(schema::kHoldBand.key);
  const Value* heading_band = c.find(schema::kHoldHeadingBand.key);
  const Value* axes = c.find(schema::kHoldAxes);
  if ((band || heading_band) && !axes) (ac / schema::kHoldAxes).fail("a hold band needs hold_axes");
  if (axes) {
    const std::string text = string(*axes, ac / schema::kHoldAxes);
    v.coordination.hold_axes = parse_hold_axes(text);
    if (!v.coordination.hold_axes)
      (ac / schema::kHoldAxes).fail("\"" + text + "\": expected held axes in order, e.g. \"z\", \"xy\", \"xyz\" or \"xyzh\"");
    // Each band goes with its axes: a position axis needs hold_band, the heading hold_heading_band, and neither comes alone.
    const bool position = v.coordination.hold_axes & kHoldPosition, heading = v.coordination.hold_axes & kHoldHeading;
    if (position != (band != nullptr))
      (ac / schema::kHoldBand.key).fail(position ? "position hold (\"" + text + "\") needs hold_band" : "a hold band without a held position axis");
    if (heading != (heading_band != nullptr))
      (ac / schema::kHoldHeadingBand.key).fail(heading ? "heading hold (\"h\") needs hold_heading_band" : "a heading band without \"h\" in hold_axes");
  }
  if (band) v.coordination.hold_band_m = positive_quantity(*band, ac / schema::kHoldBand.key, schema::kHoldBand.unit);
  if (heading_band)
    v.coordination.hold_heading_band_rad = positive_quantity(*heading_band, ac / schema::kHoldHeadingBand.key, schema::kHoldHeadingBand.unit);
  if (const Value* e = c.find(schema::kEmergencyHoldBand.key)) {
    if (!band) (ac / schema::kEmergencyHoldBand.key).fail("an emergency hold band needs position hold (hold_band and hold_axes)");
    v.coordination.emergency_hold_band_m = positive_quantity(*e, ac / schema::kEmergencyHoldBand.key, schema::kEmergencyHoldBand.unit);
  }
  // Any number of subsystems of any size: whether this vehicle can fly them is
  // bind_gain_set's and check_airframe_fits_stack's question (airframe.hpp).
  const Value::Array& subs = array(member(o, at, "subsystems"), at / "subsystems");
  if (subs.empty()) (at / "subsystems").fail("no subsystems");
  for (std::size_t i = 0; i < subs.size(); ++i) {
    v.subsystems.push_back(read_subsystem(subs[i], at / "subsystems" / i, v2));
    for (std::size_t k = 0; k < i; ++k)
      if (v.subsystems[k].key == v.subsystems[i].key) (at / "subsystems" / i / "key").fail("\"" + v.subsystems[i].key + "\" appears twice");
  }
  if (v.role == "follower") v.formation = read_formation(member(o, at, "formation"), at / "formation", version);
  else if (o.find("formation")) (at / "formation").fail("only a follower carries a formation");
  return v;
}

// Every follower's reference is the leader or another follower of the set,
// and following references from any follower reaches the leader: a chain,
// never a cycle (the follower would fly relative to itself through others).
void check_references(const GainSet& g, const At& at) {
  for (std::size_t i = 0; i < g.vehicles.size(); ++i) {
    const VehicleGains& v = g.vehicles[i];
    if (!v.formation) continue;
    const At ar = at / i / "formation" / "reference";
    const std::string& r = v.formation->reference;
    if (r == kLeaderReference) continue;
    if (r == v.id) ar.fail("\"" + r + "\": a follower cannot be its own reference");
    const VehicleGains* ref = g.vehicle(r);
    if (!ref) ar.fail("\"" + r + "\": no vehicle of this set (expected \"leader\" or a follower's id)");
    if (!ref->formation) ar.fail("\"" + r + "\" is a " + ref->role + "; a reference other than \"leader\" must be a follower of the set");
    std::string path = v.id;
    const VehicleGains* at_k = &v;
    for (std::size_t steps = 0; at_k->formation && at_k->formation->reference != kLeaderReference; ++steps) {
      if (steps > g.vehicles.size()) ar.fail("a reference cycle: " + path + " -> ...");
      at_k = g.vehicle(at_k->formation->reference);
      if (!at_k) break;  // named above when it is this vehicle's; another follower's own error is reported at its index
      path += " -> " + at_k->id;
      if (at_k == &v) ar.fail("a reference cycle: " + path);
    }
  }
}

GainSet read_content(const Value& content, const At& at, int version) {
  only_keys(content, at, schema::kContent);
  GainSet g;
  const Value& prov = member(content, at, "provenance");
  if (!prov.is_object()) (at / "provenance").fail("expected an object");
  g.provenance = json::canonical(prov);
  g.workbench_commit = string(member(prov, at / "provenance", "workbench_commit"), at / "provenance" / "workbench_commit");
  const Value::Array& vs = array(member(content, at, "vehicles"), at / "vehicles");
  if (vs.empty()) (at / "vehicles").fail("no vehicles");
  for (std::size_t i = 0; i < vs.size(); ++i) {
    g.vehicles.push_back(read_vehicle(vs[i], at / "vehicles" / i, version));
    for (std::size_t k = 0; k < i; ++k)
      if (g.vehicles[k].id == g.vehicles[i].id) (at / "vehicles" / i / "id").fail("duplicate vehicle id \"" + g.vehicles[i].id + "\"");
  }
  check_references(g, at / "vehicles");
  const Value::Array& checks = array(member(content, at, "validation"), at / "validation");
  if (checks.empty()) (at / "validation").fail("no validation summary");
  for (std::size_t i = 0; i < checks.size(); ++i) {
    const At ai = at / "validation" / i;
    only_keys(checks[i], ai, schema::kValidationItem);
    ValidationItem c{string(member(checks[i], ai, "check"), ai / "check"), string(member(checks[i], ai, "figure"), ai / "figure"),
                     boolean(member(checks[i], ai, "passed"), ai / "passed")};
    if (!c.passed) ai.fail("the design check \"" + c.check + "\" did not pass (" + c.figure + ")");
    g.validation.push_back(std::move(c));
  }
  return g;
}

}  // namespace

int chain_depth(const GainSet& g, const VehicleGains& v) {
  int depth = 0;
  for (const VehicleGains* at = &v; at && at->formation && depth <= static_cast<int>(g.vehicles.size()); ++depth)
    at = at->formation->reference == kLeaderReference ? nullptr : g.vehicle(at->formation->reference);
  return depth;
}

const VehicleGains* GainSet::vehicle(std::string_view id) const {
  for (const auto& v : vehicles)
    if (v.id == id) return &v;
  return nullptr;
}

namespace {

std::string hex(const std::array<std::uint8_t, 32>& d) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string h;
  for (std::uint8_t b : d) h += kHex[b >> 4], h += kHex[b & 15];
  return h;
}

// Both digests at once: their inputs share the prefix {"content":<content>,
// so it is hashed once and the hash state copied. Member values are written
// one by one rather than copied into new objects (for a 10 MB set the copy
// would cost as much as the hash).
std::optional<std::pair<std::string, std::string>> digests(const Value& document) {
  const Value* content = document.find("content");
  const Value* created = document.find("created_utc");
  const Value* schema = document.find("schema");
  if (!content || !created || !schema) return std::nullopt;
  std::string text = "{\"content\":";
  json::write_canonical(*content, text);
  text += ',';
  Sha256 common;
  common.update(text);
  Sha256 of_document = common;
  std::string tail = "\"schema\":" + json::canonical(*schema) + "}";
  common.update(tail);
  of_document.update("\"created_utc\":" + json::canonical(*created) + "," + tail);
  return std::pair{hex(common.digest()), hex(of_document.digest())};
}

}  // namespace

std::optional<std::string> gain_set_digest(const Value& document) {
  const auto d = digests(document);
  return d ? std::optional(d->first) : std::nullopt;
}
std::optional<std::string> gain_set_document_digest(const Value& document) {
  const auto d = digests(document);
  return d ? std::optional(d->second) : std::nullopt;
}

GainSetLoad parse_gain_set(std::string_view bytes, const std::string& source) {
  GainSetLoad r;
  try {
    json::ParseResult parsed = json::parse(bytes);
    if (!parsed.value) throw Refusal("not valid JSON (truncated or corrupted?): " + parsed.error);
    const Value& doc = *parsed.value;
    const At root;
    only_keys(doc, root, schema::kDocument, schema::kDocumentOptional);
    const std::string schema = string(member(doc, root, "schema"), root / "schema");
    const int version = schema == kGainSetSchema ? 4 : schema == kGainSetSchemaV3 ? 3 : schema == kGainSetSchemaV2 ? 2 : schema == kGainSetSchemaV1 ? 1 : 0;
    if (version == 0)
      (root / "schema").fail("unsupported schema \"" + schema + "\" (this loader reads " + kGainSetSchema + ", " + kGainSetSchemaV3 + ", " +
                             kGainSetSchemaV2 + " and " + kGainSetSchemaV1 + ")");
    const Value& d = member(doc, root, "digest");
    only_keys(d, root / "digest", schema::kDigest);
    if (string(member(d, root / "digest", "algorithm"), root / "digest" / "algorithm") != "sha256")
      (root / "digest" / "algorithm").fail("expected \"sha256\"");
    const std::string stated = string(member(d, root / "digest", "value"), root / "digest" / "value");
    const Value& content = member(doc, root, "content");
    string(member(doc, root, "created_utc"), root / "created_utc");
    const auto [actual, actual_doc] = *digests(doc);
    if (stated != actual) (root / "digest" / "value").fail("digest mismatch: the file states " + stated + ", its content hashes to " + actual);
    const std::string stated_doc = string(member(d, root / "digest", "document"), root / "digest" / "document");
    if (stated_doc != actual_doc)
      (root / "digest" / "document").fail("digest mismatch: the file states " + stated_doc + ", the document hashes to " + actual_doc);
    GainSet g = read_content(content, root / "content", version);
    g.schema = schema;
    g.digest = actual;
    g.document_digest = actual_doc;
    if (const Value* sg = doc.find("signature")) {
      const At as = root / "signature";
      only_keys(*sg, as, schema::kSignature);
      if (string(member(*sg, as, "algorithm"), as / "algorithm") != "ed25519") (as / "algorithm").fail("expected \"ed25519\"");
      g.signature_public_key = string(member(*sg, as, "public_key"), as / "public_key");
      g.signature = string(member(*sg, as, "value"), as / "value");
      if (g.signature_public_key.size() != 64 || g.signature.size() != 128) as.fail("expected a 64-hex-digit public key and a 128-hex-digit value");
    }
    g.created_utc = string(member(doc, root, "created_utc"), root / "created_utc");
    r.value = std::move(g);
  } catch (const Refusal& e) {
    r.error = source + ": " + e.what();
  } catch (const std::exception& e) {  // e.g. bad_alloc on absurd sizes: still a refusal, never a crash
    r.error = source + ": " + e.what();
  }
  return r;
}

GainSetLoad load_gain_set(const std::string& path) {
  const auto bytes = read_file(path);
  if (!bytes) return {std::nullopt, common::cannot_read(path)};
  return parse_gain_set(*bytes, path);
}

}  // namespace hfc::flight
