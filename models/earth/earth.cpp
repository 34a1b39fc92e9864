#include "earth/earth.hpp"

#include <cmath>
#include <stdexcept>

#include "earth/wgs84.hpp"

namespace navmc::earth {
namespace {

/// Zonal harmonics J2, J4, J6, J8 of the WGS-84 normal field, derived from the four
/// defining constants (HWM eq. 2-90 for J2 via q0 and m, eq. 2-92 for J2n).
struct NormalField {
  double J[4];
  NormalField() {
    const double ep = std::sqrt(wgs84::kEp2);
    const double q0 = 0.5 * ((1.0 + 3.0 / wgs84::kEp2) * std::atan(ep) - 3.0 / ep);
    const double m = wgs84::kOmegaIE_rps * wgs84::kOmegaIE_rps * wgs84::kA_m * wgs84::kA_m *
                     wgs84::kB_m / wgs84::kGM_m3ps2;
    const double J2 = wgs84::kE2 / 3.0 * (1.0 - 2.0 / 15.0 * m * ep / q0);
    double e2n = 1.0;
    for (int n = 1; n <= 4; ++n) {
      e2n *= wgs84::kE2;
      const double sign = (n % 2 == 1) ? 1.0 : -1.0;
      J[n - 1] = sign * 3.0 * e2n / ((2.0 * n + 1.0) * (2.0 * n + 3.0)) *
                 (1.0 - n + 5.0 * n * J2 / wgs84::kE2);
    }
  }
};

const NormalField& normal_field() {
  static const NormalField field;
  return field;
}

}  // namespace

Radii radii(double lat) { return radii_from_sin(std::sin(lat)); }

Radii radii_from_sin(double s) {
  const double inv_d = 1.0 / std::sqrt(1.0 - wgs84::kE2 * s * s);
  Radii r;
  r.transverse = wgs84::kA_m * inv_d;
  r.meridian = wgs84::kA_m * (1.0 - wgs84::kE2) * (inv_d * inv_d * inv_d);
  return r;
}

Vec3 gravity_n(double lat, double h) { return gravity_n(std::sin(lat), std::cos(lat), h); }

Vec3 gravity_n(double sL, double cL, double h) {
  return gravity_n(sL, cL, h, wgs84::kA_m / std::sqrt(1.0 - wgs84::kE2 * sL * sL));
}

Vec3 gravity_n(double sL, double cL, double h, double RE) {
  const double* J = normal_field().J;
  // ECEF position in the meridian plane (longitude does not matter: the field is zonal).
  const double x = (RE + h) * cL;
  const double z = (RE * (1.0 - wgs84::kE2) + h) * sL;
  const double r2 = x * x + z * z;
  const double inv_r = 1.0 / std::sqrt(r2);
  const double t = z * inv_r, t2 = t * t;
  const double ar2 = wgs84::kA_m * wgs84::kA_m * inv_r * inv_r;  // (a/r)^2
  // Legendre polynomials P2n(t) and their derivatives dP2n/dt.
  const double P2 = 0.5 * (3.0 * t2 - 1.0);
  const double P4 = (35.0 * t2 * t2 - 30.0 * t2 + 3.0) * (1.0 / 8.0);
  const double P6 = (((231.0 * t2 - 315.0) * t2 + 105.0) * t2 - 5.0) * (1.0 / 16.0);
  const double P8 = ((((6435.0 * t2 - 12012.0) * t2 + 6930.0) * t2 - 1260.0) * t2 + 35.0) * (1.0 / 128.0);
  const double dP2 = 3.0 * t;
  const double dP4 = (140.0 * t2 - 60.0) * t * (1.0 / 8.0);
  const double dP6 = ((1386.0 * t2 - 1260.0) * t2 + 210.0) * t * (1.0 / 16.0);
  const double dP8 = (((51480.0 * t2 - 72072.0) * t2 + 27720.0) * t2 - 2520.0) * t * (1.0 / 128.0);
  const double ar4 = ar2 * ar2;
  const double k1 = J[0] * ar2, k2 = J[1] * ar4, k3 = J[2] * ar4 * ar2, k4 = J[3] * ar4 * ar4;
  const double GMr = wgs84::kGM_m3ps2 * inv_r;
  const double dV_dr = -GMr * inv_r * (1.0 - 3.0 * k1 * P2 - 5.0 * k2 * P4 - 7.0 * k3 * P6 - 9.0 * k4 * P8);
  const double dV_dt_r = -GMr * inv_r * (k1 * dP2 + k2 * dP4 + k3 * dP6 + k4 * dP8);  // (dV/dt) / r
  const double w2 = wgs84::kOmegaIE_rps * wgs84::kOmegaIE_rps;
  // grad V = dV/dr * r_hat + dV/dt * (z_hat - t r_hat) / r, plus the centrifugal w^2 (x, y, 0).
  const double gx = (dV_dr - dV_dt_r * t) * (x * inv_r) + w2 * x;
  const double gz = dV_dr * t + dV_dt_r * (1.0 - t2);
  return Vec3(-sL * gx + cL * gz, 0.0, -cL * gx - sL * gz);
}

Vec3 omega_ie_n(double lat) {
  return Vec3(wgs84::kOmegaIE_rps * std::cos(lat), 0.0, -wgs84::kOmegaIE_rps * std::sin(lat));
}

Vec3 omega_en_n(const Lla& p, const Vec3& v) {
  const Radii R = radii(p.lat);
  const double re = R.transverse + p.h;
  return Vec3(v.y() / re, -v.x() / (R.meridian + p.h), -v.y() * std::tan(p.lat) / re);
}

Vec3 omega_en_n(const Vec3& v, double meridian_plus_h, double transverse_plus_h, double sin_lat, double cos_lat) {
  return Vec3(v.y() / transverse_plus_h, -v.x() / meridian_plus_h, -v.y() * sin_lat / (cos_lat * transverse_plus_h));
}

Vec3 ecef_from_lla(double sL, double cL, double sl, double cl, double h, double RE) {
  return Vec3((RE + h) * cL * cl, (RE + h) * cL * sl, (RE * (1.0 - wgs84::kE2) + h) * sL);
}

Vec3 ecef_from_lla(const Lla& p) {
  const double sL = std::sin(p.lat), cL = std::cos(p.lat);
  const double RE = wgs84::kA_m / std::sqrt(1.0 - wgs84::kE2 * sL * sL);
  return Vec3((RE + p.h) * cL * std::cos(p.lon), (RE + p.h) * cL * std::sin(p.lon),
              (RE * (1.0 - wgs84::kE2) + p.h) * sL);
}

Lla lla_from_ecef(const Vec3& r) {
  constexpr double a2 = wgs84::kA_m * wgs84::kA_m;
  constexpr double e2 = wgs84::kE2, e4 = e2 * e2;
  if (!r.allFinite() || !(r.squaredNorm() > 50e3 * 50e3)) {
    throw std::domain_error("earth::lla_from_ecef: point within 50 km of the Earth's centre (or not finite)");
  }
  const double rho2 = r.x() * r.x() + r.y() * r.y();
  const double rho = std::sqrt(rho2);
  const double p = rho2 / a2;
  const double q = (1.0 - e2) / a2 * r.z() * r.z();
  const double rr = (p + q - e4) / 6.0;
  const double s = e4 * p * q / (4.0 * rr * rr * rr);
  const double t = std::cbrt(1.0 + s + std::sqrt(s * (2.0 + s)));
  const double u = rr * (1.0 + t + 1.0 / t);
  const double v = std::sqrt(u * u + e4 * q);
  const double w = e2 * (u + v - q) / (2.0 * v);
  const double k = std::sqrt(u + v + w * w) - w;
  const double D = k * rho / (k + e2);
  const double Dz = std::hypot(D, r.z());
  Lla out;
  out.lat = 2.0 * std::atan2(r.z(), D + Dz);
  out.lon = std::atan2(r.y(), r.x());
  out.h = (k + e2 - 1.0) / k * Dz;
  return out;
}

Mat3 C_n_e(double lat, double lon) { return C_n_e(std::sin(lat), std::cos(lat), std::sin(lon), std::cos(lon)); }

Mat3 C_n_e(double sL, double cL, double sl, double cl) {
  Mat3 C;  // columns: north, east, down unit vectors in ECEF
  C << -sL * cl, -sl, -cL * cl,
       -sL * sl,  cl, -cL * sl,
        cL,      0.0, -sL;
  return C;
}

Vec3 ned_offset(const Lla& from, const Lla& to) {
  return C_e_n(from.lat, from.lon) * (ecef_from_lla(to) - ecef_from_lla(from));
}

Vec3 ned_from_lla_delta(const Lla& p, double dlat, double dlon, double dh) {
  const Radii R = radii(p.lat);
  return Vec3(dlat * (R.meridian + p.h), dlon * (R.transverse + p.h) * std::cos(p.lat), -dh);
}

Lla lla_plus_ned(const Lla& p, const Vec3& dp_n) {
  const Radii R = radii(p.lat);
  Lla out;
  out.lat = p.lat + dp_n.x() / (R.meridian + p.h);
  out.lon = p.lon + dp_n.y() / ((R.transverse + p.h) * std::cos(p.lat));
  out.h = p.h - dp_n.z();
  return out;
}

}  // namespace navmc::earth
