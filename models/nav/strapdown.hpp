#pragma once
/// @file strapdown.hpp
/// Strapdown inertial navigation in the local NED frame on IMU increments (Δθ, Δv):
/// attitude, velocity and curvilinear position (lat, lon, h) on WGS-84, with Earth
/// rate, transport rate, Coriolis, normal gravity, and coning and sculling corrections.
///
/// Algorithm (Groves 2nd ed. §5.4–5.5 "precision" local-navigation-frame mechanization;
/// Savage, *Strapdown Analytics* 2nd ed., ch. 7, and "Strapdown inertial navigation
/// integration algorithm design", JGCD 21(1) 1998): one step from epoch k to k+1, dt:
///
///  1. Body rotation vector with the two-sample coning term (Savage eq. 7.1.1.1-11 form,
///     Groves eq. 5.97):  φ = Δθ + (1/12) Δθ_{k-1} × Δθ.
///  2. Specific-force increment in b(k) with rotation compensation and two-sample sculling
///     (Groves eq. 5.98, Savage eq. 7.2.2.2-22):
///        Δv_sf_b = Δv + ½ Δθ×Δv + (1/12)(Δθ_{k-1}×Δv + Δv_{k-1}×Δθ).
///  3. Velocity (paper eq. 23 in increment form, Groves eq. 5.54):
///        v_{k+1} = v_k + (I − ½[ζ_v×]) C_b_n(k) Δv_sf_b + a_gc,mid dt,
///     ζ_v = ω_in_n·dt and a_gc = g_n − (ω_en_n + 2ω_ie_n)×v, both extrapolated to the middle
///     of the interval from epochs k and k−1 (1.5·x_k − 0.5·x_{k−1}), so the step is explicit.
///  4. Position (paper eq. 22, Groves eq. 5.56): (lat, lon, h) rates integrated with the
///     two-step Adams–Moulton rule  x_{k+1} = x_k + dt/12 (5 ẋ_{k+1} + 8 ẋ_k − ẋ_{k−1})
///     (trapezoid on the first step); R_N for ẋ_{k+1} at a predicted latitude.
///  5. Attitude (paper eq. 21 in increment form, Groves eq. 5.80):
///        q_b_n(k+1) = exp(−ζ) ⊗ q_b_n(k) ⊗ exp(φ),  ζ = ½(ω_in_n(k) + ω_in_n(k+1)) dt.
///
/// Each step is an explicit function of the epoch-k state, the history carried from k−1
/// and the increments, and steps 1, 2, 3, 5 are linear in (Δθ, Δv) given the states: the
/// inverse INS (nav/inverse_ins.hpp) solves them exactly, so truth → inverse INS →
/// this mechanization closes to rounding and position-quadrature error.
///
/// Vertical channel: `free` integrates h and v_D purely inertially (the vertical mode is
/// unstable, time constant ~ sqrt(R/2g) ≈ 570 s, as in any unaided INS; the filters aid
/// it). `damped` adds the classic third-order baro-inertial loop (Widnall & Sinha 1980;
/// Titterton & Weston 2nd ed. §4.2.5) on an external reference height h_ref with a triple
/// pole at −1/τ: ḣ −= k1 e, v̇_D += k2 e + c, ċ = k3 e, e = h − h_ref,
/// k1 = 3/τ, k2 = 3/τ² + 2g/R, k3 = 1/τ³ (the 2g/R term cancels the gravity-gradient
/// instability).

#include "core/types.hpp"
#include "earth/pva.hpp"
#include "messages/messages.hpp"

namespace navmc::nav {

using navmc::ImuIncrement;

enum class VerticalChannel {
  free,    ///< pure inertial h and v_D
  damped,  ///< third-order loop on a reference height supplied to each step
};

struct StrapdownConfig {
  bool coning_sculling = true;                       ///< [-] two-sample coning and sculling terms
  VerticalChannel vertical = VerticalChannel::free;  ///< [-] vertical-channel treatment
  double vertical_time_constant_s = 100.0;           ///< [s] damped loop: triple pole at −1/τ

  /// Throws ConfigError naming the field, value and rule.
  void validate() const;
};

/// Quantities evaluated at one epoch from its PVA; shared by the mechanization and its
/// inverse so both use bit-identical terms.
struct EpochTerms {
  double sin_lat = 0.0, cos_lat = 1.0;
  double rn = 0.0;                 ///< [m] R_N + h
  double re = 0.0;                 ///< [m] R_E + h
  Vec3 omega_in_n = Vec3::Zero();  ///< [rad/s] ω_ie_n + ω_en_n
  Vec3 a_gc_n = Vec3::Zero();      ///< [m/s^2] g_n − (ω_en_n + 2ω_ie_n) × v_eb_n
  Vec3 pos_rate = Vec3::Zero();    ///< [rad/s, rad/s, m/s] (dlat/dt, dlon/dt, dh/dt)
};
EpochTerms epoch_terms(const earth::Pva& pva);

/// Mechanization state: the PVA at epoch k and what the algorithm carries between steps.
struct StrapdownState {
  earth::Pva pva;
  EpochTerms now;                  ///< terms at epoch k
  EpochTerms prev;                 ///< terms at epoch k−1 (== now before the first step)
  ImuIncrement prev_increment;     ///< increments over [k−1, k] (zero before the first step)
  bool has_prev = false;           ///< false until the first step has been taken
  double vertical_correction_mps2 = 0.0;  ///< [m/s^2] damped loop integrator state c
};

/// The state at the start of a run: PVA with no history.
StrapdownState make_strapdown_state(const earth::Pva& pva);

/// Shifts the history after a step: `pva = next`, `prev = now`, `now = next_terms`
/// (== epoch_terms(next)), and stores the increments just used. The mechanization ends
/// each step with it; the inverse INS calls it with the true PVA.
void advance_history(StrapdownState& s, const earth::Pva& next, const EpochTerms& next_terms,
                     const ImuIncrement& used);

/// One mechanization step of length dt [s] (free vertical channel, or damped with the
/// reference height h_ref_m; h_ref_m is ignored when the channel is free).
void strapdown_step(const StrapdownConfig& cfg, StrapdownState& s, const ImuIncrement& inc,
                    double dt, double h_ref_m = 0.0);

/// The parts of one step that are shared with the inverse (inline: they sit in the hot path).
namespace detail {
/// Body rotation vector φ from Δθ (step 1).
inline Vec3 body_rotation(bool coning, const Vec3& dtheta, const Vec3& prev_dtheta) {
  return coning ? Vec3(dtheta + prev_dtheta.cross(dtheta) * (1.0 / 12.0)) : dtheta;
}
/// Δv_sf_b from Δv (step 2).
inline Vec3 specific_force_increment(bool sculling, const ImuIncrement& inc, const ImuIncrement& prev) {
  Vec3 dv = inc.dv_ib_b + 0.5 * inc.dtheta_ib_b.cross(inc.dv_ib_b);
  if (sculling) {
    dv += (prev.dtheta_ib_b.cross(inc.dv_ib_b) + prev.dv_ib_b.cross(inc.dtheta_ib_b)) * (1.0 / 12.0);
  }
  return dv;
}
/// ζ_v for the velocity step (step 3).
inline Vec3 velocity_frame_rotation(const StrapdownState& s, double dt) {
  return (1.5 * s.now.omega_in_n - 0.5 * s.prev.omega_in_n) * dt;
}
/// a_gc at mid-interval (step 3).
inline Vec3 gravity_coriolis_mid(const StrapdownState& s) { return 1.5 * s.now.a_gc_n - 0.5 * s.prev.a_gc_n; }
}  // namespace detail

}  // namespace navmc::nav
