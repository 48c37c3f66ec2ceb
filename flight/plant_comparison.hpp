#pragma once
// One scenario flown on both SIL plants, side by side: the key figures of
// each vehicle's run on the linear design model and on the nonlinear rigid
// body, their differences, and the clean-flight criteria that fail on one
// plant only (what the linearisation hid). Written by `hfc-fly run --compare`
// (docs/flight.md, "Comparing the plants").
#include <string>

#include "flight/sil_scenario.hpp"

namespace hfc::flight {

/// The criteria a clean flight meets, each failed one by name: "fault",
/// "emergency", "invariant_violation", "saturated_servo", and for followers
/// "never_reached_ring1", "left_ring1_after_reaching".
std::vector<std::string> failed_criteria(const VehicleRunSummary& v);

/// Schema hfc.plant_comparison/1 (docs/flight.md): per vehicle, each figure
/// {name, linear, nonlinear, difference}, and the criteria that fail on each
/// plant and on the nonlinear plant only. Precondition: both runs flew the same
/// scenario (same vehicles in the same order).
std::string plant_comparison_json(const RunSummary& linear, const RunSummary& nonlinear);
/// The same for people: one table per vehicle.
std::string plant_comparison_text(const RunSummary& linear, const RunSummary& nonlinear);

}  // namespace hfc::flight
