// Cost of one campaign run, on the paper's campaign (campaigns/paper_case.toml: the 6-DOF
// flight of 100 s in light turbulence, 100 Hz IMU, statistical EGI at 50 Hz aiding the radar
// filter with position, velocity and attitude, covariance at 10 Hz).
//   build/tools/bench/navmc_bench --benchmark_filter=Campaign
//
// - CampaignRunPaperCase: one run as paper_case.toml's runs are: the turbulence is the run's
//   own, so each run flies its 6-DOF truth, builds both IMUs' truth (inverse INS) and filters.
// - With the turbulence off (scenario.wind.turbulence = off) the body truth is shared:
//   CampaignRunSharedTruth also shares the radar IMU's true increments (no dispersion of its
//   true lever arm or mounting); CampaignRunOwnTruth builds its own radar truth (the dispersed
//   true lever arm, inverse INS); CampaignRunEgiAt10Hz is the shared case with the EGI (and so
//   the radar updates) at 10 Hz.

#include <benchmark/benchmark.h>

#include <map>
#include <string>
#include <vector>

#include "engine/campaign.hpp"
#include "engine/pipeline.hpp"

namespace {

using namespace navmc;

const engine::Campaign& paper_case(const std::vector<std::string>& overrides) {
  static std::map<std::vector<std::string>, engine::Campaign> cache;
  auto it = cache.find(overrides);
  if (it == cache.end()) {
    it = cache.emplace(overrides, engine::load_campaign(std::string(NAVMC_SOURCE_DIR) + "/campaigns/paper_case.toml",
                                                        overrides)).first;
  }
  return it->second;
}

enum class Truth { as_campaign, shared_body, shared_body_and_radar };

void run(benchmark::State& state, const engine::Campaign& c, Truth truth) {
  const engine::DispersionSampler sampler = engine::make_sampler(c);
  engine::SharedTruth shared;
  if (truth == Truth::as_campaign) {
    shared = engine::make_shared_truth(c);
  } else {
    shared.body = engine::make_body_truth(c.nominal.scenario, c.seed, 0);
    if (truth == Truth::shared_body_and_radar) shared.sensors = engine::make_sensor_truth(*shared.body, c.nominal.truth);
  }
  std::uint64_t run = 0;
  for (auto _ : state) {
    const engine::RunResult r = engine::run_one(c, sampler, run++ % c.runs, shared);
    if (r.status != engine::RunStatus::ok) state.SkipWithError(r.reason.c_str());
    benchmark::DoNotOptimize(r.filter("radar").nees_mean);
  }
}

const std::string kCalm = "scenario.wind.turbulence=off";
void CampaignRunPaperCase(benchmark::State& state) { run(state, paper_case({}), Truth::as_campaign); }
void CampaignRunSharedTruth(benchmark::State& state) { run(state, paper_case({kCalm}), Truth::shared_body_and_radar); }
void CampaignRunOwnTruth(benchmark::State& state) { run(state, paper_case({kCalm}), Truth::shared_body); }
void CampaignRunEgiAt10Hz(benchmark::State& state) {
  run(state, paper_case({kCalm, "sensors.egi.rate_hz=10"}), Truth::shared_body_and_radar);
}
// The radar filter with the EGI's output errors as 9 Gauss-Markov states (30 states), estimated
// and considered, against the same run with the white model (CampaignRunSharedTruth).
void CampaignRunRadarAugmented(benchmark::State& state) {
  run(state, paper_case({kCalm, "sensors.egi.tau_s=30", "filters.radar.aiding_errors=\"augmented\""}),
      Truth::shared_body_and_radar);
}
void CampaignRunRadarSchmidt(benchmark::State& state) {
  run(state, paper_case({kCalm, "sensors.egi.tau_s=30", "filters.radar.aiding_errors=\"schmidt\""}),
      Truth::shared_body_and_radar);
}

// The EGI's own filter on the built-in constellation (1 Hz GNSS, the EGI output at 50 Hz to the
// radar): loosely coupled (receiver PVT fixes), tightly coupled with its residuals white (23
// states: the clock), and tightly coupled with range, multipath and common-rate states (48).
const std::string kLoosely = "sensors.egi.mode=\"loosely_coupled\"";
const std::string kTightly = "sensors.egi.mode=\"tightly_coupled\"";
void CampaignRunLooselyCoupled(benchmark::State& state) {
  run(state, paper_case({kCalm, kLoosely}), Truth::shared_body_and_radar);
}
void CampaignRunTightlyCoupled(benchmark::State& state) {
  run(state, paper_case({kCalm, kTightly}), Truth::shared_body_and_radar);
}
void CampaignRunTightlyCoupledAugmented(benchmark::State& state) {
  run(state, paper_case({kCalm, kTightly, "filters.egi.aiding_errors=\"augmented\""}), Truth::shared_body_and_radar);
}

// And with the radar filter carrying the EGI's errors as states through the EGI's reported
// error transition (the EGI tracks its output errors' cross-covariance).
void CampaignRunTightlyCoupledRadarAugmented(benchmark::State& state) {
  run(state,
      paper_case({kCalm, kTightly, "filters.egi.aiding_errors=\"augmented\"", "sensors.egi.tau_s=1000",
                  "filters.radar.aiding_errors=\"augmented\"", "filters.radar.aiding_white_fraction=0.1"}),
      Truth::shared_body_and_radar);
}

// The same without the EGI's sensor errors among the radar filter's states (its 9 output errors only).
void CampaignRunTightlyCoupledRadarAugmentedOutputsOnly(benchmark::State& state) {
  run(state,
      paper_case({kCalm, kTightly, "filters.egi.aiding_errors=\"augmented\"", "sensors.egi.tau_s=1000",
                  "filters.radar.aiding_errors=\"augmented\"", "filters.radar.aiding_white_fraction=0.1",
                  "filters.radar.egi_sensor_states=false"}),
      Truth::shared_body_and_radar);
}

// The nose vibration at the radar IMU (its truth is the run's own: the modes are drawn per
// run): the radar filter with the modes as 6 states (29 with the gust's 2 in turbulence), or as
// white noise in R; and the paper case as it flies with it (turbulence: the gust's states).
const std::string kNose = "sensors.radar_imu.vibration=\"nose\"";
void CampaignRunVibrationStates(benchmark::State& state) { run(state, paper_case({kCalm, kNose}), Truth::shared_body); }
void CampaignRunVibrationWhite(benchmark::State& state) {
  run(state, paper_case({kCalm, kNose, "filters.radar.vibration_model=\"white\""}), Truth::shared_body);
}
void CampaignRunPaperCaseVibration(benchmark::State& state) { run(state, paper_case({kNose}), Truth::as_campaign); }

BENCHMARK(CampaignRunPaperCase)->Unit(benchmark::kMillisecond);
BENCHMARK(CampaignRunVibrationStates)->Unit(benchmark::kMillisecond);
BENCHMARK(CampaignRunVibrationWhite)->Unit(benchmark::kMillisecond);
BENCHMARK(CampaignRunPaperCaseVibration)->Unit(benchmark::kMillisecond);
BENCHMARK(CampaignRunSharedTruth)->Unit(benchmark::kMillisecond);
BENCHMARK(CampaignRunOwnTruth)->Unit(benchmark::kMillisecond);
BENCHMARK(CampaignRunEgiAt10Hz)->Unit(benchmark::kMillisecond);
BENCHMARK(CampaignRunRadarAugmented)->Unit(benchmark::kMillisecond);
BENCHMARK(CampaignRunRadarSchmidt)->Unit(benchmark::kMillisecond);
BENCHMARK(CampaignRunLooselyCoupled)->Unit(benchmark::kMillisecond);
BENCHMARK(CampaignRunTightlyCoupled)->Unit(benchmark::kMillisecond);
BENCHMARK(CampaignRunTightlyCoupledAugmented)->Unit(benchmark::kMillisecond);
BENCHMARK(CampaignRunTightlyCoupledRadarAugmented)->Unit(benchmark::kMillisecond);
BENCHMARK(CampaignRunTightlyCoupledRadarAugmentedOutputsOnly)->Unit(benchmark::kMillisecond);

}  // namespace
