/// @file six_dof.cpp
/// The F-16 rigid body over WGS-84 and its RK4 step with dense output (see six_dof.hpp).

#include "core/units.hpp"
#include "aircraft/six_dof.hpp"

#include <cmath>
#include <type_traits>

#include "core/attitude.hpp"
#include "aircraft/f16_data.hpp"
#include "earth/wgs84.hpp"

namespace navmc::aircraft {

namespace {

/// Earth and transport rates and gravity at a position and velocity, from one sin/cos.
struct EarthTerms {
  Vec3 omega_ie_n, omega_en_n, g_n;
  double rn_h = 0.0, re_h = 0.0, cos_lat = 1.0;
};

EarthTerms earth_terms(const earth::Lla& p, const Vec3& v) {
  EarthTerms e;
  const double sl = std::sin(p.lat), cl = std::cos(p.lat);
  const earth::Radii r = earth::radii_from_sin(sl);
  e.rn_h = r.meridian + p.h;
  e.re_h = r.transverse + p.h;
  e.cos_lat = cl;
  e.omega_ie_n = Vec3(wgs84::kOmegaIE_rps * cl, 0.0, -wgs84::kOmegaIE_rps * sl);
  e.omega_en_n = earth::omega_en_n(v, e.rn_h, e.re_h, sl, cl);
  e.g_n = earth::gravity_n(sl, cl, p.h, r.transverse);
  return e;
}

}  // namespace

Vec3 angular_acceleration(const Vec3& w, const Vec3& m, const f16::Params& ps) {
  const double jx = ps.jx_kgm2, jy = ps.jy_kgm2, jz = ps.jz_kgm2, jxz = ps.jxz_kgm2;
  // J = [[jx, 0, -jxz], [0, jy, 0], [-jxz, 0, jz]] (book convention)
  const Vec3 jw(jx * w.x() - jxz * w.z(), jy * w.y(), jz * w.z() - jxz * w.x());
  const Vec3 h = jw + Vec3(ps.h_eng_kgm2ps, 0.0, 0.0);
  const Vec3 rhs = m - w.cross(h);
  const double gam = jx * jz - jxz * jxz;
  return Vec3((jz * rhs.x() + jxz * rhs.z()) / gam, rhs.y() / jy, (jxz * rhs.x() + jx * rhs.z()) / gam);
}

namespace {

/// q' = ½ q ⊗ (0, ω), Eigen's coefficient order (x, y, z, w).
Eigen::Vector4d quat_rate(const Quat& q, const Vec3& omega_b) {
  const Quat w(0.0, omega_b.x(), omega_b.y(), omega_b.z());
  return 0.5 * (q * w).coeffs();
}

/// y + c k for the state's numbers (the quaternion as 4 numbers, not renormalised).
RigidBodyState add(const RigidBodyState& y, double c, const RigidBodyRates& k) {
  RigidBodyState o;
  o.pos.lat = y.pos.lat + c * k.lla_dot.x();
  o.pos.lon = y.pos.lon + c * k.lla_dot.y();
  o.pos.h = y.pos.h + c * k.lla_dot.z();
  o.v_eb_n = y.v_eb_n + c * k.a_eb_n;
  o.q_b_n.coeffs() = y.q_b_n.coeffs() + c * k.q_dot;
  o.omega_ib_b = y.omega_ib_b + c * k.omega_dot_ib_b;
  o.power_pct = y.power_pct + c * k.power_dot;
  return o;
}

}  // namespace

AirData air_data(const RigidBodyState& x, const AirMotion& air) {
  AirData a;
  a.v_air_b = x.q_b_n.conjugate() * (x.v_eb_n - air.wind_n);
  a.vt_mps = a.v_air_b.norm();
  a.alpha_rad = std::atan2(a.v_air_b.z(), a.v_air_b.x());
  a.beta_rad = a.vt_mps > 0.0 ? std::asin(a.v_air_b.y() / a.vt_mps) : 0.0;
  return a;
}

RigidBodyRates six_dof_rates(const RigidBodyState& x, const f16::Controls& u, const AirMotion& air,
                             const f16::Params& params) {
  const EarthTerms e = earth_terms(x.pos, x.v_eb_n);
  // One rotation matrix for the four resolutions (the stage quaternions are unit to O(h^5)).
  const Mat3 C_b_n = x.q_b_n.toRotationMatrix();
  const Vec3 omega_ie_b = C_b_n.transpose() * e.omega_ie_n;
  const Vec3 omega_en_b = C_b_n.transpose() * e.omega_en_n;
  const Vec3 omega_eb_b = x.omega_ib_b - omega_ie_b;
  const Vec3 v_air_b = C_b_n.transpose() * (x.v_eb_n - air.wind_n);
  const f16::Loads l = f16::loads(v_air_b, omega_eb_b - air.omega_gust_b, x.pos.h, x.power_pct, u, params);

  RigidBodyRates r;
  r.lla_dot = Vec3(x.v_eb_n.x() / e.rn_h, x.v_eb_n.y() / (e.re_h * e.cos_lat), -x.v_eb_n.z());
  r.a_eb_n = C_b_n * l.f_b_mps2 + e.g_n - (2.0 * e.omega_ie_n + e.omega_en_n).cross(x.v_eb_n);
  r.omega_nb_b = omega_eb_b - omega_en_b;
  r.q_dot = quat_rate(x.q_b_n, r.omega_nb_b);
  r.omega_dot_ib_b = angular_acceleration(x.omega_ib_b, l.moment_b_nm, params);
  r.power_dot = l.power_dot;
  r.f_b_mps2 = l.f_b_mps2;
  r.v_air_b = v_air_b;
  r.vt_mps = l.vt_mps;
  r.alpha_rad = l.alpha_rad;
  r.beta_rad = l.beta_rad;
  r.mach = l.mach;
  r.qbar_pa = l.qbar_pa;
  r.an_g = -l.f_b_mps2.z() / (units::kFoot_m * f16::data::kG0_ftps2);
  return r;
}

void SixDofStep::step(RigidBodyState& x, const f16::Controls& u, const AirMotion& air, const f16::Params& params,
                      double h_s) {
  x0_ = x;
  h_ = h_s;
  k_[0] = six_dof_rates(x, u, air, params);
  k_[1] = six_dof_rates(add(x, 0.5 * h_s, k_[0]), u, air, params);
  k_[2] = six_dof_rates(add(x, 0.5 * h_s, k_[1]), u, air, params);
  k_[3] = six_dof_rates(add(x, h_s, k_[2]), u, air, params);
  RigidBodyRates dense_rates;
  dense(1.0, x, dense_rates);
}

void SixDofStep::dense(double theta, RigidBodyState& x, RigidBodyRates& d) const {
  const double t = theta, t2 = t * t, t3 = t2 * t;
  // weights b_i(θ) and their θ-derivatives
  const double b1 = t - 1.5 * t2 + (2.0 / 3.0) * t3, b2 = t2 - (2.0 / 3.0) * t3, b4 = -0.5 * t2 + (2.0 / 3.0) * t3;
  const double d1 = 1.0 - 3.0 * t + 2.0 * t2, d2 = 2.0 * t - 2.0 * t2, d4 = -t + 2.0 * t2;
  const RigidBodyRates& k1 = k_[0];
  const RigidBodyRates& k2 = k_[1];
  const RigidBodyRates& k3 = k_[2];
  const RigidBodyRates& k4 = k_[3];
  const double h = h_;
  auto comb = [&](auto member, double w1, double w2, double w4) {
    using V = std::decay_t<decltype(k1.*member)>;
    return V(w1 * (k1.*member) + w2 * ((k2.*member) + (k3.*member)) + w4 * (k4.*member));
  };
  x.pos.lat = x0_.pos.lat + h * (b1 * k1.lla_dot.x() + b2 * (k2.lla_dot.x() + k3.lla_dot.x()) + b4 * k4.lla_dot.x());
  x.pos.lon = x0_.pos.lon + h * (b1 * k1.lla_dot.y() + b2 * (k2.lla_dot.y() + k3.lla_dot.y()) + b4 * k4.lla_dot.y());
  x.pos.h = x0_.pos.h + h * (b1 * k1.lla_dot.z() + b2 * (k2.lla_dot.z() + k3.lla_dot.z()) + b4 * k4.lla_dot.z());
  x.v_eb_n = x0_.v_eb_n + h * Vec3(comb(&RigidBodyRates::a_eb_n, b1, b2, b4));
  x.omega_ib_b = x0_.omega_ib_b + h * Vec3(comb(&RigidBodyRates::omega_dot_ib_b, b1, b2, b4));
  x.power_pct = x0_.power_pct + h * (b1 * k1.power_dot + b2 * (k2.power_dot + k3.power_dot) + b4 * k4.power_dot);
  x.q_b_n.coeffs() = x0_.q_b_n.coeffs() + h * comb(&RigidBodyRates::q_dot, b1, b2, b4);
  Quat qd;
  qd.coeffs() = comb(&RigidBodyRates::q_dot, d1, d2, d4);
  const double n = x.q_b_n.norm();
  x.q_b_n.coeffs() /= n;
  // ω_nb_b of the normalised dense quaternion: 2 q* ⊗ q' (vector part), with q' projected
  // onto the tangent of the unit sphere by the normalisation.
  qd.coeffs() /= n;
  const Quat w = x.q_b_n.conjugate() * qd;
  d.omega_nb_b = 2.0 * w.vec();
  d.lla_dot = comb(&RigidBodyRates::lla_dot, d1, d2, d4);
  d.a_eb_n = comb(&RigidBodyRates::a_eb_n, d1, d2, d4);
  d.omega_dot_ib_b = comb(&RigidBodyRates::omega_dot_ib_b, d1, d2, d4);
  d.power_dot = d1 * k1.power_dot + d2 * (k2.power_dot + k3.power_dot) + d4 * k4.power_dot;
}

TruthSample truth_sample(Ticks t, const RigidBodyState& x, const RigidBodyRates& rates) {
  TruthSample s;
  s.t = t;
  s.pva.pos = x.pos;
  s.pva.v_eb_n = x.v_eb_n;
  s.pva.q_b_n = x.q_b_n;
  s.a_eb_n = rates.a_eb_n;
  s.omega_nb_b = rates.omega_nb_b;
  return s;
}

}  // namespace navmc::aircraft
