#pragma once
/// @file runner.hpp
/// Executes a campaign on all cores: a TBB pipeline whose first stage hands out run indices
/// in order (and stops handing them out when asked to stop), whose middle stage simulates
/// runs in parallel (engine/pipeline.hpp), and whose last stage passes the results, in run
/// order, to the one results writer (engine/results.hpp). At most `max_in_flight` results
/// exist at any time, so memory does not grow with the number of runs, and the file's
/// contents do not depend on the number of threads.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>

#include "engine/campaign.hpp"
#include "engine/results.hpp"

namespace navmc::engine {

struct Progress {
  std::uint64_t done = 0;      ///< runs of the selection done (including those from before a resume)
  std::uint64_t total = 0;     ///< runs of the selection (the campaign's, a shard's, a --runs-only list)
  std::uint64_t executed = 0;  ///< runs executed by this invocation
  double elapsed_s = 0.0;      ///< [s] wall time of this invocation
  RunCounts counts;
};

/// Where a distributed runner gets its runs: the next block [first, end) to run, or an empty
/// range when none are left. Called from one thread (the pipeline's first stage); blocks must
/// come in increasing run order.
using BlockSource = std::function<RunSet::Range()>;

struct RunnerOptions {
  std::filesystem::path output;
  int threads = 0;              ///< 0 = every core
  bool resume = false;
  bool overwrite = false;
  RunSet selection;            ///< the runs to own; empty = every run of the campaign
  std::string selection_text;  ///< how they were chosen ("shard 2/7", "runs 3-9"), for the file
  WriterInfo info;
  /// Set (e.g. by a signal handler) to stop scheduling new runs; runs in flight finish and
  /// are written, then the file is marked interrupted.
  const std::atomic<bool>* stop = nullptr;
  /// Called from the writer stage after each run (keep it cheap).
  std::function<void(const Progress&)> on_progress;
  double checkpoint_interval_s = 2.0;   ///< [s] checkpoint at least this often...
  std::uint64_t checkpoint_runs = 512;  ///< ...and every this many runs
  int max_in_flight = 0;                ///< 0 = 4 × threads
  /// A worker of a distributed campaign (navmc run --mpi): the runs come from `blocks`, and
  /// the writer commits segments into the output's folder, which the coordinator holds,
  /// checked and will assemble (CampaignWriteOptions::worker).
  bool worker = false;
  BlockSource blocks;
};

struct CampaignOutcome {
  std::uint64_t runs_total = 0;    ///< of the selection
  std::uint64_t runs_in_file = 0;  ///< of the selection, committed
  AssembledResults assembled;      ///< the results file written at the end
  std::vector<std::string> notes;  ///< from opening the results (damaged segments set aside, ...)
  std::uint64_t executed = 0;   ///< by this invocation
  RunCounts counts;
  bool interrupted = false;
  bool already_complete = false;  ///< --resume with every run of the selection committed: nothing was run
  double wall_s = 0.0;            ///< [s] this invocation
  double writer_s = 0.0;          ///< [s] inside the writer
  double truth_s = 0.0;           ///< [s] building the shared truth
  int threads = 1;
};

/// Runs (or resumes) `campaign` into options.output. Throws ConfigError/Hdf5Error for a
/// file it cannot create or resume; a run's own failure is recorded, never thrown.
CampaignOutcome run_campaign(const Campaign& campaign, const RunnerOptions& options);

}  // namespace navmc::engine
