#pragma once
/// @file error_state.hpp
/// The 21-state error state of both navigation filters and its continuous-time dynamics.
///
/// State order (paper eq. 25), all "estimate minus truth":
///
///   index  0..2   δp_n   [m]      position error, NED metres at the estimate:
///                                 [(R_N+h) δlat, (R_E+h) cos(lat) δlon, −δh]
///          3..5   δv_n   [m/s]    velocity error v̂_eb_n − v_eb_n
///          6..8   δψ_n   [rad]    attitude error: Ĉ_b_n = exp([δψ_n×]) C_b_n  (≈ (I + [δψ×]) C)
///          9..11  δb_a   [m/s²]   accelerometer bias error b̂_a − b_a
///         12..14  δb_g   [rad/s]  gyro bias error b̂_g − b_g
///         15..17  δs_a   [-]      accelerometer scale-factor error ŝ_a − s_a
///         18..20  δs_g   [-]      gyro scale-factor error ŝ_g − s_g
///
/// IMU model the filter assumes, per axis: f̃ = (1 + s_a) f + b_a + w_a, ω̃ = (1 + s_g) ω + b_g + w_g,
/// corrected as f̂ = (f̃ − b̂_a)/(1 + ŝ_a), so δf = f̂ − f = −(f δs_a + δb_a)/(1 + ŝ_a) + w_a/(1 + ŝ_a)
/// (the scale-factor coupling δf = −diag(f) δs_a, δω = −diag(ω) δs_g of the issue, signs
/// for "estimate minus truth").
///
/// Error dynamics δẋ = F δx + G w (Groves 2nd ed. §14.2.4, eq. 14.64–14.71, rewritten for
/// NED-metre position errors and derived again for this sign convention; every block is
/// checked against finite differences of the strapdown mechanization in
/// tests/nav/error_state_test.cpp):
///   δψ̇ = −[ω_in×] δψ − ∂ω_in/∂p δp − ∂ω_in/∂v δv + C_b_n δω
///   δv̇ = −[f_n×] δψ + (∂g/∂p + [v×](2 ∂ω_ie/∂p + ∂ω_en/∂p)) δp
///        + (−[(2ω_ie + ω_en)×] + [v×] ∂ω_en/∂v) δv + C_b_n δf
///   δṗ = δv + (transport of the NED-metre error)·δp
/// Sensor states: random constant (0), random walk (0, driven by white noise of PSD q) or
/// first-order Gauss–Markov (−1/τ, PSD 2σ²/τ), chosen per group.
///
/// Discretization over a covariance interval Δt (the mechanization's quantities averaged
/// over the IMU steps in it): Φ = I + FΔt + ½(FΔt)², Q_d = QΔt + ½(FQ + QFᵀ)Δt² + ⅓FQFᵀΔt³
/// (second-order series, Groves §3.2.3 / Brown & Hwang §7.3), Q = G Q_c Gᵀ.

#include <Eigen/Core>

#include "core/state_layout.hpp"
#include "core/types.hpp"
#include "earth/pva.hpp"

namespace navmc::nav {

inline constexpr int kNumStates = kInsErrorStates;  ///< ins_error_layout().dim()
inline constexpr int kIdxP = 0, kIdxV = 3, kIdxPsi = 6, kIdxBa = 9, kIdxBg = 12, kIdxSa = 15, kIdxSg = 18;

using StateVec = Eigen::Matrix<double, kNumStates, 1>;
using StateMat = Eigen::Matrix<double, kNumStates, kNumStates>;

/// The stochastic model of one group of three sensor states (biases or scale factors).
enum class SensorStateModel {
  random_constant,  ///< ẋ = 0, no process noise
  random_walk,      ///< ẋ = w, PSD `psd`
  gauss_markov,     ///< ẋ = −x/τ + w, PSD 2σ²/τ (σ the steady-state 1σ)
};

struct SensorStateConfig {
  SensorStateModel model = SensorStateModel::random_constant;
  double sigma = 0.0;    ///< [unit] initial 1σ (random constant, random walk) and steady-state 1σ (Gauss–Markov)
  double psd = 0.0;      ///< [unit²/s] random-walk driving PSD
  double tau_s = 0.0;    ///< [s] Gauss–Markov correlation time
  /// Throws ConfigError naming `prefix.field`.
  void validate(const std::string& prefix) const;
  /// [1/s] the diagonal of F for this group, and [unit²/s] the driving PSD.
  double f_diag() const { return model == SensorStateModel::gauss_markov ? -1.0 / tau_s : 0.0; }
  double q_psd() const {
    switch (model) {
      case SensorStateModel::random_walk: return psd;
      case SensorStateModel::gauss_markov: return 2.0 * sigma * sigma / tau_s;
      default: return 0.0;
    }
  }
};

/// What the error dynamics need from the mechanization over one covariance interval.
struct DynamicsPoint {
  earth::Pva pva;                   ///< the estimate (mid-interval or end)
  Mat3 C_b_n = Mat3::Identity();    ///< [-] attitude of the estimate
  Vec3 f_ib_b = Vec3::Zero();       ///< [m/s²] corrected specific force, interval mean
  Vec3 omega_ib_b = Vec3::Zero();   ///< [rad/s] corrected angular rate, interval mean
  Vec3 s_a = Vec3::Zero();          ///< [-] estimated accelerometer scale factor
  Vec3 s_g = Vec3::Zero();          ///< [-] estimated gyro scale factor
};

struct ProcessNoise {
  double accel_psd = 0.0;  ///< [m²/s³] VRW² (white specific-force noise)
  double gyro_psd = 0.0;   ///< [rad²/s] ARW² (white angular-rate noise)
  SensorStateConfig accel_bias, gyro_bias, accel_scale, gyro_scale;
};

/// The continuous-time F at a point.
StateMat error_dynamics(const DynamicsPoint& x, const ProcessNoise& model);
/// The continuous-time process-noise density Q = G Q_c Gᵀ at a point.
StateMat process_noise_density(const DynamicsPoint& x, const ProcessNoise& model);

/// Φ and Q_d over Δt by the second-order series above.
void discretize(const StateMat& F, const StateMat& Q, double dt, StateMat& Phi, StateMat& Qd);

/// P ← Φ P Φᵀ + Q_d with Φ, Q_d of discretize(), exploiting the structure of F and Q: the
/// sensor rows of F are diagonal, and Q couples nothing across the navigation and sensor
/// blocks (~10k multiply-adds instead of ~46k dense). Equal to the dense form to rounding
/// (tests/nav/error_state_test.cpp).
/// With `Phi` not null, also the transition Φ it used (for the cross-covariance of states
/// appended to these, aiding_error.hpp).
void propagate_covariance(const StateMat& F, const StateMat& Q, double dt, StateMat& P, StateMat* Phi = nullptr);

/// The error of `estimate` against `truth` in these coordinates (position, velocity and
/// attitude blocks; the sensor blocks are the caller's).
Vec3 position_error_n(const earth::Lla& estimate, const earth::Lla& truth);
Vec3 attitude_error_n(const Quat& q_est_b_n, const Quat& q_true_b_n);

}  // namespace navmc::nav
