/// @file campaign_limits.cpp
/// The memory and time a campaign implies, checked against its `[limits]` before any work
/// starts (campaigns/README.md, [limits]): a duration or a rate that would take a week per
/// run, or more memory than the machine has, is refused when the file is read, naming the key
/// and the limit, instead of failing with bad_alloc half-way through a campaign.

#include <unistd.h>

#include <algorithm>
#include <cmath>

#include "analysis/exact_sum.hpp"
#include "aircraft/truth.hpp"
#include "core/text_file.hpp"
#include "engine/campaign_internal.hpp"
#include "engine/groups.hpp"
#include "engine/navigator_factory.hpp"

namespace navmc::engine {

namespace {

/// [bytes] What one run in flight holds per truth sample: the body truth, the sensors' true
/// trajectories and increments, both IMUs' outputs, the GNSS and EGI messages and the filters'
/// buffers. Measured with `/usr/bin/time -f %M navmc run … --runs 2 -j 1` at 100 s and 1000 s
/// (RSS growth over 90,000 truth samples): 272 bytes per sample for paper_case.toml, 940 for
/// full_chain.toml (the tightly coupled chain with satellites); rounded up to 1 kiB.
constexpr double kRunBytesPerTruthSample = 1024.0;

/// The writer keeps at most this many runs' series between two segments (its
/// --checkpoint-runs default): the series buffer's rows.
constexpr double kBufferedSeriesRuns = 512.0;

double physical_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : 0.0;
}

}  // namespace

CampaignFootprint campaign_footprint(const Campaign& c) {
  CampaignFootprint f;
  const double duration_s = c.nominal.scenario.duration_s;
  f.truth_samples_per_run = std::floor(duration_s * c.nominal.scenario.truth_rate_hz + 0.5) + 1.0;
  f.record_epochs = std::floor(duration_s * c.record.timeseries_rate_hz + 1e-9);
  double groups = 1.0;  // the campaign's own statistics, then each group's
  for (const Grouping& g : make_groupings(c)) groups += static_cast<double>(g.size());
  const double sum = sizeof(analysis::ExactSum);
  double record_bytes = 0, stats_bytes = 0;  // per record epoch, over the navigators
  const auto add = [&](double n, double blocks, double types) {
    record_bytes += 8.0 * (2.0 * n + blocks + types + 3.0);                       // error, σ, NEES, blocks, NIS, aided
    stats_bytes += (blocks + types + 2.0) * (sum + 16.0) + n * 3.0 * sum + 16.0;  // EpochAccumulators, envelope
  };
  try {
    for (const NavigatorPlan& p : navigator_plans(c)) {
      add(p.layout.dim(), p.layout.num_blocks(), static_cast<double>(p.types.size()));
    }
  } catch (const ConfigError&) {
    // A navigator the settings cannot build is reported where it is built, with its key; the
    // estimate takes two navigators as large as any navmc has.
    for (int i = 0; i < 2; ++i) add(64.0, 12.0, 12.0);
  }
  const double series_runs =
      std::min({static_cast<double>(c.record.full_timeseries_runs), static_cast<double>(c.runs), kBufferedSeriesRuns});
  f.run_bytes = f.truth_samples_per_run * kRunBytesPerTruthSample + f.record_epochs * record_bytes;
  f.statistics_bytes = f.record_epochs * (groups * stats_bytes + series_runs * record_bytes);
  if (c.sampling == SamplingMethod::latin_hypercube) {  // the sampler's permutations: 4 bytes per run and dimension
    double dims = 0;
    for (const Dispersion& d : c.dispersions) dims += d.dimensions();
    f.statistics_bytes += 4.0 * static_cast<double>(c.runs) * dims;
  }
  return f;
}

double memory_limit_bytes(const Campaign& c) {
  if (c.limits.memory_gib > 0) return c.limits.memory_gib * 1073741824.0;
  return 0.75 * physical_memory_bytes();
}

std::string memory_violation(const Campaign& c, int threads) {
  const CampaignFootprint f = campaign_footprint(c);
  const double need = f.total_bytes(threads), limit = memory_limit_bytes(c);
  if (limit <= 0 || need <= limit) return "";
  return "the campaign implies about " + format_bytes(need) + " of memory (" + format_bytes(f.run_bytes) +
         " per run in flight × " + std::to_string(threads) + (threads == 1 ? " thread" : " threads") + ": " +
         to_error_string(f.truth_samples_per_run) + " truth samples and " + to_error_string(f.record_epochs) +
         " record epochs; " + format_bytes(f.statistics_bytes) + " of statistics and sampler), more than the limit of " +
         format_bytes(limit) +
         (c.limits.memory_gib > 0 ? " (limits.memory_gib)" : " (3/4 of this machine's memory; limits.memory_gib unset)") +
         ": shorten scenario.duration_s, lower scenario.truth_rate_hz or record.timeseries_rate_hz" +
         (threads > 1 ? ", run fewer threads (-j)" : "") + ", or raise limits.memory_gib";
}

namespace campaign_detail {

void check_limits(Readers& rd, const Campaign& c) {
  const CampaignFootprint f = campaign_footprint(c);
  const Section& at = rd.scenario;
  const char* key = !at.has("duration_s") && at.has("truth_rate_hz") ? "truth_rate_hz" : "duration_s";
  if (f.truth_samples_per_run > c.limits.samples_per_run) {
    at.fail(key, "the run would take " + to_error_string(f.truth_samples_per_run) +
                     " truth samples (duration_s × truth_rate_hz), more than limits.samples_per_run = " +
                     to_error_string(c.limits.samples_per_run) +
                     " (a paper-case sample costs about 6 µs on one core: 10^8 is about 10 minutes per run); "
                     "shorten the flight or raise limits.samples_per_run");
  }
  if (const std::string why = memory_violation(c, 1); !why.empty()) at.fail(key, why);
}

}  // namespace campaign_detail
}  // namespace navmc::engine
