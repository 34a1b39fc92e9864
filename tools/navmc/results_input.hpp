#pragma once
// Reading a campaign results file (results/README.md) generically, for the commands that
// take one (summarize, export, sensitivity): the checks that turn a wrong file into a
// one-line input error, and the per-run columns as the file holds them, so that a dataset
// added under /runs reaches every reader with no change here.

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "engine/io/hdf5.hpp"

namespace navmc::cli {

/// Throws DataFileError (exit 2) naming `path` unless it is an HDF5 file whose root attribute
/// `format` names a navmc results file ("FILE: not an HDF5 file (empty)", "FILE: not an HDF5
/// file", "FILE: an HDF5 file but not a navmc results file (no root attribute format)").
void check_results_file(const std::string& path);
/// check_results_file(), then opens it read-only.
io::File open_results_file(const std::string& path);

/// The runs a reader may trust: the root attribute `runs_committed` (a killed file holds
/// rows past it that are not).
std::size_t committed_runs(const io::File& f);

/// One per-run dataset: its rows are runs, each of `width` values (row-major components).
struct RunColumn {
  explicit RunColumn(io::Dataset ds) : dataset(std::move(ds)) {}
  io::Dataset dataset;
  std::string name;   ///< path below /runs ("radar/rms/pos", "params/sensors.egi.tau_s"), or "timing/…"
  std::string units;  ///< the `units` attribute; "" if it has none (strings)
  io::ElementKind kind = io::ElementKind::floating;
  std::size_t width = 1;  ///< values per run (1 for a dataset of shape (R))
  /// The component names appended to `name`: {""} for width 1, else "[0]", "[1]", … (and
  /// "[i][j]" for a row of rank 2).
  std::vector<std::string> components;
};

/// Every dataset under /runs (recursively, in name order, /runs/index first) and under
/// /timing, each with at least `runs` rows; throws DataFileError naming the file and the
/// dataset otherwise, or for an element type a reader cannot print (compound, enum, …).
std::vector<RunColumn> run_columns(const io::File& f, std::size_t runs);

/// The column `name` (below /runs) as doubles, runs × width, row-major; integers converted
/// (exactly below 2^53). Throws DataFileError if it is missing or holds strings.
std::vector<double> read_numeric_column(const io::File& f, const std::string& name, std::size_t runs,
                                        std::size_t* width = nullptr);

}  // namespace navmc::cli
