// Waypoint guidance and autopilot (models/aircraft/autopilot.hpp) flying the 6-DOF F-16
// through aircraft::fly(): the paper's route in still air, in a steady crosswind, at 25 Hz
// dynamics and in moderate Dryden turbulence; step responses of the altitude, speed and
// course loops from trimmed level flight; the transfer-alignment routes (straight, wing rock,
// S-turns) and the wing rock leaving the other routes bit for bit; validation; no allocation
// per step.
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

// ============================== 4b. transfer-alignment routes ==============================

constexpr double kAlignmentFlight_s = 300.0;  // the alignment presets' length (flight.hpp)

/// [rad] course of a truth sample (ground track from north).
double course_of(const TruthSample& s) { return std::atan2(s.pva.v_eb_n.y(), s.pva.v_eb_n.x()); }

TEST(AutopilotAlignment, StraightRouteFliesNorthWingsLevel) {
  // GIVEN the straight alignment route in still air
  const FlightConfig c = alignment_straight_route();
  // WHEN flown for its 300 s
  const FlightResult r = fly(c, seconds(kAlignmentFlight_s), 1, 0);
  print_flight("alignment straight", r);
  // THEN every waypoint is passed (the last at ~295 s) within the bounds
  expect_route_flown_within_bounds(c, r);
  // AND the flight stays straight: course within 0.2 deg of north, bank within 1 deg (the
  // start's trim settling on WGS-84), cross-track within 20 m
  double worst_course = 0.0, worst_east = 0.0;
  for (const TruthSample& s : r.body) {
    worst_course = std::max(worst_course, std::fabs(course_of(s)));
    worst_east = std::max(worst_east, std::fabs(earth::ned_offset(c.start.pos, s.pva.pos).y()));
  }
  std::printf("[ figures  ] alignment straight: |course| <= %.3f deg, |east| <= %.2f m\n",
              worst_course / units::kDeg_rad, worst_east);
  EXPECT_LT(worst_course, 0.2 * units::kDeg_rad);
  EXPECT_LT(r.usage.max_abs_bank_rad, 1.0 * units::kDeg_rad);
  EXPECT_LT(worst_east, 20.0);
}

TEST(AutopilotAlignment, WingRockBanksNearTheCommandedAmplitudeAndHoldsTheCourse) {
  // GIVEN the wing rock alignment route: +-20 deg, 10 s period, right first, 10 s to 280 s,
  // holding the course north after a waypoint 1.5 km ahead
  const FlightConfig c = alignment_wing_rock_route();
  const WingRockConfig& rock = c.autopilot.wing_rock;
  ASSERT_EQ(rock.bank_rad, 20.0 * units::kDeg_rad);
  // WHEN flown for 300 s
  const FlightResult r = fly(c, seconds(kAlignmentFlight_s), 1, 0);
  print_flight("alignment wing rock", r);
  // THEN the route completes within the bounds
  expect_route_flown_within_bounds(c, r);
  // AND each cycle banks right then left, its peaks within 5 % of the commanded 20 deg (the
  // roll loop's response at the 10 s period, autopilot.hpp); in the first and last two cycles
  // the turn that takes out (puts back) the mean course offset adds its bank, at most
  // atan((3/4) tan B / (k w0) · (15/8) / T_r) = 1.8 deg (T_r = 2 periods, k = 3 sqrt 3 / 4)
  constexpr double kPeakBankRelTol = 0.05;
  const double w0 = 2.0 * kPi / rock.period_s, k_peak = 3.0 * std::sqrt(3.0) / 4.0, ramp_s = 2.0 * rock.period_s;
  const double ramp_bank = std::atan(0.75 * std::tan(rock.bank_rad) / (k_peak * w0) * (15.0 / 8.0) / ramp_s);
  const int cycles = static_cast<int>(std::lround((rock.end_s - rock.start_s) / rock.period_s));
  double lo_right = 1e9, hi_right = 0.0, lo_left = 1e9, hi_left = 0.0;
  for (int k = 0; k < cycles; ++k) {
    const bool in_ramp = k < 2 || k >= cycles - 2;
    const double tol = kPeakBankRelTol * rock.bank_rad + (in_ramp ? ramp_bank : 0.0);
    const double c0 = rock.start_s + k * rock.period_s, c1 = c0 + rock.period_s;
    double right = -1.0, left = 1.0, t_right = 0.0, t_left = 0.0;
    for (const FlightLogRow& row : r.log) {
      if (row.t_s < c0 || row.t_s >= c1) continue;
      if (row.euler_rad.x() > right) right = row.euler_rad.x(), t_right = row.t_s;
      if (row.euler_rad.x() < left) left = row.euler_rad.x(), t_left = row.t_s;
    }
    EXPECT_NEAR(right, rock.bank_rad, tol) << "cycle " << k;
    EXPECT_NEAR(-left, rock.bank_rad, tol) << "cycle " << k;
    EXPECT_LT(t_right, t_left) << "cycle " << k;
    if (!in_ramp) {
      lo_right = std::min(lo_right, right), hi_right = std::max(hi_right, right);
      lo_left = std::min(lo_left, -left), hi_left = std::max(hi_left, -left);
    }
  }
  // AND the guidance holds the course on average: the mean course over the wing rock within
  // 0.2 deg of north (the wing rock alone would leave 0.94 deg right, kinematic_trajectory.hpp),
  // the track within 200 m of the line (the 0.94 deg would drift 880 m); wings level within
  // 1 deg from 5 s after it ends
  double course_sum = 0.0, worst_east = 0.0, late_bank = 0.0;
  int n = 0;
  for (const TruthSample& s : r.body) {
    const double t = to_seconds(s.t);
    if (t >= rock.start_s && t < rock.end_s) course_sum += course_of(s), ++n;
    worst_east = std::max(worst_east, std::fabs(earth::ned_offset(c.start.pos, s.pva.pos).y()));
  }
  for (const FlightLogRow& row : r.log) {
    if (row.t_s >= rock.end_s + 5.0) late_bank = std::max(late_bank, std::fabs(row.euler_rad.x()));
  }
  const double mean_course = course_sum / n;
  // AND the aileron never steps: its largest change per step at the wing rock's start and end
  // is no larger than in the middle of the manoeuvre (a step there would stand out)
  const auto max_aileron_step = [&](double t0, double t1) {
    double m = 0.0;
    for (std::size_t k = 1; k < r.log.size(); ++k) {
      if (r.log[k].t_s < t0 || r.log[k].t_s > t1) continue;
      m = std::max(m, std::fabs(r.log[k].controls.aileron_rad - r.log[k - 1].controls.aileron_rad));
    }
    return m;
  };
  const double edge_step = std::max(max_aileron_step(rock.start_s - 0.5, rock.start_s + 0.5),
                                    max_aileron_step(rock.end_s - 0.5, rock.end_s + 0.5));
  const double mid_step = max_aileron_step(100.0, 200.0);
  std::printf("[ figures  ] alignment wing rock: right peaks %.2f..%.2f deg, left peaks %.2f..%.2f deg over the %d "
              "cycles outside the ramps (bias bank <= %.2f deg in them); mean course %+.3f deg; |east| <= %.1f m; |bank| <= %.2f deg from 5 s after; aileron "
              "step <= %.4f deg at the ends, %.4f deg mid-manoeuvre\n",
              lo_right / units::kDeg_rad, hi_right / units::kDeg_rad, lo_left / units::kDeg_rad,
              hi_left / units::kDeg_rad, cycles - 4, ramp_bank / units::kDeg_rad, mean_course / units::kDeg_rad, worst_east, late_bank / units::kDeg_rad,
              edge_step / units::kDeg_rad, mid_step / units::kDeg_rad);
  EXPECT_LT(std::fabs(mean_course), 0.2 * units::kDeg_rad);
  EXPECT_LT(worst_east, 200.0);
  EXPECT_LT(late_bank, 1.0 * units::kDeg_rad);
  EXPECT_LE(edge_step, mid_step);
  EXPECT_EQ(r.usage.rate_limited_steps, 0u);
}

TEST(AutopilotAlignment, STurnsSwingTheCourseBothWays) {
  // GIVEN the S-turn alignment route (the kinematic S-turns' track at the middle of each turn)
  const FlightConfig c = alignment_s_turns_route();
  // WHEN flown for 300 s
  const FlightResult r = fly(c, seconds(kAlignmentFlight_s), 1, 0);
  print_flight("alignment S-turns", r);
  // THEN the route completes within the bounds
  expect_route_flown_within_bounds(c, r);
  // AND the course swings more than 30 deg either side of north, ending north
  double right = 0.0, left = 0.0;
  for (const TruthSample& s : r.body) {
    right = std::max(right, course_of(s));
    left = std::min(left, course_of(s));
  }
  std::printf("[ figures  ] alignment S-turns: course %+.2f..%+.2f deg, ends %+.3f deg\n", left / units::kDeg_rad,
              right / units::kDeg_rad, course_of(r.body.back()) / units::kDeg_rad);
  EXPECT_GT(right, 30.0 * units::kDeg_rad);
  EXPECT_LT(left, -30.0 * units::kDeg_rad);
  EXPECT_LT(std::fabs(course_of(r.body.back())), 1.0 * units::kDeg_rad);
}

TEST(AutopilotWingRock, OffOrOutsideTheFlightLeavesThePaperRouteBitForBit) {
  // GIVEN the paper route as flown with its autopilot (no wing rock)
  const FlightConfig c = paper_route();
  const FlightResult ref = fly(c, seconds(kPaperFlight_s), 1, 0);
  // WHEN flown again with a wing rock that is off (bank 0, the other fields set), and with one
  // that starts after the flight has ended
  FlightConfig off = c;
  off.autopilot.wing_rock = WingRockConfig{.bank_rad = 0.0, .period_s = 10.0, .start_s = 10.0, .end_s = 50.0};
  FlightConfig later = c;
  later.autopilot.wing_rock = WingRockConfig{.bank_rad = 0.3, .period_s = 10.0, .start_s = 200.0, .end_s = 300.0};
  for (const FlightConfig* f : {&off, &later}) {
    const FlightResult r = fly(*f, seconds(kPaperFlight_s), 1, 0);
    // THEN the truth is the same bit for bit
    ASSERT_EQ(r.body.size(), ref.body.size());
    std::size_t differing = 0;
    for (std::size_t k = 0; k < r.body.size(); ++k) {
      const TruthSample& a = r.body[k];
      const TruthSample& b = ref.body[k];
      const bool same = a.pva.pos.lat == b.pva.pos.lat && a.pva.pos.lon == b.pva.pos.lon && a.pva.pos.h == b.pva.pos.h &&
                        a.pva.v_eb_n == b.pva.v_eb_n && a.pva.q_b_n.coeffs() == b.pva.q_b_n.coeffs() &&
                        a.omega_nb_b == b.omega_nb_b && a.a_eb_n == b.a_eb_n;
      differing += same ? 0 : 1;
    }
    EXPECT_EQ(differing, 0u);
  }
  // AND the same wing rock inside the flight does change it (the comparison can fail)
  FlightConfig on = c;
  on.autopilot.wing_rock = WingRockConfig{.bank_rad = 0.3, .period_s = 10.0, .start_s = 10.0, .end_s = 50.0};
  EXPECT_NE(fly(on, seconds(kPaperFlight_s), 1, 0).body.back().pva.pos.lon, ref.body.back().pva.pos.lon);
}

// ===================================== 5. validation =====================================

/// A wing rock of `bank_rad` with a 10 s period from 10 s to 50 s.
WingRockConfig rock(double bank_rad) {
  return WingRockConfig{.bank_rad = bank_rad, .period_s = 10.0, .start_s = 10.0, .end_s = 50.0};
}

TEST(AutopilotConfigValidation, EachErrorNamesItsField) {
  const AutopilotConfig ok;
  EXPECT_NO_THROW(ok.validate());
  AutopilotConfig rocking;
  rocking.wing_rock = rock(-0.3);
  EXPECT_NO_THROW(rocking.validate());
  EXPECT_NO_THROW(alignment_wing_rock_route().validate());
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
      {"autopilot.wing_rock.bank_rad", [](AutopilotConfig& a) { a.wing_rock = rock(a.max_bank_rad); }},
      {"autopilot.wing_rock.bank_rad", [&](AutopilotConfig& a) { a.wing_rock = rock(nan); }},
      {"autopilot.wing_rock.period_s", [](AutopilotConfig& a) { a.wing_rock = rock(0.3); a.wing_rock.period_s = 0.0; }},
      {"autopilot.wing_rock.period_s", [&](AutopilotConfig& a) { a.wing_rock = rock(-0.3); a.wing_rock.period_s = nan; }},
      {"autopilot.wing_rock.start_s", [](AutopilotConfig& a) { a.wing_rock = rock(0.3); a.wing_rock.start_s = -1.0; }},
      {"autopilot.wing_rock.end_s", [](AutopilotConfig& a) { a.wing_rock = rock(0.3); a.wing_rock.end_s = 45.0; }},
      {"autopilot.wing_rock.end_s", [](AutopilotConfig& a) { a.wing_rock = rock(0.3); a.wing_rock.end_s = 10.0; }},
      // 40 deg at a 4 s period needs ~116 deg/s of bank rate (the roll-rate command stops at 30)
      {"autopilot.wing_rock.period_s",
       [](AutopilotConfig& a) { a.wing_rock = rock(40.0 * units::kDeg_rad); a.wing_rock.period_s = 4.0; a.wing_rock.end_s = 18.0; }},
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

