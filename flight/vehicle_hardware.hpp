#pragma once
// The hardware boundary of the onboard executive (flight/README.md "Flying
// your airframe"): everything the vehicle process needs from the vehicle is
// its sensors and its servos. The SIL helicopter (sil_hardware.hpp) is one
// implementation; a real INS/GPS and servo board is another, written by the
// team that flies it. run_vehicle_process (vehicle_process.hpp) calls, once
// per control tick and in this order: sample(t), estimate(), command(u).
//
// Contract for an implementation:
//  - sample(t) returns within a small, bounded time (no blocking read: take
//    the newest sample the driver has, stamped with when it was measured);
//  - estimate() is in the airframe model's coordinates and units (the states
//    in the order and units of the model file's subsystems, position north-
//    east-up in m, heading psi in rad), the same the gain set was designed on;
//  - command(u) takes all subsystems' inputs concatenated in the model's
//    order, in rad, already clipped to the servo limit by the stack; a NaN
//    channel means "hold trim";
//  - sample, estimate and command neither allocate nor throw (they run inside
//    the tick, which is real-time code).
#include <string>

#include "flight/vehicle_types.hpp"

namespace hfc::flight {

/// What the hardware delivers and takes, declared before the first tick and
/// compared with the gain set's model (a mismatch refuses to fly).
struct HardwareShape {
  int states = 0;  ///< size of StateEstimate::x
  int inputs = 0;  ///< size of ServoCommand::u it drives
};

class VehicleHardware {
 public:
  virtual ~VehicleHardware() = default;

  /// A short name for the process summary ("sil", "ins-board", ...).
  virtual const char* name() const noexcept = 0;
  virtual HardwareShape shape() const noexcept = 0;
  /// Takes the sensors' newest sample for control time t (s since the start).
  virtual void sample(double t) noexcept = 0;
  /// The sample taken by the last sample(t).
  virtual const StateEstimate& estimate() const noexcept = 0;
  /// Drives the servos with u until the next command.
  virtual void command(const ServoCommand& u) noexcept = 0;
  /// The true state where one is known (simulation), for judging a run;
  /// nullptr on a real vehicle (the log's true_* columns are then NaN).
  virtual const StateEstimate* truth() const noexcept { return nullptr; }
  /// Extra members for ID.summary.json, as `"key": value` pairs joined by
  /// ", " (no braces), or empty. Called once after the flight (may allocate).
  virtual std::string summary_members() const { return {}; }

 protected:
  VehicleHardware() = default;
  VehicleHardware(const VehicleHardware&) = delete;
  VehicleHardware& operator=(const VehicleHardware&) = delete;
};

}  // namespace hfc::flight
