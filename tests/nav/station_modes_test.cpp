// The radar station's structural modes as filter states, forced by the vertical gust
// (nav::StationModes): the continuous model's stationary law against the analytic one and
// against the spectrum it is built from, the Van Loan discretisation against the closed form
// and against quadrature, the measurement terms' signs against a station that is really
// deflected, and Navigator::predict (the message's transitions of the mode and EGI-error states
// once, before the update, which is then the update alone bit for bit).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include <Eigen/Core>
#include <unsupported/Eigen/MatrixFunctions>

#include "core/attitude.hpp"
#include "core/units.hpp"
#include "nav/nav_state.hpp"
#include "nav/navigators.hpp"
#include "nav/sensor_mount.hpp"
#include "filter_config.hpp"

namespace navmc::nav {
namespace {

constexpr double kPi = std::numbers::pi;

/// The nose preset's three modes (aircraft/vibration.hpp) in body = station axes, the EGI 6.2 m
/// aft and 0.4 m above; the first forced by the gust with G = 0.5 ω² per m/s.
StationModes nose_modes(double sigma_w_mps, double length_w_m) {
  const Vec3 l(-6.2, 0.0, -0.4);
  const auto mode = [&](double f_hz, double zeta, const Vec3& T, const Vec3& R, double g_per_w2) {
    StationMode m;
    m.omega_rps = 2.0 * kPi * f_hz;
    m.zeta = zeta;
    m.displacement_s = T + R.cross(l);
    m.rotation_s = R;
    m.gust_gain = g_per_w2 * m.omega_rps * m.omega_rps;
    return m;
  };
  StationModes s;
  s.count = 3;
  s.modes[0] = mode(7.0, 0.03, Vec3(0.0, 0.0, 1.5e-3), Vec3(0.0, 0.3e-3, 0.0), 0.5);
  s.modes[1] = mode(9.0, 0.03, Vec3(0.0, 1.0e-3, 0.0), Vec3(0.0, 0.0, 0.2e-3), 0.0);
  s.modes[2] = mode(23.0, 0.05, Vec3(0.0, 0.0, 0.3e-3), Vec3::Zero(), 0.0);
  s.sigma_w_mps = sigma_w_mps;
  s.length_w_m = length_w_m;
  return s;
}

TEST(StationModes, WithoutTheGustEachModeIsAUnitOscillatorAndItsTransitionTheClosedForm) {
  // GIVEN the three modes in still air
  const StationModes s = nose_modes(0.0, 0.0);
  ASSERT_FALSE(s.gust());
  Eigen::MatrixXd A, W;
  station_model(s, 1.0, A, W);
  ASSERT_EQ(A.rows(), 6);
  // THEN the stationary law of the normalised (η, η̇/ω) is I (a unit-RMS mode, Var η̇ = ω²)
  const Eigen::MatrixXd P = stationary_covariance(A, W);
  EXPECT_LT((P - Eigen::MatrixXd::Identity(6, 6)).cwiseAbs().maxCoeff(), 1e-12);
  // AND over the EGI's 20 ms the transition is the damped oscillator's closed form
  // e^{−σT} [cos(ω_d T) I + sin(ω_d T)/ω_d (A + σ I)], and it keeps the law: Φ P Φᵀ + Q = P
  const double T = 0.02;
  Eigen::MatrixXd F, Q;
  discretize_van_loan(A, W, T, F, Q);
  for (int i = 0; i < 3; ++i) {
    const StationMode& m = s.modes[static_cast<std::size_t>(i)];
    const double w = m.omega_rps, sg = m.zeta * w, wd = w * std::sqrt(1.0 - m.zeta * m.zeta);
    Eigen::Matrix2d Apl;
    Apl << sg, w, -w, -sg;
    const Eigen::Matrix2d closed =
        std::exp(-sg * T) * (std::cos(wd * T) * Eigen::Matrix2d::Identity() + std::sin(wd * T) / wd * Apl);
    EXPECT_LT((F.block<2, 2>(2 * i, 2 * i) - closed).cwiseAbs().maxCoeff(), 1e-13) << "mode " << i;
  }
  EXPECT_LT((F * P * F.transpose() + Q - P).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_EQ((F.block<2, 2>(0, 2).cwiseAbs().maxCoeff()), 0.0);  // the modes are independent
}

TEST(StationModes, VanLoanProcessNoiseEqualsItsIntegral) {
  // GIVEN the modes forced by the gust (σ_w 1.5 m/s, τ = 533 m / 200 m/s)
  const StationModes s = nose_modes(1.5, 533.4);
  ASSERT_TRUE(s.gust());
  const double tau = 533.4 / 200.0, T = 0.02;
  Eigen::MatrixXd A, W, F, Q;
  station_model(s, tau, A, W);
  discretize_van_loan(A, W, T, F, Q);
  // THEN Φ = e^{AT}, and Q equals ∫₀ᵀ e^{As} W e^{Aᵀs} ds by Simpson's rule on 400 panels
  EXPECT_LT((F - (A * T).exp()).cwiseAbs().maxCoeff(), 1e-13);
  const int n = 400;
  const double h = T / n;
  Eigen::MatrixXd integral = Eigen::MatrixXd::Zero(A.rows(), A.cols());
  for (int k = 0; k <= n; ++k) {
    const Eigen::MatrixXd E = (A * (k * h)).exp();
    const double weight = (k == 0 || k == n) ? 1.0 : (k % 2 == 1 ? 4.0 : 2.0);
    integral += weight * E * W * E.transpose();
  }
  integral *= h / 3.0;
  EXPECT_LT((Q - integral).cwiseAbs().maxCoeff(), 1e-9 * Q.cwiseAbs().maxCoeff());
  // AND it keeps the stationary law
  const Eigen::MatrixXd P = stationary_covariance(A, W);
  EXPECT_LT((F * P * F.transpose() + Q - P).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(StationModes, TheGustsShareOfTheFirstModeIsItsSpectrumThroughTheMode) {
  // GIVEN the modes forced by the gust
  const double sigma_w = 1.5, L = 533.4, V = 200.0, tau = L / V;
  const StationModes s = nose_modes(sigma_w, L);
  Eigen::MatrixXd A, W;
  station_model(s, tau, A, W);
  const Eigen::MatrixXd P = stationary_covariance(A, W);
  // THEN the gust's normalised states have the forming filter's law [[1, ½], [½, ½]], so
  // w_g = σ_w (√3 x1 + (1 − √3) x2)/√2 has the variance σ_w²
  EXPECT_NEAR(P(0, 0), 1.0, 1e-12);
  EXPECT_NEAR(P(0, 1), 0.5, 1e-12);
  EXPECT_NEAR(P(1, 1), 0.5, 1e-12);
  const Eigen::Vector2d c(std::sqrt(1.5), (1.0 - std::sqrt(3.0)) / std::sqrt(2.0));
  EXPECT_NEAR(c.dot(P.topLeftCorner<2, 2>() * c), 1.0, 1e-12);
  // AND the first mode's η has the variance 1 + ∫₀^∞ G² |H(jω)|² Φ_w(ω) dω, with H the mode's
  // response 1/(ω_n² − ω² + 2jζω_nω) and Φ_w the Dryden vertical spectrum (dryden.hpp, Eq. 2,
  // one-sided per rad/s): the quasi-static part (G/ω_n²)² σ_w² = 0.5625 and the resonant one
  const StationMode& m = s.modes[0];
  const double wn = m.omega_rps, z = m.zeta, G = m.gust_gain;
  const auto integrand = [&](double w) {
    const double re = wn * wn - w * w, im = 2.0 * z * wn * w;
    const double t2 = tau * tau * w * w;
    const double phi = sigma_w * sigma_w * (tau / kPi) * (1.0 + 3.0 * t2) / ((1.0 + t2) * (1.0 + t2));
    return G * G * phi / (re * re + im * im);
  };
  double gust_var = 0.0;
  const double dw = 1e-3, w_max = 2000.0;  // 1300 points across the resonance's half-width ζω_n
  for (double w = 0.0; w < w_max; w += dw) gust_var += 0.5 * dw * (integrand(w) + integrand(w + dw));
  EXPECT_NEAR(P(2, 2), 1.0 + gust_var, 1e-4 * gust_var);
  EXPECT_GT(gust_var, 0.5625);  // more than the quasi-static share alone
  std::printf("first mode: Var eta = %.4f (gust %.4f, of which quasi-static 0.5625)\n", P(2, 2), gust_var);
  // AND the other modes, not forced, stay unit oscillators
  EXPECT_NEAR(P(4, 4), 1.0, 1e-12);
  EXPECT_NEAR(P(6, 6), 1.0, 1e-12);
}

TEST(StationModes, TheMeasurementTermsCarryTheDeflectionWithTheRightSign) {
  // GIVEN the radar navigator with one mode (2 mm vertical, 0.4 mrad pitch per unit η, the EGI
  // 5 m aft) whose estimate sits exactly on the deflected station (η = 0.8, η̇ = 0): the
  // station moved by T η, turned by R η
  StationModes s;
  s.count = 1;
  s.modes[0].omega_rps = 2.0 * kPi * 8.0;
  s.modes[0].zeta = 0.03;
  const Vec3 T(0.0, 0.0, 2e-3), R(0.0, 4e-4, 0.0), l_b(5.0, 0.0, 0.0);  // station 5 m ahead of the EGI
  const Vec3 l_egi = -l_b;
  s.modes[0].displacement_s = T + R.cross(l_egi);
  s.modes[0].rotation_s = R;
  RadarNavigatorConfig cfg;
  cfg.filter = test::small_filter_config(EstimatorType::ekf);
  cfg.lever_arm_to_egi_s = l_egi;
  cfg.modes = s;
  earth::Pva body;
  body.pos = {37.5 * units::kDeg_rad, 127.0 * units::kDeg_rad, 3000.0};
  body.v_eb_n = Vec3(200.0, 0.0, 0.0);
  body.q_b_n = att::quat_from_euler({0.1, 0.05, 0.3});
  SensorMount mount;
  mount.lever_arm_b = l_b;
  const double eta = 0.8;
  const earth::Pva station = sensor_pva(body, Vec3::Zero(), mount, T * eta, R * eta, Vec3::Zero());
  RadarNavigator nav(cfg, station, 0, 10'000'000);
  ASSERT_EQ(nav.layout().at("radar_modes").size, 2);
  // WHEN the EGI reports the rigid body's truth
  EgiOutput egi;
  egi.pva = body;
  egi.sigma_pos_n = Vec3::Constant(1.0);
  egi.sigma_vel_n = Vec3::Constant(0.03);
  egi.sigma_att_n = Vec3::Constant(3e-4);
  const std::span<const InnovationRecord> rec = nav.update(egi);
  ASSERT_EQ(rec.size(), 3u);
  // THEN the position and attitude innovations (which the terms do not change while the mode's
  // estimate is 0) are −C g η and −C R η (z = h(x) − C g η: the
  // terms' +C g on η then cancel them at the true η), to the first-order terms and the
  // corrections the position and velocity updates made before the attitude's (1 % of it; a
  // wrong sign would leave twice the deflection)
  const Mat3 C = station.q_b_n.toRotationMatrix();
  const Vec3 nu_pos = rec[0].nu.head<3>(), nu_att = rec[2].nu.head<3>();
  EXPECT_LT((nu_pos + C * s.modes[0].displacement_s * eta).norm(), 3e-6) << nu_pos.transpose();
  EXPECT_LT((nu_att + C * R * eta).norm(), 1e-2 * (R * eta).norm()) << nu_att.transpose();
  EXPECT_GT(nu_att.norm(), 3e-4);  // the deflection is there to be seen
  // AND the updates, through the terms' H_a, move the mode's estimate from its prior 0 toward
  // the true η = 0.8 (a term of the wrong sign would move it away, below 0)
  const double eta_hat = nav.estimator().aiding_error_estimate()[0];
  EXPECT_GT(eta_hat, 0.05 * eta) << eta_hat;  // most of the innovation goes to the attitude, whose prior σ is larger
  EXPECT_LT(eta_hat, 1.2 * eta) << eta_hat;
  std::printf("one update: eta estimate %.3f of the true %.1f\n", eta_hat, eta);
}

TEST(StationModes, PredictBringsTheModesToTheMessageOnceAndUpdateThenEqualsUpdateAlone) {
  // GIVEN two radar navigators with the nose preset's modes and the EGI's output errors as
  // states (these moved by the EGI's reported transition: C = 0.9 P from one output to the
  // next), the same IMU steps between three EGI messages; the first predicts each message
  // (twice) before its update, the second only updates (which predicts itself)
  RadarNavigatorConfig cfg;
  cfg.filter = test::small_filter_config(EstimatorType::ekf);
  cfg.lever_arm_to_egi_s = Vec3(-6.2, 0.0, -0.4);
  cfg.modes = nose_modes(0.0, 0.0);
  cfg.egi_errors.model = AidingErrorModel::augmented;
  cfg.egi_errors.white_fraction = 0.1;
  cfg.egi_errors.aiding_period_s = 0.1;
  cfg.egi_errors.errors = {CorrelatedError{Vec3::Constant(1.0), 1000.0}, CorrelatedError{Vec3::Constant(0.03), 1000.0},
                           CorrelatedError{Vec3::Constant(3e-4), 1000.0}};
  cfg.filter.gate_probability = 0.0;  // the messages below are not consistent with the flight
  earth::Pva body;
  body.pos = {37.5 * units::kDeg_rad, 127.0 * units::kDeg_rad, 3000.0};
  body.v_eb_n = Vec3(200.0, 0.0, 0.0);
  RadarNavigator a(cfg, body, 0, 10'000'000), b(cfg, body, 0, 10'000'000);
  ImuIncrement step;
  step.dv_ib_b = Vec3(0.0, 0.0, -9.80 * 0.01);  // about level, unaccelerated
  EgiOutput egi;
  egi.pva = body;
  egi.sigma_pos_n = Vec3::Constant(1.0);
  egi.sigma_vel_n = Vec3::Constant(0.03);
  egi.sigma_att_n = Vec3::Constant(3e-4);
  egi.has_cross = true;
  for (int i = 0; i < kEgiHandOverErrors; ++i) egi.P(i, i) = i < 3 ? 1.0 : i < 6 ? 9e-4 : i < 9 ? 9e-8 : 1e-10;
  egi.C = 0.9 * egi.P;
  const int modes = a.layout().at("radar_modes").offset;
  for (int m = 0; m < 3; ++m) {
    for (int k = 0; k < 10; ++k) {
      a.propagate(step);
      b.propagate(step);
    }
    a.flush_covariance();
    b.flush_covariance();
    egi.pva = a.solution().pva;  // near the flight (the station 6 m ahead)
    const Eigen::MatrixXd before = a.covariance();
    a.predict(egi);
    const Eigen::MatrixXd predicted = a.covariance();
    a.predict(egi);
    // THEN a prediction moves the mode states (after the first message, over the 0.1 s since the
    // last: their covariance changes) and the EGI-error states (by the reported transition, to
    // 0.81 of their posterior plus 0.19 P), a second one nothing
    if (m > 0) {
      EXPECT_GT((predicted - before).block(modes, modes, 6, 6).cwiseAbs().maxCoeff(), 1e-3) << m;
      EXPECT_GT((predicted - before).block(kNumStates, kNumStates, 3, 3).cwiseAbs().maxCoeff(), 1e-3) << m;
    }
    EXPECT_EQ((a.covariance() - predicted).cwiseAbs().maxCoeff(), 0.0) << m;
    a.update(egi);
    b.update(egi);
    // AND the update after it is the update alone, bit for bit
    EXPECT_EQ((a.covariance() - b.covariance()).cwiseAbs().maxCoeff(), 0.0) << m;
    EXPECT_EQ((a.estimator().aiding_error_estimate() - b.estimator().aiding_error_estimate()).cwiseAbs().maxCoeff(), 0.0)
        << m;
    EXPECT_EQ(nav::local(a.solution(), b.solution()).cwiseAbs().maxCoeff(), 0.0) << m;
  }
}

}  // namespace
}  // namespace navmc::nav
