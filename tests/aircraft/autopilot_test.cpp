// Waypoint guidance and autopilot (models/aircraft/autopilot.hpp) flying the 6-DOF F-16
// through aircraft::fly(): the paper's route in still air, in a steady crosswind, at 25 Hz
// dynamics and in moderate Dryden turbulence; step responses of the altitude, speed and
// course loops from trimmed level flight; validation; no allocation per step.
//
// Every scenario drives the real nonlinear model (no mocks) and prints its figures with the
// prefix "[ figures  ]" so that they can be quoted. The bounds are the (50 m lateral
// and 10 m vertical at each waypoint crossing, no control saturation, bank within its limit)
// or named below with their reason. The turbulence seeds are 1..5, the first five, fixed once
// (not searched for).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "aircraft/autopilot.hpp"
#include "aircraft/flight.hpp"
#include "aircraft/six_dof.hpp"
#include "core/attitude.hpp"
#include "core/error.hpp"
#include "core/time.hpp"
#include "earth/earth.hpp"
#include "allocation_counter.hpp"  // this program counts its heap allocations
#include "test_support.hpp"
#include "core/units.hpp"

namespace navmc::aircraft {
namespace {

constexpr double kPi = std::numbers::pi;

// The acceptance at each waypoint crossing.
constexpr double kLateralTol_m = 50.0;
constexpr double kVerticalTol_m = 10.0;
// Long enough to cross the paper route's last waypoint (19 km at 200 m/s ≈ 96 s) and hold.
constexpr double kPaperFlight_s = 110.0;

Ticks seconds(double s) { return ticks_from_seconds(s, "duration_s"); }

/// The start of the paper route with a route of (north, east, up) offsets [m] from it.
FlightConfig from_paper_start(const std::vector<Vec3>& neu_m, double airspeed_mps = 200.0) {
  FlightConfig c = paper_route();
  c.route.clear();
  for (const Vec3& p : neu_m) {
    Waypoint w;
    w.pos = earth::lla_plus_ned(c.start.pos, Vec3(p.x(), p.y(), -p.z()));
    w.airspeed_mps = airspeed_mps;
    c.route.push_back(w);
  }
  return c;
}

void print_flight(const char* name, const FlightResult& r) {
  for (const WaypointPass& p : r.passes) {
    std::printf("[ figures  ] %s: waypoint %zu at t = %6.2f s: lateral %+7.2f m, vertical %+6.2f m\n", name, p.index,
                p.t_s, p.lateral_m, p.vertical_m);
  }
  const ControlUsage& u = r.usage;
  std::printf(
      "[ figures  ] %s: |elevator| <= %.2f deg, |aileron| <= %.2f deg, |rudder| <= %.2f deg, throttle %.3f..%.3f, "
      "|bank| <= %.2f deg, load factor %.2f..%.2f g, |sideslip| <= %.2f deg, saturated %zu and rate-limited %zu of "
      "%zu steps\n",
      name, u.max_abs_elevator_rad / units::kDeg_rad, u.max_abs_aileron_rad / units::kDeg_rad, u.max_abs_rudder_rad / units::kDeg_rad, u.min_throttle,
      u.max_throttle, u.max_abs_bank_rad / units::kDeg_rad, u.min_load_factor, u.max_load_factor, u.max_abs_sideslip_rad / units::kDeg_rad,
      u.saturated_steps, u.rate_limited_steps, u.steps);
}

/// The acceptance for a flown route: every waypoint passed in order within the
/// bounds, no saturated step, bank within the configured limit.
void expect_route_flown_within_bounds(const FlightConfig& c, const FlightResult& r) {
  EXPECT_TRUE(r.route_complete);
  ASSERT_EQ(r.passes.size(), c.route.size());
  for (std::size_t i = 0; i < r.passes.size(); ++i) {
    EXPECT_EQ(r.passes[i].index, i);
    EXPECT_LT(std::fabs(r.passes[i].lateral_m), kLateralTol_m) << "waypoint " << i;
    EXPECT_LT(std::fabs(r.passes[i].vertical_m), kVerticalTol_m) << "waypoint " << i;
  }
  EXPECT_EQ(r.usage.saturated_steps, 0u);
  EXPECT_LE(r.usage.max_abs_bank_rad, c.autopilot.max_bank_rad);
  EXPECT_LE(r.usage.max_load_factor, c.autopilot.max_load_factor);
  EXPECT_GE(r.usage.min_load_factor, c.autopilot.min_load_factor);
}

// ================================ 1–3. the paper route ================================

TEST(AutopilotPaperRoute, StillAirPassesEveryWaypoint) {
  // GIVEN the paper's route, no wind, no turbulence, 50 Hz dynamics
  const FlightConfig c = paper_route();
  // WHEN it is flown long enough to cross the last waypoint
  const FlightResult r = fly(c, seconds(kPaperFlight_s), 1, 0);
  print_flight("paper route, still air", r);
  // THEN every waypoint is crossed within 50 m / 10 m, no control saturates, bank <= 45 deg
  expect_route_flown_within_bounds(c, r);
}

TEST(AutopilotPaperRoute, SteadyWindFromTheWest15mps) {
  // GIVEN the paper's route in a steady 15 m/s wind from the west (a crosswind for the
  // northbound route; the start is trimmed with the wind-correction angle)
  FlightConfig c = paper_route();
  c.wind.steady_n_mps = Vec3(0.0, 15.0, 0.0);
  // WHEN flown
  const FlightResult r = fly(c, seconds(kPaperFlight_s), 1, 0);
  print_flight("paper route, 15 m/s from the west", r);
  // THEN the same bounds hold
  expect_route_flown_within_bounds(c, r);
}

TEST(AutopilotPaperRoute, SteadyTailwind15mps) {
  // GIVEN a 15 m/s wind from the south: 215 m/s over the ground, so the weave needs ~15 % more
  // lateral acceleration than in still air (the bank limit is reached more often)
  FlightConfig c = paper_route();
  c.wind.steady_n_mps = Vec3(15.0, 0.0, 0.0);
  const FlightResult r = fly(c, seconds(kPaperFlight_s), 1, 0);
  print_flight("paper route, 15 m/s tailwind", r);
  expect_route_flown_within_bounds(c, r);
}

TEST(AutopilotPaperRoute, FiftyHzDynamics) {
  // GIVEN the paper's route with the dynamics (and autopilot) at 50 Hz instead of the default 25 Hz
  FlightConfig c = paper_route();
  c.dynamics_rate_hz = 50.0;
  const FlightResult r = fly(c, seconds(kPaperFlight_s), 1, 0);
  print_flight("paper route, still air, 50 Hz", r);
  // THEN the same bounds hold: the sampled inner loops are designed for it (autopilot.hpp)
  expect_route_flown_within_bounds(c, r);
}

TEST(AutopilotPaperRoute, ModerateTurbulenceFiveSeeds) {
  // GIVEN the paper's route in moderate Dryden turbulence (σ ≈ 2.9 m/s at 10,000 ft)
  FlightConfig c = paper_route();
  c.wind.turbulence.level = DrydenConfig::Level::moderate;
  double worst_lateral = 0.0, worst_vertical = 0.0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    // WHEN flown with each of the five seeds
    const FlightResult r = fly(c, seconds(kPaperFlight_s), seed, 0);
    const std::string name = "paper route, moderate turbulence, seed " + std::to_string(seed);
    print_flight(name.c_str(), r);
    // THEN the route is completed (the requirement) ...
    EXPECT_TRUE(r.route_complete) << "seed " << seed;
    EXPECT_EQ(r.passes.size(), c.route.size()) << "seed " << seed;
    for (const WaypointPass& p : r.passes) {
      worst_lateral = std::max(worst_lateral, std::fabs(p.lateral_m));
      worst_vertical = std::max(worst_vertical, std::fabs(p.vertical_m));
    }
    // ... and, measured, the still-air bounds hold too and nothing saturates (the speed and
    // yaw loops follow the filtered wind, not each gust)
    for (const WaypointPass& p : r.passes) {
      EXPECT_LT(std::fabs(p.lateral_m), kLateralTol_m) << "seed " << seed << " waypoint " << p.index;
      EXPECT_LT(std::fabs(p.vertical_m), kVerticalTol_m) << "seed " << seed << " waypoint " << p.index;
    }
    EXPECT_EQ(r.usage.saturated_steps, 0u) << "seed " << seed;
  }
  std::printf("[ figures  ] moderate turbulence, seeds 1..5: worst |lateral| %.2f m, worst |vertical| %.2f m\n",
              worst_lateral, worst_vertical);
  RecordProperty("turbulence_worst_lateral_m", std::to_string(worst_lateral));
  RecordProperty("turbulence_worst_vertical_m", std::to_string(worst_vertical));
}

// ==================================== 4. step responses ====================================

/// [m] north of the start of each truth sample.
double north_of(const FlightConfig& c, const TruthSample& s) { return earth::ned_offset(c.start.pos, s.pva.pos).x(); }

TEST(AutopilotStepResponse, Climb300mAndLevelOffWithoutOvershoot) {
  // GIVEN trimmed level flight and one waypoint 300 m higher, 6 km ahead: the height profile
  // climbs at 10 m/s (γ ≈ 2.9°) from the start and is level after the crossing
  constexpr double kDh_m = 300.0, kLeg_m = 6000.0;
  const FlightConfig c = from_paper_start({Vec3(kLeg_m, 0.0, kDh_m)});
  const double h0 = c.start.pos.h, h1 = c.route[0].pos.h;
  // WHEN flown for 90 s (crossing at ~30 s, then 60 s of height hold)
  const FlightResult r = fly(c, seconds(90.0), 1, 0);
  print_flight("climb 300 m", r);
  ASSERT_TRUE(r.route_complete);
  const double t_pass = r.passes[0].t_s;
  double worst_track = 0.0, overshoot = -1e9, late_error = 0.0;
  for (const TruthSample& s : r.body) {
    const double t = to_seconds(s.t);
    const double h = s.pva.pos.h;
    if (t < t_pass) {
      const double f = std::clamp(north_of(c, s) / kLeg_m, 0.0, 1.0);
      worst_track = std::max(worst_track, std::fabs(h - (h0 + f * kDh_m)));
    } else {
      overshoot = std::max(overshoot, h - h1);
      if (t >= t_pass + 30.0) late_error = std::max(late_error, std::fabs(h - h1));
    }
  }
  std::printf("[ figures  ] climb 300 m: worst |h - profile| %.2f m while climbing, overshoot %.2f m above the "
              "waypoint after the crossing, |h - h_wp| <= %.3f m from 30 s after it\n",
              worst_track, overshoot, late_error);
  // THEN the profile is tracked (up to the lag of the filtered climb-rate feedforward at the
  // start: 10 m/s × ~1.3 s); the level-off, whose feedforward looks 2 s ahead, rounds the
  // corner (a few metres below the waypoint at the crossing, at most 5 m above it later: the
  // 10 m/s step of the profile's climb rate cannot be followed without some of each) and
  // settles within 0.5 m
  constexpr double kClimbTrackTol_m = 15.0, kOvershootTol_m = 5.0, kSettledTol_m = 0.5;
  EXPECT_LT(std::fabs(r.passes[0].vertical_m), kVerticalTol_m);
  EXPECT_LT(worst_track, kClimbTrackTol_m);
  EXPECT_LT(overshoot, kOvershootTol_m);
  EXPECT_LT(late_error, kSettledTol_m);
  EXPECT_EQ(r.usage.saturated_steps, 0u);
  EXPECT_EQ(r.usage.rate_limited_steps, 0u);
}

TEST(AutopilotStepResponse, SpeedChange200To220mps) {
  // GIVEN trimmed level flight at 200 m/s and a waypoint 30 km ahead at the same height
  // commanding 220 m/s (the reference ramps at max_speed_rate_mps2 = 1 m/s², 20 s)
  const FlightConfig c = from_paper_start({Vec3(30000.0, 0.0, 0.0)}, 220.0);
  // WHEN flown for 70 s
  const FlightResult r = fly(c, seconds(70.0), 1, 0);
  print_flight("speed 200 -> 220 m/s", r);
  double v_max = 0.0, late_error = 0.0, worst_dh = 0.0;
  for (const FlightLogRow& row : r.log) {
    v_max = std::max(v_max, row.vt_mps);
    if (row.t_s >= 45.0) late_error = std::max(late_error, std::fabs(row.vt_mps - 220.0));
  }
  for (const TruthSample& s : r.body) worst_dh = std::max(worst_dh, std::fabs(s.pva.pos.h - c.start.pos.h));
  std::printf("[ figures  ] speed 200 -> 220 m/s: peak %.2f m/s, |V - 220| <= %.3f m/s from 45 s, |dh| <= %.2f m\n",
              v_max, late_error, worst_dh);
  // THEN the speed settles without overshooting by more than 1 m/s, within 0.3 m/s 25 s after
  // the ramp, and the height is held (the thrust change pitches the aircraft)
  constexpr double kOvershootTol_mps = 1.0, kSettledTol_mps = 0.3, kHeightHoldTol_m = 5.0;
  EXPECT_LT(v_max, 220.0 + kOvershootTol_mps);
  EXPECT_LT(late_error, kSettledTol_mps);
  EXPECT_LT(worst_dh, kHeightHoldTol_m);
  EXPECT_EQ(r.usage.saturated_steps, 0u);
}

TEST(AutopilotStepResponse, NinetyDegreeCourseChangeIsCoordinated) {
  // GIVEN trimmed level flight north, a waypoint 2 km ahead and the last one 15 km east of
  // it: a 90° right turn after the first crossing, then homing onto the eastbound line
  const FlightConfig c = from_paper_start({Vec3(2000.0, 0.0, 0.0), Vec3(2000.0, 15000.0, 0.0)});
  // WHEN flown for 130 s (the last crossing is at ~99 s, then its course is held)
  const FlightResult r = fly(c, seconds(130.0), 1, 0);
  print_flight("90 deg course change", r);
  ASSERT_TRUE(r.route_complete);
  const double t_last = r.passes.back().t_s;
  // THEN both waypoints are crossed within the bounds, the course reached at the last one is
  // held within 1° of 90° afterwards, the turn stays within the bank limit, and it is
  // coordinated: |β| < 1° throughout
  double beta_max = 0.0, hold_course_error = 0.0, worst_dh = 0.0, t_reached = -1.0;
  for (const FlightLogRow& row : r.log) beta_max = std::max(beta_max, std::fabs(row.beta_rad));
  constexpr double kCourseTol_rad = 1.0 * units::kDeg_rad, kSideslipTol_rad = 1.0 * units::kDeg_rad, kHeightHoldTol_m = 10.0;
  for (const TruthSample& s : r.body) {
    const double t = to_seconds(s.t);
    const double course_error = std::fabs(std::atan2(s.pva.v_eb_n.y(), s.pva.v_eb_n.x()) - 90.0 * units::kDeg_rad);
    worst_dh = std::max(worst_dh, std::fabs(s.pva.pos.h - c.start.pos.h));
    if (t_reached < 0.0 && course_error < kCourseTol_rad) t_reached = t;
    if (t >= t_last) hold_course_error = std::max(hold_course_error, course_error);
  }
  std::printf("[ figures  ] 90 deg course change: course first within 1 deg of 90 deg at %.1f s, |course - 90 deg| "
              "<= %.3f deg after the last crossing, |beta| <= %.3f deg, |dh| <= %.2f m\n",
              t_reached, hold_course_error / units::kDeg_rad, beta_max / units::kDeg_rad, worst_dh);
  for (const WaypointPass& p : r.passes) EXPECT_LT(std::fabs(p.lateral_m), kLateralTol_m) << "waypoint " << p.index;
  EXPECT_GT(t_reached, 0.0);
  EXPECT_LT(hold_course_error, kCourseTol_rad);
  EXPECT_LT(beta_max, kSideslipTol_rad);
  EXPECT_LE(r.usage.max_abs_bank_rad, c.autopilot.max_bank_rad);
  EXPECT_LT(worst_dh, kHeightHoldTol_m);
  EXPECT_EQ(r.usage.saturated_steps, 0u);
}

// ===================================== 5. validation =====================================

TEST(AutopilotConfigValidation, EachErrorNamesItsField) {
  const AutopilotConfig ok;
  EXPECT_NO_THROW(ok.validate());
  struct Case {
    const char* field;
    std::function<void(AutopilotConfig&)> spoil;
  };
  const double nan = std::nan("");
  const Case cases[] = {
      {"autopilot.max_bank_rad", [](AutopilotConfig& a) { a.max_bank_rad = 0.0; }},
      {"autopilot.max_bank_rad", [](AutopilotConfig& a) { a.max_bank_rad = 90.0 * units::kDeg_rad; }},
      {"autopilot.max_load_factor", [](AutopilotConfig& a) { a.max_load_factor = 0.9; }},
      {"autopilot.min_load_factor", [](AutopilotConfig& a) { a.min_load_factor = 1.5; }},
      {"autopilot.max_bank_rate_rps", [](AutopilotConfig& a) { a.max_bank_rate_rps = -1.0; }},
      {"autopilot.max_roll_rate_rps", [](AutopilotConfig& a) { a.max_roll_rate_rps = 0.0; }},
      {"autopilot.max_pitch_rate_rps", [&](AutopilotConfig& a) { a.max_pitch_rate_rps = nan; }},
      {"autopilot.max_flight_path_rad", [](AutopilotConfig& a) { a.max_flight_path_rad = 1.2; }},
      {"autopilot.max_speed_rate_mps2", [](AutopilotConfig& a) { a.max_speed_rate_mps2 = 0.0; }},
      {"autopilot.elevator_rate_rps", [](AutopilotConfig& a) { a.elevator_rate_rps = 0.0; }},
      {"autopilot.aileron_rate_rps", [](AutopilotConfig& a) { a.aileron_rate_rps = 0.0; }},
      {"autopilot.rudder_rate_rps", [](AutopilotConfig& a) { a.rudder_rate_rps = 0.0; }},
      {"autopilot.wind_filter_time_s", [](AutopilotConfig& a) { a.wind_filter_time_s = 0.0; }},
      {"autopilot.terminal_time_s", [](AutopilotConfig& a) { a.terminal_time_s = -4.0; }},
      {"autopilot.crossing_accel_fraction", [](AutopilotConfig& a) { a.crossing_accel_fraction = 1.5; }},
      {"autopilot.course_gain_rps", [](AutopilotConfig& a) { a.course_gain_rps = 0.0; }},
      {"autopilot.bank_reference_wn_rps", [](AutopilotConfig& a) { a.bank_reference_wn_rps = 0.0; }},
      {"autopilot.climb_filter_wn_rps", [](AutopilotConfig& a) { a.climb_filter_wn_rps = 0.0; }},
      {"autopilot.altitude_gain_rps", [](AutopilotConfig& a) { a.altitude_gain_rps = 0.0; }},
      {"autopilot.climb_angle_gain", [](AutopilotConfig& a) { a.climb_angle_gain = -1.0; }},
      {"autopilot.climb_integral_gain_rps", [](AutopilotConfig& a) { a.climb_integral_gain_rps = 0.0; }},
      {"autopilot.max_climb_integral_rad", [](AutopilotConfig& a) { a.max_climb_integral_rad = 0.0; }},
      {"autopilot.pitch_gain_rps", [](AutopilotConfig& a) { a.pitch_gain_rps = 0.0; }},
      {"autopilot.pitch_rate_gain_s", [](AutopilotConfig& a) { a.pitch_rate_gain_s = 0.0; }},
      {"autopilot.bank_gain_rps", [](AutopilotConfig& a) { a.bank_gain_rps = 0.0; }},
      {"autopilot.roll_rate_gain_s", [](AutopilotConfig& a) { a.roll_rate_gain_s = 0.0; }},
      {"autopilot.yaw_rate_gain_s", [](AutopilotConfig& a) { a.yaw_rate_gain_s = 0.0; }},
      {"autopilot.sideslip_gain", [](AutopilotConfig& a) { a.sideslip_gain = 0.0; }},
      {"autopilot.sideslip_integral_gain_rps", [](AutopilotConfig& a) { a.sideslip_integral_gain_rps = 0.0; }},
      {"autopilot.max_sideslip_integral_rad", [](AutopilotConfig& a) { a.max_sideslip_integral_rad = 0.0; }},
      {"autopilot.speed_gain_pmps", [](AutopilotConfig& a) { a.speed_gain_pmps = 0.0; }},
      {"autopilot.speed_integral_gain_pmps2", [](AutopilotConfig& a) { a.speed_integral_gain_pmps2 = 0.0; }},
      {"autopilot.max_speed_integral", [](AutopilotConfig& a) { a.max_speed_integral = 0.0; }},
      {"autopilot.throttle_per_mps2", [](AutopilotConfig& a) { a.throttle_per_mps2 = 0.0; }},
  };
  for (const Case& k : cases) {
    AutopilotConfig a = ok;
    k.spoil(a);
    const ConfigError e = test::expect_config_error([&] { a.validate(); });
    EXPECT_EQ(e.field(), k.field);
    EXPECT_FALSE(e.rule().empty()) << k.field;
  }
  // A flight validates its autopilot.
  FlightConfig c = paper_route();
  c.autopilot.max_bank_rad = -1.0;
  EXPECT_EQ(test::expect_config_error([&] { c.validate(); }).field(), "autopilot.max_bank_rad");
}

TEST(AutopilotRouteValidation, EachErrorNamesTheWaypointField) {
  const FlightConfig c = paper_route();
  const WindTrim trim = trim_in_wind(c.start, Vec3::Zero(), c.params);
  auto build = [&](std::vector<Waypoint> route) {
    const Autopilot ap(c.autopilot, std::move(route), trim.initial, trim.controls);
  };
  EXPECT_EQ(test::expect_config_error([&] { build({}); }).field(), "route");
  {
    std::vector<Waypoint> r = c.route;
    r[1].pos = r[0].pos;  // zero-length leg
    EXPECT_EQ(test::expect_config_error([&] { build(r); }).field(), "route[1].pos");
  }
  {
    std::vector<Waypoint> r = c.route;
    r[2].airspeed_mps = 0.0;
    EXPECT_EQ(test::expect_config_error([&] { build(r); }).field(), "route[2].airspeed_mps");
  }
  {
    std::vector<Waypoint> r = c.route;
    r[3].pos.h = std::nan("");
    EXPECT_EQ(test::expect_config_error([&] { build(r); }).field(), "route[3].pos.h");
  }
  {
    Autopilot ap(c.autopilot, c.route, trim.initial, trim.controls);
    const AirData air = air_data(trim.initial, AirMotion{});
    EXPECT_EQ(test::expect_config_error([&] { ap.step(0.0, trim.initial, air, 1.0, 0.0); }).field(), "autopilot.dt_s");
  }
  {
    AutopilotConfig a = c.autopilot;
    a.terminal_time_s = 0.0;
    EXPECT_EQ(test::expect_config_error([&] { const Autopilot ap(a, c.route, trim.initial, trim.controls); }).field(),
              "autopilot.terminal_time_s");
  }
}

// ==================================== hot path ====================================

TEST(AutopilotHotPath, StepDoesNotAllocateEvenWhenItRecordsAPass) {
  // GIVEN the autopilot and the 6-DOF step wired by hand over the paper route's first leg
  const FlightConfig c = paper_route();
  const WindTrim trim = trim_in_wind(c.start, Vec3::Zero(), c.params);
  Autopilot ap(c.autopilot, c.route, trim.initial, trim.controls);
  RigidBodyState x = trim.initial;
  SixDofStep st;
  const AirMotion air;
  const double h = 1.0 / c.dynamics_rate_hz;
  double an_g = 1.0;
  // WHEN 20 s are flown (the first waypoint, 2 km ahead, is crossed at ~10 s; the second at ~30 s)
  const long long before = test::allocations();
  const int steps = static_cast<int>(std::lround(20.0 / h));
  for (int k = 0; k < steps; ++k) {
    const f16::Controls u = ap.step(k * h, x, air_data(x, air), an_g, h);
    st.step(x, u, air, c.params, h);
    an_g = st.k1().an_g;
  }
  const long long allocated = test::allocations() - before;
  // THEN the pass was recorded into the storage reserved at construction: no allocation
  EXPECT_EQ(ap.passes().size(), 1u);
  EXPECT_EQ(ap.target(), 1u);
  EXPECT_FALSE(ap.route_complete());
  EXPECT_EQ(allocated, 0);
}

}  // namespace
}  // namespace navmc::aircraft
