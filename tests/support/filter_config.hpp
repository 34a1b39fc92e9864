#pragma once
/// @file filter_config.hpp
/// A small inertial filter configuration for unit tests of the estimators: white IMU noise
/// and random-constant sensor states of a tactical-grade size, covariance at 10 Hz.

#include "nav/ins_estimator.hpp"

namespace navmc::test {

inline nav::InsFilterConfig small_filter_config(nav::EstimatorType type = nav::EstimatorType::ekf) {
  nav::InsFilterConfig c;
  c.type = type;
  c.noise.gyro_psd = 1e-9;           // [rad²/s]
  c.noise.accel_psd = 1e-6;          // [m²/s³]
  c.noise.gyro_bias.sigma = 5e-6;    // [rad/s]
  c.noise.accel_bias.sigma = 1e-2;   // [m/s²]
  c.noise.gyro_scale.sigma = 1e-4;   // [-]
  c.noise.accel_scale.sigma = 1e-4;  // [-]
  return c;
}

}  // namespace navmc::test
