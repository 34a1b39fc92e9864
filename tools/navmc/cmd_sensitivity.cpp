// navmc sensitivity: which dispersions drive each per-run metric of a results file. For each
// (metric, dispersion component), over the runs that ended ok: Spearman's ρ of the metric
// against the deviation from nominal (sample − nominal) and against its magnitude, with
// their confidence intervals; for a preset (choice) dispersion the Kruskal–Wallis effect
// across its options; for a Latin-hypercube campaign the first-order index S_i with a
// seeded bootstrap interval. The statistics are analysis/sensitivity.hpp's.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "analysis/sensitivity.hpp"
#include "commands.hpp"
#include "core/error.hpp"
#include "engine/toml_reader.hpp"
#include "results_input.hpp"

namespace navmc::cli {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// One dispersion component as an input of the analysis.
struct Input {
  std::string label;         ///< the target as written, with "[k]" for a vec3 component
  bool choice = false;       ///< a preset target: `group` and `options` hold it
  std::vector<double> dev;   ///< numeric: sample − nominal per run (NaN: no nominal in the file)
  std::vector<double> raw;   ///< numeric: the sample per run
  bool has_nominal = false;
  std::vector<std::size_t> group;    ///< choice: the option index of each run
  std::vector<std::string> options;  ///< choice: the options that occur, in first-seen order
};

std::vector<Input> read_inputs(const io::File& f, std::size_t runs) {
  std::vector<Input> out;
  if (!io::exists(f, "/runs/params")) return out;
  for (const std::string& path : io::dataset_paths(f, "/runs/params")) {
    const std::string target = path.substr(std::string("/runs/params/").size());
    const io::Dataset ds = io::Dataset::open(f, path);
    const bool has_nominal = io::has_attribute(ds, "nominal");
    switch (ds.element_kind()) {
      case io::ElementKind::string: {
        Input in;
        in.label = target;
        in.choice = true;
        for (const std::string& v : io::read_rows<std::string>(ds, 0, runs).data) {
          auto it = std::find(in.options.begin(), in.options.end(), v);
          if (it == in.options.end()) it = in.options.insert(in.options.end(), v);
          in.group.push_back(static_cast<std::size_t>(it - in.options.begin()));
        }
        out.push_back(std::move(in));
        break;
      }
      case io::ElementKind::signed_integer: {  // an epoch [ns]
        Input in;
        in.label = target;
        in.has_nominal = has_nominal;
        const std::int64_t nominal = has_nominal ? io::read_attribute_int64(ds, "nominal") : 0;
        for (std::int64_t v : io::read_rows<std::int64_t>(ds, 0, runs).data) {
          in.raw.push_back(static_cast<double>(v));
          in.dev.push_back(has_nominal ? static_cast<double>(v - nominal) : kNaN);
        }
        out.push_back(std::move(in));
        break;
      }
      case io::ElementKind::floating: {
        std::size_t width = 0;
        const std::vector<double> v = read_numeric_column(f, "params/" + target, runs, &width);
        const std::vector<double> nominal = has_nominal ? io::read_attribute_doubles(ds, "nominal") : std::vector<double>{};
        if (has_nominal && nominal.size() != width) {
          throw DataFileError(f.file_name(), 0, path + ": attribute nominal has " + std::to_string(nominal.size()) +
                                                    " values for " + std::to_string(width) + " components");
        }
        for (std::size_t k = 0; k < width; ++k) {
          Input in;
          in.label = target + (width > 1 ? "[" + std::to_string(k) + "]" : "");
          in.has_nominal = has_nominal;
          for (std::size_t r = 0; r < runs; ++r) {
            in.raw.push_back(v[r * width + k]);
            in.dev.push_back(has_nominal ? v[r * width + k] - nominal[k] : kNaN);
          }
          out.push_back(std::move(in));
        }
        break;
      }
      default: throw DataFileError(f.file_name(), 0, path + ": not a number, an epoch or a preset");
    }
  }
  return out;
}

/// The default metrics: every per-run numeric dataset of shape (R) under /runs/<filter>, for
/// the filters /layout lists.
std::vector<std::string> default_metrics(const io::File& f) {
  std::vector<std::string> out;
  if (!io::exists(f, "/layout") || !io::has_attribute(io::Group::open(f, "/layout"), "filters")) return out;
  std::istringstream filters(io::read_attribute_string(io::Group::open(f, "/layout"), "filters"));
  for (std::string flt; filters >> flt;) {
    if (!io::exists(f, "/runs/" + flt)) continue;
    for (const std::string& p : io::dataset_paths(f, "/runs/" + flt)) {
      const io::Dataset ds = io::Dataset::open(f, p);
      const io::ElementKind k = ds.element_kind();
      if (ds.dims().size() == 1 && (k == io::ElementKind::floating || k == io::ElementKind::signed_integer)) {
        out.push_back(p.substr(6));
      }
    }
  }
  return out;
}

struct Metric {
  std::string name, units;
  std::vector<double> y;
};

/// `name` below /runs, with an optional "[k]" for a component of a vector dataset.
Metric read_metric(const io::File& f, const std::string& name, std::size_t runs) {
  Metric m;
  m.name = name;
  std::string path = name;
  std::size_t component = 0;
  bool has_component = false;
  if (const auto open = name.rfind('['); open != std::string::npos && name.back() == ']') {
    path = name.substr(0, open);
    try {
      component = std::stoul(name.substr(open + 1, name.size() - open - 2));
    } catch (const std::exception&) {
      throw ConfigError("--metric", name, "the component in [] must be a number");
    }
    has_component = true;
  }
  if (!io::exists(f, "/runs/" + path)) {
    std::vector<std::string> known;
    for (const RunColumn& c : run_columns(f, runs)) known.push_back(c.name);
    const std::string hint = engine::did_you_mean(path, known);
    throw ConfigError("--metric", name, "no such dataset under /runs" + (hint.empty() ? "" : " (" + hint + ")"));
  }
  std::size_t width = 1;
  const std::vector<double> v = read_numeric_column(f, path, runs, &width);
  if (width > 1 && !has_component) {
    throw ConfigError("--metric", name, "has " + std::to_string(width) + " components: name one, e.g. " + path + "[0]");
  }
  if (component >= width) throw ConfigError("--metric", name, "has " + std::to_string(width) + " component(s)");
  for (std::size_t r = 0; r < runs; ++r) m.y.push_back(v[r * width + component]);
  const io::Dataset ds = io::Dataset::open(f, "/runs/" + path);
  if (io::has_attribute(ds, "units")) m.units = io::read_attribute_string(ds, "units");
  return m;
}

enum class RankBy { rho, abs, si };

struct Row {
  const Input* in = nullptr;
  analysis::CorrelationEstimate rho, rho_abs;  // numeric inputs
  std::optional<analysis::FirstOrderIndex> si;  // numeric inputs, Latin hypercube campaigns
  analysis::GroupEffect kw;                     // choice inputs
  double key = 0.0;                             // the ranking's |effect| (NaN last)
};

struct Options {
  std::string results;
  std::vector<std::string> metrics;
  bool json = false;
  double confidence = 0.95;
  std::size_t resamples = 1000;
  std::string rank_by = "rho";
};

struct MetricResult {
  Metric metric;
  std::size_t n = 0;  ///< ok runs with a finite metric
  std::vector<Row> rows;
};

MetricResult analyse(const Metric& m, const std::vector<Input>& inputs, const std::vector<char>& ok, bool lhs,
                     const Options& o, std::uint64_t seed, std::uint64_t metric_index, RankBy rank_by) {
  MetricResult res;
  res.metric = m;
  for (std::size_t r = 0; r < m.y.size(); ++r) res.n += ok[r] && std::isfinite(m.y[r]);
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const Input& in = inputs[i];
    Row row;
    row.in = &in;
    std::vector<double> y, x, ax;
    std::vector<std::size_t> g;
    for (std::size_t r = 0; r < m.y.size(); ++r) {
      if (!ok[r] || !std::isfinite(m.y[r])) continue;
      if (in.choice) {
        g.push_back(in.group[r]);
      } else {
        if (!std::isfinite(in.raw[r])) continue;
        x.push_back(in.has_nominal ? in.dev[r] : in.raw[r]);  // ρ is the same for either: a shift
        ax.push_back(std::abs(in.dev[r]));
      }
      y.push_back(m.y[r]);
    }
    if (in.choice) {
      row.kw = analysis::kruskal_wallis(g, y);
      row.key = std::sqrt(std::max(0.0, row.kw.eta_squared));  // on the scale of |ρ|
    } else {
      row.rho = analysis::spearman(x, y, o.confidence);
      if (in.has_nominal) {
        row.rho_abs = analysis::spearman(ax, y, o.confidence);
      } else {
        row.rho_abs.rho = row.rho_abs.lo = row.rho_abs.hi = kNaN;  // |d| needs the nominal
      }
      if (lhs) {
        analysis::FirstOrderOptions fo;
        fo.resamples = o.resamples;
        fo.confidence = o.confidence;
        fo.seed = seed;
        fo.stream = metric_index * inputs.size() + i;  // one bootstrap stream per (metric, input)
        if (x.size() > 2) row.si = analysis::first_order_index(x, y, fo);
      }
      row.key = rank_by == RankBy::rho   ? std::abs(row.rho.rho)
                : rank_by == RankBy::abs ? std::abs(row.rho_abs.rho)
                                         : (row.si ? row.si->s : kNaN);
    }
    if (rank_by == RankBy::si && in.choice) row.key = kNaN;  // no S_i for a preset: listed last
    res.rows.push_back(row);
  }
  std::stable_sort(res.rows.begin(), res.rows.end(), [](const Row& a, const Row& b) {
    if (std::isnan(a.key) != std::isnan(b.key)) return !std::isnan(a.key);
    return a.key > b.key;
  });
  return res;
}

std::string num(double v, const char* f = "%+.3f") {
  if (!std::isfinite(v)) return "-";
  char buf[40];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string interval(double lo, double hi, bool mark, const char* f = "%+.3f") {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return "";
  return "[" + num(lo, f) + ", " + num(hi, f) + "]" + (mark ? " *" : "");
}

std::string text_report(const std::string& file, const std::string& sampling, std::size_t runs, std::size_t ok,
                        const std::vector<MetricResult>& results, const Options& o, bool lhs) {
  std::ostringstream s;
  const int pct = static_cast<int>(std::lround(100.0 * o.confidence));
  s << "sensitivity of " << file << " (" << sampling << ", " << ok << " of " << runs << " runs ok)\n";
  s << "rho: Spearman's rank correlation of the metric with the deviation from nominal (d = sample - nominal), "
       "and with |d|; "
    << pct << " % intervals (Fisher z, var 1.06/(n-3))";
  if (lhs) s << "; S_i: first-order index (correlation ratio over quantile bins), " << pct << " % bootstrap interval";
  s << "; presets: Kruskal-Wallis eta^2_H and p; * = the interval excludes 0 (p < " << num(1.0 - o.confidence, "%.2g")
    << "); ranked by " << (o.rank_by == "rho" ? "|rho(d)|" : o.rank_by == "abs" ? "|rho(|d|)|" : "S_i") << "\n";
  for (const MetricResult& r : results) {
    s << "\n" << r.metric.name << (r.metric.units.empty() ? "" : " [" + r.metric.units + "]") << "  (n = " << r.n
      << ")\n";
    char line[400];
    std::snprintf(line, sizeof line, "  %3s  %-44s %7s  %-20s %7s  %-20s", "#", "dispersion", "rho(d)", "interval",
                  "rho(|d|)", "interval");
    s << line << (lhs ? "     S_i  interval" : "") << "\n";
    for (std::size_t k = 0; k < r.rows.size(); ++k) {
      const Row& row = r.rows[k];
      if (row.in->choice) {
        std::snprintf(line, sizeof line, "  %3zu  %-44s preset, %zu options: eta^2_H %s, H %s, p %s%s\n", k + 1,
                      row.in->label.c_str(), row.kw.groups, num(row.kw.eta_squared, "%.3f").c_str(),
                      num(row.kw.h, "%.3g").c_str(), num(row.kw.p_value, "%.3g").c_str(),
                      row.kw.p_value < 1.0 - o.confidence ? " *" : "");
        s << line;
        continue;
      }
      std::snprintf(line, sizeof line, "  %3zu  %-44s %7s  %-20s %7s  %-20s", k + 1, row.in->label.c_str(),
                    num(row.rho.rho).c_str(), interval(row.rho.lo, row.rho.hi, row.rho.excludes_zero()).c_str(),
                    num(row.rho_abs.rho).c_str(),
                    interval(row.rho_abs.lo, row.rho_abs.hi, row.rho_abs.excludes_zero()).c_str());
      s << line;
      if (row.si) {
        s << "  " << std::string(6 - std::min<std::size_t>(6, num(row.si->s, "%.3f").size()), ' ')
          << num(row.si->s, "%.3f") << "  " << interval(row.si->lo, row.si->hi, row.si->excludes_zero(), "%.3f");
      }
      s << "\n";
    }
    if (r.rows.empty()) s << "  (no dispersions in this campaign)\n";
  }
  return s.str();
}

std::string json_interval(double v, double lo, double hi, bool excludes) {
  return "{\"value\": " + json_number(v) + ", \"lo\": " + json_number(lo) + ", \"hi\": " + json_number(hi) +
         ", \"excludes_zero\": " + (excludes ? "true" : "false") + "}";
}

std::string json_report(const std::string& file, const std::string& sampling, std::size_t runs, std::size_t ok,
                        const std::vector<MetricResult>& results, const Options& o) {
  std::ostringstream s;
  s << "{\"file\": " << json_string(file) << ", \"sampling\": " << json_string(sampling) << ", \"runs\": " << runs
    << ", \"runs_ok\": " << ok << ", \"confidence\": " << json_number(o.confidence)
    << ", \"rank_by\": " << json_string(o.rank_by) << ", \"metrics\": [";
  for (std::size_t m = 0; m < results.size(); ++m) {
    const MetricResult& r = results[m];
    s << (m ? ", " : "") << "{\"metric\": " << json_string(r.metric.name) << ", \"units\": " << json_string(r.metric.units)
      << ", \"n\": " << r.n << ", \"dispersions\": [";
    for (std::size_t k = 0; k < r.rows.size(); ++k) {
      const Row& row = r.rows[k];
      s << (k ? ", " : "") << "{\"dispersion\": " << json_string(row.in->label);
      if (row.in->choice) {
        s << ", \"kind\": \"preset\", \"kruskal_wallis\": {\"h\": " << json_number(row.kw.h)
          << ", \"p_value\": " << json_number(row.kw.p_value) << ", \"eta_squared\": " << json_number(row.kw.eta_squared)
          << ", \"groups\": " << row.kw.groups << ", \"n\": " << row.kw.n << "}";
      } else {
        s << ", \"kind\": \"number\", \"n\": " << row.rho.n
          << ", \"rho\": " << json_interval(row.rho.rho, row.rho.lo, row.rho.hi, row.rho.excludes_zero())
          << ", \"rho_abs\": "
          << json_interval(row.rho_abs.rho, row.rho_abs.lo, row.rho_abs.hi, row.rho_abs.excludes_zero());
        if (row.si) {
          s << ", \"s_i\": " << json_interval(row.si->s, row.si->lo, row.si->hi, row.si->excludes_zero())
            << ", \"s_i_bins\": " << row.si->bins;
        }
      }
      s << "}";
    }
    s << "]}";
  }
  s << "]}\n";
  return s.str();
}

int do_sensitivity(const Options& o) {
  const io::File f = open_results_file(o.results);
  const std::size_t runs = committed_runs(f);
  const std::string sampling = io::has_attribute(f, "sampling") ? io::read_attribute_string(f, "sampling") : "";
  const bool lhs = sampling == "latin_hypercube";
  const std::uint64_t seed = io::has_attribute(f, "seed") ? io::read_attribute_uint64(f, "seed") : 0;
  const RankBy rank_by = o.rank_by == "abs" ? RankBy::abs : o.rank_by == "si" ? RankBy::si : RankBy::rho;
  if (rank_by == RankBy::si && !lhs) {
    throw ConfigError("--rank-by", "si", "S_i is estimated for latin_hypercube campaigns only (this one is " + sampling + ")");
  }

  const std::vector<double> status = read_numeric_column(f, "status", runs);
  std::vector<char> ok(runs);
  std::size_t n_ok = 0;
  for (std::size_t r = 0; r < runs; ++r) n_ok += ok[r] = status[r] == 0;
  const std::vector<Input> inputs = read_inputs(f, runs);
  const std::vector<std::string> names = o.metrics.empty() ? default_metrics(f) : o.metrics;

  std::vector<MetricResult> results;
  for (std::size_t m = 0; m < names.size(); ++m) {
    results.push_back(analyse(read_metric(f, names[m], runs), inputs, ok, lhs, o, seed, m, rank_by));
  }
  std::cout << (o.json ? json_report(o.results, sampling, runs, n_ok, results, o)
                       : text_report(o.results, sampling, runs, n_ok, results, o, lhs));
  return 0;
}

}  // namespace

void register_sensitivity(CLI::App& app, std::vector<Command>& commands) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("sensitivity", "Rank a results file's dispersions by their effect on each per-run metric");
  cmd->add_option("results", o->results, "Results file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--metric", o->metrics,
                  "A per-run dataset below /runs, e.g. radar/rms/pos or radar/convergence/s_a/by_error_s[0] "
                  "(repeatable; default: every scalar metric of every filter)");
  cmd->add_option("--confidence", o->confidence, "Two-sided confidence of the intervals (default 0.95)")
      ->check(CLI::Range(0.5, 0.999));
  cmd->add_option("--resamples", o->resamples, "Bootstrap resamples of the S_i interval (default 1000)")
      ->check(CLI::Range(std::size_t{0}, std::size_t{100000}));
  cmd->add_option("--rank-by", o->rank_by, "rho (|rho(d)|, default), abs (|rho(|d|)|) or si (S_i, Latin hypercube)")
      ->check(CLI::IsMember({"rho", "abs", "si"}));
  cmd->add_flag("--json", o->json, "Machine-readable output");
  commands.push_back({cmd, [o] { return do_sensitivity(*o); }});
}

}  // namespace navmc::cli
