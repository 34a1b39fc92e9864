/// @file consistency_stats_test.cpp
/// Tests of analysis/consistency.hpp: NEES (full and per block), the averaged-χ² bounds,
/// convergence times, per-run block error summaries and the campaign accumulators.
///
/// Random data come from navmc::RandomStream with fixed keys: seed 542 (Bar-Shalom, Li &
/// Kirubarajan §5.4.2, where the averaged-NEES test is defined), chosen before any test was
/// run and never changed; each test has its own stream instance. Every statistical bound is
/// stated at its assertion with N and the standard error it is built on. Bounds are ~4–5σ,
/// so a correct implementation fails with probability ≲ 1e-4 per test, while the errors they
/// guard against (a wrong inverse, a missing 1/N, bounds of the wrong χ² order, a statistic
/// scaled by 1.5) move the figure by tens of standard errors.

#include "analysis/consistency.hpp"

#include <gtest/gtest.h>

#include <boost/math/distributions/chi_squared.hpp>

#include <Eigen/Eigenvalues>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <vector>

#include "core/error.hpp"
#include "core/random.hpp"
#include "test_support.hpp"

namespace {

using navmc::ConfigError;
using navmc::RandomStream;
using navmc::StreamKey;
using navmc::StreamSource;
using navmc::test::expect_config_error;
using namespace navmc::analysis;
using navmc::kInsErrorStates;

// The inertial error layout these tests exercise (the analysis takes any layout).
using ErrorStateVec = Eigen::Matrix<double, kInsErrorStates, 1>;
using ErrorStateMat = Eigen::Matrix<double, kInsErrorStates, kInsErrorStates>;
const navmc::StateLayout& kLayout = navmc::ins_error_layout();
const int kNumBlocks = kLayout.num_blocks();
const char* block_name(int b) { return kLayout.block(b).name.c_str(); }
std::vector<double> nees_blocks(const ErrorStateVec& e, const ErrorStateMat& P) {
  std::vector<double> out(static_cast<std::size_t>(kNumBlocks));
  navmc::analysis::nees_blocks(e, P, kLayout, out);
  return out;
}
std::vector<BlockErrorStats> block_error_stats_all(const Eigen::MatrixXd& errors) {
  return navmc::analysis::block_error_stats_all(errors, kLayout);
}

constexpr std::uint64_t kSeed = 542;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Bound on a sample mean of many independent draws, in standard errors (false-failure
/// probability 5.7e-7 per comparison).
constexpr double kMeanBoundSe = 5.0;
/// Hand-computed values in exact or near-exact arithmetic: a few ulp of the operands.
constexpr double kHandTol = 1e-12;

RandomStream stream(std::uint32_t instance, std::uint64_t run = 0) {
  return RandomStream(StreamKey{kSeed, run, StreamSource::filter_init, instance});
}

// ---------------------------------------------------------------------------------------
// NEES

TEST(Nees, KnownVectorAndMatrixGiveHandValue) {
  // GIVEN e = (1, 2), P = [[2, 1], [1, 2]], P⁻¹ = (1/3)[[2, −1], [−1, 2]]
  // THEN eᵀP⁻¹e = (1/3)(2 − 4 + 8) = 2
  const Eigen::Vector2d e(1.0, 2.0);
  Eigen::Matrix2d P;
  P << 2.0, 1.0, 1.0, 2.0;
  EXPECT_NEAR(nees<2>(e, P), 2.0, kHandTol);
  // AND a diagonal 3×3: 1/1 + 4/4 + 9/9 = 3
  const Eigen::Vector3d e3(1.0, -2.0, 3.0);
  const Eigen::Matrix3d P3 = Eigen::Vector3d(1.0, 4.0, 9.0).asDiagonal();
  EXPECT_NEAR(nees<3>(e3, P3), 3.0, kHandTol);
  // AND a zero error gives zero
  EXPECT_EQ(nees<3>(Eigen::Vector3d::Zero(), P3), 0.0);
}

TEST(Nees, NotPositiveDefiniteThrows) {
  Eigen::Matrix2d indefinite;
  indefinite << 1.0, 2.0, 2.0, 1.0;  // eigenvalues −1 and 3
  const Eigen::Vector2d e(1.0, 1.0);
  EXPECT_THROW(nees<2>(e, indefinite), std::domain_error);
  EXPECT_THROW(nees<2>(e, Eigen::Matrix2d::Zero()), std::domain_error);
  Eigen::Matrix2d with_nan = Eigen::Matrix2d::Identity();
  with_nan(1, 1) = kNaN;
  EXPECT_THROW(nees<2>(e, with_nan), std::domain_error);
  EXPECT_THROW(nees<2>(Eigen::Vector2d(kNaN, 0.0), Eigen::Matrix2d::Identity()), std::domain_error);
}

TEST(NeesBlocks, UsesOnlyEachDiagonalBlock) {
  // GIVEN a 21-state P, block-diagonal with block b = (b + 1)² I, plus a cross-block
  // covariance between pos and vel that the full NEES sees and the block NEES must not
  ErrorStateMat P = ErrorStateMat::Zero();
  ErrorStateVec e;
  for (int b = 0; b < kNumBlocks; ++b) {
    const double s = b + 1.0;
    P.block<3, 3>(3 * b, 3 * b) = s * s * Eigen::Matrix3d::Identity();
    e.segment<3>(3 * b) = Eigen::Vector3d(s, 0.0, 0.0) * (b % 2 == 0 ? 1.0 : 2.0);
  }
  // THEN block b's NEES is (e_b,x / s)² = 1 for even b and 4 for odd b
  const auto nb = nees_blocks(e, P);
  for (int b = 0; b < kNumBlocks; ++b) EXPECT_NEAR(nb[b], b % 2 == 0 ? 1.0 : 4.0, kHandTol) << block_name(b);
  // AND the full NEES of the block-diagonal P is their sum
  EXPECT_NEAR(nees<kInsErrorStates>(e, P), 4 * 1.0 + 3 * 4.0, kHandTol);
  // WHEN pos_x and vel_x are correlated (ρ = 0.5)
  P(0, 3) = P(3, 0) = 0.5 * 1.0 * 2.0;
  const auto nb2 = nees_blocks(e, P);
  for (int b = 0; b < kNumBlocks; ++b) EXPECT_EQ(nb2[b], nb[b]) << block_name(b);
  // THEN the full NEES changes: the (pos_x, vel_x) pair (1, 4) with σ (1, 2), ρ = 0.5 gives
  // (z₁² − 2ρ z₁ z₂ + z₂²)/(1 − ρ²) with z = (1, 2): (1 − 2 + 4)/0.75 = 4, instead of 1 + 4 = 5
  EXPECT_NEAR(nees<kInsErrorStates>(e, P), 16.0 - 5.0 + 4.0, kHandTol);
  // AND a block that is not positive definite is named
  P(20, 20) = -1.0;
  try {
    nees_blocks(e, P);
    ADD_FAILURE() << "did not throw";
  } catch (const std::domain_error& err) {
    EXPECT_NE(std::string(err.what()).find("s_g"), std::string::npos) << err.what();
  }
}

TEST(Nees, GaussianErrorsHaveChiSquareMeanOverBadlyScaledCovariance) {
  // GIVEN a random SPD P0 = A Aᵀ/21 + ½ I (A of standard normals), scaled per block to the
  // units of the 21-state layout (σ from metres to 1e-5 rad/s), P = S P0 S, and 10⁵ draws
  // e = S V √D z with P0 = V D Vᵀ (an eigen-decomposition: a different factorization from
  // the Cholesky inside nees(), so the test checks the solve and not an identity)
  constexpr int kDraws = 100'000;
  RandomStream rs = stream(1);
  Eigen::Matrix<double, 21, 21> A;
  for (int i = 0; i < 21; ++i)
    for (int j = 0; j < 21; ++j) A(i, j) = rs.normal();
  const ErrorStateMat P0 = A * A.transpose() / 21.0 + 0.5 * ErrorStateMat::Identity();
  const std::vector<double> block_scale = {3.0, 0.1, 1e-3, 1e-3, 1e-5, 1e-4, 1e-5};  // one per block
  ASSERT_EQ(block_scale.size(), static_cast<std::size_t>(kNumBlocks));
  ErrorStateVec s;
  for (int b = 0; b < kNumBlocks; ++b) s.segment<3>(3 * b).setConstant(block_scale[b]);
  const ErrorStateMat P = s.asDiagonal() * P0 * s.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<ErrorStateMat> eig(P0);
  const ErrorStateMat root = s.asDiagonal() * eig.eigenvectors() * eig.eigenvalues().cwiseSqrt().asDiagonal();

  double sum_full = 0.0, sum_inflated = 0.0;
  std::vector<double> sum_block(static_cast<std::size_t>(kNumBlocks));
  for (int n = 0; n < kDraws; ++n) {
    ErrorStateVec z;
    for (int i = 0; i < 21; ++i) z(i) = rs.normal();
    const ErrorStateVec e = root * z;
    sum_full += nees<kInsErrorStates>(e, P);
    sum_inflated += nees<kInsErrorStates>(ErrorStateVec(1.1 * e), P);
    const auto nb = nees_blocks(e, P);
    for (int b = 0; b < kNumBlocks; ++b) sum_block[b] += nb[b];
  }
  // THEN the mean full NEES is 21 within 5 standard errors, SE = √(2·21/10⁵) = 0.0205
  const double se_full = std::sqrt(2.0 * 21 / kDraws);
  const double mean_full = sum_full / kDraws;
  std::printf("mean NEES %.4f (dof 21, SE %.4f)\n", mean_full, se_full);
  EXPECT_NEAR(mean_full, 21.0, kMeanBoundSe * se_full);
  // AND each block's mean is 3 within 5 SE, SE = √(6/10⁵) = 0.0077
  const double se_block = std::sqrt(2.0 * 3 / kDraws);
  for (int b = 0; b < kNumBlocks; ++b) {
    const double m = sum_block[b] / kDraws;
    std::printf("  block %s mean NEES %.4f (dof 3, SE %.4f)\n", block_name(b), m, se_block);
    EXPECT_NEAR(m, 3.0, kMeanBoundSe * se_block) << block_name(b);
  }
  // AND errors 10 % larger than P says (mean 21·1.21 = 25.4, ~215 SE away) are detected
  EXPECT_GT(sum_inflated / kDraws, 21.0 + kMeanBoundSe * se_full);
}

// ---------------------------------------------------------------------------------------
// Averaged χ² bounds, Eq. (2)

TEST(AverageChi2Bounds, MatchesBoostQuantilesDirectly) {
  for (int dof : {1, 3, 6, 21}) {
    for (std::int64_t runs : {1, 7, 100, 100'000}) {
      for (double p : {0.95, 0.99, 0.999}) {
        const boost::math::chi_squared chi(static_cast<double>(dof * runs));
        const auto b = average_chi2_bounds(dof, runs, p);
        EXPECT_EQ(b.lo, boost::math::quantile(chi, (1 - p) / 2) / static_cast<double>(runs));
        EXPECT_EQ(b.hi, boost::math::quantile(chi, (1 + p) / 2) / static_cast<double>(runs));
        EXPECT_LT(b.lo, dof);
        EXPECT_GT(b.hi, dof);
      }
    }
  }
}

TEST(AverageChi2Bounds, KnownValues) {
  // χ² table values (Abramowitz & Stegun Table 26.8): χ²(1) 2.5 % = 0.000982, 97.5 % = 5.024;
  // χ²(10) 2.5 % = 3.247, 97.5 % = 20.483 (dof 1 and 5 runs of dof 2 are both χ²(10)/runs).
  constexpr double kTableTol = 1e-3;  // the tables' last printed digit
  auto b = average_chi2_bounds(1, 1);
  EXPECT_NEAR(b.lo, 0.000982, 1e-6);
  EXPECT_NEAR(b.hi, 5.024, kTableTol);
  b = average_chi2_bounds(2, 5);
  EXPECT_NEAR(b.lo * 5, 3.247, kTableTol);
  EXPECT_NEAR(b.hi * 5, 20.483, kTableTol);
  // dof 3, 100 runs: χ²(300) by the Wilson–Hilferty approximation
  // 300·(1 − 2/2700 ± 1.96·√(2/2700))³ → 253.9 and 349.9, i.e. 2.539..3.499 per run
  // (WH is accurate to ~0.1 at 300 dof, hence 2e-3 after dividing by 100)
  b = average_chi2_bounds(3, 100);
  std::printf("dof 3, 100 runs, 95 %%: %.4f .. %.4f\n", b.lo, b.hi);
  EXPECT_NEAR(b.lo, 2.539, 2e-3);
  EXPECT_NEAR(b.hi, 3.499, 2e-3);
}

TEST(AverageChi2Bounds, InvalidArgumentsAreNamed) {
  EXPECT_EQ(expect_config_error([] { average_chi2_bounds(0, 10); }).field(), "dof");
  EXPECT_EQ(expect_config_error([] { average_chi2_bounds(3, 0); }).field(), "runs");
  EXPECT_EQ(expect_config_error([] { average_chi2_bounds(3, 10, 0.0); }).field(), "probability");
  EXPECT_EQ(expect_config_error([] { average_chi2_bounds(3, 10, 1.0); }).field(), "probability");
  EXPECT_EQ(expect_config_error([] { average_chi2_bounds(3, 10, kNaN); }).field(), "probability");
}

// ---------------------------------------------------------------------------------------
// EpochAccumulator

/// χ²(dof) draws: sums of dof squared standard normals.
double chi2_draw(RandomStream& rs, int dof) {
  double s = 0.0;
  for (int i = 0; i < dof; ++i) {
    const double z = rs.normal();
    s += z * z;
  }
  return s;
}

TEST(EpochAccumulator, ConsistentDataInsideAt95PercentAndScaledDataDetected) {
  // GIVEN 100 runs × 500 independent epochs of χ²(3) values (each run its own stream)
  constexpr int kRuns = 100, kEpochs = 500, kDof = 3;
  EpochAccumulator consistent(kEpochs), too_large(kEpochs), too_small(kEpochs);
  std::vector<double> v(kEpochs);
  for (int r = 0; r < kRuns; ++r) {
    RandomStream rs = stream(2, r);
    for (double& x : v) x = chi2_draw(rs, kDof);
    consistent.add_run(r, v);
    for (int k = 0; k < kEpochs; ++k) {
      too_large.add(r, k, 1.5 * v[k]);
      too_small.add(r, k, v[k] / 1.5);
    }
  }
  const EpochChi2Stats s = consistent.finalize(kDof, 0.95);
  // THEN every epoch has N = 100 and the Eq. (2) bounds for 100 runs
  const auto b = average_chi2_bounds(kDof, kRuns, 0.95);
  for (int k = 0; k < kEpochs; ++k) {
    ASSERT_EQ(s.runs[k], kRuns);
    ASSERT_EQ(s.lo[k], b.lo);
    ASSERT_EQ(s.hi[k], b.hi);
  }
  EXPECT_EQ(s.epochs_with_data, kEpochs);
  // AND the fraction inside is 0.95 within 4σ of a binomial over 500 independent epochs,
  // σ = √(0.95·0.05/500) = 0.0097, i.e. within [0.911, 0.989]
  const double sigma_fraction = std::sqrt(0.95 * 0.05 / kEpochs);
  std::printf("fraction inside: consistent %.3f (σ %.4f), ×1.5 %.3f, ÷1.5 %.3f\n", s.fraction_inside,
              sigma_fraction, too_large.finalize(kDof).fraction_inside, too_small.finalize(kDof).fraction_inside);
  EXPECT_NEAR(s.fraction_inside, 0.95, 4.0 * sigma_fraction);
  // AND statistics scaled by 1.5 (average 4.5 vs upper bound 3.50: inside with probability
  // P(χ²(300) < 233) ≈ 0.003) or by 1/1.5 (average 2.0 vs lower bound 2.54: P ≈ 0.001) are
  // far from the 0.9 a campaign would accept; 0.05 is 25 epochs against ~1 expected
  EXPECT_LT(too_large.finalize(kDof).fraction_inside, 0.05);
  EXPECT_LT(too_small.finalize(kDof).fraction_inside, 0.05);
}

TEST(EpochAccumulator, RunsEndingEarlyContributeOnlyToTheirEpochs) {
  // GIVEN 12 epochs and 10 runs, run r recording epochs 0..r with value r + k
  constexpr int kEpochs = 12, kRuns = 10, kDof = 3;
  EpochAccumulator acc(kEpochs);
  for (int r = 0; r < kRuns; ++r) {
    std::vector<double> v;
    for (int k = 0; k <= r; ++k) v.push_back(r + k);
    acc.add_run(r, v);
  }
  const EpochChi2Stats s = acc.finalize(kDof, 0.95);
  int inside = 0;
  for (int k = 0; k < kEpochs; ++k) {
    // THEN N at epoch k is the number of runs with r ≥ k: 10 − k, and 0 beyond epoch 9
    const int n = std::max(kRuns - k, 0);
    EXPECT_EQ(s.runs[k], n) << "epoch " << k;
    EXPECT_EQ(acc.runs_at(k), n);
    if (n == 0) {
      EXPECT_TRUE(std::isnan(s.average[k]) && std::isnan(s.lo[k]) && std::isnan(s.hi[k]));
      EXPECT_EQ(s.inside[k], 0);
      continue;
    }
    // AND the average is the mean of r + k over r = k..9: k + (k + 9)/2
    EXPECT_NEAR(s.average[k], k + (k + 9) / 2.0, kHandTol) << "epoch " << k;
    // AND the bounds are those for that epoch's N
    const auto b = average_chi2_bounds(kDof, n, 0.95);
    EXPECT_EQ(s.lo[k], b.lo);
    EXPECT_EQ(s.hi[k], b.hi);
    EXPECT_EQ(s.inside[k], s.average[k] >= b.lo && s.average[k] <= b.hi);
    inside += s.inside[k];
  }
  // AND the fraction is over the 10 epochs with data
  EXPECT_EQ(s.epochs_with_data, kRuns);
  EXPECT_EQ(s.fraction_inside, inside / 10.0);
  // AND epoch 0 (average 4.5, N = 10, bounds χ²(30)/10 = 1.68..4.70) is inside, epoch 1
  // (average 6, N = 9, upper bound 4.84) is not
  EXPECT_EQ(s.inside[0], 1);
  EXPECT_EQ(s.inside[1], 0);
}

TEST(EpochAccumulator, OrderOfRunsDoesNotChangeTheResult) {
  constexpr int kRuns = 100, kEpochs = 50;
  EpochAccumulator forward(kEpochs), backward(kEpochs);
  std::vector<std::vector<double>> data(kRuns, std::vector<double>(kEpochs));
  for (int r = 0; r < kRuns; ++r) {
    RandomStream rs = stream(3, r);
    for (double& x : data[r]) x = chi2_draw(rs, 6) * std::exp(4.0 * rs.normal());  // wide dynamic range
  }
  for (int r = 0; r < kRuns; ++r) forward.add_run(r, data[r]);
  for (int r = kRuns - 1; r >= 0; --r) backward.add_run(r, data[r]);
  const auto f = forward.finalize(6), b = backward.finalize(6);
  // THEN the averages are bit-identical (exact sums, rounded once), and so are the sums
  for (int k = 0; k < kEpochs; ++k) EXPECT_EQ(f.average[k], b.average[k]) << "epoch " << k;
  EXPECT_EQ(forward.state().words, backward.state().words);
}

TEST(EpochAccumulator, InvalidInputIsNamed) {
  EpochAccumulator acc(5);
  acc.add(7, 2, 1.0);
  EXPECT_EQ(expect_config_error([&] { acc.add(7, 2, 1.0); }).field(), "run");  // same run, same epoch
  EXPECT_EQ(expect_config_error([&] { acc.add(-1, 0, 1.0); }).field(), "run");
  EXPECT_EQ(expect_config_error([&] { acc.add(8, 5, 1.0); }).field(), "epoch_index");
  EXPECT_EQ(expect_config_error([&] { acc.add(8, -1, 1.0); }).field(), "epoch_index");
  EXPECT_EQ(expect_config_error([&] { acc.add(8, 0, -0.5); }).field(), "value");
  EXPECT_EQ(expect_config_error([&] { acc.add(8, 0, kNaN); }).field(), "value");
  const std::vector<double> too_long(6, 1.0);
  EXPECT_EQ(expect_config_error([&] { acc.add_run(9, too_long); }).field(), "values.size()");
  EXPECT_EQ(expect_config_error([&] { acc.finalize(0); }).field(), "dof");
  EXPECT_EQ(expect_config_error([&] { acc.finalize(3, 1.5); }).field(), "probability");
  EXPECT_EQ(expect_config_error([] { EpochAccumulator(-1); }).field(), "epochs");
  // AND the rejected values left the sums untouched
  EXPECT_EQ(acc.runs_at(2), 1);
  EXPECT_EQ(acc.runs_at(0), 0);
  // one epoch with data: value 1 inside the χ²(3) bounds 0.216..9.35
  EXPECT_EQ(acc.finalize(3).epochs_with_data, 1);
  EXPECT_EQ(acc.finalize(3).fraction_inside, 1.0);
  EXPECT_TRUE(std::isnan(EpochAccumulator(4).finalize(3).fraction_inside));  // no data at all
}

// ---------------------------------------------------------------------------------------
// Convergence times

struct Series {
  std::vector<double> t, e, s;
};

/// Times 100, 110, …: distinct from the indices, so a returned index would fail.
Series series(std::vector<double> e, std::vector<double> s) {
  Series x{{}, std::move(e), std::move(s)};
  for (std::size_t k = 0; k < x.e.size(); ++k) x.t.push_back(100.0 + 10.0 * k);
  return x;
}

ConvergenceResult run(const Series& x, double threshold) { return convergence_time(x.t, x.e, x.s, threshold); }

constexpr double kThreshold = 5.0;  // [unit] 3σ and |error| limit of these series

TEST(ConvergenceTime, ConvergesByErrorBeforeCovariance) {
  // 3σ ≤ 5 ⇔ σ ≤ 1.67: from epoch 5 on. |e| ≤ 5 and ≤ 3σ: from epoch 2 on (|e| = 5 ≤ 5 counts).
  const auto x = series({9, 7, -5, 3, 1, 0.5, -0.4, 0.3, 0.2, 0.1}, {10, 8, 6, 4, 2, 1, 1, 1, 1, 1});
  const auto r = run(x, kThreshold);
  EXPECT_TRUE(r.converged_by_covariance);
  EXPECT_EQ(r.by_covariance_s, 150.0);
  EXPECT_TRUE(r.converged_by_error);
  EXPECT_EQ(r.by_error_s, 120.0);
}

TEST(ConvergenceTime, NeverConvergesIsNaNWithFlag) {
  const auto x = series({9, 8, 7, 6, 6, 6}, {10, 10, 10, 10, 10, 10});
  const auto r = run(x, kThreshold);
  EXPECT_FALSE(r.converged_by_covariance);
  EXPECT_TRUE(std::isnan(r.by_covariance_s));
  EXPECT_FALSE(r.converged_by_error);
  EXPECT_TRUE(std::isnan(r.by_error_s));
  // AND an empty series never converges
  const auto empty = run(series({}, {}), kThreshold);
  EXPECT_FALSE(empty.converged_by_covariance || empty.converged_by_error);
  EXPECT_TRUE(std::isnan(empty.by_covariance_s) && std::isnan(empty.by_error_s));
}

TEST(ConvergenceTime, ConvergesDivergesAndReconvergesGivesTheLaterTime) {
  // σ: converged at 0..2, 3σ = 9 at epochs 3..4, converged again from 5; the error jumps out at 6
  const auto x = series({1, 1, 1, 1, 1, 1, 6, 1, 1, 1}, {1, 1, 1, 3, 3, 1, 1, 1, 1, 1});
  const auto r = run(x, kThreshold);
  EXPECT_EQ(r.by_covariance_s, 150.0);
  EXPECT_EQ(r.by_error_s, 170.0);
  // AND a σ that diverges at the last epoch means never by covariance, while by error
  // (|e| = 1 ≤ 5 and ≤ 3σ at every epoch) it holds from the start
  const auto end_diverged = run(series({1, 1, 1, 1}, {1, 1, 1, 3}), kThreshold);
  EXPECT_FALSE(end_diverged.converged_by_covariance);
  EXPECT_TRUE(std::isnan(end_diverged.by_covariance_s));
  EXPECT_TRUE(end_diverged.converged_by_error);
  EXPECT_EQ(end_diverged.by_error_s, 100.0);
  // AND an error that leaves the threshold at the last epoch means never by error
  const auto error_end_diverged = run(series({1, 1, 1, 6}, {1, 1, 1, 3}), kThreshold);
  EXPECT_FALSE(error_end_diverged.converged_by_error);
  EXPECT_TRUE(std::isnan(error_end_diverged.by_error_s));
}

TEST(ConvergenceTime, ErrorOutsideThreeSigmaAtTheEndIsNotConverged) {
  // |e| = 3.5 ≤ threshold 5 but > 3σ = 3 at the last epoch: by error never; by covariance at once
  const auto x = series({0.1, 0.1, 0.1, 3.5}, {1, 1, 1, 1});
  const auto r = run(x, kThreshold);
  EXPECT_TRUE(r.converged_by_covariance);
  EXPECT_EQ(r.by_covariance_s, 100.0);
  EXPECT_FALSE(r.converged_by_error);
  EXPECT_TRUE(std::isnan(r.by_error_s));
  // AND a NaN σ in the middle breaks the run of converged epochs
  const auto gap = run(series({0.1, 0.1, 0.1, 0.1}, {1, kNaN, 1, 1}), kThreshold);
  EXPECT_EQ(gap.by_covariance_s, 120.0);
  EXPECT_EQ(gap.by_error_s, 120.0);
}

TEST(ConvergenceTime, InvalidInputIsNamed) {
  const auto x = series({1, 1, 1}, {1, 1, 1});
  EXPECT_EQ(expect_config_error([&] { run(x, 0.0); }).field(), "threshold");
  EXPECT_EQ(expect_config_error([&] { run(x, kNaN); }).field(), "threshold");
  auto y = x;
  y.e.pop_back();
  EXPECT_EQ(expect_config_error([&] { run(y, 1.0); }).field(), "error.size()");
  y = x;
  y.s.push_back(1.0);
  EXPECT_EQ(expect_config_error([&] { run(y, 1.0); }).field(), "sigma.size()");
  y = x;
  y.t[2] = y.t[1];
  EXPECT_EQ(expect_config_error([&] { run(y, 1.0); }).field(), "t_s[2]");
  y = x;
  y.s[1] = -1.0;
  EXPECT_EQ(expect_config_error([&] { run(y, 1.0); }).field(), "sigma[1]");
}

// ---------------------------------------------------------------------------------------
// Per-run block error summaries

TEST(BlockErrorStats, HandMadeSeries) {
  // GIVEN norms 0, 5 (the 3-4-5 triangle), 1 over three epochs
  Eigen::MatrixXd e(3, 3);
  e << 0, 0, 0,  //
      3, -4, 0,  //
      0, 0, 1;
  const auto s = block_error_stats(e);
  // THEN rms = √((0 + 25 + 1)/3), final = 1, max = 5
  EXPECT_NEAR(s.rms, std::sqrt(26.0 / 3.0), kHandTol);
  EXPECT_EQ(s.final, 1.0);
  EXPECT_EQ(s.max, 5.0);
  // AND the 21-column form gives block b the same figures scaled by (b + 1)
  Eigen::MatrixXd all(3, kInsErrorStates);
  for (int b = 0; b < kNumBlocks; ++b) all.middleCols(3 * b, 3) = (b + 1.0) * e;
  const auto sa = block_error_stats_all(all);
  for (int b = 0; b < kNumBlocks; ++b) {
    EXPECT_NEAR(sa[b].rms, (b + 1) * std::sqrt(26.0 / 3.0), kHandTol) << block_name(b);
    EXPECT_EQ(sa[b].final, b + 1.0) << block_name(b);
    EXPECT_EQ(sa[b].max, 5.0 * (b + 1)) << block_name(b);
  }
  // AND a NaN is not hidden by the max
  e(1, 0) = kNaN;
  EXPECT_TRUE(std::isnan(block_error_stats(e).max));
  EXPECT_EQ(expect_config_error([&] { block_error_stats(Eigen::MatrixXd(0, 3)); }).field(), "errors.rows()");
  EXPECT_EQ(expect_config_error([&] { block_error_stats(Eigen::MatrixXd(2, 4)); }).field(), "errors.cols()");
  EXPECT_EQ(expect_config_error([&] { block_error_stats_all(e); }).field(), "errors.cols()");
}

// ---------------------------------------------------------------------------------------
// ErrorEnvelopeAccumulator

TEST(ErrorEnvelopeAccumulator, RmsOfGaussianErrorsMatchesSigmaAndMeanSigmaIsExact) {
  // GIVEN 2000 runs × 20 epochs × 3 states; run r has σ = base(k, i)·f_r with f_r = 1 (even r)
  // or 1.5 (odd r), base = 0.5 + 0.1 k + i, and error σ·z; every tenth run (r % 10 == 0)
  // ends after epoch 9
  constexpr int kRuns = 2000, kEpochs = 20, kStates = 3, kEarlyEnd = 10;
  const auto base = [](int k, int i) { return 0.5 + 0.1 * k + i; };
  const auto factor = [](int r) { return r % 2 == 0 ? 1.0 : 1.5; };
  const auto ends_early = [](int r) { return r % 10 == 0; };
  ErrorEnvelopeAccumulator acc(kEpochs, kStates);
  for (int r = 0; r < kRuns; ++r) {
    RandomStream rs = stream(4, r);
    const int n = ends_early(r) ? kEarlyEnd : kEpochs;
    Eigen::MatrixXd e(n, kStates), s(n, kStates);
    for (int k = 0; k < n; ++k)
      for (int i = 0; i < kStates; ++i) {
        s(k, i) = base(k, i) * factor(r);
        e(k, i) = s(k, i) * rs.normal();
      }
    acc.add_run(r, e, s);
  }
  const ErrorEnvelope env = acc.finalize();
  double worst_rms_se = 0.0, worst_mean_se = 0.0;
  for (int k = 0; k < kEpochs; ++k) {
    // Moments of f over the runs that recorded epoch k.
    double n = 0, f1 = 0, f2 = 0, f4 = 0;
    for (int r = 0; r < kRuns; ++r) {
      if (ends_early(r) && k >= kEarlyEnd) continue;
      const double f = factor(r);
      n += 1;
      f1 += f;
      f2 += f * f;
      f4 += f * f * f * f;
    }
    // THEN N per epoch counts the runs that recorded it: 2000, then 1800 from epoch 10
    ASSERT_EQ(env.runs[k], k < kEarlyEnd ? kRuns : kRuns - kRuns / 10);
    ASSERT_EQ(env.runs[k], n);
    for (int i = 0; i < kStates; ++i) {
      const double b = base(k, i);
      // AND the mean σ is exact up to the final rounding of the sum and the division by N,
      // and 3σ is 3 × it
      EXPECT_NEAR(env.mean_sigma(k, i), b * f1 / n, 1e-14 * b);
      EXPECT_NEAR(env.mean_3sigma()(k, i), 3.0 * b * f1 / n, 3e-14 * b);
      // AND the RMS over runs is √(b² Σf²/N) within 5 SE: the mean square has variance
      // Σ 2 b⁴ f⁴ / N² (e² of N(0, σ²) has variance 2σ⁴), so SE(rms) ≈ SE(ms)/(2 rms);
      // here ~1.7 % of the RMS
      const double rms_expected = b * std::sqrt(f2 / n);
      const double se_rms = std::sqrt(2.0 * b * b * b * b * f4) / n / (2.0 * rms_expected);
      EXPECT_NEAR(env.rms(k, i), rms_expected, kMeanBoundSe * se_rms) << "epoch " << k << " state " << i;
      worst_rms_se = std::max(worst_rms_se, std::abs(env.rms(k, i) - rms_expected) / se_rms);
      // AND the mean error is 0 within 5 SE, SE = b √(Σf²)/N
      const double se_mean = b * std::sqrt(f2) / n;
      EXPECT_NEAR(env.mean_error(k, i), 0.0, kMeanBoundSe * se_mean) << "epoch " << k << " state " << i;
      worst_mean_se = std::max(worst_mean_se, std::abs(env.mean_error(k, i)) / se_mean);
    }
  }
  std::printf("envelope: worst |rms − expected| %.2f SE, worst |mean error| %.2f SE over %d points\n",
              worst_rms_se, worst_mean_se, kEpochs * kStates);
}

TEST(ErrorEnvelopeAccumulator, EpochsWithoutRunsAreNaNAndInputIsValidated) {
  ErrorEnvelopeAccumulator acc(3, 2);
  const std::array<double, 2> e{1.0, -2.0}, s{0.5, 1.0};
  acc.add(4, 0, e, s);
  const auto env = acc.finalize();
  EXPECT_EQ(env.runs[0], 1);
  EXPECT_EQ(env.rms(0, 1), 2.0);
  EXPECT_EQ(env.mean_error(0, 1), -2.0);
  EXPECT_EQ(env.mean_sigma(0, 0), 0.5);
  EXPECT_EQ(env.runs[1], 0);
  EXPECT_TRUE(std::isnan(env.rms(1, 0)) && std::isnan(env.mean_error(2, 1)) && std::isnan(env.mean_sigma(2, 0)));
  EXPECT_EQ(expect_config_error([&] { acc.add(4, 0, e, s); }).field(), "run");
  EXPECT_EQ(expect_config_error([&] { acc.add(5, 3, e, s); }).field(), "epoch_index");
  const std::array<double, 1> short_vec{1.0};
  EXPECT_EQ(expect_config_error([&] { acc.add(5, 0, short_vec, s); }).field(), "error.size()");
  EXPECT_EQ(expect_config_error([&] { acc.add(5, 0, e, short_vec); }).field(), "sigma.size()");
  const std::array<double, 2> bad_e{kNaN, 0.0}, bad_s{1.0, -1.0};
  EXPECT_EQ(expect_config_error([&] { acc.add(5, 0, bad_e, s); }).field(), "error[0]");
  EXPECT_EQ(expect_config_error([&] { acc.add(5, 0, e, bad_s); }).field(), "sigma[1]");
  EXPECT_EQ(expect_config_error([] { ErrorEnvelopeAccumulator(3, 0); }).field(), "states");
}

}  // namespace
