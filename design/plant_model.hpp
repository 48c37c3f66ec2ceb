#pragma once
// The plant as data: the linearised hover model of eq. (2.6)-(2.12), split into
// its two decoupled subsystems, with the servo limit (Remark 1) and the flight
// envelope invariants (Section 3.2.3). File format: docs/model-format.md.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "flight/gain_set.hpp"

namespace hfc {

/// A state, input, disturbance or output: name, unit and the role the onboard
/// stack reads it as (flight/signal_map.hpp; "" if none), as the gain set carries it.
using Signal = flight::NamedUnit;

struct PlantSubsystem {
  std::string key;    ///< "subsystem_1" (heave/yaw) or "subsystem_2" (lateral/longitudinal)
  std::string title;
  std::vector<Signal> states, inputs, disturbances, outputs;
  Eigen::MatrixXd A, B, E, C;  ///< x' = A x + B u + E w, tracked velocities C x
};

using FlightEnvelope = flight::FlightEnvelope;  // Inv_R of Section 3.2.3, as the gain set carries it

struct PlantModel {
  std::string file, name;
  double servo_limit_rad = 0;
  std::vector<PlantSubsystem> subsystems;
  FlightEnvelope envelope;
  const PlantSubsystem& subsystem(const std::string& key) const;  ///< throws DesignError
};

/// Reads and checks a model file (dimensions, finiteness, known fields).
PlantModel load_plant_model(const std::string& file);

}  // namespace hfc
