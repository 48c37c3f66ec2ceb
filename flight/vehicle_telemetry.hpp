#pragma once
// The telemetry record a vehicle writes every tick (in-process scenarios and
// vehicle processes alike): field names and units (telemetry_fields) and one
// row from the tick's input and output. Enumerations are logged as their
// numeric value; telemetry_codes names them, and telemetry_legend_json is the
// sidecar that `hfc-fly csv` writes beside a CSV for other tools.
#include <span>
#include <string>
#include <vector>

#include "flight/telemetry_log.hpp"
#include "flight/vehicle_stack.hpp"

namespace hfc::flight {

/// The columns for vehicle `v`: its states as est_<name> and its inputs as
/// <name>, in the gain set's order and units (the HeLion's: est_V_zb ...
/// est_b_s, delta_col ... delta_pitch), between the fixed columns.
std::vector<TelemetryField> telemetry_fields(const VehicleGains& v);
/// Every column but the states and inputs (tested against telemetry_fields).
inline constexpr std::size_t kTelemetryFixedColumns = 38;
/// `truth`: the SIL's true state (NaN where there is none: a real vehicle);
/// `true_distance`: to the desired position, -1 outside formation.
/// `m`: the vehicle's signal map (its stack's signals()): exactly m.states
/// state and m.inputs input columns are written whatever the estimate's size
/// (NaN where it has fewer). Real-time: writes into `row`, which must hold
/// telemetry_fields(v).size() values (a shorter row is left untouched),
/// allocates nothing.
void telemetry_row(const TickInput& in, const TickOutput& o, const StateEstimate& truth, double true_distance,
                   const Eigen::Vector3d& leader_position, const SignalMap& m, std::span<double> row) noexcept;

/// The names of an enumerated column's codes, code i at index i: "phase",
/// "coordination_mode", "regulation_mode", "fault", "link"; empty for any
/// other column (every enumerator of the flight's types, tested).
std::vector<std::string> telemetry_codes(const std::string& column);

/// The legend of a CSV made from logs with these fields (schema
/// hfc.telemetry_csv/1, docs/flight.md "Files"): per column its name, unit and
/// label; the codes of enumerated columns; for ref_0..ref_3 (whose unit is the
/// regulation mode's) the unit under each regulation_mode code. `vehicles`
/// non-empty: the CSV's first column is `vehicle`, the index into that list.
std::string telemetry_legend_json(const std::vector<TelemetryField>& fields, const std::vector<std::string>& vehicles);

/// The log with each reference column ref_i (whose unit follows the row's
/// regulation_mode) split in two of one unit each: ref_i_velocity (velocity
/// control: m/s, the last rad/s) and ref_i_position (position control: m, the
/// last rad), the row's value in the one its mode names and NaN in the other
/// (both NaN at start). For CSV files other tools read: no column of mixed
/// units. A log without regulation_mode or ref columns comes back unchanged.
TelemetryRead split_reference_columns(const TelemetryRead& log);

}  // namespace hfc::flight
