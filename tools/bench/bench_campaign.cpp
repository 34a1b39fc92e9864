// Cost of one campaign run and of the results writer, on the paper's campaign
// (campaigns/paper_case.toml: 100 s, 100 Hz IMU, statistical EGI at 50 Hz aiding the radar
// filter with position, velocity and attitude, covariance at 10 Hz).
//   build/tools/bench/navmc_bench --benchmark_filter=Campaign
//
// - CampaignRunSharedTruth: one run when the radar IMU's true increments are shared by the
//   runs (no dispersion of the true lever arm or mounting).
// - CampaignRunOwnTruth: one run that builds its own radar truth (sensor trajectory through
//   the dispersed true lever arm, inverse INS), as paper_case.toml's runs do.
// - CampaignRunEgiAt10Hz: the same with the EGI (and so the radar updates) at 10 Hz.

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

void run(benchmark::State& state, const engine::Campaign& c, bool share_radar_truth) {
  const engine::DispersionSampler sampler = engine::make_sampler(c);
  engine::SharedTruth shared;
  shared.body = engine::make_body_truth(c.nominal.scenario);
  if (share_radar_truth) shared.sensors = engine::make_sensor_truth(*shared.body, c.nominal.truth);
  std::uint64_t run = 0;
  for (auto _ : state) {
    const engine::RunResult r = engine::run_one(c, sampler, run++ % c.runs, shared);
    if (r.status != engine::RunStatus::ok) state.SkipWithError(r.reason.c_str());
    benchmark::DoNotOptimize(r.radar.nees_mean);
  }
}

void CampaignRunSharedTruth(benchmark::State& state) { run(state, paper_case({}), true); }
void CampaignRunOwnTruth(benchmark::State& state) { run(state, paper_case({}), false); }
void CampaignRunEgiAt10Hz(benchmark::State& state) { run(state, paper_case({"sensors.egi.rate_hz=10"}), true); }

BENCHMARK(CampaignRunSharedTruth)->Unit(benchmark::kMillisecond);
BENCHMARK(CampaignRunOwnTruth)->Unit(benchmark::kMillisecond);
BENCHMARK(CampaignRunEgiAt10Hz)->Unit(benchmark::kMillisecond);

}  // namespace
