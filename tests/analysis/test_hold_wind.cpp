// The steady wind a position hold rejects without drag (analysis/hold_wind.hpp):
// the settled error against the augmented steady-state system solved whole
// (an independent factorisation), against a time simulation of a loop whose
// answer is known by hand, the bound's tightness in its worst direction, and
// sizes refused naming the field.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "analysis/hold_wind.hpp"

namespace hfc::analysis {
namespace {

HoldLoop random_loop(std::mt19937_64& rng) {
  std::uniform_int_distribution<int> dn(2, 8), dm(2, 3), dp(2, 4), dq(1, 3);
  std::normal_distribution<double> g;
  const int n = dn(rng), m = dm(rng), p = dp(rng), q = dq(rng);
  auto random = [&](int r, int c) {
    Eigen::MatrixXd x(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) x(i, j) = g(rng);
    return x;
  };
  HoldLoop l;
  l.key = "random";
  l.A = random(n, n), l.B = random(n, m), l.E = random(n, q), l.C = random(p, n), l.F = random(m, n), l.G = random(m, p);
  l.K_p = random(p, 1).cwiseAbs().array() + 0.1;
  l.out_u = 0, l.out_v = 1, l.wind_u = 0, l.wind_v = q > 1 ? 1 : -1;
  // Held: u, v and perhaps more, as many as the inputs can steer at once (the held block is square in the inputs).
  l.held = {0, 1};
  for (int o = 2; o < p; ++o)
    if (static_cast<int>(l.held.size()) < m && std::bernoulli_distribution(0.5)(rng)) l.held.push_back(o);
  return l;
}

TEST(HoldWind, TheSettledErrorSolvesTheWholeSteadyStateSystem) {
  std::mt19937_64 rng(7);
  int compared = 0, refused = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const HoldLoop l = random_loop(rng);
    const Eigen::Index n = l.A.rows(), p = l.C.rows(), k = static_cast<Eigen::Index>(l.held.size());
    const Eigen::VectorXd v = Eigen::VectorXd::Random(p), w = Eigen::VectorXd::Random(l.E.cols());
    Eigen::VectorXd e;
    try {
      e = settled_hold_error(l, v, w);
    } catch (const std::invalid_argument&) {
      ++refused;  // singular: refused, not guessed
      continue;
    }
    // [M, B G S K; C_E, 0] [x; e] = [-(B G v + E w); v_E]: the state and error at once.
    Eigen::MatrixXd SK = Eigen::MatrixXd::Zero(p, k), CE(k, n);
    Eigen::VectorXd vE(k);
    for (Eigen::Index j = 0; j < k; ++j) {
      const Eigen::Index h = l.held[static_cast<std::size_t>(j)];
      SK(h, j) = l.K_p(h), CE.row(j) = l.C.row(h), vE(j) = v(h);
    }
    Eigen::MatrixXd K(n + k, n + k);
    K << l.A + l.B * l.F, l.B * l.G * SK, CE, Eigen::MatrixXd::Zero(k, k);
    Eigen::VectorXd rhs(n + k);
    rhs << -(l.B * l.G * v + l.E * w), vE;
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(K);
    if (lu.rank() < n + k) continue;
    const Eigen::VectorXd whole = lu.solve(rhs);
    // Relative 1e-6: random loops can be poorly conditioned; both solves are backward stable.
    EXPECT_LE((whole.tail(k) - e).norm(), 1e-6 * std::max(1.0, e.norm())) << "trial " << trial;
    ++compared;
  }
  EXPECT_GT(compared, 280) << refused << " refused";
}

// u' = -a u + a d + d_w w per axis, d = v + K e, e' = v - u: settles at
// e = -d_w w / (a K), whatever the command; a time simulation agrees.
TEST(HoldWind, AKnownLoopSettlesWhereTheAnalysisSaysAndItsBoundIsTight) {
  const double a = 2, d_w = -0.6, K = 0.5, band = 1.9;
  HoldLoop l;
  l.key = "first order";
  l.A = -a * Eigen::Matrix2d::Identity(), l.B = Eigen::Matrix2d::Identity(), l.E = d_w * Eigen::Matrix2d::Identity();
  l.C = Eigen::Matrix2d::Identity(), l.F = Eigen::Matrix2d::Zero(), l.G = a * Eigen::Matrix2d::Identity();
  l.K_p = Eigen::Vector2d(K, K);
  l.held = {0, 1}, l.out_u = 0, l.out_v = 1, l.wind_u = 0, l.wind_v = 1;
  const Eigen::Vector2d v(1, 0), w(-2, 1.5);
  const Eigen::VectorXd e = settled_hold_error(l, v, w);
  EXPECT_NEAR((e - (-d_w / (a * K)) * w).norm(), 0, 1e-12);
  // RK4 of [u; e] from rest, 60 s at 1 ms (the loop's slowest pole is K = 0.5 1/s: e^-30 left).
  Eigen::Vector4d s = Eigen::Vector4d::Zero();
  auto f = [&](const Eigen::Vector4d& y) {
    Eigen::Vector4d d;
    d.head<2>() = -a * y.head<2>() + a * (v + K * y.tail<2>()) + d_w * w;
    d.tail<2>() = v - y.head<2>();
    return d;
  };
  for (int i = 0; i < 60000; ++i) {
    const double h = 1e-3;
    const Eigen::Vector4d k1 = f(s), k2 = f(s + h / 2 * k1), k3 = f(s + h / 2 * k2), k4 = f(s + h * k3);
    s += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  EXPECT_NEAR((s.tail<2>() - e).norm(), 0, 1e-9);
  // The bound: with the command settling at no error, W = band a K / |d_w|, reached in every direction.
  const HoldWindAuthority auth = hold_wind_authority({l}, band, 1.0);
  EXPECT_TRUE(auth.held_horizontal);
  EXPECT_NEAR(auth.command_gain, 0, 1e-12);
  EXPECT_NEAR(auth.wind_gain, std::abs(d_w) / (a * K), 1e-12);
  EXPECT_NEAR(auth.steady_wind_m_s, band * a * K / std::abs(d_w), 1e-9);
  const Eigen::VectorXd at = settled_hold_error(l, Eigen::Vector2d::Zero(), auth.steady_wind_m_s * Eigen::Vector2d(0.6, 0.8));
  EXPECT_NEAR(at.norm(), band, 1e-9);
  // A feedforward that falls short (G = 0.8 a): the command's own settled error eats into the band.
  l.G *= 0.8;
  const HoldWindAuthority short_ff = hold_wind_authority({l}, band, 1.0);
  EXPECT_NEAR(short_ff.command_gain, 0.25 / K, 1e-12);  // 1 = 0.8 (1 + K e): e = 0.25 / K per m/s
  EXPECT_NEAR(short_ff.steady_wind_m_s, (band - 0.25 / K) * 0.8 * a * K / std::abs(d_w), 1e-9);
  EXPECT_EQ(hold_wind_authority({l}, 0.1, 1.0).steady_wind_m_s, 0) << "the command alone past the band";
  // Only u held: no horizontal hold, no figure.
  l.held = {0};
  EXPECT_FALSE(hold_wind_authority({l}, band, 1.0).held_horizontal);
}

TEST(HoldWind, MismatchedSizesAreRefusedNamingTheField) {
  HoldLoop l;
  l.key = "s2";
  l.A = -Eigen::Matrix2d::Identity(), l.B = Eigen::Matrix2d::Identity(), l.E = Eigen::Matrix2d::Identity();
  l.C = Eigen::Matrix2d::Identity(), l.F = Eigen::Matrix2d::Zero(), l.G = Eigen::Matrix2d::Identity();
  l.K_p = Eigen::Vector2d(1, 1);
  l.held = {0, 1}, l.out_u = 0, l.out_v = 1, l.wind_u = 0, l.wind_v = 1;
  EXPECT_NO_THROW(hold_wind_authority({l}, 1, 1));
  auto refused = [&](HoldLoop bad, const std::string& field) {
    try {
      hold_wind_authority({bad}, 1, 1);
      ADD_FAILURE() << field << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("s2: " + field), std::string::npos) << e.what();
    }
  };
  HoldLoop g = l;
  g.G = Eigen::MatrixXd::Zero(2, 3);
  refused(g, "G");
  HoldLoop e = l;
  e.E = Eigen::MatrixXd::Zero(3, 1);
  refused(e, "E");
  HoldLoop k = l;
  k.K_p = Eigen::VectorXd::Ones(3);
  refused(k, "K_p");
  HoldLoop h = l;
  h.held = {0, 5};
  refused(h, "held");
  HoldLoop singular = l;
  singular.A.setZero();
  refused(singular, "A + B F is singular");
  EXPECT_THROW(hold_wind_authority({l}, 0, 1), std::invalid_argument);
}

}  // namespace
}  // namespace hfc::analysis
