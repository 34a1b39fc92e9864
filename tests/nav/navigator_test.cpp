// The navigator architecture's pieces, each against what it must equal: the state layout,
// the navigation state's ⊞/⊟ (retract/local) round trip, the unscented transform's weights and
// sigma points, the unscented update against the extended one where the measurement is linear,
// and the unscented filter's divergence error when its covariance stops being positive definite.

#include <gtest/gtest.h>

#include <cmath>
#include <span>

#include "core/attitude.hpp"
#include "core/error.hpp"
#include "core/state_layout.hpp"
#include "core/units.hpp"
#include "earth/earth.hpp"
#include "nav/estimators.hpp"
#include "nav/ins_filter.hpp"
#include "nav/ins_ukf.hpp"
#include "nav/measurement.hpp"
#include "nav/nav_state.hpp"
#include "nav/navigators.hpp"
#include "filter_config.hpp"

namespace navmc::nav {
namespace {

TEST(StateLayout, BlocksHaveConsecutiveOffsetsAndNamesAreUnique) {
  // GIVEN a layout with an augmented block after the inertial ones
  StateLayout l = ins_error_layout();
  l.add("clock", 2, "m");
  // THEN offsets follow the sizes, the dimension is their sum, and a block is found by name
  EXPECT_EQ(l.dim(), kNumStates + 2);
  EXPECT_EQ(l.at("clock").offset, kNumStates);
  EXPECT_EQ(l.index_of("clock"), l.num_blocks() - 1);
  EXPECT_EQ(l.at("att").offset, kIdxPsi);
  EXPECT_EQ(l.at("s_g").offset, kIdxSg);
  EXPECT_EQ(l.find("nope"), nullptr);
  EXPECT_FALSE(l == ins_error_layout());
  // AND a repeated name or an empty block is refused
  EXPECT_THROW(l.add("pos", 3, "m"), ConfigError);
  EXPECT_THROW(l.add("x", 0, "m"), ConfigError);
  EXPECT_THROW(l.at("nope"), ConfigError);
}

InsState sample_state() {
  InsState x;
  x.pva.pos = {37.5 * units::kDeg_rad, 127.0 * units::kDeg_rad, 3000.0};
  x.pva.v_eb_n = Vec3(150.0, -80.0, 3.0);
  x.pva.q_b_n = att::quat_from_euler({0.3, -0.1, 2.0});
  x.b_a = Vec3(1e-3, -2e-3, 5e-4);
  x.b_g = Vec3(1e-5, 2e-5, -3e-5);
  x.s_a = Vec3(1e-4, -2e-4, 3e-4);
  x.s_g = Vec3(-1e-4, 2e-4, 5e-4);
  return x;
}

TEST(NavState, LocalOfRetractReturnsTheIncrement) {
  // GIVEN increments from 1 mm / 1 µrad to 100 m / 0.1 rad
  const InsState x = sample_state();
  for (const double scale : {1e-3, 1.0, 100.0}) {
    StateVec d;
    for (int i = 0; i < kNumStates; ++i) d[i] = scale * std::sin(1.0 + i);
    d.segment<3>(kIdxPsi) *= 1e-3;                    // rad
    d.segment<9>(kIdxBa) *= 1e-3 / std::max(1.0, scale);  // sensor states stay small
    // THEN (x ⊞ d) ⊟ x = d: exactly for the additive blocks, to second order for position
    // (NED metres at the first argument) and attitude (rotation vectors compose)
    const StateVec back = local(retract(x, d), x);
    // [m] the second-order term: the NED frames at x and at x ⊞ d differ by |d|/R, so the
    // offset comes back wrong by about |d|²/R (R the Earth's radius)
    const double tol_pos = 1e-9 + d.segment<3>(kIdxP).squaredNorm() / 6.4e6;
    EXPECT_LT((back - d).segment<3>(kIdxP).norm(), tol_pos) << scale;
    EXPECT_LT((back - d).segment<3>(kIdxV).norm(), 1e-12) << scale;  // [m/s] rounding of |v| ≈ 170 m/s
    EXPECT_LT((back - d).segment<3>(kIdxPsi).norm(), 1e-12) << scale;
    EXPECT_LT((back - d).tail<12>().norm(), 1e-18 + 1e-15 * scale) << scale;
    // AND x ⊞ (y ⊟ x) = y
    const InsState y = retract(x, d);
    const StateVec again = local(retract(x, local(y, x)), y);
    EXPECT_LT(again.head<9>().norm(), tol_pos + 1e-12) << scale;
  }
}

TEST(Unscented, WeightsOfTheScaledTransform) {
  // GIVEN the default spread (α = 1, β = 2, κ = 0: λ = 0), by hand for n = 21
  const InsUkf::Weights d = InsUkf::weights(UnscentedParams{}, kNumStates);
  EXPECT_DOUBLE_EQ(d.spread, std::sqrt(static_cast<double>(kNumStates)));
  EXPECT_DOUBLE_EQ(d.m0, 0.0);
  EXPECT_DOUBLE_EQ(d.c0, 2.0);
  EXPECT_DOUBLE_EQ(d.i, 1.0 / (2.0 * kNumStates));
  for (const UnscentedParams p : {UnscentedParams{}, UnscentedParams{0.5, 2.0, 0.0}, UnscentedParams{1.0, 0.0, 3.0}}) {
    const InsUkf::Weights w = InsUkf::weights(p, kNumStates);
    // THEN the mean weights sum to 1, the covariance weights to 2 − α² + β, and the ±spread·L
    // points with weight i carry exactly the covariance L Lᵀ (2 · i · spread² = 1)
    EXPECT_NEAR(w.m0 + 2 * kNumStates * w.i, 1.0, 1e-12);
    EXPECT_NEAR(w.c0 + 2 * kNumStates * w.i, 2.0 - p.alpha * p.alpha + p.beta, 1e-12);
    EXPECT_NEAR(2.0 * w.i * w.spread * w.spread, 1.0, 1e-12);
  }
  // AND invalid spreads are refused with the field and the rule
  EXPECT_THROW((UnscentedParams{0.0, 2.0, 0.0}.validate(kNumStates)), ConfigError);
  EXPECT_THROW((UnscentedParams{1.0, -1.0, 0.0}.validate(kNumStates)), ConfigError);
  try {
    UnscentedParams{1.0, 2.0, -static_cast<double>(kNumStates)}.validate(kNumStates, "filters.radar.ukf");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "filters.radar.ukf.kappa");
  }
}

InsFilterConfig config(EstimatorType type) { return test::small_filter_config(type); }

TEST(Unscented, UpdateEqualsTheExtendedOneForANearlyLinearMeasurement) {
  // GIVEN both estimators at the same start, each updated once with the same position fix at
  // the IMU (h linear in δp to ~|δp|/R) and velocity fix (linear in δv)
  const InsState x = sample_state();
  const Mat3 R = Vec3(4.0, 4.0, 9.0).asDiagonal();
  const earth::Lla z = earth::lla_plus_ned(x.pva.pos, Vec3(2.0, -1.0, 0.5));
  InsFilter ekf(config(EstimatorType::ekf), x.pva, 0, 10'000'000);
  InsUkf ukf(config(EstimatorType::ukf), x.pva, 0, 10'000'000);
  InnovationRecord re, ru;
  ekf.update(PositionAtLeverArm(Vec3::Zero(), z), R, 0, "position", re);
  ukf.update(PositionAtLeverArm(Vec3::Zero(), z), R, 0, "position", ru);
  // THEN the NIS, the corrected state and P agree to the measurement's nonlinearity: the sigma
  // points spread √n σ ≈ 23 m, where the geodetic conversions' curvature is (23 m)²/R ≈ 1e-4 m
  // against a 2.3 m innovation (5e-5 relative)
  EXPECT_NEAR(ru.nis, re.nis, 1e-5 * re.nis);
  EXPECT_LT(local(ukf.state(), ekf.state()).head<9>().norm(), 1e-4);
  EXPECT_LT((ukf.P() - ekf.P()).cwiseAbs().maxCoeff(), 1e-6 * ekf.P().cwiseAbs().maxCoeff());
}

TEST(InnovationRecord, HoldsTheInnovationCovarianceTheUpdateUsed) {
  // GIVEN an extended filter with its a priori P, and a velocity fix through a lever arm
  // (H has attitude and gyro columns besides the velocity block)
  const InsState x = sample_state();
  InsFilter ekf(config(EstimatorType::ekf), x.pva, 0, 10'000'000);
  const StateMat P = ekf.P();
  const Vec3 lever(3.0, 0.4, -0.6);
  const VelocityAtLeverArm model(lever, x.pva.v_eb_n + Vec3(0.3, -0.2, 0.1));
  const Mat3 R = Vec3(0.01, 0.02, 0.04).asDiagonal();
  Vec3 nu;
  Jacobian3 H;
  model.linearize3(ekf.state(), nu, H);
  InnovationRecord r;
  ekf.update(model, R, 1, "velocity", r);
  // THEN the record's S is H P⁻ Hᵀ + R (the a priori P, the analytic H), its ν is the model's,
  // and its NIS is νᵀ S⁻¹ ν
  ASSERT_EQ(r.S.rows(), 3);
  ASSERT_EQ(r.S.cols(), 3);
  const Mat3 S = H * P * H.transpose() + R;
  EXPECT_LT((r.S - S).cwiseAbs().maxCoeff(), 1e-12 * S.cwiseAbs().maxCoeff());
  EXPECT_LT((r.nu - nu).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_NEAR(r.nis, nu.dot(S.llt().solve(nu)), 1e-12 * r.nis);
  EXPECT_FALSE(r.rejected);
  // AND the unscented filter's S (from its sigma points) agrees where the model is nearly linear
  InsUkf ukf(config(EstimatorType::ukf), x.pva, 0, 10'000'000);
  InnovationRecord ru;
  ukf.update(model, R, 1, "velocity", ru);
  EXPECT_LT((ru.S - S).cwiseAbs().maxCoeff(), 1e-4 * S.cwiseAbs().maxCoeff());
  EXPECT_NEAR(ru.nis, r.nis, 1e-4 * r.nis);
}

TEST(InnovationRecord, ADivergenceCarriesTheRefusedInnovationAndThoseAppliedBeforeIt) {
  // GIVEN the radar navigator and an EGI message whose position agrees with its estimate but
  // whose velocity is 50 m/s off (NIS ~ 1e4 against a gate of ~45)
  const InsState x = sample_state();
  RadarNavigatorConfig cfg;
  cfg.filter = config(EstimatorType::ekf);
  RadarNavigator nav(cfg, x.pva, 0, 10'000'000);
  EgiOutput egi;
  egi.pva = x.pva;
  egi.pva.pos = earth::lla_plus_ned(x.pva.pos, Vec3(1.0, -0.5, 0.2));
  egi.pva.v_eb_n += Vec3(50.0, 0.0, 0.0);
  egi.sigma_pos_n = Vec3::Constant(1.0);
  egi.sigma_vel_n = Vec3::Constant(0.1);
  egi.sigma_att_n = Vec3::Constant(1e-3);
  try {
    nav.update(egi);
    FAIL() << "no divergence";
  } catch (const DivergenceError& e) {
    // THEN the error holds the message's updates in order: the position update, applied, then
    // the refused velocity innovation with its S and NIS (νᵀ S⁻¹ ν above the gate)
    const std::span<const InnovationRecord> in = e.innovations();
    ASSERT_EQ(in.size(), 2u);
    EXPECT_EQ(in[0].type, RadarNavigator::egi_position);
    EXPECT_FALSE(in[0].rejected);
    EXPECT_EQ(in[1].type, RadarNavigator::egi_velocity);
    EXPECT_TRUE(in[1].rejected);
    ASSERT_EQ(in[1].m, 3);
    const Mat3 S = in[1].S;
    const Vec3 nu = in[1].nu;
    EXPECT_NEAR(nu.x(), 50.0, 1.0);
    EXPECT_NEAR(in[1].nis, nu.dot(S.llt().solve(nu)), 1e-9 * in[1].nis);
    EXPECT_GT(in[1].nis, 1e3);
    EXPECT_NE(e.reason().find("egi_velocity"), std::string::npos) << e.reason();
  }
}

InsFilterConfig with_position_error_states(AidingErrorUse use) {
  InsFilterConfig c = config(EstimatorType::ekf);
  AidingErrorGroup g;
  g.block = "x_pos_err";
  g.unit = "m";
  g.type = 0;
  g.sigma = {2.0, 3.0, 4.0};
  g.tau_s = 30.0;
  g.use = use;
  c.aiding_errors.groups = {g};
  return c;
}

TEST(AidingErrorStates, PropagateAsStationaryGaussMarkovAndEnterTheUpdateWithMinusIdentity) {
  // GIVEN an extended filter with three Gauss–Markov position-fix error states (σ 2, 3, 4 m, τ 30 s)
  const InsState x = sample_state();
  InsFilter f(with_position_error_states(AidingErrorUse::estimated), x.pva, 0, 10'000'000);
  ASSERT_EQ(f.aiding_error_dim(), 3);
  Eigen::MatrixXd P(24, 24);
  f.full_covariance(P);
  EXPECT_NEAR(P(21, 21), 4.0, 1e-12);
  EXPECT_NEAR(P(23, 23), 16.0, 1e-12);
  EXPECT_EQ(P.topRightCorner(21, 3).cwiseAbs().maxCoeff(), 0.0);
  // WHEN a position fix 6 m north of the estimate updates it
  const Mat3 R = Mat3::Identity() * 0.01;
  const earth::Lla z = earth::lla_plus_ned(x.pva.pos, Vec3(6.0, 0.0, 0.0));
  InnovationRecord r;
  f.update(PositionAtLeverArm(Vec3::Zero(), z), R, 0, "position", r);
  // THEN S = H P Hᵀ + R with H = [−I, 0, …, −I]: the prior position variance plus the fix
  // error's σ² plus R (no prior cross-covariance), and the 6 m splits between the position
  // estimate and â in the ratio of their variances
  const double s_nn = 4.0 + 0.01 + config(EstimatorType::ekf).init_sigma_pos_m[0] * config(EstimatorType::ekf).init_sigma_pos_m[0];
  EXPECT_NEAR(r.S(0, 0), s_nn, 1e-9);
  const double a_north = f.aiding_error_estimate()[0];
  EXPECT_NEAR(a_north, 6.0 * 4.0 / s_nn, 1e-6);
  // AND the update correlated the position and the fix-error state (negative: either explains ν)
  f.full_covariance(P);
  EXPECT_LT(P(0, 21), 0.0);
  // AND with no further updates over 30 s (one τ) the state decays by e⁻¹ and its variance
  // returns toward σ² (stationary Gauss–Markov: P_aa → σ² from below)
  ImuIncrement inc;
  inc.dv_ib_b = Vec3(0.0, 0.0, -9.80665) * 0.01;
  const double p_after = P(21, 21);
  for (int k = 0; k < 3000; ++k) f.propagate(inc);
  f.flush_covariance();
  EXPECT_NEAR(f.aiding_error_estimate()[0], a_north * std::exp(-1.0), 1e-9);
  f.full_covariance(P);
  EXPECT_NEAR(P(21, 21), 4.0 - (4.0 - p_after) * std::exp(-2.0), 1e-6);
}

TEST(AidingErrorStates, ConsideredStatesAreNeverCorrectedButShapeTheGain) {
  // GIVEN the same filter twice: estimated and considered (Schmidt) fix-error states, and a
  // plain one whose R carries the fix error's variance as white noise
  const InsState x = sample_state();
  InsFilter est(with_position_error_states(AidingErrorUse::estimated), x.pva, 0, 10'000'000);
  InsFilter con(with_position_error_states(AidingErrorUse::considered), x.pva, 0, 10'000'000);
  InsFilter plain(config(EstimatorType::ekf), x.pva, 0, 10'000'000);
  const Mat3 R = Mat3::Identity() * 0.01;
  const Mat3 R_white = R + Mat3(Vec3(4.0, 9.0, 16.0).asDiagonal());
  const earth::Lla z = earth::lla_plus_ned(x.pva.pos, Vec3(6.0, -3.0, 2.0));
  InnovationRecord r1, r2, r3;
  est.update(PositionAtLeverArm(Vec3::Zero(), z), R, 0, "position", r1);
  con.update(PositionAtLeverArm(Vec3::Zero(), z), R, 0, "position", r2);
  plain.update(PositionAtLeverArm(Vec3::Zero(), z), R_white, 0, "position", r3);
  // THEN the considered states stay at zero with their prior variance
  EXPECT_EQ(con.aiding_error_estimate().cwiseAbs().maxCoeff(), 0.0);
  EXPECT_NE(est.aiding_error_estimate().cwiseAbs().maxCoeff(), 0.0);
  Eigen::MatrixXd P(24, 24);
  con.full_covariance(P);
  EXPECT_NEAR(P(21, 21), 4.0, 1e-12);
  // AND at the first update (no cross-covariance yet) the Schmidt gain of the inertial states
  // equals the white filter's with the fix error in R: the same S, state and P
  EXPECT_LT((r2.S - r3.S).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(local(con.state(), plain.state()).norm(), 1e-9);
  EXPECT_LT((con.P() - plain.P()).cwiseAbs().maxCoeff(), 1e-9 * plain.P().cwiseAbs().maxCoeff());
  // AND the estimated filter's inertial P is the same too (its own gain only moves â)
  EXPECT_LT((est.P() - plain.P()).cwiseAbs().maxCoeff(), 1e-9 * plain.P().cwiseAbs().maxCoeff());
}

TEST(Unscented, PropagationAgreesWithTheExtendedOneForSmallErrors) {
  // GIVEN both estimators on 10 s of a level turn at 100 Hz, from the same start
  const InsState x0 = sample_state();
  InsFilter ekf(config(EstimatorType::ekf), x0.pva, 0, 10'000'000);
  InsUkf ukf(config(EstimatorType::ukf), x0.pva, 0, 10'000'000);
  ImuIncrement inc;
  inc.dtheta_ib_b = Vec3(0.0, 0.0, 0.05) * 0.01;
  inc.dv_ib_b = Vec3(0.0, 9.0, -9.80665) * 0.01;
  for (int k = 0; k < 1000; ++k) {
    ekf.propagate(inc);
    ukf.propagate(inc);
  }
  // THEN their covariances agree to a few per cent per element of the diagonal (the second
  // order the sigma points see over 10 s of 1 mrad / 2 m errors)
  for (int i = 0; i < kNumStates; ++i) {
    EXPECT_NEAR(ukf.P()(i, i), ekf.P()(i, i), 0.03 * ekf.P()(i, i)) << "state " << i;
  }
  EXPECT_LT(local(ukf.state(), ekf.state()).head<9>().norm(), 1e-3);
}

TEST(Unscented, NotPositiveDefiniteCovarianceIsADivergenceWithTheReason) {
  // GIVEN an unscented filter whose R makes the update's S singular-in-effect: a huge negative
  // R is not a covariance; the innovation covariance is then not positive definite
  const InsState x = sample_state();
  InsUkf ukf(config(EstimatorType::ukf), x.pva, 0, 10'000'000);
  InnovationRecord r;
  const Mat3 bad = -1e6 * Mat3::Identity();
  try {
    ukf.update(PositionAtLeverArm(Vec3::Zero(), x.pva.pos), bad, 0, "egi_position", r);
    FAIL() << "no divergence";
  } catch (const DivergenceError& e) {
    EXPECT_NE(e.reason().find("egi_position"), std::string::npos) << e.reason();
    EXPECT_NE(e.reason().find("not positive definite"), std::string::npos) << e.reason();
  }
  // AND a non-finite IMU increment ends the run at the next covariance step, naming it
  InsUkf ukf2(config(EstimatorType::ukf), x.pva, 0, 10'000'000);
  ImuIncrement nan;
  nan.dv_ib_b.x() = std::nan("");
  try {
    for (int k = 0; k < 10; ++k) ukf2.propagate(nan);
    FAIL() << "no divergence";
  } catch (const DivergenceError& e) {
    EXPECT_EQ(e.time(), 100'000'000);
  }
}

TEST(Estimators, TheFactoryBuildsTheConfiguredType) {
  const InsState x = sample_state();
  EXPECT_NE(dynamic_cast<InsFilter*>(make_ins_estimator(config(EstimatorType::ekf), x.pva, 0, 10'000'000).get()),
            nullptr);
  EXPECT_NE(dynamic_cast<InsUkf*>(make_ins_estimator(config(EstimatorType::ukf), x.pva, 0, 10'000'000).get()),
            nullptr);
}

}  // namespace
}  // namespace navmc::nav
