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
// Forced inline into the layout kernels (measured: out of line, two calls cost
// 2.4 ns of the HeLion's step); its address is also taken for the block table.
template <int I, int S>
[[gnu::always_inline]] inline void fixed_kernel(const double* w, const double* x, const double* d, double* u, int, int) noexcept {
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

// Clips u to +-limit, a NaN to trim (it passes both comparisons: never a NaN
// to a servo); true if any was changed.
inline bool clip(double& u, double limit) noexcept {
  if (u > limit) return u = limit, true;
  if (u < -limit) return u = -limit, true;
  if (!(u == u)) return u = 0, true;
  return false;
}

// One or two contiguous blocks (I2 = 0: one) and the clip, every size a constant.
template <int I1, int S1, int I2, int S2>
bool layout_kernel(const double* w, const double* x, const double* d, double* u, double limit) noexcept {
  fixed_kernel<I1, S1>(w, x, d, u, I1, S1);
  if constexpr (I2 > 0) fixed_kernel<I2, S2>(w + I1 * (S1 + 4), x + S1, d, u + I1, I2, S2);
  bool saturated = false;
  for (int i = 0; i < I1 + I2; ++i) saturated |= clip(u[i], limit);
  return saturated;
}

struct LayoutEntry {
  int blocks, inputs[2], states[2];
  detail::LayoutKernel kernel;
};
// The shipped airframes' layouts (data/*/model.json); any other takes the per-block path.
constexpr LayoutEntry kLayouts[] = {
    {2, {2, 2}, {3, 8}, &layout_kernel<2, 3, 2, 8>},  // the HeLion: heave/yaw, lateral/longitudinal
    {1, {4, 0}, {8, 0}, &layout_kernel<4, 8, 0, 0>},  // the synthetic coupled model, the Westland Lynx
};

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
  // A layout kernel reads the blocks as contiguous in w, x and u, as built above.
  for (const LayoutEntry& e : kLayouts) {
    if (e.blocks != map_.subsystems) continue;
    bool match = true;
    for (int k = 0; k < e.blocks; ++k) {
      const Block& b = blocks_[static_cast<std::size_t>(k)];
      const Block* prev = k ? &blocks_[static_cast<std::size_t>(k - 1)] : nullptr;
      match = match && b.inputs == e.inputs[k] && b.states == e.states[k] && b.state_offset == (prev ? prev->state_offset + prev->states : 0) &&
              b.input_offset == (prev ? prev->input_offset + prev->inputs : 0);
    }
    if (match) layout_kernel_ = e.kernel;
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
      if (c.hold_axes & kHoldHeading) v(3) += k_p_[static_cast<std::size_t>(Role::r)] * wrap_angle(c.hold_heading - x.psi);
    }
  } else {
    const Eigen::Vector3d e = c.reference.head<3>() - x.position;
    auto k = [&](Role r) { return k_p_[static_cast<std::size_t>(r)]; };
    v << k(Role::u) * e(0), k(Role::v) * e(1), k(Role::w) * e(2), k(Role::r) * wrap_angle(c.reference(3) - x.psi);
  }
  // Omega(Theta): the horizontal demand into the body frame, R(psi) of eq. (2.9).
  const double cp = std::cos(x.psi), sp = std::sin(x.psi);
  const double demand[4] = {cp * v(0) + sp * v(1), -sp * v(0) + cp * v(1), v(2), v(3)};
  if (layout_kernel_) {
    s.saturated = layout_kernel_(w_.data(), x.x.data(), demand, s.u.data(), limit_);
    return;
  }
  for (int k = 0; k < map_.subsystems; ++k) {
    const Block& b = blocks_[static_cast<std::size_t>(k)];
    b.kernel(w_.data() + b.w_offset, x.x.data() + b.state_offset, demand, s.u.data() + b.input_offset, b.inputs, b.states);
  }
  for (int i = 0; i < map_.inputs; ++i) s.saturated |= clip(s.u(i), limit_);
}

}  // namespace hfc::flight
