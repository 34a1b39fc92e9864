// The paper's §2.6 case study through the campaign pipeline: the built-in campaign
// campaigns/paper_case_kinematic.toml (what `navmc demo` flies) — the radar's integrated
// navigation on a tactical IMU in the nose, aided by a statistical EGI (Table 1) through the
// lever arm, over the 100 s kinematic weave. And the campaign file campaigns/paper_case.toml,
// whose truth is the 6-DOF F-16 on the same route in a steady wind with light turbulence.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdint>
#include <string>
#include <vector>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/builtin_campaigns.hpp"
#include "engine/campaign.hpp"
#include "engine/pipeline.hpp"

namespace navmc {
namespace {

engine::RunResult paper_case_run(const std::vector<std::string>& overrides = {}) {
  const engine::Campaign c =
      engine::parse_campaign(engine::builtin_campaign("paper_case_kinematic").text, "paper_case_kinematic", overrides);
  return engine::run_one(c, engine::make_sampler(c), 0, engine::make_shared_truth(c));
}

TEST(PaperCase, BuiltInCampaignIsTheCommittedFile) {
  std::ifstream in(std::filesystem::path(NAVMC_SOURCE_DIR) / "campaigns" / "paper_case_kinematic.toml");
  ASSERT_TRUE(in) << "campaigns/paper_case_kinematic.toml";
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(engine::builtin_campaign("paper_case_kinematic").text, text.str());
  EXPECT_THROW(engine::builtin_campaign("no_such_case"), std::out_of_range);
}

TEST(PaperCase, RadarNavigationWithinThreeSigmaAndBetterThanTheEgi) {
  // GIVEN the paper's case with its fixed seed and the EGI at 50 Hz
  // WHEN the radar filter flies it
  const engine::RunResult r = paper_case_run();
  ASSERT_EQ(r.status, engine::RunStatus::ok) << r.reason;
  const engine::FilterRun& f = r.filter("radar");
  // THEN every EGI epoch is recorded
  EXPECT_EQ(f.recorded, 5000);
  EXPECT_EQ(r.egi_output.outputs, 5000);
  // AND every state's error is inside ±3σ at ≥ 99 % of them
  const auto n = static_cast<std::size_t>(f.states()), K = static_cast<std::size_t>(f.recorded);
  for (const StateBlock& b : f.layout.blocks()) {
    std::printf("  %-3s inside ±3σ:", b.name.c_str());
    for (int a = 0; a < b.size; ++a) {
      const auto i = static_cast<std::size_t>(b.offset + a);
      std::size_t inside = 0;
      for (std::size_t k = 0; k < K; ++k) inside += std::abs(f.error[k * n + i]) <= 3.0 * f.sigma[k * n + i] ? 1 : 0;
      const double frac = static_cast<double>(inside) / static_cast<double>(K);
      std::printf(" %.1f %%", 100.0 * frac);
      EXPECT_GE(frac, 0.99) << b.name << "[" << a << "]";
    }
    std::printf("\n");
  }
  // AND the radar filter's position RMS is below the EGI output's (the paper: 0.685 m vs 2.171 m)
  const double radar_rms = f.blocks[static_cast<std::size_t>(f.layout.index_of("pos"))].rms;
  std::printf("paper case: radar filter position RMS %.3f m, EGI output position RMS %.3f m (%lld epochs)\n",
              radar_rms, r.egi_output.pos_rms_m, static_cast<long long>(f.recorded));
  EXPECT_LT(radar_rms, r.egi_output.pos_rms_m);
  // AND the EGI output's error is the Table 1 σ it was drawn with: √(1.2² + 1.2² + 1.9²) = 2.55 m
  // 3-D RMS, within the sampling spread of 5000 white draws: the mean square 6.49 m² has a
  // standard error of √(2 Σσ⁴ / 5000) = 0.083 m² (1.3 %), so ±3 % on the RMS is ±4.7 of them
  EXPECT_NEAR(r.egi_output.pos_rms_m, std::sqrt(1.2 * 1.2 + 1.2 * 1.2 + 1.9 * 1.9), 0.03 * 2.55);
}

TEST(PaperCase, SameSeedIsBitIdentical) {
  const engine::RunResult a = paper_case_run(), b = paper_case_run();
  EXPECT_EQ(a.filter("radar").error, b.filter("radar").error);
  EXPECT_EQ(a.filter("radar").sigma, b.filter("radar").sigma);
  EXPECT_NE(paper_case_run({"campaign.seed=1"}).filter("radar").error, a.filter("radar").error);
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

/// Time-averaged ANEES per block of the radar filter over the runs of `c` (as /stats has it),
/// and the number of runs that did not end ok.
struct RadarConsistency {
  std::vector<std::string> blocks;
  std::vector<double> anees;
  int dof = 0;
  double total = 0.0;
  int not_ok = 0;
  double of(const std::string& b) const {
    for (std::size_t i = 0; i < blocks.size(); ++i) {
      if (blocks[i] == b) return anees[i];
    }
    ADD_FAILURE() << "no block " << b;
    return 0.0;
  }
};

RadarConsistency radar_consistency(const engine::Campaign& c) {
  const engine::DispersionSampler sampler = engine::make_sampler(c);
  const engine::SharedTruth shared = engine::make_shared_truth(c);
  RadarConsistency out;
  std::vector<double> sum;
  std::size_t epochs = 0, ok = 0;
  for (std::uint64_t r = 0; r < c.runs; ++r) {
    const engine::RunResult res = engine::run_one(c, sampler, r, shared);
    if (res.status != engine::RunStatus::ok) {
      ++out.not_ok;
      continue;
    }
    const engine::FilterRun& f = res.filter("radar");
    const auto B = static_cast<std::size_t>(f.num_blocks());
    if (out.blocks.empty()) {
      for (int b = 0; b < f.num_blocks(); ++b) out.blocks.push_back(f.layout.block(b).name);
      out.dof = f.states();
      epochs = static_cast<std::size_t>(f.recorded);
      sum.assign(B, 0.0);
    }
    for (std::size_t k = 0; k < epochs; ++k) {
      for (std::size_t b = 0; b < B; ++b) sum[b] += f.nees_block[k * B + b];
    }
    ++ok;
  }
  for (double s : sum) out.anees.push_back(s / static_cast<double>(epochs * ok));
  for (double a : out.anees) out.total += a;
  return out;
}

TEST(PaperCaseCampaign, WithTheNoseVibrationTheModeStatesKeepTheRadarFilterConsistent) {
  // GIVEN paper_case.toml (6-DOF in light turbulence) with the nose vibration on both sides,
  // 60 runs
  const std::filesystem::path file = std::filesystem::path(NAVMC_SOURCE_DIR) / "campaigns" / "paper_case.toml";
  const std::vector<std::string> o = {"campaign.runs=60", "sensors.radar_imu.vibration=\"nose\"",
                                      "record.full_timeseries_runs=0"};
  // WHEN the radar filter models the modes, forced by the gust, as states
  std::vector<std::string> states = o;
  states.push_back("filters.radar.vibration_model=\"states\"");
  const RadarConsistency s = radar_consistency(engine::load_campaign(file, states));
  // AND, for reference, the same runs without the vibration
  std::vector<std::string> still = o;
  still[1] = "sensors.radar_imu.vibration=\"off\"";
  const RadarConsistency off = radar_consistency(engine::load_campaign(file, still));
  // THEN no run diverges, the layout carries the gust's 2 and the modes' 6 states, and the
  // filter is as consistent as without the vibration: the total ANEES within 10 % of its 29
  // states, each navigation block within 12 % of its ANEES without the vibration (which has the
  // velocity and bias blocks a little pessimistic: the conservative bias model), the gust's
  // and the modes' within 15 % of its dimension (60 runs × 100 epochs)
  EXPECT_EQ(s.not_ok, 0);
  EXPECT_EQ(off.not_ok, 0);
  ASSERT_EQ(s.dof, 29);
  EXPECT_NEAR(s.total / s.dof, 1.0, 0.10) << s.total;
  for (const char* b : {"pos", "vel", "att", "b_a", "b_g", "s_a", "s_g"}) {
    EXPECT_NEAR(s.of(b) / off.of(b), 1.0, 0.12) << b << ": " << s.of(b) << " against " << off.of(b);
  }
  EXPECT_NEAR(s.of("radar_gust") / 2.0, 1.0, 0.15);
  EXPECT_NEAR(s.of("radar_modes") / 6.0, 1.0, 0.15);
  // AND the white model of the same modes (measurement noise in R) keeps the runs but is
  // optimistic in attitude by a factor of five: the gust's quasi-static bending is slow
  std::vector<std::string> white = o;
  white.push_back("filters.radar.vibration_model=\"white\"");
  const RadarConsistency w = radar_consistency(engine::load_campaign(file, white));
  EXPECT_EQ(w.not_ok, 0);
  ASSERT_EQ(w.dof, 21);
  EXPECT_GT(w.of("att"), 5.0 * 3.0);
  std::printf("nose vibration, 60 runs: states ANEES %.2f of %d (pos %.2f vel %.2f att %.2f s_g %.2f gust %.2f modes %.2f);"
              " white %.2f of %d (att %.2f); off %.2f of %d (pos %.2f vel %.2f att %.2f s_g %.2f)\n",
              s.total, s.dof, s.of("pos"), s.of("vel"), s.of("att"), s.of("s_g"), s.of("radar_gust"), s.of("radar_modes"),
              w.total, w.dof, w.of("att"), off.total, off.dof, off.of("pos"), off.of("vel"), off.of("att"), off.of("s_g"));
}

}  // namespace
}  // namespace navmc
