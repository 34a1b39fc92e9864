#pragma once
/// @file ins_filter.hpp
/// The closed-loop error-state EKF shared by the EGI's loosely coupled filter and the
/// radar's integrated navigation filter: strapdown on corrected IMU increments, covariance
/// propagation at its own rate with the mechanization's quantities averaged in between,
/// Joseph-form updates with innovation records, feedback of the estimated errors into the
/// navigation solution and the IMU corrections, and the attitude reset Jacobian.
/// State layout and dynamics: error_state.hpp.
///
/// Measurement models (innovation ν = z − h(x̂) ≈ H δx + n, δx = estimate − truth):
///  - position of a point at lever arm l_b (a GNSS antenna, or the EGI reference point
///    seen from the radar IMU): h = p̂ ⊕ Ĉ_b_n l_b; ν = NED offset from h to z;
///    H = [−I, 0, [Ĉl×], 0, 0, 0, 0]  (paper eq. 28, in NED metres).
///  - velocity of that point: h = v̂ + Ĉ_b_n (ω̂_eb_b × l_b), ω_eb_b = ω_ib_b − C_n_b ω_ie_n;
///    H = [0, −I, [Ĉ(ω̂_eb×l)×], 0, −Ĉ[l×], 0, −Ĉ[l×]diag(ω̂_ib)]. Paper eq. 29 writes
///    ω_ib − C_n_b ω_in; the Earth-relative velocity of a lever arm needs ω_eb (the two differ
///    by the transport rate, ω_en × Ĉl ≈ 3e-5 rad/s × |l|).
///  - attitude of a unit mounted with q_m_b (its axes → this IMU's body axes):
///    h = Ĉ_b_n C_m_b; ν = log(C_meas hᵀ) (NED rotation vector); H = [0, 0, −I, 0, ...].
/// Divergence (non-finite state or covariance, a covariance that is not positive definite,
/// an innovation beyond its gate) throws DivergenceError with the time and the reason.

#include <cstdint>
#include <stdexcept>
#include <string>

#include "core/random.hpp"
#include "core/time.hpp"
#include "nav/error_state.hpp"
#include "nav/strapdown.hpp"

namespace navmc::nav {

enum class MeasurementType : std::uint8_t {
  gnss_position = 0,
  gnss_velocity = 1,
  egi_position = 2,
  egi_velocity = 3,
  egi_attitude = 4,
};
inline constexpr int kNumMeasurementTypes = 5;
const char* to_string(MeasurementType t);

/// A filter's run ended: the state or covariance stopped being meaningful.
class DivergenceError : public std::runtime_error {
 public:
  DivergenceError(Ticks t, const std::string& reason)
      : std::runtime_error("filter diverged at t = " + std::to_string(to_seconds(t)) + " s: " + reason),
        t_(t), reason_(reason) {}
  Ticks time() const noexcept { return t_; }
  const std::string& reason() const noexcept { return reason_; }

 private:
  Ticks t_;
  std::string reason_;
};

struct InsFilterConfig {
  StrapdownConfig strapdown;
  ProcessNoise noise;                            ///< the IMU and sensor-state models the filter assumes
  double covariance_rate_hz = 10.0;              ///< [Hz] covariance propagation rate (a divisor of the IMU rate)
  Vec3 init_sigma_pos_m = Vec3::Constant(5.0);   ///< [m] initial 1σ NED
  Vec3 init_sigma_vel_mps = Vec3::Constant(0.5); ///< [m/s]
  Vec3 init_sigma_att_rad = Vec3::Constant(1e-3);///< [rad]
  /// An innovation whose NIS exceeds the χ²(m) quantile at 1 − this probability is a
  /// divergence (0 disables the gate).
  double gate_probability = 1e-9;

  void validate(Ticks imu_period) const;
};

/// A linearized 3-vector measurement: innovation ν = z − h(x̂) and H = ∂ν/∂δx.
struct Linearized3 {
  Vec3 nu = Vec3::Zero();
  Eigen::Matrix<double, 3, kNumStates> H = Eigen::Matrix<double, 3, kNumStates>::Zero();
};

/// Position of the point at lever arm l_b of an estimated body, against a measured position.
Linearized3 position_measurement(const earth::Pva& est, const Vec3& lever_b, const earth::Lla& z);
/// Earth-relative velocity of that point; ω_ib_b is the estimate's corrected angular rate.
Linearized3 velocity_measurement(const earth::Pva& est, const Vec3& omega_ib_b, const Vec3& lever_b, const Vec3& z_n);
/// Attitude of a unit mounted with q_m_b (unit axes → body axes), measured as q_m_n.
Linearized3 attitude_measurement(const earth::Pva& est, const Quat& q_m_b, const Quat& z_q_m_n);
/// The predicted position and velocity of the point at lever arm l_b.
earth::Lla lever_arm_position(const earth::Pva& body, const Vec3& lever_b);
Vec3 lever_arm_velocity(const earth::Pva& body, const Vec3& omega_ib_b, const Vec3& lever_b);

/// One measurement update as the consistency statistics need it.
struct InnovationRecord {
  Ticks t = 0;
  MeasurementType type = MeasurementType::gnss_position;
  int m = 0;                                              ///< measurement dimension (≤ 9)
  Eigen::Matrix<double, 9, 1> nu = Eigen::Matrix<double, 9, 1>::Zero();  ///< innovation
  Eigen::Matrix<double, 9, 9> S = Eigen::Matrix<double, 9, 9>::Zero();   ///< its covariance
  double nis = 0.0;                                       ///< νᵀ S⁻¹ ν
};

/// The true values the filter's states estimate (for the errors against truth).
struct FilterTruth {
  earth::Pva pva;
  Vec3 accel_bias = Vec3::Zero();  ///< [m/s²]
  Vec3 gyro_bias = Vec3::Zero();   ///< [rad/s]
  Vec3 accel_scale = Vec3::Zero(); ///< [-]
  Vec3 gyro_scale = Vec3::Zero();  ///< [-]
};

class InsFilter {
 public:
  InsFilter(const InsFilterConfig& cfg, const earth::Pva& initial, Ticks t0, Ticks imu_period);

  /// One IMU interval: corrects the increments, integrates, propagates the covariance when due.
  void propagate(const ImuIncrement& measured);

  /// Generic update with ν = z − h(x̂), H = ∂ν/∂δx, R. Instantiated for M = 3 (every
  /// measurement type has three components); InnovationRecord holds up to 9.
  template <int M>
  InnovationRecord update(MeasurementType type, const Eigen::Matrix<double, M, 1>& nu,
                          const Eigen::Matrix<double, M, kNumStates>& H, const Eigen::Matrix<double, M, M>& R);

  /// Position (NED-metre innovation) of the point at lever arm l_b, measured z with 1σ per NED axis.
  InnovationRecord update_position(MeasurementType type, const earth::Lla& z, const Vec3& lever_b,
                                   const Mat3& R);
  /// Earth-relative velocity of the point at lever arm l_b.
  InnovationRecord update_velocity(MeasurementType type, const Vec3& z_n, const Vec3& lever_b, const Mat3& R);
  /// Attitude of a unit whose axes map to this body's by q_m_b.
  InnovationRecord update_attitude(MeasurementType type, const Quat& z_q_m_n, const Quat& q_m_b, const Mat3& R);

  /// Brings the covariance to the current time (done automatically before updates).
  void flush_covariance();

  Ticks time() const { return t_; }
  const earth::Pva& pva() const { return mech_.pva; }
  const StateMat& P() const { return P_; }
  const Vec3& accel_bias() const { return b_a_; }
  const Vec3& gyro_bias() const { return b_g_; }
  const Vec3& accel_scale() const { return s_a_; }
  const Vec3& gyro_scale() const { return s_g_; }
  /// [rad/s] corrected angular rate of the last IMU interval.
  const Vec3& omega_ib_b() const { return last_omega_; }
  /// [m/s²] corrected specific force of the last IMU interval.
  const Vec3& f_ib_b() const { return last_f_; }

  /// The error of the estimate against `truth` in the filter's error-state coordinates.
  StateVec error_against(const FilterTruth& truth) const;

 private:
  void check_state(const char* where) const;
  void apply_correction(const StateVec& dx);

  InsFilterConfig cfg_;
  Ticks t_;
  Ticks imu_period_;
  double dt_;
  int imu_per_cov_;
  StrapdownState mech_;
  Vec3 b_a_ = Vec3::Zero(), b_g_ = Vec3::Zero(), s_a_ = Vec3::Zero(), s_g_ = Vec3::Zero();
  StateMat P_;
  // Covariance interval accumulation.
  int pending_ = 0;
  Vec3 sum_f_ = Vec3::Zero(), sum_w_ = Vec3::Zero();
  Vec3 last_f_ = Vec3::Zero(), last_omega_ = Vec3::Zero();
  double gate_[10] = {};  ///< NIS gate per dimension m (index m)
};

/// An initial estimate: truth plus errors drawn with the configured initial σ (from
/// `stream`); the sensor states start at zero and their true values are the caller's.
earth::Pva perturbed_initial_estimate(const earth::Pva& truth, const InsFilterConfig& cfg, RandomStream& stream);

}  // namespace navmc::nav
