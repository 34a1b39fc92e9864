#include "engine/runner.hpp"

#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/info.h>
#include <oneapi/tbb/parallel_pipeline.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <memory>

#include "engine/pipeline.hpp"

namespace navmc::engine {

CampaignOutcome run_campaign(const Campaign& campaign, const RunnerOptions& options) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const auto seconds_since = [](Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
  };
  CampaignOutcome out;
  out.runs_total = campaign.runs;
  out.threads = options.threads > 0 ? options.threads : tbb::info::default_concurrency();

  std::unique_ptr<ResultsWriter> writer =
      options.resume ? ResultsWriter::resume(options.output, campaign)
                     : ResultsWriter::create(options.output, campaign, options.info, options.overwrite);
  const std::uint64_t first = writer->next_run();
  if (options.resume && first >= campaign.runs) {
    out.already_complete = true;
    writer->finish();
    out.runs_in_file = campaign.runs;
    out.counts = writer->counts();
    out.wall_s = seconds_since(t0);
    return out;
  }

  const auto t_truth = Clock::now();
  const DispersionSampler sampler = make_sampler(campaign);
  const SharedTruth shared = make_shared_truth(campaign);
  out.truth_s = seconds_since(t_truth);

  const int tokens = options.max_in_flight > 0 ? options.max_in_flight : 4 * out.threads;
  std::uint64_t next = first;
  std::uint64_t since_checkpoint = 0;
  auto last_checkpoint = Clock::now();
  const auto stop_requested = [&] { return options.stop && options.stop->load(std::memory_order_relaxed); };

  tbb::task_arena arena(out.threads);
  arena.execute([&] {
    tbb::parallel_pipeline(
        static_cast<std::size_t>(tokens),
        tbb::make_filter<void, std::uint64_t>(tbb::filter_mode::serial_in_order,
                                              [&](tbb::flow_control& fc) -> std::uint64_t {
                                                if (next >= campaign.runs || stop_requested()) {
                                                  fc.stop();
                                                  return 0;
                                                }
                                                return next++;
                                              }) &
            tbb::make_filter<std::uint64_t, std::shared_ptr<RunResult>>(
                tbb::filter_mode::parallel,
                [&](std::uint64_t run) {
                  return std::make_shared<RunResult>(run_one(campaign, sampler, run, shared));
                }) &
            tbb::make_filter<std::shared_ptr<RunResult>, void>(
                tbb::filter_mode::serial_in_order, [&](const std::shared_ptr<RunResult>& r) {
                  writer->add(*r);
                  ++out.executed;
                  ++since_checkpoint;
                  if (since_checkpoint >= options.checkpoint_runs ||
                      seconds_since(last_checkpoint) >= options.checkpoint_interval_s) {
                    writer->checkpoint();
                    since_checkpoint = 0;
                    last_checkpoint = Clock::now();
                  }
                  if (options.on_progress) {
                    Progress p;
                    p.done = writer->next_run();
                    p.total = campaign.runs;
                    p.executed = out.executed;
                    p.elapsed_s = seconds_since(t0);
                    p.counts = writer->counts();
                    options.on_progress(p);
                  }
                }));
  });

  out.runs_in_file = writer->next_run();
  out.interrupted = out.runs_in_file < campaign.runs;
  writer->finish();
  out.counts = writer->counts();
  out.writer_s = writer->busy_seconds();
  out.wall_s = seconds_since(t0);
  return out;
}

}  // namespace navmc::engine
