// hfc's Riccati solver on the CAREX benchmark collection (SLICOT BB01AD),
// against SLICOT's SB02MD with and without its scaling: every case that
// scaled SB02MD solves must be solved, with a relative residual at most 10x
// SB02MD's (floored at n eps: below it both are rounding); every refusal must
// name a reason; nothing may throw.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <limits>

#include "oracle/slicot.hpp"
#include "synthesis/lapack.hpp"
#include "synthesis/riccati.hpp"

namespace hfc {
namespace {

struct CarexCase {
  int group, number;
  bool defaults;
  std::vector<double> dpar;
  int ipar1;
  std::string label() const {
    std::string s = std::to_string(group) + "." + std::to_string(number);
    if (defaults) return s + " (defaults" + (ipar1 ? ", ipar " + std::to_string(ipar1) : std::string()) + ")";
    char b[64];
    std::snprintf(b, sizeof b, " (%g%s)", dpar.empty() ? 0.0 : dpar[0], ipar1 ? (", n " + std::to_string(ipar1)).c_str() : "");
    return s + b;
  }
};

// The collection at its defaults, and each parameter swept over the range in
// which Abels and Benner (CAREX 2.0) describe it growing hard.
std::vector<CarexCase> carex_cases() {
  std::vector<CarexCase> c;
  for (int k = 1; k <= 6; ++k) c.push_back({1, k, true, {}, 0});
  auto sweep = [&](int k, std::initializer_list<double> eps) {
    c.push_back({2, k, true, {}, 0});
    for (double e : eps) c.push_back({2, k, false, {e}, 0});
  };
  sweep(1, {1, 1e-2, 1e-4, 1e-8, 1e-10});
  sweep(2, {1, 1e-2, 1e-4, 1e-10, 1e-12});
  sweep(3, {1, 1e2, 1e4, 1e8});
  sweep(4, {1, 1e-2, 1e-4, 1e-10, 1e-12});
  sweep(5, {1, 1e-2, 1e-4, 1e-6});
  sweep(6, {1, 1e2, 1e4, 1e8, 1e10, 1e12});
  sweep(7, {1, 1e-2, 1e-4, 1e-8});
  sweep(8, {1, 1e-2, 1e-4, 1e-8});
  c.push_back({2, 9, true, {}, 0});
  c.push_back({2, 9, false, {}, 2});  // the Kalman-filter CARE
  c.push_back({3, 1, true, {}, 0});
  for (int l : {5, 10, 50}) c.push_back({3, 1, false, {}, l});
  c.push_back({3, 2, true, {}, 0});
  for (int n : {10, 30, 100}) c.push_back({3, 2, false, {}, n});
  c.push_back({4, 1, true, {}, 0});
  for (double q : {1e-2, 1e2, 1e6}) c.push_back({4, 1, false, {q, 1.0}, 21});
  c.push_back({4, 1, false, {1.0, 1.0}, 60});
  c.push_back({4, 2, true, {}, 0});
  for (double a : {1e-3, 1.0}) c.push_back({4, 2, false, {a, 1, 1, 0.2, 0.3, 0.2, 0.3}, 40});
  c.push_back({4, 3, true, {}, 0});
  for (double mu : {1e-2, 1.0, 100.0}) c.push_back({4, 3, false, {mu, 4, 1}, 10});
  c.push_back({4, 4, true, {}, 0});
  return c;
}

constexpr double kEps = std::numeric_limits<double>::epsilon();

// A solution, whoever computed it: finite, stabilising, and a relative
// residual of at most 1e-2 (the bar hfc's solver applies to itself).
bool solves(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& X) {
  if (X.size() == 0 || !X.allFinite()) return false;
  const Eigen::VectorXcd ev = eigenvalues(A - G * X);
  return ev.real().maxCoeff() < 0 && are_relative_residual(A, G, Q, X) <= 1e-2;
}

TEST(Carex, EveryCaseScaledSb02mdSolvesIsSolvedAsAccurately) {
  const std::string dir = std::string(HFC_SOURCE_DIR) + "/data/reference/carex";
  const std::filesystem::path here = std::filesystem::current_path();
  int cases = 0, sb_g_solved = 0, sb_n_solved = 0, hfc_solved = 0;
  std::vector<std::string> problems;
  for (const CarexCase& k : carex_cases()) {
    std::filesystem::current_path(dir);
    const oracle::CarexExample e = oracle::carex(k.group, k.number, k.defaults, k.dpar, k.ipar1);
    std::filesystem::current_path(here);
    if (e.info != 0) {
      std::printf("%-26s BB01AD info %d: not generated\n", k.label().c_str(), e.info);
      continue;
    }
    ++cases;
    const double n = static_cast<double>(e.A.rows());
    const oracle::SlicotCare g = oracle::slicot_care_scaled(e.A, e.G, e.Q, 'G');
    // Unscaled SB02MD is reported for comparison only; skipped for 4.4 (n = 421, seconds).
    const oracle::SlicotCare u = n <= 200 ? oracle::slicot_care_scaled(e.A, e.G, e.Q, 'N') : oracle::SlicotCare{-1, 0, {}};
    const bool g_ok = g.info == 0 && solves(e.A, e.G, e.Q, g.X), u_ok = u.info == 0 && solves(e.A, e.G, e.Q, u.X);
    const double g_res = g_ok ? are_relative_residual(e.A, e.G, e.Q, g.X) : NAN;
    const double u_res = u_ok ? are_relative_residual(e.A, e.G, e.Q, u.X) : NAN;
    sb_g_solved += g_ok;
    sb_n_solved += u_ok;
    AreSolution s;
    try {
      s = solve_hamiltonian_are(e.A, e.G, e.Q, {}, /*require_psd=*/false);
    } catch (const std::exception& ex) {
      problems.push_back(k.label() + ": threw " + ex.what());
      continue;
    }
    const bool ok = s.solved && solves(e.A, e.G, e.Q, s.P);
    hfc_solved += ok;
    const double res = s.solved ? s.relative_residual : NAN;
    std::printf("%-26s n %3d  SB02MD G %-9.2e N %-9.2e  hfc %-9.2e axis %-8.1e rho %-8.1e %s\n", k.label().c_str(),
                static_cast<int>(n), g_res, u_res, res, s.axis_distance, s.scaling, s.solved ? "" : s.failure.c_str());
    if (s.solved && !ok) problems.push_back(k.label() + ": called solved, but A - G X is not Hurwitz");
    if (!s.solved && s.failure.empty()) problems.push_back(k.label() + ": refused without a reason");
    if (g_ok && !ok) problems.push_back(k.label() + ": scaled SB02MD solves it (residual " + std::to_string(g_res) + "), hfc: " + s.failure);
    if (g_ok && ok && res > 10 * std::max(g_res, n * kEps))
      problems.push_back(k.label() + ": residual " + std::to_string(res) + " > 10 x SB02MD's " + std::to_string(g_res));
  }
  std::printf("%d cases: scaled SB02MD solves %d, unscaled %d, hfc %d\n", cases, sb_g_solved, sb_n_solved, hfc_solved);
  EXPECT_GT(cases, 60);
  EXPECT_GE(hfc_solved, sb_g_solved);
  for (const std::string& p : problems) ADD_FAILURE() << p;
}

// Without scaling, Example 2.6 at eps = 1e8 gives a "solution" with a
// residual near 1 whose closed loop is not Hurwitz: it must be refused, and
// the scaled solve must succeed.
TEST(Carex, AnInaccurateOrNonStabilisingSolutionIsRefusedNotReturned) {
  const oracle::CarexExample e = oracle::carex(2, 6, false, {1e8});
  ASSERT_EQ(e.info, 0);
  AreOptions unscaled;
  unscaled.scale = false;
  const AreSolution bad = solve_hamiltonian_are(e.A, e.G, e.Q, unscaled, /*require_psd=*/false);
  EXPECT_FALSE(bad.solved);
  EXPECT_TRUE(bad.failure.find("relative residual") != std::string::npos || bad.failure.find("not Hurwitz") != std::string::npos)
      << bad.failure;
  const AreSolution good = solve_hamiltonian_are(e.A, e.G, e.Q, {}, false);
  ASSERT_TRUE(good.solved) << good.failure;
  EXPECT_LT(good.relative_residual, 1e-14);
  EXPECT_TRUE(good.hurwitz_by_lyapunov || good.closed_loop_abscissa < 0);
  // The collection's exact solution, to the conditioning of the problem.
  ASSERT_EQ(e.X.rows(), 3);
  EXPECT_LT((good.P - e.X).norm() / e.X.norm(), 1e-8);
}

}  // namespace
}  // namespace hfc
