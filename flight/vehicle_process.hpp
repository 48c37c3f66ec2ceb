#pragma once
// The onboard executive as separate processes, one per vehicle plus a ground
// station, talking UDP on 127.0.0.1 (as on the testbed, one process per
// vehicle): a fixed-rate loop paced by absolute deadlines (clock_nanosleep),
// each tick measured and overruns counted. The vehicle process flies whatever
// VehicleHardware it is given (vehicle_hardware.hpp): its SIL helicopter
// (hfc-fly vehicle), or a real vehicle's sensor and servo board; the links
// carry the leader's state and the ground station's StartMission / Fault /
// heartbeat, and telemetry back.
//
// Ports: the ground station listens on port_base, vehicle i of the scenario on
// port_base + 1 + i. Links are authenticated (link_auth.hpp): the ground
// station signs as sender 0, vehicle i as i + 1, with the keys of keys_file. Every process derives the same simulated time from a
// common start instant (CLOCK_REALTIME) and the time scale (10 = ten times
// faster than real time).
#include <cstdint>
#include <string>

#include "flight/gain_set.hpp"
#include "flight/link_auth.hpp"
#include "flight/realtime_setup.hpp"
#include "flight/sil_scenario.hpp"
#include "flight/vehicle_hardware.hpp"

namespace hfc::flight {

struct ProcessOptions {
  std::string vehicle_id;      ///< empty for the ground station
  int port_base = 47000;
  double time_scale = 1;
  std::int64_t start_at_ns = 0;  ///< CLOCK_REALTIME; 0 = now
  std::string out_dir = ".";
  double heartbeat_period_s = 0.2;  ///< ground station
  RealtimeOptions realtime;         ///< vehicle: applied after loading, before the first tick
  std::string keys_file;            ///< the link keys (hfc.link_keys/1, mode 0600); required
  LinkPolicy link_policy;           ///< what the link accepts (link_auth.hpp)
};

/// Flies vehicle o.vehicle_id of the scenario on `hw`; writes out_dir/<id>.log
/// and out_dir/<id>.summary.json. Returns 0, or 1 with `error` set; refuses
/// before the first tick (nothing written) a gain set bound to another model,
/// hardware whose shape differs from the gain set's model, a required
/// real-time set-up that fails. The hardware's truth, where it has one, fills
/// the log's true_* columns (NaN otherwise).
int run_vehicle_process(const Scenario& s, const GainSet& g, VehicleHardware& hw, const ProcessOptions& o, std::string& error);

/// Sends StartMission to every vehicle at its start_mission_s, the scenario's
/// Fault events, and heartbeats; logs the telemetry it receives to
/// out_dir/ground.csv (time, sender, mode, phase, fault, position).
int run_ground_station(const Scenario& s, const ProcessOptions& o, std::string& error);

}  // namespace hfc::flight
