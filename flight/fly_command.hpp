#pragma once
// The hfc-fly command line as a library, so that a team's onboard program is
// its own VehicleHardware and a main of one line (flight/README.md "Flying
// your airframe"):
//
//   int main(int argc, char** argv) {
//     return hfc::flight::fly_main(argc, argv, [](const hfc::flight::Scenario& s, int vehicle) {
//       return std::make_unique<MyBoard>(s, vehicle);   // opens the INS and servo drivers
//     });
//   }
//
// Every subcommand is hfc-fly's (run, csv, keys, vehicle, ground; usage in
// fly_command.cpp); `vehicle` flies the factory's hardware, with the same gain
// set trust, binding, shape check, real-time set-up, links and log.
#include <functional>
#include <memory>

#include "flight/sil_scenario.hpp"
#include "flight/vehicle_hardware.hpp"

namespace hfc::flight {

/// The hardware of vehicle `index` of the scenario (never a virtual one);
/// throws std::invalid_argument with the reason where it cannot be opened.
using HardwareFactory = std::function<std::unique_ptr<VehicleHardware>(const Scenario& s, int index)>;

/// hfc-fly's main: exit status 0 success, 1 bad input (named), 2 usage, 3 internal error.
int fly_main(int argc, char** argv, const HardwareFactory& make_hardware);

}  // namespace hfc::flight
