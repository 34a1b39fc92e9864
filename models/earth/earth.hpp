#pragma once
/// @file earth.hpp
/// The Earth model on the WGS-84 ellipsoid: radii of curvature, normal gravity with
/// height, Earth and transport rates in NED, geodetic <-> ECEF positions, the NED <-> ECEF
/// rotation and NED-metre offsets between nearby positions.
///
/// References: Groves, *Principles of GNSS, Inertial, and Multisensor Integrated Navigation
/// Systems*, 2nd ed. (2013), §2.4 (eq. 2.105–2.106 radii, 2.112 LLA->ECEF, 2.123 transport
/// rate); Hofmann-Wellenhof & Moritz, *Physical Geodesy*, 2nd ed. (2006), §2.7–2.9 (normal
/// gravity field, eq. 2-92 for J2n); Vermeille, "Direct transformation from geocentric
/// coordinates to geodetic coordinates", J. Geodesy 76 (2002) 451–454 (ECEF -> LLA).
/// GeographicLib is the reference these are tested against (tests/earth/earth_test.cpp).
///
/// Frames: e = ECEF (WGS-84), n = local NED at the point. Positions are geodetic
/// (latitude, longitude, ellipsoidal height); angles in radians.

#include "core/types.hpp"

namespace navmc::earth {

/// Geodetic position on WGS-84.
struct Lla {
  double lat = 0.0;  ///< [rad] geodetic latitude
  double lon = 0.0;  ///< [rad] longitude, east positive
  double h = 0.0;    ///< [m] height above the ellipsoid
};

/// Principal radii of curvature at a latitude (Groves eq. 2.105, 2.106).
struct Radii {
  double meridian = 0.0;    ///< [m] R_N, north-south (meridian) radius of curvature
  double transverse = 0.0;  ///< [m] R_E, east-west (prime-vertical) radius of curvature
};

Radii radii(double lat);
/// The same from sin(lat), for callers that already hold it.
Radii radii_from_sin(double sin_lat);

/// Normal gravity of the WGS-84 level ellipsoid (gravitation plus centrifugal) in NED at
/// (lat, h): [g_N, 0, g_D] in [m/s^2]. The north component, zero on the ellipsoid, grows
/// with height (~ -8e-9 h sin 2L m/s^2). Computed from the ellipsoid's zonal harmonics
/// J2..J8 (closed form, HWM eq. 2-92), truncation error < 1e-11 m/s^2 for any point
/// outside a sphere of radius ~E = 521.9 km about the centre.
Vec3 gravity_n(double lat, double h);
/// The same from sin(lat) and cos(lat), for callers that already hold them.
Vec3 gravity_n(double sin_lat, double cos_lat, double h);
/// The same with the transverse radius R_E at the latitude too (the mechanization's hot
/// path holds all three).
Vec3 gravity_n(double sin_lat, double cos_lat, double h, double transverse_radius);

/// Earth rotation rate in NED, omega_ie_n = w_ie [cos L, 0, -sin L] [rad/s].
Vec3 omega_ie_n(double lat);

/// Transport rate omega_en_n [rad/s] (Groves eq. 5.44):
/// [v_E/(R_E+h), -v_N/(R_N+h), -v_E tan L/(R_E+h)].
Vec3 omega_en_n(const Lla& p, const Vec3& v_eb_n);
/// The same from R_N + h, R_E + h and sin, cos of the latitude (for callers that hold them).
Vec3 omega_en_n(const Vec3& v_eb_n, double meridian_plus_h, double transverse_plus_h, double sin_lat, double cos_lat);

/// Geodetic -> ECEF position [m] (Groves eq. 2.112).
Vec3 ecef_from_lla(const Lla& p);
/// The same from sin, cos of latitude and longitude, the height and R_E at the latitude.
Vec3 ecef_from_lla(double sin_lat, double cos_lat, double sin_lon, double cos_lon, double h, double transverse_radius);
/// ECEF -> geodetic (Vermeille 2002, closed form, no iteration). Valid for points farther
/// than ~50 km from the Earth's centre; throws std::domain_error nearer than that.
Lla lla_from_ecef(const Vec3& r_eb_e);

/// C_n_e: NED -> ECEF rotation at (lat, lon) (Groves eq. 2.150, transposed).
Mat3 C_n_e(double lat, double lon);
/// The same from sin and cos of latitude and longitude.
Mat3 C_n_e(double sin_lat, double cos_lat, double sin_lon, double cos_lon);
inline Mat3 C_e_n(double lat, double lon) { return C_n_e(lat, lon).transpose(); }

/// ECEF vector -> NED at (lat, lon), and back.
inline Vec3 ned_from_ecef_vector(const Vec3& x_e, double lat, double lon) { return C_e_n(lat, lon) * x_e; }
inline Vec3 ecef_from_ned_vector(const Vec3& x_n, double lat, double lon) { return C_n_e(lat, lon) * x_n; }

/// The NED position of `to` relative to `from` [m], exact (through ECEF, resolved in the
/// NED frame of `from`).
Vec3 ned_offset(const Lla& from, const Lla& to);

/// Curvilinear small-offset map: the NED metres of a small (dlat, dlon, dh) at p, and back
/// (Groves eq. 2.119). Use for error states; use ned_offset for finite distances.
Vec3 ned_from_lla_delta(const Lla& p, double dlat, double dlon, double dh);
Lla lla_plus_ned(const Lla& p, const Vec3& dp_n);

}  // namespace navmc::earth
