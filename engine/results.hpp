#pragma once
/// @file results.hpp
/// The campaign results: a writer that receives runs in increasing index order and commits
/// them in immutable segment files, the assembly of segments into the results file, and the
/// readers' view of a folder of segments. The file layout is documented field by field in
/// results/README.md.
///
/// Segments. A campaign writing OUT (results/<name>.h5) keeps its committed runs in the folder
/// OUT.segments/. At each checkpoint the runs added since the last one are written as one
/// segment: a results file of those runs alone (the same /runs, /timing and /timeseries layout,
/// rows in run order) with /state, the exact partial sums of the campaign statistics over its
/// runs (analysis::ExactSum: the statistics of any set of runs are the sum of its segments'
/// states, bit for bit, in any order). It is written under a temporary name (.tmp-*), synced,
/// renamed to seg-FIRST-LAST-CRC.h5 (first and last run, the CRC-32C of its bytes) and the
/// folder synced; a committed segment is never modified. A kill at any instant therefore leaves
/// committed segments that are whole and temporaries that are not.
///
/// The results file OUT is assembled from the segments (rows of every segment in run order, the
/// statistics from the summed states) when the campaign ends, completely or by SIGINT/SIGTERM,
/// written under a temporary name and renamed, so that it exists only whole; its status is
/// "complete" only if it holds every run of the campaign. A complete campaign's segments are
/// then removed. `--resume` takes the folder's lock, deletes the temporaries, verifies every
/// segment (its CRC, and that it was written from the same campaign text, overrides and build)
/// and runs exactly the runs no segment holds.
///
/// One process writes a folder at a time (an exclusive flock on OUT.segments/lock): a second
/// writer (--overwrite, --resume, another campaign into the same output) is refused before it
/// changes anything. Readers (navmc summarize, h5py) may open the committed segments, or OUT,
/// at any moment.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "engine/run_set.hpp"

#include "engine/campaign.hpp"
#include "engine/io/hdf5.hpp"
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

/// What a campaign invocation is responsible for and how it treats existing results.
struct CampaignWriteOptions {
  bool resume = false;     ///< continue the segments in OUT.segments (or an interrupted OUT)
  bool overwrite = false;  ///< discard an existing OUT and its segments
  /// The runs this invocation owns: every run (empty = all), a shard's block, a --runs-only list.
  RunSet selection;
  std::string selection_text;  ///< how it was chosen, for the file ("all", "shard 2/7", "runs 3-9")
  /// A worker of a distributed campaign: commits segments into the folder a coordinator opened
  /// (and holds, checked, and assembles at the end); takes no lock, checks and removes nothing,
  /// and its finish() only commits.
  bool worker = false;
};

/// What finish() assembled.
struct AssembledResults {
  std::string status;             ///< "complete", "partial" (a selection's runs, all present), "interrupted"; "" for a worker
  std::uint64_t runs = 0;         ///< runs in the file
  RunSet missing;                 ///< runs of the campaign it does not hold
  bool segments_removed = false;  ///< the folder was removed (complete or partial)
};

class ResultsWriter {
 public:
  enum class Series {
    record,     ///< /timeseries at the campaign's record rate, first record.full_timeseries_runs runs
    full_rate,  ///< /timeseries at every aiding update, every run written (rerun)
  };

  /// A campaign's writer into `out` through its segments folder (see the file notes). Throws
  /// ConfigError naming -o or --resume (and the reason) for an output another process writes,
  /// results that exist without --resume or --overwrite, nothing to resume, segments of another
  /// campaign or build, or segments that overlap.
  static std::unique_ptr<ResultsWriter> open_campaign(const std::filesystem::path& out, const Campaign& campaign,
                                                      const WriterInfo& info, const CampaignWriteOptions& options);

  /// A single results file written directly (a rerun's full-rate file, tests): runs in
  /// increasing order, the statistics and status at finish(). Throws Hdf5Error if `path`
  /// exists and `overwrite` is false (before touching it).
  /// `series_setup` (full_rate: the run's applied setup) sets the navigators' aiding periods the
  /// full-rate series and /layout follow; null: the campaign's nominal.
  static std::unique_ptr<ResultsWriter> create(const std::filesystem::path& path, const Campaign& campaign,
                                               const WriterInfo& info, bool overwrite,
                                               Series series = Series::record, const RunSetup* series_setup = nullptr);

  ~ResultsWriter();
  ResultsWriter(const ResultsWriter&) = delete;
  ResultsWriter& operator=(const ResultsWriter&) = delete;

  /// The runs of the selection that no committed segment holds: what the runner must run, in
  /// increasing order.
  const RunSet& pending() const;
  /// Runs committed (in segments, or on disk for a direct file).
  std::uint64_t committed() const;
  /// Runs added so far, committed or not, including those committed before a resume.
  std::uint64_t runs_held() const;
  /// Notes for the user from opening (segments found damaged and set aside, temporaries removed).
  const std::vector<std::string>& notes() const;
  /// Status counts of the runs held.
  RunCounts counts() const;

  /// Adds one run; runs must come in increasing index order. Rows are buffered until the next
  /// checkpoint.
  void add(const RunResult& r);
  /// Commits the runs added since the last checkpoint (a segment; a direct file is flushed).
  void checkpoint();
  /// Checkpoints and assembles the results file (a direct file: writes /stats and the status),
  /// then closes.
  AssembledResults finish();

  /// [s] wall time spent inside the writer (add, checkpoint, finish).
  double busy_seconds() const;

  struct Impl;  ///< (the implementation; public for results.cpp's assembly functions)

 private:
  explicit ResultsWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// The segments folder of a results file: OUT.segments.
std::filesystem::path segments_folder(const std::filesystem::path& out);

/// Where results live: a results file, a segments folder (or a missing file whose folder exists).
struct ResultsSources {
  std::vector<std::filesystem::path> files;  ///< segments and assembled files, each holding some runs
  std::string description;                   ///< "results/x.h5", "results/x.h5.segments (12 segments)"
};
/// The sources behind `path`: the file itself if it exists and is a file, else the committed
/// segments of `path` (a folder) or of segments_folder(path). Throws DataFileError naming the
/// path if there is neither.
ResultsSources find_results_sources(const std::filesystem::path& path);

/// What a set of sources holds, without reading its rows: for `navmc status` and merge's checks.
struct ResultsInventory {
  std::uint64_t runs_requested = 0;
  RunSet present;     ///< runs held
  RunSet duplicated;  ///< runs held by more than one source
  RunSet failed, diverged;
  std::vector<std::string> problems;  ///< sources of another campaign or build, damaged segments
};
ResultsInventory inventory(const std::vector<std::filesystem::path>& sources);

/// Assembles `sources` (of one campaign: checked) into the results file `out`, written under a
/// temporary name in `out`'s folder and renamed. `require_all`: refuse (ConfigError naming the
/// runs) unless every run of the campaign is present exactly once; otherwise duplicates are
/// still refused and missing runs make the status "interrupted".
AssembledResults assemble_results(const std::vector<std::filesystem::path>& sources, const std::filesystem::path& out,
                                  const WriterInfo& info, bool require_all);

/// Throws DataFileError naming `name` unless the datasets of `f` agree in length: every
/// /runs and /timing dataset has the rows of /runs/index (at least runs_committed), every
/// /stats dataset the epochs of its t_s, every kept series (runs × epochs) its group's run
/// and t_s. Every reader checks this first: a damaged file is refused, never read short.
void check_results_layout(const io::File& f, const std::string& name);
/// The results file a reader sees for `path` (find_results_sources): the file itself, or the
/// sources assembled in memory (nothing is written).
io::File open_results_view(const std::filesystem::path& path);

/// The campaign a results file or segment was written from (its recorded text, overrides and
/// folder), parsed again.
Campaign campaign_of_results(const io::File& file);

}  // namespace navmc::engine
