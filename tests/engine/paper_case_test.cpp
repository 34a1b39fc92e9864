// The paper's §2.6 case study (engine/paper_case.hpp): the radar's integrated navigation on
// a tactical IMU in the nose, aided by a statistical EGI (Table 1) through the lever arm,
// over the 100 s weave. And the campaign file campaigns/paper_case.toml, whose truth is the
// 6-DOF F-16 on the same route in a steady wind with light turbulence.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "engine/campaign.hpp"
#include "engine/paper_case.hpp"
#include "engine/pipeline.hpp"

namespace navmc {
namespace {

TEST(PaperCase, RadarNavigationWithinThreeSigmaAndBetterThanTheEgi) {
  // GIVEN the paper's case with its fixed seed and the EGI at 50 Hz
  // WHEN the radar filter flies it
  const engine::PaperCaseResult r = engine::run_paper_case();
  // THEN every state's error is inside ±3σ at ≥ 99 % of the EGI epochs
  const char* names[7] = {"pos", "vel", "att", "b_a", "b_g", "s_a", "s_g"};
  for (int i = 0; i < nav::kNumStates; ++i) {
    if (i % 3 == 0) std::printf("  %-3s inside ±3σ:", names[i / 3]);
    std::printf(" %.1f %%", 100.0 * r.inside_3sigma[i]);
    if (i % 3 == 2) std::printf("\n");
    EXPECT_GE(r.inside_3sigma[i], 0.99) << "state " << i;
  }
  // AND the radar filter's position RMS is below the EGI's (the paper: 0.685 m vs 2.171 m)
  std::printf("paper case: radar filter position RMS %.3f m, EGI output position RMS %.3f m (%d epochs)\n",
              r.rms_radar_pos_m, r.rms_egi_pos_m, r.epochs);
  EXPECT_LT(r.rms_radar_pos_m, r.rms_egi_pos_m);
  EXPECT_EQ(r.epochs, 5000);
}

TEST(PaperCase, SameSeedIsBitIdentical) {
  const engine::PaperCaseResult a = engine::run_paper_case(), b = engine::run_paper_case();
  EXPECT_EQ(a.final_error, b.final_error);
  engine::PaperCaseOptions o;
  o.seed = 1;
  EXPECT_NE(engine::run_paper_case(o).final_error, a.final_error);
}

// The acceptance at each waypoint crossing (as tests/aircraft/autopilot_test.cpp).
constexpr double kLateralTol_m = 50.0;
constexpr double kVerticalTol_m = 10.0;

TEST(PaperCaseCampaign, SixDofFlightsFollowTheRouteAndTheRadarFilterBeatsTheEgi) {
  // GIVEN the committed campaign file (6-DOF truth, 10 m/s westerly, light turbulence)
  const std::filesystem::path file = std::filesystem::path(NAVMC_SOURCE_DIR) / "campaigns" / "paper_case.toml";
  const engine::Campaign c = engine::load_campaign(file);
  ASSERT_TRUE(c.nominal.scenario.is_six_dof());
  EXPECT_FALSE(engine::trajectory_shared(c));  // turbulence: each run flies its own
  const engine::DispersionSampler sampler = engine::make_sampler(c);
  const engine::SharedTruth shared = engine::make_shared_truth(c);
  // WHEN its first runs fly the whole 100 s
  for (std::uint64_t run = 0; run < 4; ++run) {
    const engine::RunResult r = engine::run_one(c, sampler, run, shared);
    // THEN each flight passes every waypoint within the bounds (50 m lateral, 10 m
    // vertical, as tests/aircraft/autopilot_test.cpp) without saturating a control, and the radar
    // filter ends ok with a position RMS below the EGI's Table 1 σ (2.6 m 3-D)
    ASSERT_EQ(r.status, engine::RunStatus::ok) << r.reason;
    EXPECT_TRUE(r.flight.route_complete) << run;
    EXPECT_EQ(r.flight.waypoints_passed, 6) << run;
    EXPECT_LT(r.flight.max_lateral_miss_m, kLateralTol_m) << run;
    EXPECT_LT(r.flight.max_vertical_miss_m, kVerticalTol_m) << run;
    EXPECT_EQ(r.flight.saturated_steps, 0) << run;
    EXPECT_LT(r.filter("radar").blocks[0].rms, 2.6) << run;
    EXPECT_LT(r.filter("radar").nees_mean, 2.0 * r.filter("radar").states()) << run;
    std::printf("paper_case.toml run %llu: waypoints missed by <= %.2f m laterally, %.2f m vertically; radar "
                "position RMS %.3f m, mean NEES %.1f; %.0f ms\n",
                static_cast<unsigned long long>(run), r.flight.max_lateral_miss_m, r.flight.max_vertical_miss_m,
                r.filter("radar").blocks[0].rms, r.filter("radar").nees_mean, 1e3 * r.wall_time_s);
  }
}

}  // namespace
}  // namespace navmc
