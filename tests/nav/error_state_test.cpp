// The error-state dynamics and measurement Jacobians of the navigation filters against
// finite differences of the nonlinear models they linearize.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <numbers>

#include "core/attitude.hpp"
#include "core/error.hpp"
#include "earth/earth.hpp"
#include "nav/error_state.hpp"
#include "nav/ins_filter.hpp"
#include "nav/strapdown.hpp"
#include "filter_config.hpp"
#include "core/units.hpp"

namespace navmc::nav {
namespace {

/// Truth and estimate of everything the 21 states describe (nav_state.hpp), with the
/// filter's ⊞ (retract) and ⊟ (local): estimate = truth ⊞ error.
using FullState = InsState;
FullState plus(const FullState& x, const StateVec& d) { return retract(x, d); }
StateVec minus(const FullState& est, const FullState& truth) { return local(est, truth); }

struct Scenario {
  FullState truth;
  Vec3 f_b, w_b;  // true specific force and angular rate, body axes
  ProcessNoise noise;
};

Scenario scenario() {
  Scenario s;
  s.truth.pva.pos = {37.0 * units::kDeg_rad, 127.0 * units::kDeg_rad, 3000.0};
  s.truth.pva.v_eb_n = Vec3(180.0, 60.0, -5.0);
  s.truth.pva.q_b_n = att::quat_from_euler({30.0 * units::kDeg_rad, 5.0 * units::kDeg_rad, 20.0 * units::kDeg_rad});
  s.truth.b_a = Vec3(2e-3, -1e-3, 3e-3);
  s.truth.b_g = Vec3(5e-6, -3e-6, 4e-6);
  s.truth.s_a = Vec3(3e-4, -2e-4, 5e-4);
  s.truth.s_g = Vec3(-4e-4, 6e-4, 2e-4);
  s.f_b = Vec3(1.5, 2.0, -11.0);
  s.w_b = Vec3(0.05, -0.02, 0.1);
  s.noise.accel_bias.model = SensorStateModel::gauss_markov;
  s.noise.accel_bias.sigma = 1e-3;
  s.noise.accel_bias.tau_s = 300.0;
  s.noise.gyro_bias.model = SensorStateModel::random_walk;
  s.noise.gyro_scale.model = SensorStateModel::gauss_markov;
  s.noise.gyro_scale.sigma = 1e-4;
  s.noise.gyro_scale.tau_s = 1000.0;
  return s;
}

/// The linearization point of the scenario (estimate = truth).
DynamicsPoint dynamics_point(const Scenario& sc) {
  DynamicsPoint x;
  x.pva = sc.truth.pva;
  x.C_b_n = sc.truth.pva.q_b_n.toRotationMatrix();
  x.f_ib_b = sc.f_b;
  x.omega_ib_b = sc.w_b;
  x.s_a = sc.truth.s_a;
  x.s_g = sc.truth.s_g;
  return x;
}

/// The estimate after n IMU steps of dt with the filter's IMU model: the IMU measures the
/// true motion with the true errors; the estimate corrects with its own bias/scale factor.
FullState propagate(const Scenario& sc, const FullState& x, const FullState& truth_sensors, int n, double dt) {
  StrapdownState m = make_strapdown_state(x.pva);
  ImuIncrement meas;
  meas.dtheta_ib_b = ((Vec3::Ones() + truth_sensors.s_g).cwiseProduct(sc.w_b) + truth_sensors.b_g) * dt;
  meas.dv_ib_b = ((Vec3::Ones() + truth_sensors.s_a).cwiseProduct(sc.f_b) + truth_sensors.b_a) * dt;
  ImuIncrement c;
  c.dtheta_ib_b = (meas.dtheta_ib_b - x.b_g * dt).cwiseQuotient(Vec3::Ones() + x.s_g);
  c.dv_ib_b = (meas.dv_ib_b - x.b_a * dt).cwiseQuotient(Vec3::Ones() + x.s_a);
  for (int k = 0; k < n; ++k) strapdown_step({}, m, c, dt);
  FullState y = x;
  y.pva = m.pva;
  // Sensor states: their own dynamics (Gauss–Markov decay; constants and walks unchanged).
  const double T = n * dt;
  auto decay = [T](const SensorStateConfig& c) { return c.model == SensorStateModel::gauss_markov ? std::exp(-T / c.tau_s) : 1.0; };
  y.b_a = truth_sensors.b_a + (x.b_a - truth_sensors.b_a) * decay(sc.noise.accel_bias);
  y.b_g = truth_sensors.b_g + (x.b_g - truth_sensors.b_g) * decay(sc.noise.gyro_bias);
  y.s_a = truth_sensors.s_a + (x.s_a - truth_sensors.s_a) * decay(sc.noise.accel_scale);
  y.s_g = truth_sensors.s_g + (x.s_g - truth_sensors.s_g) * decay(sc.noise.gyro_scale);
  return y;
}

TEST(ErrorDynamics, TransitionMatchesFiniteDifferencesOfTheMechanization) {
  // GIVEN a manoeuvring point (bank 30°, climbing turn at 190 m/s, 37° N) and the filter's
  // discretized Φ over 0.1 s
  const Scenario sc = scenario();
  constexpr int kSteps = 10;
  constexpr double kDt = 0.01, kT = kSteps * kDt;
  const DynamicsPoint x = dynamics_point(sc);
  const StateMat F = error_dynamics(x, sc.noise);
  // exp(FT) by its Taylor series (‖FT‖ ≈ 1.1 for the attitude-to-velocity coupling:
  // 25 terms leave < 1e-20): checks F itself, independent of the filter's second-order Φ.
  StateMat Phi = StateMat::Identity(), term = StateMat::Identity();
  for (int k = 1; k <= 25; ++k) {
    term = term * F * (kT / k);
    Phi += term;
  }
  // WHEN each error state is perturbed by ±ε and the mechanization runs for 0.1 s on the
  // estimate and on the truth
  const FullState truth_end = propagate(sc, sc.truth, sc.truth, kSteps, kDt);
  // ε large enough that even the smallest path (sensor state → position, ~T³) moves the
  // position by > 1e-7 m, far above its double resolution (~4e-10 m in lat/lon), and small
  // enough to stay linear (attitude errors ≤ 1e-4 rad).
  const double eps[kNumStates] = {10, 10, 10, 1e-2, 1e-2, 1e-2, 1e-4, 1e-4, 1e-4, 1e-2, 1e-2, 1e-2,
                                  1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3};
  StateMat Phi_num;
  for (int j = 0; j < kNumStates; ++j) {
    StateVec d = StateVec::Zero();
    d[j] = eps[j];
    const StateVec up = minus(propagate(sc, plus(sc.truth, d), sc.truth, kSteps, kDt), truth_end);
    const StateVec dn = minus(propagate(sc, plus(sc.truth, -d), sc.truth, kSteps, kDt), truth_end);
    Phi_num.col(j) = (up - dn) / (2.0 * eps[j]);
  }
  // THEN every element agrees with exp(FT). They differ only by the linearization (the
  // central differences cancel the second-order terms; ε is small) and by F being frozen
  // over T while the mechanization lets the attitude turn by |ω|T = 0.011 rad, which changes
  // the f- and ω-dependent blocks by that fraction over the interval, and up to ~3× that on
  // the third-order paths (sensor state → attitude → velocity → position): 5e-2 per block.
  // A wrong sign or a missing term is an O(1) error.
  // Checked block by block (3×3 blocks of Φ − I), each relative to its own largest element,
  // so that the small blocks — transport rate, gravity gradient, ~1e-6 — are tested as
  // strictly as the large ones. Blocks that are zero in exp(FT) must be zero to 1e-9.
  double worst = 0.0;
  int wi = 0, wj = 0;
  const StateMat D = Phi - StateMat::Identity(), Dn = Phi_num - StateMat::Identity();
  for (int bi = 0; bi < 7; ++bi) {
    for (int bj = 0; bj < 7; ++bj) {
      const Mat3 a = D.block<3, 3>(3 * bi, 3 * bj), n = Dn.block<3, 3>(3 * bi, 3 * bj);
      const double scale = a.cwiseAbs().maxCoeff();
      const double err = (n - a).cwiseAbs().maxCoeff();
      const double rel = scale > 0.0 ? std::max(0.0, err - 1e-9) / scale : err / 1e-9 * 1e-3;
      if (rel > worst) {
        worst = rel;
        wi = bi;
        wj = bj;
      }
    }
  }
  std::printf("Phi vs finite differences: worst block (%d, %d), relative error %.3e\n", wi, wj, worst);
  std::cout << "  exp(FT) block:\n" << D.block<3, 3>(3 * wi, 3 * wj) << "\n  numerical:\n"
            << Dn.block<3, 3>(3 * wi, 3 * wj) << "\n";
  EXPECT_LT(worst, 5e-2);
  // AND the small transport and gravity-gradient terms are seen, not just the identity.
  EXPECT_GT(std::abs(Phi_num(kIdxV + 2, kIdxP + 2)), 1e-7);
}

TEST(CovariancePropagation, BlockedFormEqualsDenseForm) {
  // GIVEN the manoeuvring point, Gauss–Markov and random-walk sensor states, and a full P
  const Scenario sc = scenario();
  const DynamicsPoint x = dynamics_point(sc);
  ProcessNoise m = sc.noise;
  m.accel_psd = 1e-6;
  m.gyro_psd = 1e-9;
  m.gyro_bias.psd = 1e-12;
  const StateMat F = error_dynamics(x, m), Q = process_noise_density(x, m);
  StateMat L = StateMat::Random();
  StateMat P = L * L.transpose() + StateMat::Identity();
  // WHEN it is propagated over 0.1 s by the dense Φ P Φᵀ + Q_d and by the blocked form
  StateMat Phi, Qd;
  discretize(F, Q, 0.1, Phi, Qd);
  const StateMat dense = Phi * P * Phi.transpose() + Qd;
  propagate_covariance(F, Q, 0.1, P);
  // THEN they agree to rounding (relative 1e-13 of the largest element)
  EXPECT_LT((P - dense).cwiseAbs().maxCoeff(), 1e-13 * dense.cwiseAbs().maxCoeff());
}

/// A measurement model's ν and H at a state.
struct Linearized {
  Vec3 nu;
  Eigen::Matrix<double, 3, kNumStates> H;
};
Linearized linearized(const MeasurementModel& model, const FullState& x) {
  Linearized m;
  model.linearize(x, m.nu, m.H);
  return m;
}
Vec3 nu_at(const MeasurementModel& model, const FullState& x) {
  Vec3 nu;
  model.innovation(x, nu);
  return nu;
}

/// Numerical ∂ν/∂δx by central differences of a measurement function of the estimate.
template <class Fn>
Eigen::Matrix<double, 3, kNumStates> numerical_H(const FullState& truth, Fn nu_of) {
  // ε: big enough that ν moves by ≥ 1e-4 m(/s), far above the ~1e-8 m rounding of the
  // geodetic conversions inside h; central differences cancel the second-order terms.
  const double eps[kNumStates] = {1.0, 1.0, 1.0, 1e-2, 1e-2, 1e-2, 1e-4, 1e-4, 1e-4, 1e-2, 1e-2, 1e-2,
                                  1e-4, 1e-4, 1e-4, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3};
  Eigen::Matrix<double, 3, kNumStates> H;
  for (int j = 0; j < kNumStates; ++j) {
    StateVec d = StateVec::Zero();
    d[j] = eps[j];
    H.col(j) = (nu_of(plus(truth, d)) - nu_of(plus(truth, -d))) / (2.0 * eps[j]);
  }
  return H;
}

/// max |H_num − H| over max(1, |H|) per column (a position H has unit and lever-arm-sized
/// entries; a velocity H has ω·l-sized ones).
double worst_column_error(const Eigen::Matrix<double, 3, kNumStates>& Hn, const Eigen::Matrix<double, 3, kNumStates>& H) {
  double w = 0.0;
  for (int j = 0; j < kNumStates; ++j) {
    const double scale = std::max(1e-3, H.col(j).cwiseAbs().maxCoeff());
    w = std::max(w, (Hn.col(j) - H.col(j)).cwiseAbs().maxCoeff() / scale);
  }
  return w;
}

// Lever arm of the paper's geometry: radar IMU in the nose, EGI 6.2 m aft and 0.4 m up.
const Vec3 kLever_b(-6.2, 0.3, -0.4);

TEST(MeasurementJacobian, PositionThroughTheLeverArm) {
  const Scenario sc = scenario();
  const earth::Lla z = lever_arm_position(sc.truth.pva, kLever_b);  // error-free measurement
  const PositionAtLeverArm model(kLever_b, z);
  const auto nu_of = [&](const FullState& est) { return nu_at(model, est); };
  const Linearized m = linearized(model, sc.truth);
  EXPECT_LT(m.nu.norm(), 1e-6);  // at the truth the innovation vanishes
  const auto Hn = numerical_H(sc.truth, nu_of);
  const double w = worst_column_error(Hn, m.H);
  std::printf("position H vs finite differences: worst %.3e\n", w);
  if (w > 1e-4) std::cout << "numerical:\n" << Hn.leftCols(9) << "\nanalytic:\n" << m.H.leftCols(9) << "\n";
  // Linearization only: central differences leave O(ε²) (1e-8), the ~1e-8 m rounding of
  // the geodetic conversions over ε|l| ~ 6e-4 m gives ~2e-5, and the NED frames at the
  // antenna and at the body differ by |l|/R = 1e-6 rad: 1e-4.
  EXPECT_LT(w, 1e-4);
}

TEST(MeasurementJacobian, VelocityThroughTheLeverArmWithRotation) {
  const Scenario sc = scenario();
  // The IMU measures ω̃ = (1 + s_g) ω + b_g; the estimate corrects it with its own b̂_g, ŝ_g.
  const Vec3 w_meas = (Vec3::Ones() + sc.truth.s_g).cwiseProduct(sc.w_b) + sc.truth.b_g;
  const auto corrected = [&](FullState est) {
    est.omega_ib_b = (w_meas - est.b_g).cwiseQuotient(Vec3::Ones() + est.s_g);
    return est;
  };
  const Vec3 z = lever_arm_velocity(sc.truth.pva, sc.w_b, kLever_b);
  const VelocityAtLeverArm model(kLever_b, z);
  const auto nu_of = [&](const FullState& est) { return nu_at(model, corrected(est)); };
  const Linearized m = linearized(model, corrected(sc.truth));
  EXPECT_LT(m.nu.norm(), 1e-12);
  const double w = worst_column_error(numerical_H(sc.truth, nu_of), m.H);
  std::printf("velocity H vs finite differences: worst %.3e\n", w);
  // The filter's H drops the δ(C_n_b ω_ie) term of the attitude error (|ω_ie| |l| ~ 5e-4 m/s
  // per rad against |ω| |l| ~ 0.7) and the (1 + ŝ) factor of δω (~1e-3): 2e-3 relative.
  EXPECT_LT(w, 2e-3);
}

TEST(MeasurementJacobian, AttitudeThroughTheMounting) {
  const Scenario sc = scenario();
  const Quat q_m_b = att::quat_from_euler({0.5 * units::kDeg_rad, -1.0 * units::kDeg_rad, 180.0 * units::kDeg_rad});  // mounted backwards
  const Quat z = sc.truth.pva.q_b_n * q_m_b;
  const AttitudeOfMountedUnit model(q_m_b, z);
  const auto nu_of = [&](const FullState& est) { return nu_at(model, est); };
  const Linearized m = linearized(model, sc.truth);
  EXPECT_LT(m.nu.norm(), 1e-12);
  const double w = worst_column_error(numerical_H(sc.truth, nu_of), m.H);
  std::printf("attitude H vs finite differences: worst %.3e\n", w);
  EXPECT_LT(w, 1e-6);
}

using test::small_filter_config;

TEST(FilterDivergence, NonFiniteIncrementsThrowWithTheTime) {
  // GIVEN a filter running on finite increments for 1 s
  const Scenario sc = scenario();
  InsFilter f(small_filter_config(), sc.truth.pva, 0, 10'000'000);
  ImuIncrement inc;
  inc.dtheta_ib_b = sc.w_b * 0.01;
  inc.dv_ib_b = sc.f_b * 0.01;
  for (int k = 0; k < 100; ++k) f.propagate(inc);
  // WHEN a NaN arrives at t = 1.01 s
  inc.dv_ib_b.x() = std::nan("");
  // THEN the next covariance propagation (at 1.1 s) reports a divergence with its time,
  // and nothing crashes
  try {
    for (int k = 0; k < 10; ++k) f.propagate(inc);
    FAIL() << "no divergence reported";
  } catch (const DivergenceError& e) {
    EXPECT_EQ(e.time(), 1'100'000'000);
    EXPECT_NE(e.reason().find("non-finite"), std::string::npos) << e.reason();
  }
}

TEST(FilterDivergence, InnovationBeyondItsGateThrows) {
  // GIVEN a filter at the truth with 5 m position σ
  const Scenario sc = scenario();
  InsFilter f(small_filter_config(), sc.truth.pva, 0, 10'000'000);
  const Mat3 R = Mat3::Identity();
  // WHEN a position fix 1 km away arrives (NIS ~ 4e4 against a gate of ~45 at 1e-9)
  const earth::Lla far = earth::lla_plus_ned(sc.truth.pva.pos, Vec3(1000.0, 0.0, 0.0));
  // THEN it is a divergence naming the measurement type, and a close fix is accepted
  try {
    InnovationRecord r;
    f.update(PositionAtLeverArm(Vec3::Zero(), far), R, 0, "gnss_position", r);
    FAIL() << "gate not applied";
  } catch (const DivergenceError& e) {
    EXPECT_NE(e.reason().find("gnss_position"), std::string::npos) << e.reason();
    EXPECT_NE(e.reason().find("gate"), std::string::npos) << e.reason();
  }
  const earth::Lla near = earth::lla_plus_ned(sc.truth.pva.pos, Vec3(3.0, -2.0, 1.0));
  InnovationRecord r;
  f.update(PositionAtLeverArm(Vec3::Zero(), near), R, 0, "gnss_position", r);
  EXPECT_EQ(r.m, 3);
  EXPECT_GT(r.nis, 0.0);
  EXPECT_LT(r.nis, 10.0);
}

TEST(FilterConfig, BadValuesNameTheField) {
  InsFilterConfig c = small_filter_config();
  c.covariance_rate_hz = 30.0;  // does not divide 100 Hz
  try {
    InsFilter f(c, scenario().truth.pva, 0, 10'000'000);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "covariance_rate_hz");
  }
  c = small_filter_config();
  c.noise.accel_bias.model = SensorStateModel::gauss_markov;
  c.noise.accel_bias.tau_s = 0.0;
  try {
    InsFilter f(c, scenario().truth.pva, 0, 10'000'000);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "noise.accel_bias.tau_s");
  }
}

}  // namespace
}  // namespace navmc::nav
