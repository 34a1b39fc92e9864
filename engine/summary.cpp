#include "engine/summary.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "analysis/consistency.hpp"
#include "engine/io/hdf5.hpp"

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
  const auto lo = io::read_dataset<double>(g, "lo").data;
  const auto hi = io::read_dataset<double>(g, "hi").data;
  s.lo = lo.empty() ? kNaN : lo.back();
  s.hi = hi.empty() ? kNaN : hi.back();
  return s;
}

}  // namespace

ResultsSummary summarize_results(const std::filesystem::path& path) {
  const io::File f = io::File::open_read_only(path);
  ResultsSummary s;
  s.file = path.string();
  s.campaign = io::read_attribute_string(f, "campaign_name");
  s.status = io::read_attribute_string(f, "status");
  s.seed = io::read_attribute_uint64(f, "seed");
  s.runs_requested = io::read_attribute_uint64(f, "runs_requested");
  // Complete and interrupted files end on a checkpoint; a killed one is trusted up to it.
  const std::size_t n = io::read_attribute_uint64(f, "runs_committed");
  s.runs_in_file = n;
  const auto status = rows<std::uint8_t>(f, "runs/status", n);
  const auto index = rows<std::uint64_t>(f, "runs/index", n);
  const auto reason = rows<std::string>(f, "runs/reason", n);
  std::vector<char> ok(status.size(), 0);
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
  const auto ok_only = [&](std::vector<double> v) {
    std::vector<double> out;
    for (std::size_t i = 0; i < v.size() && i < ok.size(); ++i) {
      if (ok[i]) out.push_back(v[i]);
    }
    return out;
  };
  const auto words = [](const std::string& text) {
    std::vector<std::string> out;
    std::size_t i = 0;
    while (i < text.size()) {
      const std::size_t j = std::min(text.find(' ', i), text.size());
      if (j > i) out.push_back(text.substr(i, j - i));
      i = j + 1;
    }
    return out;
  };
  for (const std::string& name : words(io::read_attribute_string(io::Group::open(f, "layout"), "filters"))) {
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
      const auto rms = ok_only(rows<double>(f, r + "rms/" + bs.block, n));
      bs.rms_median = quantile(rms, 0.5);
      bs.rms_mean = mean(rms);
      bs.rms_p95 = quantile(rms, 0.95);
      bs.final_median = quantile(ok_only(rows<double>(f, r + "final/" + bs.block, n)), 0.5);
      bs.max_median = quantile(ok_only(rows<double>(f, r + "max/" + bs.block, n)), 0.5);
      fs.blocks.push_back(bs);
    }
    fs.nees_mean_median = quantile(ok_only(rows<double>(f, r + "nees_mean", n)), 0.5);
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
        for (std::size_t i = 0; i < ok.size(); ++i) {
          if (!ok[i]) continue;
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
    const std::string st = "stats/" + name;
    fs.has_stats = io::exists(f, st + "/anees");
    if (fs.has_stats) {
      fs.anees = chi2(f, st + "/anees", "anees");
      for (const std::string& b : block_names) fs.anees_block.push_back(chi2(f, st + "/anees_block/" + b, b));
      for (const std::string& t : io::read_dataset<std::string>(f, lay + "measurement_type").data) {
        fs.anis.push_back(chi2(f, st + "/anis/" + t, t));
      }
    }
    s.filters.push_back(std::move(fs));
  }
  return s;
}

}  // namespace navmc::engine
