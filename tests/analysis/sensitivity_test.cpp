/// @file sensitivity_test.cpp
/// Tests of analysis/sensitivity.hpp on synthetic data of known answer: ranks with ties, a
/// monotone function ranks its driver first, independent noise gives Spearman intervals that
/// cover 0 at the stated rate, Kruskal–Wallis against a hand computation and its χ² tail, and
/// the first-order index of y = x1 + 0.1·x2 near its analytic value.
///
/// Random data come from navmc::RandomStream, seed 1957 (Fieller, Hartley & Pearson's year),
/// fixed before any test ran; each test has its own stream instance. Statistical bounds are
/// stated with N and the standard error they are built on (≥ 4σ unless said otherwise).

#include "analysis/sensitivity.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "core/random.hpp"

namespace {

using namespace navmc::analysis;
using navmc::RandomStream;
using navmc::StreamKey;
using navmc::StreamSource;

constexpr std::uint64_t kSeed = 1957;

RandomStream stream(std::uint32_t instance) {
  return RandomStream(StreamKey{kSeed, 0, StreamSource::dispersion_sampling, instance});
}

std::vector<double> uniforms(RandomStream& r, std::size_t n) {
  std::vector<double> v(n);
  for (double& x : v) x = r.uniform();
  return v;
}

TEST(AverageRanks, TiesShareTheirMeanRank) {
  const std::vector<double> x{3.0, 1.0, 3.0, 2.0, 3.0};
  EXPECT_EQ(average_ranks(x), (std::vector<double>{4.0, 1.0, 4.0, 2.0, 4.0}));
}

TEST(Spearman, MonotoneFunctionIsPerfectAndRanksItsDriverFirst) {
  // GIVEN y = exp(3·x1) + 0.2·x2 with x1, x2 independent uniforms (n = 200)
  RandomStream r = stream(1);
  const std::vector<double> x1 = uniforms(r, 200), x2 = uniforms(r, 200);
  std::vector<double> y(200), y_exact(200);
  for (std::size_t i = 0; i < y.size(); ++i) {
    y_exact[i] = std::exp(3.0 * x1[i]);
    y[i] = y_exact[i] + 0.2 * x2[i];
  }
  // THEN a strictly monotone function of x1 alone has ρ = 1 exactly (Pearson's r does not)
  EXPECT_DOUBLE_EQ(spearman(x1, y_exact).rho, 1.0);
  // AND with the small second term x1 still ranks first, its interval excluding 0
  const CorrelationEstimate e1 = spearman(x1, y), e2 = spearman(x2, y);
  EXPECT_GT(std::abs(e1.rho), std::abs(e2.rho));
  EXPECT_GT(e1.rho, 0.95);
  EXPECT_TRUE(e1.excludes_zero());
  EXPECT_LT(e1.lo, e1.rho);
  EXPECT_GT(e1.hi, e1.rho);
  EXPECT_EQ(e1.n, 200u);
  // A decreasing function: ρ = −1.
  std::vector<double> down(200);
  for (std::size_t i = 0; i < down.size(); ++i) down[i] = -x1[i] * x1[i] * x1[i];
  EXPECT_DOUBLE_EQ(spearman(x1, down).rho, -1.0);
}

TEST(Spearman, IndependentNoiseCoversZeroAtTheStatedRate) {
  // GIVEN 4000 independent pairs of samples of n = 30 independent uniforms
  // THEN the 95 % interval covers ρ = 0 in 95 % of them: the binomial standard error of the
  // fraction is √(0.95·0.05/4000) = 0.0034; the bound ±0.015 is 4.4σ. (The FHP variance
  // 1.06/(n−3) is an approximation; at n = 30 under independence its coverage is ~0.95.)
  RandomStream r = stream(2);
  constexpr int kTrials = 4000;
  int covered = 0;
  for (int t = 0; t < kTrials; ++t) {
    const std::vector<double> x = uniforms(r, 30), y = uniforms(r, 30);
    const CorrelationEstimate e = spearman(x, y);
    if (!e.excludes_zero()) ++covered;
  }
  EXPECT_NEAR(static_cast<double>(covered) / kTrials, 0.95, 0.015);
  // And a 90 % interval is narrower.
  const std::vector<double> x = uniforms(r, 30), y = uniforms(r, 30);
  EXPECT_LT(spearman(x, y, 0.90).hi - spearman(x, y, 0.90).lo, spearman(x, y).hi - spearman(x, y).lo);
}

TEST(Spearman, ConstantInputAndTooFewRunsGiveNaN) {
  EXPECT_TRUE(std::isnan(spearman(std::vector<double>{1, 1, 1, 1, 1}, std::vector<double>{1, 2, 3, 4, 5}).rho));
  const CorrelationEstimate three = spearman(std::vector<double>{1, 2, 3}, std::vector<double>{1, 2, 3});
  EXPECT_DOUBLE_EQ(three.rho, 1.0);
  EXPECT_TRUE(std::isnan(three.lo));
  EXPECT_THROW(spearman(std::vector<double>{1, 2}, std::vector<double>{1}), std::invalid_argument);
  EXPECT_THROW(spearman(std::vector<double>{1, NAN, 3, 4}, std::vector<double>{1, 2, 3, 4}), std::invalid_argument);
}

TEST(KruskalWallis, MatchesTheHandComputationAndItsChiSquaredTail) {
  // GIVEN two groups {1, 2, 3} and {4, 5, 6} (ranks equal the values, no ties)
  // THEN H = 12/(6·7)·(6²/3 + 15²/3) − 3·7 = 27/7, p = P(χ²(1) ≥ 27/7) = erfc(√(27/14))
  const std::vector<std::size_t> g{0, 0, 0, 1, 1, 1};
  const std::vector<double> y{1, 2, 3, 4, 5, 6};
  const GroupEffect e = kruskal_wallis(g, y);
  EXPECT_NEAR(e.h, 27.0 / 7.0, 1e-12);
  EXPECT_NEAR(e.p_value, std::erfc(std::sqrt(27.0 / 14.0)), 1e-12);
  EXPECT_NEAR(e.eta_squared, (27.0 / 7.0 - 1.0) / 4.0, 1e-12);
  EXPECT_EQ(e.groups, 2u);
  // A label that does not occur is not a group; equal groups give H = 0, p = 1.
  const GroupEffect none = kruskal_wallis(std::vector<std::size_t>{0, 2, 0, 2}, std::vector<double>{1, 1, 2, 2});
  EXPECT_EQ(none.groups, 2u);
  EXPECT_NEAR(none.h, 0.0, 1e-12);
  EXPECT_NEAR(none.p_value, 1.0, 1e-12);
  // One group: no test.
  EXPECT_TRUE(std::isnan(kruskal_wallis(std::vector<std::size_t>{0, 0, 0}, std::vector<double>{1, 2, 3}).h));
}

TEST(KruskalWallis, ShiftedGroupIsDetectedAndNoEffectIsNot) {
  // GIVEN three groups of 100 uniforms, the third shifted by +0.5 (a large effect)
  RandomStream r = stream(3);
  std::vector<std::size_t> g(300);
  std::vector<double> y(300), same(300);
  for (std::size_t i = 0; i < g.size(); ++i) {
    g[i] = i % 3;
    same[i] = r.uniform();
    y[i] = same[i] + (g[i] == 2 ? 0.5 : 0.0);
  }
  const GroupEffect shifted = kruskal_wallis(g, y), null = kruskal_wallis(g, same);
  EXPECT_LT(shifted.p_value, 1e-6);
  EXPECT_GT(shifted.eta_squared, 0.2);
  // Without an effect η²_H is near 0: E[H] = k − 1 under the null, sd(η²) ≈ √(2(k−1))/(n−k) = 0.0067.
  EXPECT_NEAR(null.eta_squared, 0.0, 0.03);
}

TEST(FirstOrderIndex, LinearModelNearItsAnalyticValue) {
  // GIVEN y = x1 + 0.1·x2, x1, x2 independent uniforms, n = 4000
  // THEN S1 = Var(x1)/Var(y) = 1/1.01 = 0.990099 and S2 = 0.01/1.01 = 0.009901. The binning
  // (44 bins) loses Var(x1)/44² of S1 (5e-4); the estimator's standard error from the
  // within-bin variance is ~√(2·43)/4000 · (1 − S) ≲ 0.0023: bounds 0.01 are ≥ 4σ.
  RandomStream r = stream(4);
  const std::size_t n = 4000;
  const std::vector<double> x1 = uniforms(r, n), x2 = uniforms(r, n);
  std::vector<double> y(n);
  for (std::size_t i = 0; i < n; ++i) y[i] = x1[i] + 0.1 * x2[i];
  FirstOrderOptions o;
  o.resamples = 400;
  o.seed = kSeed;
  const FirstOrderIndex s1 = first_order_index(x1, y, o), s2 = first_order_index(x2, y, o);
  EXPECT_EQ(s1.bins, 50u);  // ⌊√4000⌋ = 63, clamped to 50
  EXPECT_NEAR(s1.s, 1.0 / 1.01, 0.01);
  EXPECT_NEAR(s2.s, 0.01 / 1.01, 0.01);
  // AND the intervals hold the analytic values, S1's excludes 0
  EXPECT_LE(s1.lo, 1.0 / 1.01);
  EXPECT_GE(s1.hi, 1.0 / 1.01 - 5e-4);  // the binning's own loss
  EXPECT_LE(s2.lo, 0.01 / 1.01);
  EXPECT_GE(s2.hi, 0.01 / 1.01);
  EXPECT_TRUE(s1.excludes_zero());
  EXPECT_GT(s1.s, s2.s);
}

TEST(FirstOrderIndex, SeededAndDeterministicAndNearZeroWithoutAnEffect) {
  RandomStream r = stream(5);
  const std::vector<double> x = uniforms(r, 500), y = uniforms(r, 500);
  FirstOrderOptions o;
  o.resamples = 300;
  o.seed = 7;
  const FirstOrderIndex a = first_order_index(x, y, o), b = first_order_index(x, y, o);
  EXPECT_EQ(a.s, b.s);
  EXPECT_EQ(a.lo, b.lo);
  EXPECT_EQ(a.hi, b.hi);
  o.stream = 1;  // another stream: another interval, the same estimate
  const FirstOrderIndex c = first_order_index(x, y, o);
  EXPECT_EQ(c.s, a.s);
  EXPECT_NE(c.lo, a.lo);
  // Independent y: the adjusted estimate is near 0 (sd ≈ √(2·21)/500 = 0.013) and its
  // interval holds 0.
  EXPECT_NEAR(a.s, 0.0, 0.06);
  EXPECT_LE(a.lo, 0.0);
  EXPECT_GE(a.hi, 0.0);
}

TEST(FirstOrderIndex, NonMonotoneEffectThatRankCorrelationMisses) {
  // GIVEN y = (x − 0.5)² + small noise: ρ ≈ 0, but x explains most of the variance
  RandomStream r = stream(6);
  const std::size_t n = 2000;
  const std::vector<double> x = uniforms(r, n), e = uniforms(r, n);
  std::vector<double> y(n);
  for (std::size_t i = 0; i < n; ++i) y[i] = (x[i] - 0.5) * (x[i] - 0.5) + 0.01 * e[i];
  EXPECT_LT(std::abs(spearman(x, y).rho), 0.1);
  FirstOrderOptions o;
  o.resamples = 0;
  const FirstOrderIndex s = first_order_index(x, y, o);
  EXPECT_GT(s.s, 0.9);
  EXPECT_TRUE(std::isnan(s.lo));
}

}  // namespace
