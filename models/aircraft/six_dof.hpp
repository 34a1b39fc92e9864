#pragma once
/// @file six_dof.hpp
/// The F-16 as a rigid body over the WGS-84 Earth: the 6-DOF equations whose solution is the
/// truth of the centre of gravity, and its RK4 step with a dense (continuous) output.
///
/// The forces and moments are the book's (f16::loads: tables, engine, ADC atmosphere) from
/// the velocity and angular rate relative to the air. The rigid-body equations are not the
/// book's flat-Earth ones but those of a body over the rotating ellipsoid (Groves 2nd ed.
/// eq. 5.54–5.56 for the translation; Stevens & Lewis 3rd ed. eq. 1.7-4 for the rotation),
/// with every term kept:
///   lat' = v_N / (R_N + h),  lon' = v_E / ((R_E + h) cos lat),  h' = −v_D
///   v_eb_n' = C_b_n f_b + g_n − (2 ω_ie_n + ω_en_n) × v_eb_n       (g_n: WGS-84 normal gravity)
///   q_b_n'  = ½ q_b_n ⊗ (0, ω_nb_b),   ω_nb_b = ω_ib_b − C_n_b (ω_ie_n + ω_en_n)
///   J ω_ib_b' = M_b − ω_ib_b × (J ω_ib_b + h_eng x_b)              (J with J_xz, engine rotor)
///   P' = PDOT(P, TGEAR(throttle))
/// The state carries the inertial body rate ω_ib_b, so the Euler equation is exact on the
/// rotating Earth. What is approximate is the aerodynamics, and it is documented here:
///  - the book's tables and damping derivatives were built for a flat Earth, so the rate that
///    enters them is the rate relative to the air mass, ω_air_b = ω_eb_b − ω_gust_b with
///    ω_eb_b = ω_ib_b − C_n_b ω_ie_n (the air at rest turns with the Earth); the difference
///    from the book's convention (rate relative to a non-rotating flat Earth) is ω_ie ≈
///    7.3e-5 rad/s, below 1e-4 of the damping terms in any manoeuvre;
///  - the ADC atmosphere is evaluated at the height above the ellipsoid (the book's altitude);
///    the geoid undulation (≈ 25 m at Seoul) is not modelled;
///  - the wind field is uniform over the airframe (no gradient other than the rotary gusts),
///    and held constant over each integration step (a zero-order hold, like the controls);
///  - constant mass and inertia (no fuel burn) — the book's model.
/// The air-relative velocity is v_air_b = C_n_b (v_eb_n − w_n), w_n = steady wind + the
/// turbulence's linear gusts in NED; the rotary gusts (p_g, q_g, r_g) subtract from the body
/// rate the damping derivatives see (MIL-HDBK-1797 sign convention: q_g = ∂w_g/∂x,
/// r_g = −∂v_g/∂x).
///
/// Integration: classical RK4 with the controls and the wind held over the step; the
/// quaternion is renormalised after the step (the RK4 drift of |q| is O(h^5) per step). The
/// step keeps the four stage derivatives, from which the dense output of Hairer, Nørsett &
/// Wanner (Solving ODE I, 2nd ed., §II.6, the continuous extension of RK4, order 3)
///   y(t + θh) = y + h [b1(θ) k1 + b2(θ) (k2 + k3) + b4(θ) k4],
///   b1 = θ − 3θ²/2 + 2θ³/3,  b2 = θ² − 2θ³/3,  b4 = −θ²/2 + 2θ³/3
/// gives every state, and its derivative the rates, at any θ ∈ [0, 1] without evaluating the
/// model again: this is how the truth rate is produced from a slower dynamics rate. The
/// output is continuous across steps and agrees with the step's end point at θ = 1.

#include "aircraft/f16_model.hpp"
#include "aircraft/truth.hpp"
#include "core/types.hpp"
#include "earth/earth.hpp"

namespace navmc::aircraft {

/// The state of the centre of gravity (14 numbers; the quaternion is kept normalised).
struct RigidBodyState {
  earth::Lla pos;                    ///< [rad, rad, m] geodetic latitude, longitude, height above the ellipsoid
  Vec3 v_eb_n = Vec3::Zero();        ///< [m/s] velocity relative to the Earth, NED
  Quat q_b_n = Quat::Identity();     ///< [-] attitude, body → NED
  Vec3 omega_ib_b = Vec3::Zero();    ///< [rad/s] inertial angular rate, body axes
  double power_pct = 0.0;            ///< [%] engine power level (book P)
};

/// The air the aircraft flies in, held over a step.
struct AirMotion {
  Vec3 wind_n = Vec3::Zero();         ///< [m/s] air velocity relative to the Earth, NED (steady + linear gusts)
  Vec3 omega_gust_b = Vec3::Zero();   ///< [rad/s] rotary gusts (p_g, q_g, r_g), body axes
};

/// The time derivative of a RigidBodyState and what the model computes on the way.
struct RigidBodyRates {
  // derivatives
  Vec3 lla_dot = Vec3::Zero();          ///< [rad/s, rad/s, m/s] (lat', lon', h')
  Vec3 a_eb_n = Vec3::Zero();           ///< [m/s^2] v_eb_n'
  Vec3 omega_nb_b = Vec3::Zero();       ///< [rad/s] body rate relative to NED
  Eigen::Vector4d q_dot = Eigen::Vector4d::Zero();  ///< q_b_n' = ½ q ⊗ (0, ω_nb_b), Eigen order (x, y, z, w)
  Vec3 omega_dot_ib_b = Vec3::Zero();   ///< [rad/s^2] ω_ib_b'
  double power_dot = 0.0;               ///< [%/s]
  // diagnostics
  Vec3 f_b_mps2 = Vec3::Zero();         ///< [m/s^2] specific force at the CG, body axes (aero + thrust)
  Vec3 v_air_b = Vec3::Zero();          ///< [m/s] velocity relative to the air, body axes
  double vt_mps = 0.0;                  ///< [m/s] true airspeed |v_air_b|
  double alpha_rad = 0.0;               ///< [rad] angle of attack atan2(w, u) of v_air_b
  double beta_rad = 0.0;                ///< [rad] sideslip asin(v / V_T)
  double mach = 0.0;                    ///< [-]
  double qbar_pa = 0.0;                 ///< [Pa]
  double an_g = 0.0;                    ///< [g0] normal load factor −f_z / g0 (book AN)
};

/// The air data of a state: its velocity relative to the air and the aerodynamic angles
/// (no table evaluation; what an air-data computer would give the autopilot).
struct AirData {
  Vec3 v_air_b = Vec3::Zero();  ///< [m/s] C_n_b (v_eb_n − wind_n)
  double vt_mps = 0.0;          ///< [m/s] true airspeed
  double alpha_rad = 0.0;       ///< [rad] atan2(w, u)
  double beta_rad = 0.0;        ///< [rad] asin(v / V_T)
};
AirData air_data(const RigidBodyState& x, const AirMotion& air);

/// The 6-DOF equations at one state (see the file notes). No heap allocation.
RigidBodyRates six_dof_rates(const RigidBodyState& x, const f16::Controls& u, const AirMotion& air,
                             const f16::Params& params);

/// [rad/s^2] ω' = J⁻¹ (M − ω × (J ω + h_eng x_b)) for the inertial rate ω [rad/s] and the
/// moment M [N m] about the CG (the book's J with J_xz and engine rotor).
Vec3 angular_acceleration(const Vec3& omega_ib_b, const Vec3& moment_b_nm, const f16::Params& params);

/// One RK4 step of h_s seconds with the controls and air held; keeps the stages for dense().
class SixDofStep {
 public:
  /// Advances `x` by h_s (> 0).
  void step(RigidBodyState& x, const f16::Controls& u, const AirMotion& air, const f16::Params& params, double h_s);

  /// The dense output at θ ∈ [0, 1] of the last step: the state (quaternion normalised) and
  /// its time derivative (lla_dot, a_eb_n, omega_nb_b, omega_dot_ib_b, power_dot; the
  /// diagnostics are not filled).
  void dense(double theta, RigidBodyState& x, RigidBodyRates& rates) const;

  /// The rates at the start of the last step (k1, with every diagnostic).
  const RigidBodyRates& k1() const { return k_[0]; }

 private:
  RigidBodyState x0_;
  RigidBodyRates k_[4];
  double h_ = 0.0;
};

/// The truth sample (TruthSample: PVA, a_eb_n, ω_nb_b) of a state and its rates at time t.
TruthSample truth_sample(Ticks t, const RigidBodyState& x, const RigidBodyRates& rates);

}  // namespace navmc::aircraft
