#pragma once
/// @file autopilot.hpp
/// Waypoint guidance and the autopilot that flies the 6-DOF F-16 (six_dof.hpp) along a route.
///
/// (Helper-owned file: the design notes, gains and their derivation go here.)

#include <cstddef>
#include <vector>

#include "aircraft/f16_model.hpp"
#include "aircraft/six_dof.hpp"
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

/// Tuning and limits of the guidance and the autopilot (helper-owned: gains and limits).
struct AutopilotConfig {
  double max_bank_rad = 45.0 * 3.14159265358979323846 / 180.0;  ///< [rad] bank limit of the heading loop
  double max_load_factor = 2.5;   ///< [g0] normal load factor limit of the altitude and heading loops
  double min_load_factor = 0.0;   ///< [g0]
  /// Throws ConfigError naming `autopilot.<field>`, its value and the rule.
  void validate() const;
};

/// What the controls did over a flight (book control ranges are the saturation limits:
/// throttle 0..1, elevator ±25°, aileron ±21.5°, rudder ±30°).
struct ControlUsage {
  double max_abs_elevator_rad = 0.0, max_abs_aileron_rad = 0.0, max_abs_rudder_rad = 0.0;
  double min_throttle = 1.0, max_throttle = 0.0;
  double max_abs_bank_rad = 0.0;   ///< [rad]
  double max_load_factor = 0.0;    ///< [g0] from the an_g passed to step()
  double min_load_factor = 0.0;    ///< [g0]
  /// Steps at which a command was clipped to its control range (0 = never saturated).
  std::size_t saturated_steps = 0;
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
  /// normal load factor an_g [g0] of the last model evaluation. No heap allocation except
  /// when a waypoint pass is recorded.
  f16::Controls step(double t_s, const RigidBodyState& x, const AirData& air, double an_g, double dt_s);

  const std::vector<WaypointPass>& passes() const;
  bool route_complete() const;           ///< every waypoint passed
  std::size_t target() const;            ///< index of the waypoint flown to (route size when complete)
  const ControlUsage& usage() const;
};

}  // namespace navmc::aircraft
