#include "flight/sil_hardware.hpp"

#include <sstream>
#include <stdexcept>

namespace hfc::flight {

namespace {

const ScenarioVehicle& flown_vehicle(const Scenario& s, int index) {
  if (index < 0 || static_cast<std::size_t>(index) >= s.vehicles.size())
    throw std::invalid_argument(s.file + ": no vehicle " + std::to_string(index) + " in the scenario");
  const ScenarioVehicle& v = s.vehicles[static_cast<std::size_t>(index)];
  if (v.virtual_fixed) throw std::invalid_argument(s.file + ": vehicle \"" + v.id + "\" is virtual: it has no hardware");
  return v;
}

}  // namespace

SilHardware::SilHardware(const Scenario& s, int index, const SilModel& model) : gps_(s) {
  flown_vehicle(s, index);
  try {
    plant_ = make_sil_plant(s.plant, model, s.rigid_body ? &*s.rigid_body : nullptr, vehicle_sil_options(s, index));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(s.model_file + ": " + e.what());
  }
  for (const SilModel::Subsystem& sub : model.subsystems)
    shape_.states += static_cast<int>(sub.A.rows()), shape_.inputs += static_cast<int>(sub.B.cols());
  estimate_ = plant_->measurement();
}

void SilHardware::sample(double t) noexcept {
  const Eigen::Vector3d& common = gps_.step();
  plant_->advance_to(t);
  estimate_ = plant_->measurement();
  estimate_.position += common;
}

std::string SilHardware::summary_members() const {
  std::ostringstream o;
  o << "\"plant\": \"" << to_string(plant_->kind()) << "\", \"max_tilt_rad\": " << plant_->excursions().max_tilt_rad
    << ", \"max_linearisation_error\": " << plant_->excursions().max_linearisation_error;
  return o.str();
}

std::unique_ptr<VehicleHardware> make_sil_hardware(const Scenario& s, int index) {
  const SilModelLoad model = load_sil_model(s.model_file);
  if (!model) throw std::invalid_argument(model.error);
  return std::make_unique<SilHardware>(s, index, *model);
}

}  // namespace hfc::flight
