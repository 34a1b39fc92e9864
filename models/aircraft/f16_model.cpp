/// @file f16_model.cpp
/// The book's subroutine F and its table functions (see f16_model.hpp). Book units inside.

#include "core/units.hpp"
#include "aircraft/f16_model.hpp"

#include <cmath>
#include <string>

#include "aircraft/f16_data.hpp"
#include "core/error.hpp"

namespace navmc::aircraft::f16 {

namespace {

/// One axis of the book's lookup: the lower breakpoint index k (table index, already offset),
/// the neighbour l = k + sign(d) (sign(0) = +1) and the weight |d|. Value = A(k) + |d| (A(l) - A(k)).
struct Bracket {
  int k = 0;
  int l = 0;
  double w = 0.0;
};

/// s is the scaled coordinate (breakpoint n at s = n), k = trunc(s) clamped to [lo, hi]; the
/// table index of breakpoint n is n - first. NaN input gives a valid index and a NaN weight.
Bracket bracket(double s, double lo, double hi, int first) {
  double kt = std::trunc(s);
  if (!(kt >= lo)) kt = lo;  // NaN lands here too: valid index, NaN result
  if (kt > hi) kt = hi;
  const double d = s - kt;
  const int k = static_cast<int>(kt);
  const int l = k + (d >= 0.0 ? 1 : -1);
  return {k - first, l - first, std::fabs(d)};
}

/// alpha axis: s = 0.2 alpha, k in [-1, 8] (the book's A(-2:9, ...)).
Bracket alpha_bracket(double alpha_deg) { return bracket(0.2 * alpha_deg, -1.0, 8.0, -2); }
/// elevator axis (CX, CM): s = de / 12, index in [-1, 1] of A(..., -2:2).
Bracket elevator_bracket(double de_deg) { return bracket(de_deg / 12.0, -1.0, 1.0, -2); }
/// |beta| axis (CL, CN): s = 0.2 |beta|, index in [1, 5] of A(..., 0:6).
Bracket abs_beta_bracket(double beta_deg) { return bracket(0.2 * std::fabs(beta_deg), 1.0, 5.0, 0); }
/// beta axis (DLDA ... DNDR): s = 0.1 beta, index in [-2, 2] of A(..., -3:3).
Bracket beta_bracket(double beta_deg) { return bracket(0.1 * beta_deg, -2.0, 2.0, -3); }

template <std::size_t R, std::size_t C>
double interp2(const data::Table<R, C>& a, const Bracket& ba, const Bracket& bc) {
  const double t = a[ba.k][bc.k];
  const double u = a[ba.k][bc.l];
  const double v = t + ba.w * (a[ba.l][bc.k] - t);
  const double w = u + ba.w * (a[ba.l][bc.l] - u);
  return v + (w - v) * bc.w;
}

double sign_of(double x) { return x >= 0.0 ? 1.0 : -1.0; }  // Fortran SIGN(1.0, x)

}  // namespace

namespace book {

double cx(double alpha_deg, double elevator_deg) {
  return interp2(data::kCx, alpha_bracket(alpha_deg), elevator_bracket(elevator_deg));
}
double cm(double alpha_deg, double elevator_deg) {
  return interp2(data::kCm, alpha_bracket(alpha_deg), elevator_bracket(elevator_deg));
}
double cy(double beta_deg, double aileron_deg, double rudder_deg) {
  return data::kCyBeta_per_deg * beta_deg + data::kCyDa * (aileron_deg / data::kAileronNorm_deg) +
         data::kCyDr * (rudder_deg / data::kRudderNorm_deg);
}
double cz(double alpha_deg, double beta_deg, double elevator_deg) {
  const Bracket b = alpha_bracket(alpha_deg);
  const double cz0 = data::kCz0[b.k] + b.w * (data::kCz0[b.l] - data::kCz0[b.k]);
  const double br = beta_deg / data::kCzBetaRef_deg;
  return cz0 * (1.0 - br * br) + data::kCzDe * (elevator_deg / data::kCzElevatorNorm_deg);
}
double cl(double alpha_deg, double beta_deg) {
  return interp2(data::kCl, alpha_bracket(alpha_deg), abs_beta_bracket(beta_deg)) * sign_of(beta_deg);
}
double cn(double alpha_deg, double beta_deg) {
  return interp2(data::kCn, alpha_bracket(alpha_deg), abs_beta_bracket(beta_deg)) * sign_of(beta_deg);
}
double dlda(double alpha_deg, double beta_deg) {
  return interp2(data::kDlda, alpha_bracket(alpha_deg), beta_bracket(beta_deg));
}
double dldr(double alpha_deg, double beta_deg) {
  return interp2(data::kDldr, alpha_bracket(alpha_deg), beta_bracket(beta_deg));
}
double dnda(double alpha_deg, double beta_deg) {
  return interp2(data::kDnda, alpha_bracket(alpha_deg), beta_bracket(beta_deg));
}
double dndr(double alpha_deg, double beta_deg) {
  return interp2(data::kDndr, alpha_bracket(alpha_deg), beta_bracket(beta_deg));
}
double damp(double alpha_deg, std::size_t index) {
  const Bracket b = alpha_bracket(alpha_deg);
  const double a_k = data::kDamp[b.k][index];
  return a_k + b.w * (data::kDamp[b.l][index] - a_k);
}

double tgear(double throttle) {
  return throttle <= data::kTgearBreak ? data::kTgearLowSlope_pct * throttle
                                       : data::kTgearHighSlope_pct * throttle - data::kTgearHighOffset_pct;
}

double rtau(double dp_pct) {
  if (dp_pct <= 25.0) return 1.0;
  if (dp_pct >= 50.0) return 0.1;
  return 1.9 - 0.036 * dp_pct;
}

double pdot(double power_pct, double power_cmd_pct) {
  double p2 = 0.0;    // [%] target power
  double rt = 0.0;    // [1/s] reciprocal time constant
  if (power_cmd_pct >= 50.0) {
    if (power_pct >= 50.0) {
      p2 = power_cmd_pct;
      rt = 5.0;
    } else {
      p2 = 60.0;
      rt = rtau(p2 - power_pct);
    }
  } else {
    if (power_pct >= 50.0) {
      p2 = 40.0;
      rt = 5.0;
    } else {
      p2 = power_cmd_pct;
      rt = rtau(p2 - power_pct);
    }
  }
  return rt * (p2 - power_pct);
}

double thrust_lbf(double power_pct, double alt_ft, double mach) {
  // h index = trunc(h / 10 000 ft) clamped to <= 4 (book) and >= 0 (added: the book would index
  // outside its table below -10 000 ft); Mach index = trunc(5 M) clamped the same way. Linear
  // extrapolation beyond the grid follows from the clamped index and an unclamped weight.
  const double h = 1.0e-4 * alt_ft;
  double it = std::trunc(h);
  if (!(it >= 0.0)) it = 0.0;
  if (it > 4.0) it = 4.0;
  const double dh = h - it;
  const double rm = 5.0 * mach;
  double mt = std::trunc(rm);
  if (!(mt >= 0.0)) mt = 0.0;
  if (mt > 4.0) mt = 4.0;
  const double dm = rm - mt;
  const auto i = static_cast<std::size_t>(it);
  const auto m = static_cast<std::size_t>(mt);
  const double cdh = 1.0 - dh;
  auto bilinear = [&](const data::Table<6, 6>& t) {
    const double s = t[i][m] * cdh + t[i + 1][m] * dh;
    const double tt = t[i][m + 1] * cdh + t[i + 1][m + 1] * dh;
    return s + (tt - s) * dm;
  };
  const double tmil = bilinear(data::kThrustMil_lbf);
  if (power_pct < 50.0) {
    const double tidl = bilinear(data::kThrustIdle_lbf);
    return tidl + (tmil - tidl) * power_pct * 0.02;
  }
  const double tmax = bilinear(data::kThrustMax_lbf);
  return tmil + (tmax - tmil) * (power_pct - 50.0) * 0.02;
}

Adc adc(double vt_ftps, double alt_ft) {
  Adc out;
  const double tfac = 1.0 - data::kTfacSlope_per_ft * alt_ft;
  out.temp_R = alt_ft >= data::kTropopause_ft ? data::kTstrat_R : data::kT0_R * tfac;
  out.rho_slugpft3 = data::kRho0_slugpft3 * std::pow(tfac, data::kDensityExponent);
  out.mach = vt_ftps / std::sqrt(data::kGammaR_ft2ps2R * out.temp_R);
  out.qbar_psf = 0.5 * out.rho_slugpft3 * vt_ftps * vt_ftps;
  out.ps_psf = data::kRPs_ft2ps2R * out.rho_slugpft3 * out.temp_R;
  return out;
}

}  // namespace book

void Params::validate() const {
  auto finite = [](double v) { return std::isfinite(v); };
  require(finite(xcg) && xcg >= 0.0 && xcg <= 1.0, "xcg", xcg, "must be in [0, 1] (fraction of c-bar)");
  require(finite(mass_kg) && mass_kg > 0.0, "mass_kg", mass_kg, "must be finite and > 0");
  require(finite(jx_kgm2) && jx_kgm2 > 0.0, "jx_kgm2", jx_kgm2, "must be finite and > 0");
  require(finite(jy_kgm2) && jy_kgm2 > 0.0, "jy_kgm2", jy_kgm2, "must be finite and > 0");
  require(finite(jz_kgm2) && jz_kgm2 > 0.0, "jz_kgm2", jz_kgm2, "must be finite and > 0");
  require(finite(jxz_kgm2) && jx_kgm2 * jz_kgm2 > jxz_kgm2 * jxz_kgm2, "jxz_kgm2", jxz_kgm2,
          "must be finite with jx_kgm2 * jz_kgm2 > jxz_kgm2^2 (positive-definite inertia)");
  require(finite(h_eng_kgm2ps), "h_eng_kgm2ps", h_eng_kgm2ps, "must be finite");
}

namespace {

/// The book's coefficients, forces and moments in book units (ft, lbf, deg) for the air-relative
/// speed vt [ft/s], angles [rad], body rates [rad/s] and altitude [ft].
struct BookLoads {
  double ax = 0, ay = 0, az = 0;        ///< [ft/s^2] specific force, body axes
  double roll = 0, pitch = 0, yaw = 0;  ///< [ft lbf] moments
  double pow_dot = 0, cpow = 0, thrust = 0;
  book::Adc air;
};

BookLoads book_loads(double vt, double alpha_rad, double beta_rad, double p, double q, double r, double alt,
                     double power_pct, const Controls& us, const Params& ps) {
  using namespace data;
  const double alpha_deg = alpha_rad * kDegPerRad;
  const double beta_deg = beta_rad * kDegPerRad;
  const double el = us.elevator_rad * kDegPerRad;   // [deg]
  const double ail = us.aileron_rad * kDegPerRad;   // [deg]
  const double rdr = us.rudder_rad * kDegPerRad;    // [deg]
  const double rm = kSlug_kg / ps.mass_kg;          // [1/slug]

  BookLoads o;
  // ---- atmosphere and engine ----
  o.air = book::adc(vt, alt);
  o.cpow = book::tgear(us.throttle);
  o.pow_dot = book::pdot(power_pct, o.cpow);
  o.thrust = book::thrust_lbf(power_pct, alt, o.air.mach);  // [lbf]

  // ---- aerodynamic coefficients (book units: deg) ----
  // The book's functions CX ... DNDR, with each axis bracketed once for all tables (the same
  // arithmetic as book::cx etc., so the same numbers bit for bit).
  const Bracket ba = alpha_bracket(alpha_deg);
  const Bracket be = elevator_bracket(el);
  const Bracket bab = abs_beta_bracket(beta_deg);
  const Bracket bb = beta_bracket(beta_deg);
  const double sb = sign_of(beta_deg);
  double cxt = interp2(kCx, ba, be);
  double cyt = book::cy(beta_deg, ail, rdr);
  double czt = book::cz(alpha_deg, beta_deg, el);
  const double dail = ail / kAileronNorm_deg;
  const double drdr = rdr / kRudderNorm_deg;
  double clt = interp2(kCl, ba, bab) * sb + interp2(kDlda, ba, bb) * dail + interp2(kDldr, ba, bb) * drdr;
  double cmt = interp2(kCm, ba, be);
  double cnt = interp2(kCn, ba, bab) * sb + interp2(kDnda, ba, bb) * dail + interp2(kDndr, ba, bb) * drdr;

  // damping
  const double tvt = 0.5 / vt;
  const double b2v = kB_ft * tvt;
  const double cq = kCbar_ft * q * tvt;
  auto d = [&](std::size_t i) { return kDamp[ba.k][i] + ba.w * (kDamp[ba.l][i] - kDamp[ba.k][i]); };
  cxt += cq * d(kDampCxq);
  cyt += b2v * (d(kDampCyr) * r + d(kDampCyp) * p);
  czt += cq * d(kDampCzq);
  clt += b2v * (d(kDampClr) * r + d(kDampClp) * p);
  cmt += cq * d(kDampCmq) + czt * (kXcgRef - ps.xcg);
  cnt += b2v * (d(kDampCnr) * r + d(kDampCnp) * p) - cyt * (kXcgRef - ps.xcg) * kCbar_ft / kB_ft;

  const double qs = o.air.qbar_psf * kS_ft2;
  const double qsb = qs * kB_ft;
  const double rmqs = rm * qs;
  o.ax = rm * (qs * cxt + o.thrust);  // [ft/s^2] specific force, body x
  o.ay = rmqs * cyt;
  o.az = rmqs * czt;
  o.roll = qsb * clt;
  o.pitch = qs * kCbar_ft * cmt;
  o.yaw = qsb * cnt;
  return o;
}

}  // namespace

Loads loads(const Vec3& v_air_b, const Vec3& omega_air_b, double h_m, double power_pct, const Controls& u,
            const Params& params) {
  const double vt_m = v_air_b.norm();
  const double alpha = std::atan2(v_air_b.z(), v_air_b.x());
  const double beta = std::asin(v_air_b.y() / vt_m);
  const BookLoads b = book_loads(vt_m / units::kFoot_m, alpha, beta, omega_air_b.x(), omega_air_b.y(), omega_air_b.z(),
                                 h_m / units::kFoot_m, power_pct, u, params);
  Loads o;
  o.f_b_mps2 = Vec3(b.ax, b.ay, b.az) * units::kFoot_m;
  o.moment_b_nm = Vec3(b.roll, b.pitch, b.yaw) * (kLbf_N * units::kFoot_m);
  o.power_dot = b.pow_dot;
  o.power_cmd_pct = b.cpow;
  o.thrust_n = b.thrust * kLbf_N;
  o.mach = b.air.mach;
  o.qbar_pa = b.air.qbar_psf * kPsf_Pa;
  o.vt_mps = vt_m;
  o.alpha_rad = alpha;
  o.beta_rad = beta;
  return o;
}

Derivative derivative(const State& xs, const Controls& us, const Params& ps) {
  using namespace data;
  // ---- SI -> book units, once ----
  const double vt = xs.vt_mps / units::kFoot_m;            // [ft/s]
  const double alt = xs.h_m / units::kFoot_m;              // [ft]
  const double jx = ps.jx_kgm2 / kSlugFt2_kgm2, jy = ps.jy_kgm2 / kSlugFt2_kgm2;
  const double jz = ps.jz_kgm2 / kSlugFt2_kgm2, jxz = ps.jxz_kgm2 / kSlugFt2_kgm2;
  const double heng = ps.h_eng_kgm2ps / kSlugFt2_kgm2;  // [slug ft^2/s]
  const double p = xs.p_rps, q = xs.q_rps, r = xs.r_rps;
  const double g = kG0_ftps2;

  // Inertia combinations (book: XPQ, XQR, ZPQ, YPR, GAM)
  const double jxz2 = jxz * jxz;
  const double xpq = jxz * (jx - jy + jz);
  const double gam = jx * jz - jxz2;
  const double xqr = jz * (jz - jy) + jxz2;
  const double zpq = (jx - jy) * jx + jxz2;
  const double ypr = jz - jx;

  const BookLoads b = book_loads(vt, xs.alpha_rad, xs.beta_rad, p, q, r, alt, xs.power_pct, us, ps);
  const book::Adc& air = b.air;
  const double thrust = b.thrust;
  const double cpow = b.cpow;
  const double pow_dot = b.pow_dot;
  const double ax = b.ax, ay = b.ay, az = b.az;

  // ---- force equations (body axes, then wind-axis variables) ----
  const double cbta = std::cos(xs.beta_rad);
  const double u = vt * std::cos(xs.alpha_rad) * cbta;
  const double v = vt * std::sin(xs.beta_rad);
  const double w = vt * std::sin(xs.alpha_rad) * cbta;
  const double sth = std::sin(xs.theta_rad), cth = std::cos(xs.theta_rad);
  const double sph = std::sin(xs.phi_rad), cph = std::cos(xs.phi_rad);
  const double spsi = std::sin(xs.psi_rad), cpsi = std::cos(xs.psi_rad);
  const double gcth = g * cth;
  const double qsph = q * sph;
  const double udot = r * v - q * w - g * sth + ax;
  const double vdot = p * w - r * u + gcth * sph + ay;
  const double wdot = q * u - p * v + gcth * cph + az;
  const double dum = u * u + w * w;

  Derivative out;
  State& xd = out.x_dot;
  const double vt_dot = (u * udot + v * vdot + w * wdot) / vt;  // [ft/s^2]
  xd.vt_mps = vt_dot * units::kFoot_m;
  xd.alpha_rad = (u * wdot - w * udot) / dum;
  xd.beta_rad = (vt * vdot - v * vt_dot) * cbta / dum;

  // kinematics (3-2-1 Euler rates)
  xd.phi_rad = p + (sth / cth) * (qsph + r * cph);
  xd.theta_rad = q * cph - r * sph;
  xd.psi_rad = (qsph + r * cph) / cth;

  // moments
  const double roll = b.roll, pitch = b.pitch, yaw = b.yaw;
  const double pq = p * q, qr = q * r, qhx = q * heng;
  xd.p_rps = (xpq * pq - xqr * qr + jz * roll + jxz * (yaw + qhx)) / gam;
  xd.q_rps = (ypr * p * r - jxz * (p * p - r * r) + pitch - r * heng) / jy;
  xd.r_rps = (zpq * pq - xpq * qr + jxz * roll + jx * (yaw + qhx)) / gam;

  // navigation: body velocity rotated to north, east, up
  const double t1 = sph * cpsi, t2 = cph * sth, t3 = sph * spsi;
  const double s1 = cth * cpsi, s2 = cth * spsi, s3 = t1 * sth - cph * spsi;
  const double s4 = t3 * sth + cph * cpsi, s5 = sph * cth, s6 = t2 * cpsi + t3;
  const double s7 = t2 * spsi - t1, s8 = cph * cth;
  xd.north_m = (u * s1 + v * s3 + w * s6) * units::kFoot_m;
  xd.east_m = (u * s2 + v * s4 + w * s7) * units::kFoot_m;
  xd.h_m = (u * sth - v * s5 - w * s8) * units::kFoot_m;
  xd.power_pct = pow_dot;

  // ---- outputs (back to SI) ----
  out.mach = air.mach;
  out.qbar_pa = air.qbar_psf * kPsf_Pa;
  out.an_g = -az / g;
  out.ay_g = ay / g;
  out.f_b_mps2 = Vec3(ax, ay, az) * units::kFoot_m;
  out.omega_b_rps = Vec3(p, q, r);
  out.v_b_mps = Vec3(u, v, w) * units::kFoot_m;
  out.thrust_n = thrust * kLbf_N;
  out.power_cmd_pct = cpow;
  return out;
}

}  // namespace navmc::aircraft::f16
