#include "engine/runner.hpp"

#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/info.h>
#include <oneapi/tbb/parallel_pipeline.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <stdexcept>

#include "engine/pipeline.hpp"

namespace navmc::engine {

CampaignOutcome run_campaign(const Campaign& campaign, const RunnerOptions& options) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const auto seconds_since = [](Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
  };
  CampaignOutcome out;
  out.threads = options.threads > 0 ? options.threads : tbb::info::default_concurrency();

  CampaignWriteOptions wo;
  wo.resume = options.resume;
  wo.overwrite = options.overwrite;
  wo.selection = options.selection;
  wo.selection_text = options.selection_text;
  wo.worker = options.worker;
  std::unique_ptr<ResultsWriter> writer = ResultsWriter::open_campaign(options.output, campaign, options.info, wo);
  out.notes = writer->notes();
  const RunSet todo = options.worker ? RunSet() : writer->pending();
  const RunSet selection = options.selection.empty() ? RunSet::range(0, campaign.runs) : options.selection;
  out.runs_total = selection.size();
  const std::uint64_t done_before = options.worker ? 0 : out.runs_total - todo.size();
  if (todo.empty() && !options.worker) {
    out.already_complete = options.resume;
    out.assembled = writer->finish();
    out.runs_in_file = out.runs_total;
    out.counts = writer->counts();
    out.writer_s = writer->busy_seconds();
    out.wall_s = seconds_since(t0);
    return out;
  }
  const auto t_truth = Clock::now();
  const DispersionSampler sampler = make_sampler(campaign);
  const SharedTruth shared = make_shared_truth(campaign);
  out.truth_s = seconds_since(t_truth);

  const int tokens = options.max_in_flight > 0 ? options.max_in_flight : 4 * out.threads;
  // The runs to hand out: the pending set's ranges in order, or the blocks a coordinator gives.
  std::size_t range = 0;
  RunSet::Range block{0, 0};
  const auto next_block = [&]() -> RunSet::Range {
    if (options.worker) return options.blocks();
    return range < todo.ranges().size() ? todo.ranges()[range++] : RunSet::Range{0, 0};
  };
  std::uint64_t previous = 0;
  bool any = false;
  std::uint64_t since_checkpoint = 0;
  auto last_checkpoint = Clock::now();
  const auto stop_requested = [&] { return options.stop && options.stop->load(std::memory_order_relaxed); };

  tbb::task_arena arena(out.threads);
  arena.execute([&] {
    tbb::parallel_pipeline(
        static_cast<std::size_t>(tokens),
        tbb::make_filter<void, std::uint64_t>(tbb::filter_mode::serial_in_order,
                                              [&](tbb::flow_control& fc) -> std::uint64_t {
                                                if (block.first >= block.second && !stop_requested()) {
                                                  block = next_block();
                                                  if (block.first < block.second && any && block.first <= previous) {
                                                    throw std::logic_error("runner: blocks out of order");
                                                  }
                                                }
                                                if (block.first >= block.second || stop_requested()) {
                                                  fc.stop();
                                                  return 0;
                                                }
                                                previous = block.first++;
                                                any = true;
                                                return previous;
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
                    p.done = done_before + out.executed;
                    p.total = out.runs_total;
                    p.executed = out.executed;
                    p.elapsed_s = seconds_since(t0);
                    p.counts = writer->counts();
                    options.on_progress(p);
                  }
                }));
  });

  out.runs_in_file = done_before + out.executed;
  out.interrupted = !options.worker && out.runs_in_file < out.runs_total;
  out.assembled = writer->finish();
  out.counts = writer->counts();
  out.writer_s = writer->busy_seconds();
  out.wall_s = seconds_since(t0);
  return out;
}

}  // namespace navmc::engine
