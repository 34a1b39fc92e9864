#include "engine/results.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "core/error.hpp"
#include "engine/campaign_params.hpp"
#include "engine/io/hdf5.hpp"
#include "engine/groups.hpp"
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
  virtual void truncate(std::size_t rows) = 0;
  virtual std::size_t rows() const = 0;       ///< on disk
};

template <io::Element T>
class Column final : public ColumnBase {
 public:
  Column(io::AppendableDataset<T> ds) : ds_(std::move(ds)) {}  // NOLINT
  void push(const T* row) { buf_.insert(buf_.end(), row, row + ds_.row_elements()); }
  void push(const T& v) { buf_.push_back(v); }
  void push(std::span<const T> row) { buf_.insert(buf_.end(), row.begin(), row.end()); }
  std::size_t row_elements() const { return ds_.row_elements(); }
  void flush() override {
    if (buf_.empty()) return;
    ds_.append(std::span<const T>(buf_));
    buf_.clear();
  }
  void truncate(std::size_t rows) override {
    buf_.clear();
    ds_.resize(rows);
  }
  std::size_t rows() const override { return ds_.size(); }

 private:
  io::AppendableDataset<T> ds_;
  std::vector<T> buf_;
};

/// The columns of one file, created or reopened by name.
class Columns {
 public:
  Columns(const io::File& file, bool reopen) : file_(file), reopen_(reopen) {}

  template <io::Element T>
  Column<T>& add(const std::string& path, const io::Dims& row_shape, const std::string& units,
                 std::vector<ColumnBase*>& group) {
    io::AppendableDataset<T> ds = [&] {
      if (reopen_) return io::AppendableDataset<T>::open(file_, path);
      io::AppendableConfig cfg;
      cfg.units = units;
      return io::AppendableDataset<T>::create(file_, path, row_shape, cfg);
    }();
    auto col = std::make_unique<Column<T>>(std::move(ds));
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
  bool reopen_;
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
  std::string path;
  io::File file;
  const Campaign* campaign = nullptr;
  Series series = Series::record;
  std::optional<RunSetup> series_setup;  ///< full_rate: the run's setup the plans follow
  std::unique_ptr<Columns> cols;
  std::vector<ColumnBase*> run_cols;     ///< one row per run
  std::vector<ColumnBase*> series_cols;  ///< one row per kept run
  std::uint64_t next = 0;        ///< runs added
  std::uint64_t committed = 0;   ///< runs on disk
  std::uint64_t kept = 0;        ///< /timeseries rows added
  std::uint64_t keep_limit = 0;  ///< runs that keep series (record mode)
  int slot = -1;                 ///< last checkpoint slot written
  RunCounts counts;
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

  void build(bool reopen);
  void add_filter_columns(FilterColumns& f);
  /// The statistics state: (sum, compensation) pairs in `d`; the status counts, the kept-series
  /// count and each accumulator's counts and last runs in `n` (the order restore_state reads).
  void state(std::vector<double>& d, std::vector<std::int64_t>& n) const;
  void restore_state(const std::vector<double>& d, const std::vector<std::int64_t>& n);
  void create_slots();
  void write_checkpoint();
  void write_stats();
  void write_filter_stats(const io::Group& g, const FilterColumns& f, const FilterStats& st) const;
  void write_groups();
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
    case ParamKind::strings: break;  // never dispersible
  }
}

}  // namespace

void ResultsWriter::Impl::build(bool reopen) {
  const Campaign& c = *campaign;
  cols = std::make_unique<Columns>(file, reopen);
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
  if (!reopen) {
    const io::Group rg = io::Group::open(file, "runs");
    io::write_attribute(io::Dataset::open(rg, "status"), "codes", "0 = ok, 1 = diverged, 2 = failed");
    for (const Dispersion& d : c.dispersions) {
      const io::Dataset ds = io::Dataset::open(rg, "params/" + d.target);
      io::write_attribute(ds, "distribution", d.dist.name());
      write_nominal(ds, c, d.target);
      if (const TargetInfo* info = find_target(d.target); info && info->kind == TargetKind::time) {
        io::write_attribute(ds, "epoch", "1970-01-01T00:00:00Z (UTC, no leap seconds)");
      }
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
    if (!reopen) {
      io::write_dataset(file, "timeseries/" + plan.name + "/t_s", std::span<const double>(f.series_t_s), {}, "s");
      write_layout(file, plan);
    }
  }
  if (!reopen) {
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

void ResultsWriter::Impl::state(std::vector<double>& d, std::vector<std::int64_t>& n) const {
  d.clear();
  n = {static_cast<std::int64_t>(counts.ok), static_cast<std::int64_t>(counts.diverged),
       static_cast<std::int64_t>(counts.failed), static_cast<std::int64_t>(kept)};
  const auto put = [&](const auto& st) {
    d.insert(d.end(), st.sums.begin(), st.sums.end());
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

void ResultsWriter::Impl::restore_state(const std::vector<double>& d, const std::vector<std::int64_t>& n) {
  const auto bad = [&] { throw ConfigError("--resume", path, "the checkpoint does not match this campaign's layout"); };
  if (n.size() < 4) bad();
  counts = {static_cast<std::uint64_t>(n[0]), static_cast<std::uint64_t>(n[1]), static_cast<std::uint64_t>(n[2])};
  kept = static_cast<std::uint64_t>(n[3]);
  std::size_t di = 0, ni = 4;
  const auto take_d = [&](std::size_t k) {
    if (di + k > d.size()) bad();
    std::vector<double> v(d.begin() + static_cast<std::ptrdiff_t>(di), d.begin() + static_cast<std::ptrdiff_t>(di + k));
    di += k;
    return v;
  };
  const auto take_n = [&](std::size_t k) {
    if (ni + k > n.size()) bad();
    std::vector<std::int64_t> v(n.begin() + static_cast<std::ptrdiff_t>(ni), n.begin() + static_cast<std::ptrdiff_t>(ni + k));
    ni += k;
    return v;
  };
  const auto take_stats = [&](const FilterColumns& f, FilterStats& out) {
    const auto E = static_cast<std::size_t>(f.epochs);
    for (auto& a : out.acc) {
      analysis::EpochAccumulator::State st;
      st.sums = take_d(2 * E);
      st.count = take_n(E);
      st.last_run = take_n(E);
      a = analysis::EpochAccumulator::from_state(st);
    }
    analysis::ErrorEnvelopeAccumulator::State st;
    st.states = f.layout().dim();
    st.sums = take_d(6 * E * static_cast<std::size_t>(st.states));
    st.count = take_n(E);
    st.last_run = take_n(E);
    out.env = std::make_unique<analysis::ErrorEnvelopeAccumulator>(analysis::ErrorEnvelopeAccumulator::from_state(st));
  };
  for (FilterColumns& f : filters) take_stats(f, f.stats);
  for (GroupingColumns& gc : groupings) {
    for (GroupStats& gs : gc.groups) {
      const std::vector<std::int64_t> c3 = take_n(3);
      gs.counts = {static_cast<std::uint64_t>(c3[0]), static_cast<std::uint64_t>(c3[1]), static_cast<std::uint64_t>(c3[2])};
      for (std::size_t i = 0; i < filters.size(); ++i) take_stats(filters[i], gs.filters[i]);
    }
  }
  if (di != d.size() || ni != n.size()) bad();
}

void ResultsWriter::Impl::create_slots() {
  std::vector<double> d;
  std::vector<std::int64_t> n;
  state(d, n);
  for (int s = 0; s < 2; ++s) {
    const io::Group g = io::Group::create(file, "checkpoint/slot" + std::to_string(s));
    io::write_dataset(g, "doubles", std::span<const double>(d));
    io::write_dataset(g, "integers", std::span<const std::int64_t>(n));
    io::write_attribute(g, "runs_committed", std::uint64_t{0});
  }
}

void ResultsWriter::Impl::write_checkpoint() {
  cols->flush();
  const int s = slot == 0 ? 1 : 0;
  const io::Group g = io::Group::open(file, "checkpoint/slot" + std::to_string(s));
  std::vector<double> d;
  std::vector<std::int64_t> n;
  state(d, n);
  io::overwrite_dataset(io::Dataset::open(g, "doubles"), std::span<const double>(d));
  io::overwrite_dataset(io::Dataset::open(g, "integers"), std::span<const std::int64_t>(n));
  io::write_attribute(g, "runs_committed", next);
  file.flush();  // the slot is on disk before the root points at it
  io::write_attribute(file, "runs_committed", next);
  io::write_attribute(file, "checkpoint_slot", static_cast<std::int64_t>(s));
  file.flush();
  slot = s;
  committed = next;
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

// ---- Public API ---------------------------------------------------------------------------------

ResultsWriter::ResultsWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

ResultsWriter::~ResultsWriter() = default;

std::unique_ptr<ResultsWriter> ResultsWriter::create(const std::filesystem::path& path, const Campaign& campaign,
                                                     const WriterInfo& info, bool overwrite, Series series,
                                                     const RunSetup* series_setup) {
  auto impl = std::make_unique<Impl>();
  if (series_setup) impl->series_setup = *series_setup;
  BusyTimer timer(impl->busy);
  impl->path = path.string();
  impl->campaign = &campaign;
  impl->series = series;
  impl->file = io::File::create(path, overwrite ? io::Overwrite::yes : io::Overwrite::no);
  io::File& f = impl->file;
  io::write_attribute(f, "format", kFormat);
  io::write_attribute(f, "navmc_version", info.navmc_version);
  io::write_attribute(f, "build_id", info.build_id);
  io::write_attribute(f, "created_utc", utc_now());
  io::write_attribute(f, "campaign_name", campaign.name);
  io::write_attribute(f, "campaign_file", campaign.file);
  // The folder its relative data paths resolve from, absolute, so that a rerun from another
  // working directory finds them (the recorded campaign_file may be relative to the cwd of the run).
  {
    std::error_code ec;
    const std::filesystem::path dir = std::filesystem::absolute(std::filesystem::path(campaign.file), ec).parent_path();
    io::write_attribute(f, "campaign_dir", ec ? std::string() : dir.lexically_normal().string());
  }
  io::write_attribute(f, "campaign_toml", campaign.text);
  io::write_attribute(f, "campaign_overrides", join_lines(campaign.overrides));
  io::write_attribute(f, "seed", campaign.seed);
  io::write_attribute(f, "runs_requested", campaign.runs);
  io::write_attribute(f, "sampling", sampling_name(campaign.sampling));
  io::write_attribute(f, "series", series == Series::record ? "record" : "full_rate");
  io::write_attribute(f, "record_rate_hz", campaign.record.timeseries_rate_hz);
  io::write_attribute(f, "stream_key",
                      "Philox4x64-10 keyed (seed, run index, source, instance); sources: 1 dispersion_sampling, "
                      "2 gyro_noise, 3 accel_noise, 4 gyro_bias_instability, 5 accel_bias_instability, "
                      "6 gyro_rate_random_walk, 7 accel_rate_random_walk, 8 gyro_turn_on, 9 accel_turn_on, "
                      "10 gnss_pseudorange, 11 gnss_doppler, 12 receiver_clock, 13 wind (turbulence), 14 vibration, "
                      "15 egi_errors, 16 filter_init; instance 0 = EGI, 1 = radar");
  io::write_attribute(f, "status", "running");
  io::write_attribute(f, "runs_committed", std::uint64_t{0});
  io::write_attribute(f, "checkpoint_slot", std::int64_t{-1});
  impl->keep_limit = series == Series::full_rate
                         ? std::numeric_limits<std::uint64_t>::max()
                         : std::min<std::uint64_t>(campaign.runs, static_cast<std::uint64_t>(
                                                                      std::max<std::int64_t>(0, campaign.record.full_timeseries_runs)));
  impl->build(false);
  impl->create_slots();
  f.flush();
  return std::unique_ptr<ResultsWriter>(new ResultsWriter(std::move(impl)));
}

std::unique_ptr<ResultsWriter> ResultsWriter::resume(const std::filesystem::path& path, const Campaign& campaign) {
  auto impl = std::make_unique<Impl>();
  BusyTimer timer(impl->busy);
  impl->path = path.string();
  impl->campaign = &campaign;
  impl->file = io::File::open_read_write(path);
  io::File& f = impl->file;
  const auto refuse = [&](const std::string& why) { throw ConfigError("--resume", impl->path, why); };
  if (!io::has_attribute(f, "format") || io::read_attribute_string(f, "format") != kFormat) {
    refuse("not a navmc results file");
  }
  if (io::read_attribute_string(f, "series") != "record") refuse("a rerun file cannot be resumed");
  if (io::read_attribute_string(f, "campaign_toml") != campaign.text ||
      io::read_attribute_string(f, "campaign_overrides") != join_lines(campaign.overrides)) {
    refuse("the file was written from a different campaign text or --set/--runs/--seed overrides");
  }
  impl->keep_limit = std::min<std::uint64_t>(
      campaign.runs, static_cast<std::uint64_t>(std::max<std::int64_t>(0, campaign.record.full_timeseries_runs)));
  impl->build(true);
  const std::int64_t slot = io::read_attribute_int64(f, "checkpoint_slot");
  const std::uint64_t K = io::read_attribute_uint64(f, "runs_committed");
  if (slot >= 0) {
    const io::Group g = io::Group::open(f, "checkpoint/slot" + std::to_string(slot));
    if (io::read_attribute_uint64(g, "runs_committed") != K) refuse("its checkpoint slot does not match runs_committed");
    impl->restore_state(io::read_dataset<double>(g, "doubles").data, io::read_dataset<std::int64_t>(g, "integers").data);
  } else if (K != 0) {
    refuse("runs_committed is set but no checkpoint slot is");
  }
  impl->slot = static_cast<int>(slot);
  impl->next = impl->committed = K;
  for (ColumnBase* c : impl->run_cols) {
    if (c->rows() < K) refuse("a per-run dataset has fewer rows than runs_committed");
    c->truncate(K);
  }
  for (ColumnBase* c : impl->series_cols) {
    if (c->rows() < impl->kept) refuse("a time-series dataset has fewer rows than the checkpoint");
    c->truncate(impl->kept);
  }
  if (io::exists(f, "stats")) io::remove(f, "stats");
  io::write_attribute(f, "status", "running");
  f.flush();
  return std::unique_ptr<ResultsWriter>(new ResultsWriter(std::move(impl)));
}

std::uint64_t ResultsWriter::next_run() const { return impl_->next; }
std::uint64_t ResultsWriter::committed() const { return impl_->committed; }
bool ResultsWriter::complete() const { return impl_->next >= impl_->campaign->runs; }
RunCounts ResultsWriter::counts() const { return impl_->counts; }
double ResultsWriter::busy_seconds() const { return impl_->busy; }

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
  if (m.series == Series::record && r.run != m.next) {
    throw std::logic_error("ResultsWriter::add: run " + std::to_string(r.run) + " out of order (expected " +
                           std::to_string(m.next) + ")");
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
  const bool keep = m.kept < m.keep_limit && (m.series == Series::full_rate || r.run < m.keep_limit);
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
  ++m.next;
}

void ResultsWriter::checkpoint() {
  BusyTimer timer(impl_->busy);
  impl_->write_checkpoint();
}

void ResultsWriter::finish() {
  Impl& m = *impl_;
  if (m.finished) return;
  BusyTimer timer(m.busy);
  m.write_checkpoint();
  m.write_stats();
  const char* status = m.series == Series::full_rate ? "rerun" : (m.next >= m.campaign->runs ? "complete" : "interrupted");
  io::write_attribute(m.file, "status", status);
  m.file.flush();
  m.cols.reset();
  m.file.close();
  m.finished = true;
}

}  // namespace navmc::engine
