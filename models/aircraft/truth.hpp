#pragma once
/// @file truth.hpp
/// One sample of the true flight: what a truth source (the kinematic trajectory generator,
/// later a 6-DoF model) hands to the inverse INS, the sensor models and the error analysis.
///
/// Besides position, velocity and attitude it carries their time derivatives, so that the
/// inverse INS can form specific force and angular rate without differencing:
///   f_ib_n = a_eb_n + (2 omega_ie_n + omega_en_n) x v_eb_n - g_n   (Groves 2nd ed. eq. 5.54)
///   omega_ib_b = omega_nb_b + C_n_b (omega_ie_n + omega_en_n)       (Groves eq. 5.41)

#include "core/time.hpp"
#include "core/types.hpp"
#include "earth/pva.hpp"

namespace navmc::aircraft {

struct TruthSample {
  Ticks t = 0;                        ///< [ns] since the start of the run
  earth::Pva pva;                     ///< position, velocity v_eb_n, attitude q_b_n
  Vec3 a_eb_n = Vec3::Zero();         ///< [m/s^2] time derivative of the NED velocity components
  Vec3 omega_nb_b = Vec3::Zero();     ///< [rad/s] body rate relative to NED, body axes
};

}  // namespace navmc::aircraft
