#pragma once
/// @file navigators.hpp
/// The two navigation systems under analysis, each a 21-state InsFilter with its aiding:
///  - EgiLooselyCoupled (paper §2.3, eq. 26): the EGI's IMU aided by GNSS position and
///    velocity fixes at the antenna, through the antenna lever arm.
///  - RadarNavigator (paper §2.4, eq. 27–29): the radar's IMU aided by the EGI's position,
///    velocity and attitude, through the lever arm from the radar IMU to the EGI reference
///    point and the mounting rotation between the two units. R is the EGI's reported
///    covariance times an inflation factor.
/// The lever arms and mountings here are the filters' own assumptions, configured apart from
/// the truth's (a campaign disperses the truth and keeps these nominal).

#include "nav/egi_statistical.hpp"
#include "nav/fix_source.hpp"
#include "nav/ins_filter.hpp"

namespace navmc::nav {

struct EgiLooselyCoupledConfig {
  InsFilterConfig filter;
  Vec3 antenna_lever_arm_b = Vec3::Zero();  ///< [m] GNSS antenna from the EGI IMU, EGI body axes (assumed)
  double r_inflation = 1.0;                 ///< [-] R = inflation × the fix's reported covariance
  void validate(Ticks imu_period) const;
};

class EgiLooselyCoupled {
 public:
  EgiLooselyCoupled(const EgiLooselyCoupledConfig& cfg, const earth::Pva& initial, Ticks t0, Ticks imu_period);
  void propagate(const ImuIncrement& measured) { filter_.propagate(measured); }
  /// Position and velocity updates from one fix (skipped when the fix is invalid: an outage).
  /// Returns the number of updates made (0 or 2); their records go to `out[0..1]`.
  int update(const GnssFix& fix, InnovationRecord out[2]);
  const InsFilter& filter() const { return filter_; }

 private:
  EgiLooselyCoupledConfig cfg_;
  InsFilter filter_;
};

struct RadarNavigatorConfig {
  InsFilterConfig filter;
  Vec3 lever_arm_to_egi_s = Vec3::Zero();  ///< [m] EGI reference point from the radar IMU, radar axes (assumed)
  Quat q_egi_s = Quat::Identity();         ///< [-] EGI axes → radar IMU axes (assumed mounting)
  double r_inflation = 1.0;                ///< [-] R = inflation × the EGI's reported covariance
  bool use_attitude = true;                ///< aid with the EGI attitude (eq. 27, third row)
  void validate(Ticks imu_period) const;
};

class RadarNavigator {
 public:
  RadarNavigator(const RadarNavigatorConfig& cfg, const earth::Pva& initial, Ticks t0, Ticks imu_period);
  void propagate(const ImuIncrement& measured) { filter_.propagate(measured); }
  /// Position, velocity and (optionally) attitude updates from one EGI output. Returns the
  /// number of updates made; their records go to `out[0..2]`.
  int update(const EgiOutput& egi, InnovationRecord out[3]);
  const InsFilter& filter() const { return filter_; }

 private:
  RadarNavigatorConfig cfg_;
  InsFilter filter_;
};

}  // namespace navmc::nav
