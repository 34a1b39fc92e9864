#pragma once
/// @file flight.hpp
/// One flight of the 6-DOF F-16: trim (still air, then in the steady wind), waypoint guidance
/// and autopilot, steady wind plus Dryden turbulence, integrated with RK4 at the dynamics
/// rate, and the truth of the centre of gravity at the truth rate by the RK4 dense output
/// (six_dof.hpp) — the paper's §2.5 simulator.
///
/// Order of a dynamics step k (t_k = k h, h = 1 / dynamics_rate_hz):
///  1. the gust of step k: DrydenTurbulence::step(V_T at t_k, h_agl at t_k) → linear gusts in
///     NED (through the body attitude at t_k, gust_to_body and C_b_n) and rotary gusts in body
///     axes; w_n = steady wind + linear gust; both are held over the step;
///  2. the air data at t_k in that air, and the autopilot's controls, held over the step;
///  3. integration_substeps RK4 steps of the 6-DOF equations over [t_k, t_k+1); the truth
///     samples in it come from their dense output (truth_rate_hz must be a whole multiple of
///     dynamics_rate_hz × integration_substeps).
/// The turbulence stream is (seed, run, wind, instance 0): a flight is a pure function of the
/// configuration, the seed and the run.
///
/// Trim (the paper's order): first the book trim in still air (f16::trim) at the start's
/// airspeed, height and flight-path angle (relative to the air), wings level, on the book's
/// flat Earth; then, from it, the steady state in the wind on the WGS-84 model, by the same
/// bounded least squares (f16::trim_least_squares) over the same unknowns and constraints:
///  - the candidate state of each iterate is wings level with θ from the air-relative flight-path
///    angle, the heading turned by the wind-correction angle so that the ground track is the
///    start's course (sin WCA = −w_cross / V_h, V_h the horizontal air speed), the
///    Earth-relative velocity the air velocity plus the wind, and the body at rest in the local
///    level frame (ω_ib_b = C_n_b (ω_ie_n + ω_en_n));
///  - the residuals are its 6-DOF rates with the book's weights: V_T', α', β' of the motion
///    relative to the air and ω_ib_b'.
/// The still-air trim leaves on the WGS-84 model the Coriolis and transport accelerations
/// (≈ 2 ω_ie V ≈ 0.02 m/s² at 200 m/s, a cost of ~1e-6, reported as still_air_residual); the
/// second stage balances them with a little sideslip, rudder and trim change, to a cost below
/// 1e-20, or throws f16::TrimError.

#include <array>
#include <cstdint>
#include <vector>

#include "aircraft/autopilot.hpp"
#include "aircraft/dryden.hpp"
#include "aircraft/f16_trim.hpp"
#include "aircraft/six_dof.hpp"
#include "aircraft/truth.hpp"
#include "core/time.hpp"

namespace navmc::aircraft {

struct FlightStart {
  earth::Lla pos;               ///< [rad, rad, m] geodetic start of the CG
  double course_rad = 0.0;      ///< [rad] ground track from north, east positive
  double airspeed_mps = 200.0;  ///< [m/s] true airspeed
  double gamma_rad = 0.0;       ///< [rad] air-relative flight-path angle, climb positive
};

struct WindConfig {
  Vec3 steady_n_mps = Vec3::Zero();  ///< [m/s] air velocity relative to the Earth, NED (a wind from the west is [0, +w, 0])
  DrydenConfig turbulence;           ///< level off = no turbulence
  double ground_height_m = 0.0;      ///< [m] terrain height above the ellipsoid (h_agl = h − this)
};

struct FlightConfig {
  FlightStart start;
  std::vector<Waypoint> route;
  WindConfig wind;
  f16::Params params;              ///< book mass properties and xcg (0.35)
  AutopilotConfig autopilot;
  double dynamics_rate_hz = 25.0;  ///< [Hz] rate of the autopilot and the gusts, a divisor of truth_rate_hz
  /// RK4 steps per dynamics step, in [1, 16], dividing truth_rate_hz / dynamics_rate_hz: the
  /// controls and the air are held over all of them (1 = one RK4 step per autopilot step).
  int integration_substeps = 1;
  double truth_rate_hz = 100.0;    ///< [Hz] truth (IMU) sample rate

  /// Throws ConfigError naming the field (`start.airspeed_mps`, `route[2].pos`, `dynamics_rate_hz`, ...).
  void validate() const;
};

/// The two trims of the paper's order.
struct WindTrim {
  f16::TrimResult still_air;       ///< the book trim at the start (no wind, flat Earth)
  RigidBodyState initial;          ///< the steady state in the wind on the WGS-84 model, at the start
  f16::Controls controls;          ///< its controls
  double alpha_rad = 0.0;          ///< [rad] its angle of attack
  double beta_rad = 0.0;           ///< [rad] its sideslip (balancing the Coriolis side force)
  double theta_rad = 0.0;          ///< [rad] its pitch angle
  double heading_rad = 0.0;        ///< [rad] body heading (course + wind-correction angle − the air track's offset)
  double wind_correction_rad = 0.0;///< [rad]
  double ground_speed_mps = 0.0;   ///< [m/s]
  /// [-] book-weighted cost (f16_trim.hpp) of the 6-DOF rates of `initial` in the steady wind:
  /// V_T', α', β' from the air-relative motion, p', q', r' as ω_ib_b'.
  double residual = 0.0;
  /// [-] the same cost of the still-air trim's controls and angles in the wind on WGS-84
  /// (what the second stage removes).
  double still_air_residual = 0.0;
  int iterations = 0;              ///< iterations of the second stage
};

/// The steady state at `start` in the steady wind (see the file notes). Throws f16::TrimError
/// for an untrimmable start, ConfigError for a bad field.
WindTrim trim_in_wind(const FlightStart& start, const Vec3& wind_n, const f16::Params& params);

/// One row of the dynamics-rate log (at t_k, before the step).
struct FlightLogRow {
  double t_s = 0.0;
  f16::Controls controls;
  double vt_mps = 0.0, alpha_rad = 0.0, beta_rad = 0.0, an_g = 0.0;
  Vec3 euler_rad = Vec3::Zero();   ///< [rad] roll, pitch, yaw
  Vec3 gust_n_mps = Vec3::Zero();  ///< [m/s] the linear gust, NED
};

struct FlightResult {
  WindTrim trim;
  std::vector<TruthSample> body;         ///< the CG at the truth rate, k = 0 … N
  /// [m/s] vertical gust (body z) at each truth sample, the vibration input, N + 1: the
  /// gusts of the dynamics steps joined linearly.
  std::vector<double> w_gust_mps;
  /// The vertical gust's normalised forming-filter states (DrydenTurbulence::w_state()) at
  /// each truth sample, N + 1, joined linearly like w_gust_mps.
  std::vector<std::array<double, 2>> w_gust_state;
  std::vector<FlightLogRow> log;         ///< one row per dynamics step
  std::vector<WaypointPass> passes;
  ControlUsage usage;
  bool route_complete = false;
};

/// Flies `duration` (a whole number of dynamics steps, > 0). Throws ConfigError (bad
/// configuration), f16::TrimError (untrimmable start) or ModelError-like std::runtime_error
/// naming the time if the flight leaves the model's domain (V_T ≤ 0, non-finite state).
FlightResult fly(const FlightConfig& cfg, Ticks duration, std::uint64_t seed, std::uint64_t run);

struct FlyOptions {
  bool keep_log = true;  ///< fill FlightResult::log (a campaign run does not need it)
};
/// The same into `out`, whose vectors keep their capacity (a caller flying many runs reuses
/// one FlightResult and allocates nothing after the first).
void fly_into(const FlightConfig& cfg, Ticks duration, std::uint64_t seed, std::uint64_t run, FlightResult& out,
              const FlyOptions& options = {});

/// The paper's §2.6 route (Seoul, 10,000 ft, gentle climb, left/right weave, north): the start
/// and the waypoints (see flight.cpp for the numbers and their reading of the paper's Fig. 11).
FlightConfig paper_route();

/// Transfer-alignment routes (issue 18): the kinematic alignment presets
/// (kinematic_trajectory.hpp) as routes for the autopilot, each from paper_route()'s start
/// (Seoul, 3048 m, course north, trimmed level at 200 m/s) and flown for 300 s at 3048 m and
/// 200 m/s (a campaign gives scenario.duration_s = 300; the 6-DOF default is the paper's 100 s).
/// See flight.cpp for the waypoints and tests/aircraft/autopilot_test.cpp for the flown figures.
///
/// Straight north: waypoints 20, 40 and 59 km north (the last passed at ~295 s), then the course
/// is held.
FlightConfig alignment_straight_route();

/// One waypoint 1.5 km north (crossed at ~7.5 s), then the course held north, with the
/// autopilot's wing rock (AutopilotConfig::wing_rock) of +-20 deg, 10 s period, right first,
/// from 10 s to 280 s: the kinematic alignment_wing_rock's bank history superimposed on the
/// guidance's, with the smooth turn over its first and last two periods that keeps its mean
/// course on the line (autopilot.hpp); flown, it banks 19.2-19.9 deg each way. No crossing
/// falls inside the manoeuvre (near one the homing law's gains grow as 1 / t_go and 1 / t_go^2
/// and bend the oscillation).
FlightConfig alignment_wing_rock_route();

/// S-turns: the kinematic alignment_s_turns' track at the middle of each of its turns:
/// waypoints 4 km north, then alternately 4.74 km east and back on the start's meridian at
/// 14.91, 25.54, 36.18 and 47.11 km north, then 53.5 km north (passed at ~292 s). The homing
/// law crosses each turn point heading north and flies an S of +-38 deg of course at up to
/// 39 deg of bank (the kinematic one: +-45 deg at 30 deg).
FlightConfig alignment_s_turns_route();

}  // namespace navmc::aircraft
