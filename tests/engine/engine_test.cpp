// The campaign engine end to end: results do not depend on the thread count, an interrupted
// campaign resumed equals an uninterrupted one, a run reproduced alone equals its row, failing
// runs are recorded and the campaign goes on, and the statistics state survives checkpoints.

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "analysis/consistency.hpp"
#include "engine/campaign.hpp"
#include "engine/io/hdf5.hpp"
#include "engine/pipeline.hpp"
#include "engine/results.hpp"
#include "engine/runner.hpp"
#include "engine/summary.hpp"
#include "earth/earth.hpp"
#include "nav/strapdown.hpp"

namespace navmc::engine {
namespace {

namespace fs = std::filesystem;

/// A short campaign (20 s of the paper's weave) with dispersions of every kind of target.
std::string campaign_text(int runs, const std::string& extra = "") {
  return "[campaign]\nname = \"engine_test\"\nruns = " + std::to_string(runs) +
         "\nseed = 77\nsampling = \"latin_hypercube\"\n"
         "[scenario]\nduration_s = 20.0\n"
         "[sensors.egi]\nrate_hz = 10\n"
         "[record]\ntimeseries_rate_hz = 1\nfull_timeseries_runs = 5\n"
         "[analysis]\ngroup_by = [\"sensors.radar_imu.grade\", \"filters.radar.process_noise_scale\", "
         "\"truth.sensors.radar_imu.lever_arm_m[2]\"]\ngroup_bins = 3\n"
         "[dispersions]\n"
         "\"truth.sensors.radar_imu.lever_arm_m\" = { normal = { mean = [6.2, 0.0, 0.4], sigma = [0.01, 0.01, 0.01] } }\n"
         "\"sensors.radar_imu.grade\" = { choice = [\"tactical_mems\", \"tactical_rlg\"], weights = [0.7, 0.3] }\n"
         "\"filters.radar.process_noise_scale\" = { lognormal = { mu = 0.0, sigma = 0.2 } }\n" +
         extra;
}

fs::path temp_file(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("navmc_engine_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

CampaignOutcome run(const Campaign& c, const fs::path& out, int threads, const std::atomic<bool>* stop = nullptr,
                    std::function<void(const Progress&)> progress = {}, bool resume = false) {
  RunnerOptions o;
  o.output = out;
  o.threads = threads;
  o.overwrite = !resume;
  o.resume = resume;
  o.info = {"test", "test"};
  o.stop = stop;
  o.on_progress = std::move(progress);
  o.checkpoint_runs = 16;
  return run_campaign(c, o);
}

/// Bit-for-bit equality of every dataset under `group` in both files; returns the paths that differ.
std::vector<std::string> differences(const fs::path& pa, const fs::path& pb, const std::string& group) {
  const io::File a = io::File::open_read_only(pa);
  const io::File b = io::File::open_read_only(pb);
  const std::vector<std::string> in_a = io::dataset_paths(a, group), in_b = io::dataset_paths(b, group);
  std::vector<std::string> diff;
  if (in_a != in_b) diff.push_back(group + " (different dataset lists)");
  for (const std::string& p : in_a) {
    if (io::exists(b, p) && !io::datasets_identical(io::Dataset::open(a, p), io::Dataset::open(b, p))) {
      diff.push_back(p);
    }
  }
  return diff;
}

TEST(CampaignEngine, ThreadCountDoesNotChangeAnyResult) {
  // GIVEN a 200-run Latin hypercube campaign
  const Campaign c = parse_campaign(campaign_text(200), "engine_test.toml");
  const fs::path one = temp_file("j1.h5"), two = temp_file("j2.h5");
  // WHEN it runs on one thread and on two
  const CampaignOutcome r1 = run(c, one, 1);
  const CampaignOutcome r2 = run(c, two, 2);
  // THEN every run ends and /runs, /stats, /groups and /timeseries are bit-identical
  EXPECT_EQ(r1.counts.total(), 200u);
  EXPECT_EQ(r2.counts.total(), 200u);
  EXPECT_EQ(r1.counts.ok, 200u) << "diverged " << r1.counts.diverged << " failed " << r1.counts.failed;
  for (const char* g : {"/runs", "/stats", "/groups", "/timeseries"}) {
    const auto d = differences(one, two, g);
    EXPECT_TRUE(d.empty()) << g << ": " << d.size() << " datasets differ, first " << (d.empty() ? "" : d[0]);
  }
  std::printf("200 runs: 1 thread %.3f s (%.2f ms/run), 2 threads %.3f s, speed-up %.2f\n", r1.wall_s,
              1e3 * r1.wall_s / 200.0, r2.wall_s, r1.wall_s / r2.wall_s);
}

TEST(CampaignEngine, InterruptedAndResumedEqualsUninterrupted) {
  const Campaign c = parse_campaign(campaign_text(120), "engine_test.toml");
  const fs::path whole = temp_file("whole.h5"), parts = temp_file("parts.h5");
  run(c, whole, 2);
  // GIVEN a campaign stopped after ~50 runs (as SIGINT does: the runs in flight finish)
  std::atomic<bool> stop{false};
  const CampaignOutcome first =
      run(c, parts, 2, &stop, [&](const Progress& p) { if (p.done >= 50) stop.store(true); });
  ASSERT_TRUE(first.interrupted);
  ASSERT_LT(first.runs_in_file, 120u);
  {
    const io::File f = io::File::open_read_only(parts);
    EXPECT_EQ(io::read_attribute_string(f, "status"), "interrupted");
    EXPECT_EQ(io::read_attribute_uint64(f, "runs_committed"), first.runs_in_file);
  }
  // WHEN it is resumed
  const CampaignOutcome second = run(c, parts, 1, nullptr, {}, true);
  // THEN exactly the missing runs were executed and the file equals the uninterrupted one
  EXPECT_EQ(second.executed, 120u - first.runs_in_file);
  EXPECT_FALSE(second.interrupted);
  for (const char* g : {"/runs", "/stats", "/groups", "/timeseries"}) {
    const auto d = differences(whole, parts, g);
    EXPECT_TRUE(d.empty()) << g << ": " << d.size() << " datasets differ, first " << (d.empty() ? "" : d[0]);
  }
  // AND resuming a complete file runs nothing
  const CampaignOutcome third = run(c, parts, 1, nullptr, {}, true);
  EXPECT_TRUE(third.already_complete);
  EXPECT_EQ(third.executed, 0u);
}

TEST(CampaignEngine, GroupedStatisticsAreThoseOfTheGroupsRunsAlone) {
  // GIVEN a campaign grouped by a choice, by quantile bins of a continuous target and of a
  // vector component, written with every run
  const Campaign c = parse_campaign(campaign_text(24), "engine_test.toml");
  const DispersionSampler sampler = make_sampler(c);
  const SharedTruth shared = make_shared_truth(c);
  std::vector<RunResult> runs;
  for (std::uint64_t r = 0; r < c.runs; ++r) runs.push_back(run_one(c, sampler, r, shared));
  const fs::path all = temp_file("groups_all.h5");
  {
    auto w = ResultsWriter::create(all, c, {"test", "test"}, true);
    for (const RunResult& r : runs) w->add(r);
    w->finish();
  }
  const io::File fa = io::File::open_read_only(all);
  const std::vector<std::string> groupings = io::child_names(io::Group::open(fa, "groups"));
  ASSERT_EQ(groupings.size(), 3u);
  int compared = 0;
  for (const std::string& name : groupings) {
    const io::Group g = io::Group::open(fa, "groups/" + name);
    const std::vector<std::int64_t> group = io::read_dataset<std::int64_t>(fa, "runs/group/" + name).data;
    const std::size_t G = io::read_dataset<std::string>(g, "label").data.size();
    ASSERT_GE(G, 2u) << name;
    for (std::size_t k = 0; k < G; ++k) {
      // WHEN the group's runs alone, in index order, are written as a campaign of their own
      std::vector<RunResult> mine;
      for (const RunResult& r : runs) {
        if (group.at(r.run) == static_cast<std::int64_t>(k)) mine.push_back(run_one(c, sampler, r.run, shared));
      }
      if (mine.empty()) continue;
      const fs::path part = temp_file("groups_part.h5");
      {
        auto w = ResultsWriter::create(part, c, {"test", "test"}, true);
        for (std::size_t i = 0; i < mine.size(); ++i) {
          mine[i].run = i;  // consecutive indices, the same order
          w->add(mine[i]);
        }
        w->finish();
      }
      // THEN the group's statistics are that campaign's /stats, bit for bit
      const io::File fp = io::File::open_read_only(part);
      const std::string gk = "groups/" + name + "/" + std::to_string(k);
      EXPECT_EQ(io::read_attribute_uint64(io::Group::open(fa, gk), "runs_ok"),
                io::read_attribute_uint64(io::Group::open(fp, "stats"), "runs_ok"));
      for (const std::string& p : io::dataset_paths(fp, "/stats")) {
        const std::string q = "/" + gk + p.substr(std::string("/stats").size());
        ASSERT_TRUE(io::exists(fa, q)) << q;
        EXPECT_TRUE(io::datasets_identical(io::Dataset::open(fa, q), io::Dataset::open(fp, p))) << q;
        ++compared;
      }
    }
  }
  std::printf("%d grouped datasets equal to their group's own statistics\n", compared);
  EXPECT_GT(compared, 100);
}

TEST(CampaignEngine, ResumeRefusesAnotherCampaign) {
  const Campaign c = parse_campaign(campaign_text(10), "engine_test.toml");
  const fs::path out = temp_file("other.h5");
  run(c, out, 1);
  const Campaign other = parse_campaign(campaign_text(10), "engine_test.toml", {"campaign.seed=78"});
  EXPECT_THROW(run(other, out, 1, nullptr, {}, true), ConfigError);
}

TEST(CampaignEngine, RunAloneAtFullRateReproducesItsMetrics) {
  // GIVEN run 7 of a campaign, once as the runner does it and once alone with full-rate series
  const Campaign c = parse_campaign(campaign_text(20), "engine_test.toml");
  const DispersionSampler sampler = make_sampler(c);
  const RunResult a = run_one(c, sampler, 7, make_shared_truth(c));
  RunOptions full;
  full.full_rate = true;
  const RunResult b = run_one(c, sampler, 7, SharedTruth{}, full);  // truth rebuilt, not shared
  // THEN the metrics and recorded series are bit-identical, and the full series has every update
  ASSERT_EQ(a.status, RunStatus::ok) << a.reason;
  EXPECT_EQ(std::memcmp(&a.filter("radar").nees_mean, &b.filter("radar").nees_mean, sizeof(double)), 0);
  EXPECT_EQ(a.filter("radar").error, b.filter("radar").error);
  EXPECT_EQ(a.filter("radar").sigma, b.filter("radar").sigma);
  for (std::size_t i = 0; i < a.filter("radar").blocks.size(); ++i) {
    EXPECT_EQ(a.filter("radar").blocks[i].rms, b.filter("radar").blocks[i].rms);
    EXPECT_EQ(a.filter("radar").blocks[i].max, b.filter("radar").blocks[i].max);
  }
  ASSERT_TRUE(b.filter("radar").full);
  EXPECT_EQ(b.filter("radar").full->t_s.size(), 200u);  // 20 s at 10 Hz
  EXPECT_EQ(a.filter("radar").recorded, 20);
  // AND the full series at the record epochs equals the recorded one
  for (std::size_t k = 0; k < 20; ++k) {
    const auto n = static_cast<std::size_t>(a.filter("radar").states());
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_EQ(b.filter("radar").full->error[(10 * k + 9) * n + i], a.filter("radar").error[k * n + i]);
    }
  }
}

TEST(CampaignEngine, ARerunHoldsTheTruthAndEveryInnovation) {
  // GIVEN run 7 of a campaign alone at full rate (what navmc rerun does)
  const Campaign c = parse_campaign(campaign_text(20), "engine_test.toml");
  const DispersionSampler sampler = make_sampler(c);
  RunOptions full;
  full.full_rate = true;
  const RunResult r = run_one(c, sampler, 7, make_shared_truth(c), full);
  ASSERT_EQ(r.status, RunStatus::ok) << r.reason;
  const FilterRun& f = r.filter("radar");
  ASSERT_TRUE(f.full);
  const FilterRun::Full& h = *f.full;
  // THEN every update of every type is there, once, with the NIS the run's metric averages
  ASSERT_EQ(h.innovations.size(), f.types.size());
  for (std::size_t i = 0; i < f.types.size(); ++i) {
    const FilterRun::Full::Innovations& in = h.innovations[i];
    const auto dim = static_cast<std::size_t>(f.types[i].dim);
    ASSERT_EQ(in.t_s.size(), static_cast<std::size_t>(f.nis_count[i])) << f.types[i].name;
    EXPECT_EQ(in.t_s.size(), 200u);  // 20 s at 10 Hz
    ASSERT_EQ(in.nu.size(), in.t_s.size() * dim);
    ASSERT_EQ(in.S.size(), in.t_s.size() * dim * dim);
    double sum = 0.0;
    for (std::size_t u = 0; u < in.t_s.size(); ++u) {
      // νᵀ S⁻¹ ν of the stored ν and S is the stored NIS
      const Eigen::Map<const Eigen::Matrix3d> S(&in.S[u * 9]);
      const Eigen::Map<const Eigen::Vector3d> nu(&in.nu[u * 3]);
      EXPECT_NEAR(nu.dot(S.llt().solve(nu)), in.nis[u], 1e-9 * in.nis[u]);
      EXPECT_EQ(in.rejected[u], 0);
      sum += in.nis[u];
    }
    EXPECT_NEAR(sum / static_cast<double>(in.t_s.size()), f.nis_mean[i], 1e-12 * f.nis_mean[i]);
  }
  // AND the truth and the estimate at every series epoch give the error: exactly the
  // difference in the sensor blocks, the NED offset (to first order) in position
  const auto n = static_cast<std::size_t>(f.states());
  ASSERT_EQ(h.truth.size(), h.t_s.size() * kStateColumns);
  ASSERT_EQ(h.estimate.size(), h.truth.size());
  for (std::size_t k = 0; k < h.t_s.size(); ++k) {
    const double* tr = &h.truth[k * kStateColumns];
    const double* es = &h.estimate[k * kStateColumns];
    for (std::size_t j = 9; j < 21; ++j) EXPECT_EQ(h.error[k * n + j], es[j] - tr[j]) << "row " << k << " col " << j;
    const earth::Radii radii = earth::radii(tr[0]);
    EXPECT_NEAR(h.error[k * n + 0], (es[0] - tr[0]) * (radii.meridian + tr[2]), 1e-4);
    EXPECT_NEAR(h.error[k * n + 2], -(es[2] - tr[2]), 1e-9);
  }
}

TEST(CampaignEngine, ARerunOfADivergedRunEndsWithTheRefusedInnovation) {
  // GIVEN a radar filter starved of measurement noise (R × 1e-9): its innovations leave the gate
  const Campaign c = parse_campaign(
      "[campaign]\nname = \"starved\"\nruns = 1\nseed = 1\n[scenario]\nduration_s = 10.0\n"
      "[sensors.egi]\nrate_hz = 10\n[filters.radar]\nr_inflation = 1e-9\n",
      "starved.toml");
  RunOptions full;
  full.full_rate = true;
  const RunResult r = run_one(c, make_sampler(c), 0, make_shared_truth(c), full);
  ASSERT_EQ(r.status, RunStatus::diverged) << r.reason;
  const FilterRun::Full& h = *r.filter("radar").full;
  // THEN exactly one innovation is marked refused, it is the last of its type, at the
  // divergence time, with a NIS beyond the gate the reason names
  int refused = 0;
  for (const FilterRun::Full::Innovations& in : h.innovations) {
    for (std::size_t u = 0; u < in.rejected.size(); ++u) {
      if (!in.rejected[u]) continue;
      ++refused;
      EXPECT_EQ(u + 1, in.rejected.size());
      EXPECT_DOUBLE_EQ(in.t_s[u], r.end_time_s);
      EXPECT_NE(r.reason.find(std::to_string(in.nis[u]).substr(0, 6)), std::string::npos) << r.reason;
    }
  }
  EXPECT_EQ(refused, 1);
}

TEST(CampaignEngine, FailingRunsAreRecordedAndTheCampaignGoesOn) {
  // GIVEN a grid over the radar filter's R inflation (1e-9 starves it of measurement noise:
  // its innovations blow through the gate, a divergence) and its covariance rate (30 Hz does
  // not divide 1 s into whole nanoseconds: a bad setting for that run)
  const std::string text =
      "[campaign]\nname = \"failing\"\nruns = 4\nseed = 1\nsampling = \"grid\"\n"
      "[scenario]\nduration_s = 10.0\n[sensors.egi]\nrate_hz = 10\n"
      "[dispersions]\n\"filters.radar.r_inflation\" = { grid = [1.0, 1e-9] }\n"
      "\"filters.radar.covariance_rate_hz\" = { grid = [10.0, 30.0] }\n";
  const Campaign c = parse_campaign(text, "failing.toml");
  const fs::path out = temp_file("failing.h5");
  // WHEN it runs
  const CampaignOutcome r = run(c, out, 2);
  // THEN every run is in the file with its status and reason, and the statistics count only ok runs
  EXPECT_EQ(r.counts.total(), 4u);
  EXPECT_EQ(r.counts.ok, 1u);
  EXPECT_EQ(r.counts.diverged, 1u);
  EXPECT_EQ(r.counts.failed, 2u);
  const io::File f = io::File::open_read_only(out);
  const auto status = io::read_dataset<std::uint8_t>(f, "runs/status").data;
  const auto reason = io::read_dataset<std::string>(f, "runs/reason").data;
  const auto end = io::read_dataset<double>(f, "runs/end_time_s").data;
  const auto rms = io::read_dataset<double>(f, "runs/radar/rms/pos").data;
  ASSERT_EQ(status.size(), 4u);
  EXPECT_EQ(status[0], 0);
  EXPECT_TRUE(reason[0].empty());
  EXPECT_TRUE(std::isfinite(rms[0]));
  EXPECT_EQ(status[1], 1);
  EXPECT_NE(reason[1].find("diverged"), std::string::npos) << reason[1];
  EXPECT_LT(end[1], 10.0);
  EXPECT_TRUE(std::isnan(rms[1]));
  for (std::size_t i : {2u, 3u}) {
    EXPECT_EQ(status[i], 2) << reason[i];
    EXPECT_NE(reason[i].find("covariance_rate_hz"), std::string::npos) << reason[i];
  }
  EXPECT_EQ(io::read_attribute_uint64(io::Group::open(f, "stats"), "runs_ok"), 1u);
  EXPECT_EQ(io::read_attribute_string(f, "status"), "complete");
}

TEST(CampaignEngine, StatisticsStateRoundTripsThroughACheckpoint) {
  analysis::EpochAccumulator a(4);
  analysis::ErrorEnvelopeAccumulator e(4, 2);
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 4; ++k) {
      a.add(r, k, 0.1 * (r + 1) + k);
      const double err[2] = {0.3 * r - k, 1e-3 * k}, sig[2] = {1.0 + r, 2.0};
      e.add(r, k, err, sig);
    }
  }
  analysis::EpochAccumulator a2 = analysis::EpochAccumulator::from_state(a.state());
  analysis::ErrorEnvelopeAccumulator e2 = analysis::ErrorEnvelopeAccumulator::from_state(e.state());
  EXPECT_EQ(a2.state().words, a.state().words);  // ExactSum::kWords per epoch
  EXPECT_EQ(e2.state().words, e.state().words);  // 3 · ExactSum::kWords per epoch and state
  a.add(3, 0, 5.0);
  a2.add(3, 0, 5.0);
  EXPECT_EQ(a.finalize(3).average, a2.finalize(3).average);
  EXPECT_EQ(a.state().words, a2.state().words);
  EXPECT_EQ(e.finalize().rms, e2.finalize().rms);
  EXPECT_EQ(e.finalize().mean_sigma, e2.finalize().mean_sigma);
  EXPECT_THROW(a2.add(3, 0, 1.0), ConfigError);  // the run bookkeeping came along too
  auto bad = a.state();
  bad.count.pop_back();
  EXPECT_THROW(analysis::EpochAccumulator::from_state(bad), ConfigError);
  auto short_words = a.state();
  short_words.words.pop_back();
  EXPECT_THROW(analysis::EpochAccumulator::from_state(short_words), ConfigError);
  auto bad_flags = e.state();
  bad_flags.words[analysis::ExactSum::kWords - 1] = 2;  // the flags word of cell 0's Σe: 0 or 1 only
  EXPECT_THROW(analysis::ErrorEnvelopeAccumulator::from_state(bad_flags), ConfigError);
}


TEST(CampaignEngine, SatelliteGnssEgiRunsAndTheEpochPlacesItAmongTheSatellites) {
  // GIVEN a loosely coupled EGI on the default satellite receiver (built-in constellation, the
  // paper's budget) and the flight's epoch dispersed over a day
  const std::string text =
      "[campaign]\nname = \"gnss\"\nruns = 6\nseed = 5\n"
      "[scenario]\nduration_s = 20.0\n[sensors.egi]\nmode = \"loosely_coupled\"\nrate_hz = 10\n"
      "[dispersions]\n\"scenario.epoch\" = { uniform_time = [\"2021-02-23T00:00:00Z\", \"2021-02-24T00:00:00Z\"] }\n";
  const Campaign c = parse_campaign(text, "gnss.toml");
  const DispersionSampler sampler = make_sampler(c);
  const SharedTruth shared = make_shared_truth(c);
  std::vector<double> pdop;
  for (std::uint64_t run = 0; run < c.runs; ++run) {
    const RunResult r = run_one(c, sampler, run, shared);
    // THEN every run has a fix every second and reports the receiver's geometry
    ASSERT_EQ(r.status, RunStatus::ok) << r.reason;
    EXPECT_EQ(r.gnss.fixes, 20);
    EXPECT_EQ(r.gnss.outages, 0);
    EXPECT_GE(r.gnss.mean_satellites, 5.0);
    EXPECT_GT(r.gnss.mean_pdop, 1.0);
    EXPECT_LT(r.gnss.mean_pdop, 6.0);
    pdop.push_back(r.gnss.mean_pdop);
    // AND the EGI filter's position error is of the budget's size (15 m per satellite × PDOP)
    EXPECT_LT(r.filter("egi").blocks[0].rms, 200.0);
    // AND a rerun is bit-identical
    const RunResult again = run_one(c, sampler, run, SharedTruth{});
    EXPECT_EQ(again.filter("egi").error, r.filter("egi").error);
    EXPECT_EQ(again.gnss.mean_pdop, r.gnss.mean_pdop);
  }
  // AND different epochs give different geometries
  std::sort(pdop.begin(), pdop.end());
  EXPECT_LT(pdop.front(), pdop.back());
}

TEST(CampaignEngine, NoSatellitesInViewIsAnOutageTheEgiCoastsThrough) {
  const std::string text =
      "[campaign]\nname = \"outage\"\nruns = 1\nseed = 5\n"
      "[scenario]\nduration_s = 10.0\n[sensors.egi]\nmode = \"loosely_coupled\"\nrate_hz = 10\n"
      "[sensors.gnss]\nmask_deg = 89.0\n";
  const Campaign c = parse_campaign(text, "outage.toml");
  const RunResult r = run_one(c, make_sampler(c), 0, make_shared_truth(c));
  ASSERT_EQ(r.status, RunStatus::ok) << r.reason;
  EXPECT_EQ(r.gnss.fixes, 0);
  EXPECT_EQ(r.gnss.outages, 10);
  EXPECT_TRUE(std::isnan(r.gnss.mean_pdop));
  EXPECT_EQ(r.filter("egi").nis_count[0], 0);
}


TEST(CampaignEngine, NoseVibrationEntersTheRadarTruthAndClosesThroughTheInverseIns) {
  // GIVEN the paper's 100 s flight with the nose vibration preset at the radar IMU station
  const std::string text = "[campaign]\nname = \"vib\"\nruns = 2\nseed = 3\n[sensors.egi]\nrate_hz = 10\n"
                           "[sensors.radar_imu]\nvibration = \"nose\"\n";
  const Campaign c = parse_campaign(text, "vib.toml");
  EXPECT_FALSE(radar_truth_shared(c));  // the vibration is drawn per run
  const std::shared_ptr<const BodyTruth> body = make_body_truth(c.nominal.scenario);
  SensorSpec still = c.nominal.truth;
  still.radar_vibration = SensorSpec::Vibration::off;
  const auto rigid = make_sensor_truth(*body, still);
  const auto shaking = make_sensor_truth(*body, c.nominal.truth, c.seed, 0);
  // THEN the station moves by the preset's millimetres (RMS of 1.5, 1.0 and 0.3 mm modes)
  double ss = 0.0;
  for (std::size_t k = 0; k < rigid->radar.size(); ++k) {
    ss += earth::ned_offset(rigid->radar[k].pos, shaking->radar[k].pos).squaredNorm();
  }
  const double rms = std::sqrt(ss / static_cast<double>(rigid->radar.size()));
  std::printf("nose vibration: station displacement rms %.2f mm\n", rms * 1e3);
  EXPECT_GT(rms, 1.0e-3);
  EXPECT_LT(rms, 3.0e-3);
  // AND inverse INS then strapdown reproduces the vibrating trajectory over the 100 s
  nav::StrapdownState s = nav::make_strapdown_state(shaking->radar.front());
  double worst = 0.0;
  for (std::size_t k = 0; k < shaking->radar_imu.size(); ++k) {
    nav::strapdown_step({}, s, shaking->radar_imu[k], to_seconds(body->period));
    worst = std::max(worst, earth::ned_offset(shaking->radar[k + 1].pos, s.pva.pos).norm());
  }
  std::printf("closure with vibration: max position error %.2e m over %zu steps\n", worst, shaking->radar_imu.size());
  EXPECT_LT(worst, 1e-2);  // the bound, 1 cm over 100 s
  // AND a run with it completes: the vibration on both sides, so the radar filter adds the
  // modes' motion (~0.1 m/s RMS at the station, against the EGI velocity's 0.03 m/s) to its R.
  const RunResult r = run_one(c, make_sampler(c), 0, make_shared_truth(c));
  ASSERT_EQ(r.status, RunStatus::ok) << r.reason;
  // AND with the vibration in the world only, the filter, not told of it, rejects the first
  // updates at its 1e-9 gate as a divergence.
  const Campaign world =
      parse_campaign(text + "[dispersions]\n\"filter.sensors.radar_imu.vibration\" = { choice = [\"off\"] }\n", "vib.toml");
  const RunResult gated = run_one(world, make_sampler(world), 0, make_shared_truth(world));
  EXPECT_EQ(gated.status, RunStatus::diverged) << "the filter not told of the vibration was expected to reject it";
}


// ---- the 6-DOF truth ------------------------------------------------------------------------------

/// The paper route on the 6-DOF F-16 in a 10 m/s westerly; `turbulence` for the Dryden severity.
std::string six_dof_text(int runs, const std::string& turbulence, const std::string& extra = "") {
  return "[campaign]\nname = \"six_dof\"\nruns = " + std::to_string(runs) +
         "\nseed = 11\n"
         "[scenario]\ntruth = \"aircraft_6dof\"\nduration_s = 20.0\n"
         "[scenario.wind]\nspeed_mps = 10.0\nfrom_deg = 270.0\nturbulence = \"" +
         turbulence +
         "\"\n"
         "[sensors.egi]\nrate_hz = 10\n"
         "[record]\ntimeseries_rate_hz = 1\nfull_timeseries_runs = 2\n" +
         extra;
}

/// Bitwise equality of two body truths (every sample's PVA and rates, and the increments).
bool same_truth(const BodyTruth& a, const BodyTruth& b) {
  if (a.body.size() != b.body.size() || a.egi_imu.size() != b.egi_imu.size()) return false;
  for (std::size_t k = 0; k < a.body.size(); ++k) {
    const aircraft::TruthSample &x = a.body[k], &y = b.body[k];
    if (x.t != y.t || x.pva.pos.lat != y.pva.pos.lat || x.pva.pos.lon != y.pva.pos.lon || x.pva.pos.h != y.pva.pos.h ||
        x.pva.v_eb_n != y.pva.v_eb_n || x.pva.q_b_n.coeffs() != y.pva.q_b_n.coeffs() || x.a_eb_n != y.a_eb_n ||
        x.omega_nb_b != y.omega_nb_b) {
      return false;
    }
  }
  for (std::size_t k = 0; k < a.egi_imu.size(); ++k) {
    const nav::ImuIncrement &x = a.egi_imu[k], &y = b.egi_imu[k];
    if (x.dv_ib_b != y.dv_ib_b || x.dtheta_ib_b != y.dtheta_ib_b) return false;
  }
  return a.w_gust_mps == b.w_gust_mps;
}

TEST(SixDofTruth, CampaignRunsEndToEndWithItsFlightInTheResults) {
  // GIVEN 6 runs of 20 s on the 6-DOF truth with light turbulence, a lever-arm survey error
  // and a dispersed (known) mounting of the radar IMU
  const Campaign c = parse_campaign(
      six_dof_text(6, "light",
                   "[dispersions]\n\"truth.sensors.radar_imu.lever_arm_m\" = { normal = { mean = [6.2, 0.0, 0.4], "
                   "sigma = 0.01 } }\n\"sensors.radar_imu.mount_deg\" = { normal = { mean = [0.0, 3.0, 1.0], "
                   "sigma = 0.5 } }\n"),
      "six_dof.toml");
  EXPECT_FALSE(radar_truth_shared(c));
  const fs::path out = temp_file("six_dof.h5");
  // WHEN the campaign runs
  const CampaignOutcome r = run(c, out, 2);
  // THEN every run flies, filters and ends ok, and the results carry each run's flight
  EXPECT_EQ(r.counts.ok, 6u) << "diverged " << r.counts.diverged << " failed " << r.counts.failed;
  const io::File f = io::File::open_read_only(out);
  const auto lateral = io::read_dataset<double>(f, "runs/flight/max_lateral_miss_m").data;
  const auto vertical = io::read_dataset<double>(f, "runs/flight/max_vertical_miss_m").data;
  const auto passed = io::read_dataset<std::int64_t>(f, "runs/flight/waypoints_passed").data;
  const auto complete = io::read_dataset<std::uint8_t>(f, "runs/flight/route_complete").data;
  const auto saturated = io::read_dataset<std::int64_t>(f, "runs/flight/saturated_steps").data;
  const auto residual = io::read_dataset<double>(f, "runs/flight/trim_residual").data;
  const auto rms = io::read_dataset<double>(f, "runs/radar/rms/pos").data;
  ASSERT_EQ(lateral.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) {
    // 20 s at 200 m/s is 4 km: the first waypoint (2.5 km north, on the track) is passed
    EXPECT_EQ(passed[i], 1) << i;
    EXPECT_EQ(complete[i], 0) << i;
    EXPECT_TRUE(std::isfinite(lateral[i]) && lateral[i] < 50.0) << i << ": " << lateral[i];
    EXPECT_TRUE(std::isfinite(vertical[i]) && vertical[i] < 20.0) << i << ": " << vertical[i];
    EXPECT_GE(saturated[i], 0) << i;
    EXPECT_LT(residual[i], 1e-3) << i;
    EXPECT_LT(rms[i], 5.0) << i;
    std::printf("6-DOF run %zu: first waypoint missed by %.2f m laterally, %.2f m vertically; %lld saturated steps; "
                "trim residual %.2e; radar position RMS %.3f m\n",
                i, lateral[i], vertical[i], static_cast<long long>(saturated[i]), residual[i], rms[i]);
  }
  // AND the flights differ (each run draws its own turbulence)
  EXPECT_NE(lateral[0], lateral[1]);
}

TEST(SixDofTruth, TurbulenceIsTheRunsOwnAndARerunIsBitIdentical) {
  const Campaign c = parse_campaign(six_dof_text(8, "moderate"), "six_dof.toml");
  const ScenarioSpec& sc = c.nominal.scenario;
  // GIVEN turbulence: nothing is shared between runs
  EXPECT_FALSE(trajectory_shared(c));
  const SharedTruth shared = make_shared_truth(c);
  EXPECT_EQ(shared.body, nullptr);
  EXPECT_EQ(shared.sensors, nullptr);
  // THEN the same run flies the same truth, bit for bit, and another run another one
  const auto a = make_body_truth(sc, c.seed, 3), b = make_body_truth(sc, c.seed, 3);
  const auto other = make_body_truth(sc, c.seed, 4);
  EXPECT_TRUE(same_truth(*a, *b));
  EXPECT_FALSE(same_truth(*a, *other));
  double max_dh = 0.0;
  for (std::size_t k = 0; k < a->body.size(); ++k) {
    max_dh = std::max(max_dh, std::abs(a->body[k].pva.pos.h - other->body[k].pva.pos.h));
  }
  std::printf("moderate turbulence: runs 3 and 4 differ by up to %.3f m in height over 20 s\n", max_dh);
  EXPECT_GT(max_dh, 1e-3);
  // AND a run repeated (the runner's way, and alone at full rate) reproduces its metrics bit for bit
  const DispersionSampler sampler = make_sampler(c);
  const RunResult r1 = run_one(c, sampler, 3, shared);
  RunOptions full;
  full.full_rate = true;
  const RunResult r2 = run_one(c, sampler, 3, SharedTruth{}, full);
  ASSERT_EQ(r1.status, RunStatus::ok) << r1.reason;
  EXPECT_EQ(r1.filter("radar").error, r2.filter("radar").error);
  EXPECT_EQ(r1.filter("radar").sigma, r2.filter("radar").sigma);
  EXPECT_EQ(std::memcmp(&r1.filter("radar").nees_mean, &r2.filter("radar").nees_mean, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(&r1.flight.max_lateral_miss_m, &r2.flight.max_lateral_miss_m, sizeof(double)), 0);
  EXPECT_EQ(r1.flight.saturated_steps, r2.flight.saturated_steps);
  EXPECT_TRUE(r1.flight.flown);
  const RunResult r4 = run_one(c, sampler, 4, shared);
  EXPECT_NE(r1.filter("radar").error, r4.filter("radar").error);
  // AND in still air the truth does not depend on the run, and is shared
  const Campaign still = parse_campaign(six_dof_text(8, "off"), "still.toml");
  EXPECT_TRUE(trajectory_shared(still));
  EXPECT_TRUE(same_truth(*make_body_truth(still.nominal.scenario, still.seed, 0),
                         *make_body_truth(still.nominal.scenario, still.seed, 5)));
  const SharedTruth s = make_shared_truth(still);
  ASSERT_NE(s.body, nullptr) << s.failure;
  EXPECT_NE(s.sensors, nullptr);
  EXPECT_TRUE(s.body->flight.flown);
}

TEST(SixDofTruth, GustDrivenNoseVibrationClosesThroughTheInverseIns) {
  // GIVEN the paper route's 100 s in moderate turbulence with the nose vibration at the radar IMU
  const std::string text = six_dof_text(2, "moderate", "[sensors.radar_imu]\nvibration = \"nose\"\n");
  const Campaign c = parse_campaign(text, "vib6.toml", {"scenario.duration_s=100"});
  const std::shared_ptr<const BodyTruth> body = make_body_truth(c.nominal.scenario, c.seed, 0);
  ASSERT_EQ(body->w_gust_mps.size(), body->body.size());
  double ss_gust = 0.0;
  for (double w : body->w_gust_mps) ss_gust += w * w;
  const double gust_rms = std::sqrt(ss_gust / static_cast<double>(body->w_gust_mps.size()));
  const auto shaking = make_sensor_truth(*body, c.nominal.truth, c.seed, 0);
  // THEN the gust drives the vibration: the same run in still air at the station (the same
  // random forcing, no gust input) moves differently
  BodyTruth calm = *body;
  calm.w_gust_mps.clear();
  const auto unforced = make_sensor_truth(calm, c.nominal.truth, c.seed, 0);
  double ss = 0.0;
  for (std::size_t k = 0; k < shaking->radar.size(); ++k) {
    ss += earth::ned_offset(unforced->radar[k].pos, shaking->radar[k].pos).squaredNorm();
  }
  const double gust_part = std::sqrt(ss / static_cast<double>(shaking->radar.size()));
  std::printf("moderate turbulence: vertical gust RMS %.2f m/s, its share of the station's motion %.3f mm RMS\n",
              gust_rms, gust_part * 1e3);
  EXPECT_GT(gust_rms, 0.3);
  EXPECT_GT(gust_part, 1e-5);
  // AND inverse INS then strapdown reproduces the radar IMU's trajectory over the 100 s
  nav::StrapdownState s = nav::make_strapdown_state(shaking->radar.front());
  nav::StrapdownState e = nav::make_strapdown_state(body->body.front().pva);
  double worst = 0.0, worst_vel = 0.0, worst_body = 0.0;
  for (std::size_t k = 0; k < shaking->radar_imu.size(); ++k) {
    nav::strapdown_step({}, s, shaking->radar_imu[k], to_seconds(body->period));
    nav::strapdown_step({}, e, body->egi_imu[k], to_seconds(body->period));
    worst = std::max(worst, earth::ned_offset(shaking->radar[k + 1].pos, s.pva.pos).norm());
    worst_vel = std::max(worst_vel, (shaking->radar[k + 1].v_eb_n - s.pva.v_eb_n).norm());
    worst_body = std::max(worst_body, earth::ned_offset(body->body[k + 1].pva.pos, e.pva.pos).norm());
  }
  std::printf("6-DOF closure, moderate turbulence, nose vibration: radar IMU max position error %.2e m "
              "(velocity %.2e m/s), CG %.2e m over %zu steps\n",
              worst, worst_vel, worst_body, shaking->radar_imu.size());
  EXPECT_LT(worst, 1e-2);  // the bound, 1 cm over 100 s
  EXPECT_LT(worst_body, 1e-2);
}

TEST(SixDofTruth, AFailedFlightIsAFailedRunAndTheCampaignGoesOn) {
  // GIVEN a grid over the start's airspeed: 200 m/s trims, 40 m/s cannot be trimmed at 10,000 ft
  const std::string text = six_dof_text(2, "off",
                                        "[dispersions]\n\"scenario.start.airspeed_mps\" = { grid = [200.0, 40.0] }\n") +
                           "";
  const Campaign c = parse_campaign(text, "fail6.toml", {"campaign.sampling=\"grid\""});
  const fs::path out = temp_file("fail6.h5");
  const CampaignOutcome r = run(c, out, 2);
  // THEN the second run is recorded as failed with the trim's reason, the first is ok
  EXPECT_EQ(r.counts.ok, 1u);
  EXPECT_EQ(r.counts.failed, 1u);
  const io::File f = io::File::open_read_only(out);
  const auto status = io::read_dataset<std::uint8_t>(f, "runs/status").data;
  const auto reason = io::read_dataset<std::string>(f, "runs/reason").data;
  const auto passed = io::read_dataset<std::int64_t>(f, "runs/flight/waypoints_passed").data;
  const auto lateral = io::read_dataset<double>(f, "runs/flight/max_lateral_miss_m").data;
  ASSERT_EQ(status.size(), 2u);
  EXPECT_EQ(status[0], 0) << reason[0];
  EXPECT_EQ(status[1], 2);
  EXPECT_NE(reason[1].find("trim"), std::string::npos) << reason[1];
  EXPECT_EQ(passed[1], 0);
  EXPECT_TRUE(std::isnan(lateral[1]));
  EXPECT_EQ(io::read_attribute_string(f, "status"), "complete");
  // AND a shared truth that cannot be flown (here: a still-air campaign whose nominal start
  // was made untrimmable after validation) fails every run with its reason instead of throwing
  Campaign still = parse_campaign(six_dof_text(2, "off"), "still.toml");
  still.nominal.scenario.six_dof.flight.start.airspeed_mps = 40.0;
  ASSERT_TRUE(trajectory_shared(still));
  const SharedTruth broken = make_shared_truth(still);
  EXPECT_EQ(broken.body, nullptr);
  EXPECT_NE(broken.failure.find("trim"), std::string::npos) << broken.failure;
  const RunResult failed = run_one(still, make_sampler(still), 1, broken);
  EXPECT_EQ(failed.status, RunStatus::failed);
  EXPECT_EQ(failed.reason, broken.failure);
  EXPECT_FALSE(failed.flight.flown);
}

TEST(CampaignEngine, UnscentedRadarFilterDropsIn) {
  // GIVEN the same campaign with the radar filter extended and, by one key, unscented: the same
  // truths, IMU errors and initial errors run by run (no stream depends on the estimator)
  const Campaign ekf = parse_campaign(campaign_text(4), "engine_test.toml");
  const Campaign ukf = parse_campaign(campaign_text(4), "engine_test.toml", {"filters.radar.type=\"ukf\""});
  ASSERT_EQ(ukf.nominal.radar_filter.type, nav::EstimatorType::ukf);
  const DispersionSampler se = make_sampler(ekf), su = make_sampler(ukf);
  const SharedTruth shared = make_shared_truth(ekf);
  for (std::uint64_t run = 0; run < 4; ++run) {
    const RunResult e = run_one(ekf, se, run, shared), u = run_one(ukf, su, run, shared);
    ASSERT_EQ(e.status, RunStatus::ok) << e.reason;
    ASSERT_EQ(u.status, RunStatus::ok) << u.reason;
    // THEN both write the same layout, and their position, velocity and attitude RMS agree
    // within 10 % (small errors: the linearization is good, and so is the unscented transform)
    const FilterRun &fe = e.filter("radar"), &fu = u.filter("radar");
    EXPECT_TRUE(fu.layout == fe.layout);
    for (const char* block : {"pos", "vel", "att"}) {
      const auto b = static_cast<std::size_t>(fe.layout.index_of(block));
      std::printf("run %llu %s RMS: ekf %.6g, ukf %.6g\n", static_cast<unsigned long long>(run), block,
                  fe.blocks.at(b).rms, fu.blocks.at(b).rms);
      EXPECT_NEAR(fu.blocks.at(b).rms, fe.blocks.at(b).rms, 0.1 * fe.blocks.at(b).rms) << block << " run " << run;
    }
    // AND an unscented run repeated alone is bit-identical
    const RunResult again = run_one(ukf, su, run, SharedTruth{});
    EXPECT_EQ(again.filter("radar").error, fu.error);
    EXPECT_EQ(std::memcmp(&again.filter("radar").nees_mean, &fu.nees_mean, sizeof(double)), 0);
  }
}

}  // namespace
}  // namespace navmc::engine

namespace navmc::engine {
namespace {

TEST(SummaryVerdicts, SayWhatTheBoundsMean) {
  // Most epochs above the upper bound: the errors are larger than P claims.
  EXPECT_EQ(chi2_verdict(0.3, 0.7, 0.0, 100), "optimistic");
  EXPECT_EQ(chi2_verdict(0.4, 0.0, 0.6, 100), "pessimistic");
  EXPECT_EQ(chi2_verdict(0.8, 0.1, 0.1, 100), "consistent");
  EXPECT_EQ(chi2_verdict(0.79, 0.2, 0.01, 100), "marginal");
  EXPECT_EQ(chi2_verdict(0.0, 0.0, 0.0, 0), "no data");
}

}  // namespace
}  // namespace navmc::engine
