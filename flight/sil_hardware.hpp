#pragma once
// The SIL helicopter as vehicle hardware (vehicle_hardware.hpp): one vehicle of
// a scenario on the scenario's plant (sil_plant.hpp), its INS/GPS sample with
// the GPS error common to the scenario's receivers added. Both executives fly
// it: the in-process one (run_scenario, one per vehicle) and the vehicle
// process (hfc-fly vehicle). Each instance draws the common error from the
// scenario's seed, so every vehicle sees the same common error at a tick.
#include <memory>
#include <string>

#include "flight/sil_plant.hpp"
#include "flight/sil_scenario.hpp"
#include "flight/vehicle_hardware.hpp"

namespace hfc::flight {

class SilHardware final : public VehicleHardware {
 public:
  /// Vehicle `index` of `s` (not a virtual one) on the scenario's plant built
  /// from `model` (the scenario's model file, loaded). Throws
  /// std::invalid_argument naming the model file and what the plant cannot use,
  /// or the index.
  SilHardware(const Scenario& s, int index, const SilModel& model);

  const char* name() const noexcept override { return "sil"; }
  HardwareShape shape() const noexcept override { return shape_; }
  /// Integrates the plant to t and takes its latest delivered sample plus the common GPS error.
  void sample(double t) noexcept override;
  const StateEstimate& estimate() const noexcept override { return estimate_; }
  void command(const ServoCommand& u) noexcept override { plant_->command(u); }
  const StateEstimate* truth() const noexcept override { return &plant_->truth(); }
  /// "plant" (linear or nonlinear), "max_tilt_rad", "max_linearisation_error".
  std::string summary_members() const override;

  const SilPlant& plant() const noexcept { return *plant_; }

 private:
  std::unique_ptr<SilPlant> plant_;
  CommonGpsError gps_;
  HardwareShape shape_;
  StateEstimate estimate_;
};

/// The SIL hardware of vehicle `index`, its model loaded from the scenario's
/// model file (a HardwareFactory: fly_command.hpp). Throws std::invalid_argument naming the file.
std::unique_ptr<VehicleHardware> make_sil_hardware(const Scenario& s, int index);

}  // namespace hfc::flight
