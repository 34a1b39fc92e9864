#pragma once
/// @file attitude.hpp
/// Attitude representations and the maps between them: direction cosine matrices,
/// Hamilton quaternions, 3-2-1 (yaw-pitch-roll) Euler angles and rotation vectors.
///
/// One convention throughout (models/NOTATION.md):
///  - `C_a_b` transforms coordinates from frame a to frame b: x_b = C_a_b x_a.
///  - `q_a_b` is the unit quaternion of the same rotation: x_b = q_a_b * x_a.
///  - A rotation vector phi (angle |phi| about phi/|phi|) maps to C = exp([phi x]),
///    i.e. the frame a is obtained by rotating frame b about phi by |phi| (Groves 2nd ed.,
///    §2.2.4; Savage, *Strapdown Analytics*, §3.2).
///  - Euler 3-2-1: C_b_n = R_z(yaw) R_y(pitch) R_x(roll), R_i the active elementary rotations
///    (Groves eq. 2.22 gives the transpose, C_n_b).
///
/// Small and large angles are handled explicitly: exp and log use series below
/// kSmallAngle_rad, log is stable up to and including a rotation of pi, and the Euler
/// extraction is stable at and near gimbal lock (pitch = +-90 deg), where roll is set to
/// zero and the whole rotation about the vertical is assigned to yaw.

#include "core/types.hpp"

namespace navmc::att {

/// Below this angle log uses a Taylor series (truncation error < 1e-17 there).
inline constexpr double kSmallAngle_rad = 1e-4;
/// Below this angle exp uses Taylor series through the 8th power of the angle (truncation
/// error < 1e-19): cheaper than sin/cos for the per-step increments of an IMU.
inline constexpr double kExpSeriesAngle_rad = 0.1;

/// 3-2-1 Euler angles [rad]: roll about x, pitch about y, yaw about z.
struct Euler321 {
  double roll = 0.0;   ///< [rad] in (-pi, pi]
  double pitch = 0.0;  ///< [rad] in [-pi/2, pi/2]
  double yaw = 0.0;    ///< [rad] in (-pi, pi]
};

/// The skew-symmetric matrix [v x], so that skew(v) * w == v.cross(w).
Mat3 skew(const Vec3& v);

/// exp: rotation vector -> unit quaternion.
Quat quat_from_rotvec(const Vec3& phi);
/// log: unit quaternion -> rotation vector with |phi| in [0, pi].
/// The sign of q is irrelevant (q and -q give the same result).
Vec3 rotvec_from_quat(const Quat& q);

/// exp: rotation vector -> DCM (Rodrigues' formula with small-angle series).
Mat3 dcm_from_rotvec(const Vec3& phi);
/// log: DCM -> rotation vector with |phi| in [0, pi] (via the quaternion; stable near pi).
Vec3 rotvec_from_dcm(const Mat3& C);

/// DCM -> unit quaternion with w >= 0 (Shepperd's method: picks the largest pivot).
Quat quat_from_dcm(const Mat3& C);
/// Unit quaternion -> DCM.
inline Mat3 dcm_from_quat(const Quat& q) { return q.toRotationMatrix(); }

/// Euler 3-2-1 -> C_b_n.
Mat3 dcm_from_euler(const Euler321& e);
/// C_b_n -> Euler 3-2-1 (pitch from atan2, well conditioned near +-90 deg).
Euler321 euler_from_dcm(const Mat3& C_b_n);
Quat quat_from_euler(const Euler321& e);
Euler321 euler_from_quat(const Quat& q_b_n);

/// Nearest orthonormal matrix (one polar-decomposition Newton step is enough for the
/// drift that accumulates in integration; repeated calls converge quadratically).
Mat3 orthonormalize(const Mat3& C);

/// The rotation angle [rad] between two attitudes, in [0, pi].
double angle_between(const Quat& a, const Quat& b);

}  // namespace navmc::att
