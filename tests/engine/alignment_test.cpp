/// Alignment metrics and large initial attitude errors (issue 18), run by the library on the
/// paper's kinematic case (campaigns/paper_case_kinematic.toml, built in):
///  - `filters.<f>.init_error_draw = "sign"` starts each run exactly ±σ off on every axis, with
///    the same signs a normal draw of the same stream has;
///  - `analysis.attitude_converged_deg` gives each filter an "att" convergence block whose times
///    are analysis::convergence_time of the recorded attitude errors;
///  - `analysis.attitude_at_s` keeps the recorded attitude error and 1σ at those epochs, bit for
///    bit, and NaN past the end of a run that stopped early;
///  - the campaign reader refuses times off the record grid, beyond the flight or out of order.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "analysis/consistency.hpp"
#include "core/random.hpp"
#include "core/units.hpp"
#include "engine/builtin_campaigns.hpp"
#include "engine/campaign.hpp"
#include "engine/pipeline.hpp"
#include "engine/toml_reader.hpp"
#include "nav/ins_estimator.hpp"
#include "nav/nav_state.hpp"

namespace navmc::engine {
namespace {

Campaign kinematic_case(std::vector<std::string> overrides) {
  return parse_campaign(builtin_campaign("paper_case_kinematic").text, "paper_case_kinematic", overrides);
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// GIVEN the same stream WHEN the initial errors are drawn normal and by sign THEN the sign draw's
// attitude error is exactly ±σ per axis with the normal draw's signs (the same deviates), and so
// are its position and velocity errors.
TEST(InitialErrorDraw, SignIsPlusOrMinusSigmaWithTheNormalDrawsSigns) {
  nav::InsFilterConfig cfg;
  cfg.init_sigma_pos_m = {2.0, 3.0, 4.0};
  cfg.init_sigma_vel_mps = {0.1, 0.2, 0.3};
  cfg.init_sigma_att_rad = {1e-3, 2e-3, 5.0 * units::kDeg_rad};
  earth::Pva truth;
  truth.pos = {0.65, 2.2, 3000.0};
  truth.v_eb_n = {200.0, 1.0, -2.0};
  truth.q_b_n = Quat(Eigen::AngleAxisd(0.3, Vec3::UnitZ()) * Eigen::AngleAxisd(0.05, Vec3::UnitY()));
  int negative = 0;
  for (std::uint64_t run = 0; run < 40; ++run) {
    RandomStream a({7, run, StreamSource::filter_init, 1}), b({7, run, StreamSource::filter_init, 1});
    const earth::Pva n = nav::perturbed_initial_estimate(truth, cfg, a, nav::InitialErrorDraw::normal);
    const earth::Pva s = nav::perturbed_initial_estimate(truth, cfg, b, nav::InitialErrorDraw::sign);
    nav::InsState xt, xn, xs;
    xt.pva = truth;
    xn.pva = n;
    xs.pva = s;
    const nav::StateVec en = nav::local(xn, xt), es = nav::local(xs, xt);
    for (int i = 0; i < 9; ++i) {
      const double sigma = i < 3 ? cfg.init_sigma_pos_m[i] : i < 6 ? cfg.init_sigma_vel_mps[i - 3]
                                                                   : cfg.init_sigma_att_rad[i - 6];
      EXPECT_NEAR(std::abs(es[i]), sigma, 1e-9 * sigma + (i < 3 ? 1e-5 : 1e-12)) << "run " << run << " state " << i;
      EXPECT_EQ(es[i] < 0.0, en[i] < 0.0) << "run " << run << " state " << i;
      negative += es[i] < 0.0 ? 1 : 0;
    }
    EXPECT_EQ(a.normal(), b.normal()) << "the two draws consumed different numbers of deviates";
  }
  // 360 signs: a fair coin gives 180 ± 9.5 (1σ); 4σ bounds.
  EXPECT_GT(negative, 142);
  EXPECT_LT(negative, 218);
}

// GIVEN the kinematic case with an attitude threshold and times WHEN two runs fly THEN every
// filter has an "att" convergence block equal to convergence_time of its recorded attitude
// errors, and attitude_at holds the recorded rows at those times bit for bit.
TEST(AlignmentMetrics, AttitudeConvergenceAndAttitudeAtTimesComeFromTheRecord) {
  const Campaign c = kinematic_case({"campaign.runs=2", "scenario.duration_s=40.0", "record.timeseries_rate_hz=1",
                                     "analysis.attitude_converged_deg=0.05", "analysis.attitude_at_s=[5, 20, 40]",
                                     "filters.radar.init_sigma_att_deg=[0.5, 0.5, 2.0]",
                                     "filters.radar.init_error_draw=\"sign\""});
  ASSERT_EQ(c.analysis.attitude_at_s.size(), 3u);
  const DispersionSampler sampler = make_sampler(c);
  const SharedTruth shared = make_shared_truth(c);
  for (std::uint64_t r = 0; r < c.runs; ++r) {
    const RunResult res = run_one(c, sampler, r, shared);
    ASSERT_EQ(res.status, RunStatus::ok) << res.reason;
    const FilterRun& f = res.filter("radar");
    ASSERT_EQ(f.recorded, 40);
    const StateBlock& att = f.layout.at("att");
    const auto n = static_cast<std::size_t>(f.states());
    const BlockConvergence* conv = nullptr;
    for (const BlockConvergence& b : f.convergence) conv = b.block == "att" ? &b : conv;
    ASSERT_NE(conv, nullptr) << "no att convergence block";
    EXPECT_DOUBLE_EQ(conv->threshold, 0.05 * units::kDeg_rad);
    std::vector<double> t(40), e(40), s(40);
    for (std::size_t k = 0; k < 40; ++k) t[k] = static_cast<double>(k + 1);
    for (int axis = 0; axis < 3; ++axis) {
      for (std::size_t k = 0; k < 40; ++k) {
        e[k] = f.error[k * n + static_cast<std::size_t>(att.offset + axis)];
        s[k] = f.sigma[k * n + static_cast<std::size_t>(att.offset + axis)];
      }
      const analysis::ConvergenceResult want = analysis::convergence_time(t, e, s, conv->threshold);
      const analysis::ConvergenceResult& got = conv->axes[static_cast<std::size_t>(axis)];
      EXPECT_EQ(got.converged_by_error, want.converged_by_error) << axis;
      EXPECT_TRUE(same_bits(got.by_error_s, want.by_error_s)) << axis;
      EXPECT_TRUE(same_bits(got.by_covariance_s, want.by_covariance_s)) << axis;
    }
    // With EGI attitude aiding a 2° heading error is gone within seconds: aligned on every axis.
    for (int axis = 0; axis < 3; ++axis) EXPECT_TRUE(conv->axes[static_cast<std::size_t>(axis)].converged_by_error);
    ASSERT_EQ(f.attitude_at_error.size(), 9u);
    const std::size_t epoch[3] = {4, 19, 39};  // t = 5, 20, 40 s at 1 Hz
    for (std::size_t i = 0; i < 3; ++i) {
      for (std::size_t axis = 0; axis < 3; ++axis) {
        const std::size_t at = epoch[i] * n + static_cast<std::size_t>(att.offset) + axis;
        EXPECT_TRUE(same_bits(f.attitude_at_error[3 * i + axis], f.error[at])) << i << " " << axis;
        EXPECT_TRUE(same_bits(f.attitude_at_sigma[3 * i + axis], f.sigma[at])) << i << " " << axis;
      }
    }
  }
}

// GIVEN attitude_at_s with a time past a shorter run WHEN the campaign is read with the times
// beyond scenario.duration_s THEN it is refused; a filter without the keys has no att block.
TEST(AlignmentMetrics, OffTheMeasuredGridOrAbsentTheyAreRefusedOrNotThere) {
  const auto refused = [](std::vector<std::string> o, const std::string& fragment) {
    try {
      (void)kinematic_case(o);
      ADD_FAILURE() << "accepted: " << o.back();
    } catch (const CampaignError& e) {
      EXPECT_EQ(e.key_path().rfind("analysis.attitude_at_s", 0), 0u) << e.what();
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  refused({"record.timeseries_rate_hz=1", "analysis.attitude_at_s=[2.5]"}, "must be a record epoch");
  refused({"record.timeseries_rate_hz=1", "analysis.attitude_at_s=[101]"}, "scenario.duration_s");
  refused({"record.timeseries_rate_hz=1", "analysis.attitude_at_s=[20, 10]"}, "increase");
  refused({"record.timeseries_rate_hz=1", "analysis.attitude_at_s=[0]"}, "> 0");
  const Campaign c = kinematic_case({"campaign.runs=1", "scenario.duration_s=5.0"});
  const RunResult res = run_one(c, make_sampler(c), 0, make_shared_truth(c));
  ASSERT_EQ(res.status, RunStatus::ok) << res.reason;
  for (const BlockConvergence& b : res.filter("radar").convergence) EXPECT_NE(b.block, "att");
  EXPECT_TRUE(res.filter("radar").attitude_at_error.empty());
}

// ---- transfer alignment (campaigns/transfer_alignment.toml) -----------------------------------

/// The campaign file with `overrides`, shortened to 120 s and `runs` runs (the grade dispersed).
Campaign transfer_alignment(const std::string& route, std::uint64_t runs, std::vector<std::string> more = {}) {
  const std::filesystem::path file = std::filesystem::path(NAVMC_SOURCE_DIR) / "campaigns" / "transfer_alignment.toml";
  std::vector<std::string> o = {"scenario.route=\"" + route + "\"", "campaign.runs=" + std::to_string(runs),
                                "scenario.duration_s=120.0", "analysis.attitude_at_s=[10, 30, 60, 120]"};
  o.insert(o.end(), more.begin(), more.end());
  return load_campaign(file, o);
}

/// Per block of the radar filter: the mean over runs and over the record epochs at or after
/// `from_s` of the block's NEES; and every run's result.
struct Study {
  std::vector<RunResult> runs;
  std::vector<std::string> blocks;
  std::vector<double> anees;
  double of(const std::string& b) const {
    return anees.at(static_cast<std::size_t>(std::find(blocks.begin(), blocks.end(), b) - blocks.begin()));
  }
};

Study fly(const Campaign& c, double from_s) {
  const DispersionSampler sampler = make_sampler(c);
  const SharedTruth shared = make_shared_truth(c);
  Study s;
  std::vector<double> sum;
  std::size_t count = 0;
  for (std::uint64_t r = 0; r < c.runs; ++r) {
    s.runs.push_back(run_one(c, sampler, r, shared));
    const RunResult& res = s.runs.back();
    EXPECT_EQ(res.status, RunStatus::ok) << res.reason;
    if (res.status != RunStatus::ok) continue;
    const FilterRun& f = res.filter("radar");
    const auto B = static_cast<std::size_t>(f.num_blocks());
    if (s.blocks.empty()) {
      for (int b = 0; b < f.num_blocks(); ++b) s.blocks.push_back(f.layout.block(b).name);
      sum.assign(B, 0.0);
    }
    for (std::size_t k = static_cast<std::size_t>(std::llround(from_s)) - 1; k < static_cast<std::size_t>(f.recorded); ++k) {
      for (std::size_t b = 0; b < B; ++b) sum[b] += f.nees_block[k * B + b];
      ++count;
    }
  }
  for (double x : sum) s.anees.push_back(x / static_cast<double>(count));
  return s;
}

// GIVEN the radar filter matched on EGI velocity alone, 5° off in heading (±σ draw), 60 runs
// over three grades WHEN it flies straight and level THEN its heading's σ stays above 70 % of
// its 87 mrad after 120 s and no run aligns: without horizontal acceleration the heading is
// seen only through the Earth's rate (a heading error misresolves Ω cos L into a tilt rate, the
// in-flight gyrocompass, slow and worth most with the better gyros: tactical RLG 82 %, MEMS
// 89 % of σ after 120 s) and the 0.02 m/s² of side force that balances the Coriolis force
// (600 runs, 300 s: no run below 62 %); WHEN it flies the wing rock (±3.6 m/s² sideways) THEN
// the heading's σ is below 2 mrad (2 % of it) after a minute in every run, its 3σ below the 0.3°
// threshold by the end in every run and its error too in at least 90 % of them, and after the first minute the filter is consistent: the ANEES of position,
// velocity, attitude, b_a and s_a within 20 % of 3 (s_g, seen only through the manoeuvre's
// rates, is pessimistic: 2.4).
TEST(TransferAlignment, HeadingIsUnobservableStraightAndLevelAndObservableUnderWingRock) {
  const double sigma0 = 5.0 * units::kDeg_rad;
  const Study straight = fly(transfer_alignment("alignment_straight", 60), 60.0);
  const Study rock = fly(transfer_alignment("alignment_wing_rock", 60), 60.0);
  std::size_t rock_aligned = 0;
  for (const Study* s : {&straight, &rock}) {
    for (const RunResult& r : s->runs) {
      const FilterRun& f = r.filter("radar");
      ASSERT_EQ(f.attitude_at_sigma.size(), 12u);
      const double heading_sigma_60 = f.attitude_at_sigma[3 * 2 + 2], heading_sigma_120 = f.attitude_at_sigma[3 * 3 + 2];
      const BlockConvergence* att = nullptr;
      for (const BlockConvergence& b : f.convergence) att = b.block == "att" ? &b : att;
      ASSERT_NE(att, nullptr);
      if (s == &straight) {
        EXPECT_GE(heading_sigma_120, 0.7 * sigma0) << "run " << r.run << ": the heading's σ shrank flying straight";
        EXPECT_FALSE(att->axes[2].converged_by_covariance) << "run " << r.run;
      } else {
        EXPECT_LT(heading_sigma_60, 2e-3) << "run " << r.run;
        EXPECT_TRUE(att->axes[2].converged_by_covariance) << "run " << r.run;
        rock_aligned += att->axes[2].converged_by_covariance && att->axes[2].converged_by_error ? 1 : 0;
      }
    }
  }
  EXPECT_GE(rock_aligned, 54u) << "of 60 wing-rock runs aligned in heading (by covariance and error, 0.3°)";
  std::printf("wing rock, t >= 60 s: ANEES pos %.2f vel %.2f att %.2f b_a %.2f s_a %.2f s_g %.2f; %zu of 60 aligned in heading\n",
              rock.of("pos"), rock.of("vel"), rock.of("att"), rock.of("b_a"), rock.of("s_a"), rock.of("s_g"), rock_aligned);
  for (const char* b : {"pos", "vel", "att", "b_a", "s_a"}) {
    EXPECT_NEAR(rock.of(b), 3.0, 0.2 * 3.0) << b;
  }
}

}  // namespace
}  // namespace navmc::engine
