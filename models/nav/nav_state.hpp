#pragma once
/// @file nav_state.hpp
/// The navigation state of the inertial filters and its error-state coordinates, written
/// once: x ⊞ δ (retract) moves a state by an error-state increment, x ⊟ y (local) is the
/// error-state difference, so that x ⊟ y ≈ δ for x = y ⊞ δ (to second order in δ).
///
/// Coordinates (error_state.hpp, all "estimate minus truth"):
///   δp  [m]      NED metres at the first argument: lla_plus_ned / position_error_n
///   δv  [m/s]    v_eb_n difference
///   δψ  [rad]    NED rotation vector: C_b_n(x) = exp([δψ×]) C_b_n(y)
///   δb_a, δb_g, δs_a, δs_g  plain differences
/// The filters' feedback of an estimated error δx̂ is x ⊞ (−δx̂); an unscented filter's truth
/// hypothesis for an error sample e is the same x ⊞ (−e); the error against truth is
/// estimate ⊟ truth.

#include "core/types.hpp"
#include "earth/pva.hpp"
#include "nav/error_state.hpp"

namespace navmc::nav {

struct InsState {
  earth::Pva pva;                  ///< position, velocity v_eb_n, attitude q_b_n
  Vec3 b_a = Vec3::Zero();         ///< [m/s²] accelerometer bias
  Vec3 b_g = Vec3::Zero();         ///< [rad/s] gyro bias
  Vec3 s_a = Vec3::Zero();         ///< [-] accelerometer scale factor
  Vec3 s_g = Vec3::Zero();         ///< [-] gyro scale factor
  /// [m/s²], [rad/s] the IMU output of the last interval corrected with this state's sensor
  /// estimates at the time (not states: retract() leaves them).
  Vec3 f_ib_b = Vec3::Zero();
  Vec3 omega_ib_b = Vec3::Zero();
};

/// x ⊞ δ.
InsState retract(const InsState& x, const StateVec& delta);
/// x ⊟ y.
StateVec local(const InsState& x, const InsState& y);

}  // namespace navmc::nav
