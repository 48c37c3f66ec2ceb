#include "flight/regulation_layer.hpp"

#include <stdexcept>
#include <string>
#include <utility>

namespace hfc::flight {

namespace {

void check_size(const Eigen::MatrixXd& m, Eigen::Index rows, Eigen::Index cols, const VehicleGains& g, std::size_t k, const char* field) {
  if (m.rows() != rows || m.cols() != cols)
    throw std::invalid_argument("regulation layer of vehicle " + g.id + ": /subsystems/" + std::to_string(k) + "/" + field + " is " +
                                std::to_string(m.rows()) + "x" + std::to_string(m.cols()) + ", its signals make it " +
                                std::to_string(rows) + "x" + std::to_string(cols));
}

// The demand's slot (0..3) of an output role.
int demand_slot(int role) {
  switch (static_cast<Role>(role)) {
    case Role::u: return 0;
    case Role::v: return 1;
    case Role::w: return 2;
    default: return 3;  // r: the map admits no other output role
  }
}

// u = W [x; d] for a column-major inputs x (states + 4) block W, its shape a
// compile-time constant: Eigen unrolls it and vectorises across the servos.
template <int I, int S>
void fixed_kernel(const double* w, const double* x, const double* d, double* u, int, int) noexcept {
  Eigen::Map<const Eigen::Matrix<double, I, S + 4>> W(w);
  Eigen::Map<Eigen::Matrix<double, I, 1>> out(u);
  out.noalias() = W.template leftCols<S>() * Eigen::Map<const Eigen::Matrix<double, S, 1>>(x);
  out.noalias() += W.template rightCols<4>() * Eigen::Map<const Eigen::Vector4d>(d);
}

// Any other shape (within the map's capacity): the same product, runtime sizes.
void runtime_kernel(const double* w, const double* x, const double* d, double* u, int inputs, int states) noexcept {
  for (int i = 0; i < inputs; ++i) u[i] = 0;
  for (int j = 0; j < states + 4; ++j) {
    const double z = j < states ? x[j] : d[j - states];
    const double* col = w + j * inputs;
    for (int i = 0; i < inputs; ++i) u[i] += col[i] * z;
  }
}

using RegulationLayerKernel = detail::RegulationKernel;
constexpr int kFixedInputs = 4, kFixedStates = 12;

template <int I, int... S>
constexpr std::array<RegulationLayerKernel, sizeof...(S)> kernel_row(std::integer_sequence<int, S...>) {
  return {&fixed_kernel<I, S + 1>...};
}

// kernel_table()[i - 1][s - 1]: the kernel for i inputs and s states.
const std::array<std::array<RegulationLayerKernel, kFixedStates>, kFixedInputs>& kernel_table() {
  static constexpr std::array<std::array<RegulationLayerKernel, kFixedStates>, kFixedInputs> table = {
      kernel_row<1>(std::make_integer_sequence<int, kFixedStates>{}), kernel_row<2>(std::make_integer_sequence<int, kFixedStates>{}),
      kernel_row<3>(std::make_integer_sequence<int, kFixedStates>{}), kernel_row<4>(std::make_integer_sequence<int, kFixedStates>{})};
  return table;
}

RegulationLayerKernel select_kernel(int inputs, int states) {
  if (inputs >= 1 && inputs <= kFixedInputs && states >= 1 && states <= kFixedStates)
    return kernel_table()[static_cast<std::size_t>(inputs - 1)][static_cast<std::size_t>(states - 1)];
  return &runtime_kernel;
}

}  // namespace

// Eigen's size assertions vanish in Release: every gain is checked against
// its subsystem's signals before it is copied into the fused arrays.
RegulationLayer::RegulationLayer(const VehicleGains& g) : map_(signal_map(g)), limit_(g.servo_limit_rad) {
  for (int k = 0; k < map_.subsystems; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    const SubsystemGains& s = g.subsystems[ks];
    const SignalMap::Subsystem& d = map_.subsystem[ks];
    check_size(s.F, d.inputs, d.states, g, ks, "F");
    check_size(s.G, d.inputs, d.outputs, g, ks, "G");
    check_size(s.K_p, d.outputs, 1, g, ks, "K_p");
    Block& block = blocks_[ks];
    block = {select_kernel(d.inputs, d.states), d.state_offset, d.states, d.input_offset, d.inputs,
             k == 0 ? 0 : blocks_[ks - 1].w_offset + blocks_[ks - 1].inputs * (blocks_[ks - 1].states + 4)};
    double* w = w_.data() + block.w_offset;  // column-major: W(i, j) at w[j * inputs + i]
    for (int i = 0; i < d.inputs; ++i) {
      for (int j = 0; j < d.states; ++j) w[j * d.inputs + i] = s.F(i, j);
      for (int l = 0; l < d.outputs; ++l)
        w[(d.states + demand_slot(d.output_role[static_cast<std::size_t>(l)])) * d.inputs + i] += s.G(i, l);
    }
    for (int l = 0; l < d.outputs; ++l) k_p_[static_cast<std::size_t>(d.output_role[static_cast<std::size_t>(l)])] = s.K_p(l);
  }
}

void RegulationLayer::step(const StateEstimate& x, const RegulationCommand& c, ServoCommand& s) noexcept {
  mode_ = c.mode;
  s.saturated = false;
  // Within the fixed capacity: no allocation. Trim at Start (initialisation)
  // and for an estimate of another size (the monitor raises SensorLayout),
  // which cannot be read: servos at trim rather than a read past its end.
  if (c.mode == RegulationMode::Start || x.x.size() != map_.states) {
    s.u.setZero(map_.inputs);
    return;
  }
  s.u.resize(map_.inputs);
  Eigen::Vector4d v;  // ground-frame velocity and yaw-rate demand
  if (c.mode == RegulationMode::VelocityControl) {
    v = c.reference;
    if (c.hold_axes) {  // pc's position loop on the held axes, around the integrated command
      static constexpr Role kAxisRole[3] = {Role::u, Role::v, Role::w};
      for (int a = 0; a < 3; ++a)
        if (c.hold_axes & (1u << a)) v(a) += k_p_[static_cast<std::size_t>(kAxisRole[a])] * (c.hold_reference(a) - x.position(a));
    }
  } else {
    const Eigen::Vector3d e = c.reference.head<3>() - x.position;
    auto k = [&](Role r) { return k_p_[static_cast<std::size_t>(r)]; };
    v << k(Role::u) * e(0), k(Role::v) * e(1), k(Role::w) * e(2), k(Role::r) * wrap_angle(c.reference(3) - x.psi);
  }
  // Omega(Theta): the horizontal demand into the body frame, R(psi) of eq. (2.9).
  const double cp = std::cos(x.psi), sp = std::sin(x.psi);
  const double demand[4] = {cp * v(0) + sp * v(1), -sp * v(0) + cp * v(1), v(2), v(3)};
  for (int k = 0; k < map_.subsystems; ++k) {
    const Block& b = blocks_[static_cast<std::size_t>(k)];
    b.kernel(w_.data() + b.w_offset, x.x.data() + b.state_offset, demand, s.u.data() + b.input_offset, b.inputs, b.states);
  }
  for (int i = 0; i < map_.inputs; ++i) {
    double* u = &s.u(i);
    if (*u > limit_) *u = limit_, s.saturated = true;
    else if (*u < -limit_) *u = -limit_, s.saturated = true;
    else if (!(*u == *u)) *u = 0, s.saturated = true;  // NaN passes both comparisons: trim, never a NaN to a servo
  }
}

}  // namespace hfc::flight
