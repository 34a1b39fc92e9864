// Navigation-side sources: sensor mounts (lever arm + mounting rotation), the three-axis
// Gauss–Markov process, the Gauss–Markov GNSS fix source and the statistical EGI (paper §2.6,
// Table 1).
//
// Statistical checks. Every sequence comes from a fixed key (seed, run) chosen once, not
// tuned. Bounds are kSigmas standard errors of the estimator:
//  - sample variance of N white normals: relative standard error √(2/N);
//    of an AR(1) sequence with lag-one correlation φ: √(2/N · (1+φ²)/(1−φ²));
//  - lag-one sample autocorrelation r1 of an AR(1) sequence: standard error √((1−φ²)/N)
//    (Bartlett's formula; 1/√N for white noise);
//  - sample mean: σ √((1+φ)/((1−φ) N)).
// kSigmas = 4.5 leaves a two-sided false-alarm probability of ~7e-6 per check (~1e-3 for all
// the checks of this file together) while a wrong σ, φ or frame moves the estimate by far more.

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <numbers>
#include <string>
#include <vector>

#include "core/attitude.hpp"
#include "core/error.hpp"
#include "core/random.hpp"
#include "earth/earth.hpp"
#include "nav/egi_statistical.hpp"
#include "nav/fix_source.hpp"
#include "nav/gauss_markov.hpp"
#include "nav/sensor_mount.hpp"
#include "allocation_counter.hpp"  // this program counts its heap allocations
#include "test_support.hpp"
#include "core/units.hpp"


namespace navmc::nav {
namespace {
constexpr double kSigmas = 4.5;  // see the file notes
constexpr std::uint64_t kSeed = 20210223;  // the paper's received date; fixed once

// A start point: Seoul at 10,000 ft, the paper's case study (§2.6).
earth::Lla seoul() { return {37.5665 * units::kDeg_rad, 126.9780 * units::kDeg_rad, 3048.0}; }

/// Per-axis sample statistics of a sequence of 3-vectors.
struct AxisStats {
  Vec3 mean = Vec3::Zero();
  Vec3 sd = Vec3::Zero();   ///< sample standard deviation (about the sample mean)
  Vec3 r1 = Vec3::Zero();   ///< lag-one sample autocorrelation
};

AxisStats stats(const std::vector<Vec3>& x) {
  AxisStats s;
  const double n = static_cast<double>(x.size());
  for (const Vec3& v : x) s.mean += v;
  s.mean /= n;
  Vec3 ss = Vec3::Zero(), lag = Vec3::Zero();
  for (std::size_t k = 0; k < x.size(); ++k) {
    const Vec3 d = x[k] - s.mean;
    ss += d.cwiseProduct(d);
    if (k + 1 < x.size()) lag += d.cwiseProduct(x[k + 1] - s.mean);
  }
  s.sd = (ss / (n - 1.0)).cwiseSqrt();
  s.r1 = lag.cwiseQuotient(ss);
  return s;
}

/// Relative standard error of a sample σ (half that of the variance) for AR(1) with φ.
double sd_rel_se(double phi, double n) { return 0.5 * std::sqrt(2.0 / n * (1.0 + phi * phi) / (1.0 - phi * phi)); }
/// Standard error of r1 for AR(1) with φ.
double r1_se(double phi, double n) { return std::sqrt((1.0 - phi * phi) / n); }
/// Standard error of the sample mean in units of σ.
double mean_se(double phi, double n) { return std::sqrt((1.0 + phi) / ((1.0 - phi) * n)); }

/// Checks σ, φ and the mean of every axis of `x` against the expected ones.
void expect_ar1(const std::vector<Vec3>& x, const Vec3& sigma, double phi, const std::string& what) {
  const AxisStats s = stats(x);
  const double n = static_cast<double>(x.size());
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE(what + " axis " + std::to_string(i));
    EXPECT_NEAR(s.sd[i] / sigma[i], 1.0, kSigmas * sd_rel_se(phi, n)) << "sd " << s.sd[i] << " want " << sigma[i];
    EXPECT_NEAR(s.r1[i], phi, kSigmas * r1_se(phi, n));
    EXPECT_NEAR(s.mean[i] / sigma[i], 0.0, kSigmas * mean_se(phi, n));
  }
}

// =====================================================================================
// GaussMarkov3
// =====================================================================================

TEST(GaussMarkov3, CorrelatedHasStationaryVarianceAndLagOneCorrelationPhi) {
  // GIVEN τ = 10 s sampled at 1 s (φ = e^-0.1 = 0.905) with different σ per axis
  const Vec3 sigma(1.0, 2.5, 0.2);
  GaussMarkov3 gm(sigma, 10.0, 1.0, "gm");
  EXPECT_DOUBLE_EQ(gm.phi(), std::exp(-0.1));
  RandomStream s({kSeed, 0, StreamSource::egi_errors, 0});
  // WHEN 1e5 steps are drawn
  std::vector<Vec3> x(100'000);
  for (Vec3& v : x) v = gm.next(s);
  // THEN each axis has variance σ², lag-one correlation φ and zero mean
  expect_ar1(x, sigma, std::exp(-0.1), "tau 10 s");
}

TEST(GaussMarkov3, StartsInTheStationaryDistribution) {
  // GIVEN a slow process (φ = 0.99): a start at zero, or at the one-step drive σ√(1−φ²),
  // would give first samples with variance 0 or 0.02 σ² instead of σ²
  const Vec3 sigma(1.0, 0.5, 3.0);
  constexpr int kRuns = 4000;
  std::vector<Vec3> first(kRuns), second(kRuns);
  for (int r = 0; r < kRuns; ++r) {
    GaussMarkov3 gm(sigma, 100.0, 1.0, "gm");
    RandomStream s({kSeed, static_cast<std::uint64_t>(r), StreamSource::egi_errors, 0});
    first[r] = gm.next(s);
    second[r] = gm.next(s);
  }
  // THEN across independent runs x_0 and x_1 both have σ per axis (independent samples: φ = 0)
  for (const auto* x : {&first, &second}) {
    const AxisStats st = stats(*x);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(st.sd[i] / sigma[i], 1.0, kSigmas * sd_rel_se(0.0, kRuns)) << "axis " << i;
    }
  }
}

TEST(GaussMarkov3, WhiteNoiseIsUncorrelated) {
  const Vec3 sigma(0.3, 1.0, 2.0);
  GaussMarkov3 gm(sigma, 0.0, 0.02, "gm");
  EXPECT_EQ(gm.phi(), 0.0);
  RandomStream s({kSeed, 1, StreamSource::egi_errors, 0});
  std::vector<Vec3> x(100'000);
  for (Vec3& v : x) v = gm.next(s);
  expect_ar1(x, sigma, 0.0, "white");
}

TEST(GaussMarkov3, InfiniteTauIsARandomConstant) {
  const Vec3 sigma(1.0, 2.0, 0.5);
  constexpr int kRuns = 4000;
  std::vector<Vec3> value(kRuns);
  for (int r = 0; r < kRuns; ++r) {
    GaussMarkov3 gm(sigma, std::numeric_limits<double>::infinity(), 0.01, "gm");
    RandomStream s({kSeed, static_cast<std::uint64_t>(r), StreamSource::egi_errors, 0});
    value[r] = gm.next(s);
    // WITHIN a run the value never changes, bit for bit
    for (int k = 0; k < 1000; ++k) ASSERT_EQ(gm.next(s), value[r]) << "run " << r << " step " << k;
  }
  // ACROSS runs it has σ per axis
  const AxisStats st = stats(value);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(st.sd[i] / sigma[i], 1.0, kSigmas * sd_rel_se(0.0, kRuns));
}

TEST(GaussMarkov3, LongCorrelationTimeKeepsItsDrivePrecision) {
  // GIVEN τ/dt = 1e11: 1 − φ² = 2e-11 loses ~5 digits if formed as 1 − exp(−dt/τ)²
  GaussMarkov3 gm(Vec3::Ones(), 1e9, 0.01, "gm");
  RandomStream s1({kSeed, 0, StreamSource::egi_errors, 0});
  RandomStream s2({kSeed, 0, StreamSource::egi_errors, 0});
  const Vec3 x0 = gm.next(s1);
  const Vec3 x1 = gm.next(s1);
  // THEN the step is φ x0 + √(−expm1(−2dt/τ)) w to rounding
  (void)s2.normal(), (void)s2.normal(), (void)s2.normal();
  const double w = s2.normal();
  const double phi = std::exp(-1e-11);
  const double drive = std::sqrt(-std::expm1(-2e-11));
  EXPECT_NEAR(x1.x(), phi * x0.x() + drive * w, 1e-15);
}

TEST(GaussMarkov3, ZeroSigmaGivesZerosButStillDraws) {
  GaussMarkov3 gm(Vec3::Zero(), 5.0, 1.0, "gm");
  RandomStream s({kSeed, 0, StreamSource::egi_errors, 0});
  for (int k = 0; k < 10; ++k) EXPECT_EQ(gm.next(s), Vec3::Zero());
  EXPECT_GE(s.words_drawn(), 30u);  // the stream advanced: three normals (>= 3 words) per call
}

TEST(GaussMarkov3, RejectsBadParametersNamingTheField) {
  using test::expect_config_error;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(expect_config_error([] { GaussMarkov3(Vec3(1, -1, 1), 1.0, 1.0, "egi.pos"); }).field(),
            "egi.pos.sigma[1]");
  EXPECT_EQ(expect_config_error([] { GaussMarkov3(Vec3(1, 1, INFINITY), 1.0, 1.0, "egi.pos"); }).field(),
            "egi.pos.sigma[2]");
  EXPECT_EQ(expect_config_error([&] { GaussMarkov3(Vec3::Ones(), nan, 1.0, "x"); }).field(), "x.tau_s");
  EXPECT_EQ(expect_config_error([] { GaussMarkov3(Vec3::Ones(), -1.0, 1.0, "x"); }).field(), "x.tau_s");
  EXPECT_EQ(expect_config_error([] { GaussMarkov3(Vec3::Ones(), 1.0, 0.0, "x"); }).field(), "x.dt_s");
  EXPECT_EQ(expect_config_error([&] { GaussMarkov3(Vec3::Ones(), 1.0, nan, "x"); }).field(), "x.dt_s");
}

// =====================================================================================
// GaussMarkovFixSource
// =====================================================================================

/// A truth that moves: 200 m/s north-east, climbing 5 m/s, one fix per period.
struct MovingTruth {
  earth::Lla pos = seoul();
  Vec3 v_n{150.0, 130.0, -5.0};
  void advance(double dt) { pos = earth::lla_plus_ned(pos, v_n * dt); }
};

struct FixErrors {
  std::vector<Vec3> dp, dv;
};

FixErrors run_fix_source(GaussMarkovFixSource& src, int n) {
  FixErrors e;
  e.dp.resize(n);
  e.dv.resize(n);
  MovingTruth truth;
  const double dt = to_seconds(src.period());
  for (int k = 0; k < n; ++k) {
    const Ticks t = k * src.period();
    const GnssFix f = src.fix(t, truth.pos, truth.v_n);
    EXPECT_EQ(f.t, t);
    EXPECT_TRUE(f.valid);
    e.dp[k] = earth::ned_offset(truth.pos, f.pos);  // exact, independent of lla_plus_ned
    e.dv[k] = f.v_n - truth.v_n;
    truth.advance(dt);
  }
  return e;
}

TEST(GaussMarkovFixSource, DefaultErrorsAreWhiteWithConfiguredSigmaPerNedAxis) {
  // GIVEN the default configuration (white, 1.5/1.5/3 m, 0.05/0.05/0.1 m/s, 1 Hz)
  const GaussMarkovFixConfig cfg;
  GaussMarkovFixSource src(cfg, kSeed, 3);
  EXPECT_EQ(src.period(), kTicksPerSecond);
  // WHEN 1e5 fixes are taken along a moving truth
  const FixErrors e = run_fix_source(src, 100'000);
  // THEN the errors recovered against the truth have the configured σ and no correlation
  expect_ar1(e.dp, cfg.sigma_pos_m, 0.0, "position");
  expect_ar1(e.dv, cfg.sigma_vel_mps, 0.0, "velocity");
  // AND the fix reports the configured σ as its own covariance
  const GnssFix f = src.fix(0, seoul(), Vec3::Zero());
  EXPECT_EQ(f.sigma_pos_n, cfg.sigma_pos_m);
  EXPECT_EQ(f.sigma_vel_n, cfg.sigma_vel_mps);
}

TEST(GaussMarkovFixSource, CorrelatedErrorsHaveLagOneCorrelationExpMinusDtOverTau) {
  // GIVEN correlated errors at 2 Hz: τ_pos = 5 s (φ = e^-0.1), τ_vel = 2.5 s (φ = e^-0.2)
  GaussMarkovFixConfig cfg;
  cfg.sigma_pos_m = Vec3(2.0, 1.0, 4.0);
  cfg.sigma_vel_mps = Vec3(0.02, 0.04, 0.08);
  cfg.tau_pos_s = 5.0;
  cfg.tau_vel_s = 2.5;
  cfg.rate_hz = 2.0;
  GaussMarkovFixSource src(cfg, kSeed, 4);
  EXPECT_EQ(src.period(), kTicksPerSecond / 2);
  const FixErrors e = run_fix_source(src, 100'000);
  expect_ar1(e.dp, cfg.sigma_pos_m, std::exp(-0.1), "position");
  expect_ar1(e.dv, cfg.sigma_vel_mps, std::exp(-0.2), "velocity");
}

TEST(GaussMarkovFixSource, PositionFromPseudorangeStreamVelocityFromDopplerStream) {
  // GIVEN the source and the same processes built by hand on the documented streams
  GaussMarkovFixConfig cfg;
  cfg.tau_pos_s = 30.0;
  GaussMarkovFixSource src(cfg, kSeed, 9, 2);
  RandomStream ps({kSeed, 9, StreamSource::gnss_pseudorange, 2});
  RandomStream vs({kSeed, 9, StreamSource::gnss_doppler, 2});
  GaussMarkov3 p(cfg.sigma_pos_m, cfg.tau_pos_s, 1.0), v(cfg.sigma_vel_mps, cfg.tau_vel_s, 1.0);
  const earth::Lla truth = seoul();
  const Vec3 v_n(100.0, -20.0, 3.0);
  for (int k = 0; k < 200; ++k) {
    const GnssFix f = src.fix(k * src.period(), truth, v_n);
    const Vec3 dp = p.next(ps), dv = v.next(vs);
    // THEN the errors are those processes bit for bit, applied as documented
    ASSERT_EQ(src.position_error_n(), dp);
    ASSERT_EQ(src.velocity_error_n(), dv);
    const earth::Lla want = earth::lla_plus_ned(truth, dp);
    ASSERT_EQ(f.pos.lat, want.lat);
    ASSERT_EQ(f.pos.lon, want.lon);
    ASSERT_EQ(f.pos.h, want.h);
    ASSERT_EQ(f.v_n, v_n + dv);
  }
}

TEST(GaussMarkovFixSource, BitIdenticalForOneKeyDifferentForAnother) {
  const GaussMarkovFixConfig cfg;
  GaussMarkovFixSource a(cfg, kSeed, 5), b(cfg, kSeed, 5), other_run(cfg, kSeed, 6),
      other_seed(cfg, kSeed + 1, 5), other_instance(cfg, kSeed, 5, 1);
  const earth::Lla truth = seoul();
  int differ_run = 0, differ_seed = 0, differ_instance = 0;
  for (int k = 0; k < 100; ++k) {
    const Ticks t = k * a.period();
    const GnssFix fa = a.fix(t, truth, Vec3::Zero()), fb = b.fix(t, truth, Vec3::Zero());
    ASSERT_EQ(fa.pos.lat, fb.pos.lat);
    ASSERT_EQ(fa.pos.lon, fb.pos.lon);
    ASSERT_EQ(fa.pos.h, fb.pos.h);
    ASSERT_EQ(fa.v_n, fb.v_n);
    differ_run += other_run.fix(t, truth, Vec3::Zero()).pos.h != fa.pos.h;
    differ_seed += other_seed.fix(t, truth, Vec3::Zero()).pos.h != fa.pos.h;
    differ_instance += other_instance.fix(t, truth, Vec3::Zero()).v_n != fa.v_n;
  }
  EXPECT_EQ(differ_run, 100);
  EXPECT_EQ(differ_seed, 100);
  EXPECT_EQ(differ_instance, 100);
}

TEST(GaussMarkovFixSource, RejectsBadConfigNamingTheField) {
  using test::expect_config_error;
  auto bad = [](auto edit) {
    GaussMarkovFixConfig c;
    edit(c);
    return c;
  };
  const auto neg_sigma = bad([](auto& c) { c.sigma_pos_m.z() = -1.0; });
  EXPECT_EQ(expect_config_error([&] { neg_sigma.validate(); }).field(), "sigma_pos_m[2]");
  EXPECT_EQ(expect_config_error([&] { GaussMarkovFixSource(neg_sigma, 1, 0); }).field(), "sigma_pos_m[2]");
  const auto nan_vel = bad([](auto& c) { c.sigma_vel_mps.x() = std::nan(""); });
  EXPECT_EQ(expect_config_error([&] { nan_vel.validate(); }).field(), "sigma_vel_mps[0]");
  const auto nan_tau = bad([](auto& c) { c.tau_vel_s = std::nan(""); });
  EXPECT_EQ(expect_config_error([&] { nan_tau.validate(); }).field(), "tau_vel_s");
  const auto neg_tau = bad([](auto& c) { c.tau_pos_s = -2.0; });
  EXPECT_EQ(expect_config_error([&] { neg_tau.validate(); }).field(), "tau_pos_s");
  const auto rate3 = bad([](auto& c) { c.rate_hz = 3.0; });  // 333333333.3 ns: not whole
  const ConfigError e = expect_config_error([&] { GaussMarkovFixSource(rate3, 1, 0); });
  EXPECT_EQ(e.field(), "rate_hz");
  EXPECT_EQ(e.value(), "3");
  const auto rate0 = bad([](auto& c) { c.rate_hz = 0.0; });
  EXPECT_EQ(expect_config_error([&] { rate0.validate(); }).field(), "rate_hz");
  // AND infinite τ (a random constant) is accepted
  EXPECT_NO_THROW(bad([](auto& c) { c.tau_pos_s = INFINITY; }).validate());
}

// =====================================================================================
// StatisticalEgi
// =====================================================================================

/// The truth at the EGI: moving, banked, pitched and turning, so that an attitude error
/// applied in body axes instead of NED would mix the small heading σ with the larger tilt σ.
earth::Pva egi_truth(int k, double dt) {
  earth::Pva p;
  const double t = k * dt;
  p.pos = earth::lla_plus_ned(seoul(), Vec3(180.0 * t, 40.0 * t, -3.0 * t));
  p.v_eb_n = Vec3(180.0, 40.0, -3.0);
  p.q_b_n = att::quat_from_euler({30.0 * units::kDeg_rad, 10.0 * units::kDeg_rad, std::fmod(0.7 * t, 2.0 * std::numbers::pi)});
  return p;
}

struct EgiErrors {
  std::vector<Vec3> dp, dv, dpsi;
};

EgiErrors run_egi(StatisticalEgi& egi, int n) {
  EgiErrors e;
  e.dp.resize(n);
  e.dv.resize(n);
  e.dpsi.resize(n);
  const double dt = to_seconds(egi.period());
  for (int k = 0; k < n; ++k) {
    const earth::Pva truth = egi_truth(k, dt);
    const EgiOutput out = egi.measure(k * egi.period(), truth);
    EXPECT_EQ(out.t, k * egi.period());
    e.dp[k] = earth::ned_offset(truth.pos, out.pva.pos);
    e.dv[k] = out.pva.v_eb_n - truth.v_eb_n;
    e.dpsi[k] = att::rotvec_from_quat(out.pva.q_b_n * truth.q_b_n.conjugate());  // estimate = exp(δψ) ⊗ truth
  }
  return e;
}

TEST(StatisticalEgi, DefaultErrorsHaveTable1SigmaPerNedAxis) {
  // GIVEN the default configuration and Table 1 (paper §2.6) written out here
  const Vec3 table1_pos_m(1.2, 1.2, 1.9);
  const Vec3 table1_vel_mps(0.03, 0.03, 0.03);
  const Vec3 table1_att_rad = Vec3(0.02, 0.02, 0.005) * units::kDeg_rad;
  StatisticalEgi egi(StatisticalEgiConfig{}, kSeed, 7);
  EXPECT_EQ(egi.period(), kTicksPerSecond / 50);
  // WHEN 1e5 outputs (2000 s at 50 Hz) are taken along a turning, banked truth
  const EgiErrors e = run_egi(egi, 100'000);
  // THEN the errors against truth have Table 1's σ per NED axis and are white
  expect_ar1(e.dp, table1_pos_m, 0.0, "position");
  expect_ar1(e.dv, table1_vel_mps, 0.0, "velocity");
  expect_ar1(e.dpsi, table1_att_rad, 0.0, "attitude");
  // AND the output reports those σ
  const EgiOutput out = egi.measure(0, egi_truth(0, 0.02));
  EXPECT_EQ(out.sigma_pos_n, table1_pos_m);
  EXPECT_EQ(out.sigma_vel_n, table1_vel_mps);
  EXPECT_TRUE(out.sigma_att_n.isApprox(table1_att_rad, 1e-15));
}

TEST(StatisticalEgi, CorrelatedErrorsHaveLagOneCorrelationExpMinusDtOverTau) {
  // GIVEN τ = 2 s at 50 Hz (φ = e^-0.01 = 0.990)
  StatisticalEgiConfig cfg;
  cfg.tau_s = 2.0;
  StatisticalEgi egi(cfg, kSeed, 8);
  const EgiErrors e = run_egi(egi, 100'000);
  const double phi = std::exp(-0.01);
  expect_ar1(e.dp, cfg.sigma_pos_m, phi, "position");
  expect_ar1(e.dv, cfg.sigma_vel_mps, phi, "velocity");
  expect_ar1(e.dpsi, cfg.sigma_att_rad, phi, "attitude");
}

TEST(StatisticalEgi, ErrorsComeFromEgiStreamsZeroOneTwoAndRotateTheNedSide) {
  StatisticalEgiConfig cfg;
  cfg.rate_hz = 100.0;
  StatisticalEgi egi(cfg, kSeed, 11);
  RandomStream ps({kSeed, 11, StreamSource::egi_errors, 0});
  RandomStream vs({kSeed, 11, StreamSource::egi_errors, 1});
  RandomStream as({kSeed, 11, StreamSource::egi_errors, 2});
  GaussMarkov3 p(cfg.sigma_pos_m, 0.0, 0.01), v(cfg.sigma_vel_mps, 0.0, 0.01), a(cfg.sigma_att_rad, 0.0, 0.01);
  for (int k = 0; k < 200; ++k) {
    const earth::Pva truth = egi_truth(k, 0.01);
    const EgiOutput out = egi.measure(k * egi.period(), truth);
    const Vec3 dp = p.next(ps), dv = v.next(vs), dpsi = a.next(as);
    ASSERT_EQ(egi.position_error_n(), dp);
    ASSERT_EQ(egi.velocity_error_n(), dv);
    ASSERT_EQ(egi.attitude_error_n(), dpsi);
    // C_b_n,out = exp([δψ×]) C_b_n,true, and to first order (I + [δψ×]) C_b_n,true
    const Mat3 C_out = out.pva.q_b_n.toRotationMatrix();
    const Mat3 C_true = truth.q_b_n.toRotationMatrix();
    constexpr double kExactTol = 1e-15;   // rounding of a few 3x3 products
    ASSERT_LT((C_out - att::dcm_from_rotvec(dpsi) * C_true).norm(), kExactTol);
    const double second_order = 0.5 * dpsi.squaredNorm();  // |exp − (I + [δψ×])| ≈ |δψ|²/2
    ASSERT_LT((C_out - (Mat3::Identity() + att::skew(dpsi)) * C_true).norm(), 2.0 * second_order + kExactTol);
  }
}

TEST(StatisticalEgi, BitIdenticalForOneKeyDifferentForAnotherRun) {
  const StatisticalEgiConfig cfg;
  StatisticalEgi a(cfg, kSeed, 12), b(cfg, kSeed, 12), c(cfg, kSeed, 13);
  int differ = 0;
  for (int k = 0; k < 100; ++k) {
    const earth::Pva truth = egi_truth(k, 0.02);
    const EgiOutput oa = a.measure(k * a.period(), truth), ob = b.measure(k * b.period(), truth),
                    oc = c.measure(k * c.period(), truth);
    ASSERT_EQ(oa.pva.pos.lat, ob.pva.pos.lat);
    ASSERT_EQ(oa.pva.pos.lon, ob.pva.pos.lon);
    ASSERT_EQ(oa.pva.pos.h, ob.pva.pos.h);
    ASSERT_EQ(oa.pva.v_eb_n, ob.pva.v_eb_n);
    ASSERT_EQ(oa.pva.q_b_n.coeffs(), ob.pva.q_b_n.coeffs());
    differ += (oa.pva.pos.lat != oc.pva.pos.lat) && (oa.pva.v_eb_n != oc.pva.v_eb_n) &&
              (oa.pva.q_b_n.coeffs() != oc.pva.q_b_n.coeffs());
  }
  EXPECT_EQ(differ, 100);
}

TEST(StatisticalEgi, ZeroSigmaReturnsTheTruth) {
  StatisticalEgiConfig cfg;
  cfg.sigma_pos_m.setZero();
  cfg.sigma_vel_mps.setZero();
  cfg.sigma_att_rad.setZero();
  StatisticalEgi egi(cfg, kSeed, 0);
  const earth::Pva truth = egi_truth(17, 0.02);
  const EgiOutput out = egi.measure(0, truth);
  EXPECT_EQ(out.pva.pos.lat, truth.pos.lat);
  EXPECT_EQ(out.pva.pos.lon, truth.pos.lon);
  EXPECT_EQ(out.pva.pos.h, truth.pos.h);
  EXPECT_EQ(out.pva.v_eb_n, truth.v_eb_n);
  EXPECT_LT(att::angle_between(out.pva.q_b_n, truth.q_b_n), 1e-15);
}

TEST(StatisticalEgi, RejectsBadConfigNamingTheField) {
  using test::expect_config_error;
  auto bad = [](auto edit) {
    StatisticalEgiConfig c;
    edit(c);
    return c;
  };
  const auto neg_att = bad([](auto& c) { c.sigma_att_rad.y() = -1e-4; });
  EXPECT_EQ(expect_config_error([&] { StatisticalEgi(neg_att, 1, 0); }).field(), "sigma_att_rad[1]");
  const auto big_att = bad([](auto& c) { c.sigma_att_rad.z() = 0.5; });
  EXPECT_EQ(expect_config_error([&] { big_att.validate(); }).field(), "sigma_att_rad[2]");
  const auto neg_pos = bad([](auto& c) { c.sigma_pos_m.x() = -1.2; });
  EXPECT_EQ(expect_config_error([&] { neg_pos.validate(); }).field(), "sigma_pos_m[0]");
  const auto inf_vel = bad([](auto& c) { c.sigma_vel_mps.z() = INFINITY; });
  EXPECT_EQ(expect_config_error([&] { inf_vel.validate(); }).field(), "sigma_vel_mps[2]");
  const auto nan_tau = bad([](auto& c) { c.tau_s = std::nan(""); });
  EXPECT_EQ(expect_config_error([&] { StatisticalEgi(nan_tau, 1, 0); }).field(), "tau_s");
  const auto rate3 = bad([](auto& c) { c.rate_hz = 3.0; });
  EXPECT_EQ(expect_config_error([&] { StatisticalEgi(rate3, 1, 0); }).field(), "rate_hz");
  const auto rate_neg = bad([](auto& c) { c.rate_hz = -50.0; });
  EXPECT_EQ(expect_config_error([&] { rate_neg.validate(); }).field(), "rate_hz");
}

// =====================================================================================
// No allocation per step
// =====================================================================================

TEST(NavSources, StepsDoNotAllocate) {
  GaussMarkovFixConfig fcfg;
  fcfg.tau_pos_s = 10.0;
  GaussMarkovFixSource fix(fcfg, kSeed, 0);
  StatisticalEgiConfig ecfg;
  ecfg.tau_s = 1.0;
  StatisticalEgi egi(ecfg, kSeed, 0);
  GaussMarkov3 gm(Vec3::Ones(), 3.0, 0.1, "gm");
  RandomStream s({kSeed, 0, StreamSource::egi_errors, 5});
  const earth::Pva truth = egi_truth(3, 0.02);
  const SensorMount mount{Vec3(6.2, 0.0, 0.4), att::quat_from_rotvec(Vec3(0.01, 0.02, -0.03))};
  Vec3 sink = Vec3::Zero();
  const long long before = navmc::test::allocations();
  for (int k = 0; k < 1000; ++k) {
    sink += gm.next(s);
    sink.x() += fix.fix(k * fix.period(), truth.pos, truth.v_eb_n).pos.h;
    sink.y() += egi.measure(k * egi.period(), truth).pva.pos.h;
    sink.z() += sensor_pva(truth, Vec3(0.1, 0.0, 0.2), mount).pos.h;
  }
  const long long after = navmc::test::allocations();
  EXPECT_EQ(after - before, 0);
  EXPECT_TRUE(sink.allFinite());
}

// =====================================================================================
// SensorMount
// =====================================================================================

constexpr double kEarthRadiusMin_m = 6.33e6;  // smallest WGS-84 radius of curvature (R_N at the equator)

/// Upper bound of the angle between the NED frames at two points |l| apart at latitude L:
/// the frames turn by Δlat about east and by Δlon about the polar axis (which includes the
/// meridian convergence Δlon·sin L about down), so at most |l| / (R cos L).
double ned_frame_angle_bound(const Vec3& l, const earth::Lla& at) {
  return 1.01 * l.norm() / (kEarthRadiusMin_m * std::cos(at.lat));
}

/// C_n(b)_n(s): the body's NED frame to the sensor's.
Mat3 C_nb_ns(const earth::Lla& body, const earth::Lla& sensor) {
  return earth::C_e_n(sensor.lat, sensor.lon) * earth::C_n_e(body.lat, body.lon);
}

earth::Pva level_body(double heading_rad) {
  earth::Pva b;
  b.pos = seoul();
  b.q_b_n = att::quat_from_euler({0.0, 0.0, heading_rad});
  return b;
}

const SensorMount kNoseMount{Vec3(6.2, 0.1, 0.4), att::quat_from_rotvec(Vec3(0.01, -0.02, 0.03))};

TEST(SensorMount, ZeroLeverArmIsTheBodyBitForBit) {
  earth::Pva b = level_body(0.3);
  b.v_eb_n = Vec3(200.0, -10.0, 2.0);
  const SensorMount m{Vec3::Zero(), att::quat_from_rotvec(Vec3(0.0, 0.0, 0.5))};
  const earth::Pva s = sensor_pva(b, Vec3(0.1, 0.2, 0.3), m);
  EXPECT_EQ(s.pos.lat, b.pos.lat);
  EXPECT_EQ(s.pos.lon, b.pos.lon);
  EXPECT_EQ(s.pos.h, b.pos.h);
  EXPECT_EQ(s.v_eb_n, b.v_eb_n);
  EXPECT_LT(att::angle_between(s.q_b_n, b.q_b_n * m.q_s_b), 1e-15);
}

TEST(SensorMount, PositionOffsetIsTheLeverArmInNed) {
  // GIVEN several attitudes and lever arms
  // The floor of storing a position in doubles: 1 ulp of an ECEF coordinate ≈ 9e-10 m and of
  // lat/lon ≈ 1.1e-16 rad · 6.4e6 m ≈ 7e-10 m; the sensor goes ECEF → LLA and the check goes
  // back to ECEF for both points, so a few 1e-9 m (measured up to 1.7e-9 m).
  constexpr double kPosTol_m = 5e-9;
  // (The last lever arm, 900 m, is near the 1 km limit of the small-offset series in sensor_pva.)
  for (const Vec3& l : {Vec3(6.2, 0.0, 0.4), Vec3(-12.0, 3.0, -1.5), Vec3(0.0, 0.0, 25.0), Vec3(600.0, -500.0, 400.0)}) {
    for (const att::Euler321 e : {att::Euler321{0.0, 0.0, 0.0}, att::Euler321{0.5, -0.3, 2.0},
                                  att::Euler321{-1.2, 1.4, -2.5}}) {
      earth::Pva b;
      b.pos = seoul();
      b.v_eb_n = Vec3(200.0, 50.0, -5.0);
      b.q_b_n = att::quat_from_euler(e);
      const earth::Pva s = sensor_pva(b, Vec3(0.05, -0.02, 0.1), SensorMount{l, Quat::Identity()});
      // THEN |r_s − r_b| = |l| and the offset in the body's NED frame is C_b_n l
      const Vec3 d_e = earth::ecef_from_lla(s.pos) - earth::ecef_from_lla(b.pos);
      EXPECT_NEAR(d_e.norm(), l.norm(), kPosTol_m);
      EXPECT_LT((earth::ned_offset(b.pos, s.pos) - b.q_b_n * l).norm(), kPosTol_m);
    }
  }
}

TEST(SensorMount, PureTranslationAtConstantHeadingMovesTheSensorWithTheBody) {
  // GIVEN a level body flying at 250 m/s with a constant attitude in NED (ω_nb_b = 0)
  const SensorMount m{Vec3(6.2, 0.0, 0.4), Quat::Identity()};
  earth::Pva b = level_body(40.0 * units::kDeg_rad);
  b.v_eb_n = Vec3(250.0 * std::cos(40.0 * units::kDeg_rad), 250.0 * std::sin(40.0 * units::kDeg_rad), 0.0);
  for (int k = 0; k < 3; ++k) {
    const earth::Pva s = sensor_pva(b, Vec3::Zero(), m);
    // THEN the sensor stays at C_b_n l from the body
    constexpr double kPosTol_m = 5e-9;  // position in doubles, see PositionOffsetIsTheLeverArmInNed
    EXPECT_LT((earth::ned_offset(b.pos, s.pos) - b.q_b_n * m.lever_arm_b).norm(), kPosTol_m);
    // AND its velocity is the body's plus only the transport-rate term ω_en × C_b_n l
    // (the NED frame turns as it moves over the Earth; ≈ 2e-4 m/s here)
    const Vec3 v_in_nb = C_nb_ns(b.pos, s.pos).transpose() * s.v_eb_n;
    const Vec3 transport = earth::omega_en_n(b.pos, b.v_eb_n).cross(b.q_b_n * m.lever_arm_b);
    EXPECT_GT(transport.norm(), 1e-4);
    constexpr double kVelTol_mps = 1e-12;  // rounding of 250 m/s through two rotations
    EXPECT_LT((v_in_nb - (b.v_eb_n + transport)).norm(), kVelTol_mps);
    b.pos = earth::lla_plus_ned(b.pos, b.v_eb_n * 10.0);
  }
  // AND a body that does not rotate relative to the Earth (ω_eb_b = 0) gives the body velocity
  const Vec3 omega_nb_b = -(b.q_b_n.conjugate() * earth::omega_en_n(b.pos, b.v_eb_n));
  EXPECT_LT(omega_eb_b(b, omega_nb_b).norm(), 1e-20);
  const earth::Pva s = sensor_pva(b, omega_nb_b, m);
  EXPECT_LT((C_nb_ns(b.pos, s.pos).transpose() * s.v_eb_n - b.v_eb_n).norm(), 1e-12);
}

TEST(SensorMount, YawingBodyGivesRateCrossLeverArm) {
  // GIVEN a body at rest over the Earth, level, heading 30°, yawing at r = 0.2 rad/s
  const double r = 0.2;
  const earth::Pva b = level_body(30.0 * units::kDeg_rad);
  const SensorMount m{Vec3(6.2, 0.0, 0.4), Quat::Identity()};
  const earth::Pva s = sensor_pva(b, Vec3(0.0, 0.0, r), m);
  // THEN the sensor velocity is C_b_n (r ẑ × l): 1.24 m/s to the right of the heading
  const Vec3 want_nb = b.q_b_n * Vec3(0.0, 0.0, r).cross(m.lever_arm_b);
  EXPECT_NEAR(want_nb.norm(), r * 6.2, 1e-15);
  EXPECT_LT((C_nb_ns(b.pos, s.pos).transpose() * s.v_eb_n - want_nb).norm(), 1e-14);
  // AND in the sensor's own NED frame it differs only by the ~|l|/R frame rotation
  EXPECT_LT((s.v_eb_n - want_nb).norm(), want_nb.norm() * ned_frame_angle_bound(m.lever_arm_b, b.pos));
}

TEST(SensorMount, AttitudeCompositionRoundTrips) {
  earth::Pva b;
  b.pos = seoul();
  b.v_eb_n = Vec3(200.0, 0.0, 0.0);
  b.q_b_n = att::quat_from_euler({0.4, -0.2, 1.9});
  const earth::Pva s = sensor_pva(b, Vec3(0.02, 0.03, -0.1), kNoseMount);
  const Quat q_nb_ns = att::quat_from_dcm(C_nb_ns(b.pos, s.pos));
  // THEN the mount comes back from the two attitudes: q_s_b = (q_n(b)_n(s) q_b_n)⁻¹ q_s_n
  constexpr double kAttTol_rad = 1e-15;  // a few quaternion products
  EXPECT_LT(att::angle_between((q_nb_ns * b.q_b_n).conjugate() * s.q_b_n, kNoseMount.q_s_b), kAttTol_rad);
  // AND in the body's NED frame the sensor attitude is q_b_n ⊗ q_s_b; in its own it differs by ≲ |l|/R
  EXPECT_LT(att::angle_between(q_nb_ns.conjugate() * s.q_b_n, b.q_b_n * kNoseMount.q_s_b), kAttTol_rad);
  const double frame_angle = att::angle_between(s.q_b_n, b.q_b_n * kNoseMount.q_s_b);
  EXPECT_GT(frame_angle, 0.5e-6);  // it is not zero: the frames are different
  EXPECT_LT(frame_angle, ned_frame_angle_bound(kNoseMount.lever_arm_b, b.pos));
}

// A body trajectory with exact derivatives: lat, lon, h linear in time (so v_eb_n is exact)
// and q_b_n(t) = exp(ω_a t) ⊗ q0 with a constant NED rate ω_a (so ω_nb_b = C_n_b ω_a).
struct AnalyticBody {
  earth::Lla p0 = seoul();
  double dlat = 190.0 / 6.36e6, dlon = 60.0 / 5.07e6, dh = 5.0;  // [rad/s, rad/s, m/s]
  Vec3 omega_a_n{0.05, -0.1, 0.3};                                  // [rad/s]
  Quat q0 = att::quat_from_euler({0.3, 0.1, -0.4});

  earth::Pva pva(double t) const {
    earth::Pva b;
    b.pos = {p0.lat + dlat * t, p0.lon + dlon * t, p0.h + dh * t};
    b.v_eb_n = earth::ned_from_lla_delta(b.pos, dlat, dlon, dh);
    b.q_b_n = att::quat_from_rotvec(omega_a_n * t) * q0;
    return b;
  }
  Vec3 omega_nb_b(double t) const { return pva(t).q_b_n.conjugate() * omega_a_n; }
};

TEST(SensorMount, VelocityAndRateAreTheTimeDerivativesOfPositionAndAttitude) {
  // GIVEN a climbing, turning, rolling body and the nose mount
  const AnalyticBody body;
  auto sensor_at = [&](double t) { return sensor_pva(body.pva(t), body.omega_nb_b(t), kNoseMount); };
  auto r_s_e = [&](double t) { return earth::ecef_from_lla(sensor_at(t).pos); };
  for (const double t : {0.0, 3.7, 12.0}) {
    // WHEN the sensor's ECEF position is differentiated numerically (4th-order central)
    constexpr double h = 0.05;  // [s]
    const Vec3 rdot = (-r_s_e(t + 2 * h) + 8.0 * r_s_e(t + h) - 8.0 * r_s_e(t - h) + r_s_e(t - 2 * h)) / (12.0 * h);
    const earth::Pva s = sensor_at(t);
    const Vec3 v_e = earth::C_n_e(s.pos.lat, s.pos.lon) * s.v_eb_n;
    // THEN it equals the sensor velocity, resolved through the NED frame at the sensor.
    // Tolerance: ECEF rounding ~2e-9 m · 1.5/h ≈ 6e-8 m/s plus truncation h⁴|r⁽⁵⁾|/30 ≈ 5e-9 m/s;
    // leaving out the transport rate (~2e-4 m/s) or resolving in the body's NED frame
    // (|v|·|l|/R ≈ 2e-4 m/s) would fail it.
    constexpr double kVelTol_mps = 1e-6;
    EXPECT_LT((rdot - v_e).norm(), kVelTol_mps) << "t = " << t;
    const Vec3 v_e_body_frame = earth::C_n_e(s.pos.lat, s.pos.lon) * C_nb_ns(body.pva(t).pos, s.pos).transpose() * s.v_eb_n;
    EXPECT_GT((rdot - v_e_body_frame).norm(), 100.0 * kVelTol_mps);  // the check can tell the frames apart

    // AND the attitude rate relative to the sensor's NED frame matches sensor_omega_nb
    // (a constant NED rate ω_a makes the central difference exact but for rounding, ~1e-16/ha;
    // the rotation of the sensor's NED frame against the body's as the lever arm turns,
    // |ω|·|l|/R ≈ 3e-7 rad/s, would show)
    constexpr double ha = 1e-3;  // [s]
    constexpr double kRateTol_radps = 1e-10;  // measured ~3e-13
    const Vec3 w_fd = att::rotvec_from_quat(sensor_at(t - ha).q_b_n.conjugate() * sensor_at(t + ha).q_b_n) / (2.0 * ha);
    const Vec3 w = sensor_omega_nb(body.pva(t), body.omega_nb_b(t), kNoseMount, s);
    EXPECT_LT((w_fd - w).norm(), kRateTol_radps) << "t = " << t;
  }
}

TEST(SensorMount, RejectsABadMount) {
  using test::expect_config_error;
  EXPECT_EQ(expect_config_error([] { SensorMount{Vec3(1.0, std::nan(""), 0.0), Quat::Identity()}.validate("radar_imu"); })
                .field(),
            "radar_imu.lever_arm_b[1]");
  EXPECT_EQ(expect_config_error([] { SensorMount{Vec3::Zero(), Quat(2.0, 0.0, 0.0, 0.0)}.validate("radar_imu"); }).field(),
            "radar_imu.q_s_b");
  EXPECT_NO_THROW(kNoseMount.validate());
}

}  // namespace
}  // namespace navmc::nav
