// Correlated aiding errors (models/nav/aiding_error.hpp, filters.<name>.aiding_errors) on the
// built-in kinematic paper case with a 1 Hz statistical EGI whose errors are first-order
// Gauss–Markov with τ = 30 s, and a filter that assumes the true σ and τ (matched models):
// the naive white filter is optimistic by an order of magnitude; the augmented and Schmidt
// filters are consistent in every navigation and aiding-error block; the decorrelation
// inflation is conservative. And the loosely coupled EGI with Gauss–Markov GNSS fix errors
// (τ = 100 s), the same with the fix-error states.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "engine/builtin_campaigns.hpp"
#include "engine/campaign.hpp"
#include "engine/pipeline.hpp"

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
  const Campaign c = parse_campaign(builtin_campaign("paper_case_kinematic").text, "paper_case_kinematic", o);
  const RunResult r = run_one(c, make_sampler(c), 0, make_shared_truth(c));
  EXPECT_EQ(r.status, RunStatus::failed);
  EXPECT_NE(r.reason.find("aiding_errors"), std::string::npos) << r.reason;
}

}  // namespace
}  // namespace navmc::engine
