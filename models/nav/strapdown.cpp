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
  const Vec3& v = pva.v_eb_n;
  const double rn = R.meridian + pva.pos.h, re = R.transverse + pva.pos.h;
  const Vec3 w_ie(wgs84::kOmegaIE_rps * cL, 0.0, -wgs84::kOmegaIE_rps * sL);
  const Vec3 w_en(v.y() / re, -v.x() / rn, -v.y() * sL / (cL * re));  // Groves eq. 5.44
  e.omega_in_n = w_ie + w_en;
  e.a_gc_n = earth::gravity_n(sL, cL, pva.pos.h) - (w_en + 2.0 * w_ie).cross(v);
  e.pos_rate = Vec3(v.x() / rn, v.y() / (re * cL), -v.z());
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

namespace detail {

Vec3 body_rotation(bool coning, const Vec3& dtheta, const Vec3& prev_dtheta) {
  return coning ? Vec3(dtheta + prev_dtheta.cross(dtheta) / 12.0) : dtheta;
}

Vec3 specific_force_increment(bool sculling, const ImuIncrement& inc, const ImuIncrement& prev) {
  Vec3 dv = inc.dv_ib_b + 0.5 * inc.dtheta_ib_b.cross(inc.dv_ib_b);
  if (sculling) {
    dv += (prev.dtheta_ib_b.cross(inc.dv_ib_b) + prev.dv_ib_b.cross(inc.dtheta_ib_b)) / 12.0;
  }
  return dv;
}

Vec3 velocity_frame_rotation(const StrapdownState& s, double dt) {
  return (1.5 * s.now.omega_in_n - 0.5 * s.prev.omega_in_n) * dt;
}

Vec3 gravity_coriolis_mid(const StrapdownState& s) { return 1.5 * s.now.a_gc_n - 0.5 * s.prev.a_gc_n; }

}  // namespace detail

void strapdown_step(const StrapdownConfig& cfg, StrapdownState& s, const ImuIncrement& inc,
                    double dt, double h_ref_m) {
  const earth::Pva& p = s.pva;
  const bool cs = cfg.coning_sculling;

  // Steps 1–3: attitude increment in b, specific-force increment, velocity.
  const Vec3 phi_b = detail::body_rotation(cs, inc.dtheta_ib_b, s.prev_increment.dtheta_ib_b);
  const Vec3 dv_sf_b = detail::specific_force_increment(cs, inc, s.prev_increment);
  const Vec3 zeta_v = detail::velocity_frame_rotation(s, dt);
  const Vec3 dv_sf_n0 = p.q_b_n * dv_sf_b;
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

  // Latitude: R_N at the latitude predicted by second-order extrapolation; sin(lat) of
  // the prediction by its Taylor series about lat_k (|δ| < 1e-5 rad, error < 1e-16).
  const double dlat_pred = dt * (s.has_prev ? 1.5 * r0.x() - 0.5 * rm.x() : r0.x());
  const double sin_pred = s.now.sin_lat + s.now.cos_lat * dlat_pred -
                          0.5 * s.now.sin_lat * dlat_pred * dlat_pred;
  const earth::Radii Rp = earth::radii_from_sin(sin_pred);
  const double latdot1 = next.v_eb_n.x() / (Rp.meridian + next.pos.h);
  next.pos.lat = p.pos.lat + dt * (c_new * latdot1 + c_now * r0.x() + c_old * rm.x());

  const double sL1 = std::sin(next.pos.lat), cL1 = std::cos(next.pos.lat);
  const earth::Radii R1 = earth::radii_from_sin(sL1);
  const double londot1 = next.v_eb_n.y() / ((R1.transverse + next.pos.h) * cL1);
  next.pos.lon = p.pos.lon + dt * (c_new * londot1 + c_now * r0.y() + c_old * rm.y());

  // Epoch k+1 terms (the attitude step needs ω_in_n at k+1).
  const EpochTerms e1 = terms_from(next, sL1, cL1, R1);

  // Step 5: attitude.
  const Vec3 zeta = 0.5 * (s.now.omega_in_n + e1.omega_in_n) * dt;
  next.q_b_n = att::quat_from_rotvec(-zeta) * p.q_b_n * att::quat_from_rotvec(phi_b);
  next.q_b_n.normalize();

  advance_history(s, next, e1, inc);
}

}  // namespace navmc::nav
