#pragma once
/// @file types.hpp
/// Fixed-size linear-algebra types used throughout navmc (Eigen, double precision).
/// Frame and unit conventions: models/NOTATION.md.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace navmc {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
/// Hamilton quaternion (w, x, y, z), right-handed. `q_b_n` rotates body-frame
/// coordinates into NED coordinates: v_n = q_b_n * v_b, q_b_n.toRotationMatrix() == C_b_n.
using Quat = Eigen::Quaterniond;

}  // namespace navmc
