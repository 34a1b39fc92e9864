#include "engine/summary.hpp"

#include "engine/results.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "analysis/consistency.hpp"
#include "core/error.hpp"
#include "engine/groups.hpp"
#include "engine/io/hdf5.hpp"
#include "nav/error_state.hpp"

namespace navmc::engine {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The q-quantile (linear interpolation between order statistics) of the finite values.
double quantile(std::vector<double> v, double q) {
  std::erase_if(v, [](double x) { return !std::isfinite(x); });
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(pos));
  const double f = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1.0 - f) + v[i + 1] * f : v[i];
}

double mean(const std::vector<double>& v) {
  analysis::CompensatedSum s;
  std::size_t n = 0;
  for (double x : v) {
    if (std::isfinite(x)) {
      s.add(x);
      ++n;
    }
  }
  return n ? s.value() / static_cast<double>(n) : kNaN;
}

template <io::Element T>
std::vector<T> rows(const io::File& f, const std::string& path, std::size_t n) {
  const io::Dataset ds = io::Dataset::open(f, path);
  const std::size_t have = ds.dims().empty() ? 0 : ds.dims()[0];
  return io::read_rows<T>(ds, 0, std::min(n, have)).data;
}

Chi2Summary chi2(const io::File& f, const std::string& path, const std::string& name) {
  const io::Group g = io::Group::open(f, path);
  Chi2Summary s;
  s.name = name;
  s.dof = io::read_attribute_int64(g, "dof");
  s.time_average = io::read_attribute_double(g, "time_average");
  s.fraction_inside = io::read_attribute_double(g, "fraction_inside");
  s.epochs = io::read_attribute_int64(g, "epochs_with_data");
  const auto avg = io::read_dataset<double>(g, "average").data;
  const auto lo = io::read_dataset<double>(g, "lo").data;
  const auto hi = io::read_dataset<double>(g, "hi").data;
  // One value per epoch in each (the results fuzzer's finding: a shorter bound was read past its end).
  for (const auto& [which, v] : {std::pair{"lo", &lo}, std::pair{"hi", &hi}}) {
    if (v->size() != avg.size()) {
      throw DataFileError(f.file_name(), 0,
                          path + "/" + which + " has " + std::to_string(v->size()) + " epochs, " + path + "/average has " +
                              std::to_string(avg.size()) + ": the file is damaged");
    }
  }
  s.lo = kNaN;
  s.hi = kNaN;
  std::int64_t above = 0, below = 0, with_data = 0;
  for (std::size_t k = 0; k < avg.size(); ++k) {
    if (!std::isfinite(avg[k]) || !std::isfinite(lo[k]) || !std::isfinite(hi[k])) continue;
    ++with_data;
    above += avg[k] > hi[k];
    below += avg[k] < lo[k];
    s.lo = lo[k];  // the last epoch with data
    s.hi = hi[k];
  }
  s.fraction_above = with_data ? static_cast<double>(above) / static_cast<double>(with_data) : kNaN;
  s.fraction_below = with_data ? static_cast<double>(below) / static_cast<double>(with_data) : kNaN;
  s.verdict = chi2_verdict(s.fraction_inside, s.fraction_above, s.fraction_below, s.epochs);
  return s;
}

std::vector<std::string> words(const std::string& text) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < text.size()) {
    const std::size_t j = std::min(text.find(' ', i), text.size());
    if (j > i) out.push_back(text.substr(i, j - i));
    i = j + 1;
  }
  return out;
}

/// The summary of one filter over the runs `select` marks (ok runs of the set summarized),
/// with the χ² statistics under `stats` ("" for none: a post-hoc group).
FilterSummary filter_summary(const io::File& f, const std::string& name, std::size_t n, const std::vector<char>& select,
                             const std::string& stats, std::uint64_t lost) {
  const auto only = [&](const std::vector<double>& v) {
    std::vector<double> out;
    for (std::size_t i = 0; i < v.size() && i < select.size(); ++i) {
      if (select[i]) out.push_back(v[i]);
    }
    return out;
  };
  const std::string lay = "layout/" + name + "/";
  const std::vector<std::string> block_names = io::read_dataset<std::string>(f, lay + "block").data;
  const std::vector<std::string> block_units = io::read_dataset<std::string>(f, lay + "block_unit").data;
  FilterSummary fs;
  fs.name = name;
  fs.states = io::read_attribute_int64(io::Group::open(f, "layout/" + name), "states");
  const std::string r = "runs/" + name + "/";
  for (std::size_t b = 0; b < block_names.size(); ++b) {
    BlockSummary bs;
    bs.block = block_names[b];
    bs.units = block_units.at(b);
    const auto rms = only(rows<double>(f, r + "rms/" + bs.block, n));
    bs.rms_median = quantile(rms, 0.5);
    bs.rms_mean = mean(rms);
    bs.rms_p95 = quantile(rms, 0.95);
    bs.final_median = quantile(only(rows<double>(f, r + "final/" + bs.block, n)), 0.5);
    bs.max_median = quantile(only(rows<double>(f, r + "max/" + bs.block, n)), 0.5);
    fs.blocks.push_back(bs);
  }
  fs.nees_mean_median = quantile(only(rows<double>(f, r + "nees_mean", n)), 0.5);
  const std::string pos = block_names.empty() ? std::string() : block_names.front();
  if (io::exists(f, r + "rms_prior/" + pos)) {
    fs.has_prior = true;
    fs.rms_prior_pos_median = quantile(only(rows<double>(f, r + "rms_prior/" + pos, n)), 0.5);
    fs.nees_prior_mean_median = quantile(only(rows<double>(f, r + "nees_prior_mean", n)), 0.5);
  }
  for (int k = 0; io::exists(f, r + "outage/" + std::to_string(k)); ++k) {
    const std::string o = r + "outage/" + std::to_string(k) + "/";
    OutageSummary os;
    os.index = k;
    os.units = block_units.empty() ? std::string() : block_units.front();
    const auto fin = only(rows<double>(f, o + "final/" + pos, n));
    os.final_pos_median = quantile(fin, 0.5);
    os.final_pos_p95 = quantile(fin, 0.95);
    std::vector<double> sq;
    for (double x : fin) sq.push_back(x * x);
    os.final_pos_rms = std::sqrt(mean(sq));
    os.max_pos_median = quantile(only(rows<double>(f, o + "max/" + pos, n)), 0.5);
    os.nees_end_mean = mean(only(rows<double>(f, o + "nees_end", n)));
    fs.outages.push_back(os);
  }
  const std::vector<std::string> converging =
      io::exists(f, r + "convergence") ? io::child_names(io::Group::open(f, r + "convergence"))
                                       : std::vector<std::string>{};
  for (const std::string& st : block_names) {
    if (std::find(converging.begin(), converging.end(), st) == converging.end()) continue;
    const std::string c = r + "convergence/" + st + "/";
    const io::Dataset cov_ds = io::Dataset::open(f, c + "by_covariance_s");
    const std::size_t axes = cov_ds.dims().size() > 1 ? cov_ds.dims()[1] : 1;
    const auto cov_s = rows<double>(f, c + "by_covariance_s", n);
    const auto err_s = rows<double>(f, c + "by_error_s", n);
    for (std::size_t a = 0; a < axes; ++a) {
      ConvergenceSummary cs;
      cs.state = st;
      cs.axis = static_cast<int>(a);
      std::vector<double> tc, te;
      for (std::size_t i = 0; i < select.size() && axes * i + a < cov_s.size(); ++i) {
        if (!select[i]) continue;
        tc.push_back(cov_s[axes * i + a]);
        te.push_back(err_s[axes * i + a]);
      }
      const auto fraction = [](const std::vector<double>& v) {
        if (v.empty()) return kNaN;
        return static_cast<double>(std::count_if(v.begin(), v.end(), [](double x) { return std::isfinite(x); })) /
               static_cast<double>(v.size());
      };
      cs.fraction_by_covariance = fraction(tc);
      cs.median_by_covariance_s = quantile(tc, 0.5);
      cs.fraction_by_error = fraction(te);
      cs.median_by_error_s = quantile(te, 0.5);
      fs.convergence.push_back(cs);
    }
  }
  if (const std::string a = r + "convergence/att/"; io::exists(f, r + "convergence/att")) {
    AlignmentSummary& al = fs.alignment;
    al.has = true;
    al.lost = lost;
    const auto by_err = rows<std::uint8_t>(f, a + "converged_by_error", n);
    const auto by_cov = rows<std::uint8_t>(f, a + "converged_by_covariance", n);
    const auto err_s = rows<double>(f, a + "by_error_s", n);
    std::array<std::vector<double>, 3> te;
    for (std::size_t i = 0; i < select.size() && 3 * i + 2 < by_err.size(); ++i) {
      if (!select[i]) continue;
      bool aligned = true;
      for (std::size_t x = 0; x < 3; ++x) aligned = aligned && by_err[3 * i + x] && by_cov[3 * i + x];
      (aligned ? al.aligned : al.not_aligned) += 1;
      for (std::size_t x = 0; x < 3 && aligned; ++x) te[x].push_back(err_s[3 * i + x]);
    }
    for (std::size_t x = 0; x < 3; ++x) al.median_by_error_s[x] = quantile(te[x], 0.5);
    if (io::exists(f, lay + "attitude_at_s")) {
      const std::vector<double> times = io::read_dataset<double>(f, lay + "attitude_at_s").data;
      const auto e = rows<double>(f, r + "attitude_at/error", n);
      const auto sg = rows<double>(f, r + "attitude_at/sigma", n);
      const std::size_t A = times.size();
      for (std::size_t k = 0; k < A; ++k) {
        AlignmentSummary::At at;
        at.t_s = times[k];
        for (std::size_t x = 0; x < 3; ++x) {
          std::vector<double> mag, sq, sig;
          for (std::size_t i = 0; i < select.size() && 3 * (A * i + k) + x < e.size(); ++i) {
            if (!select[i]) continue;
            const double v = e[3 * (A * i + k) + x];
            mag.push_back(std::abs(v));
            sq.push_back(v * v);
            sig.push_back(sg[3 * (A * i + k) + x]);
          }
          at.rms[x] = std::sqrt(mean(sq));
          at.p95[x] = quantile(mag, 0.95);
          at.sigma_median[x] = quantile(sig, 0.5);
        }
        al.at.push_back(at);
      }
    }
  }
  fs.has_stats = !stats.empty() && io::exists(f, stats + "/anees");
  if (fs.has_stats) {
    fs.anees = chi2(f, stats + "/anees", "anees");
    fs.has_inertial = fs.states > nav::kNumStates && io::exists(f, stats + "/anees_inertial");
    if (fs.has_inertial) fs.anees_inertial = chi2(f, stats + "/anees_inertial", "anees_inertial");
    for (const std::string& b : block_names) {
      fs.anees_block.push_back(chi2(f, stats + "/anees_block/" + b, b));
      if (fs.anees_block.back().verdict != "consistent" && fs.anees_block.back().verdict != "no data") {
        fs.inconsistent_blocks.push_back(b + " " + fs.anees_block.back().verdict);
      }
    }
    for (const std::string& t : io::read_dataset<std::string>(f, lay + "measurement_type").data) {
      fs.anis.push_back(chi2(f, stats + "/anis/" + t, t));
    }
  }
  return fs;
}

/// The groups of `/runs/params/<target>` (component `c`) drawn: distinct values (≤ 12), else 4
/// equal-count bins of the values. Returns the group of each run and the labels.
std::pair<std::vector<std::size_t>, std::vector<std::string>> post_hoc_groups(const io::File& f, const std::string& target,
                                                                           int c, std::size_t n) {
  const std::string path = "runs/params/" + target;
  const io::Dataset ds = io::Dataset::open(f, path);
  std::vector<std::size_t> group;
  std::vector<std::string> labels;
  if (ds.element_kind() == io::ElementKind::string) {
    const std::vector<std::string> v = rows<std::string>(f, path, n);
    std::vector<std::string> distinct = v;
    std::sort(distinct.begin(), distinct.end());
    distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
    for (const std::string& x : v) {
      group.push_back(static_cast<std::size_t>(std::lower_bound(distinct.begin(), distinct.end(), x) - distinct.begin()));
    }
    return {group, distinct};
  }
  std::vector<double> v;
  if (ds.dims().size() > 1) {
    const std::size_t k = ds.dims()[1];
    if (c < 0 || static_cast<std::size_t>(c) >= k) {
      throw ConfigError("--by", target, "is a vector of " + std::to_string(k) + " components: group by one, e.g. " +
                                            target + "[0]");
    }
    const std::vector<double> all = rows<double>(f, path, n);
    for (std::size_t i = 0; i * k + static_cast<std::size_t>(c) < all.size(); ++i) v.push_back(all[i * k + static_cast<std::size_t>(c)]);
  } else if (ds.element_kind() == io::ElementKind::signed_integer) {
    for (std::int64_t x : rows<std::int64_t>(f, path, n)) v.push_back(static_cast<double>(x));
  } else {
    v = rows<double>(f, path, n);
  }
  std::vector<double> distinct = v;
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  char buf[64];
  if (distinct.size() <= 12) {
    for (double x : distinct) {
      std::snprintf(buf, sizeof buf, "%.6g", x);
      labels.push_back(buf);
    }
    for (double x : v) {
      group.push_back(static_cast<std::size_t>(std::lower_bound(distinct.begin(), distinct.end(), x) - distinct.begin()));
    }
    return {group, labels};
  }
  std::vector<double> edges;
  for (int k = 1; k < 4; ++k) edges.push_back(quantile(v, k / 4.0));
  for (std::size_t k = 0; k <= edges.size(); ++k) {
    std::snprintf(buf, sizeof buf, "[%s, %s)", k == 0 ? "-inf" : std::to_string(edges[k - 1]).c_str(),
                  k == edges.size() ? "inf" : std::to_string(edges[k]).c_str());
    labels.push_back(buf);
  }
  for (double x : v) group.push_back(static_cast<std::size_t>(std::upper_bound(edges.begin(), edges.end(), x) - edges.begin()));
  return {group, labels};
}

}  // namespace

std::string chi2_verdict(double inside, double above, double below, std::int64_t epochs) {
  if (epochs <= 0 || !std::isfinite(inside)) return "no data";
  if (above > 0.5) return "optimistic";
  if (below > 0.5) return "pessimistic";
  if (inside >= 0.8) return "consistent";
  return "marginal";
}

ResultsSummary summarize_results(const std::filesystem::path& path, const std::string& by) {
  // A results file, or a campaign's committed segments (running, or killed) seen as one.
  const io::File f = open_results_view(path);
  ResultsSummary s;
  s.file = path.string();
  s.campaign = io::read_attribute_string(f, "campaign_name");
  s.status = io::read_attribute_string(f, "status");
  s.seed = io::read_attribute_uint64(f, "seed");
  s.runs_requested = io::read_attribute_uint64(f, "runs_requested");
  const std::size_t n = io::read_attribute_uint64(f, "runs_committed");
  s.runs_in_file = n;
  const auto status = rows<std::uint8_t>(f, "runs/status", n);
  const auto index = rows<std::uint64_t>(f, "runs/index", n);
  const auto reason = rows<std::string>(f, "runs/reason", n);
  std::vector<char> ok(status.size(), 0);  // the ok runs: the set the pooled summary is over
  for (std::size_t i = 0; i < status.size(); ++i) {
    if (status[i] == 0) {
      ++s.ok;
      ok[i] = 1;
    } else {
      (status[i] == 1 ? s.diverged : s.failed) += 1;
      if (s.first_failures.size() < 5) s.first_failures.emplace_back(index[i], reason[i]);
    }
  }
  s.run_wall_mean_s = mean(rows<double>(f, "timing/wall_time_s", n));
  const std::vector<double> egi_rms =
      io::exists(f, "runs/egi_output/pos_rms_m") ? rows<double>(f, "runs/egi_output/pos_rms_m", n) : std::vector<double>{};
  const auto median_of = [&](const std::vector<char>& sel) {
    std::vector<double> v;
    for (std::size_t i = 0; i < egi_rms.size() && i < sel.size(); ++i) {
      if (sel[i]) v.push_back(egi_rms[i]);
    }
    return quantile(v, 0.5);
  };
  if (io::exists(f, "runs/gnss/fixes")) {
    s.has_gnss = true;
    for (std::int64_t x : rows<std::int64_t>(f, "runs/gnss/fixes", n)) s.gnss_fixes += x;
    for (std::int64_t x : rows<std::int64_t>(f, "runs/gnss/outages", n)) s.gnss_outages += x;
    s.gnss_mean_satellites = mean(rows<double>(f, "runs/gnss/mean_satellites", n));
    s.gnss_mean_pdop = mean(rows<double>(f, "runs/gnss/mean_pdop", n));
  }
  if (io::exists(f, "runs/flight/max_lateral_miss_m")) {
    s.has_flight = true;
    const auto worst = [](const std::vector<double>& v) {
      double w = std::numeric_limits<double>::quiet_NaN();
      for (double x : v) {
        if (std::isfinite(x)) w = std::isnan(w) ? x : std::max(w, x);
      }
      return w;
    };
    s.flight_max_lateral_miss_m = worst(rows<double>(f, "runs/flight/max_lateral_miss_m", n));
    s.flight_max_vertical_miss_m = worst(rows<double>(f, "runs/flight/max_vertical_miss_m", n));
    for (std::uint8_t x : rows<std::uint8_t>(f, "runs/flight/route_complete", n)) s.flight_routes_complete += x;
    for (std::int64_t x : rows<std::int64_t>(f, "runs/flight/saturated_steps", n)) s.flight_runs_saturated += x > 0;
  }
  s.egi_output_pos_rms_median = median_of(ok);
  const std::vector<std::string> filter_names =
      words(io::read_attribute_string(io::Group::open(f, "layout"), "filters"));
  for (const std::string& name : filter_names) s.filters.push_back(filter_summary(f, name, n, ok, "stats/" + name, s.diverged + s.failed));

  // Groups: the declared groupings (or the one asked for), then a post-hoc one.
  const std::vector<std::string> declared =
      io::exists(f, "groups") ? io::child_names(io::Group::open(f, "groups")) : std::vector<std::string>{};
  std::vector<std::string> wanted = declared;
  if (!by.empty()) wanted = {by};
  for (const std::string& name : wanted) {
    GroupingSummary gs;
    gs.name = name;
    std::vector<std::size_t> group;
    std::vector<std::string> labels;
    const bool is_declared = std::find(declared.begin(), declared.end(), name) != declared.end();
    if (is_declared) {
      const io::Group g = io::Group::open(f, "groups/" + name);
      gs.target = io::read_attribute_string(g, "target");
      gs.method = io::read_attribute_string(g, "method");
      labels = io::read_dataset<std::string>(g, "label").data;
      for (std::int64_t k : rows<std::int64_t>(f, "runs/group/" + name, n)) group.push_back(static_cast<std::size_t>(k));
    } else {
      const auto [target, component] = split_component(name);
      if (!io::exists(f, "runs/params/" + target)) {
        std::string known;
        if (io::exists(f, "runs/params")) {
          for (const std::string& p : io::child_names(io::Group::open(f, "runs/params"))) known += (known.empty() ? "" : ", ") + p;
        }
        throw ConfigError("--by", name,
                          "is neither a grouping of this file nor a dispersed target (dispersed: " +
                              (known.empty() ? std::string("none") : known) + ")");
      }
      gs.target = target;
      gs.method = "post_hoc";
      gs.post_hoc = true;
      std::tie(group, labels) = post_hoc_groups(f, target, component, n);
    }
    for (std::size_t k = 0; k < labels.size(); ++k) {
      GroupSummary g;
      g.label = labels[k];
      std::vector<char> sel(status.size(), 0);
      for (std::size_t i = 0; i < status.size() && i < group.size(); ++i) {
        if (group[i] != k) continue;
        if (status[i] == 0) {
          ++g.ok;
          sel[i] = 1;
        } else {
          (status[i] == 1 ? g.diverged : g.failed) += 1;
        }
      }
      g.egi_output_pos_rms_median = median_of(sel);
      const std::string stats = is_declared ? "groups/" + name + "/" + std::to_string(k) + "/" : std::string();
      for (const std::string& fname : filter_names) {
        g.filters.push_back(
            filter_summary(f, fname, n, sel, stats.empty() ? std::string() : stats + fname, g.diverged + g.failed));
      }
      gs.groups.push_back(std::move(g));
    }
    s.groupings.push_back(std::move(gs));
  }
  return s;
}

}  // namespace navmc::engine
