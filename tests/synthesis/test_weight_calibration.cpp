// Weight calibration recovers weights that reproduce a published gain set.
#include <gtest/gtest.h>

#include "helion_fixture.hpp"
#include "synthesis/weight_calibration.hpp"

namespace hfc {
namespace {

CalibrationProblem subsystem1_problem() {
  CalibrationProblem cp;
  cp.start = testing::helion_problem("subsystem_1");
  cp.F_reference = testing::published("subsystem_1", "F");
  cp.gamma_star_reference = testing::published_scalar("subsystem_1", "gamma_star");
  using M = CalibrationParameter::Matrix;
  cp.free = {{M::C, 2, 0}, {M::C, 3, 1}, {M::C, 4, 2}, {M::D, 0, 0}, {M::D, 1, 1}};
  return cp;
}

TEST(WeightCalibration, RecoversSubsystem1FromAPerturbedStart) {
  CalibrationProblem cp = subsystem1_problem();
  // Start 30-50 % away from the shipped weights.
  cp.start.C(2, 0) *= 1.3;
  cp.start.C(3, 1) *= 0.7;
  cp.start.C(4, 2) *= 1.5;
  cp.start.D(0, 0) *= 0.6;
  cp.start.D(1, 1) *= 1.4;
  const CalibrationResult r = calibrate_weights(cp);
  EXPECT_TRUE(r.reproduces_printed_digits()) << "worst " << r.worst_error_in_resolution_units << " units\n" << r.F;
  EXPECT_NEAR(r.gamma_star, 1.4516, 0.5e-4);
  // The weights are determined up to the rounding of the published numbers.
  const HinfProblem shipped = testing::helion_problem("subsystem_1");
  EXPECT_NEAR(r.calibrated.C(2, 0) / shipped.C(2, 0), 1.0, 0.05);
  EXPECT_NEAR(r.calibrated.D(0, 0) / shipped.D(0, 0), 1.0, 0.05);
}

TEST(WeightCalibration, RejectsAnEmptyParameterSet) {
  CalibrationProblem cp = subsystem1_problem();
  cp.free.clear();
  EXPECT_THROW(calibrate_weights(cp), DesignError);
}

}  // namespace
}  // namespace hfc
