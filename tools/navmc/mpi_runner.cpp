// navmc run --mpi (mpi_runner.hpp).
#include "mpi_runner.hpp"

#include <mpi.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "core/error.hpp"
#include "engine/io/probe.hpp"
#include "engine/results.hpp"

namespace navmc::cli {
namespace {

enum Tag : int {
  kRequest = 1,   ///< worker → 0: [runs executed so far]; asks for a block
  kBlock = 2,     ///< 0 → worker: [first, end); first == end: none left
  kFinished = 3,  ///< worker → 0: [runs executed]; its last segment is committed
};

/// The runs still to do, handed out in blocks, smallest runs first. A block is about 1/8 of
/// the remaining runs per rank (so the last blocks are small and no rank idles long at the
/// end), between 4 and 256 runs, never spanning a gap of the set.
class Dispenser {
 public:
  Dispenser(const engine::RunSet& todo, int ranks, const std::atomic<bool>* stop)
      : todo_(todo),
        at_(todo.empty() ? 0 : todo.ranges().front().first),
        remaining_(todo.size()),
        ranks_(static_cast<std::uint64_t>(std::max(1, ranks))),
        stop_(stop) {}

  engine::RunSet::Range next() {
    const std::lock_guard<std::mutex> lock(mutex_);
    const auto& ranges = todo_.ranges();
    if (stop_ && stop_->load()) return {0, 0};
    while (range_ < ranges.size() && at_ >= ranges[range_].second) {
      if (++range_ < ranges.size()) at_ = ranges[range_].first;
    }
    if (range_ >= ranges.size()) return {0, 0};
    const std::uint64_t size = std::clamp<std::uint64_t>(remaining_ / (8 * ranks_), 4, 256);
    const std::uint64_t first = at_, end = std::min(at_ + size, ranges[range_].second);
    at_ = end;
    remaining_ -= end - first;
    return {first, end};
  }

 private:
  std::mutex mutex_;
  engine::RunSet todo_;
  std::size_t range_ = 0;
  std::uint64_t at_;
  std::uint64_t remaining_;
  std::uint64_t ranks_;
  const std::atomic<bool>* stop_;
};

void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw std::runtime_error(std::string("MPI: ") + what + " failed");
}

/// Initializes MPI (threads: only the main thread calls it) and finalizes it on scope exit.
class MpiSession {
 public:
  MpiSession() {
    // Not every MPI transport survives a fork (engine/io/probe.hpp): the ranks read their own
    // files without the probe.
    io::set_read_probe(io::ReadProbe{false, 0.0});
    int provided = 0;
    check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  ~MpiSession() { MPI_Finalize(); }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }

 private:
  int rank_ = 0, size_ = 1;
};

/// Rank 0's verdict on opening the results, sent to every rank: ok, or the error (every rank
/// then ends with it; rank 0 reports it).
struct OpenVerdict {
  int ok = 1;
  char message[1024] = {};
};

MpiOutcome coordinate(const MpiSession& mpi, const engine::Campaign& campaign, const engine::RunnerOptions& options) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  MpiOutcome res;
  res.coordinator = true;
  res.ranks = mpi.size();
  engine::CampaignWriteOptions wo;
  wo.resume = options.resume;
  wo.overwrite = options.overwrite;
  wo.selection = options.selection;
  wo.selection_text = options.selection_text;
  std::unique_ptr<engine::ResultsWriter> coordinator;
  OpenVerdict verdict;
  std::exception_ptr failure;
  try {
    coordinator = engine::ResultsWriter::open_campaign(options.output, campaign, options.info, wo);
  } catch (const std::exception& e) {
    failure = std::current_exception();
    verdict.ok = 0;
    std::snprintf(verdict.message, sizeof verdict.message, "%s", e.what());
  }
  MPI_Bcast(&verdict, sizeof verdict, MPI_BYTE, 0, MPI_COMM_WORLD);
  if (failure) std::rethrow_exception(failure);

  engine::CampaignOutcome& out = res.outcome;
  out.notes = coordinator->notes();
  const engine::RunSet todo = coordinator->pending();
  const engine::RunSet selection =
      options.selection.empty() ? engine::RunSet::range(0, campaign.runs) : options.selection;
  out.runs_total = selection.size();
  const std::uint64_t done_before = out.runs_total - todo.size();
  Dispenser blocks(todo, mpi.size(), options.stop);

  // This rank's own share, on a second thread (it makes no MPI calls).
  std::atomic<std::uint64_t> local_executed{0};
  engine::CampaignOutcome local;
  std::exception_ptr local_failure;
  std::thread worker([&] {
    try {
      engine::RunnerOptions lo = options;
      lo.worker = true;
      lo.blocks = [&] { return blocks.next(); };
      lo.on_progress = [&](const engine::Progress& p) { local_executed.store(p.executed); };
      local = engine::run_campaign(campaign, lo);
    } catch (...) {
      local_failure = std::current_exception();
    }
  });
  std::vector<std::uint64_t> remote_executed(static_cast<std::size_t>(mpi.size()), 0);
  int finished = 0;
  std::uint64_t reported = ~std::uint64_t{0};
  const auto report = [&] {
    if (!options.on_progress) return;
    engine::Progress p;
    p.executed = local_executed.load();
    for (std::uint64_t e : remote_executed) p.executed += e;
    if (p.executed == reported) return;
    reported = p.executed;
    p.done = done_before + p.executed;
    p.total = out.runs_total;
    p.elapsed_s = std::chrono::duration<double>(Clock::now() - t0).count();
    options.on_progress(p);
  };
  while (finished < mpi.size() - 1) {
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
    if (!flag) {
      report();
      std::this_thread::sleep_for(std::chrono::milliseconds(1));  // not MPI's busy wait: the cores run runs
      continue;
    }
    std::uint64_t executed = 0;
    MPI_Recv(&executed, 1, MPI_UINT64_T, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    remote_executed[static_cast<std::size_t>(st.MPI_SOURCE)] = executed;
    if (st.MPI_TAG == kRequest) {
      const engine::RunSet::Range b = blocks.next();
      const std::uint64_t msg[2] = {b.first, b.second};
      MPI_Send(msg, 2, MPI_UINT64_T, st.MPI_SOURCE, kBlock, MPI_COMM_WORLD);
    } else if (st.MPI_TAG == kFinished) {
      ++finished;
    }
  }
  worker.join();
  if (local_failure) std::rethrow_exception(local_failure);
  report();
  out.executed = local_executed.load();
  for (std::uint64_t e : remote_executed) out.executed += e;
  out.threads = local.threads;
  out.truth_s = local.truth_s;
  out.assembled = coordinator->finish();
  out.runs_in_file = out.runs_total - out.assembled.missing.intersect(selection).size();
  out.interrupted = out.runs_in_file < out.runs_total;
  out.counts = coordinator->counts();
  out.writer_s = local.writer_s + coordinator->busy_seconds();
  out.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return res;
}

MpiOutcome work(const MpiSession& mpi, const engine::Campaign& campaign, const engine::RunnerOptions& options) {
  MpiOutcome res;
  res.ranks = mpi.size();
  OpenVerdict verdict;
  MPI_Bcast(&verdict, sizeof verdict, MPI_BYTE, 0, MPI_COMM_WORLD);
  if (!verdict.ok) {
    res.outcome.runs_total = 0;
    return res;  // rank 0 reports the error
  }
  std::uint64_t executed = 0;
  try {
    engine::RunnerOptions wo = options;
    wo.worker = true;
    wo.on_progress = [&](const engine::Progress& p) { executed = p.executed; };
    wo.blocks = [&]() -> engine::RunSet::Range {
      MPI_Send(&executed, 1, MPI_UINT64_T, 0, kRequest, MPI_COMM_WORLD);
      std::uint64_t msg[2] = {0, 0};
      MPI_Recv(msg, 2, MPI_UINT64_T, 0, kBlock, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      return {msg[0], msg[1]};
    };
    res.outcome = engine::run_campaign(campaign, wo);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "navmc: error: rank %d: %s (its committed segments stay: --resume completes the campaign)\n",
                 mpi.rank(), e.what());
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  MPI_Send(&executed, 1, MPI_UINT64_T, 0, kFinished, MPI_COMM_WORLD);
  return res;
}

}  // namespace

bool mpi_available() { return true; }

MpiOutcome run_campaign_mpi(const engine::Campaign& campaign, const engine::RunnerOptions& options) {
  const MpiSession mpi;
  return mpi.rank() == 0 ? coordinate(mpi, campaign, options) : work(mpi, campaign, options);
}

}  // namespace navmc::cli
