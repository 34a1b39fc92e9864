#pragma once
/// @file messages.hpp
/// The messages sensors deliver and navigators consume, shared by every model family
/// (imu/, gnss/, nav/, the engine): an IMU's increments, a GNSS position/velocity fix and the
/// interface of a fix source, an EGI's navigation output. Plain typed values, SI units.
/// (A GNSS observation epoch, per-satellite pseudorange and rate, is gnss::ObservationEpoch.)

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

/// One EGI navigation output.
struct EgiOutput {
  Ticks t = 0;                      ///< [ns] time of validity
  earth::Pva pva;                   ///< EGI position, velocity v_eb_n, attitude q_b_n (EGI reference point)
  Vec3 sigma_pos_n = Vec3::Zero();  ///< [m] reported 1σ position error per NED axis
  Vec3 sigma_vel_n = Vec3::Zero();  ///< [m/s] reported 1σ velocity error per NED axis
  Vec3 sigma_att_n = Vec3::Zero();  ///< [rad] reported 1σ attitude error per NED rotation-vector axis
};

}  // namespace navmc
