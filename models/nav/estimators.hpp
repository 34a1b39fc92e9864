#pragma once
/// @file estimators.hpp
/// The estimators of the 21-state inertial error model by type: the one place a new
/// estimator is registered (estimators.cpp).

#include <memory>

#include "nav/ins_estimator.hpp"

namespace navmc::nav {

/// The estimator `cfg.type` names, started at `initial` (sensor states zero) at t0.
/// Validates `cfg` (ConfigError).
std::unique_ptr<InsEstimator> make_ins_estimator(const InsFilterConfig& cfg, const earth::Pva& initial, Ticks t0,
                                                 Ticks imu_period);

}  // namespace navmc::nav
