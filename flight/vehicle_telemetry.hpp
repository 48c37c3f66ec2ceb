#pragma once
// The telemetry record a vehicle writes every tick (in-process scenarios and
// vehicle processes alike): field names and units (telemetry_fields) and one
// row from the tick's input and output. Enumerations are logged as their
// numeric value (docs/flight.md lists them).
#include <span>
#include <vector>

#include "flight/telemetry_log.hpp"
#include "flight/vehicle_stack.hpp"

namespace hfc::flight {

std::vector<TelemetryField> telemetry_fields();
/// `truth`: the SIL's true state (the estimate where there is none);
/// `true_distance`: to the desired position, -1 outside formation.
/// Real-time: writes into `row` (telemetry_fields().size() values), allocates nothing.
void telemetry_row(const TickInput& in, const TickOutput& o, const StateEstimate& truth, double true_distance,
                   const Eigen::Vector3d& leader_position, std::span<double> row) noexcept;

}  // namespace hfc::flight
