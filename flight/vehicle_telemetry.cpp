#include "flight/vehicle_telemetry.hpp"

#include <cmath>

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
  put(in.t), put(static_cast<double>(o.phase)), put(o.task), put(static_cast<double>(o.coordination)),
      put(static_cast<double>(o.regulation.mode)), put(static_cast<double>(o.fault));
  for (int i = 0; i < 3; ++i) put(in.estimate.position(i));
  put(in.estimate.psi);
  for (Eigen::Index i = 0; i < m.states; ++i) put(i < in.estimate.x.size() ? in.estimate.x(i) : NAN);
  for (int i = 0; i < 4; ++i) put(o.regulation.reference(i));
  for (Eigen::Index i = 0; i < m.inputs; ++i) put(i < o.servo.u.size() ? o.servo.u(i) : NAN);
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

}  // namespace hfc::flight
