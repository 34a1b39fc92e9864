// The tightly coupled EGI (nav/egi_tightly_coupled.hpp) end to end on the real sky shipped in
// data/gnss (the broadcast ephemerides of 2010-07-01, which the satellites fly here, so the
// filter's budget is the true one: matched models), the kinematic paper weave, the epoch
// dispersed over the day:
//  - with its range, multipath and common-rate states it is consistent as a whole and in every
//    block but the accelerometer scale factors' (the time-averaged ANEES within 15 % of the
//    dimension and inside the 99.9 % bounds at ≥ 90 % of the record epochs); so is the loosely coupled one with its
//    fix-error states where the fix error is what it models (Gauss–Markov plus white), and
//    optimistic as a whole where the receiver's multipath is correlated; the naive (white)
//    configurations are far outside;
//  - two satellites for 60 s (a `keep = 2` GNSS event): the loosely coupled EGI coasts (no fix
//    below four) while the tightly coupled one keeps its position bounded;
//  - a 50 m step on the highest satellite's pseudorange is skipped by the per-satellite gate at
//    the step's first epoch in ≥ 99 % of runs, and recorded.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "analysis/consistency.hpp"
#include "engine/campaign.hpp"
#include "engine/pipeline.hpp"
#include "nav/error_state.hpp"

namespace navmc::engine {
namespace {

/// The filters' bias model (engine/navigator_factory.cpp, bias_assumption): split, the flicker
/// bank's fast components taken for white noise, the rest one Gauss–Markov state per axis. Both
/// filters take the accelerometers' components of τ < 10 s and the gyros' of τ < 30 s for
/// noise, matching the rest of the gyros' at 100 s; the accelerometers' at 10 s in the EGI,
/// aided by 1 Hz pseudoranges, and at 30 s in the radar filter, aided at 10 Hz by the EGI's
/// output. (One Gauss–Markov state for the whole bank forgets the turn-on bias and the slow
/// decades at the fast ones' rate: the gyro biases were pessimistic, 2.37 and 1.81 of 3.)
const char* const kEgiBiasModel =
    "bias_model = \"split\"\nbias_white_below_s = 10\nbias_match_s = 10\ngyro_bias_white_below_s = 30\n"
    "gyro_bias_match_s = 100\n";
const char* const kRadarBiasModel =
    "bias_model = \"split\"\nbias_white_below_s = 10\nbias_match_s = 30\ngyro_bias_white_below_s = 30\n"
    "gyro_bias_match_s = 100\n";

/// A campaign of the shipped day (the file sits in campaigns/, so the data paths resolve).
std::string campaign_text(int runs, const std::string& mode, const std::string& model, const std::string& events,
                          const std::string& oscillator) {
  return "[campaign]\nname = \"tc_test\"\nruns = " + std::to_string(runs) +
         "\nseed = 4242\n[scenario]\nroute = \"paper_weave_north\"\nepoch = 2010-07-01T12:00:00Z\n" + events +
         "[sensors.egi]\nmode = \"" + mode +
         "\"\nrate_hz = 1\n[sensors.gnss]\nsource = \"satellites\"\nconstellation = "
         "\"../data/gnss/brdc1820.10n\"\nrate_hz = 1\nmask_deg = 10.0\nerrors = \"sps_l1\"\noscillator = \"" +
         oscillator + "\"\n[filters.egi]\naiding_errors = \"" + model + "\"\n" + kEgiBiasModel +
         // The radar filter is not under test: no gate, so an EGI's correction after an outage
         // (a jump the white radar filter would refuse) does not end the run.
         "[filters.radar]\ngate_probability = 0\n" + kRadarBiasModel + "[record]\ntimeseries_rate_hz = 1\nfull_timeseries_runs = 0\n[dispersions]\n"
         "\"scenario.epoch\" = { uniform_time = [\"2010-07-01T01:15:00Z\", \"2010-07-01T22:25:00Z\"] }\n";
}

Campaign campaign(int runs, const std::string& mode, const std::string& model, const std::string& events = "",
                  const std::string& oscillator = "tcxo") {
  return parse_campaign(campaign_text(runs, mode, model, events, oscillator),
                        std::string(NAVMC_SOURCE_DIR) + "/campaigns/tc_test.toml");
}

/// Per block of the EGI filter: the time-averaged ANEES and the share of record epochs whose
/// ANEES lies inside the two-sided 99.9 % bounds.
struct BlockConsistency {
  std::string block;
  int dim = 0;
  double anees = 0.0;
  double inside = 0.0;
};

/// Over the runs of `c`: the mean of each run's mean a priori NEES (the whole state just before
/// the updates of its record epochs, the message's aiding-error transitions applied).
double prior_anees(const Campaign& c, const std::string& filter) {
  const DispersionSampler sampler = make_sampler(c);
  const SharedTruth shared = make_shared_truth(c);
  double sum = 0.0;
  for (std::uint64_t r = 0; r < c.runs; ++r) sum += run_one(c, sampler, r, shared).filter(filter).nees_prior_mean;
  return sum / static_cast<double>(c.runs);
}

std::vector<BlockConsistency> consistency(const Campaign& c, const std::string& filter) {
  const DispersionSampler sampler = make_sampler(c);
  const SharedTruth shared = make_shared_truth(c);
  std::vector<double> sum;   // epochs × blocks
  std::vector<double> full;  // epochs: the whole state's NEES (its cross-covariances too)
  std::vector<double> inertial;  // epochs: the 21 inertial states' NEES (their marginal)
  std::vector<BlockConsistency> out;
  std::size_t K = 0, B = 0;
  for (std::uint64_t r = 0; r < c.runs; ++r) {
    const RunResult res = run_one(c, sampler, r, shared);
    EXPECT_EQ(res.status, RunStatus::ok) << res.reason;
    const FilterRun& f = res.filter(filter);
    if (out.empty()) {
      B = static_cast<std::size_t>(f.num_blocks());
      K = static_cast<std::size_t>(f.recorded);
      for (const StateBlock& b : f.layout.blocks()) out.push_back({b.name, b.size, 0.0, 0.0});
      sum.assign(K * B, 0.0);
      full.assign(K, 0.0);
      inertial.assign(K, 0.0);
    }
    for (std::size_t k = 0; k < K * B; ++k) sum[k] += f.nees_block[k];
    for (std::size_t k = 0; k < K; ++k) full[k] += f.nees[k];
    for (std::size_t k = 0; k < K; ++k) inertial[k] += f.nees_inertial[k];
  }
  // Each statistic from its per-epoch sums over the runs: the time average of the ANEES and the
  // share of the epochs inside the 99.9 % bounds of its dimension.
  const double N = static_cast<double>(c.runs);
  const auto score = [&](BlockConsistency& w, const auto& epoch_sum) {
    const analysis::ChiSquareBounds bounds = analysis::average_chi2_bounds(w.dim, static_cast<std::int64_t>(c.runs), 0.999);
    for (std::size_t k = 0; k < K; ++k) {
      const double a = epoch_sum(k) / N;
      w.anees += a / static_cast<double>(K);
      w.inside += a >= bounds.lo && a <= bounds.hi ? 1.0 / static_cast<double>(K) : 0.0;
    }
  };
  for (std::size_t b = 0; b < B; ++b) score(out[b], [&](std::size_t k) { return sum[k * B + b]; });
  // Over the whole state, returned after the layout's blocks: "total", the full NEES (the
  // cross-covariances of the blocks included: the criterion), "block_sum", the sum of
  // the blocks' NEES (what the full one would be were the blocks' errors independent), and
  // "inertial", the 21 inertial states' NEES (their marginal).
  int dim = 0;
  for (const BlockConsistency& b : out) dim += b.dim;
  BlockConsistency whole{"total", dim, 0.0, 0.0}, block_sum{"block_sum", dim, 0.0, 0.0};
  BlockConsistency ins{"inertial", std::min(dim, nav::kNumStates), 0.0, 0.0};
  score(whole, [&](std::size_t k) { return full[k]; });
  score(block_sum, [&](std::size_t k) {
    double s = 0.0;
    for (std::size_t b = 0; b < B; ++b) s += sum[k * B + b];
    return s;
  });
  score(ins, [&](std::size_t k) { return inertial[k]; });
  for (const BlockConsistency* w : {&whole, &block_sum, &ins}) {
    std::printf("  %s %-12s dim %2d  ANEES %7.3f  inside 99.9%% bounds %5.1f %%\n", filter.c_str(), w->block.c_str(),
                w->dim, w->anees, 100.0 * w->inside);
  }
  out.push_back(whole);
  out.push_back(block_sum);
  out.push_back(ins);
  return out;
}

std::vector<BlockConsistency> egi_consistency(const Campaign& c) { return consistency(c, "egi"); }

const BlockConsistency& block(const std::vector<BlockConsistency>& v, const std::string& name) {
  return *std::find_if(v.begin(), v.end(), [&](const BlockConsistency& b) { return b.block == name; });
}

TEST(TightlyCoupledEgi, WithItsRangeErrorStatesItIsConsistentOnTheRealSkyWhereTheWhiteOneIsNot) {
  // GIVEN 100 runs of the matched tightly coupled EGI with range, multipath and common-rate states
  const std::vector<BlockConsistency> aug = egi_consistency(campaign(100, "tightly_coupled", "augmented"));
  for (const BlockConsistency& b : aug) {
    if (b.block == "total" || b.block == "block_sum" || b.block == "inertial") continue;
    std::printf("  %-12s dim %2d  ANEES %7.3f  inside 99.9%% bounds %5.1f %%\n", b.block.c_str(), b.dim, b.anees,
                100.0 * b.inside);
  }
  // THEN the whole filter (48 states) is consistent: its time-averaged ANEES within 15 % of 48
  // and inside the 99.9 % bounds at >= 90 % of the epochs (measured 48.40, 100 %; the sum of
  // its blocks' 49.44, 95 %; the 21 inertial states' 21.03, 100 %), and so is every block but
  // the accelerometer scale factors, a little optimistic (3.54, inside throughout)
  for (const char* name : {"total", "block_sum", "inertial", "pos", "vel", "att", "b_a", "b_g", "s_g", "clock_bias",
                           "clock_drift", "prr_common", "range_err", "range_mp"}) {
    const BlockConsistency& b = block(aug, name);
    EXPECT_NEAR(b.anees, b.dim, 0.15 * b.dim) << name;
    EXPECT_GE(b.inside, 0.90) << name;
  }
  EXPECT_NEAR(block(aug, "s_a").anees, 3.0, 0.2 * 3.0);
  // AND where the satellites fly the day's IGS final orbits and clocks while the receiver uses
  // the broadcast ephemerides, the range-error states carry the real orbit and clock errors
  // too, and are scored against them: the whole filter stays consistent
  const std::string sp3 = "\"../data/gnss/brdc1820.10n\"\n";
  std::string precise = campaign_text(100, "tightly_coupled", "augmented", "", "tcxo");
  precise.replace(precise.find(sp3), sp3.size(), sp3 + "truth_orbits = \"../data/gnss/igs15904.sp3\"\n");
  const std::vector<BlockConsistency> igs =
      egi_consistency(parse_campaign(precise, std::string(NAVMC_SOURCE_DIR) + "/campaigns/tc_test.toml"));
  std::printf("  IGS orbits: ANEES total %.2f (inside %.0f %%), range_err %.2f, inertial %.2f\n", block(igs, "total").anees,
              100.0 * block(igs, "total").inside, block(igs, "range_err").anees, block(igs, "inertial").anees);
  for (const char* name : {"total", "range_err", "inertial"}) {
    const BlockConsistency& b = block(igs, name);
    EXPECT_NEAR(b.anees, b.dim, 0.15 * b.dim) << name;
  }
  EXPECT_GE(block(igs, "total").inside, 0.90);
  // AND the white one (the Gauss–Markov residuals treated as white noise) is far optimistic
  const std::vector<BlockConsistency> white = egi_consistency(campaign(40, "tightly_coupled", "white"));
  std::printf("  white: ANEES pos %.2f, clock_bias %.2f\n", block(white, "pos").anees, block(white, "clock_bias").anees);
  EXPECT_GT(block(white, "pos").anees, 5.0 * 3.0);
  EXPECT_LT(block(white, "pos").inside, 0.1);
}

TEST(LooselyCoupledEgi, WithFixErrorStatesItIsConsistentOnTheRealSkyWhereTheWhiteOneIsNot) {
  // GIVEN the loosely coupled EGI on the same sky, its fix-error states following the
  // receiver's reported σ with the budget's τ (1800 s) for the position and white velocity
  // (the common rate error goes into the receiver's clock drift), a tenth of the reported
  // variance white (the code noise and multipath share of an SPS fix at mid elevations). Its
  // model is one Gauss–Markov process per axis plus white noise, which the fix error is only
  // where the receiver's multipath is white too: the matched world flies multipath_tau_s = 0.
  const auto lc = [](const std::string& model, const std::string& multipath_tau_s) {
    std::string t = campaign_text(100, "loosely_coupled", model, "", "tcxo");
    const std::string budget = "errors = \"sps_l1\"\n";
    t.replace(t.find(budget), budget.size(),
              budget + "tau_pos_s = 1800\ntau_vel_s = 0\nmultipath_tau_s = " + multipath_tau_s + "\n");
    const std::string egi = "[filters.egi]\n";
    t.replace(t.find(egi), egi.size(), egi + "aiding_white_fraction = 0.1\n");
    return parse_campaign(t, std::string(NAVMC_SOURCE_DIR) + "/campaigns/tc_test.toml");
  };
  const std::vector<BlockConsistency> aug = egi_consistency(lc("augmented", "0"));
  for (const BlockConsistency& b : aug) {
    if (b.block == "total" || b.block == "block_sum" || b.block == "inertial") continue;
    std::printf("  %-12s dim %2d  ANEES %7.3f  inside 99.9%% bounds %5.1f %%\n", b.block.c_str(), b.dim, b.anees,
                100.0 * b.inside);
  }
  // THEN the whole state (24, the blocks' cross-covariances included) is consistent, within
  // 15 % of 24 and inside its 99.9 % bounds at >= 90 % of the epochs (measured 23.79, 100 %),
  // and so are the 21 inertial states (their marginal: 20.91, 100 %), position, attitude,
  // velocity, the biases and the fix-error states
  for (const char* name : {"total", "block_sum", "inertial", "pos", "vel", "att", "b_a", "b_g", "gnss_pos_err"}) {
    const BlockConsistency& b = block(aug, name);
    EXPECT_NEAR(b.anees, b.dim, 0.15 * b.dim) << name;
    EXPECT_GE(b.inside, 0.90) << name;
  }
  // AND with the budget's 30 s multipath, which the model takes for white, the filter averages
  // the fixes as if their multipath were independent from second to second: the combination
  // the fixes measure (the INS position error plus the fix's Gauss–Markov part) turns
  // optimistic, and with it the whole state, though every block alone stays consistent
  const std::vector<BlockConsistency> mp30 = egi_consistency(lc("augmented", "30"));
  std::printf("  30 s multipath: ANEES total %.2f (inside %.0f %%), block_sum %.2f, pos %.2f, gnss_pos_err %.2f\n",
              block(mp30, "total").anees, 100.0 * block(mp30, "total").inside, block(mp30, "block_sum").anees,
              block(mp30, "pos").anees, block(mp30, "gnss_pos_err").anees);
  EXPECT_GT(block(mp30, "total").anees, 1.15 * 24.0);
  EXPECT_NEAR(block(mp30, "block_sum").anees, 24.0, 0.15 * 24.0);
  // AND the white loosely coupled EGI is optimistic by an order of magnitude
  const std::vector<BlockConsistency> white = egi_consistency(lc("white", "0"));
  std::printf("  white: ANEES pos %.2f\n", block(white, "pos").anees);
  EXPECT_GT(block(white, "pos").anees, 10.0 * 3.0);
  // (with no states beyond the 21 inertial ones, their NEES is the whole state's, bit for bit)
  EXPECT_EQ(block(white, "inertial").anees, block(white, "total").anees);
}

TEST(TightlyCoupledEgi, TheRadarFilterCarryingItsErrorsAsStatesIsConsistentWhereTheWhiteOneIsNot) {
  // GIVEN the tightly coupled EGI (with its states) at 10 Hz aiding the radar filter, which
  // carries the EGI's output errors and its sensor errors as states moved by the EGI's reported
  // error transition
  const auto chain = [](const std::string& radar, bool sensor_states = true, const std::string& vibration = "off") {
    std::string t = campaign_text(100, "tightly_coupled", "augmented", "", "tcxo");
    const std::string rate = "mode = \"tightly_coupled\"\nrate_hz = 1\n";
    t.replace(t.find(rate), rate.size(), "mode = \"tightly_coupled\"\nrate_hz = 10\ntau_s = 1000\n");
    const std::string r = "[filters.radar]\n";
    t.replace(t.find(r), r.size(),
              r + "aiding_errors = \"" + radar + "\"\naiding_white_fraction = 0.1\negi_sensor_states = " +
                  (sensor_states ? "true" : "false") + "\n");
    const std::string egi = "[sensors.egi]\n";
    t.replace(t.find(egi), egi.size(), "[sensors.radar_imu]\nvibration = \"" + vibration + "\"\n" + egi);
    return parse_campaign(t, std::string(NAVMC_SOURCE_DIR) + "/campaigns/tc_test.toml");
  };
  const std::vector<BlockConsistency> aug = consistency(chain("augmented"), "radar");
  for (const BlockConsistency& b : aug) {
    if (b.block == "total" || b.block == "block_sum" || b.block == "inertial") continue;
    std::printf("  radar %-12s dim %2d  ANEES %7.3f  inside 99.9%% bounds %5.1f %%\n", b.block.c_str(), b.dim, b.anees,
                100.0 * b.inside);
  }
  // THEN the 21 inertial states (their marginal) and the sum of the blocks' NEES are each
  // within 15 % of their dimension and inside the 99.9 % bounds at >= 90 % of the epochs
  // (measured 19.44, 98 %; 40.55, 99 %), and so is every block but the gyro biases (2.57, inside
  // at 82 %) and the EGI's accelerometer scale factors (3.55): within 20 %
  for (const char* name : {"inertial", "block_sum", "pos", "vel", "att", "b_a", "s_a", "s_g", "egi_pos_err", "egi_vel_err",
                           "egi_att_err", "egi_ba_err", "egi_bg_err", "egi_sg_err"}) {
    const BlockConsistency& b = block(aug, name);
    EXPECT_NEAR(b.anees, b.dim, 0.15 * b.dim) << name;
    EXPECT_GE(b.inside, 0.90) << name;
  }
  for (const char* name : {"b_g", "egi_sa_err"}) {
    EXPECT_NEAR(block(aug, name).anees, 3.0, 0.2 * 3.0) << name;
    EXPECT_GE(block(aug, name).inside, 0.75) << name;
  }
  // AND the whole state's (the blocks' cross-covariances included) is below (33.71 of 42,
  // inside at 0 %): the radar measures its own errors less the EGI's output errors, nine
  // combinations, without noise in this world (the EGI's output reaches it exactly). A filter
  // with R > 0 leaves a fraction (1 − K)/(2 − K) ≤ ½ of its claimed variance in each such
  // direction (K its gain there), so the whole state can reach at most 42 − 9/2 = 37.5 here
  EXPECT_LT(block(aug, "total").anees, 37.5);
  EXPECT_GT(block(aug, "total").anees, 0.8 * 42.0);
  // AND the a priori NEES (just before each update, once the message has moved the EGI-error
  // states by its reported transition) tells the same story, within 15 % of the posterior's
  // (measured 35.48 against 33.71; scored before that transition, against the new message's
  // errors, the summary's median of the runs' mean a priori NEES was 85.05 where the posterior
  // was 35.06, the radar's accelerometer biases then matched at 100 s)
  const double prior = prior_anees(chain("augmented"), "radar");
  std::printf("  radar a priori: mean NEES %.2f (posterior %.2f)\n", prior, block(aug, "total").anees);
  EXPECT_NEAR(prior / block(aug, "total").anees, 1.0, 0.15);
  // AND where the station shakes (the nose vibration, the paper's scenario), the hand-over
  // carries the station's motion, which the filter models as its mode states: the whole state
  // (48) is consistent: within 15 % and inside its 99.9 % bounds at >= 90 % of the epochs
  // (measured 47.63, 91 %), and so are the inertial states (20.25, 100 %); the modes are within
  // 20 % (6.95 of 6)
  const std::vector<BlockConsistency> nose = consistency(chain("augmented", true, "nose"), "radar");
  std::printf("  radar with the nose vibration: ANEES total %.2f (inside %.0f %%), inertial %.2f (%.0f %%), radar_modes %.2f\n",
              block(nose, "total").anees, 100.0 * block(nose, "total").inside, block(nose, "inertial").anees,
              100.0 * block(nose, "inertial").inside, block(nose, "radar_modes").anees);
  for (const char* name : {"total", "inertial"}) {
    const BlockConsistency& b = block(nose, name);
    EXPECT_NEAR(b.anees, b.dim, 0.15 * b.dim) << name;
    EXPECT_GE(b.inside, 0.90) << name;
  }
  EXPECT_NEAR(block(nose, "radar_modes").anees, 6.0, 0.2 * 6.0);
  // AND without the EGI's sensor errors as states its output errors are taken for a Markov
  // sequence: the tilt and the horizontal accelerometer biases turn optimistic
  const std::vector<BlockConsistency> nine = consistency(chain("augmented", false), "radar");
  std::printf("  radar without the EGI's sensor states: ANEES att %.3f, b_a %.3f, egi_att_err %.3f, inertial %.3f\n",
              block(nine, "att").anees, block(nine, "b_a").anees, block(nine, "egi_att_err").anees,
              block(nine, "inertial").anees);
  EXPECT_GT(block(nine, "att").anees, 1.15 * 3.0);
  EXPECT_GT(block(nine, "b_a").anees, 1.15 * 3.0);
  EXPECT_GT(block(nine, "inertial").anees, 1.15 * 21.0);
  // AND the white radar filter on the same chain is optimistic by orders of magnitude
  const std::vector<BlockConsistency> white = consistency(chain("white"), "radar");
  std::printf("  radar white: ANEES pos %.1f, att %.1f\n", block(white, "pos").anees, block(white, "att").anees);
  EXPECT_GT(block(white, "pos").anees, 100.0 * 3.0);
}

/// Per run: the largest EGI position error [m] over the record epochs in [t0, t1) s.
std::vector<double> max_position_error(const Campaign& c, double t0, double t1) {
  const DispersionSampler sampler = make_sampler(c);
  const SharedTruth shared = make_shared_truth(c);
  std::vector<double> out;
  for (std::uint64_t r = 0; r < c.runs; ++r) {
    const RunResult res = run_one(c, sampler, r, shared);
    EXPECT_EQ(res.status, RunStatus::ok) << res.reason;
    const FilterRun& f = res.filter("egi");
    const auto n = static_cast<std::size_t>(f.states());
    double worst = 0.0;
    for (std::size_t k = 0; k < static_cast<std::size_t>(f.recorded); ++k) {
      const double t = static_cast<double>(k + 1);  // the record epochs are 1, 2, … s
      if (t < t0 || t >= t1) continue;
      worst = std::max(worst, std::hypot(f.error[k * n], f.error[k * n + 1], f.error[k * n + 2]));
    }
    out.push_back(worst);
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(TightlyCoupledEgi, WithTwoSatellitesItKeepsNavigatingWhereTheLooselyCoupledOneCoasts) {
  // GIVEN 60 s with only the two highest satellites tracked, a receiver with an oven-controlled
  // oscillator (a TCXO's clock drift, σ 1.4 m/s after 60 s unaided, uses up one of the two)
  const std::string two = "[[scenario.gnss_events]]\nkind = \"keep\"\nkeep = 2\nstart_s = 20\nduration_s = 60\n";
  const auto median = [](const std::vector<double>& v) { return v[v.size() / 2]; };
  const std::vector<double> lc = max_position_error(campaign(20, "loosely_coupled", "white", two, "ocxo"), 20, 80);
  const std::vector<double> tc = max_position_error(campaign(20, "tightly_coupled", "augmented", two, "ocxo"), 20, 80);
  const std::vector<double> all = max_position_error(campaign(20, "tightly_coupled", "augmented", "", "ocxo"), 20, 80);
  const std::vector<double> tcxo = max_position_error(campaign(20, "tightly_coupled", "augmented", two), 20, 80);
  std::printf("max position error over the 60 s, median of 20 runs: loosely coupled %.2f m (no fix: the free INS), "
              "tightly coupled %.2f m (TCXO: %.2f m; all satellites: %.2f m)\n",
              median(lc), median(tc), median(tcxo), median(all));
  // THEN the loosely coupled EGI coasts (several times its aided error), the tightly coupled
  // one keeps the two satellites' lines of sight and drifts only across them
  EXPECT_GT(median(lc), 3.0 * median(all));
  EXPECT_LT(median(tc), 0.7 * median(lc));
  EXPECT_LT(median(tcxo), median(lc));
}

TEST(TightlyCoupledEgi, ASatelliteWithA50MetreStepIsRejectedAtItsFirstEpochAndRecorded) {
  // GIVEN a 50 m step on the highest satellite's pseudorange from t = 50 s, 100 runs
  const Campaign c = campaign(100, "tightly_coupled", "augmented",
                              "[[scenario.gnss_events]]\nkind = \"step\"\nprn = 0\nstep_m = 50\nstart_s = 50\n"
                              "duration_s = 30\n");
  const DispersionSampler sampler = make_sampler(c);
  const SharedTruth shared = make_shared_truth(c);
  RunOptions full;
  full.full_rate = true;
  int caught = 0, false_alarms = 0;
  for (std::uint64_t r = 0; r < c.runs; ++r) {
    const RunResult res = run_one(c, sampler, r, shared, full);
    ASSERT_EQ(res.status, RunStatus::ok) << res.reason;
    const FilterRun& f = res.filter("egi");
    // WHEN the pseudoranges of the step's first epoch are looked at
    bool rejected_at_step = false;
    std::int64_t rejected = 0;
    for (int ty = 0; ty < f.num_types(); ++ty) {
      const FilterRun::Full::Innovations& in = f.full->innovations[static_cast<std::size_t>(ty)];
      const bool pseudorange = f.types[static_cast<std::size_t>(ty)].name.rfind("pr_", 0) == 0;
      for (std::size_t u = 0; u < in.t_s.size(); ++u) {
        if (!in.rejected[u]) continue;
        if (pseudorange && in.t_s[u] == 50.0) rejected_at_step = true;
        if (in.t_s[u] < 50.0) ++false_alarms;
      }
      rejected += f.rejected_count[static_cast<std::size_t>(ty)];
    }
    // THEN one is skipped at t = 50 s, and the run's counts record it
    caught += rejected_at_step ? 1 : 0;
    EXPECT_GE(rejected, rejected_at_step ? 1 : 0);
  }
  std::printf("50 m step rejected at its first epoch in %d of %d runs; %d rejections before it\n", caught,
              static_cast<int>(c.runs), false_alarms);
  EXPECT_GE(caught, 99);
  EXPECT_LE(false_alarms, 2);
}

}  // namespace
}  // namespace navmc::engine
