#pragma once
/// @file pva.hpp
/// Position, velocity and attitude of a body frame b relative to the Earth: the state
/// that truth sources produce and that the strapdown mechanization integrates.

#include "core/types.hpp"
#include "earth/earth.hpp"

namespace navmc::earth {

struct Pva {
  Lla pos;                          ///< [rad, rad, m] geodetic position of the b-frame origin
  Vec3 v_eb_n = Vec3::Zero();       ///< [m/s] velocity of b relative to the Earth, in NED
  Quat q_b_n = Quat::Identity();    ///< [-] attitude, body -> NED
};

}  // namespace navmc::earth
