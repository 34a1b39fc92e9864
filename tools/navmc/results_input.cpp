// Reading a campaign results file generically (results_input.hpp).

#include "results_input.hpp"

#include <algorithm>
#include <filesystem>
#include <system_error>

#include "core/error.hpp"
#include "engine/results.hpp"

namespace navmc::cli {
namespace {

constexpr const char* kFormatPrefix = "navmc-results";

std::string component_suffix(const io::Dims& dims, std::size_t flat) {
  // dims are the row's own (after the run dimension); the last varies fastest.
  std::vector<std::size_t> index(dims.size());
  for (std::size_t d = dims.size(); d-- > 0;) {
    index[d] = flat % dims[d];
    flat /= dims[d];
  }
  std::string s;
  for (std::size_t i : index) s += "[" + std::to_string(i) + "]";
  return s;
}

RunColumn make_column(const io::File& f, const std::string& path, std::size_t runs) {
  RunColumn c{io::Dataset::open(f, path)};
  c.name = path.substr(path.starts_with("/runs/") ? 6 : 1);
  const io::Dims dims = c.dataset.dims();
  if (dims.empty() || dims[0] < runs) {
    throw DataFileError(f.file_name(), 0,
                        path + ": " + std::to_string(dims.empty() ? 0 : dims[0]) + " rows, fewer than the " +
                            std::to_string(runs) + " committed runs");
  }
  c.kind = c.dataset.element_kind();
  if (c.kind == io::ElementKind::other) {
    throw DataFileError(f.file_name(), 0, path + ": elements are neither numbers nor strings");
  }
  const io::Dims row(dims.begin() + 1, dims.end());
  // navmc writes a few values per run and column (a vector, a state block); a damaged file may
  // claim billions (the results fuzzer's finding: the components' names ran out of memory).
  constexpr std::size_t kMaxWidth = 4096;
  c.width = 1;
  for (std::size_t d : row) {
    if (d != 0 && c.width > kMaxWidth / d) {
      throw DataFileError(f.file_name(), 0,
                          path + ": more than " + std::to_string(kMaxWidth) +
                              " values per run, which no navmc results file holds: the file is damaged");
    }
    c.width *= d;
  }
  for (std::size_t k = 0; k < c.width; ++k) c.components.push_back(component_suffix(row, k));
  if (io::has_attribute(c.dataset, "units")) c.units = io::read_attribute_string(c.dataset, "units");
  return c;
}

}  // namespace

void check_results_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(path, ec) && std::filesystem::file_size(path, ec) == 0 && !ec) {
    throw DataFileError(path, 0, "not an HDF5 file (it is empty)");
  }
  if (!io::is_hdf5_file(path)) throw DataFileError(path, 0, "not an HDF5 file (navmc run writes results files)");
  const io::File f = io::File::open_read_only(path);
  if (!io::has_attribute(f, "format") || !io::read_attribute_string(f, "format").starts_with(kFormatPrefix)) {
    throw DataFileError(path, 0, "an HDF5 file but not a navmc results file (no root attribute format = \"navmc-results 1\")");
  }
}

io::File open_results_file(const std::string& path) {
  check_results_file(path);
  io::File f = io::File::open_read_only(path);
  engine::check_results_layout(f, path);
  return f;
}

std::size_t committed_runs(const io::File& f) {
  if (!io::has_attribute(f, "runs_committed")) {
    throw DataFileError(f.file_name(), 0, "no root attribute runs_committed");
  }
  return io::read_attribute_uint64(f, "runs_committed");
}

std::vector<RunColumn> run_columns(const io::File& f, std::size_t runs) {
  std::vector<RunColumn> out;
  if (!io::exists(f, "/runs/index")) throw DataFileError(f.file_name(), 0, "no /runs/index");
  out.push_back(make_column(f, "/runs/index", runs));
  for (const std::string& p : io::dataset_paths(f, "/runs")) {
    if (p != "/runs/index") out.push_back(make_column(f, p, runs));
  }
  if (io::exists(f, "/timing")) {
    for (const std::string& p : io::dataset_paths(f, "/timing")) out.push_back(make_column(f, p, runs));
  }
  return out;
}

std::vector<double> read_numeric_column(const io::File& f, const std::string& name, std::size_t runs,
                                        std::size_t* width) {
  const std::string path = "/runs/" + name;
  if (!io::exists(f, path)) throw DataFileError(f.file_name(), 0, "no dataset " + path);
  const RunColumn c = make_column(f, path, runs);
  if (width) *width = c.width;
  switch (c.kind) {
    case io::ElementKind::floating: return io::read_rows<double>(c.dataset, 0, runs).data;
    case io::ElementKind::signed_integer: {
      const auto v = io::read_rows<std::int64_t>(c.dataset, 0, runs).data;
      return {v.begin(), v.end()};
    }
    case io::ElementKind::unsigned_integer: {
      const auto v = io::read_rows<std::uint64_t>(c.dataset, 0, runs).data;
      return {v.begin(), v.end()};
    }
    default: throw DataFileError(f.file_name(), 0, path + ": not numeric");
  }
}

}  // namespace navmc::cli
