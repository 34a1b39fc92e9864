#include "nav/sensor_mount.hpp"

#include <cmath>

#include "core/attitude.hpp"
#include "core/error.hpp"

namespace navmc::nav {
namespace {

constexpr double kMaxLeverArm_m = 1000.0;   // a point on the airframe, not a distant site
constexpr double kUnitQuatTol = 1e-9;       // | |q| − 1 | allowed for a mounting rotation

Vec3 omega_in_n(const earth::Pva& p) { return earth::omega_ie_n(p.pos.lat) + earth::omega_en_n(p.pos, p.v_eb_n); }

}  // namespace

void SensorMount::validate(const std::string& name) const {
  for (int i = 0; i < 3; ++i) {
    require(std::isfinite(lever_arm_b[i]) && std::abs(lever_arm_b[i]) < kMaxLeverArm_m,
            name + ".lever_arm_b[" + std::to_string(i) + "]", lever_arm_b[i],
            "must be finite and shorter than 1000 m");
  }
  const double n = q_s_b.norm();
  require(std::isfinite(n) && std::abs(n - 1.0) <= kUnitQuatTol, name + ".q_s_b", n,
          "must be a unit quaternion (norm 1 to 1e-9)");
}

Vec3 omega_eb_b(const earth::Pva& body, const Vec3& omega_nb_b) {
  return omega_nb_b + body.q_b_n.conjugate() * earth::omega_en_n(body.pos, body.v_eb_n);
}

namespace {

struct SinCos {
  double s = 0.0, c = 1.0;
};

/// sin and cos of x + d from those of x, for |d| < 2e-4 rad (a lever arm under 1 km on the
/// Earth): the series of sin d and cos d to d^5 and d^4 leave < 1e-24.
SinCos add_small(const SinCos& x, double d) {
  const double d2 = d * d;
  const double sd = d * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0));
  const double cd = 1.0 - d2 / 2.0 * (1.0 - d2 / 12.0);
  return {x.s * cd + x.c * sd, x.c * cd - x.s * sd};
}

Mat3 C_n_e_of(const SinCos& lat, const SinCos& lon) { return earth::C_n_e(lat.s, lat.c, lon.s, lon.c); }

/// ECEF position and the radii of curvature at (lat, lon, h) from the sines and cosines.
struct Geodetic {
  Vec3 r_e;
  earth::Radii r;  ///< [m] R_N and R_E (without h)
};
Geodetic geodetic(const SinCos& lat, const SinCos& lon, double h) {
  Geodetic g;
  g.r = earth::radii_from_sin(lat.s);
  g.r_e = earth::ecef_from_lla(lat.s, lat.c, lon.s, lon.c, h, g.r.transverse);
  return g;
}

}  // namespace

earth::Pva sensor_pva(const earth::Pva& body, const Vec3& omega_nb_b, const SensorMount& m) {
  earth::Pva s;
  if (m.lever_arm_b.isZero(0.0)) {
    s.pos = body.pos;
    s.v_eb_n = body.v_eb_n;
    s.q_b_n = (body.q_b_n * m.q_s_b).normalized();
    return s;
  }
  // Position, exact through ECEF: r_es_e = r_eb_e + C_n_e C_b_n l_b. The geodetic coordinates
  // of r_es_e are found from the curvilinear small-offset map (error ~|l|^2/R ~ 1e-5 m) and one
  // correction with the same map at that estimate (error ~1e-5 |l|/R, below 1e-15 m); this
  // needs two sincos instead of the closed-form inversion's cbrt, five square roots and two
  // atan2 (a quarter of the cost, tests/nav/nav_sources_test.cpp compares it with GeographicLib).
  const SinCos lat_b{std::sin(body.pos.lat), std::cos(body.pos.lat)};
  const SinCos lon_b{std::sin(body.pos.lon), std::cos(body.pos.lon)};
  const Geodetic gb = geodetic(lat_b, lon_b, body.pos.h);
  const Mat3 C_n_e_b = C_n_e_of(lat_b, lon_b);
  const Mat3 C_b_n = body.q_b_n.toRotationMatrix();
  const Vec3 l_n = C_b_n * m.lever_arm_b;
  const Vec3 r_s = gb.r_e + C_n_e_b * l_n;
  double dlat = l_n.x() / (gb.r.meridian + body.pos.h);
  double dlon = l_n.y() / ((gb.r.transverse + body.pos.h) * lat_b.c);
  double h_s = body.pos.h - l_n.z();
  {
    const SinCos lat_s = add_small(lat_b, dlat), lon_s = add_small(lon_b, dlon);
    const Geodetic gs = geodetic(lat_s, lon_s, h_s);
    const Vec3 d_n = C_n_e_of(lat_s, lon_s).transpose() * (r_s - gs.r_e);
    dlat += d_n.x() / (gs.r.meridian + h_s);
    dlon += d_n.y() / ((gs.r.transverse + h_s) * lat_s.c);
    h_s -= d_n.z();
  }
  s.pos = {body.pos.lat + dlat, body.pos.lon + dlon, h_s};
  // Velocity in n(b): v_eb_n + C_b_n (ω_eb_b × l_b), ω_eb_b = ω_nb_b + C_n_b ω_en_n.
  const Vec3 w_en = earth::omega_en_n(body.v_eb_n, gb.r.meridian + body.pos.h, gb.r.transverse + body.pos.h,
                                      lat_b.s, lat_b.c);
  const Vec3 w_eb_b = omega_nb_b + C_b_n.transpose() * w_en;
  const Vec3 v_nb = body.v_eb_n + C_b_n * w_eb_b.cross(m.lever_arm_b);
  // n(b) → n(s): C_n(b)_n(s) = C_e_n(s) C_n_e(b), a rotation of ~|l|/R.
  const Mat3 C_nb_ns = C_n_e_of(add_small(lat_b, dlat), add_small(lon_b, dlon)).transpose() * C_n_e_b;
  s.v_eb_n = C_nb_ns * v_nb;
  // Its quaternion: a rotation of ~1e-6 rad, so w = ½ sqrt(1 + trace) is well conditioned.
  const double w = 0.5 * std::sqrt(1.0 + C_nb_ns.trace());
  const double f = 0.25 / w;
  const Quat q_nb_ns(w, f * (C_nb_ns(2, 1) - C_nb_ns(1, 2)), f * (C_nb_ns(0, 2) - C_nb_ns(2, 0)),
                     f * (C_nb_ns(1, 0) - C_nb_ns(0, 1)));
  s.q_b_n = (q_nb_ns * body.q_b_n * m.q_s_b).normalized();
  return s;
}

earth::Pva sensor_pva(const earth::Pva& body, const Vec3& omega_nb_b, const SensorMount& m, const Vec3& d_b,
                      const Vec3& theta_b, const Vec3& v_b) {
  SensorMount moved = m;
  moved.lever_arm_b = m.lever_arm_b + d_b;
  moved.q_s_b = att::quat_from_rotvec(theta_b) * m.q_s_b;
  earth::Pva p = sensor_pva(body, omega_nb_b, moved);
  p.v_eb_n += body.q_b_n * v_b;  // the station's own motion relative to the rigid body
  return p;
}

Vec3 sensor_omega_nb(const earth::Pva& body, const Vec3& omega_nb_b, const SensorMount& m,
                     const earth::Pva& sensor) {
  const Vec3 omega_ib_b = omega_nb_b + body.q_b_n.conjugate() * omega_in_n(body);
  return m.q_s_b.conjugate() * omega_ib_b - sensor.q_b_n.conjugate() * omega_in_n(sensor);
}

}  // namespace navmc::nav
