#pragma once
// The linear SIL plant: the model the controllers were designed on (for the
// HeLion eq. (2.6) in its subsystems (2.10)-(2.11)), any subsystems the signal
// map can hold, with the heading rotation (2.8)-(2.9) and the position
// kinematics of (2.7) read through the roles u, v, w, r. The servos follow
// their (clipped, Remark 1) command at once.
#include "flight/sil_plant.hpp"

namespace hfc::flight {

class LinearHelicopter final : public SilPlant {
 public:
  LinearHelicopter(const SilModel& m, const SilOptions& o);
  PlantKind kind() const noexcept override { return PlantKind::Linear; }

 private:
  using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxStates + 4, 1>;  // [x (n), position (3), psi]
  void step(double h, const InputVector& u, const Eigen::Vector3d& wind) noexcept override;
  void observe(StateEstimate& truth) const noexcept override;
  Vec derivative(const Vec& z, const InputVector& u, const Eigen::Vector3d& wind) const noexcept;
  Vec z_;
};

}  // namespace hfc::flight
