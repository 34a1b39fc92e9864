#pragma once
/// @file inverse_ins.hpp
/// Inverse INS: from a truth trajectory sampled at the IMU rate, the error-free IMU
/// increments (Δθ_ib_b, Δv_ib_b) that the forward mechanization (nav/strapdown.hpp)
/// integrates back into the same trajectory.
///
/// The paper (§2.2, eq. 12–17) derives the true specific force and angular rate by
/// differencing the truth: f_n = v̇_eb_n + (2ω_ie_n + ω_en_n)×v_eb_n − g_n, F_b = C_n_b f_n
/// (eq. 12) and ω_ib_b = ω_nb_b + C_n_b(ω_ie_n + ω_en_n) (eq. 15), with ω_nb_b from the
/// quaternion difference (eq. 17). Its eq. 14 and 16 have typos, corrected here:
///  - eq. 14 should read v_N = Δlat·(R_N + h)/dt, v_E = Δlon·(R_E + h)·cos(lat)/dt,
///    v_D = −Δh/dt (the paper adds h/dt to a product with R_0 and swaps lat/lon);
///  - eq. 16's transport rate is ω_en_n = [v_E/(R_E+h), −v_N/(R_N+h), −v_E tan(lat)/(R_E+h)]
///    (the paper drops the signs and mixes the radii).
/// Instead of finite-difference derivatives (which would only approximately re-integrate),
/// each interval is solved exactly for the increments that the discrete mechanization
/// needs, using the same epoch terms (gravity, Coriolis, ω_in_n) the forward algorithm
/// evaluates. The equations of steps 1, 2, 3, 5 of strapdown.hpp are linear in (Δθ, Δv)
/// given the states at k and k+1:
///   φ      = log(q_b_n(k)^-1 ⊗ exp(ζ) ⊗ q_b_n(k+1)),     ζ = ½(ω_in(k) + ω_in(k+1))dt
///   Δθ     = (I + [Δθ_{k−1}×]/12)^-1 φ
///   Δv_sf_b = C_n_b(k) (I − ½[ζ_v×])^-1 (v(k+1) − v(k) − a_gc,mid dt)
///   Δv     = (I + ½[Δθ×] + [Δθ_{k−1}×]/12)^-1 (Δv_sf_b − Δv_{k−1}×Δθ/12)
/// The increments therefore equal ∫ω_ib_b dt and ∫f_ib_b dt up to the truncation error of
/// the mechanization's two-sample algorithms (O(dt³) per interval), and the closure of
/// truth → inverse → forward is limited only by rounding and by the position quadrature
/// (tests/nav/strapdown_test.cpp measures it).

#include <vector>

#include "earth/pva.hpp"
#include "nav/strapdown.hpp"

namespace navmc::nav {

class InverseIns {
 public:
  /// `cfg` must match the forward mechanization's (coning/sculling on or off); the
  /// vertical-channel option is not inverted (truth has no reference-height loop).
  InverseIns(const StrapdownConfig& cfg, const earth::Pva& initial);

  /// The increments over [k, k+1] given the true PVA at k+1; advances to k+1.
  ImuIncrement step(const earth::Pva& next, double dt);

 private:
  bool coning_sculling_;
  StrapdownState mirror_;  ///< the forward algorithm's state, carried on the truth
};

/// Convenience: increments for a whole sampled trajectory (size N-1 for N samples).
std::vector<ImuIncrement> inverse_ins(const StrapdownConfig& cfg,
                                           const std::vector<earth::Pva>& truth, double dt);

}  // namespace navmc::nav
