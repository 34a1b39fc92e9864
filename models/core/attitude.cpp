#include "core/attitude.hpp"

#include <algorithm>
#include <cmath>

namespace navmc::att {

Mat3 skew(const Vec3& v) {
  Mat3 S;
  S << 0.0, -v.z(), v.y(),
       v.z(), 0.0, -v.x(),
      -v.y(), v.x(), 0.0;
  return S;
}

Quat quat_from_rotvec(const Vec3& phi) {
  const double a2 = phi.squaredNorm();
  double w, k;  // q = [cos(a/2), k * phi], k = sin(a/2)/a
  if (a2 < kExpSeriesAngle_rad * kExpSeriesAngle_rad) {
    const double x = 0.25 * a2;  // (a/2)^2; next terms x^5/10! and x^5/11! < 3e-20
    w = 1.0 - x * (1.0 / 2.0 - x * (1.0 / 24.0 - x * (1.0 / 720.0 - x * (1.0 / 40320.0))));
    k = 0.5 * (1.0 - x * (1.0 / 6.0 - x * (1.0 / 120.0 - x * (1.0 / 5040.0 - x * (1.0 / 362880.0)))));
  } else {
    const double a = std::sqrt(a2);
    w = std::cos(0.5 * a);
    k = std::sin(0.5 * a) / a;
  }
  return Quat(w, k * phi.x(), k * phi.y(), k * phi.z());
}

Vec3 rotvec_from_quat(const Quat& q_in) {
  // Work with w >= 0 so the angle is in [0, pi].
  const double sgn = q_in.w() < 0.0 ? -1.0 : 1.0;
  const double w = sgn * q_in.w();
  const Vec3 v = sgn * q_in.vec();
  const double n = v.norm();
  // angle = 2 atan2(n, w); phi = angle / n * v. atan2 stays well conditioned for w -> 0
  // (angle -> pi), the series covers n -> 0.
  double k;
  if (n < kSmallAngle_rad * 0.5 && w > 0.5) {
    const double r2 = (n / w) * (n / w);
    k = 2.0 / w * (1.0 - r2 / 3.0 + r2 * r2 / 5.0);
  } else {
    k = 2.0 * std::atan2(n, w) / n;
  }
  return k * v;
}

Mat3 dcm_from_rotvec(const Vec3& phi) {
  const double a2 = phi.squaredNorm();
  double s, c;  // C = I + s [phi x] + c [phi x]^2, s = sin(a)/a, c = (1 - cos a)/a^2
  if (a2 < kExpSeriesAngle_rad * kExpSeriesAngle_rad) {
    // next terms a^10/11! and a^10/12! < 3e-18 at a = 0.1
    s = 1.0 - a2 * (1.0 / 6.0 - a2 * (1.0 / 120.0 - a2 * (1.0 / 5040.0 - a2 * (1.0 / 362880.0))));
    c = 0.5 - a2 * (1.0 / 24.0 - a2 * (1.0 / 720.0 - a2 * (1.0 / 40320.0 - a2 * (1.0 / 3628800.0))));
  } else {
    const double a = std::sqrt(a2);
    s = std::sin(a) / a;
    c = (1.0 - std::cos(a)) / a2;
  }
  const Mat3 S = skew(phi);
  return Mat3::Identity() + s * S + c * S * S;
}

Vec3 rotvec_from_dcm(const Mat3& C) { return rotvec_from_quat(quat_from_dcm(C)); }

Quat quat_from_dcm(const Mat3& C) {
  // Shepperd (1978): choose the largest of 4w^2, 4x^2, 4y^2, 4z^2 as the pivot.
  const double tr = C.trace();
  const double d[4] = {tr, C(0, 0), C(1, 1), C(2, 2)};
  const int i = static_cast<int>(std::max_element(d, d + 4) - d);
  double w, x, y, z;
  switch (i) {
    case 0: {
      const double s = 2.0 * std::sqrt(1.0 + tr);  // 4w
      w = 0.25 * s;
      x = (C(2, 1) - C(1, 2)) / s;
      y = (C(0, 2) - C(2, 0)) / s;
      z = (C(1, 0) - C(0, 1)) / s;
      break;
    }
    case 1: {
      const double s = 2.0 * std::sqrt(1.0 + C(0, 0) - C(1, 1) - C(2, 2));  // 4x
      w = (C(2, 1) - C(1, 2)) / s;
      x = 0.25 * s;
      y = (C(0, 1) + C(1, 0)) / s;
      z = (C(0, 2) + C(2, 0)) / s;
      break;
    }
    case 2: {
      const double s = 2.0 * std::sqrt(1.0 - C(0, 0) + C(1, 1) - C(2, 2));  // 4y
      w = (C(0, 2) - C(2, 0)) / s;
      x = (C(0, 1) + C(1, 0)) / s;
      y = 0.25 * s;
      z = (C(1, 2) + C(2, 1)) / s;
      break;
    }
    default: {
      const double s = 2.0 * std::sqrt(1.0 - C(0, 0) - C(1, 1) + C(2, 2));  // 4z
      w = (C(1, 0) - C(0, 1)) / s;
      x = (C(0, 2) + C(2, 0)) / s;
      y = (C(1, 2) + C(2, 1)) / s;
      z = 0.25 * s;
      break;
    }
  }
  Quat q(w, x, y, z);
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  q.normalize();
  return q;
}

Mat3 dcm_from_euler(const Euler321& e) {
  const double cr = std::cos(e.roll), sr = std::sin(e.roll);
  const double cp = std::cos(e.pitch), sp = std::sin(e.pitch);
  const double cy = std::cos(e.yaw), sy = std::sin(e.yaw);
  Mat3 C;
  C << cp * cy, -cr * sy + sr * sp * cy,  sr * sy + cr * sp * cy,
       cp * sy,  cr * cy + sr * sp * sy, -sr * cy + cr * sp * sy,
      -sp,       sr * cp,                 cr * cp;
  return C;
}

Euler321 euler_from_dcm(const Mat3& C) {
  Euler321 e;
  const double horiz = std::hypot(C(0, 0), C(1, 0));  // |cos(pitch)|
  e.pitch = std::atan2(-C(2, 0), horiz);
  // At gimbal lock (cos(pitch) = 0) roll and yaw are not separable: roll = 0 and the
  // rotation about the vertical goes to yaw, from C e_y = R_z(yaw) e_y. Below 1e-15 the
  // convention costs < 1e-15 rad.
  if (horiz < 1e-15) {
    e.roll = 0.0;
    e.yaw = std::atan2(-C(0, 1), C(1, 1));
    return e;
  }
  // Yaw from the first column. Near gimbal lock those elements are tiny and yaw is
  // ill conditioned, so roll is not taken from the (equally tiny) third row but from
  // R_z(yaw)^T C = R_y(pitch) R_x(roll), whose middle row is [0, cos roll, −sin roll] at
  // full magnitude: roll then absorbs any error in yaw and the pair reproduces C.
  e.yaw = std::atan2(C(1, 0), C(0, 0));
  const double cy = std::cos(e.yaw), sy = std::sin(e.yaw);
  e.roll = std::atan2(sy * C(0, 2) - cy * C(1, 2), cy * C(1, 1) - sy * C(0, 1));
  return e;
}

Quat quat_from_euler(const Euler321& e) {
  const double cr = std::cos(0.5 * e.roll), sr = std::sin(0.5 * e.roll);
  const double cp = std::cos(0.5 * e.pitch), sp = std::sin(0.5 * e.pitch);
  const double cy = std::cos(0.5 * e.yaw), sy = std::sin(0.5 * e.yaw);
  // q_b_n = q_z(yaw) q_y(pitch) q_x(roll)
  Quat q(cy * cp * cr + sy * sp * sr,
         cy * cp * sr - sy * sp * cr,
         cy * sp * cr + sy * cp * sr,
         sy * cp * cr - cy * sp * sr);
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return q;
}

Euler321 euler_from_quat(const Quat& q) { return euler_from_dcm(q.toRotationMatrix()); }

Mat3 orthonormalize(const Mat3& C) {
  // Newton step of the polar decomposition: C <- (C + C^-T) / 2 ~ C (3I - C^T C) / 2.
  return 0.5 * C * (3.0 * Mat3::Identity() - C.transpose() * C);
}

double angle_between(const Quat& a, const Quat& b) {
  return rotvec_from_quat(a.conjugate() * b).norm();
}

}  // namespace navmc::att
