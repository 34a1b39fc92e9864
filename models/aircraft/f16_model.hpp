#pragma once
/// @file f16_model.hpp
/// The Stevens & Lewis nonlinear F-16 model: table aerodynamics, engine with power lag,
/// the "ADC" atmosphere and the 13-state flat-Earth rigid-body equations of the book's
/// subroutine F.
///
/// Reference: B. L. Stevens, F. L. Lewis, E. N. Johnson, *Aircraft Control and Simulation*,
/// 3rd ed., Wiley 2015, §3.5 (model, Table 3.5-2 check case) and Appendix A (Fortran listing);
/// data in f16_data.hpp. The equations are those of shared/data/f16/README.md:
///  - Lookup (book functions CX, CM, CL, ..., DAMP): piecewise linear with the book's index rule
///    and *linear extrapolation* from the end intervals outside the grid (e.g. alpha < -10 or
///    > 45 deg). Exposed in namespace `book` for tests and diagnostics.
///  - Build-up: CXT = CX + (cbar q / 2V) CXq, ..., CmT = CM + ... + CZT (xcg_ref - xcg),
///    CnT = ... - CYT (xcg_ref - xcg) cbar / b.
///  - Engine: P_c = TGEAR(throttle), Pdot = PDOT(P, P_c), T = THRUST(P, h, M).
///  - Atmosphere (ADC): T_fac = 1 - 0.703e-5 h, T = 519 T_fac (390 R at/above 35 000 ft),
///    rho = 2.377e-3 T_fac^4.14, M = V / sqrt(1.4 * 1716.3 T), qbar = rho V^2 / 2.
///  - Rigid body: flat, non-rotating Earth, constant g0 = 32.17 ft/s^2, body axes with
///    velocity u = V cos(a) cos(b), v = V sin(b), w = V sin(a) cos(b); Euler angles 3-2-1
///    (psi, theta, phi); moment equations with the engine angular momentum h_eng along body x.
///
/// Units. The interface is SI (m, s, rad, kg). Internally every call converts its SI inputs
/// once to the book's units (ft, slug, lbf, deg for the tables) with the exact factors below,
/// evaluates the book's equations in those units and converts the results back. This is done
/// because every table breakpoint, fitted constant (ADC, TGEAR, thrust altitude grid, 57.3 in
/// CZ) and the published check case are in book units: evaluating there keeps the model
/// literally the book's, and the only SI effect is one rounding per conversion (~1e-16).
///
/// State ordering (the book's x(1..13)): V_T, alpha, beta, phi, theta, psi, p, q, r, north,
/// east, h, power. See `State`.

#include <cstddef>

#include "core/types.hpp"
#include "core/units.hpp"

namespace navmc::aircraft::f16 {

// Exact conversion factors (shared/data/f16/README.md)
inline constexpr double kSlug_kg = 14.593903;       ///< [kg] one slug
inline constexpr double kLbf_N = 4.4482216;         ///< [N] one pound-force
inline constexpr double kSlugFt2_kgm2 = 1.3558179;  ///< [kg m^2] one slug ft^2
inline constexpr double kPsf_Pa = 47.880259;        ///< [Pa] one lbf/ft^2
inline constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;  ///< [deg/rad]

/// The 13 states, in the book's order. Attitude is the 3-2-1 Euler sequence (psi, theta, phi)
/// from a local north-east-down frame of a flat Earth to body axes. The same struct is used for
/// the state derivative, where every member is the time rate of the named quantity (e.g.
/// vt_mps holds dV_T/dt in m/s^2, power_pct holds dP/dt in %/s).
struct State {
  double vt_mps = 0.0;     ///< [m/s] true airspeed V_T (no wind: speed over the ground)
  double alpha_rad = 0.0;  ///< [rad] angle of attack
  double beta_rad = 0.0;   ///< [rad] sideslip angle
  double phi_rad = 0.0;    ///< [rad] roll (bank) angle
  double theta_rad = 0.0;  ///< [rad] pitch angle
  double psi_rad = 0.0;    ///< [rad] yaw (heading) angle
  double p_rps = 0.0;      ///< [rad/s] body roll rate
  double q_rps = 0.0;      ///< [rad/s] body pitch rate
  double r_rps = 0.0;      ///< [rad/s] body yaw rate
  double north_m = 0.0;    ///< [m] north position
  double east_m = 0.0;     ///< [m] east position
  double h_m = 0.0;        ///< [m] altitude (up positive)
  double power_pct = 0.0;  ///< [%] engine power level P, 0..100
};

/// Pilot/actuator inputs. Sign conventions of the data: +elevator (trailing edge down) pitches
/// nose down, +aileron gives negative rolling moment, +rudder gives +CY and negative yaw moment.
struct Controls {
  double throttle = 0.0;      ///< [-] 0..1 (not clamped by the model)
  double elevator_rad = 0.0;  ///< [rad] book range +-25 deg (not clamped by the model)
  double aileron_rad = 0.0;   ///< [rad] book range +-21.5 deg
  double rudder_rad = 0.0;    ///< [rad] book range +-30 deg
};

/// Mass properties and CG. Defaults are the book's (mass = 1/1.57e-3 slug as in its code).
struct Params {
  double xcg = 0.35;  ///< [c-bar] CG position, fraction of the mean chord aft of its leading edge
  double mass_kg = (1.0 / 1.57e-3) * kSlug_kg;     ///< [kg] 636.94 slug
  double jx_kgm2 = 9496.0 * kSlugFt2_kgm2;         ///< [kg m^2] roll inertia
  double jy_kgm2 = 55814.0 * kSlugFt2_kgm2;        ///< [kg m^2] pitch inertia
  double jz_kgm2 = 63100.0 * kSlugFt2_kgm2;        ///< [kg m^2] yaw inertia
  double jxz_kgm2 = 982.0 * kSlugFt2_kgm2;         ///< [kg m^2] product of inertia
  double h_eng_kgm2ps = 160.0 * kSlugFt2_kgm2;     ///< [kg m^2/s] engine angular momentum, body x

  /// Finite; xcg in [0, 1]; mass, Jx, Jy, Jz > 0; Jx Jz > Jxz^2. Throws ConfigError naming the field.
  void validate() const;
};

/// The state derivative and the quantities the book's F also returns.
struct Derivative {
  State x_dot;              ///< rates of every state (see State)
  double mach = 0.0;        ///< [-] Mach number (ADC speed of sound)
  double qbar_pa = 0.0;     ///< [Pa] dynamic pressure
  double an_g = 0.0;        ///< [g0] normal load factor, -f_z / g0 (book AN, aerodynamic z force)
  double ay_g = 0.0;        ///< [g0] lateral load factor, f_y / g0 (book ALAT)
  Vec3 f_b_mps2 = Vec3::Zero();     ///< [m/s^2] specific force at the CG, body axes (aero + thrust)
  Vec3 omega_b_rps = Vec3::Zero();  ///< [rad/s] body rates (p, q, r) relative to the flat Earth
  Vec3 v_b_mps = Vec3::Zero();      ///< [m/s] velocity in body axes (u, v, w)
  double thrust_n = 0.0;    ///< [N] engine thrust along body x
  double power_cmd_pct = 0.0;  ///< [%] commanded power TGEAR(throttle)
};

/// The forces and moments of the book's model at the CG, for a rigid body whose equations are
/// written elsewhere (six_dof.hpp): the same tables, build-up, engine and ADC as derivative().
struct Loads {
  Vec3 f_b_mps2 = Vec3::Zero();   ///< [m/s^2] specific force (aero + thrust) / mass, body axes
  Vec3 moment_b_nm = Vec3::Zero();///< [N m] aerodynamic moment about the CG (roll, pitch, yaw), body axes
  double power_dot = 0.0;         ///< [%/s] dP/dt
  double power_cmd_pct = 0.0;     ///< [%] TGEAR(throttle)
  double thrust_n = 0.0;          ///< [N]
  double mach = 0.0;              ///< [-]
  double qbar_pa = 0.0;           ///< [Pa]
  double vt_mps = 0.0;            ///< [m/s] |v_air_b|
  double alpha_rad = 0.0;         ///< [rad] atan2(w, u)
  double beta_rad = 0.0;          ///< [rad] asin(v / V_T)
};

/// The loads at air-relative velocity v_air_b [m/s] (body axes, |v| > 0, u != 0 or w != 0),
/// body rate relative to the air omega_air_b [rad/s], altitude h_m [m] and engine power
/// [%]. No heap allocation.
Loads loads(const Vec3& v_air_b_mps, const Vec3& omega_air_b_rps, double h_m, double power_pct,
            const Controls& u, const Params& params);

/// The book's state-derivative subroutine F. No heap allocation; does not validate `params`
/// (call Params::validate() once). Requires vt_mps > 0 and cos(theta) != 0, cos(alpha) cos(beta)
/// != 0 (the equations divide by them); results are non-finite otherwise.
Derivative derivative(const State& x, const Controls& u, const Params& params);

/// The book's lookup functions and submodels, in the book's units (deg, ft, lbf, %). Public for
/// tests and diagnostics; `derivative` is the model's API.
namespace book {
double cx(double alpha_deg, double elevator_deg);
double cy(double beta_deg, double aileron_deg, double rudder_deg);
double cz(double alpha_deg, double beta_deg, double elevator_deg);
double cm(double alpha_deg, double elevator_deg);
double cl(double alpha_deg, double beta_deg);
double cn(double alpha_deg, double beta_deg);
double dlda(double alpha_deg, double beta_deg);
double dldr(double alpha_deg, double beta_deg);
double dnda(double alpha_deg, double beta_deg);
double dndr(double alpha_deg, double beta_deg);
/// Damping derivative `index` (data::kDampCxq ... kDampCnp) at alpha.
double damp(double alpha_deg, std::size_t index);
/// [%] commanded power of a throttle setting (TGEAR).
double tgear(double throttle);
/// [%/s] power rate (PDOT) from actual power p3 and commanded power p1.
double pdot(double power_pct, double power_cmd_pct);
/// [1/s] reciprocal time constant (RTAU) of a power difference dp [%].
double rtau(double dp_pct);
/// [lbf] thrust (THRUST) at power [%], altitude [ft] and Mach.
double thrust_lbf(double power_pct, double alt_ft, double mach);

struct Adc {
  double mach = 0.0;           ///< [-]
  double qbar_psf = 0.0;       ///< [lbf/ft^2]
  double rho_slugpft3 = 0.0;   ///< [slug/ft^3]
  double temp_R = 0.0;         ///< [deg R]
  double ps_psf = 0.0;         ///< [lbf/ft^2] static pressure
};
/// The book's atmosphere (ADC) at true airspeed vt [ft/s] and altitude [ft].
Adc adc(double vt_ftps, double alt_ft);
}  // namespace book

}  // namespace navmc::aircraft::f16
