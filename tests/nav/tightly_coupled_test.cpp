// The tightly coupled EGI's pieces (nav/egi_tightly_coupled.hpp, nav/ins_filter.hpp): the
// pseudorange and rate models against finite differences, the receiver clock's two-state
// propagation against its closed form, a channel's restart and a state's rescaling, and the
// per-satellite gate that skips an innovation and records it.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "core/attitude.hpp"
#include "core/units.hpp"
#include "earth/earth.hpp"
#include "gnss/builtin_constellation.hpp"
#include "gnss/measurements.hpp"
#include "gnss/ranging.hpp"
#include "nav/egi_tightly_coupled.hpp"
#include "nav/ins_filter.hpp"
#include "nav/nav_state.hpp"
#include "filter_config.hpp"

namespace navmc::nav {
namespace {

InsState flying_state() {
  InsState x;
  x.pva.pos = {37.5 * units::kDeg_rad, 127.0 * units::kDeg_rad, 3000.0};
  x.pva.v_eb_n = Vec3(150.0, -80.0, 3.0);
  x.pva.q_b_n = att::quat_from_euler({0.3, -0.1, 2.0});
  x.omega_ib_b = Vec3(0.05, -0.2, 0.3);
  x.f_ib_b = Vec3(0.5, 0.1, -9.8);
  return x;
}

const Vec3 kAntenna_b(1.5, 0.2, -1.1);

std::shared_ptr<const gnss::SatelliteSource> builtin() {
  static const std::shared_ptr<const gnss::SatelliteSource> s = std::make_shared<gnss::BuiltinConstellation>();
  return s;
}

/// The signals of an error-free epoch at the antenna of x (no atmosphere, no clock errors).
struct Epoch {
  gnss::ObservationEpoch obs;
  std::vector<gnss::TransmittedSignal> signals;
};
Epoch error_free_epoch(const InsState& x) {
  gnss::GnssReceiverConfig cfg;
  cfg.errors = gnss::GnssErrorBudget::preset("error_free");
  cfg.ionosphere = cfg.troposphere = false;
  cfg.clock.h0 = cfg.clock.h_minus2 = cfg.clock.initial_bias_sigma_s = cfg.clock.initial_drift_sigma_sps = 0.0;
  gnss::MeasurementGenerator gen(cfg, builtin(), 1, 0);
  const earth::Lla p = lever_arm_position(x.pva, kAntenna_b);
  const Vec3 v_n = lever_arm_velocity(x.pva, x.omega_ib_b, kAntenna_b);
  Epoch e;
  e.obs = gen.generate(gnss::GpsTime::from_calendar(2021, 2, 23, 3, 0, 0.0), earth::ecef_from_lla(p),
                       earth::C_n_e(p.lat, p.lon) * v_n);
  const GnssObservationEpoch m = e.obs.message(0);
  for (int i = 0; i < m.count; ++i) {
    e.signals.push_back(*gnss::transmitted_signal(m.meas[static_cast<std::size_t>(i)],
                                                  {gnss::GpsTime{m.time_tag_gps_ns}, m.time_tag_frac_s}, *builtin()));
  }
  return e;
}

/// The estimate's corrected rate: the IMU measures the truth's ω (its errors zero), the
/// estimate corrects it with its own b̂_g, ŝ_g (what the filter's rates are).
InsState with_corrected_rate(InsState est, const Vec3& w_meas) {
  est.omega_ib_b = (w_meas - est.b_g).cwiseQuotient(Vec3::Ones() + est.s_g);
  return est;
}

double nu_of(const MeasurementModel& m, const InsState& x) {
  Eigen::VectorXd nu(1);
  m.innovation(with_corrected_rate(x, flying_state().omega_ib_b), nu);
  return nu(0);
}

/// ∂ν/∂δx by central differences, δx = estimate − truth moved through retract().
Eigen::Matrix<double, 1, kNumStates> numerical_H(const MeasurementModel& m, const InsState& x) {
  const double eps[kNumStates] = {1.0, 1.0, 1.0, 1e-2, 1e-2, 1e-2, 1e-4, 1e-4, 1e-4, 1e-2, 1e-2, 1e-2,
                                  1e-4, 1e-4, 1e-4, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3};
  Eigen::Matrix<double, 1, kNumStates> H;
  for (int j = 0; j < kNumStates; ++j) {
    StateVec d = StateVec::Zero();
    d[j] = eps[j];
    H(j) = (nu_of(m, retract(x, d)) - nu_of(m, retract(x, -d))) / (2.0 * eps[j]);
  }
  return H;
}

TEST(TightlyCoupledModels, PseudorangeVanishesAtTheTruthAndItsJacobianMatchesFiniteDifferences) {
  // GIVEN an error-free epoch at the antenna of a banked, turning aircraft
  const InsState x = flying_state();
  const Epoch e = error_free_epoch(x);
  ASSERT_GE(e.signals.size(), 5u);
  double worst = 0.0, worst_nu = 0.0;
  for (const gnss::TransmittedSignal& s : e.signals) {
    const PseudorangeAtAntenna m(s, 0.0, kAntenna_b);
    Eigen::VectorXd nu(1);
    Eigen::MatrixXd H(1, kNumStates);
    m.linearize(x, nu, H);
    // THEN at the truth ν vanishes (the receiver reconstructs the generator's geometry)
    worst_nu = std::max(worst_nu, std::abs(nu(0)));
    // AND H matches central differences (a unit line of sight: entries ≤ |l| ≈ 1.9 m)
    const Eigen::Matrix<double, 1, kNumStates> Hn = numerical_H(m, x);
    worst = std::max(worst, (Hn - H).cwiseAbs().maxCoeff());
  }
  std::printf("pseudorange: |nu| at the truth %.2e m, H vs finite differences %.2e\n", worst_nu, worst);
  EXPECT_LT(worst_nu, 1e-4);
  EXPECT_LT(worst, 1e-4);
}

TEST(TightlyCoupledModels, RangeRateVanishesAtTheTruthAndItsJacobianMatchesFiniteDifferences) {
  const InsState x = flying_state();
  const Epoch e = error_free_epoch(x);
  double worst = 0.0, worst_nu = 0.0;
  for (const gnss::TransmittedSignal& s : e.signals) {
    const RangeRateAtAntenna m(s, 0.0, kAntenna_b);
    Eigen::VectorXd nu(1);
    Eigen::MatrixXd H(1, kNumStates);
    m.linearize(x, nu, H);
    worst_nu = std::max(worst_nu, std::abs(nu(0)));
    // The model drops the line of sight's position dependence (|v_rel|/ρ ≈ 4e-5 per metre)
    // and, as the velocity model does, the (1 + ŝ_g) factor of δω and δ(C_n_b ω_ie).
    // The attitude columns' dropped δ(C_n_b ω_ie) × l term is |ω_ie| |l| ≈ 1.4e-4 m/s per rad
    // absolute, against entries that the line of sight may project down to 1e-2: scaled by 0.1.
    const Eigen::Matrix<double, 1, kNumStates> Hn = numerical_H(m, x);
    for (int j = 0; j < kNumStates; ++j) {
      const double floor = j < 3 ? 1.0 : j < 9 && j >= 6 ? 0.1 : 1e-3;
      const double scale = std::max(floor, std::abs(H(j)));
      worst = std::max(worst, std::abs(Hn(j) - H(j)) / scale);
    }
  }
  std::printf("range rate: |nu| at the truth %.2e m/s, H vs finite differences %.2e\n", worst_nu, worst);
  EXPECT_LT(worst_nu, 1e-5);
  EXPECT_LT(worst, 2e-3);
}

InsFilterConfig with_clock(double psd_b, double psd_d) {
  InsFilterConfig c = test::small_filter_config();
  AidingErrorGroup g;
  g.block = "clock";
  g.unit = "m";
  g.type = -1;
  g.size = 2;
  g.dynamics = AidingErrorDynamics::clock;
  g.sigma = {30.0, 2.0};
  g.clock_psd_bias = psd_b;
  g.clock_psd_drift = psd_d;
  AidingErrorGroup r;
  r.block = "range_err";
  r.unit = "m";
  r.type = -1;
  r.size = 2;
  r.sigma = {3.0, 4.0};
  r.tau_s = 100.0;
  c.aiding_errors.groups = {g, r};
  return c;
}

TEST(TightlyCoupledClock, PropagatesAsTheTwoStateClockModel) {
  // GIVEN a filter with a clock (σ_b 30 m, σ_d 2 m/s, S_b 0.5 m²/s, S_d 0.02 m²/s³)
  const double Sb = 0.5, Sd = 0.02;
  const InsState x = flying_state();
  InsFilter f(with_clock(Sb, Sd), x.pva, 0, 10'000'000);
  ImuIncrement level;
  level.dv_ib_b = Vec3(0.0, 0.0, -9.8 * 0.01);
  // WHEN 10 s pass without updates
  for (int k = 0; k < 1000; ++k) f.propagate(level);
  f.flush_covariance();
  Eigen::MatrixXd P(kNumStates + 4, kNumStates + 4);
  f.full_covariance(P);
  // THEN the clock block is Φ P0 Φᵀ + Q(T) exactly (the sum of the 100 steps' Q is Q(10 s))
  const double T = 10.0;
  const double pbb = 900.0 + 4.0 * T * T + Sb * T + Sd * T * T * T / 3.0;
  const double pbd = 4.0 * T + Sd * T * T / 2.0, pdd = 4.0 + Sd * T;
  const int b = kNumStates;
  EXPECT_NEAR(P(b, b), pbb, 1e-9 * pbb);
  EXPECT_NEAR(P(b, b + 1), pbd, 1e-9 * pbd);
  EXPECT_NEAR(P(b + 1, b + 1), pdd, 1e-9 * pdd);
  // AND a Gauss–Markov state next to it keeps its steady state, uncorrelated with the clock
  EXPECT_NEAR(P(b + 2, b + 2), 9.0, 1e-9);
  EXPECT_EQ(P(b, b + 2), 0.0);
}

TEST(TightlyCoupledClock, AChannelRestartsFromItsPriorAndAStateFollowsItsSourcesSigma) {
  // GIVEN a filter whose range state is correlated with the rest after an update through it
  const InsState x = flying_state();
  InsFilter f(with_clock(0.5, 0.02), x.pva, 0, 10'000'000);
  const Epoch e = error_free_epoch(flying_state());
  const PseudorangeAtAntenna m(e.signals.front(), 0.0, Vec3::Zero());
  const std::array<AidingTerm, 2> terms{AidingTerm{0, 0, -1.0}, AidingTerm{0, 2, -1.0}};
  UpdateOptions o;
  o.terms = terms;
  InnovationRecord rec;
  f.update(m, Eigen::Matrix<double, 1, 1>::Constant(1.0), 0, "pr", rec, o);
  Eigen::MatrixXd P(kNumStates + 4, kNumStates + 4);
  f.full_covariance(P);
  const int r = kNumStates + 2;
  ASSERT_LT(P(r, r), 9.0);
  ASSERT_NE(P(r, kNumStates), 0.0);
  const Eigen::MatrixXd before = P;
  // WHEN state 2 (the updated range state) follows a source reporting σ 2 m instead of 3 m:
  // a correction, Cov(a_new, a_old) = P_new, so a_new = (4/9) a_old + w, Var w = 4 (1 − 4/9)
  const double f49 = 4.0 / 9.0;
  f.follow_reported_sigma(2, 2.0);
  f.full_covariance(P);
  // THEN its correlations scale by 4/9, its variance by (4/9)² plus the new part; the rest unchanged
  EXPECT_NEAR(P(r, 0), f49 * before(r, 0), 1e-12 * std::abs(before(r, 0)));
  EXPECT_NEAR(P(r, r), f49 * f49 * before(r, r) + 4.0 * (1.0 - f49), 1e-12);
  EXPECT_EQ(P(r + 1, r + 1), before(r + 1, r + 1));
  // AND a source whose σ grows (4 → 8 m) adds the difference of the variances, correlations kept
  const Eigen::MatrixXd mid = P;
  f.follow_reported_sigma(3, 8.0);
  f.full_covariance(P);
  EXPECT_NEAR(P(r + 1, r + 1), mid(r + 1, r + 1) + 64.0 - 16.0, 1e-12);
  EXPECT_EQ(P(r + 1, 0), mid(r + 1, 0));
  // WHEN state 2 restarts (its channel took another satellite)
  f.reset_aiding_error(2);
  f.full_covariance(P);
  // THEN it is back at its prior (the σ it follows now, 2 m), uncorrelated, and its estimate is 0
  EXPECT_EQ(P(r, r), 4.0);
  EXPECT_EQ(P.row(r).cwiseAbs().sum(), 4.0);
  EXPECT_EQ(f.aiding_error_estimate()[2], 0.0);
  // AND the clock does not follow a σ (it is not a Gauss–Markov state)
  EXPECT_THROW(f.follow_reported_sigma(0, 1.0), ConfigError);
}

TEST(TightlyCoupledGate, AnInnovationOutsideTheGateIsSkippedAndRecorded) {
  // GIVEN a filter whose clock is known to 1 m (after a first update) and a pseudorange 50 m off
  const InsState x = flying_state();
  InsFilterConfig cfg = with_clock(0.0, 0.0);
  cfg.aiding_errors.groups[0].sigma = {1.0, 0.1};
  InsFilter f(cfg, x.pva, 0, 10'000'000);
  const Epoch e = error_free_epoch(x);
  gnss::TransmittedSignal bad = e.signals.front();
  bad.p_corr += 50.0;
  const PseudorangeAtAntenna m(bad, 0.0, Vec3::Zero());
  const std::array<AidingTerm, 1> terms{AidingTerm{0, 0, -1.0}};
  UpdateOptions o;
  o.terms = terms;
  o.gate = 15.0;
  o.skip_outside_gate = true;
  InnovationRecord rec;
  const InsState before = f.state();
  Eigen::MatrixXd P0(kNumStates + 4, kNumStates + 4), P1(kNumStates + 4, kNumStates + 4);
  f.full_covariance(P0);
  // WHEN it is offered with a skipping gate
  ASSERT_NO_THROW(f.update(m, Eigen::Matrix<double, 1, 1>::Constant(1.0), 3, "pr", rec, o));
  // THEN it is recorded as rejected with its NIS, and nothing moved
  EXPECT_TRUE(rec.rejected);
  EXPECT_EQ(rec.type, 3);
  EXPECT_GT(rec.nis, 15.0);
  f.full_covariance(P1);
  EXPECT_EQ((P1 - P0).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(f.state().pva.pos.h, before.pva.pos.h);
  // AND without skipping the same innovation is a divergence
  o.skip_outside_gate = false;
  EXPECT_THROW(f.update(m, Eigen::Matrix<double, 1, 1>::Constant(1.0), 3, "pr", rec, o), DivergenceError);
}

}  // namespace
}  // namespace navmc::nav
