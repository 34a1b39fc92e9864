#pragma once
/// @file autopilot.hpp
/// Waypoint guidance and the autopilot that fly the 6-DOF F-16 (six_dof.hpp) through a route:
/// a homing law toward each fly-over waypoint, a height profile along each leg, and classical
/// inner loops (pitch attitude, bank, yaw damper, speed) on the book's control surfaces.
/// Called once per dynamics step (flight.hpp); the controls are held over the step.
///
/// ## Measurements (what step() uses)
/// Attitude φ, θ (3-2-1 Euler angles of C_b_n), body rates p, q, r = ω_ib_b (what gyros give;
/// ω_ib − ω_nb = C_n_b (ω_ie + ω_en) is below 1e-4 rad/s, the pitch and yaw integrators absorb it),
/// ground velocity v_eb_n (ground speed V_g, climb rate ḣ = −v_D), geodetic position, and the
/// air velocity relative to a *filtered* wind: w̄_n follows w_n = v_eb_n − C_b_n v_air_b through
/// a first-order lag (wind_filter_time_s, 5 s), V_a = |C_n_b (v_eb_n − w̄_n)| and β̄ its
/// sideslip. The speed and yaw loops so follow the air mass, not each gust: with the raw air
/// data the throttle chased the Dryden u-gusts to its stops (100–280 clipped steps per flight
/// in moderate turbulence) and the rudder reinforced the weathercocking into lateral gusts. In
/// a steady wind w̄_n = w_n. an_g only feeds ControlUsage (it is one step old, see flight.cpp).
///
/// ## Guidance
/// Geometry: each waypoint keeps its ECEF position and its own NED frame; the aircraft's
/// offset d = C_e_n (r_eb_e − r_wp_e) is exact (no flat-Earth map; over 20 km a tangent plane
/// would be 31 m off in height). The leg direction u is the horizontal direction from the
/// previous point (the start for waypoint 0) to the waypoint, in the waypoint's frame.
/// along = d·u (< 0 before the waypoint); the crossing is the step at which along changes
/// sign, and the pass (time, lateral = d·(u turned 90° right), height minus the waypoint's) is
/// interpolated linearly between the two steps (error ≈ a h²/8 < 0.01 m). The target then
/// switches to the next waypoint. The velocity is used in the local NED frame, rotated from
/// the waypoint's by the angle the offset subtends at the Earth's centre (< 1e-3 rad over a
/// 6 km leg); the position feedback removes the effect.
///
/// Lateral — homing with a crossing course. Waypoint i gets a crossing course between its
/// leg's course c_i and the next leg's c_{i+1}:
///     χ_f,i = c_i + clip(w_i (c_{i+1} − c_i), ±δ_max,i),   w_i = L_i / (L_i + L_{i+1}),
///     δ_max,i = crossing_accel_fraction · g0 tan φ_max · L_i / (4 V_i²)
/// (L = leg lengths: each leg turns through a share of the turn in proportion to its length, so
/// the curvature of the two legs is balanced; δ_max keeps the end curvature 4 V² δ / L of the
/// incoming leg's minimum-energy path within 0.8 of the bank-limited acceleration — without it
/// a 90° turn after a 2 km leg asked for 1.5 times that and missed the waypoint by 70 m; the
/// paper's weave needs 0.71 and is not clipped: clipping it at 0.5 missed by 90–300 m. The
/// last waypoint's χ_f is its leg's course). With y the offset right of the line through the
/// waypoint along χ_f, e = χ − χ_f and t_go = max(R / V_g, terminal_time_s) (R = horizontal
/// range), the horizontal acceleration commanded to the right of the track is the
/// minimum-energy law that brings a double integrator to y = ẏ = 0 at t_go (Bryson & Ho,
/// *Applied Optimal Control*, 1975; the zero-lag case of Ryoo, Cho & Tahk, "Optimal guidance
/// laws with terminal impact angle constraint", JGCD 28(4), 2005):
///     a = −6 y / t_go² − 4 V_g s(e) / t_go,   s(e) = sin e for |e| ≤ 90°, ±1 beyond
/// (sin e and cos e from the velocity, no angle; a waypoint abeam or behind still commands a
/// full turn toward it). The t_go floor of 4 s bounds the gains near the waypoint, where the
/// bank loop (≈ 1 s lag) could no longer follow gains growing as 1/t_go². After the last
/// waypoint: course hold on its leg's course, a = V_g course_gain_rps (c_last − χ).
/// Bank to turn: φ_c = atan(a / g0) (coordinated level turn; in a crosswind the exact relation
/// has cos(heading − course) in the denominator, > 0.996 for 15 m/s at 200 m/s), clipped to
/// max_bank_rad and to the bank of max_load_factor (tan φ ≤ √(n² − 1)). φ_c drives a critically
/// damped second-order reference model (bank_reference_wn_rps = 2 rad/s) whose rate is limited
/// to max_bank_rate_rps (20°/s): the bank reference and its rate are continuous, so a change of
/// target (a step in a) never steps the aileron. It approaches its limit without overshoot, so
/// in still air the flown bank stays within max_bank_rad even while the weave rides the limit.
///
/// Vertical — height profile along the leg: h_ref = h_from + f (h_to − h_from), f = 1 +
/// along / L clipped to [0, 1], so the reference reaches the waypoint's height at the
/// crossing; after the last waypoint its height is held. The feedforward is the profile's
/// climb rate (slope × along-leg ground speed) taken 2/ω_c ahead along the route, through a
/// critically damped second-order filter (ω_c = climb_filter_wn_rps = 1 rad/s, whose
/// low-frequency delay is 2/ω_c): the profile's climb rate steps at each waypoint, the filtered
/// one changes smoothly and, thanks to the look-ahead, symmetrically about the crossing. Then
///     ḣ_c = ḣ_ff + K_h (h_ref − h),   |ḣ_c| ≤ V_a sin(max_flight_path_rad),   γ_c = asin(ḣ_c / V_a)
/// is continuous (so is the elevator). A corner of the profile cannot be followed exactly
/// with a bounded load factor: the path rounds it, a little below the waypoint at the
/// crossing and a little above the next leg after it (levelling off from 10 m/s: −2.4 m at
/// the crossing, +2.9 m after; without the look-ahead 0 m and +15 m with a 0.18 g push-over).
///
/// Speed: the airspeed reference moves toward the leg's airspeed at max_speed_rate_mps2.
///
/// ## Wing rock (AutopilotConfig::wing_rock; for transfer alignment)
/// A bank oscillation superimposed on the guidance's bank over [start_s, end_s] (a whole number
/// of periods T; 0 outside, so the flight is unchanged bit for bit when it is off or outside the
/// flight): with x = 2π (t − start_s) / T, k = 3√3/4, w0 = 2π/T and the ramp
/// R(τ) = S(τ / T_r) S((D − τ) / T_r) (S the quintic smootherstep, τ = t − start_s,
/// D = end_s − start_s, T_r = 2 T),
///     tan φ_m = (tan B / k) [sin x − sin(2x)/2 − (3/4) R'(τ) / w0].
/// The first part is the kinematic generator's wing_rock leg (kinematic_trajectory.hpp):
/// peaks of exactly ±B at x = 2π/3 and 4π/3, zero bank, bank rate and bank acceleration at each
/// cycle's ends. On its own it turns the course to one side only (by (3/4) g0 tan B / (k w0 V)
/// on average, 0.94° for ±20° at 10 s and 200 m/s); the second part is the smooth turn that
/// takes that mean out over the first two periods and puts it back over the last two (its bank
/// is at most atan((3/4) tan B / (k w0) · (15/8) / T_r), 1.8° for the preset), so the whole
/// manoeuvre turns the course by
///     Δχ_m = g0 tan B / (k w0 V_a) [(3/4)(1 − R) − cos x + cos(2x)/4]
/// (coordinated turns at V_a), zero on average inside the ramps and zero at both ends.
/// The guidance is given the ground velocity turned back by Δχ_m, so that neither the homing
/// law nor the course hold fights the oscillation; whatever the flown oscillation leaves (the
/// roll loop's lag and its 3–4 % lower amplitude, small biases of the lateral dynamics) they fly
/// off like any other course error. φ_m enters the bank reference model with its rate and
/// acceleration as feedforward,
///     φ̈_ref = ω² (φ_c + φ_m − φ_ref) + 2ω (φ̇_m − φ̇_ref) + φ̈_m,
/// so the reference follows φ_m up to the Euler step's O(h) error and the model's rate limit and
/// bank clamp apply to the sum (φ_m and φ̇_m are continuous, so the aileron never steps). The
/// peak bank rate tan B (2/k) w0 of the oscillation must be within max_roll_rate_rps
/// (validate()); the preset's (±20°, 10 s: 20.2°/s) is held at the 20°/s bank-rate limit for
/// 4–5 steps (~0.2 s at 25 Hz) around each reversal.
///
/// ## Autopilot
/// Book sign conventions (+elevator pitches nose down, +aileron rolls left, +rudder yaws
/// left); the trim controls are the feedforward:
///     θ_c = γ_c + α_0 + I_γ + K_γ (ḣ_c − ḣ)/V_a,      I_γ' = k_iγ (ḣ_c − ḣ)/V_a
///     q_c = q_turn + K_θ (θ_c − θ) / max(cos φ, 0.5),  clipped to ±max_pitch_rate_rps and to
///           the load-factor band (n ≈ cos θ cos φ + V_a q / g0 ∈ [min, max_load_factor])
///     δe  = δe_trim + k_q (q − q_c)
///     φ̇_c = φ̇_ref + K_φ (φ_ref − φ),   p_c = φ̇_c − tan θ (q sin φ + r cos φ)  (Euler-rate
///           inversion), |p_c| ≤ max_roll_rate_rps
///     δa  = δa_trim + k_p (p − p_c)
///     δr  = δr_trim + k_r (r − r_turn) − k_β β̄ − I_β,   I_β' = k_iβ β̄
///     δt  = δt_trim + k_ff (g0 (ḣ_c/V_a − sin γ_0) + V̇_ref) + k_V (V_ref − V_a) + I_V,
///           I_V' = k_iV (V_ref − V_a)
/// with the coordinated-turn rates ψ̇ = g0 tan φ / V_a, q_turn = ψ̇ cos θ sin φ, r_turn = ψ̇ cos θ
/// cos φ (so neither damper fights a steady turn), α_0 = θ − asin(ḣ/V_T) at the first step (the
/// trim angle of attack, exact wings level) and γ_0 the trim climb angle. In a banked level
/// turn θ ≈ γ + α cos φ with α ≈ α_0 / cos φ, so θ_c = γ_c + α_0 also holds in turns; I_γ
/// absorbs the rest (speed changes, the WGS-84 residual of the flat-Earth trim). Dividing the
/// pitch error by cos φ keeps the altitude loop's gain in a bank (the lift's vertical share).
///
/// Gains (AutopilotConfig defaults) and how they were chosen. A central-difference
/// linearisation of the book model at the paper's start (200 m/s, 3048 m, xcg 0.35; trim:
/// throttle 0.236, elevator −0.82°, α 1.37°) gives M_α = +1.04 s⁻² (statically *unstable*:
/// the short period splits into −2.0 and +0.11 s⁻¹), M_q = −1.04 s⁻¹, M_δe = −12.7 s⁻², Z_α
/// 0.98 s⁻¹; L_δa = −52.9 s⁻², L_p = −3.58 s⁻¹, N_δr = −4.49 s⁻², N_β = 10.7 s⁻², dutch roll
/// 3.38 rad/s at ζ 0.12, roll −3.55 s⁻¹, spiral −0.011 s⁻¹. The elevator per g of a pull-up is
/// ≈ 0 (the manoeuvre point is near xcg 0.35), so q_turn, not an elevator feedforward,
/// carries turns. Closed-loop poles of that linear model:
///  - pitch: k_q = 0.5 s, K_θ = 3 s⁻¹ → (α, q, θ) poles −3.65 ± 2.06i, −1.08 s⁻¹ (the last is
///    the lift lag 1/Z_α: the flight path cannot follow θ faster);
///  - altitude: K_h = 0.5 s⁻¹, K_γ = 1, k_iγ = 0.5 s⁻¹ → with the pitch and speed loops the
///    longitudinal poles are −2.85 ± 1.06i, −1.14 ± 0.99i, −0.23 (integral), −0.19 ± 0.26i and
///    −0.63 (speed/engine). Without K_γ the height mode was −0.17 ± 0.75i (ζ 0.22) and the
///    vertical misses in moderate turbulence reached 14 m during tuning; with it ≤ 4.4 m;
///  - roll/yaw: k_p = 0.1 s, K_φ = 2 s⁻¹, k_r = 1 s, k_β = 1 → (β, φ, p, r) poles −7.1 (roll
///    rate), −2.8 ± 3.3i (dutch roll, ζ 0.65), −1.47 (bank); k_iβ = 0.5 s⁻¹ slow on top;
///  - speed: k_V = 0.05 /(m/s), k_iV = 0.01 /(m/s²), k_ff = 0.15 /(m/s²) (≈ 1 / the 6.6 m/s² of
///    airspeed rate per unit throttle at trim, through the 1 s engine lag);
///  - guidance: terminal_time_s, crossing_accel_fraction, the bank reference (2 rad/s, 20°/s)
///    and the altitude gains were then tuned by flying the paper route through aircraft::fly()
///    in still air, a 15 m/s crosswind and tailwind, and moderate turbulence (seeds 1–8): the
///    bank rate limit was the bottleneck (at 10°/s the misses at the short last legs reached
///    50–90 m in turbulence).
/// Sampled with a zero-order hold, the inner loops keep these poles within 10 % at 25 Hz and
/// stay stable at 10 Hz (s-plane equivalents: roll −8.9, dutch roll −3.6 ± 3.8i, pitch
/// −4.7 ± 2.1i s⁻¹).
///
/// Limits: surfaces move at most elevator_rate_rps, aileron_rate_rps, rudder_rate_rps (60, 80,
/// 120 °/s, the actuator rate limits usually paired with this F-16 model in control-design
/// work; an assumption: the book's nonlinear model has no actuators) and are then clipped to
/// the book ranges; a clip is counted in ControlUsage::saturated_steps, a rate limit in
/// rate_limited_steps. Integrators are clamped and frozen while their output is limited (I_γ
/// while q_c or the elevator is limited, I_β while the rudder is clipped, I_V while the
/// throttle is clipped in the direction of the error). The throttle has no rate limit (the
/// engine's power lag smooths the thrust); it steps by k_ff × max_speed_rate_mps2 when a speed
/// ramp starts or ends.
///
/// ## Measured (Release; tests/aircraft/autopilot_test.cpp prints these)
/// paper_route() (the kinematic weave's track, flight.cpp) at the default 25 Hz: every
/// waypoint within 2.6 m laterally and 0.84 m vertically in still air, 2.6 / 0.84 m in a 15 m/s
/// crosswind, 3.1 / 0.90 m in a 15 m/s tailwind; bank ≤ 26° (30° in the tailwind), load factor
/// 0.88–1.23, no saturation and no rate limiting. At 50 Hz the same. Moderate Dryden turbulence,
/// seeds 1–5: ≤ 5.5 m laterally, ≤ 3.6 m vertically, no saturation, the gusts taking the load
/// factor over 0.04–1.81. (An earlier, tighter reading of the route, a ±350 m zigzag, needed
/// 41–45° of bank and missed by up to 20 m in a tailwind.) step() costs ≈ 0.22 µs
/// (BM_AircraftAutopilotStep; one RK4 step of the model ≈ 0.7 µs).
///
/// The transfer-alignment routes (flight.hpp), 300 s in still air: alignment_straight_route()
/// passes 20, 40, 59 km north within 0.07 m, course within 0.13° of north, bank ≤ 0.56°;
/// alignment_wing_rock_route() banks 19.80–19.85° right and 19.24–19.25° left in the 23 cycles
/// between the ramps (≤ 21.1° in them), load factor 0.98–1.08, mean course over the manoeuvre
/// +0.12° (the ramps' share included), track within 108 m of the line, no saturation or rate
/// limiting, and its largest aileron change per step at the manoeuvre's ends (0.015°) below
/// the middle's (0.041°); alignment_s_turns_route() passes its six waypoints within 4 m and
/// 0.3 m, course −37.9° to +37.9°, bank ≤ 39°, load factor 0.98–1.33.
///
/// ## Limitations
///  - A fly-over waypoint must be reachable: one inside the turn circle (V²/(g0 tan φ_max) ≈
///    4.1 km at 200 m/s and 45°) of the aircraft's approach is circled and never crossed, and
///    the route then never completes (route_complete() stays false).
///  - The height is the geodetic height (the geoid is not modelled, as in six_dof.hpp); no
///    terrain or wind-shear logic.
///  - A wing rock near a waypoint crossing is bent: the homing law's gains grow as 1 / t_go and
///    1 / t_go² toward it and react to the oscillation's lateral excursion (about ±8 m for
///    ±20° at 10 s). Fly it in course hold or far from crossings, as
///    alignment_wing_rock_route() does.

#include <cstddef>
#include <vector>

#include "aircraft/f16_model.hpp"
#include "aircraft/six_dof.hpp"
#include "core/types.hpp"
#include "earth/earth.hpp"

namespace navmc::aircraft {

/// One point of a route: the aircraft flies the geodesic-like line (the straight line of the
/// local tangent plane) from the previous point (the start for the first) to this one, at this
/// height at the point (the height varies linearly along the leg) and at this true airspeed.
struct Waypoint {
  earth::Lla pos;               ///< [rad, rad, m] latitude, longitude, height above the ellipsoid
  double airspeed_mps = 200.0;  ///< [m/s] true airspeed commanded on the leg toward this point
};

/// The crossing of a waypoint: the moment the aircraft passes the plane through the waypoint
/// perpendicular to its leg, interpolated between dynamics steps.
struct WaypointPass {
  std::size_t index = 0;     ///< waypoint index in the route
  double t_s = 0.0;          ///< [s] time of the crossing
  double lateral_m = 0.0;    ///< [m] signed horizontal miss (> 0: right of the waypoint, seen along the leg)
  double vertical_m = 0.0;   ///< [m] height minus the waypoint's height
};

/// Throws ConfigError naming `route[i].<field>` unless the route has a waypoint and each has a
/// finite latitude within 89° of the equator, a finite longitude, a height in [-500, 15240] m
/// (the engine tables' altitudes) and an airspeed in (50, 1000] m/s.
void validate_route(const std::vector<Waypoint>& route);

/// A wing rock superimposed on the bank reference (for transfer alignment, see the file notes):
/// over [start_s, end_s], a whole number of period_s, the bank history of the kinematic
/// generator's wing_rock leg (kinematic_trajectory.hpp), tan φ_wr = tan B · w(x). bank_rad = 0
/// is off (the default: no route flies it unless it asks), and the other fields are then unused.
struct WingRockConfig {
  double bank_rad = 0.0;  ///< [rad] peak bank B, > 0 banks right first, 0 = off; |B| < max_bank_rad
  double period_s = 0.0;  ///< [s] one right-left cycle, > 0
  double start_s = 0.0;   ///< [s] flight time at which the first cycle starts, >= 0
  double end_s = 0.0;     ///< [s] flight time at which the last cycle ends, start_s + a whole number of periods
};

/// Tuning and limits of the guidance and the autopilot (see the file notes for the laws).
struct AutopilotConfig {
  // ---- limits ----
  double max_bank_rad = 45.0 * 3.14159265358979323846 / 180.0;  ///< [rad] bank limit of the heading loop
  double max_load_factor = 2.5;   ///< [g0] normal load factor limit of the altitude and heading loops
  double min_load_factor = 0.0;   ///< [g0]
  double max_bank_rate_rps = 20.0 * 3.14159265358979323846 / 180.0;   ///< [rad/s] rate limit of the bank reference
  double max_roll_rate_rps = 30.0 * 3.14159265358979323846 / 180.0;   ///< [rad/s] roll-rate command limit
  double max_pitch_rate_rps = 6.0 * 3.14159265358979323846 / 180.0;   ///< [rad/s] pitch-rate command limit
  double max_flight_path_rad = 15.0 * 3.14159265358979323846 / 180.0; ///< [rad] climb/dive angle command limit
  double max_speed_rate_mps2 = 1.0;  ///< [m/s^2] rate of the airspeed reference toward a new speed
  /// [rad/s] surface rate limits (see the file notes: 60, 80, 120 deg/s)
  double elevator_rate_rps = 60.0 * 3.14159265358979323846 / 180.0;
  double aileron_rate_rps = 80.0 * 3.14159265358979323846 / 180.0;
  double rudder_rate_rps = 120.0 * 3.14159265358979323846 / 180.0;

  // ---- air data ----
  /// [s] time constant of the wind estimate (Earth velocity minus air velocity) that the speed
  /// and sideslip loops use: they follow the air mass, not each gust.
  double wind_filter_time_s = 5.0;

  // ---- guidance ----
  double terminal_time_s = 4.0;        ///< [s] lower bound of the time to go in the homing law
  /// [-] share of the bank-limited lateral acceleration that the turn onto a crossing course may
  /// take at the end of a leg (bounds the crossing course's offset from the leg's course)
  double crossing_accel_fraction = 0.8;
  double course_gain_rps = 0.25;       ///< [1/s] course hold after the last waypoint
  double bank_reference_wn_rps = 2.0;  ///< [rad/s] natural frequency of the bank reference model (ζ = 1)
  /// [rad/s] natural frequency of the critically damped filter of the climb-rate feedforward
  /// (the profile's climb rate steps at each waypoint; the filtered one is smooth)
  double climb_filter_wn_rps = 1.0;
  double altitude_gain_rps = 0.5;      ///< [1/s] climb-rate command per metre of height error
  double climb_angle_gain = 1.0;       ///< [rad/rad] pitch command per rad of climb-angle error
  double climb_integral_gain_rps = 0.5;///< [1/s] integral of the climb-angle error into the pitch command
  double max_climb_integral_rad = 3.0 * 3.14159265358979323846 / 180.0;  ///< [rad] its anti-windup bound

  // ---- inner loops ----
  double pitch_gain_rps = 3.0;       ///< [1/s] pitch-rate command per rad of pitch error
  double pitch_rate_gain_s = 0.5;    ///< [rad/(rad/s)] elevator per rad/s of pitch-rate error
  double bank_gain_rps = 2.0;        ///< [1/s] roll-rate command per rad of bank error
  double roll_rate_gain_s = 0.1;     ///< [rad/(rad/s)] aileron per rad/s of roll-rate error
  double yaw_rate_gain_s = 1.0;      ///< [rad/(rad/s)] rudder per rad/s of yaw-rate error (yaw damper)
  double sideslip_gain = 1.0;        ///< [rad/rad] rudder per rad of sideslip
  double sideslip_integral_gain_rps = 0.5;  ///< [1/s] rudder integral of sideslip
  double max_sideslip_integral_rad = 2.0 * 3.14159265358979323846 / 180.0;  ///< [rad] its bound
  double speed_gain_pmps = 0.05;     ///< [1/(m/s)] throttle per m/s of airspeed error
  double speed_integral_gain_pmps2 = 0.01;  ///< [1/(m/s^2)] throttle integral per m/s of error and second
  double max_speed_integral = 0.3;   ///< [-] its anti-windup bound (throttle)
  double throttle_per_mps2 = 0.15;   ///< [1/(m/s^2)] throttle feedforward per m/s^2 of along-path demand

  // ---- manoeuvres ----
  WingRockConfig wing_rock;          ///< off by default

  /// Throws ConfigError naming `autopilot.<field>` (`autopilot.wing_rock.<field>`), its value
  /// and the rule.
  void validate() const;
};

/// What the controls did over a flight (book control ranges are the saturation limits:
/// throttle 0..1, elevator ±25°, aileron ±21.5°, rudder ±30°).
struct ControlUsage {
  double max_abs_elevator_rad = 0.0, max_abs_aileron_rad = 0.0, max_abs_rudder_rad = 0.0;  ///< [rad]
  double min_throttle = 1.0, max_throttle = 0.0;  ///< [-]
  double max_abs_bank_rad = 0.0;   ///< [rad]
  double max_load_factor = 0.0;    ///< [g0] from the an_g passed to step()
  double min_load_factor = 0.0;    ///< [g0]
  double max_abs_sideslip_rad = 0.0;  ///< [rad] from the air data passed to step()
  /// Steps at which a command was clipped to its control range (0 = never saturated).
  std::size_t saturated_steps = 0;
  /// Steps at which a surface command was held back by its rate limit.
  std::size_t rate_limited_steps = 0;
  std::size_t steps = 0;           ///< calls of step()
};

/// Guidance and control, called once per dynamics step.
class Autopilot {
 public:
  /// `route` must not be empty; `x0` is the trimmed initial state and `trim` its controls
  /// (the loops' feedforward). Validates `cfg` and the route (ConfigError naming
  /// `route[i].<field>`).
  Autopilot(const AutopilotConfig& cfg, std::vector<Waypoint> route, const RigidBodyState& x0,
            const f16::Controls& trim);

  /// The controls to hold over [t_s, t_s + dt_s] from the state at t_s, its air data and the
  /// normal load factor an_g [g0] of the last model evaluation. No heap allocation (a pass is
  /// recorded into storage reserved at construction). Throws ConfigError
  /// (`autopilot.dt_s`) unless dt_s is finite and > 0.
  f16::Controls step(double t_s, const RigidBodyState& x, const AirData& air, double an_g, double dt_s);

  const std::vector<WaypointPass>& passes() const;
  bool route_complete() const;           ///< every waypoint passed
  std::size_t target() const;            ///< index of the waypoint flown to (route size when complete)
  const ControlUsage& usage() const;

 private:
  /// A leg, from the previous point to waypoint i, resolved in the waypoint's NED frame.
  struct Leg {
    Vec3 r_wp_e = Vec3::Zero();      ///< [m] waypoint, ECEF
    Mat3 C_e_n = Mat3::Identity();   ///< ECEF → NED at the waypoint
    double dir_n = 1.0, dir_e = 0.0; ///< [-] unit leg direction (north, east)
    double length_m = 0.0;           ///< [m] horizontal length
    double cross_course_rad = 0.0;   ///< [rad] course the homing law aims to cross the waypoint on
    double sin_cross = 0.0, cos_cross = 1.0;  ///< [-] its sine and cosine
    double h_from_m = 0.0, h_to_m = 0.0;  ///< [m] heights at the leg's ends
    double airspeed_mps = 0.0;       ///< [m/s]
  };
  /// Where the aircraft is relative to the target waypoint.
  struct Geometry {
    double north_m = 0.0, east_m = 0.0;  ///< [m] aircraft minus waypoint, waypoint NED
    double along_m = 0.0;    ///< [m] along the leg (< 0 before the crossing)
    double lateral_m = 0.0;  ///< [m] right of the leg line
  };
  Geometry geometry(std::size_t i, const Vec3& r_eb_e) const;

  AutopilotConfig cfg_;
  std::vector<Leg> legs_;
  std::vector<WaypointPass> passes_;
  ControlUsage usage_;
  f16::Controls trim_;
  f16::Controls last_;           ///< controls of the previous step (for the rate limits)
  double max_tan_bank_ = 1.0;    ///< [-] tan of the bank limit (max_bank_rad and max_load_factor)
  double max_bank_cmd_rad_ = 0.0;///< [rad] its angle
  double wind_gain_ = 0.0, wind_gain_dt_s_ = -1.0;  ///< wind filter coefficient and the step it is for
  std::size_t target_ = 0;
  bool started_ = false;
  double alpha0_rad_ = 0.0;      ///< [rad] trim angle of attack (first step's air data)
  double sin_gamma0_ = 0.0;      ///< [-] sine of the trim climb angle (first step)
  Vec3 wind_n_mps_ = Vec3::Zero();  ///< [m/s] low-passed wind estimate, NED
  double phi_ref_rad_ = 0.0, phi_ref_rate_rps_ = 0.0;  ///< bank reference model
  double hdot_ff_mps_ = 0.0, hdot_ff_rate_mps2_ = 0.0; ///< climb-rate feedforward filter
  double v_ref_mps_ = 0.0;       ///< [m/s] airspeed reference
  double i_climb_rad_ = 0.0;     ///< [rad] climb-angle integrator
  double i_speed_ = 0.0;         ///< [-] throttle integrator
  double i_beta_rad_ = 0.0;      ///< [rad] rudder integrator of sideslip
  double prev_t_s_ = 0.0, prev_h_m_ = 0.0;
  Geometry prev_;                ///< geometry of the previous step (same target)
  bool prev_valid_ = false;
};

}  // namespace navmc::aircraft
