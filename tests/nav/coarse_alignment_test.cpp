// Coarse alignment of a stationary INS (models/nav/coarse_alignment.hpp): exact attitude from
// error-free increments, the level and heading errors of known biases against eq. 1–2 of the
// header (signs derived there), the predicted covariance against the numerical Jacobian of the
// alignment, a Monte Carlo of every IMU grade preset against the predicted covariance, the
// gyrocompassing verdict per grade, the external-heading fallback, the pole, the input rules
// and the absence of heap allocation.
//
// Monte Carlo (GIVEN a unit at rest, WHEN it is aligned over kAlignT_s from turn-on, THEN the
// errors' spread is the predicted one): kRuns runs per grade and latitude, run indices
// 0..kRuns−1 under the fixed seed kSeed (issue 18's number, chosen before the first run, never
// changed). Each run draws its attitude (roll, pitch uniform in ±10°, heading uniform) from its
// own dispersion stream and its IMU errors from the error model (models/imu/error_model.hpp)
// with the grade preset as it is: turn-on biases, flicker bias instability, white noise,
// scale factors, misalignments, g-sensitivity, quantization. The prediction is first order in
// those errors (predicted_errors() below); quantization is left out (with the residual carried,
// the sums' error is below half an LSB, < 1e-5 m/s² and < 1e-7 rad/s over 120 s).
// Statistic: the normalized error squared ε = δψᵀ P⁻¹ δψ summed over the runs is χ²(n·kRuns)
// for a correct P (n = 3 with a gyrocompass heading, n = 2 for the level block otherwise).
// Bounds: two-sided 99.9 % χ² quantiles (Boost.Math). With 15 grade–latitude cases a correct
// prediction fails one of them with probability < 1.5 %; a level or heading σ wrong by 10 %
// moves the sum by 20 %, 4–5 standard deviations at kRuns = 400. The rows are not independent:
// the latitudes of a grade reuse its runs' draws, and the error model draws the same normals
// for every grade, scaled by its σ, so the rows' measured/predicted ratios move together from
// seed to seed (seeds 1, 2, 3 and kSeed gave level RMS / σ from 0.93 to 1.05, heading
// 0.94 to 1.02; the figures of the report come from kSeed).
// A swaying base (aircraft/ground_sway.hpp) with an error-free IMU is checked the same way with
// the base motion's share of the errors (base_motion_errors()), 100 runs.

#include <gtest/gtest.h>

#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "aircraft/ground_sway.hpp"
#include "core/attitude.hpp"
#include "core/error.hpp"
#include "core/random.hpp"
#include "core/units.hpp"
#include "earth/earth.hpp"
#include "earth/wgs84.hpp"
#include "imu/error_model.hpp"
#include "imu/grades.hpp"
#include "nav/coarse_alignment.hpp"
#include "nav/error_state.hpp"
#include "nav/inverse_ins.hpp"
#include "allocation_counter.hpp"  // this program counts its heap allocations
#include "test_support.hpp"

namespace navmc::nav {
namespace {

using units::kDeg_rad;
constexpr double kPi = std::numbers::pi;
constexpr double kOmega = wgs84::kOmegaIE_rps;
constexpr Ticks kPeriod = 10'000'000;  // 100 Hz, the project's truth and IMU rate
constexpr double kDt = 0.01;
constexpr double kAlignT_s = 120.0;    // a typical coarse-alignment interval
constexpr int kSamples = 12'000;       // kAlignT_s / kDt
constexpr int kRuns = 400;
// The campaign seed (issue 18's number); NAVMC_ALIGNMENT_SEED overrides it to study the spread
// over seeds.
const std::uint64_t kSeed =
    std::getenv("NAVMC_ALIGNMENT_SEED") ? std::strtoull(std::getenv("NAVMC_ALIGNMENT_SEED"), nullptr, 10) : 18;
constexpr double kChi2Probability = 0.999;  // two-sided, see the file notes

/// Error-free alignment: the inverse INS's increments equal ∫ω dt, ∫f dt to O(dt³) per step
/// (inverse_ins.hpp) and the sums of 12 000 of them round to ~1e-12 relative.
constexpr double kExactTol_rad = 1e-9;

earth::Lla site(double lat_deg, double h_m = 0.0) { return {lat_deg * kDeg_rad, 0.3, h_m}; }

Mat3 attitude(double roll_deg, double pitch_deg, double yaw_deg) {
  return att::dcm_from_euler({roll_deg * kDeg_rad, pitch_deg * kDeg_rad, yaw_deg * kDeg_rad});
}

/// The true increments of a unit at rest over one step dt: Δθ = C_n_b ω_ie_n dt, Δv = −C_n_b g_n dt
/// (constant in body axes: the body does not turn relative to the Earth).
ImuIncrement rest_increment(const Mat3& C_b_n, const earth::Lla& p, double dt) {
  ImuIncrement inc;
  inc.dtheta_ib_b = C_b_n.transpose() * earth::omega_ie_n(p.lat) * dt;
  inc.dv_ib_b = -C_b_n.transpose() * earth::gravity_n(p.lat, p.h) * dt;
  return inc;
}

/// The sums over kAlignT_s of the inverse INS's increments of a truth at rest.
AlignmentSums inverse_ins_sums(const Mat3& C_b_n, const earth::Lla& p) {
  earth::Pva rest;
  rest.pos = p;
  rest.q_b_n = att::quat_from_dcm(C_b_n);
  const std::vector<earth::Pva> truth(kSamples + 1, rest);
  AlignmentSums s;
  for (const ImuIncrement& inc : inverse_ins({}, truth, kDt)) s.add(inc, kDt);
  return s;
}

AlignmentSums sums_of(const ImuIncrement& inc, int n, double dt) {
  AlignmentSums s;
  for (int k = 0; k < n; ++k) s.add(inc, dt);
  return s;
}

Vec3 error_of(const CoarseAlignment& a, const Mat3& C_true) {
  return attitude_error_n(a.q_b_n, att::quat_from_dcm(C_true));
}

// ---------------------------------------------------------------------------------------------
// (a) error-free increments

TEST(CoarseAlignment, ErrorFreeIncrementsGiveTheAttitudeAtAnyLatitudeAndHeading) {
  // GIVEN a unit at rest, its truth turned into increments by the inverse INS, on and above the
  // ellipsoid (800 m: the plumb line tilts by ~6e-7 rad there, which the levelling must keep)
  const double lats[] = {-60.0, -20.0, 0.0, 30.0, 45.0, 70.0, 85.0};
  const double atts[][3] = {{0, 0, 0}, {10, -10, 37}, {-10, 10, -120}, {5, -7, 179.5}, {-3, 9, -90}, {8, 8, 260}};
  for (double lat : lats) {
    for (const auto& e : atts) {
      for (double h : {0.0, 800.0}) {
        const Mat3 C = attitude(e[0], e[1], e[2]);
        // WHEN aligned with no declared sensor errors
        const CoarseAlignment a = coarse_align(inverse_ins_sums(C, site(lat, h)), site(lat, h), {});
        // THEN the heading is gyrocompassed and the attitude is the truth
        ASSERT_EQ(a.heading_source, HeadingSource::gyrocompass) << lat;
        EXPECT_LT(att::angle_between(a.q_b_n, att::quat_from_dcm(C)), kExactTol_rad)
            << "lat " << lat << " h " << h << " rpy " << e[0] << " " << e[1] << " " << e[2];
        EXPECT_NEAR(a.specific_force_mismatch_mps2, 0.0, 1e-9);
      }
    }
  }
}

TEST(CoarseAlignment, InverseInsIncrementsOfARestingUnitAreTheConstantRates) {
  // The Monte Carlo below sums the constant increments of rest_increment(); the inverse INS of a
  // resting truth gives the same sums (the two-sample terms cancel for constant increments).
  const Mat3 C = attitude(7, -4, 123);
  const earth::Lla p = site(45, 300);
  const AlignmentSums a = inverse_ins_sums(C, p);
  const AlignmentSums b = sums_of(rest_increment(C, p, kDt), kSamples, kDt);
  // (each Δθ of ~7e-7 rad comes out of a quaternion logarithm rounded to ~1e-16 rad: ~1e-10
  // relative; a heading error of ~1e-10 rad)
  EXPECT_LT((a.dv_ib_b - b.dv_ib_b).norm(), 1e-11 * b.dv_ib_b.norm());
  EXPECT_LT((a.dtheta_ib_b - b.dtheta_ib_b).norm(), 1e-9 * b.dtheta_ib_b.norm());
}

// ---------------------------------------------------------------------------------------------
// (b) known biases

/// Sums of a resting unit with constant bias b_a_n [m/s²], b_g_n [rad/s] given in NED.
AlignmentSums biased_sums(const Mat3& C_b_n, const earth::Lla& p, const Vec3& b_a_n, const Vec3& b_g_n) {
  ImuIncrement inc = rest_increment(C_b_n, p, kDt);
  inc.dv_ib_b += C_b_n.transpose() * b_a_n * kDt;
  inc.dtheta_ib_b += C_b_n.transpose() * b_g_n * kDt;
  return sums_of(inc, kSamples, kDt);
}

/// eq. 1–2: δψ_N = −b_E/g, δψ_E = b_N/g, δψ_D = −b_g,E/(Ω cos L) + tan L b_a,E/g.
Vec3 expected_bias_error(const earth::Lla& p, const Vec3& b_a_n, const Vec3& b_g_n) {
  const double g = earth::gravity_n(p.lat, p.h).norm();
  return {-b_a_n.y() / g, b_a_n.x() / g,
          -b_g_n.y() / (kOmega * std::cos(p.lat)) + std::tan(p.lat) * b_a_n.y() / g};
}

/// "A few per cent": the first-order relations against the exact nonlinear alignment, relative
/// to each component, plus the second-order floor (δf/g)² ≈ 1e-6 rad for the 1 mg biases below.
constexpr double kBiasRelTol = 0.02;
constexpr double kBiasAbsTol_rad = 3e-6;

void expect_bias_errors(const Vec3& b_a_n, const Vec3& b_g_n) {
  const Mat3 C = attitude(4, -6, 30);
  for (double lat : {0.0, 45.0, 70.0}) {
    const earth::Lla p = site(lat, 0.0);
    const CoarseAlignment a = coarse_align(biased_sums(C, p, b_a_n, b_g_n), p, {});
    ASSERT_EQ(a.heading_source, HeadingSource::gyrocompass);
    const Vec3 got = error_of(a, C), want = expected_bias_error(p, b_a_n, b_g_n);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(got[i], want[i], kBiasRelTol * std::abs(want[i]) + kBiasAbsTol_rad)
          << "lat " << lat << " axis " << i << " got " << got.transpose() << " want " << want.transpose();
    }
  }
}

TEST(CoarseAlignment, AccelerometerBiasTiltsTheLevelByMinusEastAndPlusNorthOverG) {
  // GIVEN a 1 mg north and −0.7 mg east accelerometer bias (and 0.5 mg down, which only changes
  // |f|): THEN δψ_N = −b_E/g = +7e-4 rad, δψ_E = +b_N/g = +1e-3 rad (a north bias reads as a
  // pitch-up of a north-pointing body), and the heading takes tan L · b_E/g through the vertical
  // Earth rate.
  expect_bias_errors(Vec3(1.0, -0.7, 0.5) * units::kMilliG_mps2, Vec3::Zero());
}

TEST(CoarseAlignment, EastGyroBiasTurnsTheHeadingWestByBiasOverHorizontalEarthRate) {
  // GIVEN a 0.03 °/h east gyro bias (and north and down ones, which do not enter): THEN
  // δψ_D = −b_E/(Ω cos L) (−2.8e-3 rad at 0°, −5.5e-3 rad at 70°): the measured rate points
  // east of north, and taking it for north puts the heading estimate west of the truth.
  expect_bias_errors(Vec3::Zero(), Vec3(0.02, 0.03, -0.01) * units::kDegPerHour_radps);
  const earth::Lla p = site(45.0);
  const Mat3 C = attitude(0, 0, 0);
  const CoarseAlignment a =
      coarse_align(biased_sums(C, p, Vec3::Zero(), Vec3(0.0, 0.03, 0.0) * units::kDegPerHour_radps), p, {});
  EXPECT_LT(a.euler.yaw, 0.0);  // west
}

TEST(CoarseAlignment, BothBiasesAddWithTheTanLatitudeCoupling) {
  expect_bias_errors(Vec3(-0.4, 0.8, 0.0) * units::kMilliG_mps2, Vec3(0.0, -0.02, 0.0) * units::kDegPerHour_radps);
}

// ---------------------------------------------------------------------------------------------
// The predicted covariance

TEST(CoarseAlignment, IsotropicErrorsGiveTheTextbookSigmas) {
  // GIVEN per-axis biases σ_a, σ_g and white noise VRW, ARW
  const double sa = 50.0 * units::kMicroG_mps2, sg = 0.01 * units::kDegPerHour_radps;
  const double vrw = 30.0 * units::kMicroG_mps2, arw = 0.003 * units::kDegPerRootHour_radprts;
  const AlignmentSensorErrors e = AlignmentSensorErrors::from_sigmas(sa, sg, vrw, arw);
  for (double lat : {0.0, 45.0, 70.0, -30.0}) {
    const earth::Lla p = site(lat);
    const Mat3 C = attitude(6, -9, 211);
    const CoarseAlignment a = coarse_align(sums_of(rest_increment(C, p, kDt), kSamples, kDt), p, e);
    // THEN level σ² = (σ_a² + VRW²/T)/g², heading σ² = (σ_g² + ARW²/T)/(Ω cos L)² + tan²L · level σ²,
    // Cov(N, D) = −tan L · level σ² (eq. 1–2 with isotropic errors)
    const double g = earth::gravity_n(p.lat, p.h).norm();
    const double lv = (sa * sa + vrw * vrw / kAlignT_s) / (g * g);
    const double hc = (sg * sg + arw * arw / kAlignT_s) / std::pow(kOmega * std::cos(p.lat), 2);
    const double t = std::tan(p.lat);
    const double tol = 1e-9;  // relative: the same algebra by another route
    EXPECT_NEAR(a.P_psi_n(0, 0), lv, tol * lv);
    EXPECT_NEAR(a.P_psi_n(1, 1), lv, tol * lv);
    EXPECT_NEAR(a.P_psi_n(2, 2), hc + t * t * lv, tol * (hc + t * t * lv));
    EXPECT_NEAR(a.P_psi_n(0, 2), -t * lv, tol * lv);
    EXPECT_NEAR(a.P_psi_n(0, 1), 0.0, tol * lv);
    EXPECT_NEAR(a.P_psi_n(1, 2), 0.0, tol * lv);
    EXPECT_DOUBLE_EQ(a.gyrocompass_sigma_rad, std::sqrt(a.P_psi_n(2, 2)));
  }
}

/// δψ of the alignment against `C` after perturbing f̄ (j < 3) or ω̄ (j >= 3) along axis j by h,
/// or the external heading (j = 6).
Vec3 perturbed_error(const AlignmentSums& base, const earth::Lla& p, const Mat3& C, int j, double h,
                     const std::optional<ExternalHeading>& ext, const CoarseAlignmentConfig& cfg) {
  AlignmentSums s = base;
  std::optional<ExternalHeading> x = ext;
  if (j < 3) s.dv_ib_b[j] += h * s.duration_s;
  else if (j < 6) s.dtheta_ib_b[j - 3] += h * s.duration_s;
  else x->heading_rad += h;
  return error_of(coarse_align(s, p, {}, cfg, x), C);
}

void expect_covariance_is_the_numerical_one(const std::optional<ExternalHeading>& ext, const CoarseAlignmentConfig& cfg) {
  // GIVEN anisotropic, correlated errors of the means in body axes (so the resolution C P Cᵀ
  // matters) and a tilted body at 800 m
  const earth::Lla p = site(52.0, 800.0);
  const Mat3 C = attitude(9, -7, 63);
  const AlignmentSums base = sums_of(rest_increment(C, p, kDt), kSamples, kDt);
  Mat3 Lf, Lw;
  Lf << 3, 0, 0, 1, 2, 0, -1, 0.5, 4;
  Lw << 1, 0, 0, 0.3, 2, 0, 0.2, -0.4, 1.5;
  AlignmentSensorErrors e;
  e.accel_cov_b = Lf * Lf.transpose() * 1e-8;  // (1e-4 m/s²)²
  e.gyro_cov_b = Lw * Lw.transpose() * 1e-18;  // (1e-9 rad/s)²
  // WHEN the Jacobian of δψ is taken by central differences of the nonlinear alignment
  Eigen::Matrix<double, 3, 7> J = Eigen::Matrix<double, 3, 7>::Zero();
  const double hs[] = {1e-6, 1e-6, 1e-6, 1e-9, 1e-9, 1e-9, 1e-6};  // [m/s²], [rad/s], [rad]
  for (int j = 0; j < (ext ? 7 : 6); ++j) {
    J.col(j) = (perturbed_error(base, p, C, j, hs[j], ext, cfg) - perturbed_error(base, p, C, j, -hs[j], ext, cfg)) /
               (2.0 * hs[j]);
  }
  Eigen::Matrix<double, 7, 7> S = Eigen::Matrix<double, 7, 7>::Zero();
  S.block<3, 3>(0, 0) = e.accel_cov_b;
  S.block<3, 3>(3, 3) = e.gyro_cov_b;
  if (ext) S(6, 6) = ext->sigma_rad * ext->sigma_rad;
  const Mat3 P_num = J * S * J.transpose();
  // THEN the analytic P (eq. 1–3) is J Σ Jᵀ (central differences: truncation ~h² relative,
  // rounding ~1e-16 rad / 1e-7 rad)
  const CoarseAlignment a = coarse_align(base, p, e, cfg, ext);
  EXPECT_LT((a.P_psi_n - P_num).norm(), 1e-6 * P_num.norm()) << "\nanalytic\n" << a.P_psi_n << "\nnumerical\n" << P_num;
}

TEST(CoarseAlignment, GyrocompassCovarianceIsTheNumericalJacobianPropagated) {
  expect_covariance_is_the_numerical_one(std::nullopt, {});
}

TEST(CoarseAlignment, ExternalHeadingCovarianceIsTheNumericalJacobianPropagated) {
  CoarseAlignmentConfig cfg;
  cfg.heading_policy = HeadingPolicy::external_only;
  expect_covariance_is_the_numerical_one(ExternalHeading{63.0 * kDeg_rad, 2.0 * kDeg_rad}, cfg);
}

// ---------------------------------------------------------------------------------------------
// (c), (d) Monte Carlo over the grade presets

/// First-order covariance of (M − I) x for the triad's linear errors M = C_m N (I + S + X)
/// (error_model.hpp), each drawn per axis with the configured σ: misalignment θ_m × x,
/// non-orthogonality (lower triangle), scale factor diag(s) x, cross-coupling X x.
Mat3 linear_error_covariance(const imu::TriadErrorConfig& c, const Vec3& x) {
  Mat3 P = c.misalignment_rad * c.misalignment_rad * (x.squaredNorm() * Mat3::Identity() - x * x.transpose());
  const double no2 = c.non_orthogonality_rad * c.non_orthogonality_rad;
  P(1, 1) += no2 * x.x() * x.x();
  P(2, 2) += no2 * (x.x() * x.x() + x.y() * x.y());
  for (int i = 0; i < 3; ++i) {
    P(i, i) += c.scale_factor * c.scale_factor * x[i] * x[i];
    P(i, i) += c.cross_coupling * c.cross_coupling * (x.squaredNorm() - x[i] * x[i]);
  }
  return P;
}

/// Variance of a triad axis's bias averaged over [0, T] from turn-on: repeatability (constant),
/// flicker (each Gauss–Markov component of τ_i = τ_min/10 · 10^i and variance σ_i², the mean of
/// which over T has variance σ_i² · 2(r − 1 + e^{−r})/r², r = T/τ_i) and rate random walk
/// started at 0 (K² T/3).
double bias_mean_variance(const imu::TriadErrorConfig& c, double T) {
  double v = c.bias_repeatability * c.bias_repeatability;
  const int n = imu::flicker_components(c);
  for (int i = 0; i < n; ++i) {
    const double tau = c.flicker_tau_min_s / 10.0 * std::pow(10.0, i);
    const double r = T / tau;
    v += imu::flicker_variance(c) / n * 2.0 * (r - 1.0 + std::exp(-r)) / (r * r);
  }
  return v + c.rate_random_walk * c.rate_random_walk * T / 3.0;
}

/// What the engine will hand the alignment for an IMU of configuration `c`, at the measured
/// means f̄, ω̄ (first order in the errors).
AlignmentSensorErrors predicted_errors(const imu::ImuErrorConfig& c, const Vec3& f, const Vec3& w, double T) {
  AlignmentSensorErrors e;
  e.accel_cov_b = linear_error_covariance(c.accel, f) + bias_mean_variance(c.accel, T) * Mat3::Identity();
  e.gyro_cov_b = linear_error_covariance(c.gyro, w) + bias_mean_variance(c.gyro, T) * Mat3::Identity() +
                 c.gyro_g_sensitivity * c.gyro_g_sensitivity * f.squaredNorm() * Mat3::Identity();
  e.accel_noise_density = c.accel.noise_density;
  e.gyro_noise_density = c.gyro.noise_density;
  return e;
}

struct CaseResult {
  std::string grade;
  double lat_deg = 0.0;
  int accepted = 0;             ///< runs whose gyrocompassing was accepted
  double nees_level = 0.0;      ///< Σ over runs of the level block's ε (2 dof)
  double nees_full = 0.0;       ///< Σ over accepted runs of ε (3 dof)
  double pred_level_var = 0.0;  ///< mean over runs of (P_NN + P_EE)/2
  double meas_level_ms = 0.0;   ///< mean over runs of (e_N² + e_E²)/2
  double pred_heading_var = 0.0;  ///< mean gyrocompass σ²
  double meas_heading_ms = 0.0;   ///< accepted runs: mean e_D²
  double forced_heading_ms = 0.0; ///< every run, gyrocompassing forced (limit +∞): mean e_D²
  GyrocompassStatus status_run0 = GyrocompassStatus::not_levelled;
};

CaseResult monte_carlo(const imu::GradePreset& grade, double lat_deg, int runs) {
  CaseResult r;
  r.grade = grade.name;
  r.lat_deg = lat_deg;
  const earth::Lla p = site(lat_deg, 100.0);
  CoarseAlignmentConfig forced;
  forced.max_heading_sigma_rad = std::numeric_limits<double>::infinity();
  for (int run = 0; run < runs; ++run) {
    RandomStream attitude_draws({kSeed, static_cast<std::uint64_t>(run), StreamSource::dispersion_sampling, 0});
    const double roll = (2.0 * attitude_draws.uniform() - 1.0) * 10.0;
    const double pitch = (2.0 * attitude_draws.uniform() - 1.0) * 10.0;
    const double yaw = (2.0 * attitude_draws.uniform() - 1.0) * 180.0;
    const Mat3 C = attitude(roll, pitch, yaw);
    const ImuIncrement truth = rest_increment(C, p, kDt);
    imu::ImuErrorModel unit(grade.config, kSeed, static_cast<std::uint64_t>(run), 0, kPeriod);
    AlignmentSums s;
    for (int k = 0; k < kSamples; ++k) s.add(unit.apply(truth), kDt);
    const AlignmentSensorErrors e =
        predicted_errors(grade.config, s.dv_ib_b / s.duration_s, s.dtheta_ib_b / s.duration_s, s.duration_s);

    const CoarseAlignment a = coarse_align(s, p, e);
    if (run == 0) r.status_run0 = a.gyrocompass;
    r.pred_heading_var += a.gyrocompass_sigma_rad * a.gyrocompass_sigma_rad / runs;
    const CoarseAlignment forced_a = coarse_align(s, p, e, forced);
    r.forced_heading_ms += std::pow(error_of(forced_a, C).z(), 2) / runs;
    // The level block: from the gyrocompass attitude when accepted, else levelled with the true
    // heading supplied (so that the NE block of P and of the error share the true NED axes).
    const CoarseAlignment level = a.heading_determined()
                                      ? a
                                      : coarse_align(s, p, e, {}, ExternalHeading{yaw * kDeg_rad, 1e-3});
    const Vec3 err = error_of(level, C);
    const Eigen::Matrix2d Ph = level.P_psi_n.topLeftCorner<2, 2>();
    const Eigen::Vector2d eh = err.head<2>();
    r.nees_level += eh.dot(Ph.ldlt().solve(eh));
    r.pred_level_var += 0.5 * Ph.trace() / runs;
    r.meas_level_ms += 0.5 * eh.squaredNorm() / runs;
    if (a.gyrocompass == GyrocompassStatus::accepted) {
      ++r.accepted;
      r.nees_full += err.dot(a.P_psi_n.ldlt().solve(err));
      r.meas_heading_ms += err.z() * err.z();
    }
  }
  if (r.accepted > 0) r.meas_heading_ms /= r.accepted;
  return r;
}

void expect_chi2(double sum, int dof, const std::string& what) {
  const boost::math::chi_squared chi(dof);
  const double lo = boost::math::quantile(chi, 0.5 * (1.0 - kChi2Probability));
  const double hi = boost::math::quantile(chi, 0.5 * (1.0 + kChi2Probability));
  EXPECT_GE(sum, lo) << what << ": Σε = " << sum << " below the χ²(" << dof << ") bound " << lo;
  EXPECT_LE(sum, hi) << what << ": Σε = " << sum << " above the χ²(" << dof << ") bound " << hi;
}

const std::vector<CaseResult>& monte_carlo_results() {
  static const std::vector<CaseResult> results = [] {
    std::vector<CaseResult> out;
    for (const imu::GradePreset& g : imu::grade_presets()) {
      for (double lat : {0.0, 45.0, 70.0}) out.push_back(monte_carlo(g, lat, kRuns));
    }
    return out;
  }();
  return results;
}

double deg(double var_rad2) { return std::sqrt(var_rad2) / kDeg_rad; }

TEST(CoarseAlignmentMonteCarlo, ErrorsSpreadAsPredictedForEveryGradeAndLatitude) {
  const auto& results = monte_carlo_results();
  std::printf("\nCoarse alignment over %.0f s, %d runs per row (seed %llu): predicted σ and measured RMS [deg]\n",
              kAlignT_s, kRuns, static_cast<unsigned long long>(kSeed));
  std::printf("%-16s %5s | %10s %10s | %11s %11s %11s | %s\n", "grade", "lat", "level σ", "level RMS",
              "heading σ", "heading RMS", "forced RMS", "gyrocompass (run 0), accepted runs");
  for (const CaseResult& r : results) {
    char heading[32];
    if (r.accepted > 0) std::snprintf(heading, sizeof heading, "%11.4f", deg(r.meas_heading_ms));
    else std::snprintf(heading, sizeof heading, "%11s", "not determ.");
    std::printf("%-16s %5.0f | %10.5f %10.5f | %11.4g %s %11.3g | %s, %d/%d\n", r.grade.c_str(), r.lat_deg,
                deg(r.pred_level_var), deg(r.meas_level_ms), deg(r.pred_heading_var), heading,
                deg(r.forced_heading_ms), to_string(r.status_run0), r.accepted, kRuns);
  }
  for (const CaseResult& r : results) {
    const std::string what = r.grade + " at " + std::to_string(static_cast<int>(r.lat_deg)) + "°";
    expect_chi2(r.nees_level, 2 * kRuns, what + ", level");
    if (r.accepted == kRuns) expect_chi2(r.nees_full, 3 * kRuns, what + ", level and heading");
    else EXPECT_EQ(r.accepted, 0) << what << ": the verdict must not depend on the run's draw";
  }
}

TEST(CoarseAlignmentMonteCarlo, MemsGradesCannotGyrocompassAt45DegreesNavigationGradeCan) {
  // GIVEN each grade's predicted errors at 45° (runs 0..19 of the Monte Carlo above), WHEN
  // aligned, THEN a navigation-grade unit gyrocompasses in every run and every MEMS grade is
  // reported unable (its gyro errors are tens to thousands of times the 0.9 °/h that a 5°
  // heading needs at 45°, Ω cos L ≈ 10.6 °/h)
  constexpr int kVerdictRuns = 20;
  for (const imu::GradePreset& g : imu::grade_presets()) {
    const CaseResult r = monte_carlo(g, 45.0, kVerdictRuns);
    if (r.grade == "navigation") {
      EXPECT_EQ(r.accepted, kVerdictRuns) << r.grade;
      EXPECT_LT(deg(r.pred_heading_var), 0.2) << r.grade;
    } else if (r.grade == "tactical_mems" || r.grade == "industrial_mems" || r.grade == "consumer") {
      EXPECT_EQ(r.accepted, 0) << r.grade;
      EXPECT_EQ(r.status_run0, GyrocompassStatus::sigma_above_limit) << r.grade;
      EXPECT_GT(deg(r.pred_heading_var), 5.0) << r.grade;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// A swaying base (models/aircraft/ground_sway.hpp)

/// The base motion's share of the errors of the interval means, for an interval T much longer
/// than the modes' correlation times 1/(ζω) (< 4 s here): per mode i of shape R_i, T_i
///  - the net rotation over T, (θ(T) − θ(0))/T, adds 2 R_i R_iᵀ/T² to the rate (the two
///    ends independent);
///  - the net velocity change, (ḋ(T) − ḋ(0))/T, adds 2 ω_i² T_i T_iᵀ/T² to the specific force
///    (Var η̇ ≈ ω² for a lightly damped mode);
///  - the mean tilt θ̄ (Var = R_i R_iᵀ · 4ζ_i/(ω_i T), the mode's spectrum at zero frequency)
///    turns the sensed f and ω: δf = f × θ̄, δω = ω × θ̄.
/// The mean tilt and the net rotation are uncorrelated (a stationary mode is time-reversible).
AlignmentSensorErrors base_motion_errors(const aircraft::GroundSwayConfig& c, const Vec3& f, const Vec3& w, double T) {
  Mat3 tilt = Mat3::Zero();
  AlignmentSensorErrors e;
  for (const aircraft::SwayModes* fam : {&c.engine, &c.gust}) {
    for (int i = 0; i < fam->num_modes; ++i) {
      const aircraft::SwayMode& m = fam->modes[static_cast<std::size_t>(i)];
      const double omega = 2.0 * kPi * m.frequency_hz;
      e.gyro_cov_b += 2.0 * m.rotation_rad * m.rotation_rad.transpose() / (T * T);
      e.accel_cov_b += 2.0 * omega * omega * m.translation_m * m.translation_m.transpose() / (T * T);
      tilt += m.rotation_rad * m.rotation_rad.transpose() * 4.0 * m.damping_ratio / (omega * T);
    }
  }
  const Mat3 Sf = att::skew(f), Sw = att::skew(w);
  e.accel_cov_b += Sf * tilt * Sf.transpose();
  e.gyro_cov_b += Sw * tilt * Sw.transpose();
  return e;
}

TEST(CoarseAlignmentOnSwayingBase, ErrorsAgainstTheParkedAttitudeAreTheBaseMotionsPrediction) {
  // GIVEN an error-free IMU on a parked aircraft at 45° with the default sway (engines running,
  // gusty crosswind), 100 runs of kAlignT_s at 100 Hz, increments from the inverse INS
  aircraft::GroundSwayConfig c;
  c.rest = site(45.0, 100.0);
  c.heading_rad = 70.0 * kDeg_rad;
  c.pitch_rad = -1.5 * kDeg_rad;
  c.roll_rad = 2.0 * kDeg_rad;
  const Mat3 C_p_n = c.q_p_n().toRotationMatrix();
  const int runs = 100;
  double nees = 0.0, heading_ms = 0.0, level_ms = 0.0, heading_var = 0.0, level_var = 0.0;
  for (int run = 0; run < runs; ++run) {
    const auto truth = aircraft::ground_sway_truth(c, kPeriod, static_cast<Ticks>(kAlignT_s) * kTicksPerSecond, kSeed,
                                                   static_cast<std::uint64_t>(run));
    std::vector<earth::Pva> pva;
    for (const auto& s : truth) pva.push_back(s.pva);
    AlignmentSums s;
    for (const ImuIncrement& inc : inverse_ins({}, pva, kDt)) s.add(inc, kDt);
    // WHEN coarse-aligned with the base motion declared as the only error
    const AlignmentSensorErrors e =
        base_motion_errors(c, s.dv_ib_b / s.duration_s, s.dtheta_ib_b / s.duration_s, s.duration_s);
    const CoarseAlignment a = coarse_align(s, c.rest, e);
    ASSERT_EQ(a.heading_source, HeadingSource::gyrocompass);
    const Vec3 err = error_of(a, C_p_n);
    nees += err.dot(a.P_psi_n.ldlt().solve(err));
    heading_ms += err.z() * err.z() / runs;
    level_ms += 0.5 * err.head<2>().squaredNorm() / runs;
    heading_var += a.P_psi_n(2, 2) / runs;
    level_var += 0.5 * (a.P_psi_n(0, 0) + a.P_psi_n(1, 1)) / runs;
  }
  std::printf("\nSwaying base, error-free IMU, %.0f s at 45°: level σ %.2e rad (RMS %.2e), heading σ %.3f° "
              "(RMS %.3f°)\n",
              kAlignT_s, std::sqrt(level_var), std::sqrt(level_ms), deg(heading_var), deg(heading_ms));
  // THEN the errors against the parked attitude spread as predicted (χ² of 3 × 100, 99.9 %),
  // and the sway, not a navigation-grade sensor, sets a 2-minute gyrocompass's heading error
  expect_chi2(nees, 3 * runs, "swaying base");
  EXPECT_GT(deg(heading_var), 0.2);
}

// ---------------------------------------------------------------------------------------------
// Verdicts, fallback, rules

AlignmentSensorErrors navigation_like() {
  return AlignmentSensorErrors::from_sigmas(30.0 * units::kMicroG_mps2, 0.01 * units::kDegPerHour_radps,
                                            20.0 * units::kMicroG_mps2, 0.002 * units::kDegPerRootHour_radprts);
}

TEST(CoarseAlignment, NearThePoleGyrocompassingIsRefusedAndTheExternalHeadingUsed) {
  // GIVEN a navigation-like unit 0.05° from the north pole (Ω cos L = 6.4e-8 rad/s, 0.013 °/h)
  const earth::Lla p = site(89.95);
  const Mat3 C = attitude(2, 3, 140);
  const AlignmentSums s = sums_of(rest_increment(C, p, kDt), kSamples, kDt);
  // WHEN aligned without and with a magnetic heading of 2° σ
  const CoarseAlignment none = coarse_align(s, p, navigation_like());
  const ExternalHeading mag{141.0 * kDeg_rad, 2.0 * kDeg_rad};
  const CoarseAlignment ext = coarse_align(s, p, navigation_like(), {}, mag);
  // THEN gyrocompassing is refused for its σ, the heading is either not determined (uniform
  // variance) or the external one with its σ, and the level is the same
  EXPECT_EQ(none.gyrocompass, GyrocompassStatus::sigma_above_limit);
  EXPECT_GT(none.gyrocompass_sigma_rad, 5.0 * kDeg_rad);
  EXPECT_EQ(none.heading_source, HeadingSource::none);
  EXPECT_FALSE(none.heading_determined());
  EXPECT_DOUBLE_EQ(none.P_psi_n(2, 2), kPi * kPi / 3.0);
  EXPECT_NEAR(none.euler.roll, 2.0 * kDeg_rad, 1e-9);
  EXPECT_NEAR(none.euler.pitch, 3.0 * kDeg_rad, 1e-9);
  EXPECT_EQ(ext.heading_source, HeadingSource::external);
  EXPECT_NEAR(ext.euler.yaw, 141.0 * kDeg_rad, 1e-12);
  EXPECT_NEAR(ext.euler.roll, 2.0 * kDeg_rad, 1e-9);
  EXPECT_NEAR(std::sqrt(ext.P_psi_n(2, 2)), 2.0 * kDeg_rad, 1e-3 * 2.0 * kDeg_rad);
  EXPECT_NEAR(error_of(ext, C).z(), 1.0 * kDeg_rad, 1e-6);
}

TEST(CoarseAlignment, AtThePoleThereIsNoHorizontalEarthRate) {
  const earth::Lla p{0.5 * kPi, 0.0, 0.0};
  const Mat3 C = attitude(1, -2, 30);
  const CoarseAlignment a = coarse_align(sums_of(rest_increment(C, p, kDt), kSamples, kDt), p, {});
  EXPECT_EQ(a.gyrocompass, GyrocompassStatus::no_horizontal_earth_rate);
  EXPECT_EQ(a.heading_source, HeadingSource::none);
  EXPECT_TRUE(std::isinf(a.gyrocompass_sigma_rad));
  EXPECT_NEAR(a.euler.roll, 1.0 * kDeg_rad, 1e-9);
  EXPECT_NEAR(a.euler.pitch, -2.0 * kDeg_rad, 1e-9);
  EXPECT_TRUE(a.P_psi_n.allFinite());
}

TEST(CoarseAlignment, ExternalHeadingOfAnExactUnitGivesTheAttitude) {
  // GIVEN error-free increments on a tilted body at 800 m (plumb-line tilt) and the true heading
  const earth::Lla p = site(-35.0, 800.0);
  const Mat3 C = attitude(-9, 10, -77);
  CoarseAlignmentConfig cfg;
  cfg.heading_policy = HeadingPolicy::external_only;
  const CoarseAlignment a = coarse_align(inverse_ins_sums(C, p), p, navigation_like(), cfg,
                                         ExternalHeading{-77.0 * kDeg_rad, 1.0 * kDeg_rad});
  // THEN the attitude is exact, and gyrocompassing was not attempted but its σ is reported
  EXPECT_EQ(a.heading_source, HeadingSource::external);
  EXPECT_EQ(a.gyrocompass, GyrocompassStatus::not_attempted);
  EXPECT_LT(att::angle_between(a.q_b_n, att::quat_from_dcm(C)), kExactTol_rad);
  EXPECT_GT(a.gyrocompass_sigma_rad, 0.0);
  EXPECT_LT(a.gyrocompass_sigma_rad, 1.0 * kDeg_rad);
}

TEST(CoarseAlignment, AGyroTooPoorForTheLimitFallsBackToTheExternalHeading) {
  // GIVEN 5 °/h gyros (tactical MEMS repeatability) at 45°: predicted heading σ ≈ 27°
  const earth::Lla p = site(45.0);
  const Mat3 C = attitude(0, 0, 10);
  const AlignmentSensorErrors e = AlignmentSensorErrors::from_sigmas(
      1.0 * units::kMilliG_mps2, 5.0 * units::kDegPerHour_radps, 0.0, 0.0);
  const AlignmentSums s = sums_of(rest_increment(C, p, kDt), kSamples, kDt);
  const CoarseAlignment a = coarse_align(s, p, e, {}, ExternalHeading{12.0 * kDeg_rad, 3.0 * kDeg_rad});
  EXPECT_EQ(a.gyrocompass, GyrocompassStatus::sigma_above_limit);
  EXPECT_NEAR(a.gyrocompass_sigma_rad, 5.0 / (15.041 * std::cos(p.lat)), 0.01);
  EXPECT_EQ(a.heading_source, HeadingSource::external);
  EXPECT_NEAR(a.euler.yaw, 12.0 * kDeg_rad, 1e-12);
  // AND a limit raised above the predicted σ accepts the gyrocompass (here exact increments)
  CoarseAlignmentConfig loose;
  loose.max_heading_sigma_rad = 40.0 * kDeg_rad;
  const CoarseAlignment b = coarse_align(s, p, e, loose, ExternalHeading{12.0 * kDeg_rad, 3.0 * kDeg_rad});
  EXPECT_EQ(b.heading_source, HeadingSource::gyrocompass);
  EXPECT_NEAR(b.euler.yaw, 10.0 * kDeg_rad, 1e-9);
}

TEST(CoarseAlignment, NoSpecificForceIsNotLevelled) {
  AlignmentSums s;
  s.duration_s = 10.0;
  s.dtheta_ib_b = Vec3(1e-4, 0.0, 0.0);
  const CoarseAlignment a = coarse_align(s, site(45.0), {});
  EXPECT_FALSE(a.levelled);
  EXPECT_EQ(a.gyrocompass, GyrocompassStatus::not_levelled);
  EXPECT_EQ(a.heading_source, HeadingSource::none);
  EXPECT_TRUE(std::isnan(a.P_psi_n(0, 0)));
}

TEST(CoarseAlignment, BadInputsNameTheirField) {
  const earth::Lla p = site(45.0);
  const AlignmentSums good = sums_of(rest_increment(Mat3::Identity(), p, kDt), 100, kDt);
  AlignmentSums s = good;
  s.duration_s = 0.0;
  EXPECT_EQ(test::expect_config_error([&] { coarse_align(s, p, {}); }).field(), "sums.duration_s");
  s = good;
  s.dv_ib_b.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(test::expect_config_error([&] { coarse_align(s, p, {}); }).field(), "sums.dv_ib_b");
  EXPECT_EQ(test::expect_config_error([&] { coarse_align(good, earth::Lla{2.0, 0.0, 0.0}, {}); }).field(), "site.lat");
  AlignmentSensorErrors e;
  e.gyro_noise_density = -1.0;
  EXPECT_EQ(test::expect_config_error([&] { coarse_align(good, p, e); }).field(), "errors.gyro_noise_density");
  e = {};
  e.accel_cov_b(0, 1) = 1e-6;  // not symmetric
  EXPECT_EQ(test::expect_config_error([&] { coarse_align(good, p, e); }).field(), "errors.accel_cov_b");
  EXPECT_EQ(test::expect_config_error([&] { coarse_align(good, p, {}, {}, ExternalHeading{0.0, 0.0}); }).field(),
            "external.sigma_rad");
  CoarseAlignmentConfig c;
  c.max_heading_sigma_rad = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(test::expect_config_error([&] { coarse_align(good, p, {}, c); }).field(), "max_heading_sigma_rad");
  c = {};
  c.min_specific_force_ratio = 1.0;
  EXPECT_EQ(test::expect_config_error([&] { c.validate(); }).field(), "min_specific_force_ratio");
}

TEST(CoarseAlignment, AlignsWithoutHeapAllocation) {
  const earth::Lla p = site(45.0, 100.0);
  const AlignmentSums s = sums_of(rest_increment(attitude(3, 4, 5), p, kDt), 1000, kDt);
  const AlignmentSensorErrors e = navigation_like();
  const std::optional<ExternalHeading> ext = ExternalHeading{0.1, 0.05};
  const AlignmentSums pole_sums = sums_of(rest_increment(attitude(3, 4, 5), site(89.99), kDt), 1000, kDt);
  CoarseAlignmentConfig only_ext;
  only_ext.heading_policy = HeadingPolicy::external_only;
  const long long before = navmc::test::allocations();
  const CoarseAlignment a = coarse_align(s, p, e);
  const CoarseAlignment b = coarse_align(s, p, e, only_ext, ext);
  const CoarseAlignment c = coarse_align(pole_sums, site(89.99), e);
  const long long after = navmc::test::allocations();
  EXPECT_EQ(after, before);
  EXPECT_EQ(a.heading_source, HeadingSource::gyrocompass);
  EXPECT_EQ(b.heading_source, HeadingSource::external);
  EXPECT_EQ(c.heading_source, HeadingSource::none);
}

}  // namespace
}  // namespace navmc::nav
