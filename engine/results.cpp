#include "engine/results.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <functional>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "core/error.hpp"
#include "engine/campaign_params.hpp"
#include "analysis/exact_sum.hpp"
#include "engine/io/durable.hpp"
#include "engine/io/hdf5.hpp"
#include "engine/groups.hpp"
#include "gnss/text_fields.hpp"
#include "engine/navigator_factory.hpp"
#include "nav/error_state.hpp"

namespace navmc::engine {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr const char* kFormat = "navmc-results 1";

using Clock = std::chrono::steady_clock;

/// Accumulates wall time into a counter for the scope's duration.
class BusyTimer {
 public:
  explicit BusyTimer(double& total) : total_(total), start_(Clock::now()) {}
  ~BusyTimer() { total_ += std::chrono::duration<double>(Clock::now() - start_).count(); }
  BusyTimer(const BusyTimer&) = delete;
  BusyTimer& operator=(const BusyTimer&) = delete;

 private:
  double& total_;
  Clock::time_point start_;
};

std::string utc_now() {
  const auto now = std::chrono::system_clock::now().time_since_epoch();
  const auto s = std::chrono::duration_cast<std::chrono::seconds>(now).count();
  return format_epoch_utc(s * 1'000'000'000);  // whole seconds
}

std::string join_lines(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "\n" : "") + v[i];
  return s;
}

const char* sampling_name(SamplingMethod m) {
  switch (m) {
    case SamplingMethod::monte_carlo: return "monte_carlo";
    case SamplingMethod::latin_hypercube: return "latin_hypercube";
    case SamplingMethod::grid: return "grid";
  }
  return "unknown";
}

// ---- Columns: one appendable dataset and its buffered rows --------------------------------------

class ColumnBase {
 public:
  virtual ~ColumnBase() = default;
  virtual void flush() = 0;                   ///< appends the buffered rows
  virtual std::size_t rows() const = 0;       ///< on disk
  virtual std::size_t buffered() const = 0;   ///< rows waiting for flush()
  /// Buffers rows [first, first + n) of the same dataset in `source` (a segment).
  virtual void copy_rows(const io::File& source, std::size_t first, std::size_t n) = 0;
  virtual const std::string& path() const = 0;
  /// Attributes beyond the unit, written on the dataset once it exists (now, or at the flush
  /// that creates it).
  virtual void decorate(std::function<void(const io::Dataset&)> f) = 0;
};

/// How a file stores its columns.
enum class Storage {
  appendable,  ///< chunked, deflate-compressed, appended at each flush (results files)
  once,        ///< contiguous and uncompressed, written whole at the one flush (segments: fast)
};

template <io::Element T>
class Column final : public ColumnBase {
 public:
  Column(const io::File& file, std::string path, io::Dims row_shape, std::string units, Storage storage)
      : file_(file), path_(std::move(path)), row_shape_(std::move(row_shape)), units_(std::move(units)),
        storage_(storage) {
    row_elements_ = 1;
    for (std::size_t d : row_shape_) row_elements_ *= d;
    if (storage_ == Storage::appendable) {
      io::AppendableConfig cfg;
      cfg.units = units_;
      ds_.emplace(io::AppendableDataset<T>::create(file_, path_, row_shape_, cfg));
    }
  }
  void push(const T* row) { buf_.insert(buf_.end(), row, row + row_elements_); }
  void push(const T& v) { buf_.push_back(v); }
  void push(std::span<const T> row) { buf_.insert(buf_.end(), row.begin(), row.end()); }
  std::size_t row_elements() const { return row_elements_; }
  void flush() override {
    if (storage_ == Storage::once) {
      if (written_) throw std::logic_error("Column::flush: " + path_ + " is written once");
      io::Dims dims{buf_.size() / std::max<std::size_t>(1, row_elements_)};
      dims.insert(dims.end(), row_shape_.begin(), row_shape_.end());
      const io::Dataset ds = io::write_dataset(file_, path_, std::span<const T>(buf_), dims, units_);
      if (decorate_) decorate_(ds);
      rows_ = dims[0];
      written_ = true;
      buf_.clear();
      return;
    }
    if (buf_.empty()) return;
    ds_->append(std::span<const T>(buf_));
    buf_.clear();
  }
  std::size_t rows() const override { return ds_ ? ds_->size() : rows_; }
  std::size_t buffered() const override { return buf_.size() / std::max<std::size_t>(1, row_elements_); }
  void copy_rows(const io::File& source, std::size_t first, std::size_t n) override {
    if (n == 0) return;
    io::Array<T> a = io::read_rows<T>(io::Dataset::open(source, path_), first, n);
    if (a.data.size() != n * row_elements_) {
      throw io::Hdf5Error(source.file_name(), "/" + path_, "copy rows", "the rows have another shape than this campaign's");
    }
    buf_.insert(buf_.end(), std::make_move_iterator(a.data.begin()), std::make_move_iterator(a.data.end()));
  }
  const std::string& path() const override { return path_; }
  void decorate(std::function<void(const io::Dataset&)> f) override {
    if (ds_) {
      f(io::Dataset::open(file_, path_));
    } else {
      decorate_ = std::move(f);
    }
  }

 private:
  std::function<void(const io::Dataset&)> decorate_;
  const io::File& file_;
  std::string path_;
  io::Dims row_shape_;
  std::string units_;
  Storage storage_;
  std::size_t row_elements_ = 1;
  std::optional<io::AppendableDataset<T>> ds_;
  std::size_t rows_ = 0;
  bool written_ = false;
  std::vector<T> buf_;
};

/// The columns of one file.
class Columns {
 public:
  Columns(const io::File& file, Storage storage) : file_(file), storage_(storage) {}

  template <io::Element T>
  Column<T>& add(const std::string& path, const io::Dims& row_shape, const std::string& units,
                 std::vector<ColumnBase*>& group) {
    auto col = std::make_unique<Column<T>>(file_, path, row_shape, units, storage_);
    Column<T>& ref = *col;
    group.push_back(col.get());
    owned_.push_back(std::move(col));
    return ref;
  }
  void flush() {
    for (auto& c : owned_) c->flush();
  }

 private:
  const io::File& file_;
  Storage storage_;
  std::vector<std::unique_ptr<ColumnBase>> owned_;
};

// ---- Per-filter layout --------------------------------------------------------------------------

/// The campaign statistics of one set of runs (all of them, or one group) for one filter.
struct FilterStats {
  /// [0] full NEES, [1..B] blocks, then one per type, then the inertial states' NEES
  std::vector<analysis::EpochAccumulator> acc;
  std::unique_ptr<analysis::ErrorEnvelopeAccumulator> env;
};

struct FilterColumns {
  NavigatorPlan plan;          ///< name, layout, measurement types, aiding period
  std::int64_t epochs = 0;     ///< record epochs
  std::int64_t series_epochs = 0;  ///< epochs per /timeseries row
  std::vector<double> t_s;     ///< record epoch times
  std::vector<double> series_t_s;
  FilterRun missing;           ///< what a run that never started this filter stores (NaN metrics)

  // /runs/<f>/... (one per block, per type, per convergence block)
  Column<double>* nees_mean = nullptr;
  Column<double>* nees_inertial_mean = nullptr;
  std::vector<Column<double>*> nees_block_mean, rms, final_, max;
  std::vector<Column<double>*> nis_mean;
  std::vector<Column<std::int64_t>*> nis_count, rejected_count;
  std::vector<Column<double>*> conv_cov_s, conv_err_s;
  std::vector<Column<std::uint8_t>*> conv_cov, conv_err;
  Column<double>* att_at_error = nullptr;  ///< attitude_at/error (A × 3), null without attitude_at_s
  Column<double>* att_at_sigma = nullptr;  ///< attitude_at/sigma (A × 3)
  Column<double>* nees_prior_mean = nullptr;
  std::vector<Column<double>*> rms_prior, max_prior;  ///< B
  /// outage/<k>/...: per outage, B final and B max columns and the NEES at its end.
  struct OutageColumns {
    std::vector<Column<double>*> final_, max;
    Column<double>* nees_end = nullptr;
  };
  std::vector<OutageColumns> outage;
  // /timeseries/<f>/...
  Column<std::uint64_t>* ts_run = nullptr;
  std::vector<Column<double>*> ts_error, ts_sigma, ts_nees_block;
  Column<double>* ts_nees = nullptr;
  Column<double>* ts_nees_inertial = nullptr;
  std::vector<Column<double>*> ts_nis;
  Column<std::uint8_t>* ts_aided = nullptr;

  FilterStats stats;  ///< over every run

  /// Empty statistics of this filter's layout.
  FilterStats make_stats() const {
    FilterStats st;
    for (std::size_t i = 0; i < 1 + num_blocks() + plan.types.size() + 1; ++i) st.acc.emplace_back(epochs);
    st.env = std::make_unique<analysis::ErrorEnvelopeAccumulator>(epochs, plan.layout.dim());
    return st;
  }
  const std::string& name() const { return plan.name; }
  const StateLayout& layout() const { return plan.layout; }
  std::size_t num_blocks() const { return static_cast<std::size_t>(plan.layout.num_blocks()); }
};

/// One group of a grouping: its run counts and its statistics per filter.
struct GroupStats {
  RunCounts counts;
  std::vector<FilterStats> filters;  ///< in the order of the writer's filters
};

/// The UDUNITS spelling of a unit squared: each factor's exponent doubled ("m/s" → "m2/s2",
/// "m/s2" → "m2/s4", "rad" → "rad2", "1" → "1").
std::string squared_unit(std::string_view unit) {
  if (unit == "1" || unit.empty()) return std::string(unit);
  std::string out;
  std::size_t start = 0;
  while (start <= unit.size()) {
    const std::size_t end = std::min(unit.find_first_of("/ .", start), unit.size());
    std::string_view factor = unit.substr(start, end - start);
    std::size_t digits = factor.size();
    while (digits > 0 && factor[digits - 1] >= '0' && factor[digits - 1] <= '9') --digits;
    const int power = digits < factor.size() ? std::stoi(std::string(factor.substr(digits))) : 1;
    out += std::string(factor.substr(0, digits)) + std::to_string(2 * power);
    if (end == unit.size()) break;
    out += unit[end];
    start = end + 1;
  }
  return out;
}

/// What a rerun file holds besides the full-rate series of a filter (results/README.md):
/// its truth and estimate at every series epoch (rows past `have` NaN) and every update's
/// innovation with its covariance, per measurement type.
void write_rerun_detail(const io::File& file, const std::string& filter, std::span<const MeasurementTypeInfo> types,
                        const FilterRun::Full& full, std::size_t T, std::size_t have) {
  const std::string s = "timeseries/" + filter + "/";
  for (const char* which : {"truth", "estimate"}) {
    const std::vector<double>& src = std::string_view(which) == "truth" ? full.truth : full.estimate;
    std::size_t column = 0;
    for (const StateQuantity& q : kStateQuantities) {
      const auto size = static_cast<std::size_t>(q.size);
      std::vector<double> v(T * size, kNaN);
      for (std::size_t k = 0; k < have; ++k) {
        for (std::size_t j = 0; j < size; ++j) v[k * size + j] = src[k * kStateColumns + column + j];
      }
      const io::Dims dims = size == 1 ? io::Dims{1, T} : io::Dims{1, T, size};
      io::write_dataset(file, s + which + "/" + q.name, std::span<const double>(v), dims, q.unit);
      column += size;
    }
  }
  for (std::size_t i = 0; i < types.size(); ++i) {
    const MeasurementTypeInfo& ty = types[i];
    const FilterRun::Full::Innovations& in = full.innovations.at(i);
    const std::string p = s + "innovations/" + ty.name + "/";
    const auto U = in.t_s.size(), dim = static_cast<std::size_t>(ty.dim);
    io::write_dataset(file, p + "t_s", std::span<const double>(in.t_s), {U}, "s");
    io::write_dataset(file, p + "nu", std::span<const double>(in.nu), {U, dim}, ty.unit);
    io::write_dataset(file, p + "S", std::span<const double>(in.S), {U, dim, dim}, squared_unit(ty.unit));
    io::write_dataset(file, p + "nis", std::span<const double>(in.nis), {U}, "1");
    io::write_dataset(file, p + "rejected", std::span<const std::uint8_t>(in.rejected), {U}, "1");
  }
}

/// A grouping (engine/groups.hpp), its /runs/group column and its groups.
struct GroupingColumns {
  Grouping grouping;
  Column<std::int64_t>* column = nullptr;
  std::vector<GroupStats> groups;
};

}  // namespace

// ---- The writer ---------------------------------------------------------------------------------

struct ResultsWriter::Impl {
  // The file being written: a segment, a direct file, or an assembled results file.
  std::string path;
  io::File file;
  const Campaign* campaign = nullptr;
  WriterInfo info;
  Series series = Series::record;
  std::optional<RunSetup> series_setup;  ///< full_rate: the run's setup the plans follow
  std::unique_ptr<Columns> cols;
  std::vector<ColumnBase*> run_cols;     ///< one row per run
  std::vector<ColumnBase*> series_cols;  ///< one row per kept run
  bool open = false;             ///< a file is being written
  Storage storage = Storage::appendable;
  std::uint64_t rows = 0;        ///< runs in the file
  std::uint64_t first_run = 0;   ///< the file's first run
  std::int64_t last_run = -1;    ///< the last run added (runs come in increasing order)
  std::uint64_t kept = 0;        ///< /timeseries rows in the file
  std::uint64_t keep_limit = 0;  ///< runs below it keep series (record mode)
  RunCounts counts;              ///< of the file's runs

  // A campaign's segments (open_campaign); a direct file has none of this.
  bool segmented = false;
  std::filesystem::path out, folder;
  std::optional<io::FolderLock> lock;
  CampaignWriteOptions options;
  RunSet selection;             ///< the runs this invocation owns
  RunSet committed_runs;        ///< runs in committed segments
  RunSet pending;               ///< selection − committed at opening
  RunCounts committed_counts;   ///< of the committed segments
  std::uint64_t held = 0;       ///< runs committed or added
  std::uint64_t sequence = 0;   ///< temporaries made by this process
  std::vector<std::string> notes;
  RunSet segment_runs;          ///< the runs of the open segment
  std::string whole_file;       ///< --resume of a file that needs nothing: its status (finish() leaves it)
  std::uint64_t direct_committed = 0;  ///< a direct file: rows flushed

  double busy = 0.0;
  bool finished = false;

  // /runs
  Column<std::uint64_t>* index = nullptr;
  Column<std::uint8_t>* status = nullptr;
  Column<std::string>* reason = nullptr;
  Column<double>* end_time = nullptr;
  Column<std::int64_t>* gnss_fixes = nullptr;  ///< loosely coupled campaigns only
  Column<std::int64_t>* gnss_outages = nullptr;
  Column<double>* gnss_sats = nullptr;
  Column<double>* gnss_pdop = nullptr;
  Column<std::int64_t>* egi_outputs = nullptr;
  Column<double>* egi_pos_rms = nullptr;
  Column<double>* egi_vel_rms = nullptr;
  Column<double>* egi_att_rms = nullptr;
  Column<double>* flight_lateral = nullptr;  ///< 6-DOF campaigns only
  Column<double>* flight_vertical = nullptr;
  Column<std::int64_t>* flight_passed = nullptr;
  Column<std::uint8_t>* flight_complete = nullptr;
  Column<std::int64_t>* flight_saturated = nullptr;
  Column<double>* flight_trim_residual = nullptr;
  Column<double>* wall_time = nullptr;
  std::vector<ColumnBase*> params;  ///< one per dispersion (typed by its target kind)
  std::vector<TargetKind> param_kind;
  std::vector<FilterColumns> filters;
  std::vector<GroupingColumns> groupings;

  void build();
  void add_filter_columns(FilterColumns& f);
  /// Creates `file_path` (truncating it if `overwrite`) with the header, layout and empty
  /// columns of the campaign, and fresh statistics.
  void begin_file(const std::filesystem::path& file_path, bool overwrite);
  void write_header();
  /// The statistics state of the file's runs: every exact sum's words in `w`; the status
  /// counts, the kept-series count and each accumulator's counts and last runs in `n`.
  void state(std::vector<std::uint64_t>& w, std::vector<std::int64_t>& n) const;
  /// Adds a state (of another file's runs) to the file's statistics. Throws ConfigError naming
  /// `where` if its sizes do not match this campaign's layout.
  void merge_state(const std::vector<std::uint64_t>& w, const std::vector<std::int64_t>& n, const std::string& where);
  void write_state();
  void write_stats();
  void write_filter_stats(const io::Group& g, const FilterColumns& f, const FilterStats& st) const;
  void write_groups();
  /// Flushes the columns, writes /state and the final attributes (the file stays open).
  void end_file(const std::string& status);
  /// end_file(), then closes the file.
  void close_file(const std::string& status);
  /// Commits the runs added since the last checkpoint as a segment.
  void commit_segment();
};

namespace {

Ticks period_of(double rate_hz, const char* field) { return period_from_rate_hz(rate_hz, field); }

/// /layout/<filter>: the navigator's state layout and measurement types, in state order,
/// so a reader (navmc summarize, h5py) needs no knowledge of the filter.
void write_layout(const io::File& file, const NavigatorPlan& plan) {
  const io::Group g = io::Group::create(file, "layout/" + plan.name);
  std::vector<std::string> names, units, type_names, type_units;
  std::vector<std::int64_t> offsets, sizes, dims;
  for (const StateBlock& b : plan.layout.blocks()) {
    names.push_back(b.name);
    units.push_back(b.unit);
    offsets.push_back(b.offset);
    sizes.push_back(b.size);
  }
  for (const MeasurementTypeInfo& t : plan.types) {
    type_names.push_back(t.name);
    type_units.push_back(t.unit);
    dims.push_back(t.dim);
  }
  io::write_dataset(g, "block", std::span<const std::string>(names));
  io::write_dataset(g, "block_offset", std::span<const std::int64_t>(offsets), {}, "1");
  io::write_dataset(g, "block_size", std::span<const std::int64_t>(sizes), {}, "1");
  io::write_dataset(g, "block_unit", std::span<const std::string>(units));
  io::write_dataset(g, "measurement_type", std::span<const std::string>(type_names));
  io::write_dataset(g, "measurement_dim", std::span<const std::int64_t>(dims), {}, "1");
  io::write_dataset(g, "measurement_unit", std::span<const std::string>(type_units));
  io::write_attribute(g, "states", static_cast<std::int64_t>(plan.layout.dim()));
  io::write_attribute(g, "aiding_period_s", to_seconds(plan.aiding_period));
}

void chi2_group(const io::Group& parent, const std::string& name, const analysis::EpochChi2Stats& s) {
  const io::Group g = io::Group::create(parent, name);
  io::write_dataset(g, "average", std::span<const double>(s.average), {}, "1");
  io::write_dataset(g, "lo", std::span<const double>(s.lo), {}, "1");
  io::write_dataset(g, "hi", std::span<const double>(s.hi), {}, "1");
  io::write_dataset(g, "runs", std::span<const std::int64_t>(s.runs), {}, "1");
  io::write_dataset(g, "inside", std::span<const std::uint8_t>(s.inside), {}, "1");
  io::write_attribute(g, "dof", static_cast<std::int64_t>(s.dof));
  io::write_attribute(g, "probability", s.probability);
  io::write_attribute(g, "fraction_inside", s.fraction_inside);
  io::write_attribute(g, "epochs_with_data", s.epochs_with_data);
  analysis::CompensatedSum sum;
  std::int64_t n = 0;
  for (double v : s.average) {
    if (std::isfinite(v)) {
      sum.add(v);
      ++n;
    }
  }
  io::write_attribute(g, "time_average", n > 0 ? sum.value() / static_cast<double>(n) : kNaN);
}

}  // namespace

void ResultsWriter::Impl::add_filter_columns(FilterColumns& f) {
  const std::string r = "runs/" + f.name() + "/";
  f.nees_mean = &cols->add<double>(r + "nees_mean", {}, "1", run_cols);
  f.nees_inertial_mean = &cols->add<double>(r + "nees_inertial_mean", {}, "1", run_cols);
  for (const StateBlock& b : f.layout().blocks()) {
    f.nees_block_mean.push_back(&cols->add<double>(r + "nees_block_mean/" + b.name, {}, "1", run_cols));
    f.rms.push_back(&cols->add<double>(r + "rms/" + b.name, {}, b.unit, run_cols));
    f.final_.push_back(&cols->add<double>(r + "final/" + b.name, {}, b.unit, run_cols));
    f.max.push_back(&cols->add<double>(r + "max/" + b.name, {}, b.unit, run_cols));
  }
  for (const MeasurementTypeInfo& t : f.plan.types) {
    f.nis_mean.push_back(&cols->add<double>(r + "nis_mean/" + t.name, {}, "1", run_cols));
    f.nis_count.push_back(&cols->add<std::int64_t>(r + "nis_count/" + t.name, {}, "1", run_cols));
    f.rejected_count.push_back(&cols->add<std::int64_t>(r + "rejected_count/" + t.name, {}, "1", run_cols));
  }
  for (const BlockConvergence& c : f.missing.convergence) {
    const std::string p = r + "convergence/" + c.block + "/";
    const io::Dims n = {c.axes.size()};
    f.conv_cov_s.push_back(&cols->add<double>(p + "by_covariance_s", n, "s", run_cols));
    f.conv_err_s.push_back(&cols->add<double>(p + "by_error_s", n, "s", run_cols));
    f.conv_cov.push_back(&cols->add<std::uint8_t>(p + "converged_by_covariance", n, "1", run_cols));
    f.conv_err.push_back(&cols->add<std::uint8_t>(p + "converged_by_error", n, "1", run_cols));
  }
  if (!f.missing.attitude_at_s.empty()) {
    const io::Dims d = {f.missing.attitude_at_s.size(), 3};
    f.att_at_error = &cols->add<double>(r + "attitude_at/error", d, "rad", run_cols);
    f.att_at_sigma = &cols->add<double>(r + "attitude_at/sigma", d, "rad", run_cols);
  }
  f.nees_prior_mean = &cols->add<double>(r + "nees_prior_mean", {}, "1", run_cols);
  for (const StateBlock& b : f.layout().blocks()) {
    f.rms_prior.push_back(&cols->add<double>(r + "rms_prior/" + b.name, {}, b.unit, run_cols));
    f.max_prior.push_back(&cols->add<double>(r + "max_prior/" + b.name, {}, b.unit, run_cols));
  }
  for (std::size_t k = 0; k < f.missing.outages.size(); ++k) {
    const std::string o = r + "outage/" + std::to_string(k) + "/";
    FilterColumns::OutageColumns& oc = f.outage.emplace_back();
    for (const StateBlock& b : f.layout().blocks()) {
      oc.final_.push_back(&cols->add<double>(o + "final/" + b.name, {}, b.unit, run_cols));
      oc.max.push_back(&cols->add<double>(o + "max/" + b.name, {}, b.unit, run_cols));
    }
    oc.nees_end = &cols->add<double>(o + "nees_end", {}, "1", run_cols);
  }
  const std::string s = "timeseries/" + f.name() + "/";
  const auto T = static_cast<std::size_t>(f.series_epochs);
  f.ts_run = &cols->add<std::uint64_t>(s + "run", {}, "1", series_cols);
  for (const StateBlock& b : f.layout().blocks()) {
    const auto n = static_cast<std::size_t>(b.size);
    f.ts_error.push_back(&cols->add<double>(s + "error/" + b.name, {T, n}, b.unit, series_cols));
    f.ts_sigma.push_back(&cols->add<double>(s + "sigma/" + b.name, {T, n}, b.unit, series_cols));
    f.ts_nees_block.push_back(&cols->add<double>(s + "nees_block/" + b.name, {T}, "1", series_cols));
  }
  f.ts_nees = &cols->add<double>(s + "nees", {T}, "1", series_cols);
  f.ts_nees_inertial = &cols->add<double>(s + "nees_inertial", {T}, "1", series_cols);
  for (const MeasurementTypeInfo& t : f.plan.types) {
    f.ts_nis.push_back(&cols->add<double>(s + "nis/" + t.name, {T}, "1", series_cols));
  }
  f.ts_aided = &cols->add<std::uint8_t>(s + "aided", {T}, "1", series_cols);

  f.stats = f.make_stats();
}

namespace {

/// The attribute `nominal` of /runs/params/<target>: the campaign's nominal value of the
/// target, in the unit its samples are stored in (the file's: SI ÷ the parameter table's
/// to_si), of the side the target sets (a filter. target: the software's; otherwise the
/// world's, which an unprefixed sensors.* target shares with the software). Presets: the
/// preset's name; epochs: ns since 1970.
void write_nominal(const io::Dataset& ds, const Campaign& c, const std::string& target) {
  using namespace campaign_detail;
  const auto [prefix, base] = split_prefix(target);
  const auto [p, element] = find_target_param(base);  // an element key ("scenario.outages[0].start_s") too
  if (!p) throw std::logic_error("write_nominal: no parameter for dispersion target " + target);
  RunSetup nominal = c.nominal;  // the table's accessors take a setup they could write
  SensorSpec& side = prefix == Prefix::filter ? nominal.assumed : nominal.truth;
  if (p->element()) {
    io::write_attribute(ds, "nominal", p->element_number(nominal, element) / p->unit.to_si);
    return;
  }
  switch (p->kind) {
    case ParamKind::number: io::write_attribute(ds, "nominal", p->number(nominal, side) / p->unit.to_si); break;
    case ParamKind::vec3: {
      const Vec3 v = p->vec3(nominal, side) / p->unit.to_si;
      const std::array<double, 3> a{v.x(), v.y(), v.z()};
      io::write_attribute(ds, "nominal", std::span<const double>(a));
      break;
    }
    case ParamKind::preset: io::write_attribute(ds, "nominal", p->get_preset(nominal, side)); break;
    case ParamKind::time: io::write_attribute(ds, "nominal", p->time(nominal, side)); break;
    case ParamKind::integer:
    case ParamKind::flag:
    case ParamKind::string:
    case ParamKind::strings:
    case ParamKind::numbers: break;  // never dispersible
  }
}

}  // namespace

void ResultsWriter::Impl::build() {
  const Campaign& c = *campaign;
  run_cols.clear();
  series_cols.clear();
  params.clear();
  param_kind.clear();
  cols = std::make_unique<Columns>(file, storage);
  index = &cols->add<std::uint64_t>("runs/index", {}, "1", run_cols);
  status = &cols->add<std::uint8_t>("runs/status", {}, "1", run_cols);
  reason = &cols->add<std::string>("runs/reason", {}, "", run_cols);
  end_time = &cols->add<double>("runs/end_time_s", {}, "s", run_cols);
  wall_time = &cols->add<double>("timing/wall_time_s", {}, "s", run_cols);
  egi_outputs = &cols->add<std::int64_t>("runs/egi_output/outputs", {}, "1", run_cols);
  egi_pos_rms = &cols->add<double>("runs/egi_output/pos_rms_m", {}, "m", run_cols);
  egi_vel_rms = &cols->add<double>("runs/egi_output/vel_rms_mps", {}, "m/s", run_cols);
  egi_att_rms = &cols->add<double>("runs/egi_output/att_rms_rad", {}, "rad", run_cols);
  if (c.nominal.truth.egi_filter()) {
    gnss_fixes = &cols->add<std::int64_t>("runs/gnss/fixes", {}, "1", run_cols);
    gnss_outages = &cols->add<std::int64_t>("runs/gnss/outages", {}, "1", run_cols);
    gnss_sats = &cols->add<double>("runs/gnss/mean_satellites", {}, "1", run_cols);
    gnss_pdop = &cols->add<double>("runs/gnss/mean_pdop", {}, "1", run_cols);
  }
  if (c.nominal.scenario.is_six_dof()) {
    flight_lateral = &cols->add<double>("runs/flight/max_lateral_miss_m", {}, "m", run_cols);
    flight_vertical = &cols->add<double>("runs/flight/max_vertical_miss_m", {}, "m", run_cols);
    flight_passed = &cols->add<std::int64_t>("runs/flight/waypoints_passed", {}, "1", run_cols);
    flight_complete = &cols->add<std::uint8_t>("runs/flight/route_complete", {}, "1", run_cols);
    flight_saturated = &cols->add<std::int64_t>("runs/flight/saturated_steps", {}, "1", run_cols);
    flight_trim_residual = &cols->add<double>("runs/flight/trim_residual", {}, "1", run_cols);
  }
  for (const Dispersion& d : c.dispersions) {
    const TargetInfo* info = find_target(d.target);
    const TargetKind kind = info ? info->kind : TargetKind::number;
    const std::string units = info ? info->units : "";
    const std::string path = "runs/params/" + d.target;
    param_kind.push_back(kind);
    switch (kind) {
      case TargetKind::number: params.push_back(&cols->add<double>(path, {}, units, run_cols)); break;
      case TargetKind::vec3: params.push_back(&cols->add<double>(path, {3}, units, run_cols)); break;
      case TargetKind::preset: params.push_back(&cols->add<std::string>(path, {}, "", run_cols)); break;
      case TargetKind::time: params.push_back(&cols->add<std::int64_t>(path, {}, "ns", run_cols)); break;
    }
  }
  {
    status->decorate([](const io::Dataset& ds) { io::write_attribute(ds, "codes", "0 = ok, 1 = diverged, 2 = failed"); });
    for (std::size_t i = 0; i < c.dispersions.size(); ++i) {
      const Dispersion& d = c.dispersions[i];
      params[i]->decorate([&c, &d](const io::Dataset& ds) {
        io::write_attribute(ds, "distribution", d.dist.name());
        write_nominal(ds, c, d.target);
        if (const TargetInfo* info = find_target(d.target); info && info->kind == TargetKind::time) {
          io::write_attribute(ds, "epoch", "1970-01-01T00:00:00Z (UTC, no leap seconds)");
        }
      });
    }
  }

  const Ticks record = period_of(c.record.timeseries_rate_hz, "record.timeseries_rate_hz");
  const Ticks duration = ticks_from_seconds(c.nominal.scenario.duration_s, "scenario.duration_s");
  const std::vector<NavigatorPlan> plans = navigator_plans(c, series_setup ? *series_setup : c.nominal);
  filters.clear();
  filters.reserve(plans.size());
  for (const NavigatorPlan& plan : plans) {
    FilterColumns& f = filters.emplace_back();
    f.plan = plan;
    f.missing = make_filter_run(plan.name, plan.layout, plan.types, c.analysis, c.nominal.scenario.outages.size());
    f.epochs = record_epochs(duration, record);
    for (std::int64_t k = 0; k < f.epochs; ++k) f.t_s.push_back(to_seconds((k + 1) * record));
    const Ticks sp = series == Series::full_rate ? plan.aiding_period : record;
    f.series_epochs = duration / sp;
    for (std::int64_t k = 0; k < f.series_epochs; ++k) f.series_t_s.push_back(to_seconds((k + 1) * sp));
    add_filter_columns(f);
    io::write_dataset(file, "timeseries/" + plan.name + "/t_s", std::span<const double>(f.series_t_s), {}, "s");
    write_layout(file, plan);
    if (!f.missing.attitude_at_s.empty()) {
      io::write_dataset(file, "layout/" + plan.name + "/attitude_at_s", std::span<const double>(f.missing.attitude_at_s),
                        {}, "s");
    }
  }
  {
    std::string names;
    for (const NavigatorPlan& p : plans) names += (names.empty() ? "" : " ") + p.name;
    io::write_attribute(io::Group::open(file, "layout"), "filters", names);
  }
  groupings.clear();
  for (Grouping& g : make_groupings(c)) {
    GroupingColumns& gc = groupings.emplace_back();
    gc.column = &cols->add<std::int64_t>("runs/group/" + g.name, {}, "1", run_cols);
    gc.groups.resize(g.size());
    for (GroupStats& gs : gc.groups) {
      for (const FilterColumns& f : filters) gs.filters.push_back(f.make_stats());
    }
    gc.grouping = std::move(g);
  }
}

void ResultsWriter::Impl::state(std::vector<std::uint64_t>& w, std::vector<std::int64_t>& n) const {
  w.clear();
  n = {static_cast<std::int64_t>(counts.ok), static_cast<std::int64_t>(counts.diverged),
       static_cast<std::int64_t>(counts.failed), static_cast<std::int64_t>(kept)};
  const auto put = [&](const auto& st) {
    w.insert(w.end(), st.words.begin(), st.words.end());
    n.insert(n.end(), st.count.begin(), st.count.end());
    n.insert(n.end(), st.last_run.begin(), st.last_run.end());
  };
  const auto put_stats = [&](const FilterStats& st) {
    for (const auto& a : st.acc) put(a.state());
    put(st.env->state());
  };
  for (const FilterColumns& f : filters) put_stats(f.stats);
  for (const GroupingColumns& gc : groupings) {
    for (const GroupStats& gs : gc.groups) {
      n.insert(n.end(), {static_cast<std::int64_t>(gs.counts.ok), static_cast<std::int64_t>(gs.counts.diverged),
                         static_cast<std::int64_t>(gs.counts.failed)});
      for (const FilterStats& st : gs.filters) put_stats(st);
    }
  }
}

void ResultsWriter::Impl::merge_state(const std::vector<std::uint64_t>& w, const std::vector<std::int64_t>& n,
                                      const std::string& where) {
  const auto bad = [&] { throw ConfigError("/state", where, "does not match this campaign's layout"); };
  if (n.size() < 4) bad();
  const auto add_counts = [](RunCounts& c, const std::int64_t* v) {
    c.ok += static_cast<std::uint64_t>(v[0]);
    c.diverged += static_cast<std::uint64_t>(v[1]);
    c.failed += static_cast<std::uint64_t>(v[2]);
  };
  add_counts(counts, n.data());
  kept += static_cast<std::uint64_t>(n[3]);
  std::size_t wi = 0, ni = 4;
  const auto take_w = [&](std::size_t k) {
    if (wi + k > w.size()) bad();
    std::vector<std::uint64_t> v(w.begin() + static_cast<std::ptrdiff_t>(wi), w.begin() + static_cast<std::ptrdiff_t>(wi + k));
    wi += k;
    return v;
  };
  const auto take_n = [&](std::size_t k) {
    if (ni + k > n.size()) bad();
    std::vector<std::int64_t> v(n.begin() + static_cast<std::ptrdiff_t>(ni), n.begin() + static_cast<std::ptrdiff_t>(ni + k));
    ni += k;
    return v;
  };
  const auto take_stats = [&](const FilterColumns& f, FilterStats& into) {
    const auto E = static_cast<std::size_t>(f.epochs);
    for (auto& a : into.acc) {
      analysis::EpochAccumulator::State st;
      st.words = take_w(analysis::ExactSum::kWords * E);
      st.count = take_n(E);
      st.last_run = take_n(E);
      a.merge(analysis::EpochAccumulator::from_state(st));
    }
    analysis::ErrorEnvelopeAccumulator::State st;
    st.states = f.layout().dim();
    st.words = take_w(3 * analysis::ExactSum::kWords * E * static_cast<std::size_t>(st.states));
    st.count = take_n(E);
    st.last_run = take_n(E);
    into.env->merge(analysis::ErrorEnvelopeAccumulator::from_state(st));
  };
  for (FilterColumns& f : filters) take_stats(f, f.stats);
  for (GroupingColumns& gc : groupings) {
    for (GroupStats& gs : gc.groups) {
      const std::vector<std::int64_t> c3 = take_n(3);
      add_counts(gs.counts, c3.data());
      for (std::size_t i = 0; i < filters.size(); ++i) take_stats(filters[i], gs.filters[i]);
    }
  }
  if (wi != w.size() || ni != n.size()) bad();
}

void ResultsWriter::Impl::write_state() {
  std::vector<std::uint64_t> w;
  std::vector<std::int64_t> n;
  state(w, n);
  const io::Group g = io::Group::create(file, "state");
  // Deflated: most of an exact sum's words are its sign's extension (a fifth of the bytes at level 1).
  io::AppendableConfig cfg;
  cfg.deflate_level = 1;
  cfg.shuffle = false;
  auto words = io::AppendableDataset<std::uint64_t>::create(g, "words", {}, cfg);
  words.append(std::span<const std::uint64_t>(w));
  io::write_dataset(g, "integers", std::span<const std::int64_t>(n));
  io::write_attribute(g, "format", "navmc-state 1: exact sums (analysis::ExactSum words) and counts; see results/README.md");
}

void ResultsWriter::Impl::write_filter_stats(const io::Group& parent, const FilterColumns& f,
                                             const FilterStats& st) const {
  const io::Group g = io::Group::create(parent, f.name());
  const double p = campaign->analysis.chi2_probability;
  const StateLayout& layout = f.layout();
  io::write_dataset(g, "t_s", std::span<const double>(f.t_s), {}, "s");
  chi2_group(g, "anees", st.acc[0].finalize(layout.dim(), p));
  const io::Group blocks = io::Group::create(g, "anees_block");
  for (int b = 0; b < layout.num_blocks(); ++b) {
    chi2_group(blocks, layout.block(b).name, st.acc[static_cast<std::size_t>(1 + b)].finalize(layout.block(b).size, p));
  }
  const io::Group nis = io::Group::create(g, "anis");
  for (std::size_t i = 0; i < f.plan.types.size(); ++i) {
    chi2_group(nis, f.plan.types[i].name, st.acc[1 + f.num_blocks() + i].finalize(f.plan.types[i].dim, p));
  }
  chi2_group(g, "anees_inertial", st.acc.back().finalize(std::min(layout.dim(), nav::kNumStates), p));
  const analysis::ErrorEnvelope env = st.env->finalize();
  io::write_dataset(g, "runs", std::span<const std::int64_t>(env.runs), {}, "1");
  const auto E = static_cast<std::size_t>(f.epochs);
  std::vector<double> buf;
  const auto block_of = [&](const Eigen::MatrixXd& m, const StateBlock& b, double scale) {
    const auto n = static_cast<std::size_t>(b.size);
    buf.resize(E * n);
    for (std::size_t k = 0; k < E; ++k) {
      for (std::size_t j = 0; j < n; ++j) {
        buf[k * n + j] = scale * m(static_cast<Eigen::Index>(k), b.offset + static_cast<Eigen::Index>(j));
      }
    }
    return std::span<const double>(buf);
  };
  for (const StateBlock& b : layout.blocks()) {
    const io::Dims dims = {E, static_cast<std::size_t>(b.size)};
    io::write_dataset(g, "rms/" + b.name, block_of(env.rms, b, 1.0), dims, b.unit);
    io::write_dataset(g, "mean_error/" + b.name, block_of(env.mean_error, b, 1.0), dims, b.unit);
    io::write_dataset(g, "mean_3sigma/" + b.name, block_of(env.mean_sigma, b, 3.0), dims, b.unit);
  }
}

void ResultsWriter::Impl::write_stats() {
  if (io::exists(file, "stats")) io::remove(file, "stats");
  const io::Group g = io::Group::create(file, "stats");
  io::write_attribute(g, "runs_ok", counts.ok);
  io::write_attribute(g, "runs_diverged", counts.diverged);
  io::write_attribute(g, "runs_failed", counts.failed);
  io::write_attribute(g, "chi2_probability", campaign->analysis.chi2_probability);
  for (const FilterColumns& f : filters) write_filter_stats(g, f, f.stats);
  write_groups();
}

void ResultsWriter::Impl::write_groups() {
  if (io::exists(file, "groups")) io::remove(file, "groups");
  if (groupings.empty()) return;
  const io::Group top = io::Group::create(file, "groups");
  for (const GroupingColumns& gc : groupings) {
    const Grouping& gr = gc.grouping;
    const io::Group g = io::Group::create(top, gr.name);
    io::write_attribute(g, "target", gr.target);
    io::write_attribute(g, "method", gr.method_name());
    io::write_attribute(g, "unit", gr.unit);
    io::write_dataset(g, "label", std::span<const std::string>(gr.labels));
    if (!gr.edges.empty()) io::write_dataset(g, "edges", std::span<const double>(gr.edges), {}, gr.unit.empty() ? "1" : gr.unit);
    std::vector<std::int64_t> ok, diverged, failed;
    for (const GroupStats& gs : gc.groups) {
      ok.push_back(static_cast<std::int64_t>(gs.counts.ok));
      diverged.push_back(static_cast<std::int64_t>(gs.counts.diverged));
      failed.push_back(static_cast<std::int64_t>(gs.counts.failed));
    }
    io::write_dataset(g, "runs_ok", std::span<const std::int64_t>(ok), {}, "1");
    io::write_dataset(g, "runs_diverged", std::span<const std::int64_t>(diverged), {}, "1");
    io::write_dataset(g, "runs_failed", std::span<const std::int64_t>(failed), {}, "1");
    for (std::size_t k = 0; k < gc.groups.size(); ++k) {
      const io::Group gk = io::Group::create(g, std::to_string(k));
      io::write_attribute(gk, "label", gr.labels[k]);
      io::write_attribute(gk, "runs_ok", gc.groups[k].counts.ok);
      io::write_attribute(gk, "runs_diverged", gc.groups[k].counts.diverged);
      io::write_attribute(gk, "runs_failed", gc.groups[k].counts.failed);
      io::write_attribute(gk, "chi2_probability", campaign->analysis.chi2_probability);
      for (std::size_t i = 0; i < filters.size(); ++i) write_filter_stats(gk, filters[i], gc.groups[k].filters[i]);
    }
  }
}

// ---- One file: header, state, close ---------------------------------------------------------------

void ResultsWriter::Impl::write_header() {
  const Campaign& c = *campaign;
  io::File& f = file;
  io::write_attribute(f, "format", kFormat);
  io::write_attribute(f, "navmc_version", info.navmc_version);
  io::write_attribute(f, "build_id", info.build_id);
  io::write_attribute(f, "created_utc", utc_now());
  io::write_attribute(f, "campaign_name", c.name);
  io::write_attribute(f, "campaign_file", c.file);
  // The folder its relative data paths resolve from, absolute, so that a rerun from another
  // working directory finds them (the recorded campaign_file may be relative to the cwd of the run).
  {
    std::error_code ec;
    const std::filesystem::path dir = std::filesystem::absolute(std::filesystem::path(c.file), ec).parent_path();
    io::write_attribute(f, "campaign_dir", ec ? std::string() : dir.lexically_normal().string());
  }
  io::write_attribute(f, "campaign_toml", c.text);
  io::write_attribute(f, "campaign_overrides", join_lines(c.overrides));
  io::write_attribute(f, "seed", c.seed);
  io::write_attribute(f, "runs_requested", c.runs);
  io::write_attribute(f, "sampling", sampling_name(c.sampling));
  io::write_attribute(f, "series", series == Series::record ? "record" : "full_rate");
  io::write_attribute(f, "record_rate_hz", c.record.timeseries_rate_hz);
  io::write_attribute(f, "stream_key",
                      "Philox4x64-10 keyed (seed, run index, source, instance); sources: 1 dispersion_sampling, "
                      "2 gyro_noise, 3 accel_noise, 4 gyro_bias_instability, 5 accel_bias_instability, "
                      "6 gyro_rate_random_walk, 7 accel_rate_random_walk, 8 gyro_turn_on, 9 accel_turn_on, "
                      "10 gnss_pseudorange, 11 gnss_doppler, 12 receiver_clock, 13 wind (turbulence), 14 vibration, "
                      "15 egi_errors, 16 filter_init; instance 0 = EGI, 1 = radar");
  io::write_attribute(f, "status", "running");
  io::write_attribute(f, "runs_committed", std::uint64_t{0});
}

void ResultsWriter::Impl::begin_file(const std::filesystem::path& file_path, bool overwrite) {
  path = file_path.string();
  file = io::File::create(file_path, overwrite ? io::Overwrite::yes : io::Overwrite::no);
  write_header();
  build();
  rows = 0;
  kept = 0;
  counts = {};
  open = true;
}

void ResultsWriter::Impl::end_file(const std::string& status) {
  cols->flush();
  write_state();
  io::write_attribute(file, "status", status);
  io::write_attribute(file, "runs_committed", rows);
  io::write_attribute(file, "run_first", rows ? first_run : std::uint64_t{0});
  io::write_attribute(file, "run_last", rows ? static_cast<std::uint64_t>(last_run) : std::uint64_t{0});
  io::write_attribute(file, "run_count", rows);
  cols.reset();
  open = false;
}

void ResultsWriter::Impl::close_file(const std::string& status) {
  end_file(status);
  file.close();
}

// ---- Segments -------------------------------------------------------------------------------------

namespace {

constexpr const char* kSegmentPrefix = "seg-";

/// Runs below it keep their series in a record-series file: the first record.full_timeseries_runs.
std::uint64_t record_keep_limit(const Campaign& c) {
  return std::min<std::uint64_t>(c.runs, static_cast<std::uint64_t>(std::max<std::int64_t>(0, c.record.full_timeseries_runs)));
}

std::string segment_name(std::uint64_t first, std::uint64_t last, std::uint32_t crc) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "seg-%012llu-%012llu-%08x.h5", static_cast<unsigned long long>(first),
                static_cast<unsigned long long>(last), crc);
  return buf;
}

/// The CRC a committed segment's name records; nullopt for a name that is not a segment's.
std::optional<std::uint32_t> segment_crc(const std::string& name) {
  unsigned long long a = 0, b = 0;
  unsigned c = 0;
  char tail[8] = {};
  if (name.size() != 4 + 12 + 1 + 12 + 1 + 8 + 3) return std::nullopt;
  if (std::sscanf(name.c_str(), "seg-%12llu-%12llu-%8x.%2s", &a, &b, &c, tail) != 4 || std::string(tail) != "h5") {
    return std::nullopt;
  }
  return static_cast<std::uint32_t>(c);
}

/// The committed segments of a folder, in name order (= first-run order).
std::vector<std::filesystem::path> list_segments(const std::filesystem::path& folder) {
  std::vector<std::filesystem::path> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(folder, ec)) {
    const std::string name = e.path().filename().string();
    if (name.starts_with(kSegmentPrefix) && segment_crc(name)) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// What a source (segment or assembled file) says about itself, from its root attributes.
struct SourceMeta {
  std::filesystem::path path;
  std::string status, campaign_toml, campaign_overrides, build_id, navmc_version;
  RunCounts counts;  ///< of its runs, from /state
  std::uint64_t runs_requested = 0;
  std::uint64_t count = 0, first = 0, last = 0;
  bool has_state = false;
  std::vector<std::uint64_t> index;  ///< the runs, when not one contiguous block
  bool contiguous() const { return count == 0 || last - first + 1 == count; }
  /// The run at row i.
  std::uint64_t run(std::size_t i) const { return contiguous() ? first + i : index[i]; }
  RunSet runs() const {
    RunSet s;
    if (contiguous()) {
      s.insert(first, first + count);
    } else {
      for (std::uint64_t r : index) s.insert(r);
    }
    return s;
  }
};

}  // namespace

void check_results_layout(const io::File& f, const std::string& name) {
  const auto fail = [&](const std::string& rule) { throw DataFileError(name, 0, rule + ": the file is damaged"); };
  const auto first_dim = [&](const std::string& path) -> std::size_t {
    const io::Dims d = io::Dataset::open(f, path).dims();
    if (d.empty()) fail(path + " is a scalar, not a dataset of rows");
    return d[0];
  };
  if (!io::exists(f, "runs/index")) fail("no /runs/index");
  const std::size_t rows = first_dim("/runs/index");
  if (io::has_attribute(f, "runs_committed")) {
    const std::uint64_t committed = io::read_attribute_uint64(f, "runs_committed");
    if (committed > rows) {
      fail("root attribute runs_committed = " + std::to_string(committed) + " but /runs/index has " +
           std::to_string(rows) + " rows");
    }
  }
  for (const char* group : {"/runs", "/timing"}) {
    if (!io::exists(f, group)) continue;
    for (const std::string& p : io::dataset_paths(f, group)) {
      if (const std::size_t n = first_dim(p); n != rows) {
        fail(p + " has " + std::to_string(n) + " rows, /runs/index has " + std::to_string(rows));
      }
    }
  }
  // Per-epoch statistics and kept series: every dataset of a group that has t_s has its
  // epochs (series: runs × epochs, the runs being the group's `run`).
  for (const char* top : {"/stats", "/timeseries"}) {
    if (!io::exists(f, top)) continue;
    const bool series = std::string_view(top) == "/timeseries";
    for (const std::string& p : io::dataset_paths(f, top)) {
      if (p.ends_with("/t_s") || (series && p.ends_with("/run"))) continue;
      // The nearest enclosing group with t_s.
      std::string g = p.substr(0, p.rfind('/'));
      while (g.size() > std::string_view(top).size() && !io::exists(f, g + "/t_s")) g = g.substr(0, g.rfind('/'));
      if (!io::exists(f, g + "/t_s")) continue;
      const std::size_t epochs = first_dim(g + "/t_s");
      const io::Dims d = io::Dataset::open(f, p).dims();
      if (!series) {
        if (d.empty() || d[0] != epochs) {
          fail(p + " has " + std::to_string(d.empty() ? 0 : d[0]) + " epochs, " + g + "/t_s has " +
               std::to_string(epochs));
        }
        continue;
      }
      const std::size_t kept = io::exists(f, g + "/run") ? first_dim(g + "/run") : 0;
      if (d.size() < 2 || d[0] != kept || d[1] != epochs) {
        fail(p + " is not (" + std::to_string(kept) + " runs × " + std::to_string(epochs) + " epochs) as " + g +
             "/run and " + g + "/t_s say");
      }
    }
  }
}

namespace {

SourceMeta read_meta(const std::filesystem::path& p) {
  SourceMeta m;
  m.path = p;
  const io::File f = io::File::open_read_only(p);
  if (!io::has_attribute(f, "format") || io::read_attribute_string(f, "format") != kFormat) {
    throw DataFileError(p.string(), 0, "not a navmc results file or segment");
  }
  m.status = io::read_attribute_string(f, "status");
  m.campaign_toml = io::read_attribute_string(f, "campaign_toml");
  m.campaign_overrides = io::read_attribute_string(f, "campaign_overrides");
  m.build_id = io::read_attribute_string(f, "build_id");
  m.navmc_version = io::read_attribute_string(f, "navmc_version");
  m.runs_requested = io::read_attribute_uint64(f, "runs_requested");
  check_results_layout(f, p.string());
  m.has_state = io::exists(f, "state") && io::has_attribute(f, "run_count");
  if (!m.has_state) return m;
  const std::vector<std::int64_t> n = io::read_dataset<std::int64_t>(f, "state/integers").data;
  if (n.size() < 4) throw DataFileError(p.string(), 0, "/state/integers is too short");
  m.counts = {static_cast<std::uint64_t>(n[0]), static_cast<std::uint64_t>(n[1]), static_cast<std::uint64_t>(n[2])};
  m.count = io::read_attribute_uint64(f, "run_count");
  m.first = io::read_attribute_uint64(f, "run_first");
  m.last = io::read_attribute_uint64(f, "run_last");
  if (m.count > 0 && (m.last < m.first || m.last - m.first + 1 < m.count)) {
    throw DataFileError(p.string(), 0, "run_first, run_last and run_count disagree");
  }
  if (!m.contiguous()) {
    m.index = io::read_dataset<std::uint64_t>(f, "runs/index").data;
    if (m.index.size() != m.count) throw DataFileError(p.string(), 0, "/runs/index has another length than run_count");
  }
  return m;
}

/// Why `m` cannot be combined with `ref` (another campaign or build), or "".
std::string mismatch(const SourceMeta& m, const SourceMeta& ref) {
  if (m.campaign_toml != ref.campaign_toml || m.campaign_overrides != ref.campaign_overrides ||
      m.runs_requested != ref.runs_requested) {
    return "written from another campaign text or --set/--runs/--seed overrides than " + ref.path.string();
  }
  if (m.build_id != ref.build_id || m.navmc_version != ref.navmc_version) {
    return "written by another build of navmc (" + m.navmc_version + ", build " + m.build_id + ") than " +
           ref.path.string() + " (" + ref.navmc_version + ", build " + ref.build_id + "): its runs would not be the same";
  }
  return "";
}

/// The sources' run sets: present, duplicated. Throws if one has no /state.
void run_sets(const std::vector<SourceMeta>& metas, RunSet& present, RunSet& duplicated,
              std::string* first_duplicate = nullptr) {
  for (const SourceMeta& m : metas) {
    const RunSet r = m.runs();
    const RunSet both = r.intersect(present);  // (a named set: ranges() of a temporary would dangle)
    if (!both.empty() && first_duplicate && first_duplicate->empty()) *first_duplicate = m.path.string();
    for (const auto& [a, b] : both.ranges()) duplicated.insert(a, b);
    for (const auto& [a, b] : r.ranges()) present.insert(a, b);
  }
}

/// This machine's name, for temporaries that processes on several machines make in one folder.
std::string host_name() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "host";
  return buf;
}

/// The reason in an error message, without HDF5's record of the failed system call
/// ("file write failed: time = …, errno = 27, error message = 'File too large', …").
std::string short_reason(const std::string& what) {
  const std::string key = "error message = '";
  const std::size_t at = what.find(key);
  if (at == std::string::npos) return what;
  const std::size_t end = what.find('\'', at + key.size());
  return what.substr(at + key.size(), end == std::string::npos ? std::string::npos : end - at - key.size());
}

void remove_quietly(const std::filesystem::path& p) {
  std::error_code ec;
  std::filesystem::remove(p, ec);
}

}  // namespace

std::filesystem::path segments_folder(const std::filesystem::path& out) {
  return std::filesystem::path(out.string() + ".segments");
}

void ResultsWriter::Impl::commit_segment() {
  if (!open) return;
  const std::filesystem::path tmp = path;
  if (rows == 0) {
    cols.reset();
    file.close();
    open = false;
    remove_quietly(tmp);
    return;
  }
  const std::uint64_t first = first_run, last = static_cast<std::uint64_t>(last_run);
  try {
    close_file("segment");
    const std::uint32_t crc = io::crc32c_of_file(tmp);
    io::durable_rename(tmp, folder / segment_name(first, last, crc));
  } catch (const std::exception& e) {
    cols.reset();
    file = io::File();
    open = false;
    remove_quietly(tmp);
    throw std::runtime_error(out.string() + ": cannot commit runs " + std::to_string(first) + "-" + std::to_string(last) +
                             " to " + folder.string() + ": " + short_reason(e.what()) +
                             " (the runs committed before are intact: --resume completes the campaign)");
  }
  committed_counts.ok += counts.ok;
  committed_counts.diverged += counts.diverged;
  committed_counts.failed += counts.failed;
  for (const auto& [a, b] : segment_runs.ranges()) committed_runs.insert(a, b);
  segment_runs = RunSet();
}

// ---- Assembly -------------------------------------------------------------------------------------

namespace {

/// Assembles `metas` (checked: one campaign, no duplicates) into `m`'s open file: every run's
/// rows in run order, series rows likewise, and the statistics from the summed states.
void assemble_into(ResultsWriter::Impl& m, const std::vector<SourceMeta>& metas) {
  struct Cursor {
    std::size_t source;
    std::uint64_t row;
    std::uint64_t run;
  };
  const auto later = [](const Cursor& a, const Cursor& b) { return a.run > b.run; };
  std::vector<Cursor> heap;
  for (std::size_t i = 0; i < metas.size(); ++i) {
    if (metas[i].count > 0) heap.push_back({i, 0, metas[i].run(0)});
  }
  std::make_heap(heap.begin(), heap.end(), later);
  // Sources open at once: one for consecutive blocks, a few where ranks' blocks interleave.
  struct Open {
    std::size_t source;
    io::File file;
    std::vector<std::uint64_t> series_runs;
  };
  constexpr std::size_t kOpenSources = 16;
  std::vector<Open> cache;
  const auto open = [&](std::size_t i) -> Open& {
    for (Open& o : cache) {
      if (o.source == i) return o;
    }
    if (cache.size() >= kOpenSources) cache.erase(cache.begin());
    cache.reserve(kOpenSources);
    Open o{i, io::File::open_read_only(metas[i].path), {}};
    if (!m.filters.empty()) {
      o.series_runs = io::read_dataset<std::uint64_t>(o.file, "timeseries/" + m.filters.front().name() + "/run").data;
    }
    cache.push_back(std::move(o));
    return cache.back();
  };
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), later);
    Cursor c = heap.back();
    heap.pop_back();
    const SourceMeta& s = metas[c.source];
    const std::uint64_t limit = heap.empty() ? std::numeric_limits<std::uint64_t>::max() : heap.front().run;
    // The source's rows from c.row whose runs come before any other source's next run.
    std::uint64_t n = 0;
    if (s.contiguous()) {
      n = std::min<std::uint64_t>(s.count - c.row, limit - c.run);
    } else {
      const auto end = std::lower_bound(s.index.begin() + static_cast<std::ptrdiff_t>(c.row), s.index.end(), limit);
      n = static_cast<std::uint64_t>(end - s.index.begin()) - c.row;
    }
    if (n == 0) throw std::logic_error("assemble: run " + std::to_string(c.run) + " in two sources");
    Open& o = open(c.source);
    const io::File& src = o.file;
    const std::vector<std::uint64_t>& series_runs = o.series_runs;
    for (ColumnBase* col : m.run_cols) col->copy_rows(src, c.row, n);
    const std::uint64_t last_run = s.run(c.row + n - 1);
    const auto lo = std::lower_bound(series_runs.begin(), series_runs.end(), c.run);
    const auto hi = std::upper_bound(lo, series_runs.end(), last_run);
    if (hi > lo) {
      for (ColumnBase* col : m.series_cols) {
        col->copy_rows(src, static_cast<std::size_t>(lo - series_runs.begin()), static_cast<std::size_t>(hi - lo));
      }
    }
    if (m.rows == 0) m.first_run = c.run;
    m.rows += n;
    m.last_run = static_cast<std::int64_t>(last_run);
    if (hi > lo || m.run_cols.front()->buffered() >= 4096) m.cols->flush();
    c.row += n;
    if (c.row < s.count) {
      c.run = s.run(c.row);
      heap.push_back(c);
      std::push_heap(heap.begin(), heap.end(), later);
    } else {
      // Done with this source: close it (memory stays flat in the number of sources).
      std::erase_if(cache, [&](const Open& x) { return x.source == c.source; });
    }
  }
  cache.clear();
  m.cols->flush();
  for (const SourceMeta& s : metas) {
    const io::File f = io::File::open_read_only(s.path);
    m.merge_state(io::read_dataset<std::uint64_t>(f, "state/words").data,
                  io::read_dataset<std::int64_t>(f, "state/integers").data, s.path.string());
  }
  if (m.counts.total() != m.rows) {
    throw DataFileError(metas.empty() ? std::string() : metas.front().path.string(), 0,
                        "the sources' /state counts " + std::to_string(m.counts.total()) + " runs, their rows " +
                            std::to_string(m.rows));
  }
}

/// Reads and checks the sources of one campaign: the same campaign and build, each with a
/// /state, no run twice; `require_all`: every run present.
std::vector<SourceMeta> checked_sources(const std::vector<std::filesystem::path>& sources, bool require_all,
                                        RunSet& present) {
  std::vector<SourceMeta> metas;
  for (const auto& p : sources) {
    metas.push_back(read_meta(p));
    const SourceMeta& m = metas.back();
    if (!m.has_state) {
      throw ConfigError("results", p.string(),
                        "was written by a navmc before segments (no /state): it cannot be merged or resumed");
    }
    if (const std::string why = mismatch(m, metas.front()); !why.empty()) throw ConfigError("results", p.string(), why);
  }
  RunSet duplicated;
  std::string second;
  run_sets(metas, present, duplicated, &second);
  if (!duplicated.empty()) {
    throw ConfigError("results", second,
                      "runs " + duplicated.text() + " are held by more than one source (" + std::to_string(duplicated.size()) +
                          " runs; this one repeats runs of an earlier source): each run must come from exactly one");
  }
  if (require_all && !metas.empty()) {
    const RunSet missing = RunSet::range(0, metas.front().runs_requested).minus(present);
    if (!missing.empty()) {
      throw ConfigError("results", sources.front().string(),
                        "runs " + missing.text() + " are missing (" + std::to_string(missing.size()) + " of " +
                            std::to_string(metas.front().runs_requested) + ")");
    }
  }
  return metas;
}

std::string status_for(const RunSet& present, std::uint64_t runs, const RunSet& selection) {
  if (present.contains(0) && RunSet::range(0, runs).minus(present).empty()) return "complete";
  if (!selection.empty() && selection.minus(present).empty()) return "partial";
  return "interrupted";
}

}  // namespace

Campaign campaign_of_results(const io::File& f) {
  std::string text = io::read_attribute_string(f, "campaign_toml");
  std::string file = io::read_attribute_string(f, "campaign_file");
  const std::string overrides = io::read_attribute_string(f, "campaign_overrides");
  // The campaign's relative data paths resolve from its folder as the run saw it: the recorded
  // absolute folder while it exists (a rerun from another working directory), else the path
  // as recorded.
  const std::string dir = io::has_attribute(f, "campaign_dir") ? io::read_attribute_string(f, "campaign_dir") : "";
  // (error_code: a recorded folder the OS cannot look up, e.g. a name too long, is no folder)
  std::error_code ec;
  if (!dir.empty() && std::filesystem::is_directory(dir, ec)) {
    file = (std::filesystem::path(dir) / std::filesystem::path(file).filename()).string();
  }
  std::vector<std::string> lines;
  for (std::string_view l : gnss::text::split_lines(overrides)) lines.emplace_back(l);
  return parse_campaign(text, file, lines);
}

namespace {

AssembledResults assemble_checked(const Campaign& c, const WriterInfo& info, const std::vector<SourceMeta>& metas,
                                  const RunSet& present, const RunSet& selection, const std::string& selection_text,
                                  const std::filesystem::path& out, bool in_memory, io::File* view) {
  ResultsWriter::Impl m;
  m.campaign = &c;
  m.info = info;
  m.keep_limit = record_keep_limit(c);
  if (in_memory) {
    m.path = out.string();
    m.file = io::File::create_in_memory(m.path);
    m.write_header();
    m.build();
    m.open = true;
  } else {
    m.begin_file(out, true);
  }
  assemble_into(m, metas);
  AssembledResults res;
  res.status = status_for(present, c.runs, selection);
  res.runs = m.rows;
  res.missing = RunSet::range(0, c.runs).minus(present);
  m.write_stats();
  io::write_attribute(m.file, "selection", selection_text);
  if (in_memory) {
    m.end_file(res.status);
    *view = std::move(m.file);
  } else {
    m.close_file(res.status);
  }
  return res;
}

}  // namespace

AssembledResults assemble_results(const std::vector<std::filesystem::path>& sources, const std::filesystem::path& out,
                                  const WriterInfo& info, bool require_all) {
  if (sources.empty()) throw ConfigError("results", out.string(), "no sources to merge");
  RunSet present;
  const std::vector<SourceMeta> metas = checked_sources(sources, require_all, present);
  const Campaign c = [&] {
    const io::File f = io::File::open_read_only(sources.front());
    return campaign_of_results(f);
  }();
  const std::filesystem::path folder = out.has_parent_path() ? out.parent_path() : std::filesystem::path(".");
  const std::filesystem::path tmp = folder / (".tmp-merge-" + std::to_string(::getpid()) + "-" + out.filename().string());
  WriterInfo from = info;
  from.navmc_version = metas.front().navmc_version;  // the runs' build, checked equal across the sources
  from.build_id = metas.front().build_id;
  AssembledResults res;
  try {
    res = assemble_checked(c, from, metas, present, RunSet(), "merged", tmp, false, nullptr);
    io::durable_rename(tmp, out);
  } catch (...) {
    remove_quietly(tmp);
    throw;
  }
  return res;
}

ResultsSources find_results_sources(const std::filesystem::path& path) {
  ResultsSources s;
  std::error_code ec;
  if (std::filesystem::is_regular_file(path, ec)) {
    s.files = {path};
    s.description = path.string();
    return s;
  }
  const std::filesystem::path folder = std::filesystem::is_directory(path, ec) ? path : segments_folder(path);
  if (!std::filesystem::is_directory(folder, ec)) {
    throw DataFileError(path.string(), 0, "no such results file, and no segments folder " + folder.string());
  }
  s.files = list_segments(folder);
  s.description = folder.string() + " (" + std::to_string(s.files.size()) + " committed segments)";
  return s;
}

ResultsInventory inventory(const std::vector<std::filesystem::path>& sources) {
  ResultsInventory inv;
  std::vector<SourceMeta> metas;
  for (const auto& p : sources) {
    SourceMeta m;
    try {
      m = read_meta(p);
    } catch (const std::exception& e) {
      inv.problems.push_back(p.string() + ": cannot be read: " + e.what());
      continue;
    }
    if (!m.has_state) {
      inv.problems.push_back(p.string() + ": written by a navmc before segments (no /state)");
      continue;
    }
    if (!metas.empty()) {
      if (const std::string why = mismatch(m, metas.front()); !why.empty()) {
        inv.problems.push_back(p.string() + ": " + why);
        continue;
      }
    }
    if (const auto crc = segment_crc(p.filename().string()); crc && io::crc32c_of_file(p) != *crc) {
      inv.problems.push_back(p.string() + ": its bytes do not match the checksum in its name (damaged after it was committed)");
      continue;
    }
    const io::File f = io::File::open_read_only(p);
    const std::vector<std::uint8_t> status = io::read_dataset<std::uint8_t>(f, "runs/status").data;
    for (std::size_t i = 0; i < status.size() && i < m.count; ++i) {
      if (status[i] == 1) inv.diverged.insert(m.run(i));
      if (status[i] == 2) inv.failed.insert(m.run(i));
    }
    metas.push_back(std::move(m));
  }
  run_sets(metas, inv.present, inv.duplicated);
  if (!metas.empty()) inv.runs_requested = metas.front().runs_requested;
  return inv;
}

namespace {

io::File assemble_view(const std::filesystem::path& path);

}  // namespace

io::File open_results_view(const std::filesystem::path& path) {
  io::File f = [&] {
    try {
      return assemble_view(path);
    } catch (const std::exception&) {
      // The campaign may have completed while we read its folder (its segments are removed once
      // the file is whole): the file, if it is there now.
      std::error_code ec;
      if (!std::filesystem::is_directory(path, ec) && std::filesystem::is_regular_file(path, ec)) {
        return io::File::open_read_only(path);
      }
      throw;
    }
  }();
  check_results_layout(f, path.string());
  return f;
}

namespace {

io::File assemble_view(const std::filesystem::path& path) {
  const ResultsSources s = find_results_sources(path);
  if (s.files.size() == 1 && s.files.front() == path) return io::File::open_read_only(path);
  if (s.files.empty()) {
    throw DataFileError(path.string(), 0, s.description + ": no committed runs yet");
  }
  RunSet present;
  const std::vector<SourceMeta> metas = checked_sources(s.files, false, present);
  const Campaign c = [&] {
    const io::File f = io::File::open_read_only(s.files.front());
    return campaign_of_results(f);
  }();
  io::File view;
  const WriterInfo info{metas.front().navmc_version, metas.front().build_id};
  assemble_checked(c, info, metas, present, RunSet(), "view of " + s.description, path.string() + " (in memory)", true,
                   &view);
  // A campaign still writing the folder is running, not interrupted.
  const std::filesystem::path folder = s.files.front().parent_path();
  if (io::read_attribute_string(view, "status") != "complete" && io::folder_locked(folder)) {
    io::write_attribute(view, "status", "running");
  }
  return view;
}

}  // namespace

// ---- The writer's interface -----------------------------------------------------------------------

ResultsWriter::ResultsWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

ResultsWriter::~ResultsWriter() {
  // A writer destroyed without finish() (an exception on the way) leaves its committed
  // segments; the open temporary goes (resume would remove it anyway).
  if (impl_ && impl_->segmented && impl_->open) {
    impl_->cols.reset();
    impl_->file = io::File();
    remove_quietly(impl_->path);
  }
}

std::unique_ptr<ResultsWriter> ResultsWriter::create(const std::filesystem::path& path, const Campaign& campaign,
                                                     const WriterInfo& info, bool overwrite, Series series,
                                                     const RunSetup* series_setup) {
  auto impl = std::make_unique<Impl>();
  if (series_setup) impl->series_setup = *series_setup;
  BusyTimer timer(impl->busy);
  impl->campaign = &campaign;
  impl->info = info;
  impl->series = series;
  impl->keep_limit =
      series == Series::full_rate ? std::numeric_limits<std::uint64_t>::max() : record_keep_limit(campaign);
  impl->begin_file(path, overwrite);
  impl->file.flush();
  return std::unique_ptr<ResultsWriter>(new ResultsWriter(std::move(impl)));
}

std::unique_ptr<ResultsWriter> ResultsWriter::open_campaign(const std::filesystem::path& out, const Campaign& campaign,
                                                            const WriterInfo& info, const CampaignWriteOptions& options) {
  namespace fs = std::filesystem;
  auto impl = std::make_unique<Impl>();
  Impl& m = *impl;
  BusyTimer timer(m.busy);
  m.segmented = true;
  m.campaign = &campaign;
  m.info = info;
  m.options = options;
  m.out = out;
  m.folder = segments_folder(out);
  m.selection = options.selection.empty() ? RunSet::range(0, campaign.runs) : options.selection;
  m.keep_limit = record_keep_limit(campaign);
  std::error_code ec;
  if (options.worker) {
    if (!fs::is_directory(m.folder, ec)) throw ConfigError("-o", out.string(), "the coordinator has not made " + m.folder.string());
    return std::unique_ptr<ResultsWriter>(new ResultsWriter(std::move(impl)));
  }
  const bool had_folder = fs::is_directory(m.folder, ec);
  const bool had_file = fs::exists(out, ec);
  const std::string o = out.string();
  if (options.resume && !had_folder && !had_file) {
    throw ConfigError("--resume", o, "nothing to resume: neither the file nor its segments folder " + m.folder.string() +
                                         " exists");
  }
  if (!options.resume && !options.overwrite) {
    if (had_file) throw ConfigError("-o", o, "exists: pass --overwrite to replace it or --resume to complete it");
    if (had_folder && !list_segments(m.folder).empty()) {
      throw ConfigError("-o", o, "its segments folder " + m.folder.string() +
                                     " holds the runs of an unfinished campaign: --resume completes it, --overwrite "
                                     "discards it");
    }
  }
  fs::create_directories(m.folder);
  std::string holder;
  m.lock = io::FolderLock::try_lock(m.folder, holder);
  if (!m.lock) {
    throw ConfigError(options.resume ? "--resume" : "-o", o,
                      "is being written by another navmc process (" + holder + "): nothing was changed");
  }
  // A refusal below leaves no folder behind that was not there before.
  const auto drop_new_folder = [&] {
    if (had_folder) return;
    m.lock->release();
    remove_quietly(m.folder / "lock");
    remove_quietly(m.folder);
  };
  try {
    // We hold the folder: temporaries are a dead writer's (or a killed assembly's).
    std::size_t removed = 0;
    for (const auto& e : fs::directory_iterator(m.folder)) {
      const std::string name = e.path().filename().string();
      if (name.starts_with(".tmp-")) {
        remove_quietly(e.path());
        ++removed;
      }
    }
    if (removed) m.notes.push_back("removed " + std::to_string(removed) + " unfinished temporary file(s) of a killed writer");
    if (!options.resume) {
      for (const auto& p : list_segments(m.folder)) remove_quietly(p);
      if (had_file) {
        if (fs::is_directory(out, ec)) throw ConfigError("-o", o, "is a folder");
        remove_quietly(out);
      }
    } else {
      std::vector<fs::path> segs = list_segments(m.folder);
      if (segs.empty() && had_file) {
        SourceMeta sm = read_meta(out);
        if (sm.campaign_toml != campaign.text || sm.campaign_overrides != join_lines(campaign.overrides)) {
          throw ConfigError("--resume", o, "was written from a different campaign text or --set/--runs/--seed overrides");
        }
        // A whole file (complete, or a partial one holding every run asked for) stays as it is.
        const bool whole = sm.status == "complete" ||
                           (sm.status == "partial" && sm.has_state && m.selection.minus(sm.runs()).empty());
        if (whole) {
          m.whole_file = sm.status;
          m.held = sm.has_state ? sm.count : io::read_attribute_uint64(io::File::open_read_only(out), "runs_committed");
          return std::unique_ptr<ResultsWriter>(new ResultsWriter(std::move(impl)));
        }
        // An assembled file (interrupted, or a shard's) continues as the folder's first segment.
        if (!sm.has_state) {
          throw ConfigError("--resume", o, "was written by a navmc before segments (no /state): it cannot be resumed; "
                                           "run the campaign again with --overwrite");
        }
        if (sm.count > 0) {
          const fs::path tmp = m.folder / (".tmp-import-" + std::to_string(::getpid()) + ".h5");
          fs::copy_file(out, tmp, fs::copy_options::overwrite_existing);
          const std::uint32_t crc = io::crc32c_of_file(tmp);
          io::durable_rename(tmp, m.folder / segment_name(sm.first, sm.last, crc));
          segs = list_segments(m.folder);
        }
      }
      std::vector<SourceMeta> metas;
      for (const fs::path& p : segs) {
        const std::string name = p.filename().string();
        bool whole = io::crc32c_of_file(p) == *segment_crc(name);
        std::optional<SourceMeta> sm;
        if (whole) {
          try {
            sm = read_meta(p);
          } catch (const std::exception&) {
            whole = false;
          }
        }
        if (!whole) {
          const fs::path aside = m.folder / ("damaged-" + name);
          fs::rename(p, aside);
          m.notes.push_back(p.string() + " does not match its checksum (damaged after it was committed): set aside as " +
                            aside.filename().string() + "; its runs run again");
          continue;
        }
        if (!sm->has_state) throw ConfigError("--resume", p.string(), "a segment without /state");
        if (sm->campaign_toml != campaign.text || sm->campaign_overrides != join_lines(campaign.overrides) ||
            sm->runs_requested != campaign.runs) {
          throw ConfigError("--resume", o, "was written from a different campaign text or --set/--runs/--seed overrides (" +
                                               p.filename().string() + ")");
        }
        if (sm->build_id != info.build_id || sm->navmc_version != info.navmc_version) {
          throw ConfigError("--resume", o, "was written by another build of navmc (" + sm->navmc_version + ", build " +
                                               sm->build_id + "; this is " + info.navmc_version + ", build " + info.build_id +
                                               "): resumed runs would not match; finish it with that build");
        }
        metas.push_back(std::move(*sm));
      }
      RunSet duplicated;
      run_sets(metas, m.committed_runs, duplicated);
      if (!duplicated.empty()) {
        throw ConfigError("--resume", m.folder.string(), "runs " + duplicated.text() + " are in more than one segment");
      }
      for (const SourceMeta& sm : metas) {
        m.committed_counts.ok += sm.counts.ok;
        m.committed_counts.diverged += sm.counts.diverged;
        m.committed_counts.failed += sm.counts.failed;
      }
      if (had_file && !fs::is_directory(out, ec)) remove_quietly(out);  // reassembled at the end
    }
  } catch (...) {
    drop_new_folder();
    throw;
  }
  m.pending = m.selection.minus(m.committed_runs);
  m.held = m.committed_runs.size();
  return std::unique_ptr<ResultsWriter>(new ResultsWriter(std::move(impl)));
}

const RunSet& ResultsWriter::pending() const { return impl_->pending; }
std::uint64_t ResultsWriter::committed() const {
  return impl_->segmented ? impl_->committed_runs.size() : impl_->direct_committed;
}
std::uint64_t ResultsWriter::runs_held() const { return impl_->held; }
const std::vector<std::string>& ResultsWriter::notes() const { return impl_->notes; }
RunCounts ResultsWriter::counts() const {
  const Impl& m = *impl_;
  if (!m.segmented) return m.counts;
  RunCounts c = m.committed_counts;
  if (m.open) {
    c.ok += m.counts.ok;
    c.diverged += m.counts.diverged;
    c.failed += m.counts.failed;
  }
  return c;
}
double ResultsWriter::busy_seconds() const { return impl_->busy; }

void ResultsWriter::checkpoint() {
  Impl& m = *impl_;
  BusyTimer timer(m.busy);
  if (m.segmented) {
    m.commit_segment();
  } else if (m.open) {
    m.cols->flush();
    m.file.flush();
    m.direct_committed = m.rows;
  }
}

AssembledResults ResultsWriter::finish() {
  Impl& m = *impl_;
  AssembledResults res;
  if (m.finished) return res;
  BusyTimer timer(m.busy);
  m.finished = true;
  if (!m.segmented) {
    m.write_stats();
    res.status = m.series == Series::full_rate ? "rerun" : (m.rows >= m.campaign->runs ? "complete" : "interrupted");
    res.runs = m.rows;
    m.close_file(res.status);
    m.direct_committed = m.rows;
    return res;
  }
  if (!m.whole_file.empty()) {
    res.status = m.whole_file;
    res.runs = m.held;
    m.lock->release();
    remove_quietly(m.folder / "lock");
    remove_quietly(m.folder);
    res.segments_removed = true;
    return res;
  }
  m.commit_segment();
  if (m.options.worker) return res;  // the coordinator assembles
  const std::vector<std::filesystem::path> segs = list_segments(m.folder);
  RunSet present;
  const std::vector<SourceMeta> metas = checked_sources(segs, false, present);
  const std::filesystem::path tmp = m.folder / (".tmp-assembled-" + std::to_string(::getpid()) + ".h5");
  try {
    res = assemble_checked(*m.campaign, m.info, metas, present, m.selection,
                           m.options.selection_text.empty() ? "all" : m.options.selection_text, tmp, false, nullptr);
    io::durable_rename(tmp, m.out);
  } catch (const std::exception& e) {
    remove_quietly(tmp);
    throw std::runtime_error(m.out.string() + ": cannot assemble the results file from " + m.folder.string() + ": " +
                             short_reason(e.what()) + " (every run is committed there: --resume assembles it)");
  }
  if (res.status != "interrupted") {
    // Every run the invocation owns is in the file: the segments have served.
    for (const auto& p : segs) remove_quietly(p);
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(m.folder, ec)) {
      if (e.path().filename().string().starts_with("damaged-")) return res;  // kept for the user to look at
    }
    m.lock->release();
    remove_quietly(m.folder / "lock");
    remove_quietly(m.folder);
    res.segments_removed = true;
  }
  return res;
}

namespace {

/// Adds one ok run of a filter to a set of statistics (the campaign's, or a group's).
void accumulate(FilterStats& st, const FilterRun& fr, std::int64_t run) {
  const auto K = static_cast<std::size_t>(fr.recorded);
  const auto B = static_cast<std::size_t>(fr.num_blocks()), NT = static_cast<std::size_t>(fr.num_types());
  st.acc[0].add_run(run, std::span<const double>(fr.nees.data(), K));
  std::vector<double> v(K);
  for (std::size_t b = 0; b < B; ++b) {
    for (std::size_t k = 0; k < K; ++k) v[k] = fr.nees_block[k * B + b];
    st.acc[1 + b].add_run(run, v);
  }
  for (std::size_t i = 0; i < NT; ++i) {
    for (std::size_t k = 0; k < K; ++k) {
      const double x = fr.nis[k * NT + i];
      if (std::isfinite(x)) st.acc[1 + B + i].add(run, static_cast<std::int64_t>(k), x);
    }
  }
  st.acc.back().add_run(run, std::span<const double>(fr.nees_inertial.data(), K));
  using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const Eigen::Map<const RowMat> e(fr.error.data(), fr.recorded, fr.states());
  const Eigen::Map<const RowMat> s(fr.sigma.data(), fr.recorded, fr.states());
  st.env->add_run(run, e, s);
}

void count(RunCounts& c, RunStatus s) {
  switch (s) {
    case RunStatus::ok: ++c.ok; break;
    case RunStatus::diverged: ++c.diverged; break;
    case RunStatus::failed: ++c.failed; break;
  }
}

}  // namespace

void ResultsWriter::add(const RunResult& r) {
  Impl& m = *impl_;
  BusyTimer timer(m.busy);
  if (m.finished) throw std::logic_error("ResultsWriter::add after finish");
  if (static_cast<std::int64_t>(r.run) <= m.last_run) {
    throw std::logic_error("ResultsWriter::add: run " + std::to_string(r.run) + " after run " +
                           std::to_string(m.last_run) + " (runs come in increasing order)");
  }
  if (m.segmented && !m.open) {
    m.storage = Storage::once;
    m.begin_file(m.folder / (".tmp-" + host_name() + "-" + std::to_string(::getpid()) + "-" + std::to_string(m.sequence++) + ".h5"), false);
    m.first_run = r.run;
  }
  m.index->push(r.run);
  m.status->push(static_cast<std::uint8_t>(r.status));
  m.reason->push(r.reason);
  m.end_time->push(r.end_time_s);
  m.wall_time->push(r.wall_time_s);
  m.egi_outputs->push(r.egi_output.outputs);
  m.egi_pos_rms->push(r.egi_output.pos_rms_m);
  m.egi_vel_rms->push(r.egi_output.vel_rms_mps);
  m.egi_att_rms->push(r.egi_output.att_rms_rad);
  if (m.gnss_fixes) {
    m.gnss_fixes->push(r.gnss.fixes);
    m.gnss_outages->push(r.gnss.outages);
    m.gnss_sats->push(r.gnss.mean_satellites);
    m.gnss_pdop->push(r.gnss.mean_pdop);
  }
  if (m.flight_lateral) {
    m.flight_lateral->push(r.flight.max_lateral_miss_m);
    m.flight_vertical->push(r.flight.max_vertical_miss_m);
    m.flight_passed->push(r.flight.waypoints_passed);
    m.flight_complete->push(static_cast<std::uint8_t>(r.flight.route_complete ? 1 : 0));
    m.flight_saturated->push(r.flight.saturated_steps);
    m.flight_trim_residual->push(r.flight.trim_residual);
  }
  for (std::size_t i = 0; i < m.params.size(); ++i) {
    const SampledValue& v = r.sample.at(i);
    switch (m.param_kind[i]) {
      case TargetKind::number: static_cast<Column<double>*>(m.params[i])->push(v.values.at(0)); break;
      case TargetKind::vec3: static_cast<Column<double>*>(m.params[i])->push(std::span<const double>(v.values)); break;
      case TargetKind::preset: static_cast<Column<std::string>*>(m.params[i])->push(v.label); break;
      case TargetKind::time: static_cast<Column<std::int64_t>*>(m.params[i])->push(v.time_ns); break;
    }
  }
  const bool keep = m.series == Series::full_rate || r.run < m.keep_limit;
  const bool ok = r.status == RunStatus::ok;
  std::vector<GroupStats*> groups;  // the run's group in each grouping
  for (GroupingColumns& gc : m.groupings) {
    const std::size_t k = gc.grouping.group_of(r.sample, r.run, m.campaign->grid_repeats);
    gc.column->push(static_cast<std::int64_t>(k));
    groups.push_back(&gc.groups.at(k));
  }
  for (std::size_t fi = 0; fi < m.filters.size(); ++fi) {
    FilterColumns& f = m.filters[fi];
    const FilterRun* found = r.find_filter(f.name());
    const FilterRun& fr = found ? *found : f.missing;
    if (!(fr.layout == f.layout()) || fr.types.size() != f.plan.types.size()) {
      throw std::logic_error("ResultsWriter::add: run " + std::to_string(r.run) + " filter " + f.name() +
                             " has another state layout or measurement types than the campaign's");
    }
    const StateLayout& layout = f.layout();
    const auto n = static_cast<std::size_t>(layout.dim()), B = f.num_blocks(), NT = f.plan.types.size();
    f.nees_mean->push(fr.nees_mean);
    f.nees_inertial_mean->push(fr.nees_inertial_mean);
    for (std::size_t b = 0; b < B; ++b) {
      f.nees_block_mean[b]->push(fr.nees_block_mean[b]);
      f.rms[b]->push(fr.blocks[b].rms);
      f.final_[b]->push(fr.blocks[b].final);
      f.max[b]->push(fr.blocks[b].max);
    }
    for (std::size_t i = 0; i < NT; ++i) {
      f.nis_mean[i]->push(fr.nis_mean[i]);
      f.nis_count[i]->push(fr.nis_count[i]);
      f.rejected_count[i]->push(fr.rejected_count[i]);
    }
    for (std::size_t w = 0; w < f.conv_cov.size(); ++w) {
      const std::vector<analysis::ConvergenceResult>& axes = fr.convergence.at(w).axes;
      std::vector<double> cs(axes.size()), es(axes.size());
      std::vector<std::uint8_t> cf(axes.size()), ef(axes.size());
      for (std::size_t a = 0; a < axes.size(); ++a) {
        cs[a] = axes[a].by_covariance_s;
        es[a] = axes[a].by_error_s;
        cf[a] = axes[a].converged_by_covariance ? 1 : 0;
        ef[a] = axes[a].converged_by_error ? 1 : 0;
      }
      f.conv_cov_s[w]->push(std::span<const double>(cs));
      f.conv_err_s[w]->push(std::span<const double>(es));
      f.conv_cov[w]->push(std::span<const std::uint8_t>(cf));
      f.conv_err[w]->push(std::span<const std::uint8_t>(ef));
    }
    if (f.att_at_error) {
      f.att_at_error->push(std::span<const double>(fr.attitude_at_error));
      f.att_at_sigma->push(std::span<const double>(fr.attitude_at_sigma));
    }
    f.nees_prior_mean->push(fr.nees_prior_mean);
    for (std::size_t b = 0; b < B; ++b) {
      f.rms_prior[b]->push(fr.rms_prior[b]);
      f.max_prior[b]->push(fr.max_prior[b]);
    }
    for (std::size_t k = 0; k < f.outage.size(); ++k) {
      const FilterRun::OutageDrift& d = fr.outages.at(k);
      for (std::size_t b = 0; b < B; ++b) {
        f.outage[k].final_[b]->push(d.final[b]);
        f.outage[k].max[b]->push(d.max[b]);
      }
      f.outage[k].nees_end->push(d.nees_end);
    }
    if (keep) {
      const bool full = m.series == Series::full_rate && fr.full;
      const std::vector<double>& err = full ? fr.full->error : fr.error;
      const std::vector<double>& sig = full ? fr.full->sigma : fr.sigma;
      const std::vector<double>& nees = full ? fr.full->nees : fr.nees;
      const std::vector<double>& nees_inertial = full ? fr.full->nees_inertial : fr.nees_inertial;
      const std::vector<double>& nb = full ? fr.full->nees_block : fr.nees_block;
      const std::vector<double>& nis = full ? fr.full->nis : fr.nis;
      const std::vector<std::uint8_t>& aided = full ? fr.full->aided : fr.aided;
      const auto T = static_cast<std::size_t>(f.series_epochs);
      const std::size_t have = std::min(T, nees.size());
      f.ts_run->push(r.run);
      std::vector<double> row;
      for (std::size_t b = 0; b < B; ++b) {
        const StateBlock& blk = layout.block(static_cast<int>(b));
        const auto size = static_cast<std::size_t>(blk.size), o = static_cast<std::size_t>(blk.offset);
        for (int which = 0; which < 2; ++which) {
          const std::vector<double>& src = which == 0 ? err : sig;
          row.assign(T * size, kNaN);
          for (std::size_t k = 0; k < have; ++k) {
            for (std::size_t j = 0; j < size; ++j) row[k * size + j] = src[k * n + o + j];
          }
          (which == 0 ? f.ts_error[b] : f.ts_sigma[b])->push(std::span<const double>(row));
        }
        std::vector<double> v(T, kNaN);
        for (std::size_t k = 0; k < have; ++k) v[k] = nb[k * B + b];
        f.ts_nees_block[b]->push(std::span<const double>(v));
      }
      std::vector<double> v(T, kNaN);
      for (std::size_t k = 0; k < have; ++k) v[k] = nees[k];
      f.ts_nees->push(std::span<const double>(v));
      std::fill(v.begin(), v.end(), kNaN);
      for (std::size_t k = 0; k < have; ++k) v[k] = nees_inertial[k];
      f.ts_nees_inertial->push(std::span<const double>(v));
      for (std::size_t i = 0; i < NT; ++i) {
        std::fill(v.begin(), v.end(), kNaN);
        for (std::size_t k = 0; k < have; ++k) v[k] = nis[k * NT + i];
        f.ts_nis[i]->push(std::span<const double>(v));
      }
      std::vector<std::uint8_t> a(T, 0);
      std::copy_n(aided.begin(), std::min(have, aided.size()), a.begin());
      f.ts_aided->push(std::span<const std::uint8_t>(a));
      if (full) write_rerun_detail(m.file, f.name(), f.plan.types, *fr.full, T, have);
    }
    if (ok) {
      accumulate(f.stats, fr, static_cast<std::int64_t>(r.run));
      for (GroupStats* g : groups) accumulate(g->filters[fi], fr, static_cast<std::int64_t>(r.run));
    }
  }
  if (keep) ++m.kept;
  count(m.counts, r.status);
  for (GroupStats* g : groups) count(g->counts, r.status);
  ++m.rows;
  ++m.held;
  m.last_run = static_cast<std::int64_t>(r.run);
  if (m.segmented) m.segment_runs.insert(r.run);
}

}  // namespace navmc::engine
