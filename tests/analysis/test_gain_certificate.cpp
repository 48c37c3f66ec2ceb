// The independent k-set certificate (closed-loop eigenvalues only) against
// closed forms, against a dense eigenvalue sweep on random loops, and against
// the generalised Nyquist k set it certifies; the Hurwitz certificate.
#include <gtest/gtest.h>

#include <algorithm>

#include "analysis/characteristic_loci.hpp"
#include "analysis/frequency_response.hpp"
#include "analysis/gain_certificate.hpp"
#include "analysis/loops.hpp"
#include "helion_fixture.hpp"
#include "random_systems.hpp"
#include "siso_systems.hpp"
#include "synthesis/feedforward.hpp"
#include "synthesis/lapack.hpp"

namespace hfc {
namespace {

using testing::siso;

bool eig_stable(const StateSpace& G, double k) { return certifiably_hurwitz(G.A - k * G.B * G.C); }

// The boundary of stability just above `lo` by bisection on closed-loop
// eigenvalues alone (lo stable, hi not): an estimate independent of both the
// loci and the pencils.
double bisect_boundary(const StateSpace& G, double lo, double hi) {
  const bool s_lo = eig_stable(G, lo);
  for (int i = 0; i < 200 && hi - lo > 1e-13 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (eig_stable(G, mid) == s_lo ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

TEST(BialternateSum, EigenvaluesAreThePairwiseSums) {
  std::mt19937 rng(7);
  for (int n : {2, 3, 6}) {
    const Eigen::MatrixXd M = testing::random_matrix(rng, n, n);
    const Eigen::VectorXcd ev = eigenvalues(M);
    Eigen::VectorXcd sums(n * (n - 1) / 2);
    for (int i = 0, q = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) sums[q++] = ev[i] + ev[j];
    const Eigen::VectorXcd got = eigenvalues(bialternate_sum(M));
    ASSERT_EQ(got.size(), sums.size());
    for (Eigen::Index i = 0; i < sums.size(); ++i) {
      double best = 1e300;
      for (Eigen::Index j = 0; j < got.size(); ++j) best = std::min(best, std::abs(sums[i] - got[j]));
      EXPECT_LT(best, 1e-10) << "n " << n << " sum " << sums[i];
    }
  }
}

TEST(GainCertificate, TypeOneThirdOrderIsStableBelowSix) {
  // 1 / (s (s+1) (s+2)): s^3 + 3 s^2 + 2 s + k, Routh: 0 < k < 6.
  const GainCertificate c = eigenvalue_gain_certificate(siso({1}, {0, 2, 3, 1}), 100);
  ASSERT_TRUE(c.valid) << c.failure;
  const auto set = c.stable_intervals();
  ASSERT_EQ(set.size(), 1u);
  EXPECT_EQ(set[0].first, 0.0);
  EXPECT_NEAR(set[0].second, 6.0, 1e-10);
  ASSERT_EQ(c.boundaries.size(), 1u);
}

TEST(GainCertificate, ConditionallyStableLoopHasTwoIntervals) {
  // G = (s + 0.5)^2 / ((s - 0.1)(s + 2)(s + 3)(s + 0.2)): one open-loop RHP
  // pole, so small gains cannot stabilise. Whatever the bands are, the
  // certificate's ends must be where the closed-loop eigenvalues change,
  // found independently by bisection.
  std::vector<double> den{1};
  for (double r : {0.1, -2.0, -3.0, -0.2}) {  // times (s - r), low order first
    std::vector<double> next(den.size() + 1, 0.0);
    for (std::size_t i = 0; i < den.size(); ++i) {
      next[i + 1] += den[i];
      next[i] -= r * den[i];
    }
    den = next;
  }
  const StateSpace g = siso({0.25, 1, 1}, den);
  const double k_max = 1e3;
  const GainCertificate c = eigenvalue_gain_certificate(g, k_max);
  ASSERT_TRUE(c.valid) << c.failure;
  for (double b : c.boundaries) {
    const double lo = b * (1 - 1e-3), hi = b * (1 + 1e-3);
    ASSERT_NE(eig_stable(g, lo), eig_stable(g, hi)) << "boundary " << b;
    // Bisection on "certifiably stable" ends where the slowest eigenvalue
    // leaves the marginal band (1e-9 relative), biased by that band through
    // d lambda / d k: 1e-7 relative covers it.
    EXPECT_NEAR(bisect_boundary(g, lo, hi), b, 1e-7 * b);
  }
  EXPECT_FALSE(c.stable_intervals().empty());
  EXPECT_FALSE(c.stable_at(1e-3));  // the open-loop RHP pole needs gain
}

TEST(GainCertificate, FixedModeOnTheAxisMeansNoStabilisingGain) {
  // An uncontrollable integrator: 0 is an eigenvalue of A - k B C for every k.
  StateSpace g{Eigen::MatrixXd::Zero(2, 2), Eigen::MatrixXd::Zero(2, 1), Eigen::MatrixXd::Zero(1, 2),
               Eigen::MatrixXd::Zero(1, 1)};
  g.A(1, 1) = -1;
  g.B(1, 0) = 1;
  g.C(0, 1) = 1;
  g.C(0, 0) = 1;
  const GainCertificate c = eigenvalue_gain_certificate(g, 100);
  EXPECT_TRUE(c.singular_pencil);
  ASSERT_TRUE(c.valid) << c.failure;
  EXPECT_TRUE(c.stable_intervals().empty());
  EXPECT_EQ(c.stabilising_set(), "empty");
}

TEST(GainCertificate, RefusesAFeedthroughWithTheFieldNamed) {
  StateSpace g = siso({1}, {1, 1});
  g.D(0, 0) = 0.5;
  try {
    eigenvalue_gain_certificate(g, 10);
    FAIL() << "a loop with D != 0 was certified";
  } catch (const DesignError& e) {
    EXPECT_NE(std::string(e.what()).find("D must be zero"), std::string::npos) << e.what();
  }
}

TEST(GainCertificate, HelionSubsystemTwoIsTheEigenvaluesSet) {
  // The shipped design's Subsystem 2 loop: the old report said (0, 4.737);
  // the eigenvalues say the loop loses stability near k = 2.19.
  const PlantSubsystem& p = testing::helion_model().subsystem("subsystem_2");
  const Eigen::MatrixXd F = testing::published("subsystem_2", "F");
  const Eigen::MatrixXd G = feedforward_gain(p.A, p.B, p.C, F);
  const StateSpace g_in = append_integrator(closed_inner_loop(p.A, p.B, p.C, F, G));
  const double k_max = testing::helion_subsystem_spec("subsystem_2").k_max;
  const NyquistGainRange r = stabilising_gain_range(g_in, k_max);
  ASSERT_TRUE(r.verified()) << r.disagreement;
  const auto set = r.stable_intervals();
  ASSERT_EQ(set.size(), 1u) << r.stabilising_set();
  // The eigenvalues' own boundary: first k on a dense sweep where the loop is
  // not stable, then bisection on eigenvalues alone.
  double k_unstable = 0;
  for (double k : log_frequencies(1e-3, k_max, 2000))
    if (!eig_stable(g_in, k)) {
      k_unstable = k;
      break;
    }
  ASSERT_GT(k_unstable, 0.0);
  const double k_star = bisect_boundary(g_in, k_unstable / 1.01, k_unstable);
  EXPECT_NEAR(set[0].second, k_star, 1e-6 * k_star);
  EXPECT_NEAR(r.certificate.stable_intervals()[0].second, k_star, 1e-6 * k_star);
  EXPECT_FALSE(eig_stable(g_in, 3.0));
  EXPECT_FALSE(eig_stable(g_in, 4.8));
}

TEST(GainCertificate, AgreesWithTheLociOnEveryShippedDesign) {
  for (const std::string key : {"subsystem_1", "subsystem_2"}) {
    const PlantSubsystem& p = testing::helion_model().subsystem(key);
    const Eigen::MatrixXd F = testing::published(key, "F");
    const Eigen::MatrixXd G = feedforward_gain(p.A, p.B, p.C, F);
    const StateSpace g_in = append_integrator(closed_inner_loop(p.A, p.B, p.C, F, G));
    const NyquistGainRange r = stabilising_gain_range(g_in, testing::helion_subsystem_spec(key).k_max);
    EXPECT_TRUE(r.verified()) << key << ": " << r.disagreement;
    EXPECT_EQ(r.stabilising_set(), r.certificate.stabilising_set()) << key;
  }
}

// Random square loops, open-loop stable and unstable, with and without
// integrators: the certificate against a dense sweep of closed-loop
// eigenvalues, and the generalised Nyquist set against the certificate.
TEST(GainCertificate, PropertyRandomLoopsAgainstADenseEigenvalueSweep) {
  int loops = 0, with_boundaries = 0, out_of_order = 0, loci_verified = 0;
  std::vector<std::string> loci_failures;
  for (int seed = 0; loops < 500; ++seed) {
    std::mt19937 rng(1000 + seed);
    const int n = 2 + seed % 5, m = 1 + seed % 3;
    StateSpace g{testing::random_matrix(rng, n, n), testing::random_matrix(rng, n, m), testing::random_matrix(rng, m, n),
                 Eigen::MatrixXd::Zero(m, m)};
    if (seed % 4 == 0) g = append_integrator(testing::random_stable_system(rng, n, m, m, false));
    if (seed % 4 == 1) g.A = testing::random_stable(rng, n, 0.05);
    ++loops;
    const double k_max = 100;
    const GainCertificate c = eigenvalue_gain_certificate(g, k_max);
    ASSERT_TRUE(c.valid) << "seed " << seed << ": " << c.failure;
    if (!c.boundaries.empty()) ++with_boundaries;
    for (double k : log_frequencies(1e-3, k_max, 400)) {
      bool near_edge = false;
      for (double b : c.candidate_gains) near_edge = near_edge || std::abs(k - b) < 1e-6 * b;
      if (near_edge) continue;
      ASSERT_EQ(c.stable_at(k), eig_stable(g, k)) << "seed " << seed << " k " << k << " set " << c.stabilising_set();
    }
    const NyquistGainRange r = stabilising_gain_range(g, k_max);
    for (std::size_t i = 1; i < r.crossings.size(); ++i)
      if (r.crossings[i].w < r.crossings[i - 1].w) {
        ++out_of_order;  // gains do not grow with frequency: the old unsorted case
        break;
      }
    if (r.verified())
      ++loci_verified;
    else
      loci_failures.push_back("seed " + std::to_string(seed) + ": " + r.disagreement);
  }
  EXPECT_GT(with_boundaries, 100);
  EXPECT_GT(out_of_order, 10);
  // The loci may only fail to verify, never verify a wrong set: where they
  // are verified they equal the certificate, and the certificate was just
  // checked against the sweep. A failure to verify is a refusal, reported.
  EXPECT_EQ(loci_failures.size(), 0u) << loci_failures.size() << " of " << loops << ", first: "
                                      << (loci_failures.empty() ? "" : loci_failures.front());
  EXPECT_EQ(loci_verified + static_cast<int>(loci_failures.size()), loops);
}

TEST(GainCertificate, BelowTheContoursResolutionOnlyTheCertificateSpeaksAndSaysSo) {
  // (s + 1) / (s (s - 1)): stable for k > 1; the indentation hides k below ~1e-4.
  const NyquistGainRange r = stabilising_gain_range(siso({1, 1}, {0, -1, 1}), 1000);
  ASSERT_TRUE(r.verified()) << r.disagreement;
  ASSERT_GT(r.k_resolution, 0.0);
  EXPECT_EQ(r.below_resolution_set(), "empty");  // unstable below k = 1, so below k_resolution too
  // 1 / (s (s + 1)) is stable for every k > 0, also below any resolution.
  const NyquistGainRange s = stabilising_gain_range(siso({1}, {0, 1, 1}), 1000);
  if (s.k_resolution > 0) {
    EXPECT_EQ(s.below_resolution_set(), interval_set_text({{0, s.k_resolution}}, 1000));
  }
  EXPECT_TRUE(s.certificate.stable_at(1e-6));
}

TEST(GainCertificate, AnUnverifiedSetIsRefusedWithBothSets) {
  NyquistGainRange r = stabilising_gain_range(siso({1}, {0, 2, 3, 1}), 100);
  ASSERT_TRUE(r.verified());
  EXPECT_NO_THROW(require_verified(r, "x"));
  r.certificate_agrees = false;
  r.disagreement = "tampered";
  try {
    require_verified(r, "subsystem_x");
    FAIL() << "an unverified set was not refused";
  } catch (const DesignError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("subsystem_x"), std::string::npos);
    EXPECT_NE(w.find(r.stabilising_set()), std::string::npos);
    EXPECT_NE(w.find(r.certificate.stabilising_set()), std::string::npos);
  }
}

TEST(HurwitzCertificate, EigenvaluesAndLyapunovAgreeOnRandomMatrices) {
  std::mt19937 rng(3);
  int stable = 0, unstable = 0;
  for (int t = 0; t < 300; ++t) {
    const int n = 1 + t % 9;
    // Shifted by -1 every other trial: about as many stable as unstable.
    const Eigen::MatrixXd M = testing::random_matrix(rng, n, n) - (t % 2) * 1.5 * Eigen::MatrixXd::Identity(n, n);
    const HurwitzCertificate h = certify_hurwitz(M);
    ASSERT_TRUE(h.agree()) << "trial " << t << ": " << h.text();
    (h.hurwitz() ? stable : unstable)++;
  }
  EXPECT_GT(stable, 30);
  EXPECT_GT(unstable, 30);
  // On the axis: neither calls it stable.
  Eigen::MatrixXd M(2, 2);
  M << 0, 1, -1, 0;
  const HurwitzCertificate h = certify_hurwitz(M);
  EXPECT_FALSE(h.by_eigenvalues);
  EXPECT_FALSE(h.by_lyapunov);
}

}  // namespace
}  // namespace hfc
