// What a team writes to fly hfc on its airframe (flight/README.md "Flying your
// airframe"): one VehicleHardware and a main of one line. This one is a bench
// stand-in, built and flown by the tests so that the recipe stays true: the
// "INS" and the "servo board" are the SIL helicopter seen only through its
// sensors and servos (no truth), as a real driver would be. A real board
// replaces the three marked calls with its drivers' non-blocking read and write.
#include <memory>

#include "flight/fly_command.hpp"
#include "flight/sil_hardware.hpp"

namespace {

class BenchBoard final : public hfc::flight::VehicleHardware {
 public:
  BenchBoard(const hfc::flight::Scenario& s, int vehicle) : airframe_(hfc::flight::make_sil_hardware(s, vehicle)) {}

  const char* name() const noexcept override { return "bench-board"; }
  // Declared from the drivers' configuration: the model's states it estimates and the servos it drives.
  hfc::flight::HardwareShape shape() const noexcept override { return airframe_->shape(); }
  // Real board: the INS driver's newest filtered sample, time-stamped, in the model's states and units.
  void sample(double t) noexcept override { airframe_->sample(t); }
  const hfc::flight::StateEstimate& estimate() const noexcept override { return airframe_->estimate(); }
  // Real board: the servo board's write (rad to its pulse widths, trim added; NaN holds trim).
  void command(const hfc::flight::ServoCommand& u) noexcept override { airframe_->command(u); }
  // No truth(): a vehicle in the air has none; the log's true_* columns are NaN.

 private:
  std::unique_ptr<hfc::flight::VehicleHardware> airframe_;
};

}  // namespace

int main(int argc, char** argv) {
  return hfc::flight::fly_main(argc, argv, [](const hfc::flight::Scenario& s, int vehicle) { return std::make_unique<BenchBoard>(s, vehicle); });
}
