#pragma once
// The gain-set file's schema (hfc.gain_set/4, docs/gain-set.md), defined once:
// the loader (gain_set.cpp) refuses any key outside these lists and reads the
// flat quantities through these tables; the writer (design/gain_set_export.cpp)
// writes the flat quantities through the same tables, and a test walks an
// exported document and requires every object to carry exactly its list.
// Changing the schema means changing this file (and bumping kGainSetSchema).
#include <array>

#include "flight/gain_set.hpp"

namespace hfc::flight::schema {

using Keys = const char* const;

// Objects, their keys in the order the writer emits them.
inline constexpr std::array<Keys, 4> kDocument = {"schema", "created_utc", "content", "digest"};
inline constexpr std::array<Keys, 3> kDigest = {"algorithm", "value", "document"};
/// Optional document members: "signature" (a signed set, gain_set_signature.hpp).
inline constexpr std::array<Keys, 1> kDocumentOptional = {"signature"};
inline constexpr std::array<Keys, 3> kSignature = {"algorithm", "public_key", "value"};
inline constexpr std::array<Keys, 3> kContent = {"provenance", "vehicles", "validation"};
/// "formation": followers only. Schema /1 had no "airframe" (kVehicleV1).
inline constexpr std::array<Keys, 8> kVehicle = {"id", "role", "airframe", "servo_limit", "flight_envelope", "coordination", "subsystems", "formation"};
inline constexpr std::array<Keys, 7> kVehicleV1 = {"id", "role", "servo_limit", "flight_envelope", "coordination", "subsystems", "formation"};
inline constexpr std::array<Keys, 2> kAirframe = {"name", "model_digest"};
inline constexpr std::array<Keys, 14> kSubsystem = {"key", "states", "inputs", "outputs", "A", "B", "C", "F", "G", "K_p", "k_p_nominal", "gamma", "gamma_star", "kp_override"};
/// "role": where the stack needs one. Schema /1 had no roles (kSignalV1).
inline constexpr std::array<Keys, 3> kSignal = {"name", "unit", "role"};
inline constexpr std::array<Keys, 2> kSignalV1 = {"name", "unit"};
inline constexpr std::array<Keys, 10> kFormation = {"partition", "velocity_bound", "tau_d", "detection_band", "smoothing_time", "desired_offset", "reference", "labels", "vertex_table", "supervisor"};
/// Schema /3 had no "reference" (every follower referenced to the leader).
inline constexpr std::array<Keys, 9> kFormationV3 = {"partition", "velocity_bound", "tau_d", "detection_band", "smoothing_time", "desired_offset", "labels", "vertex_table", "supervisor"};
/// Schemas /1 and /2 had no "detection_band".
inline constexpr std::array<Keys, 8> kFormationV2 = {"partition", "velocity_bound", "tau_d", "smoothing_time", "desired_offset", "labels", "vertex_table", "supervisor"};
/// "n_phi": spherical partitions only.
inline constexpr std::array<Keys, 6> kPartition = {"kind", "R_m", "n_r", "n_theta", "n_phi", "count_convention"};
inline constexpr std::array<Keys, 2> kVelocityBound = {"kind", "v_max"};
inline constexpr std::array<Keys, 5> kVertexTable = {"cells", "vertices", "entry_of", "values", "margin"};
inline constexpr std::array<Keys, 4> kPackedArray = {"unit", "encoding", "shape", "data"};
inline constexpr std::array<Keys, 9> kSupervisor = {"states", "marked", "region", "events", "offset", "edge_event", "edge_next", "command", "initial_by_cell"};
inline constexpr std::array<Keys, 3> kCommandEvent = {"name", "kind", "label"};
inline constexpr std::array<Keys, 2> kAlarmEvent = {"name", "kind"};
inline constexpr std::array<Keys, 4> kDetectionEvent = {"name", "kind", "from", "to"};
inline constexpr std::array<Keys, 3> kValidationItem = {"check", "figure", "passed"};
/// Every number with a unit: {"value": ..., "unit": ...}.
inline constexpr std::array<Keys, 2> kQuantity = {"value", "unit"};

/// One scalar {"value", "unit"} member of a flat object: its key, the unit it
/// is defined in (the loader refuses any other), the field it fills, and
/// whether it must be positive.
template <class T>
struct Quantity {
  const char* key;
  const char* unit;
  double T::*field;
  bool positive;
};

/// "flight_envelope": Inv_R of Section 3.2.3.
inline constexpr std::array<Quantity<FlightEnvelope>, 4> kFlightEnvelope = {{
    {"altitude_min", "m", &FlightEnvelope::altitude_min_m, false},
    {"velocity_max", "m/s", &FlightEnvelope::velocity_max_m_s, true},
    {"yaw_rate_max", "rad/s", &FlightEnvelope::yaw_rate_max_rad_s, true},
    {"angle_max", "rad", &FlightEnvelope::angle_max_rad, true},
}};

/// "coordination": H_P1's reference parameters (Section 3.3), with one vector
/// member beside them (kVelocityCommand, m/s, 3 entries).
inline constexpr std::array<Quantity<CoordinationParameters>, 8> kCoordination = {{
    {"ascend_rate", "m/s", &CoordinationParameters::ascend_rate_m_s, true},
    {"descend_rate", "m/s", &CoordinationParameters::descend_rate_m_s, true},
    {"zigzag_speed", "m/s", &CoordinationParameters::zigzag_speed_m_s, true},
    {"zigzag_leg", "m", &CoordinationParameters::zigzag_leg_m, true},
    {"zigzag_width", "m", &CoordinationParameters::zigzag_width_m, true},
    {"circle_radius", "m", &CoordinationParameters::circle_radius_m, true},
    {"circle_speed", "m/s", &CoordinationParameters::circle_speed_m_s, true},
    {"position_capture", "m", &CoordinationParameters::position_capture_m, true},
}};
inline constexpr const char* kVelocityCommand = "velocity_command";
inline constexpr const char* kVelocityCommandUnit = "m/s";
/// Optional coordination members (schema /3; both or neither, written only
/// when on, so a set without position hold keeps its document and digest):
/// CoordinationParameters::hold_band_m and hold_axes, the latter as a string
/// of the held axes in order ("z", "xy", "xyz").
inline constexpr Quantity<CoordinationParameters> kHoldBand = {"hold_band", "m", &CoordinationParameters::hold_band_m, true};
inline constexpr const char* kHoldAxes = "hold_axes";
/// Optional beside them (schema /3, written only when set):
/// CoordinationParameters::emergency_hold_band_m.
inline constexpr Quantity<CoordinationParameters> kEmergencyHoldBand = {"emergency_hold_band", "m", &CoordinationParameters::emergency_hold_band_m, true};
/// Optional (schema /3, written only with "h" in hold_axes, which needs it):
/// CoordinationParameters::hold_heading_band_rad.
inline constexpr Quantity<CoordinationParameters> kHoldHeadingBand = {"hold_heading_band", "rad", &CoordinationParameters::hold_heading_band_rad, true};

/// The keys of a flat quantity table.
template <class T, std::size_t N>
constexpr std::array<const char*, N> keys_of(const std::array<Quantity<T>, N>& table) {
  std::array<const char*, N> k{};
  for (std::size_t i = 0; i < N; ++i) k[i] = table[i].key;
  return k;
}

}  // namespace hfc::flight::schema
