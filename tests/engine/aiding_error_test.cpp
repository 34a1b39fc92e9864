// Correlated aiding errors (models/nav/aiding_error.hpp, filters.<name>.aiding_errors) on the
// built-in kinematic paper case with a 1 Hz statistical EGI whose errors are first-order
// Gauss–Markov with τ = 30 s, and a filter that assumes the true σ and τ (matched models):
// the naive white filter is optimistic by an order of magnitude; the augmented and Schmidt
// filters are consistent in every navigation and aiding-error block; the decorrelation
// inflation is conservative. And the loosely coupled EGI with Gauss–Markov GNSS fix errors
// (τ = 100 s), the same with the fix-error states. And the radar station's structural vibration
// (the nose preset) as measurement noise of the radar filter: without it the filter diverges
// at its gate, with it the runs are kept and the filter is not optimistic.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "engine/builtin_campaigns.hpp"
#include "engine/campaign.hpp"
#include "engine/navigator_factory.hpp"
#include "engine/pipeline.hpp"
#include "engine/toml_reader.hpp"

namespace navmc::engine {
namespace {

/// Time average over the record epochs of the mean over runs of each block's NEES (the
/// ANEES of each block, as /stats has it), and the median per-run position RMS.
struct Consistency {
  std::vector<std::string> blocks;
  std::vector<double> anees;
  double pos_rms_median = 0.0;
  double of(const std::string& b) const {
    return anees.at(static_cast<std::size_t>(std::find(blocks.begin(), blocks.end(), b) - blocks.begin()));
  }
};

Consistency run_case(const std::string& filter, std::vector<std::string> overrides) {
  const Campaign c = parse_campaign(builtin_campaign("paper_case_kinematic").text, "paper_case_kinematic", overrides);
  const DispersionSampler sampler = make_sampler(c);
  const SharedTruth shared = make_shared_truth(c);
  Consistency out;
  std::vector<double> sum;
  std::vector<double> rms;
  std::size_t epochs = 0;
  for (std::uint64_t r = 0; r < c.runs; ++r) {
    const RunResult res = run_one(c, sampler, r, shared);
    EXPECT_EQ(res.status, RunStatus::ok) << res.reason;
    const FilterRun& f = res.filter(filter);
    const auto B = static_cast<std::size_t>(f.num_blocks());
    if (out.blocks.empty()) {
      for (int b = 0; b < f.num_blocks(); ++b) out.blocks.push_back(f.layout.block(b).name);
      epochs = static_cast<std::size_t>(f.recorded);
      sum.assign(B, 0.0);
    }
    for (std::size_t k = 0; k < epochs; ++k) {
      for (std::size_t b = 0; b < B; ++b) sum[b] += f.nees_block[k * B + b];
    }
    rms.push_back(f.blocks.at(0).rms);
  }
  for (double s : sum) out.anees.push_back(s / static_cast<double>(epochs * c.runs));
  std::sort(rms.begin(), rms.end());
  out.pos_rms_median = rms[rms.size() / 2];
  return out;
}

std::vector<std::string> egi_case(const std::string& model) {
  return {"campaign.runs=60", "sensors.egi.rate_hz=1", "sensors.egi.tau_s=30", "record.timeseries_rate_hz=1",
          "filters.radar.aiding_errors=\"" + model + "\""};
}

// 60 runs × 100 epochs: the ANEES of a 3-state block of a consistent filter is 3 within a few
// per cent (the epochs of a run are correlated, so the effective count is smaller than 6000);
// ±15 % is the acceptance band, far outside what the naive filter gives.
constexpr double kBand = 0.15;

TEST(AidingErrors, AugmentedAndSchmidtRadarFiltersAreConsistentWhereTheWhiteOneIsNot) {
  const Consistency white = run_case("radar", egi_case("white"));
  const Consistency aug = run_case("radar", egi_case("augmented"));
  const Consistency sch = run_case("radar", egi_case("schmidt"));
  const Consistency inf = run_case("radar", egi_case("inflated"));
  // The naive filter takes 30 s-correlated errors as white at 1 Hz: optimistic tenfold in position.
  EXPECT_EQ(white.blocks.size(), 7u);
  EXPECT_GT(white.of("pos"), 10.0 * 3.0);
  EXPECT_GT(white.of("att"), 2.0 * 3.0);
  // The augmented and Schmidt filters carry egi_pos_err, egi_vel_err, egi_att_err and are
  // consistent there and in the navigation blocks (the bias blocks' conservative random-walk
  // model, the same for every variant, keeps those pessimistic).
  ASSERT_EQ(aug.blocks.size(), 10u);
  EXPECT_EQ(aug.blocks[7], "egi_pos_err");
  EXPECT_EQ(aug.blocks[9], "egi_att_err");
  for (const Consistency* c : {&aug, &sch}) {
    for (const char* b : {"pos", "vel", "att", "egi_pos_err", "egi_vel_err", "egi_att_err"}) {
      EXPECT_NEAR(c->of(b), 3.0, kBand * 3.0) << (c == &aug ? "augmented " : "schmidt ") << b;
    }
  }
  // Estimating the EGI's errors makes the radar position better than ignoring their correlation.
  EXPECT_LT(aug.pos_rms_median, white.pos_rms_median);
  // The decorrelation inflation is conservative (pessimistic), never optimistic.
  EXPECT_LT(inf.of("pos"), 3.0);
  EXPECT_LT(inf.of("att"), 3.0);
  std::printf("radar ANEES pos / att: white %.2f / %.2f, inflated %.2f / %.2f, augmented %.2f / %.2f, schmidt %.2f / %.2f\n",
              white.of("pos"), white.of("att"), inf.of("pos"), inf.of("att"), aug.of("pos"), aug.of("att"),
              sch.of("pos"), sch.of("att"));
  std::printf("radar position RMS median: white %.3f m, inflated %.3f m, augmented %.3f m, schmidt %.3f m\n",
              white.pos_rms_median, inf.pos_rms_median, aug.pos_rms_median, sch.pos_rms_median);
}

TEST(AidingErrors, LooselyCoupledEgiWithFixErrorStatesIsConsistentWhereTheWhiteOneIsNot) {
  const auto lc = [](const std::string& model) {
    return std::vector<std::string>{"campaign.runs=40",
                                    "sensors.egi.mode=\"loosely_coupled\"",
                                    "sensors.gnss.source=\"gauss_markov\"",
                                    "sensors.gnss.tau_pos_s=100",
                                    "sensors.gnss.tau_vel_s=100",
                                    "sensors.egi.rate_hz=10",
                                    "record.timeseries_rate_hz=1",
                                    "filters.egi.aiding_errors=\"" + model + "\""};
  };
  const Consistency white = run_case("egi", lc("white"));
  const Consistency aug = run_case("egi", lc("augmented"));
  EXPECT_GT(white.of("pos"), 10.0 * 3.0);
  ASSERT_EQ(aug.blocks.size(), 9u);
  EXPECT_EQ(aug.blocks[7], "gnss_pos_err");
  EXPECT_EQ(aug.blocks[8], "gnss_vel_err");
  for (const char* b : {"pos", "vel", "gnss_pos_err", "gnss_vel_err"}) EXPECT_NEAR(aug.of(b), 3.0, kBand * 3.0) << b;
  std::printf("EGI ANEES pos: white %.2f, augmented %.2f; position RMS median %.3f m -> %.3f m\n", white.of("pos"),
              aug.of("pos"), white.pos_rms_median, aug.pos_rms_median);
}

TEST(AidingErrors, UnscentedFilterRefusesAidingErrorStatesNamingTheKey) {
  std::vector<std::string> o = egi_case("augmented");
  o.push_back("filters.radar.type=\"ukf\"");
  // Refused when the campaign is read, at the key (until the --set fuzzer found it, every run
  // failed with this reason and `navmc run` exited 2 naming no line).
  try {
    (void)parse_campaign(builtin_campaign("paper_case_kinematic").text, "paper_case_kinematic", o);
    ADD_FAILURE() << "the campaign was accepted";
  } catch (const CampaignError& e) {
    EXPECT_EQ(e.key_path(), "filters.radar.aiding_errors") << e.what();
    EXPECT_NE(e.rule().find("needs type = \"ekf\""), std::string::npos) << e.what();
    EXPECT_GE(e.line(), 1u) << e.what();
  }
}

TEST(StationVibration, ModesBecomeMeasurementCovarianceThroughTheLeverArm) {
  // GIVEN one mode: 2 mm vertical and 0.4 mrad pitch per unit modal RMS at 8 Hz, the EGI 5 m aft
  aircraft::VibrationConfig v;
  v.num_modes = 1;
  v.modes[0].frequency_hz = 8.0;
  v.modes[0].damping_ratio = 0.03;
  v.modes[0].translation_m = Vec3(0.0, 0.0, 2e-3);
  v.modes[0].rotation_rad = Vec3(0.0, 4e-4, 0.0);
  const Vec3 lever(-5.0, 0.0, 0.0);
  const std::array<Mat3, 3> c = vibration_measurement_covariance(v, Quat::Identity(), lever);
  // THEN the EGI point moves by g = T + R × l = (0, 0, 2 mm + 0.4 mrad · 5 m) per unit η, at
  // the rate ω g, and the IMU turns by R
  const double g = 2e-3 + 4e-4 * 5.0, w = 2.0 * 3.14159265358979323846 * 8.0;
  EXPECT_NEAR(c[0](2, 2), g * g, 1e-15);
  EXPECT_NEAR(c[1](2, 2), w * w * g * g, 1e-12);
  EXPECT_NEAR(c[2](1, 1), 16e-8, 1e-18);
  EXPECT_EQ(c[1](0, 0), 0.0);
  EXPECT_EQ(c[2](0, 0), 0.0);
}

TEST(StationVibration, ModelledAsMeasurementNoiseTheRunsAreKeptAndNotOptimistic) {
  const std::string text(builtin_campaign("paper_case_kinematic").text);
  const std::vector<std::string> o = {"campaign.runs=40", "record.timeseries_rate_hz=1"};
  // GIVEN the nose vibration in the world only: the filter does not know it
  const Campaign world = parse_campaign(text + "\n[dispersions]\n\"truth.sensors.radar_imu.vibration\" = { choice = [\"nose\"] }\n",
                                        "vib_world.toml", o);
  int diverged = 0;
  for (std::uint64_t r = 0; r < world.runs; ++r) {
    diverged += run_one(world, make_sampler(world), r, make_shared_truth(world)).status == RunStatus::diverged ? 1 : 0;
  }
  // THEN (almost) every run ends at the radar filter's gate
  EXPECT_GE(diverged, 36) << diverged << " of 40 diverged";
  // AND with the vibration on both sides (the filter adds the modes' covariance to R) none
  // does, and the velocity and attitude blocks are not optimistic (the random modal motion is
  // oscillatory: as white noise it is conservative)
  std::vector<std::string> both = o;
  both.push_back("sensors.radar_imu.vibration=\"nose\"");
  both.push_back("filters.radar.vibration_model=\"white\"");
  const Consistency c = run_case("radar", both);
  EXPECT_LT(c.of("vel"), 3.0 * (1.0 + kBand));
  EXPECT_LT(c.of("att"), 3.0 * (1.0 + kBand));
  EXPECT_GT(c.of("att"), 0.5);
  std::printf("nose vibration, 40 runs: %d diverged unmodelled; modelled ANEES vel %.2f, att %.2f, pos RMS %.3f m\n",
              diverged, c.of("vel"), c.of("att"), c.pos_rms_median);
}

}  // namespace
}  // namespace navmc::engine
