#pragma once
/// @file summary.hpp
/// The tables a user reads first, from a results file (engine/results.hpp): run counts and
/// the first failures; per filter the distribution over ok runs of each block's RMS, final
/// and maximum error (median, mean, 95th percentile); the campaign ANEES/ANIS (time average
/// of the per-epoch average, the bounds for the final N, the fraction of epochs inside); and
/// the scale-factor convergence per axis (fraction of ok runs converged, median time).
/// Works on complete, interrupted and killed files (a killed file is read up to its last
/// checkpoint, and has no /stats).
///
/// Groups: the file's declared groupings (`/groups`, engine/groups.hpp) are summarized group by
/// group with their own χ² statistics; `by` names a grouping to summarize — a declared one, or
/// post hoc any dispersed target (`/runs/params/<target>`, `target[i]` for a component): its
/// distinct values when there are at most 12 (presets, grids), else 4 equal-count bins of the
/// values drawn. Post-hoc groups have per-run metrics only (the per-epoch χ² statistics exist
/// only for declared groups).
///
/// Verdicts: each χ² line says what it means, from the fraction of epochs whose average lies
/// above its upper bound (the filter claims errors smaller than they are: optimistic), below
/// its lower bound (pessimistic), or inside (consistent when at least 80 % are).

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace navmc::engine {

struct BlockSummary {
  std::string block, units;
  double rms_median = 0, rms_mean = 0, rms_p95 = 0;  ///< over ok runs
  double final_median = 0, max_median = 0;
};

struct Chi2Summary {
  std::string name;
  std::int64_t dof = 0;
  double time_average = 0;     ///< mean over epochs of the run-averaged statistic
  double lo = 0, hi = 0;       ///< bounds at the last epoch (its N)
  double fraction_inside = 0;  ///< of epochs with data
  double fraction_above = 0;   ///< of epochs with data: average > hi
  double fraction_below = 0;   ///< of epochs with data: average < lo
  std::int64_t epochs = 0;
  /// "consistent" (≥ 80 % inside), "optimistic" (> 50 % above: errors larger than the filter's
  /// σ), "pessimistic" (> 50 % below), "marginal" otherwise, "no data" without epochs.
  std::string verdict;
};
/// The verdict of a χ² line from its fractions (see Chi2Summary::verdict).
std::string chi2_verdict(double inside, double above, double below, std::int64_t epochs);

struct ConvergenceSummary {
  std::string state;  ///< "s_a" or "s_g"
  int axis = 0;
  double fraction_by_covariance = 0, median_by_covariance_s = 0;  ///< median over converged runs
  double fraction_by_error = 0, median_by_error_s = 0;
};

/// The drift through one aiding outage (`/runs/<filter>/outage/<k>`), over the ok runs.
struct OutageSummary {
  int index = 0;                        ///< k, in the campaign's order
  std::string units;                    ///< of the position block
  double final_pos_median = 0, final_pos_p95 = 0, final_pos_rms = 0;  ///< ‖δp‖ at the outage's end
  double max_pos_median = 0;            ///< max ‖δp‖ through the outage, median over runs
  double nees_end_mean = 0;             ///< full NEES at the end, mean over runs (χ²(n) if consistent)
};

/// A filter's alignment (a campaign with `analysis.attitude_converged_deg`): over the runs of
/// the set, those aligned (ok, and every attitude axis converged by covariance and by error:
/// from some time on its 3σ stays within the threshold and its error within the threshold and
/// its 3σ — an error that is small by chance while the filter does not know it is not an
/// alignment), the ok runs that did not, and those lost (diverged or failed: not aligned
/// either); the attitude error at `analysis.attitude_at_s` over the ok runs.
struct AlignmentSummary {
  bool has = false;
  std::uint64_t aligned = 0, not_aligned = 0, lost = 0;
  /// Per axis (north tilt, east tilt, heading): the median time it converged by error over the
  /// aligned runs [s] (the by-covariance times and fractions over the ok runs are the "att"
  /// entries of FilterSummary::convergence).
  std::array<double, 3> median_by_error_s{};
  struct At {
    double t_s = 0;
    std::array<double, 3> rms{}, p95{}, sigma_median{};  ///< [rad] per axis over ok runs: RMS, 95th pct of |e|, median σ
  };
  std::vector<At> at;
};

struct FilterSummary {
  std::string name;
  std::int64_t states = 0;  ///< the filter's error-state dimension (its layout's, /layout/<name>)
  std::vector<BlockSummary> blocks;
  double nees_mean_median = 0;  ///< median over ok runs of the run's mean NEES
  bool has_stats = false;
  Chi2Summary anees;
  /// The 21 inertial error states' ANEES (their marginal), where the filter has other states
  /// too and the file has it (`/stats/<f>/anees_inertial`).
  bool has_inertial = false;
  Chi2Summary anees_inertial;
  std::vector<Chi2Summary> anees_block, anis;
  std::vector<ConvergenceSummary> convergence;
  AlignmentSummary alignment;
  /// The blocks whose ANEES is not consistent, with their verdicts ("pos optimistic").
  std::vector<std::string> inconsistent_blocks;
  std::vector<OutageSummary> outages;  ///< one per [[scenario.outages]] element
  /// The a priori error (just before each update), when the file has it: the position RMS
  /// median over runs, and the median of the per-run mean a priori NEES.
  bool has_prior = false;
  double rms_prior_pos_median = 0, nees_prior_mean_median = 0;
};

/// One group of runs and its summary.
struct GroupSummary {
  std::string label;
  std::uint64_t ok = 0, diverged = 0, failed = 0;
  double egi_output_pos_rms_median = 0;  ///< [m] the aiding error the radar filter saw (ResultsSummary's)
  std::vector<FilterSummary> filters;
};

/// One grouping: declared (`/groups/<name>`, with χ² statistics per group) or post hoc.
struct GroupingSummary {
  std::string name, target, method;
  bool post_hoc = false;
  std::vector<GroupSummary> groups;
};

struct ResultsSummary {
  std::string file, campaign, status;
  std::uint64_t seed = 0, runs_requested = 0, runs_in_file = 0, ok = 0, diverged = 0, failed = 0;
  double run_wall_mean_s = 0;  ///< mean wall time per run
  /// [m] median over ok runs of the EGI output's 3-D position error RMS (/runs/egi_output): the
  /// aiding error the radar filter saw (NaN in files without it).
  double egi_output_pos_rms_median = 0;
  std::vector<std::pair<std::uint64_t, std::string>> first_failures;  ///< up to 5: run, reason
  std::vector<FilterSummary> filters;
  std::vector<GroupingSummary> groupings;  ///< the declared ones, or the one asked for by `by`
  /// The loosely coupled EGI's GNSS receiver, over all runs in the file (has_gnss = false
  /// for statistical-EGI campaigns).
  bool has_gnss = false;
  std::int64_t gnss_fixes = 0, gnss_outages = 0;
  double gnss_mean_satellites = 0, gnss_mean_pdop = 0;  ///< means of the per-run means (finite ones)
  /// The 6-DOF flights (has_flight = false for kinematic campaigns): the worst waypoint misses
  /// over all runs (NaN if no waypoint was passed), routes completed, runs with any saturation.
  bool has_flight = false;
  double flight_max_lateral_miss_m = 0, flight_max_vertical_miss_m = 0;
  std::int64_t flight_routes_complete = 0, flight_runs_saturated = 0;
};

/// Reads the summary of a results file; throws io::Hdf5Error for an unreadable file. With `by`
/// not empty, only that grouping is summarized (declared, or post hoc from /runs/params);
/// throws ConfigError naming `--by` if the file has neither.
ResultsSummary summarize_results(const std::filesystem::path& path, const std::string& by = {});

}  // namespace navmc::engine
