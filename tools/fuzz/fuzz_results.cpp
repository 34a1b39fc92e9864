// Fuzz target: the results-file readers, each as a command uses it on a file given by the
// user: summarize (check_results_file, engine::summarize_results, also grouped post hoc by
// a dispersed target, and its text formatting), export (open_results_file,
// committed_runs, run_columns, every row of every column), sensitivity (read_numeric_column),
// rerun (engine::campaign_of_results), status (engine::inventory) and the in-memory view
// (engine::open_results_view). The input is the bytes of an HDF5 file, written to a private
// temporary folder and named there.
//
// Mutations: byte-level mutation of HDF5 mostly finds bugs of libhdf5 itself, so the custom
// mutator is structure-aware (through the HDF5 C API on a copy: an object or attribute
// deleted, a dataset replaced by one of another length, type or shape, or by a huge sparse
// one, an attribute's value or type changed — the recorded campaign gets TOML mutations —,
// stray datasets, groups and links, values overwritten, two datasets swapped, the file
// truncated). NAVMC_FUZZ_RESULTS_MUTATION=raw (libFuzzer's byte mutations only) or both
// (half each) for the one-off runs; structure is the default.
//
// The contract is fuzz_contract.hpp's, with an io::Hdf5Error that is a read error a refusal
// (navmc exits 2 on it), no line (HDF5 files have none); every reader must also close every
// HDF5 object it opened. tools/fuzz/README.md says how to run it.

#include <hdf5.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "engine/campaign.hpp"
#include "engine/io/probe.hpp"
#include "engine/results.hpp"
#include "engine/summary.hpp"
#include "fuzz_contract.hpp"
#include "fuzz_mutators.hpp"
#include "fuzz_campaign_common.hpp"
#include "results_input.hpp"
#include "summary_format.hpp"

extern "C" std::size_t LLVMFuzzerMutate(std::uint8_t* data, std::size_t size, std::size_t max_size);

// summary_format.cpp's summary_json() (not called here) uses two helpers of cmd_imu.cpp, which
// is not compiled in; without link-time optimization its references need a definition.
namespace navmc::cli {
std::string json_number(double v) { return std::to_string(v); }
std::string json_string(const std::string& s) { return "\"" + s + "\""; }
}  // namespace navmc::cli

namespace {

using namespace navmc;

/// The private folder of this process, removed at exit.
const std::filesystem::path& work_dir() {
  static const std::filesystem::path d = [] {
    std::filesystem::path p =
        std::filesystem::temp_directory_path() / ("navmc-fuzz-results." + std::to_string(::getpid()));
    std::filesystem::create_directories(p);
    return p;
  }();
  return d;
}

const std::string& input_path() {
  static const std::string p = (work_dir() / "fuzz-input.h5").string();
  return p;
}

const fuzz::Expectation& expectation() {
  static const fuzz::Expectation e{"results", {input_path()}, false, {}, true, false};
  return e;
}

/// For the readers whose errors may name what the file records (the campaign's file, a
/// `--by` taken from the file) rather than the file.
const fuzz::Expectation& expectation_any_name() {
  static const fuzz::Expectation e{"results", {input_path()}, false, {}, true, true};
  return e;
}

void write_bytes(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) {
    std::fprintf(stderr, "fuzz_results: cannot write %s\n", path.c_str());
    std::abort();
  }
}

/// What the readers produced from one file, for the digest of an accepted input.
struct Reading {
  std::string summary, columns, campaign, inventory;
  bool lengths_disagree = false;   ///< a /runs or /timing dataset with another row count than runs_committed
  bool counts_disagree = false;    ///< ok + diverged + failed != runs in the file
};

/// The HDF5 identifiers open before any reader ran: libhdf5_cpp, where the link keeps it, holds
/// its predefined types (H5::PredType, 125 datatypes in 1.10.8) for the process's lifetime.
ssize_t& identifiers_at_start() {
  static ssize_t n = 0;
  return n;
}

/// One reader: its outcome is counted under `reader`; true if it accepted. A reader that
/// leaves HDF5 identifiers open (returning or throwing) is a finding naming it.
template <class Body>
bool reader(const char* name, std::string& refusal, Body&& body, bool any_name = false) {
  const std::optional<std::string> type = fuzz::refusal_type(any_name ? expectation_any_name() : expectation(), body);
  if (const ssize_t open = H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL) - identifiers_at_start(); open > 0) {
    // The library's state is no longer the next input's own (closing them by force can crash
    // it): the run ends here, with the statistics, even in keep-going mode.
    fuzz::statistics().findings[std::string(name) + " left HDF5 identifiers open"]++;
    fuzz::print_statistics();
    fuzz::keep_going() = false;
    fuzz::finding(std::string(name) + " left " + std::to_string(open) + " HDF5 identifiers open (" +
                  (type ? "refusing with " + *type : std::string("accepting")) + ")");
  }
  if (!type) {
    ++fuzz::statistics().notes[std::string(name) + ": accepted"];
    return true;
  }
  ++fuzz::statistics().notes[std::string(name) + ": refused, " + *type];
  if (refusal.empty()) refusal = *type;
  return false;
}

void check_summary(const engine::ResultsSummary& s, Reading& r) {
  if (s.ok + s.diverged + s.failed != s.runs_in_file) r.counts_disagree = true;
  for (const engine::FilterSummary& f : s.filters) {
    for (const engine::Chi2Summary* c : {&f.anees, &f.anees_inertial}) {
      for (double x : {c->fraction_inside, c->fraction_above, c->fraction_below}) {
        fuzz::require_benign(std::isnan(x) || (x >= 0.0 && x <= 1.0), "a χ² fraction outside [0, 1]: " + c->name);
      }
    }
  }
}

/// Every reader on the file at input_path(). Returns "" if every one accepted, else the
/// first refusal's type.
std::string read_all(Reading& out) {
  const std::string& path = input_path();
  std::string refusal;
  // summarize
  bool results_file = reader("check_results_file", refusal, [&] { cli::check_results_file(path); });
  if (results_file) {
    reader("summarize", refusal, [&] {
      const engine::ResultsSummary s = engine::summarize_results(path);
      check_summary(s, out);
      out.summary = cli::summary_text(s);
    });
  }
  if (results_file) {
    // post hoc groups: the first dispersed target of the file
    std::string by;
    fuzz::must_not_throw("listing /runs/params", [&] {
      try {
        const io::File f = io::File::open_read_only(path);
        if (io::exists(f, "/runs/params")) {
          const std::vector<std::string> names = io::child_names(io::Group::open(f, "/runs/params"));
          if (!names.empty()) {
            // a vector target groups by a component (`target[0]`), as summarize --by takes it
            const io::Dims d = io::Dataset::open(f, "/runs/params/" + names.front()).dims();
            by = names.front() + (d.size() > 1 ? "[0]" : "");
          }
        }
      } catch (const io::Hdf5Error&) {
        // the readers below say what is wrong with the file
      }
    });
    if (!by.empty()) {
      const auto grouped = [&] { out.summary += cli::summary_text(engine::summarize_results(path, by), true); };
      reader("summarize --by", refusal, grouped, true);
    }
  }
  // export and sensitivity
  reader("export", refusal, [&] {
    const io::File f = cli::open_results_file(path);
    const std::size_t runs = cli::committed_runs(f);
    for (const cli::RunColumn& c : cli::run_columns(f, runs)) {
      std::uint64_t h = 0;
      switch (c.kind) {
        case io::ElementKind::floating:
          for (double v : io::read_rows<double>(c.dataset, 0, runs).data) h = h * 31 + std::hash<double>{}(v);
          break;
        case io::ElementKind::signed_integer:
          for (std::int64_t v : io::read_rows<std::int64_t>(c.dataset, 0, runs).data) {
            h = h * 31 + static_cast<std::uint64_t>(v);
          }
          break;
        case io::ElementKind::unsigned_integer:
          for (std::uint64_t v : io::read_rows<std::uint64_t>(c.dataset, 0, runs).data) h = h * 31 + v;
          break;
        case io::ElementKind::string:
          for (const std::string& v : io::read_rows<std::string>(c.dataset, 0, runs).data) {
            h = h * 31 + std::hash<std::string>{}(v);
          }
          break;
        case io::ElementKind::other: break;
      }
      out.columns += c.name + c.units + std::to_string(c.width) + ":" + std::to_string(h) + "\n";
    }
  });
  reader("sensitivity", refusal, [&] {
    const io::File f = cli::open_results_file(path);
    const std::size_t runs = cli::committed_runs(f);
    const std::vector<double> status = cli::read_numeric_column(f, "status", runs);
    fuzz::require_benign(status.size() == runs, "read_numeric_column(status) gave another length than the runs");
    if (io::exists(f, "/runs/params")) {
      for (const std::string& p : io::child_names(io::Group::open(f, "/runs/params"))) {
        // presets (strings) are not what sensitivity reads as numbers
        if (io::Dataset::open(f, "/runs/params/" + p).element_kind() == io::ElementKind::string) continue;
        std::size_t width = 0;
        const std::vector<double> v = cli::read_numeric_column(f, "params/" + p, runs, &width);
        fuzz::require_benign(v.size() == runs * width, "read_numeric_column gave another size than runs x width");
      }
    }
  });
  // rerun's campaign
  reader("rerun (campaign_of_results)", refusal, [&] {
    const io::File f = cli::open_results_file(path);
    const engine::Campaign c = engine::campaign_of_results(f);
    out.campaign = std::to_string(fuzz::campaign_digest(c));
  }, true);
  // status
  reader("status (inventory)", refusal, [&] {
    const engine::ResultsInventory inv = engine::inventory({path});
    out.inventory = inv.present.text() + "|" + inv.failed.text() + "|" + inv.diverged.text() + "|" +
                    std::to_string(inv.runs_requested) + "|" + std::to_string(inv.problems.size());
  });
  // the view every reader of a results path goes through
  reader("open_results_view", refusal, [&] { (void)engine::open_results_view(path); });
  // datasets that disagree in length with runs_committed (issue 17: every reader must refuse)
  try {
    const io::File f = io::File::open_read_only(path);
    if (io::has_attribute(f, "runs_committed")) {
      const std::uint64_t committed = io::read_attribute_uint64(f, "runs_committed");
      for (const char* g : {"/runs", "/timing"}) {
        if (!io::exists(f, g)) continue;
        for (const std::string& p : io::dataset_paths(f, g)) {
          const io::Dims d = io::Dataset::open(f, p).dims();
          if (d.empty() || d[0] != committed) out.lengths_disagree = true;
        }
      }
    }
  } catch (const std::exception&) {
    // not readable this way: the readers above said so
  }
  return refusal;
}

std::set<std::uint64_t>& seed_digests() {
  static std::set<std::uint64_t> s;
  return s;
}

std::uint64_t digest(const Reading& r) {
  return fuzz::text_digest(r.summary + "\x01" + r.columns + "\x01" + r.campaign + "\x01" + r.inventory);
}

// ------------------------------------------------------------------------------------------
// The structure-aware mutator.

/// Unique ownership of one HDF5 identifier and its close function.
class Id {
 public:
  Id(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Id() {
    if (id_ >= 0) close_(id_);
  }
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  operator hid_t() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

struct Tree {
  std::vector<std::string> datasets, groups{"/"}, links;
};

herr_t visit_link(hid_t group, const char* name, const H5L_info_t* info, void* op) {
  Tree& t = *static_cast<Tree*>(op);
  const std::string path = std::string("/") + name;
  t.links.push_back(path);
  if (info->type != H5L_TYPE_HARD) return 0;
  const hid_t o = H5Oopen(group, name, H5P_DEFAULT);
  if (o < 0) return 0;
  const H5I_type_t type = H5Iget_type(o);
  if (type == H5I_DATASET) t.datasets.push_back(path);
  if (type == H5I_GROUP) t.groups.push_back(path);
  H5Oclose(o);
  return 0;
}

herr_t collect_attribute(hid_t, const char* name, const H5A_info_t*, void* op) {
  static_cast<std::vector<std::string>*>(op)->emplace_back(name);
  return 0;
}

std::string parent_of(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  return slash == 0 || slash == std::string::npos ? "/" : path.substr(0, slash);
}
std::string leaf_of(const std::string& path) { return path.substr(path.rfind('/') + 1); }

/// A string attribute's value (variable or fixed length); "" if it is not a string.
std::string read_string_attribute(hid_t attr) {
  const Id type(H5Aget_type(attr), H5Tclose);
  if (!type.ok() || H5Tget_class(type) != H5T_STRING) return "";
  const Id space(H5Aget_space(attr), H5Sclose);
  if (H5Sget_simple_extent_npoints(space) != 1) return "";
  if (H5Tis_variable_str(type) > 0) {
    const Id mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem, H5T_VARIABLE);
    H5Tset_cset(mem, H5Tget_cset(type));
    char* s = nullptr;
    if (H5Aread(attr, mem, &s) < 0 || !s) return "";
    std::string v(s);
    H5free_memory(s);
    return v;
  }
  const std::size_t n = H5Tget_size(type);
  if (n == 0 || n > (1u << 24)) return "";
  std::string v(n, '\0');
  if (H5Aread(attr, type, v.data()) < 0) return "";
  return v.substr(0, v.find('\0'));
}

void write_string_attribute(hid_t obj, const std::string& name, const std::string& value) {
  const Id type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  const Id space(H5Screate(H5S_SCALAR), H5Sclose);
  const Id a(H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  const char* p = value.c_str();
  if (a.ok()) H5Awrite(a, type, &p);
}

template <class T>
void write_scalar_attribute(hid_t obj, const std::string& name, hid_t file_type, hid_t mem_type, T value,
                            std::size_t count = 1) {
  const hsize_t dims[1] = {count};
  const Id space(count == 1 ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, dims, nullptr), H5Sclose);
  const Id a(H5Acreate2(obj, name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  const std::vector<T> values(count, value);
  if (a.ok()) H5Awrite(a, mem_type, values.data());
}

double boundary_double(fuzz::Rng& r) {
  static const double kValues[] = {0.0,      -0.0,   1.0,    -1.0,   0.5,     2.0,    3.0,
                                   1e308,    -1e308, 1e-308, 4.9e-324, 9.223372036854775807e18,
                                   1.8446744073709552e19, 1e9, 1e12, 1e15, 100.0,
                                   std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                                   std::numeric_limits<double>::quiet_NaN()};
  return kValues[r.below(sizeof kValues / sizeof kValues[0])];
}
std::int64_t boundary_int(fuzz::Rng& r) {
  static const std::int64_t kValues[] = {0, 1, 2, 3, -1, -2, 7, 255, 256, 1023, 65535, 2147483647, -2147483648LL,
                                         std::numeric_limits<std::int64_t>::max(),
                                         std::numeric_limits<std::int64_t>::min(), 1LL << 40, 1LL << 53, 1LL << 62};
  return kValues[r.below(sizeof kValues / sizeof kValues[0])];
}
std::uint64_t boundary_uint(fuzz::Rng& r) {
  static const std::uint64_t kValues[] = {0, 1, 2, 3, 4, 24, 255, 1023, 1ULL << 32, 1ULL << 40, 1ULL << 53,
                                          1ULL << 63, std::numeric_limits<std::uint64_t>::max(),
                                          std::numeric_limits<std::uint64_t>::max() - 1};
  return kValues[r.below(sizeof kValues / sizeof kValues[0])];
}

/// A new text for a string attribute: the recorded campaign gets TOML and line mutations, the
/// overrides new `--set` lines, any other text byte mutations or a boundary text.
std::string mutated_text(const std::string& name, const std::string& old, fuzz::Rng& r) {
  std::string s = old;
  constexpr std::size_t kMax = 1 << 20;
  if (name == "campaign_toml" && !r.one_in(8)) {
    switch (r.below(4)) {
      case 0: fuzz::mutate_lines(s, r, kMax); break;
      case 1: fuzz::replace_number(s, r, kMax, false); break;
      default: fuzz::mutate_toml(s, r, kMax, fuzz::campaign_vocabulary()); break;
    }
    return s;
  }
  if (name == "campaign_overrides" && !r.one_in(4)) {
    const fuzz::TomlVocabulary& v = fuzz::campaign_vocabulary();
    return s + (s.empty() || s.ends_with('\n') ? "" : "\n") + r.pick(v.keys) + "=" + fuzz::toml_value(r, v);
  }
  static const std::vector<std::string> kTexts = {"", "navmc-results 1", "navmc-results 2", "navmc-results",
                                                  "complete", "partial", "interrupted", "segment", "rerun",
                                                  "running", "record", "full_rate", "all", "merged", "grid",
                                                  "latin_hypercube", "monte_carlo", "1", "m", "\xff\xfe", ".",
                                                  "../..", "/nonexistent"};
  switch (r.below(4)) {
    case 0: return r.pick(kTexts);
    case 1: return std::string(r.between(1000, 100000), 'x');
    default:
      fuzz::mutate_bytes(s, r, kMax, {});
      return s.substr(0, s.find('\0'));
  }
}

/// A dataset `name` in `loc` of a random element type and `dims` (empty: scalar), filled
/// with boundary values; dims of more than 2^16 elements make a chunked dataset with no
/// chunk written (huge in extent, small in the file).
void create_dataset(hid_t loc, const std::string& name, const std::vector<hsize_t>& dims, fuzz::Rng& r) {
  hsize_t count = 1;
  bool huge = false;
  for (hsize_t d : dims) {
    if (d != 0 && count > (hsize_t{1} << 62) / d) huge = true;
    count *= d;
  }
  huge = huge || count > (1u << 16);
  const Id space(dims.empty() ? H5Screate(H5S_SCALAR)
                              : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                 H5Sclose);
  if (!space.ok()) return;
  const Id dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  if (huge && !dims.empty()) {
    std::vector<hsize_t> chunk(dims.size(), 1);
    chunk.back() = std::min<hsize_t>(dims.back() == 0 ? 1 : dims.back(), 1024);
    H5Pset_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data());
  }
  const Id vstr(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(vstr, H5T_VARIABLE);
  H5Tset_cset(vstr, H5T_CSET_UTF8);
  const Id fstr(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(fstr, 8);
  const Id compound(H5Tcreate(H5T_COMPOUND, 16), H5Tclose);
  H5Tinsert(compound, "a", 0, H5T_NATIVE_DOUBLE);
  H5Tinsert(compound, "b", 8, H5T_NATIVE_INT64);
  const std::size_t kind = r.below(10);
  const hid_t types[] = {H5T_IEEE_F64LE, H5T_STD_I64LE, H5T_STD_U64LE, H5T_STD_U8LE, H5T_STD_I32LE,
                         H5T_IEEE_F32LE, vstr,          fstr,          compound,     H5T_STD_I8LE};
  const hid_t type = types[kind];
  const Id ds(H5Dcreate2(loc, name.c_str(), type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose);
  if (!ds.ok() || huge || count == 0) return;
  const auto n = static_cast<std::size_t>(count);
  if (kind == 0 || kind == 5) {
    std::vector<double> v(n);
    for (double& x : v) x = r.one_in(2) ? static_cast<double>(r.below(4)) : boundary_double(r);
    H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  } else if (kind == 1 || kind == 4 || kind == 9) {
    std::vector<std::int64_t> v(n);
    for (std::int64_t& x : v) x = r.one_in(2) ? static_cast<std::int64_t>(r.below(4)) : boundary_int(r);
    H5Dwrite(ds, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  } else if (kind == 2 || kind == 3) {
    std::vector<std::uint64_t> v(n);
    for (std::uint64_t& x : v) x = r.one_in(2) ? r.below(4) : boundary_uint(r);
    H5Dwrite(ds, H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  } else if (kind == 6) {
    std::vector<std::string> text(n);
    std::vector<const char*> p(n);
    for (std::size_t k = 0; k < n; ++k) {
      text[k] = r.one_in(2) ? std::string() : "m";
      p[k] = text[k].c_str();
    }
    H5Dwrite(ds, vstr, H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data());
  }
}

/// The dims of a dataset (empty for a scalar; nullopt if unreadable).
std::optional<std::vector<hsize_t>> dims_of(hid_t ds) {
  const Id space(H5Dget_space(ds), H5Sclose);
  if (!space.ok()) return std::nullopt;
  const int rank = H5Sget_simple_extent_ndims(space);
  if (rank < 0 || rank > 32) return std::nullopt;
  std::vector<hsize_t> d(static_cast<std::size_t>(rank));
  if (rank > 0) H5Sget_simple_extent_dims(space, d.data(), nullptr);
  return d;
}

/// NAVMC_FUZZ_RESULTS_NO_CYCLES=1: no group made to contain itself (to look past that
/// finding in a long run: io::dataset_paths recurses without end on such a file).
bool no_cycles() {
  static const bool b = fuzz::env_or("NAVMC_FUZZ_RESULTS_NO_CYCLES", "0") == "1";
  return b;
}

/// One structural mutation of the open file `f`.
void mutate_structure(hid_t f, fuzz::Rng& r) {
  Tree t;
  H5Lvisit(f, H5_INDEX_NAME, H5_ITER_INC, visit_link, &t);
  const std::vector<std::string>& any = r.one_in(2) && !t.datasets.empty() ? t.datasets : t.groups;
  switch (r.below(12)) {
    case 0: {  // delete an object (a dataset, mostly)
      const std::vector<std::string>& from = r.one_in(4) || t.datasets.empty() ? t.links : t.datasets;
      if (!from.empty()) H5Ldelete(f, r.pick(from).c_str(), H5P_DEFAULT);
      break;
    }
    case 1:
    case 2: {  // an attribute deleted, or its value changed (same type), or its type changed
      const std::string& path = r.pick(any);
      const Id obj(H5Oopen(f, path.c_str(), H5P_DEFAULT), H5Oclose);
      if (!obj.ok()) break;
      std::vector<std::string> names;
      H5Aiterate2(obj, H5_INDEX_NAME, H5_ITER_INC, nullptr, collect_attribute, &names);
      if (names.empty()) break;
      const std::string name = r.pick(names);
      H5T_class_t cls = H5T_NO_CLASS;
      bool is_signed = true;
      std::string old;
      hsize_t points = 1;
      {
        const Id a(H5Aopen(obj, name.c_str(), H5P_DEFAULT), H5Aclose);
        if (!a.ok()) break;
        const Id type(H5Aget_type(a), H5Tclose);
        const Id space(H5Aget_space(a), H5Sclose);
        cls = H5Tget_class(type);
        is_signed = cls != H5T_INTEGER || H5Tget_sign(type) != H5T_SGN_NONE;
        old = read_string_attribute(a);
        points = static_cast<hsize_t>(std::max<hssize_t>(H5Sget_simple_extent_npoints(space), 0));
      }
      H5Adelete(obj, name.c_str());
      const std::size_t what = r.below(4);
      if (what == 0) break;  // deleted
      const bool change_type = what == 1;
      const std::size_t count = r.one_in(6) ? r.between(0, 3) : std::max<std::size_t>(1, points);
      if ((cls == H5T_STRING) != change_type) {
        write_string_attribute(obj, name, change_type ? r.pick(fuzz::boundary_numbers()) : mutated_text(name, old, r));
      } else if (cls == H5T_FLOAT || (change_type && r.one_in(2))) {
        write_scalar_attribute(obj, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, boundary_double(r), count);
      } else if (is_signed && !change_type) {
        write_scalar_attribute(obj, name, H5T_STD_I64LE, H5T_NATIVE_INT64, boundary_int(r), count);
      } else {
        write_scalar_attribute(obj, name, H5T_STD_U64LE, H5T_NATIVE_UINT64, boundary_uint(r), count);
      }
      break;
    }
    case 3:
    case 4: {  // a dataset replaced by one of another length, type or shape
      if (t.datasets.empty()) break;
      const std::string path = r.pick(t.datasets);
      std::vector<hsize_t> dims;
      {
        const Id ds(H5Dopen2(f, path.c_str(), H5P_DEFAULT), H5Dclose);
        if (!ds.ok()) break;
        dims = dims_of(ds).value_or(std::vector<hsize_t>{});
      }
      switch (r.below(5)) {
        case 0:  // another length
          if (dims.empty()) dims.push_back(1);
          dims[0] = r.one_in(3) ? r.below(3) : (r.one_in(2) ? dims[0] + 1 : (dims[0] > 0 ? dims[0] - 1 : 2));
          break;
        case 1: break;  // same shape, another type
        case 2:         // another rank
          if (!dims.empty() && r.one_in(2)) {
            dims.pop_back();
          } else {
            dims.push_back(r.between(1, 3));
          }
          break;
        case 3:  // another width
          if (dims.size() < 2) dims.resize(2, 1);
          dims.back() = r.between(0, 5);
          break;
        default:  // huge in extent
          if (dims.empty()) dims.push_back(1);
          (r.one_in(2) ? dims.front() : dims.back()) = r.one_in(2) ? (hsize_t{1} << 40) : (hsize_t{1} << 31);
          break;
      }
      const std::string parent = parent_of(path);
      const Id g(H5Oopen(f, parent.c_str(), H5P_DEFAULT), H5Oclose);
      if (!g.ok()) break;
      // keep the units attribute's text, where there is one, so the readers see a plausible dataset
      H5Ldelete(f, path.c_str(), H5P_DEFAULT);
      create_dataset(g, leaf_of(path), dims, r);
      if (r.one_in(2)) {
        const Id ds(H5Dopen2(g, leaf_of(path).c_str(), H5P_DEFAULT), H5Dclose);
        if (ds.ok()) write_string_attribute(ds, "units", r.one_in(2) ? "m" : "1");
      }
      break;
    }
    case 5: {  // values overwritten: one element, a boundary value
      if (t.datasets.empty()) break;
      const Id ds(H5Dopen2(f, r.pick(t.datasets).c_str(), H5P_DEFAULT), H5Dclose);
      if (!ds.ok()) break;
      const Id type(H5Dget_type(ds), H5Tclose);
      const H5T_class_t cls = H5Tget_class(type);
      const auto dims = dims_of(ds);
      if (!dims || (cls != H5T_FLOAT && cls != H5T_INTEGER)) break;
      const Id space(H5Dget_space(ds), H5Sclose);
      std::vector<hsize_t> at(dims->size()), one(dims->size(), 1);
      for (std::size_t k = 0; k < dims->size(); ++k) {
        if ((*dims)[k] == 0) return;
        at[k] = r.below(static_cast<std::size_t>(std::min<hsize_t>((*dims)[k], hsize_t{1} << 40)));
      }
      if (!dims->empty()) H5Sselect_hyperslab(space, H5S_SELECT_SET, at.data(), nullptr, one.data(), nullptr);
      const Id mem(H5Screate(H5S_SCALAR), H5Sclose);
      if (cls == H5T_FLOAT) {
        const double v = boundary_double(r);
        H5Dwrite(ds, H5T_NATIVE_DOUBLE, mem, space, H5P_DEFAULT, &v);
      } else if (H5Tget_sign(type) == H5T_SGN_NONE) {
        const std::uint64_t v = r.one_in(2) ? r.below(8) : boundary_uint(r);
        H5Dwrite(ds, H5T_NATIVE_UINT64, mem, space, H5P_DEFAULT, &v);
      } else {
        const std::int64_t v = boundary_int(r);
        H5Dwrite(ds, H5T_NATIVE_INT64, mem, space, H5P_DEFAULT, &v);
      }
      break;
    }
    case 6:
    case 7: {  // a stray object: a dataset, a group, a dangling, looping or external link
      const std::string& group = r.pick(t.groups);
      static const std::vector<std::string> kNames = {"zz", "extra", "index", "status", "0", "a b", "t_s",
                                                      "units", "runs", "params", "rms", "pos"};
      const std::string name = r.pick(kNames) + (r.one_in(2) ? "" : std::to_string(r.below(10)));
      const Id g(H5Oopen(f, group.c_str(), H5P_DEFAULT), H5Oclose);
      if (!g.ok() || H5Lexists(g, name.c_str(), H5P_DEFAULT) != 0) break;
      switch (r.below(6)) {
        case 0:
        case 1: {
          std::vector<hsize_t> dims;
          for (std::size_t k = r.below(3); k > 0; --k) dims.push_back(r.below(5));
          create_dataset(g, name, dims, r);
          break;
        }
        case 2: {
          const Id sub(H5Gcreate2(g, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
          break;
        }
        case 3: {
          const std::string target = r.one_in(2) ? std::string("/nowhere") : r.pick(t.links);
          H5Lcreate_soft(target.c_str(), g, name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
          break;
        }
        case 4:  // a group that contains itself or the root (NAVMC_FUZZ_RESULTS_NO_CYCLES=1: a hard link to a dataset)
          if (no_cycles()) {
            if (!t.datasets.empty()) {
              H5Lcreate_hard(f, r.pick(t.datasets).c_str(), g, name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
            }
          } else {
            H5Lcreate_hard(f, r.one_in(2) ? group.c_str() : "/", g, name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
          }
          break;
        default: H5Lcreate_external("missing-file.h5", "/x", g, name.c_str(), H5P_DEFAULT, H5P_DEFAULT); break;
      }
      break;
    }
    case 8: {  // two datasets swapped
      if (t.datasets.size() < 2) break;
      const std::string a = r.pick(t.datasets), b = r.pick(t.datasets);
      if (a == b || a.starts_with(b) || b.starts_with(a)) break;
      const std::string tmp = "/navmc-fuzz-swap";
      if (H5Lmove(f, a.c_str(), f, tmp.c_str(), H5P_DEFAULT, H5P_DEFAULT) < 0) break;
      H5Lmove(f, b.c_str(), f, a.c_str(), H5P_DEFAULT, H5P_DEFAULT);
      H5Lmove(f, tmp.c_str(), f, b.c_str(), H5P_DEFAULT, H5P_DEFAULT);
      break;
    }
    case 9: {  // a group emptied of its datasets, or deleted whole
      if (t.groups.size() < 2) break;
      const std::string g = t.groups[1 + r.below(t.groups.size() - 1)];
      if (r.one_in(2)) {
        H5Ldelete(f, g.c_str(), H5P_DEFAULT);
      } else {
        for (const std::string& d : t.datasets) {
          if (d.starts_with(g + "/")) H5Ldelete(f, d.c_str(), H5P_DEFAULT);
        }
      }
      break;
    }
    default: {  // a root attribute's value changed (runs_committed, runs_requested, campaign_toml ...)
      std::vector<std::string> names;
      H5Aiterate2(f, H5_INDEX_NAME, H5_ITER_INC, nullptr, collect_attribute, &names);
      if (names.empty()) break;
      const std::string name = r.pick(names);
      std::string old;
      H5T_class_t cls = H5T_NO_CLASS;
      {
        const Id a(H5Aopen(f, name.c_str(), H5P_DEFAULT), H5Aclose);
        if (!a.ok()) break;
        const Id type(H5Aget_type(a), H5Tclose);
        cls = H5Tget_class(type);
        old = read_string_attribute(a);
      }
      H5Adelete(f, name.c_str());
      if (cls == H5T_STRING) {
        write_string_attribute(f, name, mutated_text(name, old, r));
      } else if (cls == H5T_FLOAT) {
        write_scalar_attribute(f, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, boundary_double(r));
      } else {
        write_scalar_attribute(f, name, H5T_STD_U64LE, H5T_NATIVE_UINT64, boundary_uint(r));
      }
      break;
    }
  }
}

std::string mutation_mode() {
  static const std::string m = fuzz::env_or("NAVMC_FUZZ_RESULTS_MUTATION", "structure");
  return m;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  io::take_over_library_shutdown();
  std::atexit(io::shut_down_library);
  std::atexit([] {
    std::error_code ec;
    std::filesystem::remove_all(work_dir(), ec);
  });
  fuzz::begin_family("results");
  (void)fuzz::campaign_vocabulary();
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  identifiers_at_start() = H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL);
  // As navmc reads a file: in a child process first (engine/io/probe.hpp), so that a file on
  // which libhdf5 crashes or loops is refused; the stall limit is under the 1 s hang rule.
  io::set_read_probe(io::ReadProbe{true, std::stod(fuzz::env_or("NAVMC_FUZZ_PROBE_STALL_S", "0.5"))});
  std::vector<std::string> seeds;
  std::stringstream list(fuzz::env_or("NAVMC_FUZZ_SEEDS", ""));
  for (std::string item; std::getline(list, item, ':');) {
    std::error_code ec;
    if (std::filesystem::is_directory(item, ec)) {
      for (const std::string& f : fuzz::files_in(item)) seeds.push_back(f);
    } else if (!item.empty()) {
      seeds.push_back(item);
    }
  }
  for (const std::string& s : seeds) {
    const std::string bytes = fuzz::read_file(s);
    write_bytes(input_path(), reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    io::forget_probed_files();
    Reading r;
    if (read_all(r).empty()) seed_digests().insert(digest(r));
  }
  fuzz::statistics().notes.clear();
  fuzz::statistics().refused_by_type.clear();
  fuzz::statistics().refused = 0;
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const fuzz::TriedInput scope(data, size);
  write_bytes(input_path(), data, size);
  io::forget_probed_files();  // the same path, rewritten perhaps within the clock's resolution
  try {
    io::probe_if_enabled(input_path());
  } catch (const io::Hdf5Error& e) {
    const bool crashed = std::string(e.detail()).find("crashed") != std::string::npos;
    ++fuzz::statistics().notes[crashed ? "probe: libhdf5 crashed reading the file (refused before any reader)"
                                       : "probe: libhdf5 made no progress reading the file (refused before any reader)"];
    fuzz::count_refused("io::Hdf5Error");
    return 0;
  }
  Reading r;
  const std::string refusal = read_all(r);
  if (r.lengths_disagree && refusal.empty()) {
    ++fuzz::statistics().notes["accepted by every reader although a /runs or /timing dataset has another row "
                               "count than runs_committed"];
  }
  if (r.counts_disagree) {
    ++fuzz::statistics().notes["summarize: ok + diverged + failed differs from the runs in the file"];
  }
  if (!refusal.empty()) {
    fuzz::count_refused(refusal);
  } else if (seed_digests().contains(digest(r))) {
    fuzz::count_accepted("every reader read what it reads from a seed (a stray object, an unread attribute or value)");
  } else {
    fuzz::count_accepted("every reader accepted other values, within their checks (counts, fractions, lengths)");
  }
  return 0;
}

/// For the standalone driver: in the structure-aware mode no byte mutation or splice of its own.
extern "C" int navmc_fuzz_custom_mutator_only() { return mutation_mode() == "structure" ? 1 : 0; }

extern "C" std::size_t LLVMFuzzerCustomMutator(std::uint8_t* data, std::size_t size, std::size_t max_size,
                                               unsigned int seed) {
  fuzz::Rng r(seed);
  const std::string& mode = mutation_mode();
  if (mode == "raw" || (mode == "both" && r.one_in(2))) return LLVMFuzzerMutate(data, size, max_size);
  if (r.one_in(16)) return r.below(size + 1);  // the file truncated
  // In a child process: libhdf5 may crash on (or fail to close) a file the mutations made,
  // which must not touch the readers' process; the child's exit says whether it worked.
  const std::string path = (work_dir() / "mutate.h5").string();
  write_bytes(path, data, size);
  const pid_t child = ::fork();
  if (child == 0) {
    {
      const Id fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
      H5Pset_file_locking(fapl, false, true);
      const Id f(H5Fopen(path.c_str(), H5F_ACC_RDWR, fapl), H5Fclose);
      if (!f.ok()) std::_Exit(1);  // not an HDF5 file any more (a truncated one): left as it is
      for (std::size_t k = r.between(1, 2); k > 0; --k) mutate_structure(f, r);
    }
    if (H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL) != identifiers_at_start()) std::_Exit(2);
    // libhdf5 1.10.8 sometimes writes a root object header that fails its own checksum (large
    // attributes): such a file stops every reader at its first look, so most are dropped
    const bool keep_damaged = r.one_in(8);
    {
      const Id f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
      std::vector<std::string> names;
      if (!keep_damaged && (!f.ok() || H5Aiterate2(f, H5_INDEX_NAME, H5_ITER_INC, nullptr, collect_attribute, &names) < 0 ||
                            H5Aexists(f, "format") < 0)) {
        std::_Exit(3);
      }
    }
    std::_Exit(0);
  }
  int status = 0;
  if (child < 0 || ::waitpid(child, &status, 0) != child || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const bool crashed = child > 0 && !WIFEXITED(status);
    const bool unclosed = child > 0 && WIFEXITED(status) && WEXITSTATUS(status) == 2;
    if (crashed) ++fuzz::statistics().notes["mutator: libhdf5 crashed mutating a file (the mutation dropped)"];
    if (unclosed) ++fuzz::statistics().notes["mutator: libhdf5 could not close a mutated file (dropped)"];
    if (child > 0 && WIFEXITED(status) && WEXITSTATUS(status) == 3) {
      ++fuzz::statistics().notes["mutator: libhdf5 wrote a root it cannot read back (dropped)"];
    }
    std::filesystem::remove(path);
    return size;
  }
  const std::string bytes = fuzz::read_file(path);
  std::filesystem::remove(path);
  if (bytes.empty() || bytes.size() > max_size) return size;
  std::memcpy(data, bytes.data(), bytes.size());
  return bytes.size();
}
