#pragma once
/// @file imu_allan.hpp
/// The static-IMU Allan experiment behind `navmc imu allan`: a motionless IMU (level,
/// heading north, at a fixed point) runs through the error model for some hours; the true
/// Earth rate and gravity (the error-free increments of the inverse INS) are removed, and
/// each axis' error increments go through the overlapping Allan deviation and the IEEE
/// Std 952 coefficient fits. A constant offset left by scale factor and misalignment acting
/// on Earth rate and gravity does not change an Allan curve.

#include <array>
#include <cstdint>
#include <string>

#include "analysis/allan.hpp"
#include "earth/earth.hpp"
#include "imu/error_model.hpp"

namespace navmc::engine {

struct StaticAllanOptions {
  double hours = 2.0;             ///< [h] length of the static record
  double rate_hz = 100.0;         ///< [Hz] IMU sample rate
  std::uint64_t seed = 1;         ///< seed of the IMU's random streams (run 0, instance 0)
  earth::Lla site{0.7853981633974483, 0.0, 0.0};  ///< [rad, rad, m] 45° N, 0° E, on the ellipsoid
  int points_per_decade = 10;     ///< Allan curve resolution

  void validate() const;  ///< ConfigError naming "--hours", "--rate", "--seed"-style fields
};

struct AxisAllan {
  analysis::AllanCurve curve;
  analysis::AllanFit fit;
};

struct StaticAllanResult {
  StaticAllanOptions options;
  std::int64_t samples = 0;
  std::array<AxisAllan, 3> gyro;   ///< x, y, z
  std::array<AxisAllan, 3> accel;  ///< x, y, z
};

StaticAllanResult static_imu_allan(const imu::ImuErrorConfig& cfg, const StaticAllanOptions& options);

}  // namespace navmc::engine
