#pragma once
/// @file kinematic_trajectory.hpp
/// A kinematic trajectory generator: the true flight of an aircraft over WGS-84 built from
/// a start point and a list of legs, with no aerodynamics. It is a truth source for the
/// inverse INS, so everything that is differentiated downstream is smooth.
///
/// Model (all SI, frames as in models/NOTATION.md):
///  - The flight is described by three scalar profiles of time: speed V(t), flight-path
///    angle gamma(t) (climb positive) and track heading psi(t) (from north, east positive).
///    Each is C^2 in time, so a_eb_n is C^1 and omega_nb_b is continuous:
///     * changes of V and gamma use the quintic smootherstep
///       S(s) = 6 s^5 - 15 s^4 + 10 s^3 (S', S'' vanish at s = 0 and 1);
///     * a turn ramps psi_dot in and out with the same S (psi is C^3 there) and holds a
///       constant rate between the ramps;
///     * a weave uses psi = psi0 + k (sin x - sin(2x)/2), x = 2 pi tau / T,
///       k = A / (3 sqrt(3) / 4): the same as A sin x (1 - cos x) / (3 sqrt(3)/4), peak
///       deviation exactly A at x = 2 pi/3 and -A at 4 pi/3, psi_dot ~ cos x - cos 2x and
///       psi_ddot vanish at x = 0 and 2 pi, so each cycle starts and ends on the base heading
///       with zero rate and zero rate derivative;
///     * a wing rock (a bank oscillation) is defined through its heading rate, since in this
///       coordinated-flight model the bank follows from it (tan mu ~ V psi_dot / g):
///           psi_dot = Omega w(x),  w(x) = (sin x - sin(2x)/2) / (3 sqrt(3) / 4),
///           x = 2 pi tau / T,  Omega = g tan(B) / V  (g = |g_n| and V at the leg's entry),
///       so tan(mu) ~ tan(B) w(x): w peaks at exactly +1 at x = 2 pi/3 and -1 at 4 pi/3 (a
///       bank of +B, then -B), and w, w' and w'' vanish at x = 0 and 2 pi (psi is C^3 there,
///       smoother than the weave's C^2). Its integral
///           psi = psi0 + (Omega / (k w0)) (3/4 - cos x + cos(2x)/4),  k = 3 sqrt(3)/4, w0 = 2 pi/T,
///       returns to psi0 at the end of each cycle; in between the heading is on one side of
///       psi0 only (B > 0: right of it), by at most 2 Omega / (k w0) = 4 Omega T / (3 sqrt(3) pi)
///       at x = pi, with a mean offset over the cycle of (3/4) Omega / (k w0) =
///       Omega T / (2 sqrt(3) pi) (for B = 20 deg, T = 10 s at 200 m/s: peak 2.50 deg, mean
///       0.94 deg, so the track drifts ~3.3 m/s to the side of the first bank). A waveform with
///       a zero mean offset needs either a bank whose two peaks differ (the weave's rate,
///       cos x - cos 2x, banks 0.56 B one way and B the other) or three harmonics and several
///       bank reversals per cycle; a wing rock is a symmetric +-B oscillation, so the offset is
///       kept and documented. The realized peak bank differs from B by the Coriolis and
///       transport share of the specific force (< 3e-3 rad at 200 m/s) and by any speed or
///       gamma change the same leg makes (Omega is fixed at the entry).
///    Every leg starts and ends with psi_dot = psi_ddot = 0, and V, gamma are constant
///    outside their transitions, so the profiles are C^2 across leg boundaries too.
///  - Velocity: v_eb_n = V [cos g cos psi, cos g sin psi, -sin g].
///  - Position: dlat/dt = v_N/(R_N+h), dlon/dt = v_E/((R_E+h) cos lat), dh/dt = -v_D
///    (Groves 2nd ed. eq. 5.56), integrated by classical RK4 with substeps of at most
///    `integration_step_s` and compensated (Kahan) accumulation of the increments, so that
///    rounding does not grow with the number of steps.
///  - Attitude: coordinated flight, zero sideslip. With the specific force
///    f_n = a_eb_n + (2 omega_ie_n + omega_en_n) x v_eb_n - g_n   (Groves eq. 5.54 rearranged)
///    the wind frame is x_w = v/|v|, z_w = -(part of f perpendicular to v)/|.| (lift is
///    along -z), y_w = z_w x x_w; body x is x_w pitched up by alpha about y_w = y_b. Written
///    as rotations: C_b_n = Rz(psi) Ry(gamma) Rx(mu) Ry(alpha), where the aerodynamic bank
///    mu = atan2(f . y0, -f . z0) with y0 = [-sin psi, cos psi, 0] (wings-level right wing)
///    and z0 = [sin g cos psi, sin g sin psi, cos g]. An accelerometer at the body therefore
///    senses no lateral specific force, and in a steady level turn tan(mu) = V psi_dot / g
///    up to the Coriolis and transport terms (|2 omega_ie x v| <= 3e-3 g at 200 m/s).
///  - Derivatives are analytic: a_eb_n and its rate from the profile derivatives (V', V'',
///    gamma', ..., psi''); mu_dot from d/dt of atan2, where the rate of the
///    Coriolis/transport/gravity part of f is a central difference along the trajectory
///    tangent (p_dot, a_eb_n) with a 10 ms step. That difference is exact for the quadratic
///    dependence on velocity; its error from the position dependence of gravity and Earth
///    rates is below 1e-12 m/s^3, i.e. < 1e-12 rad/s in omega_nb_b (10 ms and 100 ms steps
///    differ by 4e-14 rad/s on closure_2g). Then
///    omega_nb_b = Ry(alpha)^T [mu_dot - psi_dot sin g,
///                              g_dot cos mu + psi_dot sin mu cos g,
///                              -g_dot sin mu + psi_dot cos mu cos g]   (3-2-1 Euler rates).
///
/// Legs (HeadingManeuver):
///  - hold: constant heading for duration_s (> 0).
///  - turn: heading_change_rad (signed, > 0 = right, clockwise seen from above) at the steady
///    rate turn_rate_rps, or at the steady rate of bank_rad in a level coordinated turn,
///    psi_dot = g tan(bank) / V with g = |g_n| at the leg's entry position and V the entry
///    speed (exactly one of the two is given; both are magnitudes, the direction is the sign
///    of heading_change_rad). The rate ramps in over ramp_s, holds, and ramps out over ramp_s.
///    Each ramp turns through rate * ramp_s / 2, so the turn lasts
///        T_turn = |heading_change_rad| / rate + ramp_s,
///    and needs |heading_change_rad| / rate >= ramp_s (else legs[i].ramp_s is rejected).
///    duration_s = 0 makes the leg exactly T_turn long (rounded up to the next ns); a
///    positive duration_s must be >= T_turn and the heading is held after the turn.
///  - weave: an S-weave about the entry heading, weave_amplitude_rad peak deviation (> 0
///    swings right first, < 0 left first) and period weave_period_s; duration_s must be a
///    whole number of periods, so the leg ends on its base heading.
///  - wing_rock: a bank oscillation about the entry heading of peak bank wing_rock_bank_rad
///    (B, > 0 banks right first, < 0 left first; 0 < |B| < max_bank_rad) and period
///    wing_rock_period_s (T); duration_s must be a whole number of periods, so the leg ends on
///    its base heading, wings level, with zero roll rate.
///  - Any leg may also change gamma and/or speed: the optional target gamma_rad / speed_mps
///    is reached by a smootherstep lasting gamma_ramp_s / speed_ramp_s from the start of the
///    leg (0 = over the whole leg), then held.
///
/// Feasibility (constructor): validate() checks each field on its own; the constructor then
/// builds the legs in order and scans the flight every check_step_s (and at every leg end)
/// for bank beyond max_bank_rad, normal load factor n = |f_perp|/|g_n| above
/// max_load_factor or below min_load_factor (the bank is undefined near 0 g), and latitude
/// beyond max_abs_lat_rad. The ConfigError names the leg field that causes the violation
/// (e.g. "legs[3].turn_rate_rps"), prints that field's value and states the realized figure.
/// Speed and gamma need no scan: smootherstep transitions are monotone, so their targets
/// bound them.

#include <numbers>
#include <optional>
#include <vector>

#include "aircraft/truth.hpp"
#include "core/time.hpp"
#include "core/types.hpp"
#include "earth/earth.hpp"
#include "core/units.hpp"

namespace navmc::aircraft {

using units::kDeg_rad;  ///< [rad] one degree (core/units.hpp)

enum class HeadingManeuver { hold, turn, weave, wing_rock };

/// One leg of the flight. Fields not used by the leg's maneuver must keep their defaults.
struct Leg {
  double duration_s = 0.0;  ///< [s] > 0; a turn may give 0 = exactly the turn's own length
  HeadingManeuver heading = HeadingManeuver::hold;

  // turn
  double heading_change_rad = 0.0;         ///< [rad] turn: signed, > 0 turns right
  std::optional<double> turn_rate_rps{};   ///< [rad/s] turn: steady rate magnitude (or bank_rad)
  std::optional<double> bank_rad{};        ///< [rad] turn: steady level-turn bank magnitude
  double ramp_s = 3.0;                     ///< [s] turn: roll-in and roll-out time, > 0

  // weave
  double weave_amplitude_rad = 0.0;  ///< [rad] weave: peak heading deviation, > 0 right first
  double weave_period_s = 0.0;       ///< [s] weave: one left-right cycle

  // wing rock
  double wing_rock_bank_rad = 0.0;   ///< [rad] wing_rock: peak bank B, > 0 banks right first
  double wing_rock_period_s = 0.0;   ///< [s] wing_rock: one right-left bank cycle

  // vertical and speed
  std::optional<double> gamma_rad{}; ///< [rad] target flight-path angle, climb positive
  double gamma_ramp_s = 0.0;         ///< [s] length of the gamma transition, 0 = whole leg
  std::optional<double> speed_mps{}; ///< [m/s] target speed
  double speed_ramp_s = 0.0;         ///< [s] length of the speed transition, 0 = whole leg
};

struct KinematicStart {
  earth::Lla pos;              ///< [rad, rad, m] geodetic start position
  double heading_rad = 0.0;    ///< [rad] track heading from north, east positive
  double speed_mps = 200.0;    ///< [m/s] speed relative to the Earth
  double gamma_rad = 0.0;      ///< [rad] flight-path angle, climb positive
};

struct KinematicTrajectoryConfig {
  KinematicStart start;
  std::vector<Leg> legs;

  /// [rad] constant angle of attack: body x above the velocity, in the symmetry plane.
  /// 3 deg, a typical jet cruise value at 200 m/s; constant because the model has no
  /// aerodynamics (it only offsets body pitch from the velocity).
  double alpha_rad = 3.0 * kDeg_rad;
  double max_bank_rad = 80.0 * kDeg_rad;   ///< [rad] limit on |mu|, in (0, pi/2)
  double max_load_factor = 9.0;            ///< [-] limit on n = |f_perp| / |g_n| (fighter)
  double min_load_factor = 0.2;            ///< [-] below this the bank is ill defined
  double min_speed_mps = 30.0;             ///< [m/s] slowest allowed speed (and > 0)
  double max_abs_gamma_rad = 60.0 * kDeg_rad;  ///< [rad] limit on |gamma|, in (0, pi/2)
  double max_abs_lat_rad = 89.0 * kDeg_rad;    ///< [rad] keeps dlon/dt = v_E/((R_E+h)cos lat) finite
  double integration_step_s = 0.01;  ///< [s] largest RK4 position substep, in (0, 1]
  double check_step_s = 0.01;        ///< [s] feasibility scan spacing, in (0, 1]

  /// Checks each field on its own (finite, signs, limits, the maneuver's own fields, weave and
  /// wing rock whole periods, ramps within a given duration). Throws ConfigError naming the field
  /// (e.g. "legs[2].bank_rad"), its value and the rule.
  void validate() const;
};

/// Extremes found by the constructor's feasibility scan (every check_step_s).
struct FlightEnvelope {
  double max_abs_bank_rad = 0.0;  ///< [rad]
  double max_load_factor = 0.0;   ///< [-] normal load factor |f_perp| / |g_n|
  double min_load_factor = 0.0;   ///< [-]
  double min_speed_mps = 0.0;     ///< [m/s]
  double max_speed_mps = 0.0;     ///< [m/s]
  double max_abs_gamma_rad = 0.0; ///< [rad]
};

class KinematicTrajectory {
 public:
  /// Validates the configuration and the flight's feasibility (see the file notes).
  explicit KinematicTrajectory(KinematicTrajectoryConfig cfg);

  /// [ns] total length of the flight, the sum of the leg lengths.
  Ticks duration() const { return leg_start_.back(); }

  /// Samples at t = 0, period, 2 period, ..., duration. The period must be positive and
  /// divide duration() exactly, else ConfigError("period_ns"). Positions are integrated
  /// from the start with ceil(period / integration_step_s) RK4 substeps per period.
  std::vector<TruthSample> sample(Ticks period) const;

  /// [ns] start time of each leg, then duration() (size legs + 1).
  const std::vector<Ticks>& leg_starts() const { return leg_start_; }
  const KinematicTrajectoryConfig& config() const { return cfg_; }
  const FlightEnvelope& envelope() const { return envelope_; }

 private:
  /// A leg resolved to concrete profile parameters.
  struct Segment {
    double t0_s = 0.0;                ///< [s] start of the leg
    HeadingManeuver heading = HeadingManeuver::hold;
    double psi0_rad = 0.0;            ///< [rad] heading at the leg start (unwrapped)
    double turn_rate_rps = 0.0;       ///< [rad/s] signed steady rate
    double ramp_s = 0.0;              ///< [s]
    double turn_s = 0.0;              ///< [s] T_turn
    double heading_change_rad = 0.0;  ///< [rad]
    double weave_k_rad = 0.0;         ///< [rad] A / (3 sqrt 3 / 4)
    double weave_w_rps = 0.0;         ///< [rad/s] 2 pi / T
    double wing_rock_rate_rps = 0.0;  ///< [rad/s] wing rock: Omega / (3 sqrt 3 / 4), signed
    double wing_rock_w_rps = 0.0;     ///< [rad/s] wing rock: 2 pi / T
    double speed0_mps = 0.0;    ///< [m/s] speed at the leg start
    double dspeed_mps = 0.0;    ///< [m/s] change over the transition
    double speed_ramp_s = 0.0;  ///< [s] transition length
    double gamma0_rad = 0.0;    ///< [rad] gamma at the leg start
    double dgamma_rad = 0.0;    ///< [rad] change over the transition
    double gamma_ramp_s = 0.0;  ///< [s] transition length
  };

  /// V, gamma, psi and their first two time derivatives.
  struct Profile {
    double V = 0, V_d = 0, V_dd = 0;          ///< [m/s], [m/s^2], [m/s^3]
    double g = 0, g_d = 0, g_dd = 0;          ///< [rad], [rad/s], [rad/s^2]
    double psi = 0, psi_d = 0, psi_dd = 0;    ///< [rad], [rad/s], [rad/s^2]
  };

  /// The full state at a time and position, with the scan's figures.
  struct State {
    Vec3 v_eb_n;      ///< [m/s]
    Vec3 a_eb_n;      ///< [m/s^2]
    Vec3 omega_nb_b;  ///< [rad/s]
    Quat q_b_n;       ///< [-] body -> NED
    double bank_rad = 0.0;     ///< [rad] aerodynamic bank mu
    double load_factor = 0.0;  ///< [-] |f_perp| / |g_n|
  };

  Profile profile(double t_s) const;
  State state(double t_s, const earth::Lla& pos) const;
  /// One RK4 step of the position over [t_s, t_s + h_s], with Kahan compensation `comp`.
  void rk4_step(double t_s, double h_s, earth::Lla& pos, Vec3& comp) const;

  KinematicTrajectoryConfig cfg_;
  std::vector<Segment> seg_;
  std::vector<Ticks> leg_start_;
  FlightEnvelope envelope_;
};

/// The paper's §2.6 case, an approximation of its Fig. 11: the paper gives only "Seoul,
/// 10,000 ft, climb gently, left/right, north, 100 s". Here: start at Seoul (37.5665 N,
/// 126.9780 E), 3048 m, heading north at 200 m/s, level; 10 s easing into a 1.5 deg
/// climb, 80 s of S-weave (two 40 s cycles, +-10 deg heading, left first; peak bank ~41 deg)
/// while climbing, 10 s levelling off. Exactly 100 s; climbs ~470 m, flies ~20 km north and
/// ends heading north (load factor 0.90..1.32).
KinematicTrajectoryConfig paper_weave_north();

/// Transfer-alignment presets (issue 18): three 300 s flights from the paper's start (Seoul,
/// 37.5665 N, 126.9780 E, 3048 m, heading north at 200 m/s, level, as paper_weave_north), for
/// comparing how a velocity-matching transfer alignment makes heading observable. They differ
/// only in the horizontal acceleration they give; all stay level at 200 m/s. The envelopes
/// are those of the constructor's scan (tests/aircraft/kinematic_trajectory_test.cpp prints
/// them).
///
/// Straight and level: one 300 s hold leg, north; 60.0 km. No horizontal acceleration (bank
/// -0.10..-0.11 deg, what balances the Coriolis side force; load factor 1.00): heading is
/// unobservable to velocity matching.
KinematicTrajectoryConfig alignment_straight();

/// Wing rock: 10 s north, then 27 cycles of wing rock of +-20 deg bank with a 10 s period
/// (right first; 270 s, to 280 s), then 20 s north (the 6-DOF alignment_wing_rock_route()
/// rocks over the same window, flight.hpp). Bank -20.11..+19.92 deg (the Coriolis share), roll
/// rate up to 20.2 deg/s (at the reversals), load factor 1.00..1.06, lateral acceleration up
/// to 3.56 m/s^2 each way; the heading swings between north and 2.50 deg right (mean 0.94 deg
/// right, see the wing rock notes above) and ends north, 881 m east of the straight track.
KinematicTrajectoryConfig alignment_wing_rock();

/// S-turns: 20 s north, then level coordinated turns at 30 deg bank (3 s roll-in and
/// roll-out) through +45, -90, +90, -90, +45 deg of heading, each in a leg of 32, 60, 60, 60,
/// 32 s (the turns take 30.8 and 58.6 s; the rest of each leg holds the new heading), then
/// 36 s north: the heading swings between 45 deg right and 45 deg left of north and ends
/// north, 54.5 km north and 42 m west of the start. Bank -30.15..+29.96 deg, roll rate up to
/// 19.3 deg/s, load factor 1.00..1.16, lateral acceleration up to 5.65 m/s^2 each way,
/// sustained for 52.6 s in each 90 deg turn (24.8 s in the 45 deg ones). (A weave of +-45 deg would bank 0.56 times as far
/// one way as the other, and at a 120 s period already 52 deg: the turns are the cleaner
/// S-turn.)
KinematicTrajectoryConfig alignment_s_turns();

/// The closure-test flight, exactly 100 s from 45 N 7 E, 1000 m, heading north at 200 m/s:
/// 10 s accelerating to 240 m/s while easing into a 5 deg climb; 10 s levelling off;
/// a 90 deg right turn at 60 deg bank (load factor 2) and a 90 deg left turn at 60 deg bank,
/// 27 s each (3 s roll-in/out); 26 s decelerating to 210 m/s over 15 s.
KinematicTrajectoryConfig closure_2g();

}  // namespace navmc::aircraft
