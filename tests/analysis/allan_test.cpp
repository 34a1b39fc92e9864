/// @file allan_test.cpp
/// Tests of analysis/allan.hpp: the overlapping Allan deviation, Eq. (1), and the IEEE Std 952
/// coefficient fits, against exact small cases and synthetic noise of known coefficients.
///
/// Synthetic noise is generated exactly in discrete time (no discretization bias at small τ):
///  - white rate (ARW) N: each angle increment is N·√dt·z;
///  - rate random walk K and first-order Gauss–Markov rates: the rate and its integral over a
///    step are drawn jointly from their exact Gaussian transition (Cholesky of the 2×2
///    covariance), so the Allan variance of the samples is the continuous-time formula.
/// Noise comes from navmc::RandomStream with fixed keys: seed 952 (the standard's number,
/// chosen before any test was run and never tuned), one source per noise process.
///
/// Statistical bounds. The relative standard error of an overlapping ADEV estimate at
/// cluster size m from N samples is 1/√(2·edf) with edf ≥ ~N/m for the noise types here
/// (NIST SP 1065 Table 5: edf ≈ 1.5 N/m white, 1.25 N/m flicker, N/m random-walk rate), so
/// kSigmaBound·/√(2·⌊N/m⌋) bounds every point at roughly 5σ (a correct estimator fails about one
/// point in a million); fitted coefficients get tolerances named with their reasons. With
/// fixed keys every outcome is deterministic; the margins quoted at each test are the spread
/// over 40 other seeds (1–40), run once to size the tolerances, not to pick a seed.

#include "analysis/allan.hpp"

#include <gtest/gtest.h>

#include "test_support.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/random.hpp"

namespace {

using navmc::ConfigError;
using navmc::RandomStream;
using navmc::StreamKey;
using navmc::StreamSource;
using namespace navmc::analysis;

constexpr std::uint64_t kSeed = 952;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// ~5σ for one curve point, see the file comment.
constexpr double kSigmaBound = 5.0;

RandomStream stream(StreamSource source, std::uint32_t instance = 0, std::uint64_t run = 0) {
  return RandomStream(StreamKey{kSeed, run, source, instance});
}

/// Adds white-rate noise (angle random walk N [rad/√s]) to angle increments.
void add_white_rate(std::vector<double>& dtheta, double N, double dt_s, RandomStream& rng) {
  const double sigma = N * std::sqrt(dt_s);
  for (double& v : dtheta) v += sigma * rng.normal();
}

/// Adds a rate random walk K [rad/s/√s] (rate starts at 0): over a step h the rate changes by
/// a ~ N(0, K²h) and the angle by ω·h + b with var(b) = K²h³/3, cov(a, b) = K²h²/2.
void add_rate_random_walk(std::vector<double>& dtheta, double K, double dt_s, RandomStream& rng) {
  const double sd_a = K * std::sqrt(dt_s);
  const double b_on_a = K * dt_s * std::sqrt(dt_s) / 2.0;            // cov(a,b)/sd(a)
  const double sd_b_given_a = K * dt_s * std::sqrt(dt_s / 12.0);     // √(h³/3 − h³/4)·K
  double rate = 0.0;
  for (double& v : dtheta) {
    const double z1 = rng.normal();
    const double z2 = rng.normal();
    v += rate * dt_s + b_on_a * z1 + sd_b_given_a * z2;
    rate += sd_a * z1;
  }
}

/// Adds a first-order Gauss–Markov rate, steady-state σ_b [rad/s], correlation time T_c [s],
/// started in steady state. With φ = e^(−h/T_c): the rate ω' = φω + a and the angle
/// increment T_c(1 − φ)ω + b, var(a) = σ_b²(1 − φ²), cov(a, b) = σ_b²T_c(1 − φ)²,
/// var(b) = σ_b²T_c²(2h/T_c − 3 + 4φ − φ²).
void add_gauss_markov_rate(std::vector<double>& dtheta, double sigma_b, double T_c, double dt_s,
                           RandomStream& rng) {
  const double x = dt_s / T_c;
  const double one_minus_phi = -std::expm1(-x);
  const double phi = 1.0 - one_minus_phi;
  const double s2 = sigma_b * sigma_b;
  const double var_a = s2 * -std::expm1(-2.0 * x);
  const double cov_ab = s2 * T_c * one_minus_phi * one_minus_phi;
  const double var_b = s2 * T_c * T_c * (2.0 * x + 4.0 * std::expm1(-x) - std::expm1(-2.0 * x));
  const double sd_a = std::sqrt(var_a);
  const double b_on_a = cov_ab / sd_a;
  const double sd_b_given_a = std::sqrt(var_b - b_on_a * b_on_a);
  double rate = sigma_b * rng.normal();
  for (double& v : dtheta) {
    const double z1 = rng.normal();
    const double z2 = rng.normal();
    v += T_c * one_minus_phi * rate + b_on_a * z1 + sd_b_given_a * z2;
    rate = phi * rate + sd_a * z1;
  }
}

/// GRADES.md §4: Allan variance of a first-order Gauss–Markov rate,
/// σ²(τ) = (2σ_b²T_c/τ)·[1 − (T_c/2τ)(3 − 4e^(−τ/T_c) + e^(−2τ/T_c))], with
/// 3 − 4e^(−x) + e^(−2x) written as −4·expm1(−x) + expm1(−2x) to keep small τ accurate.
double gauss_markov_avar(double sigma_b, double T_c, double tau_s) {
  const double x = tau_s / T_c;
  return 2.0 * sigma_b * sigma_b * T_c / tau_s *
         (1.0 - (-4.0 * std::expm1(-x) + std::expm1(-2.0 * x)) / (2.0 * x));
}

/// Relative ~5σ bound on σ̂ at point i (edf taken as ⌊N/m⌋, the smallest of the three types).
double relative_bound(const AllanCurve& c, std::size_t i) {
  return kSigmaBound / std::sqrt(2.0 * static_cast<double>(c.independent_clusters(i)));
}

using navmc::test::expect_config_error;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// ---------------------------------------------------------------------------------------
// Exact small cases

TEST(AllanExact, EightSamplesMatchHandComputedSums) {
  // GIVEN x = {1, 3, −2, 5, 0, 4, −1, 2} rad at dt = 0.5 s: θ = 0, 1, 4, 2, 7, 7, 11, 10, 12.
  const std::vector<double> x = {1, 3, -2, 5, 0, 4, -1, 2};
  const double dt_s = 0.5;
  // WHEN the grid is taken from 10 points per decade (m_max = ⌊7/2⌋ = 3)
  const AllanCurve c = overlapping_adev(x, dt_s);
  // THEN m = 1, 2, 3 with 7, 5, 3 overlapping terms and, by hand,
  //  m = 1: θ_{k+2} − 2θ_{k+1} + θ_k = 2, −5, 7, −5, 4, −5, 3 → Σ² = 153, σ² = 153/(2·0.25·7)
  //  m = 2: θ_{k+4} − 2θ_{k+2} + θ_k = −1, 4, 1, −2, −3      → Σ² = 31,  σ² = 31/(2·1·5)
  //  m = 3: θ_{k+6} − 2θ_{k+3} + θ_k = 7, −3, 2              → Σ² = 62,  σ² = 62/(2·2.25·3)
  constexpr double kExactTol = 1e-15;  // relative; the sums are exact, a few roundings remain
  ASSERT_EQ(c.cluster_size, (std::vector<std::int64_t>{1, 2, 3}));
  EXPECT_EQ(c.clusters, (std::vector<std::int64_t>{7, 5, 3}));
  EXPECT_EQ(c.tau_s, (std::vector<double>{0.5, 1.0, 1.5}));
  EXPECT_EQ(c.num_samples, 8);
  EXPECT_EQ(c.dt_s, dt_s);
  const double expected[] = {std::sqrt(153.0 / 3.5), std::sqrt(3.1), std::sqrt(62.0 / 13.5)};
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(c.adev[i], expected[i], kExactTol * expected[i]) << "m = " << c.cluster_size[i];
  }
  // The same at explicitly requested cluster sizes.
  const std::vector<std::int64_t> m = {2, 3};
  const AllanCurve c23 = overlapping_adev_at(x, dt_s, m);
  ASSERT_EQ(c23.adev.size(), 2u);
  EXPECT_NEAR(c23.adev[0], expected[1], kExactTol * expected[1]);
  EXPECT_NEAR(c23.adev[1], expected[2], kExactTol * expected[2]);
}

TEST(AllanExact, ConstantRateGivesZero) {
  // GIVEN a constant rate of 0.7 rad/s sampled at 100 Hz for 1000 samples
  const std::vector<double> x(1000, 0.7 * 0.01);
  const AllanCurve c = overlapping_adev(x, 0.01);
  // THEN every ADEV is zero to round-off of the increments (ulp(0.007)/dt ~ 1e-16 rad/s)
  constexpr double kRoundoff_radps = 1e-13;
  for (std::size_t i = 0; i < c.adev.size(); ++i) EXPECT_LE(c.adev[i], kRoundoff_radps) << i;
  // AND the fits report nothing rather than dividing by zero
  const AllanFit f = fit_allan_coefficients(c);
  if (f.usable_points == 0) {
    EXPECT_EQ(f.B_source, BiasInstabilitySource::none);
    EXPECT_TRUE(std::isnan(f.B));
  }
  EXPECT_FALSE(f.N_region.found);
  EXPECT_FALSE(f.K_region.found);
}

TEST(AllanExact, LargeConstantRateCostsNoPrecision) {
  // GIVEN white noise (N = 1e-5 rad/√s, 10⁶ samples at 100 Hz) with and without a 10 rad/s
  // constant rate: θ reaches 10⁵ rad while the second differences are ~1e-6 rad.
  const double dt_s = 0.01;
  std::vector<double> noise(1'000'000, 0.0);
  RandomStream rng = stream(StreamSource::gyro_noise, 7);
  add_white_rate(noise, 1e-5, dt_s, rng);
  std::vector<double> offset = noise;
  for (double& v : offset) v += 10.0 * dt_s;
  const AllanCurve a = overlapping_adev(noise, dt_s, 5);
  const AllanCurve b = overlapping_adev(offset, dt_s, 5);
  // THEN the curves agree to the rounding of the offset increments themselves
  // (ulp(0.1)/2 = 7e-18 rad against 1e-7 rad of noise per sample: ~1e-10 relative). A plain
  // double cumulative sum would be off by ~ulp(10⁵ rad)/1e-6 rad ~ 1e-5 relative.
  constexpr double kOffsetTol = 1e-8;
  ASSERT_EQ(a.adev.size(), b.adev.size());
  for (std::size_t i = 0; i < a.adev.size(); ++i) {
    EXPECT_NEAR(b.adev[i] / a.adev[i], 1.0, kOffsetTol) << "tau = " << a.tau_s[i];
  }
}

TEST(AllanGrid, LogSpacedUniqueClusterSizesUpToHalfTheRecord) {
  const std::vector<std::int64_t> m = log_spaced_cluster_sizes(1000, 10);
  ASSERT_FALSE(m.empty());
  EXPECT_EQ(m.front(), 1);
  EXPECT_EQ(m.back(), 499);  // ⌊(1000 − 1)/2⌋
  EXPECT_TRUE(std::is_sorted(m.begin(), m.end()));
  EXPECT_EQ(std::adjacent_find(m.begin(), m.end()), m.end());
  // 10 per decade: 1, 2, 3, 4, 5, 6, 8, 10, 13, 16, 20, 25, 32, 40, 50, 63, 79, 100, ...
  EXPECT_EQ(std::vector<std::int64_t>(m.begin(), m.begin() + 8),
            (std::vector<std::int64_t>{1, 2, 3, 4, 5, 6, 8, 10}));
  EXPECT_EQ(m[m.size() - 2], 398);
  // Overlapping terms N − 2m + 1 and non-overlapping clusters ⌊N/m⌋.
  const std::vector<double> x(1000, 0.0);
  const AllanCurve c = overlapping_adev(x, 1.0);
  for (std::size_t i = 0; i < c.cluster_size.size(); ++i) {
    EXPECT_EQ(c.clusters[i], 1000 - 2 * c.cluster_size[i] + 1);
    EXPECT_EQ(c.independent_clusters(i), 1000 / c.cluster_size[i]);
    EXPECT_DOUBLE_EQ(c.tau_s[i], static_cast<double>(c.cluster_size[i]));
  }
}

TEST(AllanConstants, FlickerFloorFactorIsSqrtTwoLn2OverPi) {
  EXPECT_NEAR(kFlickerFloorFactor, std::sqrt(2.0 * std::numbers::ln2 / std::numbers::pi), 1e-16);
  EXPECT_NEAR(kFlickerFloorFactor, 0.664, 5e-4);  // the IEEE Std 952 figure
}

// ---------------------------------------------------------------------------------------
// White rate noise (angle random walk)

TEST(AllanWhiteNoise, AdevIsNOverRootTauAndFitsNWithinOnePercent) {
  // GIVEN 10⁶ angle increments at 100 Hz of white rate noise N = 1e-3 rad/√s
  const double N = 1e-3, dt_s = 0.01;
  std::vector<double> x(1'000'000, 0.0);
  RandomStream rng = stream(StreamSource::gyro_noise);
  add_white_rate(x, N, dt_s, rng);
  // WHEN its Allan curve is computed and fitted
  const AllanCurve c = overlapping_adev(x, dt_s);
  const AllanFit f = fit_allan_coefficients(c);
  // THEN every point with ≥ 100 non-overlapping clusters lies within ~5σ of N/√τ
  int checked = 0;
  double worst = 0.0;
  for (std::size_t i = 0; i < c.tau_s.size(); ++i) {
    if (c.independent_clusters(i) < 100) continue;
    const double expected = N / std::sqrt(c.tau_s[i]);
    const double rel = c.adev[i] / expected - 1.0;
    EXPECT_LE(std::abs(rel), relative_bound(c, i)) << "tau = " << c.tau_s[i];
    worst = std::max(worst, std::abs(rel) / relative_bound(c, i));
    ++checked;
  }
  EXPECT_GE(checked, 35);  // τ from 0.01 s to 100 s at 10 per decade (38 distinct m)
  // AND N is within 1 % (over 40 seeds N/N0 was 0.998–1.002)
  constexpr double kNTol = 0.01;
  ASSERT_TRUE(f.N_region.found);
  EXPECT_NEAR(f.N / N, 1.0, kNTol);
  EXPECT_DOUBLE_EQ(f.N_region.tau_min_s, dt_s);  // the region starts at the first point
  // AND there is no rate random walk to find
  EXPECT_FALSE(f.K_region.found);
  EXPECT_TRUE(std::isnan(f.K));
  std::printf("[ figures  ] white: N/N0 = %.5f over tau %.3g..%.3g s (%d pts); worst point %.2f "
              "of its 5-sigma bound\n",
              f.N / N, f.N_region.tau_min_s, f.N_region.tau_max_s, f.N_region.points, worst);
}

TEST(AllanEdf, WhiteRateFormulaMatchesMonteCarloVariance) {
  // GIVEN 2000 independent records of 1000 white-noise samples
  // WHEN σ̂²/σ² is collected at m = 1, 10, 50
  // THEN its variance matches 2/edf (χ² with edf degrees of freedom). With 2000 records the
  // sample variance has a relative standard error of √((2 + 12/edf)/2000) ≤ 3.6 %, and the
  // SP 1065 formula is an approximation good to a few %: tolerance 15 % (> 4σ).
  constexpr int kRecords = 2000;
  constexpr std::int64_t kSamples = 1000;
  constexpr double kEdfTol = 0.15;
  const double N = 1.0, dt_s = 1.0;
  const std::vector<std::int64_t> m = {1, 10, 50};
  std::vector<double> sum(m.size(), 0.0), sum2(m.size(), 0.0);
  RandomStream rng = stream(StreamSource::gyro_noise, 1);
  std::vector<double> x(kSamples);
  for (int r = 0; r < kRecords; ++r) {
    std::fill(x.begin(), x.end(), 0.0);
    add_white_rate(x, N, dt_s, rng);
    const AllanCurve c = overlapping_adev_at(x, dt_s, m);
    for (std::size_t i = 0; i < m.size(); ++i) {
      const double ratio = c.adev[i] * c.adev[i] * c.tau_s[i] / (N * N);
      sum[i] += ratio;
      sum2[i] += ratio * ratio;
    }
  }
  for (std::size_t i = 0; i < m.size(); ++i) {
    const double mean = sum[i] / kRecords;
    const double var = (sum2[i] - kRecords * mean * mean) / (kRecords - 1);
    const double edf = overlapping_avar_edf(AllanNoise::white_rate, kSamples, m[i]);
    EXPECT_NEAR(mean, 1.0, 5.0 * std::sqrt(2.0 / edf / kRecords)) << "unbiased, m = " << m[i];
    EXPECT_NEAR(var / (2.0 / edf), 1.0, kEdfTol) << "m = " << m[i] << ", edf = " << edf;
    std::printf("[ figures  ] edf white m=%lld: formula %.1f, Monte Carlo %.1f\n",
                static_cast<long long>(m[i]), edf, 2.0 / var);
  }
}

TEST(AllanEdf, ApproximationsAreOrderedAndNearNOverM) {
  // For m ≪ N: white ≈ 1.5 N/m > flicker ≈ 1.25 N/m > random walk ≈ N/m.
  const std::int64_t n = 1'000'000, m = 100;
  const double w = overlapping_avar_edf(AllanNoise::white_rate, n, m);
  const double fl = overlapping_avar_edf(AllanNoise::flicker_rate, n, m);
  const double rw = overlapping_avar_edf(AllanNoise::random_walk_rate, n, m);
  constexpr double kAsymptoteTol = 0.01;  // the finite-N terms are O(m/N)
  EXPECT_NEAR(w / (1.5 * n / m), 1.0, kAsymptoteTol);
  EXPECT_NEAR(fl / (1.25 * n / m), 1.0, kAsymptoteTol);
  EXPECT_NEAR(rw / (1.0 * n / m), 1.0, kAsymptoteTol);
  EXPECT_GT(overlapping_avar_edf(AllanNoise::flicker_rate, n, 1), 0.0);
}

// ---------------------------------------------------------------------------------------
// Rate random walk

TEST(AllanRateRandomWalk, SlopeIsPlusHalfAndFitsKWithinFivePercent) {
  // GIVEN 10⁶ samples at 100 Hz of a rate random walk K = 1e-5 rad/s/√s
  const double K = 1e-5, dt_s = 0.01;
  std::vector<double> x(1'000'000, 0.0);
  RandomStream rng = stream(StreamSource::gyro_rate_random_walk);
  add_rate_random_walk(x, K, dt_s, rng);
  const AllanCurve c = overlapping_adev(x, dt_s);
  const AllanFit f = fit_allan_coefficients(c);
  // THEN the least-squares log-log slope over the points with ≥ 100 clusters is +½
  // (over 40 seeds 0.477–0.511, σ ≈ 0.008; tolerance 0.05, far from white 0 or −½)
  constexpr double kSlopeTol = 0.05;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (std::size_t i = 0; i < c.tau_s.size(); ++i) {
    if (c.independent_clusters(i) < 100) continue;
    const double lx = std::log(c.tau_s[i]), ly = std::log(c.adev[i]);
    sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly, ++n;
    // AND each of them is within ~5σ of K·√(τ/3)
    EXPECT_NEAR(c.adev[i] / (K * std::sqrt(c.tau_s[i] / 3.0)), 1.0, relative_bound(c, i))
        << "tau = " << c.tau_s[i];
  }
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  EXPECT_NEAR(slope, 0.5, kSlopeTol);
  // AND K is within 5 % (over 40 seeds K/K0 was 0.998–1.002)
  constexpr double kKTol = 0.05;
  ASSERT_TRUE(f.K_region.found);
  EXPECT_NEAR(f.K / K, 1.0, kKTol);
  // AND there is no white-noise region
  EXPECT_FALSE(f.N_region.found);
  EXPECT_TRUE(std::isnan(f.N));
  std::printf("[ figures  ] rrw: K/K0 = %.5f over tau %.3g..%.3g s; slope %.4f\n", f.K / K,
              f.K_region.tau_min_s, f.K_region.tau_max_s, slope);
}

TEST(AllanWhitePlusRateRandomWalk, FitsBothAndFindsNoFloor) {
  // GIVEN white noise N = 1e-3 rad/√s plus a rate random walk K = 1.7e-3 rad/s/√s: the two
  // cross at τ = √3·N/K ≈ 1 s, with no flicker floor between them (10⁶ samples at 100 Hz).
  const double N = 1e-3, K = 1.7e-3, dt_s = 0.01;
  std::vector<double> x(1'000'000, 0.0);
  RandomStream white = stream(StreamSource::gyro_noise, 2);
  RandomStream rrw = stream(StreamSource::gyro_rate_random_walk, 2);
  add_white_rate(x, N, dt_s, white);
  add_rate_random_walk(x, K, dt_s, rrw);
  const AllanFit f = fit_allan_coefficients(overlapping_adev(x, dt_s));
  ASSERT_TRUE(f.N_region.found);
  ASSERT_TRUE(f.K_region.found);
  // THEN N is within 1 % and K within 10 %: each region admits up to 20 % of the other
  // term's variance (slope window ±0.1), and the +½ region's points have ≤ 3000 clusters.
  // Over 40 seeds N/N0 was 1.000–1.004 and K/K0 0.956–1.059.
  constexpr double kNTol = 0.01, kKTol = 0.10;
  EXPECT_NEAR(f.N / N, 1.0, kNTol);
  EXPECT_NEAR(f.K / K, 1.0, kKTol);
  EXPECT_LT(f.N_region.tau_max_s, f.K_region.tau_min_s);
  // AND with both terms removed, little of the minimum is left as a floor: either nothing
  // (upper_bound) or a residue of a few % of σ² near the crossing, B/B_raw ~ √(few %) — over
  // 40 seeds at most 0.19.
  constexpr double kResidueFraction = 0.4;
  if (f.B_source != BiasInstabilitySource::upper_bound) {
    EXPECT_LT(f.B, kResidueFraction * f.B_raw);
  }
  std::printf("[ figures  ] white+rrw: N/N0 = %.4f, K/K0 = %.4f, B/B_raw = %.3f (source %d)\n",
              f.N / N, f.K / K, f.B / f.B_raw, static_cast<int>(f.B_source));
}

// ---------------------------------------------------------------------------------------
// First-order Gauss–Markov rate

TEST(AllanGaussMarkov, AnalyticPeakIs0617SigmaAt189Tc) {
  // The GRADES.md §4 formula itself: σ(τ)/σ_b peaks at 0.617 for τ/T_c = 1.89.
  double best = 0.0, best_x = 0.0;
  for (double x = 1.0; x <= 3.0; x += 1e-4) {
    const double s = std::sqrt(gauss_markov_avar(1.0, 1.0, x));
    if (s > best) best = s, best_x = x;
  }
  constexpr double kQuotedDigitsTol = 5e-4;  // 0.617 and 1.89 are quoted to 3 digits
  EXPECT_NEAR(best, 0.617, kQuotedDigitsTol);
  EXPECT_NEAR(best_x, 1.89, 1e-2 * 1.89 / 2);
  // Short and long τ limits: a rate random walk K = σ_b·√(2/T_c), σ = σ_b·√(2τ/(3T_c)), and
  // white-like σ_b·√(2T_c/τ); the next terms are O(τ/T_c) and O(T_c/τ).
  constexpr double kLimitTol = 1e-3;
  EXPECT_NEAR(std::sqrt(gauss_markov_avar(1.0, 1.0, 1e-3)) / std::sqrt(2e-3 / 3.0), 1.0, kLimitTol);
  EXPECT_NEAR(std::sqrt(gauss_markov_avar(1.0, 1.0, 1e4)) / std::sqrt(2.0 / 1e4), 1.0, kLimitTol);
}

TEST(AllanGaussMarkov, CurveMatchesAnalyticFormulaAndPeaksAt0617SigmaAt189Tc) {
  // GIVEN a Gauss–Markov rate σ_b = 1e-4 rad/s, T_c = 1 s, 4·10⁶ samples at 100 Hz (4·10⁴ T_c)
  const double sigma_b = 1e-4, T_c = 1.0, dt_s = 0.01;
  std::vector<double> x(4'000'000, 0.0);
  RandomStream rng = stream(StreamSource::gyro_bias_instability);
  add_gauss_markov_rate(x, sigma_b, T_c, dt_s, rng);
  // THEN every point with ≥ 100 clusters is within ~5σ of the analytic curve
  const AllanCurve c = overlapping_adev(x, dt_s);
  int checked = 0;
  for (std::size_t i = 0; i < c.tau_s.size(); ++i) {
    if (c.independent_clusters(i) < 100) continue;
    const double expected = std::sqrt(gauss_markov_avar(sigma_b, T_c, c.tau_s[i]));
    EXPECT_NEAR(c.adev[i] / expected, 1.0, relative_bound(c, i)) << "tau = " << c.tau_s[i];
    ++checked;
  }
  EXPECT_GE(checked, 40);  // τ from 0.01 s to 400 s
  // AND the peak, located by a parabola in (ln τ, ln σ) through the points within ±0.3
  // decade of the largest one on a 2 % grid, is 0.617σ_b at 1.89 T_c within 5 %. (Over 40
  // seeds the peak was 0.607–0.624 σ_b at 1.82–1.93 T_c.)
  std::vector<std::int64_t> fine;
  for (double m = 100.0; m <= 400.0; m *= 1.02) {
    const auto mi = static_cast<std::int64_t>(std::llround(m));
    if (fine.empty() || mi > fine.back()) fine.push_back(mi);
  }
  const AllanCurve p = overlapping_adev_at(x, dt_s, fine);
  const auto i_max = static_cast<std::size_t>(
      std::max_element(p.adev.begin(), p.adev.end()) - p.adev.begin());
  const double x0 = std::log(p.tau_s[i_max]);
  // Least squares y = a + b·u + c·u², u = ln τ − x0, via the 3×3 normal equations.
  double S[5] = {0, 0, 0, 0, 0}, Y[3] = {0, 0, 0};
  for (std::size_t i = 0; i < p.tau_s.size(); ++i) {
    const double u = std::log(p.tau_s[i]) - x0;
    if (std::abs(u) > 0.3 * std::numbers::ln10) continue;
    const double y = std::log(p.adev[i]);
    double pw = 1.0;
    for (int k = 0; k < 5; ++k, pw *= u) {
      S[k] += pw;
      if (k < 3) Y[k] += pw * y;
    }
  }
  double A[3][4] = {{S[0], S[1], S[2], Y[0]}, {S[1], S[2], S[3], Y[1]}, {S[2], S[3], S[4], Y[2]}};
  for (int i = 0; i < 3; ++i) {
    for (int j = i + 1; j < 3; ++j) {
      const double r = A[j][i] / A[i][i];
      for (int k = 0; k < 4; ++k) A[j][k] -= r * A[i][k];
    }
  }
  double coef[3];
  for (int i = 2; i >= 0; --i) {
    double v = A[i][3];
    for (int k = i + 1; k < 3; ++k) v -= A[i][k] * coef[k];
    coef[i] = v / A[i][i];
  }
  ASSERT_LT(coef[2], 0.0) << "the curve is not concave around its largest point";
  const double u_peak = -coef[1] / (2.0 * coef[2]);
  const double tau_peak = std::exp(x0 + u_peak);
  const double adev_peak = std::exp(coef[0] + coef[1] * u_peak + coef[2] * u_peak * u_peak);
  constexpr double kPeakTol = 0.05;
  EXPECT_NEAR(adev_peak / (0.617 * sigma_b), 1.0, kPeakTol);
  EXPECT_NEAR(tau_peak / (1.89 * T_c), 1.0, kPeakTol);
  std::printf("[ figures  ] Gauss-Markov peak: %.4f sigma_b at %.3f T_c\n", adev_peak / sigma_b,
              tau_peak / T_c);
}

// ---------------------------------------------------------------------------------------
// Flicker (bias instability) floor

/// Gauss–Markov processes approximating flicker rate noise of coefficient B: correlation
/// times T_0·r^i, each of variance B²·ln(r)/π. With one-sided PSD 4σ²T/(1 + (2πfT)²) each,
/// the sum over ln T spaced by ln r is ≈ (4σ²/ln r)∫dT/(1 + (2πfT)²) = B²/(π f) one-sided,
/// i.e. IEEE 952's two-sided B²/(2π f), between the band edges 1/(2π T_max) and 1/(2π T_0).
struct FlickerBand {
  double B;
  double T0_s;
  double ratio;
  int count;
  double sigma_i() const { return B * std::sqrt(std::log(ratio) / std::numbers::pi); }
  double T_s(int i) const { return T0_s * std::pow(ratio, i); }
  double avar(double tau_s) const {
    double v = 0.0;
    for (int i = 0; i < count; ++i) v += gauss_markov_avar(sigma_i(), T_s(i), tau_s);
    return v;
  }
};

// A mems_adis16488a-like gyro (GRADES.md §3): ARW 0.26 °/√h = 7.56e-5 rad/√s, floor
// σ_min = 5.1 °/h = 2.47e-5 rad/s, so B = σ_min/0.664 = 3.72e-5 rad/s. The band spans
// T_c = 0.01 s … 10⁵ s (r = √10, 15 processes), beyond both ends of a 2 h record.
constexpr double kAdisN = 7.56e-5;
constexpr FlickerBand kAdisBand{3.72e-5, 0.01, 3.1622776601683795, 15};

TEST(AllanFlickerFloor, GaussMarkovSumIsFlatAt0664BInsideTheBand) {
  // The construction itself: from 100 T_0 to T_max/100 the sum's ADEV is 0.664·B within 1 %
  // (the ripple of the r = √10 spacing is < 0.1 %; one decade inside an edge costs ~4 %, two
  // decades < 0.5 %).
  constexpr double kBandFlatTol = 0.01;
  for (double tau = 1.0; tau <= 1e3; tau *= 1.25) {
    EXPECT_NEAR(std::sqrt(kAdisBand.avar(tau)) / (kFlickerFloorFactor * kAdisBand.B), 1.0,
                kBandFlatTol)
        << "tau = " << tau;
  }
}

TEST(AllanFlickerFloor, TwoHourRecordAt100HzFitsBWithinFifteenPercent) {
  // GIVEN 2 h at 100 Hz of white noise plus the flicker band (the `navmc imu allan` use)
  const auto t0 = std::chrono::steady_clock::now();
  const double dt_s = 0.01;
  std::vector<double> x(720'000, 0.0);
  RandomStream white = stream(StreamSource::gyro_noise, 3);
  add_white_rate(x, kAdisN, dt_s, white);
  for (int i = 0; i < kAdisBand.count; ++i) {
    RandomStream gm = stream(StreamSource::gyro_bias_instability, static_cast<std::uint32_t>(i));
    add_gauss_markov_rate(x, kAdisBand.sigma_i(), kAdisBand.T_s(i), dt_s, gm);
  }
  const AllanCurve c = overlapping_adev(x, dt_s);
  const AllanFit f = fit_allan_coefficients(c);
  // THEN the curve matches N²/τ + the band's Allan variance within ~5σ at ≥ 100 clusters
  for (std::size_t i = 0; i < c.tau_s.size(); ++i) {
    if (c.independent_clusters(i) < 100) continue;
    const double expected = std::sqrt(kAdisN * kAdisN / c.tau_s[i] + kAdisBand.avar(c.tau_s[i]));
    EXPECT_NEAR(c.adev[i] / expected, 1.0, relative_bound(c, i)) << "tau = " << c.tau_s[i];
  }
  // AND B (the floor-region reading) is within 15 %: over 40 seeds it was 0.89–1.06 B
  // (σ ≈ 4 %), while the minimum-based reading was 0.48–1.09 B, median 0.91 B (the lowest of
  // noisy points is biased low). N/N0 was 1.002–1.005 (flicker inside the −½ region).
  constexpr double kBTol = 0.15;
  constexpr double kNTol = 0.01;
  ASSERT_EQ(f.B_source, BiasInstabilitySource::floor_region);
  EXPECT_NEAR(f.B / kAdisBand.B, 1.0, kBTol);
  ASSERT_TRUE(f.N_region.found);
  EXPECT_NEAR(f.N / kAdisN, 1.0, kNTol);
  EXPECT_FALSE(f.K_region.found);
  // The floor region follows the white-noise region and the readings are ordered.
  EXPECT_GT(f.B_region.tau_min_s, f.N_region.tau_max_s);
  EXPECT_GE(f.B_raw, f.B_min_corrected);
  // The minimum-based reading is available too (IEEE method), asked for explicitly.
  AllanFitOptions minimum;
  minimum.b_method = BiasInstabilityMethod::minimum;
  const AllanFit fm = fit_allan_coefficients(c, minimum);
  EXPECT_EQ(fm.B_source, BiasInstabilitySource::corrected_minimum);
  EXPECT_EQ(fm.B, f.B_min_corrected);
  std::printf("[ figures  ] flicker 2 h: B/B0 = %.4f (floor %.3g..%.3g s, %d pts), "
              "min-corrected %.4f, raw %.4f at tau %.0f s; N/N0 = %.4f; %.2f s\n",
              f.B / kAdisBand.B, f.B_region.tau_min_s, f.B_region.tau_max_s, f.B_region.points,
              f.B_min_corrected / kAdisBand.B, f.B_raw / kAdisBand.B, f.tau_B_s, f.N / kAdisN,
              seconds_since(t0));
}

// ---------------------------------------------------------------------------------------
// Bad inputs

TEST(AllanBadInput, ThrowsConfigErrorNamingTheArgument) {
  const std::vector<double> x(100, 0.1);
  EXPECT_EQ(expect_config_error([&] { overlapping_adev(x, 0.0); }).field(), "dt_s");
  EXPECT_EQ(expect_config_error([&] { overlapping_adev(x, -0.01); }).field(), "dt_s");
  EXPECT_EQ(expect_config_error([&] { overlapping_adev(x, kNaN); }).field(), "dt_s");
  EXPECT_EQ(expect_config_error([&] { overlapping_adev(x, kInf); }).field(), "dt_s");
  const std::vector<double> two = {1.0, 2.0};
  EXPECT_EQ(expect_config_error([&] { overlapping_adev(two, 0.01); }).field(), "increments.size()");
  std::vector<double> bad = x;
  bad[5] = kNaN;
  const ConfigError e = expect_config_error([&] { overlapping_adev(bad, 0.01); });
  EXPECT_EQ(e.field(), "increments[5]");
  EXPECT_EQ(e.value(), "nan");
  bad[5] = -kInf;
  EXPECT_EQ(expect_config_error([&] { overlapping_adev(bad, 0.01); }).field(), "increments[5]");
  EXPECT_EQ(expect_config_error([&] { overlapping_adev(x, 0.01, 0); }).field(), "points_per_decade");
  EXPECT_EQ(expect_config_error([&] { log_spaced_cluster_sizes(2, 10); }).field(), "num_samples");

  const std::vector<std::int64_t> too_big = {1, 50};  // m_max = ⌊99/2⌋ = 49
  EXPECT_EQ(expect_config_error([&] { overlapping_adev_at(x, 0.01, too_big); }).field(),
            "cluster_sizes[1]");
  const std::vector<std::int64_t> unsorted = {4, 2};
  EXPECT_EQ(expect_config_error([&] { overlapping_adev_at(x, 0.01, unsorted); }).field(),
            "cluster_sizes[1]");
  const std::vector<std::int64_t> zero = {0};
  EXPECT_EQ(expect_config_error([&] { overlapping_adev_at(x, 0.01, zero); }).field(),
            "cluster_sizes[0]");

  EXPECT_EQ(expect_config_error([] { overlapping_avar_edf(AllanNoise::white_rate, 3, 1); }).field(),
            "num_samples");
  EXPECT_EQ(expect_config_error([] { overlapping_avar_edf(AllanNoise::white_rate, 100, 50); }).field(),
            "m");
}

TEST(AllanBadInput, FitRejectsInvalidOptionsAndInconsistentCurves) {
  std::vector<double> x(1000, 0.0);
  RandomStream rng = stream(StreamSource::gyro_noise, 4);
  add_white_rate(x, 1.0, 1.0, rng);
  const AllanCurve good = overlapping_adev(x, 1.0);
  auto field_of = [&](const AllanFitOptions& o) {
    return expect_config_error([&] { fit_allan_coefficients(good, o); }).field();
  };
  AllanFitOptions o;
  o.slope_tolerance = 0.0;
  EXPECT_EQ(field_of(o), "slope_tolerance");
  o.slope_tolerance = 0.25;
  EXPECT_EQ(field_of(o), "slope_tolerance");
  o = {};
  o.min_independent_clusters = 1;
  EXPECT_EQ(field_of(o), "min_independent_clusters");
  o = {};
  o.slope_half_window_points = 0;
  EXPECT_EQ(field_of(o), "slope_half_window_points");
  o = {};
  o.min_region_points = 0;
  EXPECT_EQ(field_of(o), "min_region_points");

  AllanCurve c = good;
  c.adev.pop_back();
  EXPECT_EQ(expect_config_error([&] { fit_allan_coefficients(c); }).field(), "curve.tau_s.size()");
  c = good;
  c.adev[2] = -1.0;
  EXPECT_EQ(expect_config_error([&] { fit_allan_coefficients(c); }).field(), "curve.adev[2]");
  c = good;
  c.cluster_size[1] = c.cluster_size[0];
  EXPECT_EQ(expect_config_error([&] { fit_allan_coefficients(c); }).field(), "curve.cluster_size[1]");
  c = good;
  c.dt_s = 0.0;
  EXPECT_EQ(expect_config_error([&] { fit_allan_coefficients(c); }).field(), "curve.dt_s");
}

}  // namespace
