#include "flight/vehicle_telemetry.hpp"

#include <cmath>
#include <limits>

#include "common/json.hpp"

namespace hfc::flight {

std::vector<TelemetryField> telemetry_fields(const VehicleGains& v) {
  std::vector<TelemetryField> f = {{"t", "s"}, {"phase", "enum"}, {"task", "index"}, {"coordination_mode", "enum"},
                                   {"regulation_mode", "enum"}, {"fault", "enum"}};
  for (const char* n : {"x", "y", "z"}) f.push_back({std::string("est_") + n, "m"});
  f.push_back({"est_psi", "rad"});
  for (const SubsystemGains& s : v.subsystems)
    for (const NamedUnit& x : s.states) f.push_back({"est_" + x.name, x.unit, human_label(x)});
  for (const char* n : {"ref_0", "ref_1", "ref_2", "ref_3"}) f.push_back({n, "m|m/s|rad"});
  for (const SubsystemGains& s : v.subsystems)
    for (const NamedUnit& u : s.inputs) f.push_back({u.name, u.unit, human_label(u)});
  f.push_back({"saturated", "bool"});
  for (const char* n : {"true_x", "true_y", "true_z"}) f.push_back({n, "m"});
  f.push_back({"true_psi", "rad"});
  f.push_back({"formation_active", "bool"});
  for (const char* n : {"cell", "ring", "label", "supervisor_state"}) f.push_back({n, "index"});
  for (const char* n : {"rel_x", "rel_y", "rel_z"}) f.push_back({n, "m"});
  f.push_back({"distance", "m"});
  f.push_back({"true_distance", "m"});
  for (const char* n : {"v_cmd_x", "v_cmd_y", "v_cmd_z"}) f.push_back({n, "m/s"});
  for (const char* n : {"detection", "alarm"}) f.push_back({n, "bool"});
  f.push_back({"link", "enum"});
  for (const char* n : {"leader_x", "leader_y", "leader_z"}) f.push_back({n, "m"});
  return f;
}

void telemetry_row(const TickInput& in, const TickOutput& o, const StateEstimate& tr, double true_distance,
                   const Eigen::Vector3d& leader_position, const SignalMap& m, std::span<double> row) noexcept {
  if (row.size() < kTelemetryFixedColumns + static_cast<std::size_t>(m.states + m.inputs)) return;
  std::size_t q = 0;
  auto put = [&](double x) { row[q++] = x; };
  // The model's states and inputs: one size test per block, not per element (that cost
  // 3 ns of the row's 10, BM_TelemetryRowOnly; std::copy_n over a runtime count was slower
  // still, a call to memmove); NaN where the vector is short.
  auto copy_or_nan = [&](const double* v, Eigen::Index have, int want) {
    if (have >= want) {
      for (int i = 0; i < want; ++i) row[q + static_cast<std::size_t>(i)] = v[i];
    } else {
      for (int i = 0; i < want; ++i) row[q + static_cast<std::size_t>(i)] = i < have ? v[i] : std::numeric_limits<double>::quiet_NaN();
    }
    q += static_cast<std::size_t>(want);
  };
  put(in.t), put(static_cast<double>(o.phase)), put(o.task), put(static_cast<double>(o.coordination)),
      put(static_cast<double>(o.regulation.mode)), put(static_cast<double>(o.fault));
  for (int i = 0; i < 3; ++i) put(in.estimate.position(i));
  put(in.estimate.psi);
  copy_or_nan(in.estimate.x.data(), in.estimate.x.size(), m.states);
  for (int i = 0; i < 4; ++i) put(o.regulation.reference(i));
  copy_or_nan(o.servo.u.data(), o.servo.u.size(), m.inputs);
  put(o.servo.saturated);
  for (int i = 0; i < 3; ++i) put(tr.position(i));
  put(tr.psi);
  const auto& f = o.formation;
  put(o.formation_active), put(f.cell), put(f.ring), put(f.label), put(f.supervisor_state);
  for (int i = 0; i < 3; ++i) put(f.relative(i));
  put(f.distance), put(true_distance);
  for (int i = 0; i < 3; ++i) put(f.velocity(i));
  put(f.detection), put(f.alarm), put(static_cast<double>(f.link));
  for (int i = 0; i < 3; ++i) put(leader_position(i));
}

namespace {

// Every enumerator's name, by code, through `name` (the type's own to_string where it has one).
template <class E, class F>
std::vector<std::string> names(E last, F name) {
  std::vector<std::string> v;
  for (int i = 0; i <= static_cast<int>(last); ++i) v.emplace_back(name(static_cast<E>(i)));
  return v;
}

const char* regulation_mode_name(RegulationMode m) {
  switch (m) {
    case RegulationMode::Start: return "start";
    case RegulationMode::VelocityControl: return "velocity control";
    case RegulationMode::PositionControl: return "position control";
  }
  return "?";
}

const char* link_state_name(LinkState l) {
  switch (l) {
    case LinkState::Fresh: return "fresh";
    case LinkState::Holding: return "holding";
    case LinkState::Lost: return "lost";
    case LinkState::NeverHeard: return "never heard";
  }
  return "?";
}

}  // namespace

std::vector<std::string> telemetry_codes(const std::string& column) {
  if (column == "phase") return names(SupervisionLayer::Phase::Emergency, [](auto p) { return SupervisionLayer::to_string(p); });
  if (column == "coordination_mode") return names(CoordinationMode::FormationVel, [](auto m) { return to_string(m); });
  if (column == "regulation_mode") return names(RegulationMode::PositionControl, regulation_mode_name);
  if (column == "fault") return names(kLastFaultCause, [](auto c) { return to_string(c); });
  if (column == "link") return names(LinkState::NeverHeard, link_state_name);
  return {};
}

namespace {
// ref_i's unit by regulation mode: vc [v_x, v_y, v_z, omega_z], pc [x, y, z, psi] (vehicle_types.hpp).
const char* const kVelocityUnit[4] = {"m/s", "m/s", "m/s", "rad/s"};
const char* const kPositionUnit[4] = {"m", "m", "m", "rad"};

// i for a column "ref_i", i in 0..3; -1 otherwise.
int reference_index(const std::string& name) {
  return name.size() == 5 && name.compare(0, 4, "ref_") == 0 && name[4] >= '0' && name[4] <= '3' ? name[4] - '0' : -1;
}
}  // namespace

TelemetryRead split_reference_columns(const TelemetryRead& log) {
  std::ptrdiff_t mode = -1;
  for (std::size_t i = 0; i < log.fields.size(); ++i)
    if (log.fields[i].name == "regulation_mode") mode = static_cast<std::ptrdiff_t>(i);
  TelemetryRead out = log;
  if (mode < 0) return out;
  out.fields.clear();
  std::vector<int> ref(log.fields.size(), -1);
  for (std::size_t i = 0; i < log.fields.size(); ++i) {
    const TelemetryField& f = log.fields[i];
    ref[i] = reference_index(f.name);
    if (ref[i] < 0) {
      out.fields.push_back(f);
      continue;
    }
    out.fields.push_back({f.name + "_velocity", kVelocityUnit[ref[i]], f.name + " under velocity control"});
    out.fields.push_back({f.name + "_position", kPositionUnit[ref[i]], f.name + " under position control"});
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto velocity = static_cast<double>(RegulationMode::VelocityControl),
             position = static_cast<double>(RegulationMode::PositionControl);
  for (std::size_t k = 0; k < log.samples.size(); ++k) {
    const std::vector<double>& row = log.samples[k];
    std::vector<double>& split = out.samples[k];
    split.clear();
    const double m = static_cast<std::size_t>(mode) < row.size() ? row[static_cast<std::size_t>(mode)] : nan;
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (i >= ref.size() || ref[i] < 0) {
        split.push_back(row[i]);
        continue;
      }
      split.push_back(m == velocity ? row[i] : nan);
      split.push_back(m == position ? row[i] : nan);
    }
  }
  return out;
}

std::string telemetry_legend_json(const std::vector<TelemetryField>& fields, const std::vector<std::string>& vehicles) {
  using common::json::Value;
  auto strings = [](const std::vector<std::string>& v) {
    Value::Array a;
    for (const std::string& x : v) a.emplace_back(x);
    return Value(std::move(a));
  };
  Value::Array columns;
  auto column = [&](const std::string& name, const std::string& unit, const std::string& label) {
    Value::Object c{{"name", Value(name)}, {"unit", Value(unit)}, {"label", Value(label)}};
    if (const auto codes = telemetry_codes(name); !codes.empty()) c.push_back({"codes", strings(codes)});
    if (const int i = reference_index(name); i >= 0) c.push_back({"unit_by_regulation_mode", strings({"", kVelocityUnit[i], kPositionUnit[i]})});
    columns.emplace_back(std::move(c));
  };
  if (!vehicles.empty()) {
    columns.emplace_back(Value::Object{{"name", Value(std::string("vehicle"))}, {"unit", Value(std::string("enum"))},
                                       {"label", Value(std::string("vehicle (the log it came from)"))}, {"codes", strings(vehicles)}});
  }
  for (const TelemetryField& f : fields) column(f.name, f.unit, f.label.empty() ? f.name : f.label);
  return common::json::canonical(Value(Value::Object{{"schema", Value(std::string("hfc.telemetry_csv/1"))}, {"columns", Value(std::move(columns))}})) + "\n";
}

}  // namespace hfc::flight
