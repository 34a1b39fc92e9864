#include "nav/strapdown.hpp"

#include <cmath>

#include "core/attitude.hpp"
#include "core/error.hpp"
#include "earth/earth.hpp"
#include "earth/wgs84.hpp"

namespace navmc::nav {

void StrapdownConfig::validate() const {
  require(vertical != VerticalChannel::damped ||
              (std::isfinite(vertical_time_constant_s) && vertical_time_constant_s > 0.0),
          "vertical_time_constant_s", vertical_time_constant_s, "must be positive when the vertical channel is damped");
}

namespace {

/// Epoch terms from a PVA whose sin/cos(lat) and radii the caller already holds.
EpochTerms terms_from(const earth::Pva& pva, double sL, double cL, const earth::Radii& R) {
  EpochTerms e;
  e.sin_lat = sL;
  e.cos_lat = cL;
  e.rn = R.meridian + pva.pos.h;
  e.re = R.transverse + pva.pos.h;
  const Vec3& v = pva.v_eb_n;
  const double inv_rn = 1.0 / e.rn;
  const double ve_re = v.y() / e.re;
  const double ve_re_cL = ve_re / cL;  // dlon/dt
  const Vec3 w_ie(wgs84::kOmegaIE_rps * cL, 0.0, -wgs84::kOmegaIE_rps * sL);
  const Vec3 w_en(ve_re, -v.x() * inv_rn, -ve_re_cL * sL);  // Groves eq. 5.44
  e.omega_in_n = w_ie + w_en;
  e.a_gc_n = earth::gravity_n(sL, cL, pva.pos.h, R.transverse) - (w_en + 2.0 * w_ie).cross(v);
  e.pos_rate = Vec3(v.x() * inv_rn, ve_re_cL, -v.z());
  return e;
}

}  // namespace

EpochTerms epoch_terms(const earth::Pva& pva) {
  const double sL = std::sin(pva.pos.lat), cL = std::cos(pva.pos.lat);
  return terms_from(pva, sL, cL, earth::radii_from_sin(sL));
}

StrapdownState make_strapdown_state(const earth::Pva& pva) {
  StrapdownState s;
  s.pva = pva;
  s.pva.q_b_n.normalize();
  s.now = epoch_terms(s.pva);
  s.prev = s.now;
  return s;
}

void advance_history(StrapdownState& s, const earth::Pva& next, const EpochTerms& next_terms,
                     const ImuIncrement& used) {
  s.pva = next;
  s.prev = s.now;
  s.now = next_terms;
  s.prev_increment = used;
  s.has_prev = true;
}


void strapdown_step(const StrapdownConfig& cfg, StrapdownState& s, const ImuIncrement& inc,
                    double dt, double h_ref_m) {
  const earth::Pva& p = s.pva;
  const bool cs = cfg.coning_sculling;

  // Steps 1–3: attitude increment in b, specific-force increment, velocity.
  const Vec3 phi_b = detail::body_rotation(cs, inc.dtheta_ib_b, s.prev_increment.dtheta_ib_b);
  const Vec3 dv_sf_b = detail::specific_force_increment(cs, inc, s.prev_increment);
  const Vec3 zeta_v = detail::velocity_frame_rotation(s, dt);
  const Vec3 dv_sf_n0 = p.q_b_n * dv_sf_b;
  // The body-frame half of step 5 does not depend on the new position: form it first so
  // that only the nav-frame rotation waits for epoch k+1.
  const Quat q_body = p.q_b_n * att::quat_from_rotvec(phi_b);
  const Vec3 dv_sf_n = dv_sf_n0 - 0.5 * zeta_v.cross(dv_sf_n0);

  earth::Pva next;
  next.v_eb_n = p.v_eb_n + dv_sf_n + detail::gravity_coriolis_mid(s) * dt;

  double h_err = 0.0;
  const bool damped = cfg.vertical == VerticalChannel::damped;
  if (damped) {
    const double tau = cfg.vertical_time_constant_s;
    h_err = p.pos.h - h_ref_m;
    // 2g/R with the local gravity magnitude and the mean radius (a suffices for the gain).
    const double k2 = 3.0 / (tau * tau) + 2.0 * std::abs(s.now.a_gc_n.z()) / wgs84::kA_m;
    const double k3 = 1.0 / (tau * tau * tau);
    next.v_eb_n.z() += (k2 * h_err + s.vertical_correction_mps2) * dt;
    s.vertical_correction_mps2 += k3 * h_err * dt;
  }

  // Step 4: position by Adams–Moulton (trapezoid on the first step).
  const Vec3& r0 = s.now.pos_rate;
  const Vec3& rm = s.prev.pos_rate;
  const double c_new = s.has_prev ? 5.0 / 12.0 : 0.5;
  const double c_now = s.has_prev ? 8.0 / 12.0 : 0.5;
  const double c_old = s.has_prev ? -1.0 / 12.0 : 0.0;

  const double hdot1 = -next.v_eb_n.z();
  next.pos.h = p.pos.h + dt * (c_new * hdot1 + c_now * r0.z() + c_old * rm.z());
  if (damped) next.pos.h -= 3.0 / cfg.vertical_time_constant_s * h_err * dt;

  // Latitude: R_N at the latitude predicted by second-order extrapolation, by its Taylor
  // series about lat_k: dR_N/dlat = 3 R_N e^2 sinL cosL / (1 − e^2 sin^2 L) (for |δ| < 1e-5
  // rad the neglected δ^2 term is < 1e-11 of R_N).
  const double dlat_pred = dt * (s.has_prev ? 1.5 * r0.x() - 0.5 * rm.x() : r0.x());
  const double sL0 = s.now.sin_lat, cL0 = s.now.cos_lat;
  const double RN0 = s.now.rn - p.pos.h;
  const double RN_pred = RN0 * (1.0 + 3.0 * wgs84::kE2 * sL0 * cL0 * dlat_pred / (1.0 - wgs84::kE2 * sL0 * sL0));
  const double latdot1 = next.v_eb_n.x() / (RN_pred + next.pos.h);
  next.pos.lat = p.pos.lat + dt * (c_new * latdot1 + c_now * r0.x() + c_old * rm.x());

  // Epoch k+1 terms (longitude rate for the position step, ω_in_n for the attitude step).
  // sin and cos of the new latitude by angle addition from epoch k: the step δ is tiny
  // (|δ| = |v_N| dt / R < 1e-4 rad for any aircraft at dt <= 1 s), so sin δ and 1 − cos δ
  // are exact to double precision with two series terms (next terms < δ^5/120 ~ 1e-22).
  // The rounding this accumulates is a random walk of ~1e-16 per step (1e-13 after 1e6
  // steps, i.e. < 1e-14 m/s^2 in gravity); larger steps use sin/cos directly.
  double sL1, cL1;
  const double dlat = next.pos.lat - p.pos.lat;
  if (std::abs(dlat) < 1e-4) {
    const double d2 = dlat * dlat;
    const double sin_d = dlat * (1.0 - d2 * (1.0 / 6.0));
    const double omc_d = 0.5 * d2 * (1.0 - d2 * (1.0 / 12.0));  // 1 − cos δ
    sL1 = s.now.sin_lat + (s.now.cos_lat * sin_d - s.now.sin_lat * omc_d);
    cL1 = s.now.cos_lat - (s.now.sin_lat * sin_d + s.now.cos_lat * omc_d);
  } else {
    sL1 = std::sin(next.pos.lat);
    cL1 = std::cos(next.pos.lat);
  }
  const EpochTerms e1 = terms_from(next, sL1, cL1, earth::radii_from_sin(sL1));
  next.pos.lon = p.pos.lon + dt * (c_new * e1.pos_rate.y() + c_now * r0.y() + c_old * rm.y());

  // Step 5: attitude.
  const Vec3 zeta = 0.5 * (s.now.omega_in_n + e1.omega_in_n) * dt;
  next.q_b_n = att::quat_from_rotvec(-zeta) * q_body;
  // Renormalize with one Newton step for 1/|q| (|q|^2 − 1 is O(1e-16) per step, so the
  // step leaves O(1e-32)): q <- q (3 − |q|^2) / 2.
  next.q_b_n.coeffs() *= 0.5 * (3.0 - next.q_b_n.squaredNorm());

  advance_history(s, next, e1, inc);
}

}  // namespace navmc::nav
