#pragma once
/// @file messages.hpp
/// The messages sensors deliver and navigators consume, shared by every model family
/// (imu/, gnss/, nav/, the engine): an IMU's increments, a GNSS position/velocity fix and the
/// interface of a fix source, an EGI's navigation output, a GNSS receiver's observation epoch.
/// Plain typed values, SI units. Times of validity are the simulation's (true) time.
/// interface of a fix source, an EGI's navigation output, and a GNSS receiver's observation
/// epoch (per-satellite pseudorange and rate; gnss::ObservationEpoch adds what made them).

#include <array>
#include <cstdint>

#include "core/state_layout.hpp"
#include "core/time.hpp"
#include "core/types.hpp"
#include "earth/pva.hpp"

namespace navmc {

/// IMU output over one sample interval (what an integrating IMU delivers).
struct ImuIncrement {
  Vec3 dtheta_ib_b = Vec3::Zero();  ///< [rad] ∫ω_ib_b dt over the interval
  Vec3 dv_ib_b = Vec3::Zero();      ///< [m/s] ∫f_ib_b dt over the interval, body axes
};

/// One GNSS position/velocity solution.
struct GnssFix {
  Ticks t = 0;                         ///< [ns] time of validity
  earth::Lla pos;                      ///< [rad, rad, m] antenna position
  Vec3 v_n = Vec3::Zero();             ///< [m/s] antenna velocity relative to the Earth, NED
  Vec3 sigma_pos_n = Vec3::Zero();     ///< [m] 1σ of the position error per NED axis (reported)
  Vec3 sigma_vel_n = Vec3::Zero();     ///< [m/s] 1σ of the velocity error per NED axis (reported)
  int num_sats = 0;                    ///< [-] satellites used; 0 = not modelled by the source
  std::uint64_t satellites = 0;        ///< [-] bit p set: PRN p tracked (0 = not modelled by the source)
  double pdop = 0.0;                   ///< [-] position dilution of precision; 0 = not modelled
  bool valid = true;                   ///< [-] false when the receiver has no solution
};

/// A source of GNSS fixes along a trajectory.
class FixSource {
 public:
  virtual ~FixSource() = default;
  /// [ns] interval between fixes.
  virtual Ticks period() const = 0;
  /// The fix at time t given the true antenna position and velocity. Called once per
  /// period, in time order (a source with correlated errors advances one step per call).
  virtual GnssFix fix(Ticks t, const earth::Lla& true_pos, const Vec3& true_v_n) = 0;
};

/// The errors a filter EGI hands over with its output: its whole inertial error state [δp, δv,
/// δψ, δb_a, δb_g, δs_a, δs_g] (nav/error_state.hpp): the navigation errors and the sensor
/// errors that drive them.
inline constexpr int kEgiHandOverErrors = kInsErrorStates;

/// One EGI navigation output.
struct EgiOutput {
  Ticks t = 0;                      ///< [ns] time of validity
  earth::Pva pva;                   ///< EGI position, velocity v_eb_n, attitude q_b_n (EGI reference point)
  Vec3 sigma_pos_n = Vec3::Zero();  ///< [m] reported 1σ position error per NED axis
  Vec3 sigma_vel_n = Vec3::Zero();  ///< [m/s] reported 1σ velocity error per NED axis
  Vec3 sigma_att_n = Vec3::Zero();  ///< [rad] reported 1σ attitude error per NED rotation-vector axis
  /// A filter EGI's error covariance of [position, velocity, attitude, accelerometer and gyro
  /// biases and scale factors] (rows and columns 0–2, 3–5, 6–8, the units above, then 9–11
  /// [m/s²], 12–14 [rad/s], 15–17 and 18–20 [-])
  /// and the cross-covariance Cov(e_k, e_{k−1}) of this output's error with the previous
  /// output's — what a filter aided by it needs to carry the EGI's errors as states without
  /// taking them for independent (Bar-Shalom & Campo 1986, the cross-covariance of two
  /// estimators' errors). The sensor errors are in it because they drive the navigation errors
  /// from one output to the next: without them the output errors are not a Markov sequence.
  /// has_cross false: σ only (statistical EGI).
  bool has_cross = false;
  using HandOverMat = Eigen::Matrix<double, kEgiHandOverErrors, kEgiHandOverErrors>;
  HandOverMat P = HandOverMat::Zero();
  HandOverMat C = HandOverMat::Zero();
};

/// What a GNSS receiver measures on one tracked satellite at an epoch.
struct GnssMeasurement {
  int prn = 0;                      ///< [-] GPS PRN, 1 … kMaxGnssChannels
  double pseudorange_m = 0.0;       ///< [m] P = c (t_receiver_tag − t_transmit_sv_time)
  double range_rate_mps = 0.0;      ///< [m/s] pseudorange rate Ṗ (from the Doppler)
  double doppler_hz = 0.0;          ///< [Hz] L1 Doppler shift f_r − f_s = −Ṗ/λ
  double azimuth_rad = 0.0;         ///< [rad] of the line of sight, clockwise from north
  double elevation_rad = 0.0;       ///< [rad] above the local horizon
};

inline constexpr int kMaxGnssChannels = 32;  ///< [-] one per GPS PRN

/// One epoch of a GNSS receiver's measurements: what a tightly coupled filter consumes.
struct GnssObservationEpoch {
  Ticks t = 0;                      ///< [ns] time of validity (true receive time)
  /// [ns GPST] the receiver's time tag of the epoch, t + its clock offset dT, whole nanoseconds…
  std::int64_t time_tag_gps_ns = 0;
  double time_tag_frac_s = 0.0;     ///< [s] … and the sub-nanosecond rest
  int count = 0;                    ///< [-] satellites tracked: meas[0 … count−1]
  std::array<GnssMeasurement, kMaxGnssChannels> meas{};
};

}  // namespace navmc
