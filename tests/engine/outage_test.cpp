/// Record epochs independent of the aiding, the a priori metrics, and aiding outages, run by
/// the library on the paper's kinematic case (campaigns/paper_case_kinematic.toml, built in):
///  - recording never touches a filter: a record rate finer than the aiding rate holds the
///    propagated estimate between updates, and its rows at the update epochs are the coarser
///    record's rows bit for bit; an outage changes nothing before its start;
///  - the a priori error (just before each update) sees the drift the a posteriori record
///    hides;
///  - over a 20 s EGI outage a navigation-grade radar IMU drifts decimetres and a consumer one
///    metres, as free-inertial error growth from what the filter knew at the outage's start
///    predicts.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "engine/builtin_campaigns.hpp"
#include "engine/campaign.hpp"
#include "engine/pipeline.hpp"
#include "imu/grades.hpp"

namespace navmc::engine {
namespace {

Campaign kinematic_case(std::vector<std::string> overrides) {
  return parse_campaign(builtin_campaign("paper_case_kinematic").text, "paper_case_kinematic", overrides);
}

std::vector<RunResult> run_all(const Campaign& c) {
  const DispersionSampler sampler = make_sampler(c);
  const SharedTruth shared = make_shared_truth(c);
  std::vector<RunResult> out;
  for (std::uint64_t r = 0; r < c.runs; ++r) {
    out.push_back(run_one(c, sampler, r, shared));
    EXPECT_EQ(out.back().status, RunStatus::ok) << out.back().reason;
  }
  return out;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// GIVEN a 1 Hz EGI (the radar filter's covariance at 10 Hz) WHEN recorded at 1 Hz and at 10 Hz
// THEN the 10 Hz record holds the propagated estimate between updates (aided = 0), its rows at
// the update epochs equal the 1 Hz record bit for bit, and the a priori position error (the top
// of the sawtooth) exceeds the a posteriori one (its bottom).
TEST(RecordEpochs, FinerThanTheAidingHoldThePropagatedEstimate) {
  const std::vector<std::string> base = {"sensors.egi.rate_hz=1", "scenario.duration_s=30.0"};
  std::vector<std::string> coarse = base, fine = base;
  coarse.push_back("record.timeseries_rate_hz=1");
  fine.push_back("record.timeseries_rate_hz=10");
  const std::vector<RunResult> a = run_all(kinematic_case(coarse)), b = run_all(kinematic_case(fine));
  const FilterRun &ra = a.at(0).filter("radar"), &rb = b.at(0).filter("radar");
  ASSERT_EQ(ra.recorded, 30);
  ASSERT_EQ(rb.recorded, 300);
  const auto n = static_cast<std::size_t>(ra.states());
  for (std::size_t k = 0; k < 30; ++k) {
    EXPECT_EQ(ra.aided[k], 1);
    for (std::size_t j = 0; j < 10; ++j) EXPECT_EQ(rb.aided[10 * k + j], j == 9 ? 1 : 0) << k << " " << j;
    for (std::size_t i = 0; i < n; ++i) {
      ASSERT_TRUE(same_bits(ra.error[k * n + i], rb.error[(10 * k + 9) * n + i])) << "epoch " << k << " state " << i;
      ASSERT_TRUE(same_bits(ra.sigma[k * n + i], rb.sigma[(10 * k + 9) * n + i])) << "epoch " << k << " state " << i;
    }
  }
  // The a priori metrics are over the updates, not the record: the same in both.
  EXPECT_TRUE(same_bits(ra.rms_prior[0], rb.rms_prior[0]));
  EXPECT_TRUE(same_bits(ra.nees_prior_mean, rb.nees_prior_mean));
  // 1 s of tactical-MEMS free inertial drift between updates: the a priori RMS is larger.
  EXPECT_GT(ra.rms_prior[0], 1.2 * ra.blocks[0].rms) << "a priori " << ra.rms_prior[0] << " m, a posteriori "
                                                     << ra.blocks[0].rms << " m";
  EXPECT_GT(rb.blocks[0].rms, ra.blocks[0].rms);  // the 10 Hz record sees part of the drift
}

// GIVEN one run with and one without a 5 s EGI outage at 20 s WHEN both fly THEN every record
// before 20 s is bit-identical (the outage touches nothing before it), the radar filter is not
// aided in [20, 25) s (250 outputs withheld), is aided again at 25 s, and the outage's drift
// was measured (its final error one of the samples of its max).
TEST(Outages, ChangeNothingBeforeTheirStartAndWithholdOnlyTheirMessages) {
  const std::vector<std::string> base = {"scenario.duration_s=30.0"};
  std::vector<std::string> cut = base;
  cut.push_back("scenario.outages=[{aiding=\"egi\",start_s=20.0,duration_s=5.0}]");
  const std::vector<RunResult> a = run_all(kinematic_case(base)), b = run_all(kinematic_case(cut));
  const FilterRun &ra = a.at(0).filter("radar"), &rb = b.at(0).filter("radar");
  ASSERT_EQ(rb.recorded, 1500);  // 50 Hz record, every epoch recorded in the outage too
  const auto n = static_cast<std::size_t>(ra.states());
  for (std::size_t k = 0; k < 999; ++k) {  // t = 0.02 … 19.98 s
    for (std::size_t i = 0; i < n; ++i) ASSERT_TRUE(same_bits(ra.error[k * n + i], rb.error[k * n + i])) << k;
  }
  for (std::size_t k = 999; k < 1249; ++k) EXPECT_EQ(rb.aided[k], 0) << "t = " << 0.02 * (k + 1);  // [20, 25) s
  EXPECT_EQ(rb.aided[1249], 1);                                                                     // 25 s: delivered
  EXPECT_EQ(a.at(0).egi_output.outputs - b.at(0).egi_output.outputs, 250);
  ASSERT_EQ(rb.outages.size(), 1u);
  EXPECT_TRUE(std::isfinite(rb.outages[0].final[0]));
  EXPECT_GE(rb.outages[0].max[0], rb.outages[0].final[0]);
}

/// [m/s²] standard gravity: the tilt and gyro-bias terms of the free-inertial error growth.
constexpr double kG_mps2 = 9.80665;
constexpr double kOutage_s = 20.0;  ///< [s] the outage's length T

/// What the physics test measures of one grade over several runs.
struct Drift {
  double measured_rms_m = 0.0;   ///< [m] √(mean over runs of ‖δp‖² at the outage's end, a priori)
  double predicted_rms_m = 0.0;  ///< [m] free-inertial growth of the filter's σ at the outage's start
  double filter_sigma_m = 0.0;   ///< [m] √(mean over runs of trace P_pos) at the outage's end
};

/// Flies `runs` runs of the kinematic case with the radar IMU of `grade` and a 20 s EGI outage
/// from 60 s. The prediction (Titterton & Weston §11.2, Groves §14.2 short-term free-inertial
/// error growth, independent terms added in quadrature per axis) starts from the filter's own
/// 1σ at the last update before the outage — what it has learned — and adds the grade's noise:
///   horizontal: σp² + (σv·T)² + (½σba·T²)² + (½·g·σtilt·T²)² + (g·σbg·T³/6)² + VRW²T³/3 + g²ARW²T⁵/20
///   vertical:   σp² + (σv·T)² + (½σba·T²)² + VRW²T³/3
/// (the tilt about E drives the N error and vice versa). The z scale-factor error acts on the
/// vertical specific force ≈ g like a z accelerometer bias the filter cannot tell from it: P
/// holds their sum's σ in a correlation the record does not keep, so it is left out with the
/// heading error, the Schuler feedback and the other correlations — the figure is an order of
/// magnitude. The filter's own σ at the outage's end (its P propagated through the outage with
/// its model of the grade) is the sharper prediction.
Drift outage_drift(const std::string& grade, int runs) {
  const Campaign c = kinematic_case({"campaign.runs=" + std::to_string(runs), "sensors.radar_imu.grade=" + grade,
                                     "scenario.outages=[{aiding=\"egi\",start_s=60.0,duration_s=20.0}]"});
  const imu::ImuErrorConfig imu = imu::grade_preset(grade, "grade").config;
  const double vrw = imu.accel.noise_density, arw = imu.gyro.noise_density, T = kOutage_s;
  Drift d;
  double measured2 = 0.0, predicted2 = 0.0, sigma2 = 0.0;
  for (const RunResult& r : run_all(c)) {
    const FilterRun& f = r.filter("radar");
    const auto n = static_cast<std::size_t>(f.states());
    // Record epochs at 50 Hz: k = 2998 is 59.98 s (the last update before the outage), 3998 is
    // 79.98 s (the last epoch inside it; its P is current: every aiding epoch brings P to it).
    const auto sig = [&](std::size_t k, const char* block, int axis) {
      return f.sigma[k * n + static_cast<std::size_t>(f.layout.at(block).offset + axis)];
    };
    const std::size_t k0 = 2998, k1 = 3998;
    EXPECT_EQ(f.aided[k0], 1);
    EXPECT_EQ(f.aided[k1], 0);
    for (int axis = 0; axis < 3; ++axis) {
      const auto sq = [](double x) { return x * x; };
      double var = sq(sig(k0, "pos", axis)) + sq(sig(k0, "vel", axis) * T) + sq(0.5 * sig(k0, "b_a", axis) * T * T) +
                   sq(vrw) * T * T * T / 3.0;
      if (axis < 2) {
        const int tilt = 1 - axis;  // δψ_E tilts the N channel, δψ_N the E channel
        var += sq(0.5 * kG_mps2 * sig(k0, "att", tilt) * T * T) + sq(kG_mps2 * sig(k0, "b_g", tilt) * T * T * T / 6.0) +
               sq(kG_mps2 * arw) * std::pow(T, 5) / 20.0;
      }
      predicted2 += var;
      sigma2 += sq(sig(k1, "pos", axis));
    }
    EXPECT_EQ(f.outages.size(), 1u);
    if (f.outages.empty()) continue;
    measured2 += f.outages[0].final[0] * f.outages[0].final[0];
  }
  d.measured_rms_m = std::sqrt(measured2 / runs);
  d.predicted_rms_m = std::sqrt(predicted2 / runs);
  d.filter_sigma_m = std::sqrt(sigma2 / runs);
  return d;
}

// GIVEN the paper's kinematic weave with a 20 s EGI outage from 60 s WHEN the radar IMU is
// navigation grade (HG9900 class: 25 µg, 0.0035 °/h) and consumer grade (9 mg turn-on, 180 °/h
// turn-on, 1 °/√h, 1000 µg/√Hz) THEN each grade's position error at the outage's end is within
// kSigmaFactor of the filter's own σ there and within kFactor of the free-inertial growth of
// what it knew at the start, and the consumer IMU drifts kMinRatio times or more further, the
// ratio the filters' σ predict within kSigmaFactor.
// Orders of magnitude from the presets alone (the filter's σ refines them): navigation
// ½·25 µg·T² ≈ 0.05 m, ½·g·(0.1 mrad tilt)·T² ≈ 0.2 m; consumer VRW·√(T³/3) ≈ 0.5 m,
// g·ARW·√(T⁵/20) ≈ 1.1 m, ½·0.5 mg·T² ≈ 1 m: decimetres against metres.
// Measured (seeds of the built-in campaign, 6 runs): navigation 0.27 m (filter σ 0.42 m,
// free-inertial 0.34 m), consumer 5.1 m (σ 8.8 m, free-inertial 11.9 m).
TEST(OutageDrift, NavigationGradeDecimetresConsumerMetresOver20s) {
  constexpr int kRuns = 6;              // each RMS over 6 runs (18 axes): ±20 % sampling scatter
  constexpr double kSigmaFactor = 2.5;  // a consistent filter gives 1; ±20 % scatter, a cautious P
  constexpr double kFactor = 3.0;       // the free-inertial model: correlations and heading left out
  constexpr double kMinRatio = 5.0;     // the grades' drift ratio physics predicts (≈ 10–20)
  const Drift nav = outage_drift("navigation", kRuns), con = outage_drift("consumer", kRuns);
  const auto within = [](double x, double prediction, double factor) {
    return x < factor * prediction && x > prediction / factor;
  };
  for (const auto& [d, grade] : {std::pair{nav, "navigation"}, std::pair{con, "consumer"}}) {
    EXPECT_TRUE(within(d.measured_rms_m, d.filter_sigma_m, kSigmaFactor))
        << grade << ": measured " << d.measured_rms_m << " m, filter σ " << d.filter_sigma_m << " m";
    EXPECT_TRUE(within(d.measured_rms_m, d.predicted_rms_m, kFactor))
        << grade << ": measured " << d.measured_rms_m << " m, free-inertial " << d.predicted_rms_m << " m";
  }
  const double measured = con.measured_rms_m / nav.measured_rms_m;
  EXPECT_GT(measured, kMinRatio) << "consumer " << con.measured_rms_m << " m / navigation " << nav.measured_rms_m << " m";
  EXPECT_GT(con.predicted_rms_m / nav.predicted_rms_m, kMinRatio);
  EXPECT_TRUE(within(measured, con.filter_sigma_m / nav.filter_sigma_m, kSigmaFactor))
      << measured << " vs the filters' " << con.filter_sigma_m / nav.filter_sigma_m;
  std::printf("20 s EGI outage, position error at its end (RMS over %d runs): navigation %.3f m (filter σ %.3f, "
              "free-inertial %.3f), consumer %.3f m (filter σ %.3f, free-inertial %.3f)\n",
              kRuns, nav.measured_rms_m, nav.filter_sigma_m, nav.predicted_rms_m, con.measured_rms_m,
              con.filter_sigma_m, con.predicted_rms_m);
}

}  // namespace
}  // namespace navmc::engine
