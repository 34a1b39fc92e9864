#pragma once
/// @file results.hpp
/// The campaign results file (HDF5): one writer that receives runs in run-index order,
/// buffers their rows, and appends them in batches at checkpoints; the campaign statistics,
/// accumulated run by run in index order; resume after an interruption or a kill.
/// The layout is documented field by field in results/README.md.
///
/// Checkpoints and crash safety. At a checkpoint the writer (1) appends every buffered row,
/// (2) writes the complete state of the statistics accumulators and the status counts into
/// the checkpoint slot not used by the previous checkpoint (/checkpoint/slot0 or slot1,
/// with that slot's `runs_committed`), (3) sets the root attributes `runs_committed` and
/// `checkpoint_slot`, and (4) flushes the file. A file killed at any point therefore holds
/// a consistent checkpoint: the root attributes name a slot whose state matches the first
/// `runs_committed` rows, and rows written after it are ignored (and cut off on resume).
/// Resume reopens the file, checks that it was made from the same campaign text, overrides
/// and build layout, truncates every per-run dataset to `runs_committed` rows, restores the
/// accumulators from the slot, and continues with run `runs_committed`.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "engine/campaign.hpp"
#include "engine/pipeline.hpp"

namespace navmc::engine {

/// Who wrote the file (root attributes).
struct WriterInfo {
  std::string navmc_version;
  std::string build_id;
};

/// Status counts of the runs in a file.
struct RunCounts {
  std::uint64_t ok = 0, diverged = 0, failed = 0;
  std::uint64_t total() const { return ok + diverged + failed; }
};

class ResultsWriter {
 public:
  enum class Series {
    record,     ///< /timeseries at the campaign's record rate, first record.full_timeseries_runs runs
    full_rate,  ///< /timeseries at every aiding update, every run written (rerun)
  };

  /// Creates a results file for `campaign`. Throws Hdf5Error if `path` exists and
  /// `overwrite` is false (before touching it).
  /// `series_setup` (full_rate: the run's applied setup) sets the navigators' aiding periods the
  /// full-rate series and /layout follow; null: the campaign's nominal.
  static std::unique_ptr<ResultsWriter> create(const std::filesystem::path& path, const Campaign& campaign,
                                               const WriterInfo& info, bool overwrite,
                                               Series series = Series::record, const RunSetup* series_setup = nullptr);
  /// Reopens a file for `--resume`. Throws ConfigError naming `--resume` if the file was
  /// made from another campaign (text, overrides) or has no consistent checkpoint.
  static std::unique_ptr<ResultsWriter> resume(const std::filesystem::path& path, const Campaign& campaign);

  ~ResultsWriter();
  ResultsWriter(const ResultsWriter&) = delete;
  ResultsWriter& operator=(const ResultsWriter&) = delete;

  /// Runs in the file so far (committed and buffered): the index the next add() must carry
  /// in record mode.
  std::uint64_t next_run() const;
  /// Runs safely on disk (at the last checkpoint).
  std::uint64_t committed() const;
  /// True if the file's status is "complete".
  bool complete() const;
  RunCounts counts() const;

  /// Adds one run. In record mode `r.run` must be next_run(). Rows are buffered until the
  /// next checkpoint.
  void add(const RunResult& r);
  /// Writes the buffered rows and the statistics state and flushes (see the file notes).
  void checkpoint();
  /// Checkpoints, writes /stats over every run so far and sets the status to "complete"
  /// (all runs present) or "interrupted", then closes the file.
  void finish();

  /// [s] wall time spent inside the writer (add, checkpoint, finish).
  double busy_seconds() const;

 private:
  struct Impl;
  explicit ResultsWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace navmc::engine
