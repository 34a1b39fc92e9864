// The truth of a parked aircraft with base sway (models/aircraft/ground_sway.hpp): at rest
// without modes, stationary on average with them, the sway RMS as configured, every field the
// derivative of another, the specific force of the swaying unit averaging to gravity in body
// axes, the inverse INS and the strapdown reproducing the truth, reproducibility, the
// independence of the two excitations' streams, and the rules of the configuration.
//
// Statistics: one fixed key per check (seed kSeed, runs 0..), never tuned. The mean square of a
// lightly damped mode's coordinate over a record of length T has a relative standard error of
// about 1/√(ζωT) (its autocorrelation is e^{−ζω|τ|} cos ωτ, Var(ms) ≈ σ⁴/(ζωT)); bounds are
// kSigmas of that.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "aircraft/ground_sway.hpp"
#include "core/attitude.hpp"
#include "core/error.hpp"
#include "core/units.hpp"
#include "earth/earth.hpp"
#include "nav/inverse_ins.hpp"
#include "nav/strapdown.hpp"
#include "test_support.hpp"

namespace navmc::aircraft {
namespace {

using units::kDeg_rad;
constexpr Ticks kPeriod = 10'000'000;  // 100 Hz, the project's truth rate
constexpr double kDt = 0.01;
constexpr std::uint64_t kSeed = 20210223;  // the project's campaign seed; fixed once
constexpr double kSigmas = 5.0;            // two-sided false alarm ~6e-7 per check

GroundSwayConfig parked() {
  GroundSwayConfig c;
  c.rest = {45.0 * kDeg_rad, 127.0 * kDeg_rad, 200.0};
  c.heading_rad = 70.0 * kDeg_rad;
  c.pitch_rad = -1.5 * kDeg_rad;
  c.roll_rad = 2.0 * kDeg_rad;
  return c;
}

/// The displacement of a sample from the rest point in parked body axes [m].
Vec3 displacement_p(const GroundSwayConfig& c, const TruthSample& s) {
  return c.q_p_n().conjugate() * earth::ned_offset(c.rest, s.pva.pos);
}

/// The rotation vector of the body from its parked attitude [rad] (the NED frame at the displaced
/// point differs from the rest point's by |d|/R < 1e-9 rad, left in).
Vec3 rotation_p(const GroundSwayConfig& c, const TruthSample& s) {
  return att::rotvec_from_quat(c.q_p_n().conjugate() * s.pva.q_b_n);
}

/// f_ib_b of a truth sample (truth.hpp, Groves eq. 5.54).
Vec3 specific_force_b(const TruthSample& s) {
  const earth::Pva& p = s.pva;
  const Vec3 f_n = s.a_eb_n +
                   (2.0 * earth::omega_ie_n(p.pos.lat) + earth::omega_en_n(p.pos, p.v_eb_n)).cross(p.v_eb_n) -
                   earth::gravity_n(p.pos.lat, p.pos.h);
  return p.q_b_n.conjugate() * f_n;
}

/// Relative standard error of the RMS of a sum of independent modes over a record of length T:
/// ½ √(Σ σ_i⁴/(ζ_i ω_i T)) / Σ σ_i², per axis, for the mode amplitudes `amp(i)`.
template <class Amp>
Vec3 rms_relative_se(const SwayModes& m, double T, Amp amp) {
  Vec3 num = Vec3::Zero(), den = Vec3::Zero();
  for (int i = 0; i < m.num_modes; ++i) {
    const SwayMode& sm = m.modes[static_cast<std::size_t>(i)];
    const Vec3 a2 = amp(sm).cwiseAbs2();
    num += a2.cwiseAbs2() / (sm.damping_ratio * 2.0 * std::numbers::pi * sm.frequency_hz * T);
    den += a2;
  }
  Vec3 out;
  for (int k = 0; k < 3; ++k) out[k] = den[k] > 0.0 ? 0.5 * std::sqrt(num[k]) / den[k] : 0.0;
  return out;
}

TEST(GroundSway, WithoutModesTheTruthIsExactlyAtRest) {
  // GIVEN a parked aircraft with no sway
  GroundSwayConfig c = parked();
  c.engine.num_modes = 0;
  c.gust.num_modes = 0;
  // WHEN sampled for 10 s
  const std::vector<TruthSample> truth = ground_sway_truth(c, kPeriod, 10 * kTicksPerSecond, kSeed, 0);
  ASSERT_EQ(truth.size(), 1001u);
  // THEN every sample is the rest point with the parked attitude, and its specific force is
  // exactly −g_n rotated into body axes
  const Vec3 g_n = earth::gravity_n(c.rest.lat, c.rest.h);
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const TruthSample& s = truth[k];
    EXPECT_EQ(s.t, static_cast<Ticks>(k) * kPeriod);
    EXPECT_EQ(s.pva.pos.lat, c.rest.lat);
    EXPECT_EQ(s.pva.pos.lon, c.rest.lon);
    EXPECT_EQ(s.pva.pos.h, c.rest.h);
    EXPECT_EQ(s.pva.v_eb_n, Vec3::Zero());
    EXPECT_EQ(s.a_eb_n, Vec3::Zero());
    EXPECT_EQ(s.omega_nb_b, Vec3::Zero());
    EXPECT_LT(att::angle_between(s.pva.q_b_n, c.q_p_n()), 1e-15);
    EXPECT_LT((specific_force_b(s) + s.pva.q_b_n.conjugate() * g_n).norm(), 1e-14);
  }
}

TEST(GroundSway, IsStationaryOnAverageAndStaysWithinItsAmplitude) {
  // GIVEN the default sway (engines running, gusty crosswind) over 600 s at 100 Hz
  const GroundSwayConfig c = parked();
  const double T = 600.0;
  const std::vector<TruthSample> truth = ground_sway_truth(c, kPeriod, 600 * kTicksPerSecond, kSeed, 0);
  // WHEN the velocity is averaged and the displacement scanned
  Vec3 mean_v = Vec3::Zero(), max_d = Vec3::Zero(), max_v = Vec3::Zero();
  const Mat3 C_n_p = c.q_p_n().conjugate().toRotationMatrix();
  for (const TruthSample& s : truth) {
    const Vec3 v_p = C_n_p * s.pva.v_eb_n;
    mean_v += v_p / static_cast<double>(truth.size());
    max_d = max_d.cwiseMax(displacement_p(c, s).cwiseAbs());
    max_v = max_v.cwiseMax(v_p.cwiseAbs());
  }
  // THEN the mean velocity is the net displacement over T (bounded by 2 max|d|/T) up to the
  // sample mean's end effect (max|v|/N), and no displacement exceeds 6 RMS
  const Vec3 rms = c.translation_rms_m();
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(std::abs(mean_v[i]), 2.0 * max_d[i] / T + max_v[i] / static_cast<double>(truth.size())) << i;
    EXPECT_LE(max_d[i], 6.0 * rms[i]) << i;
    EXPECT_GT(max_d[i], 2.0 * rms[i]) << i;  // and it does sway
  }
}

void expect_rms_as_configured(const GroundSwayConfig& c, const SwayModes& family) {
  const int runs = 8;
  const double T_run = 300.0;
  Vec3 ms_rot = Vec3::Zero(), ms_d = Vec3::Zero();
  long long n = 0;
  for (int run = 0; run < runs; ++run) {
    for (const TruthSample& s : ground_sway_truth(c, kPeriod, 300 * kTicksPerSecond, kSeed, static_cast<std::uint64_t>(run))) {
      ms_rot += rotation_p(c, s).cwiseAbs2();
      ms_d += displacement_p(c, s).cwiseAbs2();
      ++n;
    }
  }
  const Vec3 rms_rot = (ms_rot / static_cast<double>(n)).cwiseSqrt();
  const Vec3 rms_d = (ms_d / static_cast<double>(n)).cwiseSqrt();
  const Vec3 want_rot = c.rotation_rms_rad(), want_d = c.translation_rms_m();
  const Vec3 se_rot = rms_relative_se(family, runs * T_run, [](const SwayMode& m) { return m.rotation_rad; });
  const Vec3 se_d = rms_relative_se(family, runs * T_run, [](const SwayMode& m) { return m.translation_m; });
  for (int i = 0; i < 3; ++i) {
    if (want_rot[i] > 0.0) EXPECT_NEAR(rms_rot[i] / want_rot[i], 1.0, kSigmas * se_rot[i]) << "rotation axis " << i;
    else EXPECT_LT(rms_rot[i], 1e-12) << "rotation axis " << i;
    if (want_d[i] > 0.0) EXPECT_NEAR(rms_d[i] / want_d[i], 1.0, kSigmas * se_d[i]) << "translation axis " << i;
    else EXPECT_LT(rms_d[i], 1e-9) << "translation axis " << i;
  }
}

TEST(GroundSway, EngineSwayRmsIsAsConfigured) {
  GroundSwayConfig c = parked();
  c.gust.num_modes = 0;
  expect_rms_as_configured(c, c.engine);
}

TEST(GroundSway, GustSwayRmsIsAsConfigured) {
  GroundSwayConfig c = parked();
  c.engine.num_modes = 0;
  expect_rms_as_configured(c, c.gust);
}

/// RMS of a difference-quotient residual against the RMS of the quantity, over a sampled truth.
struct Residual {
  double rms_residual = 0.0, rms_value = 0.0;
  double ratio() const { return rms_residual / rms_value; }
};

TEST(GroundSway, VelocityAndAngularRateAreTheDerivativesOfPositionAndAttitude) {
  // GIVEN the default sway sampled at 2 kHz for 4 s (the 25 Hz mode 80 samples a period)
  const GroundSwayConfig c = parked();
  const Ticks period = 500'000;
  const double dt = 5e-4;
  const std::vector<TruthSample> truth = ground_sway_truth(c, period, 4 * kTicksPerSecond, kSeed, 3);
  // WHEN position and attitude are differenced over each step
  Residual v, w;
  for (std::size_t k = 0; k + 1 < truth.size(); ++k) {
    const TruthSample& a = truth[k];
    const TruthSample& b = truth[k + 1];
    // Position difference resolved in the NED frame at the midpoint (a and b differ by ~1e-13 rad).
    const Vec3 dv = earth::ned_offset(a.pva.pos, b.pva.pos) / dt - 0.5 * (a.pva.v_eb_n + b.pva.v_eb_n);
    v.rms_residual += dv.squaredNorm();
    v.rms_value += a.pva.v_eb_n.squaredNorm();
    const Vec3 dw = att::rotvec_from_quat(a.pva.q_b_n.conjugate() * b.pva.q_b_n) / dt - 0.5 * (a.omega_nb_b + b.omega_nb_b);
    w.rms_residual += dw.squaredNorm();
    w.rms_value += a.omega_nb_b.squaredNorm();
  }
  v.rms_residual = std::sqrt(v.rms_residual), v.rms_value = std::sqrt(v.rms_value);
  w.rms_residual = std::sqrt(w.rms_residual), w.rms_value = std::sqrt(w.rms_value);
  // THEN the truth's velocity and body rate are those derivatives: the trapezoid residual of a
  // smooth rate is (ω dt)²/12 of it, 1e-3 for the 25 Hz mode (ECEF rounding of the positions,
  // ~1e-9 m, adds < 1e-4 of the RMS velocity)
  constexpr double kTrapezoidTol = 3e-3;
  EXPECT_LT(v.ratio(), kTrapezoidTol) << v.rms_residual << " of " << v.rms_value;
  EXPECT_LT(w.ratio(), kTrapezoidTol) << w.rms_residual << " of " << w.rms_value;
}

Residual acceleration_residual(Ticks period, std::uint64_t run) {
  const GroundSwayConfig c = parked();
  const double dt = to_seconds(period);
  const std::vector<TruthSample> truth = ground_sway_truth(c, period, 2 * kTicksPerSecond, kSeed, run);
  Residual r;
  for (std::size_t k = 0; k + 1 < truth.size(); ++k) {
    const Vec3 d = (truth[k + 1].pva.v_eb_n - truth[k].pva.v_eb_n) / dt - 0.5 * (truth[k].a_eb_n + truth[k + 1].a_eb_n);
    r.rms_residual += d.squaredNorm();
    r.rms_value += truth[k].a_eb_n.squaredNorm();
  }
  r.rms_residual = std::sqrt(r.rms_residual), r.rms_value = std::sqrt(r.rms_value);
  return r;
}

TEST(GroundSway, AccelerationIsTheDerivativeOfVelocity) {
  // GIVEN the default sway at 1 kHz and 4 kHz
  // WHEN the velocity is differenced
  const Residual coarse = acceleration_residual(1'000'000, 4), fine = acceleration_residual(250'000, 4);
  // THEN a_eb_n is its derivative: the acceleration has a continuous rate (the load is white
  // noise through a second-order filter) whose own rate carries that white noise, so the
  // per-step trapezoid residual is O(dt^1.5) relative: < 1 % at 1 kHz, and 4× finer steps
  // shrink it ~8× (asserted: > 4×); a wrong acceleration would leave a residual that does not
  // shrink
  EXPECT_LT(coarse.ratio(), 0.01) << coarse.rms_residual << " of " << coarse.rms_value;
  EXPECT_LT(fine.ratio(), 0.25 * coarse.ratio()) << "1 kHz " << coarse.ratio() << ", 4 kHz " << fine.ratio();
}

TEST(GroundSway, SwayingUnitSensesGravityInBodyAxesOnAverage) {
  // GIVEN the default sway over 300 s at 100 Hz, turned into increments by the inverse INS
  const GroundSwayConfig c = parked();
  const double T = 300.0;
  const std::vector<TruthSample> truth = ground_sway_truth(c, kPeriod, 300 * kTicksPerSecond, kSeed, 1);
  std::vector<earth::Pva> pva;
  for (const TruthSample& s : truth) pva.push_back(s.pva);
  Vec3 sum_dv = Vec3::Zero(), sum_dtheta = Vec3::Zero();
  for (const ImuIncrement& inc : nav::inverse_ins({}, pva, kDt)) {
    sum_dv += inc.dv_ib_b;
    sum_dtheta += inc.dtheta_ib_b;
  }
  Vec3 mean_f_truth = Vec3::Zero(), max_v = Vec3::Zero(), max_theta = Vec3::Zero();
  const Mat3 C_n_p = c.q_p_n().conjugate().toRotationMatrix();
  for (const TruthSample& s : truth) {
    mean_f_truth += specific_force_b(s) / static_cast<double>(truth.size());
    max_v = max_v.cwiseMax((C_n_p * s.pva.v_eb_n).cwiseAbs());
    max_theta = max_theta.cwiseMax(rotation_p(c, s).cwiseAbs());
  }
  // WHEN averaged over the record
  const Vec3 g_n = earth::gravity_n(c.rest.lat, c.rest.h);
  const Vec3 f_rest = -(C_n_p * g_n);
  const Vec3 w_rest = C_n_p * earth::omega_ie_n(c.rest.lat);
  // THEN the mean specific force is −g_n in the parked axes: the sway's mean acceleration is
  // its velocity change over T (≤ 2 max|v|/T), and its mean tilt θ̄ (σ = θ_rms √(4ζ/(ωT)) per
  // mode, the mode's spectrum at zero frequency) turns g by g·θ̄; the mean rate is the Earth
  // rate plus the net rotation over T (≤ 2 max|θ|/T)
  double tilt_var = 0.0;
  for (const SwayModes* fam : {&c.engine, &c.gust}) {
    for (int i = 0; i < fam->num_modes; ++i) {
      const SwayMode& m = fam->modes[static_cast<std::size_t>(i)];
      tilt_var += m.rotation_rad.squaredNorm() * 4.0 * m.damping_ratio / (2.0 * std::numbers::pi * m.frequency_hz * T);
    }
  }
  const double g = g_n.norm();
  const double f_tol = 2.0 * max_v.norm() / T + kSigmas * g * std::sqrt(tilt_var);
  EXPECT_LT((sum_dv / T - f_rest).norm(), f_tol) << (sum_dv / T).transpose() << " vs " << f_rest.transpose();
  // The sample mean of the truth's own specific force adds the sampling error of the sway's
  // broadband acceleration (its load's spectrum reaches the 50 Hz Nyquist frequency, so 100 Hz
  // samples are nearly independent): kSigmas·RMS(f − f_rest)/√N.
  double ms_dev = 0.0;
  for (const TruthSample& s : truth) ms_dev += (specific_force_b(s) - f_rest).squaredNorm() / static_cast<double>(truth.size());
  EXPECT_LT((mean_f_truth - f_rest).norm(), f_tol + kSigmas * std::sqrt(ms_dev / static_cast<double>(truth.size())));
  EXPECT_NEAR((sum_dv / T).norm(), g, f_tol);
  EXPECT_LT((sum_dtheta / T - w_rest).norm(), 2.0 * max_theta.norm() / T);
}

TEST(GroundSway, InverseInsAndStrapdownReproduceTheTruth) {
  // GIVEN 60 s of default sway at 100 Hz and at 1 kHz
  for (const Ticks period : {kPeriod, Ticks{1'000'000}}) {
    const double dt = to_seconds(period);
    const GroundSwayConfig c = parked();
    const std::vector<TruthSample> truth = ground_sway_truth(c, period, 60 * kTicksPerSecond, kSeed, 2);
    std::vector<earth::Pva> pva;
    for (const TruthSample& s : truth) pva.push_back(s.pva);
    // WHEN the inverse INS's increments are integrated by the strapdown from the first sample
    const std::vector<ImuIncrement> inc = nav::inverse_ins({}, pva, dt);
    nav::StrapdownState st = nav::make_strapdown_state(pva.front());
    double max_att = 0.0, max_vel = 0.0, max_pos = 0.0;
    for (std::size_t k = 0; k < inc.size(); ++k) {
      nav::strapdown_step({}, st, inc[k], dt);
      max_att = std::max(max_att, att::angle_between(st.pva.q_b_n, pva[k + 1].q_b_n));
      max_vel = std::max(max_vel, (st.pva.v_eb_n - pva[k + 1].v_eb_n).norm());
      max_pos = std::max(max_pos, earth::ned_offset(pva[k + 1].pos, st.pva.pos).norm());
    }
    // THEN attitude and velocity close to rounding, and position to the quadrature of the
    // sampled velocity: at 100 Hz the engine modes (12–25 Hz) are sampled only 4–8 times a
    // period, and the strapdown's position quadrature of that narrow-band motion errs in a
    // random-walk way (20–70 µm after 60 s over runs 0–5; the velocity follows through the
    // gravity gradient, 3e-6 s⁻² × 70 µm × 60 s ≈ 1e-8 m/s); at 1 kHz both shrink ~(dt)³
    const bool coarse = period == kPeriod;
    constexpr double kAttClosure_rad = 1e-11;  // rounding of 6000–60000 quaternion steps
    EXPECT_LT(max_att, kAttClosure_rad) << dt;
    EXPECT_LT(max_vel, coarse ? 3e-8 : 1e-10) << dt;
    EXPECT_LT(max_pos, coarse ? 150e-6 : 1e-6) << dt;
  }
}

TEST(GroundSway, SameKeySameTruthOtherRunOrSeedDiffers) {
  const GroundSwayConfig c = parked();
  const auto a = ground_sway_truth(c, kPeriod, 5 * kTicksPerSecond, kSeed, 7);
  const auto b = ground_sway_truth(c, kPeriod, 5 * kTicksPerSecond, kSeed, 7);
  const auto other_run = ground_sway_truth(c, kPeriod, 5 * kTicksPerSecond, kSeed, 8);
  const auto other_seed = ground_sway_truth(c, kPeriod, 5 * kTicksPerSecond, kSeed + 1, 7);
  ASSERT_EQ(a.size(), b.size());
  double d_run = 0.0, d_seed = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].pva.pos.lat, b[k].pva.pos.lat);
    EXPECT_EQ(a[k].pva.pos.h, b[k].pva.pos.h);
    EXPECT_EQ(a[k].pva.v_eb_n, b[k].pva.v_eb_n);
    EXPECT_EQ(a[k].pva.q_b_n.coeffs(), b[k].pva.q_b_n.coeffs());
    EXPECT_EQ(a[k].omega_nb_b, b[k].omega_nb_b);
    EXPECT_EQ(a[k].a_eb_n, b[k].a_eb_n);
    d_run = std::max(d_run, (a[k].pva.v_eb_n - other_run[k].pva.v_eb_n).norm());
    d_seed = std::max(d_seed, (a[k].pva.v_eb_n - other_seed[k].pva.v_eb_n).norm());
  }
  EXPECT_GT(d_run, 1e-4);  // mm/s sway velocities that share nothing
  EXPECT_GT(d_seed, 1e-4);
}

TEST(GroundSway, TheTwoExcitationsDrawFromSeparateStreams) {
  // GIVEN the same key, engine modes alone, gust modes alone and both
  GroundSwayConfig both = parked(), engine = parked(), gust = parked();
  engine.gust.num_modes = 0;
  gust.engine.num_modes = 0;
  GroundSway sb(both, kPeriod, kSeed, 0), se(engine, kPeriod, kSeed, 0), sg(gust, kPeriod, kSeed, 0);
  // THEN the sway of both is the sum of the two alone (adding a family changes nothing of the other)
  for (int k = 0; k < 500; ++k) {
    sb.next(), se.next(), sg.next();
    EXPECT_LT((sb.sway().theta_rad - se.sway().theta_rad - sg.sway().theta_rad).norm(), 1e-18);
    EXPECT_LT((sb.sway().d_m - se.sway().d_m - sg.sway().d_m).norm(), 1e-18);
  }
}

TEST(GroundSway, BadSettingsNameTheirField) {
  const auto field = [](GroundSwayConfig c, Ticks period = kPeriod) {
    return test::expect_config_error([&] { GroundSway s(c, period, kSeed, 0); }).field();
  };
  GroundSwayConfig c = parked();
  c.engine.modes[2].frequency_hz = 60.0;  // above the 50 Hz Nyquist frequency of 100 Hz
  EXPECT_EQ(field(c), "engine.modes[2].frequency_hz");
  c = parked();
  c.gust.modes[0].damping_ratio = 0.0;
  EXPECT_EQ(field(c), "gust.modes[0].damping_ratio");
  c = parked();
  c.gust.modes[1].rotation_rad.y() = 0.02;
  EXPECT_EQ(field(c), "gust.modes[1].rotation_rad");
  c = parked();
  c.engine.modes[0].translation_m.z() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(field(c), "engine.modes[0].translation_m");
  c = parked();
  c.engine.num_modes = 5;
  EXPECT_EQ(field(c), "engine.num_modes");
  c = parked();
  c.gust.forcing_corner_ratio = 1.0;
  EXPECT_EQ(field(c), "gust.forcing_corner_ratio");
  c = parked();
  c.rest.lat = 89.95 * kDeg_rad;
  EXPECT_EQ(field(c), "rest.lat");
  c = parked();
  c.rest.h = 2e4;
  EXPECT_EQ(field(c), "rest.h");
  c = parked();
  c.pitch_rad = 50.0 * kDeg_rad;
  EXPECT_EQ(field(c), "pitch_rad");
  EXPECT_EQ(field(parked(), 0), "period_ns");
  EXPECT_EQ(test::expect_config_error([] { ground_sway_truth(parked(), kPeriod, kPeriod * 3 / 2, kSeed, 0); }).field(),
            "duration_ns");
}

}  // namespace
}  // namespace navmc::aircraft
