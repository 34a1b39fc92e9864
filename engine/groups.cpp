#include "engine/groups.hpp"

#include <algorithm>
#include <functional>
#include <cstdio>
#include <stdexcept>
#include <type_traits>
#include <variant>

#include "core/error.hpp"

namespace navmc::engine {
namespace {

constexpr const char* kKey = "analysis.group_by";

/// A value as a group label: the shortest text that round-trips at 6 significant digits.
std::string value_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

/// The B − 1 inner equal-probability edges of a continuous distribution (file units).
std::vector<double> quantile_edges(const Distribution& d, int bins) {
  std::vector<double> edges;
  for (int k = 1; k < bins; ++k) edges.push_back(d.quantile(static_cast<double>(k) / bins));
  return edges;
}

std::string bin_label(const std::vector<double>& edges, std::size_t k, const std::string& unit) {
  const std::string lo = k == 0 ? "-inf" : value_text(edges[k - 1]);
  const std::string hi = k == edges.size() ? "inf" : value_text(edges[k]);
  return "[" + lo + ", " + hi + ")" + (unit.empty() || unit == "1" ? "" : " " + unit);
}

std::string time_bin_label(const std::vector<double>& edges, std::size_t k) {
  const auto at = [&](std::size_t i) { return format_epoch_utc(static_cast<std::int64_t>(edges[i])); };
  return "[" + (k == 0 ? std::string("start") : at(k - 1)) + ", " + (k == edges.size() ? std::string("end") : at(k)) + ")";
}

Grouping cell_grouping(const Campaign& c) {
  if (c.sampling != SamplingMethod::grid) {
    throw ConfigError(kKey, "\"cell\"", "groups by grid combination: the campaign's sampling must be \"grid\"");
  }
  Grouping g;
  g.name = "cell";
  g.method = Grouping::Method::cell;
  // Every combination, labelled with the values the grid sampler gives its first run.
  const DispersionSampler sampler = make_sampler(c);
  const auto repeats = static_cast<std::uint64_t>(c.grid_repeats);
  for (std::uint64_t n = 0; n < sampler.grid_combinations(); ++n) {
    std::string label;
    for (const SampledValue& v : sampler.sample(n * repeats)) {
      const std::size_t dot = v.target.rfind('.');
      label += (label.empty() ? "" : ", ") + v.target.substr(dot == std::string::npos ? 0 : dot + 1) + " = " +
               (v.label.empty() ? value_text(v.values.at(0)) : v.label);
    }
    g.labels.push_back(label.empty() ? "all runs" : label);
  }
  return g;
}

}  // namespace

const char* Grouping::method_name() const {
  switch (method) {
    case Method::choice: return "choice";
    case Method::grid_values: return "grid_values";
    case Method::quantile_bins: return "quantile_bins";
    case Method::cell: return "cell";
  }
  return "unknown";
}

std::pair<std::string, int> split_component(const std::string& entry) {
  const std::size_t open = entry.rfind('[');
  if (open == std::string::npos || entry.back() != ']' || open + 2 > entry.size() - 1) return {entry, -1};
  const std::string digits = entry.substr(open + 1, entry.size() - open - 2);
  if (digits.empty() || !std::all_of(digits.begin(), digits.end(), [](char ch) { return ch >= '0' && ch <= '9'; })) {
    return {entry, -1};
  }
  return {entry.substr(0, open), std::stoi(digits)};
}

std::size_t Grouping::group_of(const std::vector<SampledValue>& sample, std::uint64_t run, int grid_repeats) const {
  if (method == Method::cell) return static_cast<std::size_t>(run / static_cast<std::uint64_t>(grid_repeats));
  const SampledValue& v = sample.at(dispersion);
  switch (method) {
    case Method::choice: return static_cast<std::size_t>(v.values.at(0));
    case Method::grid_values: {
      const double x = v.values.at(static_cast<std::size_t>(component));
      const auto it = std::find(edges.begin(), edges.end(), x);
      if (it == edges.end()) throw std::logic_error("Grouping::group_of: " + name + ": value not in the grid");
      return static_cast<std::size_t>(it - edges.begin());
    }
    case Method::quantile_bins: {
      const double x = time ? static_cast<double>(v.time_ns) : v.values.at(static_cast<std::size_t>(component));
      return static_cast<std::size_t>(std::upper_bound(edges.begin(), edges.end(), x) - edges.begin());
    }
    case Method::cell: break;
  }
  return 0;
}

std::vector<Grouping> make_groupings(const Campaign& c) {
  std::vector<std::string> entries = c.analysis.group_by;
  if (entries.empty() && c.sampling == SamplingMethod::grid && !c.dispersions.empty()) entries = {"cell"};
  std::vector<Grouping> out;
  for (const std::string& entry : entries) {
    for (const Grouping& g : out) {
      if (g.name == entry) throw ConfigError(kKey, "\"" + entry + "\"", "is listed twice");
    }
    if (entry == "cell") {
      out.push_back(cell_grouping(c));
      continue;
    }
    // (named, not a structured binding: the lambda below captures `target`, which clang < 16 refuses)
    const std::pair<std::string, int> split = split_component(entry);
    const std::string& target = split.first;
    const int component = split.second;
    const auto it = std::find_if(c.dispersions.begin(), c.dispersions.end(),
                                 [&](const Dispersion& d) { return d.target == target; });
    if (it == c.dispersions.end()) {
      std::string dispersed;
      for (const Dispersion& d : c.dispersions) dispersed += (dispersed.empty() ? "" : ", ") + d.target;
      throw ConfigError(kKey, "\"" + entry + "\"",
                        "is not a dispersed target of this campaign (dispersed: " +
                            (dispersed.empty() ? std::string("none") : dispersed) + "; or \"cell\" for a grid)");
    }
    const Dispersion& d = *it;
    if (d.components > 1 && component < 0) {
      throw ConfigError(kKey, "\"" + entry + "\"",
                        "is a vector of " + std::to_string(d.components) + " components: group by one, e.g. \"" +
                            target + "[0]\"");
    }
    if (component >= d.components || (d.components == 1 && component > 0)) {
      throw ConfigError(kKey, "\"" + entry + "\"",
                        "has no component " + std::to_string(component) + " (it has " + std::to_string(d.components) + ")");
    }
    Grouping g;
    g.name = entry;
    g.target = target;
    g.dispersion = static_cast<std::size_t>(it - c.dispersions.begin());
    g.component = std::max(component, 0);
    const TargetInfo* info = find_target(target);
    g.unit = info ? info->units : "";
    const Distribution& dist = d.component(g.component);
    std::visit(
        [&](const auto& k) {
          using K = std::decay_t<decltype(k)>;
          if constexpr (std::is_same_v<K, Choice>) {
            g.method = Grouping::Method::choice;
            g.labels = k.options;
          } else if constexpr (std::is_same_v<K, GridValues>) {
            g.method = Grouping::Method::grid_values;
            g.edges = k.values;
            for (double v : k.values) g.labels.push_back(value_text(v) + (g.unit.empty() || g.unit == "1" ? "" : " " + g.unit));
          } else if constexpr (std::is_same_v<K, Fixed>) {
            throw ConfigError(kKey, "\"" + entry + "\"", "is a fixed value: it makes one group only");
          } else {
            g.method = Grouping::Method::quantile_bins;
            g.time = std::is_same_v<K, UniformTime>;
            g.edges = quantile_edges(dist, c.analysis.group_bins);
            if (std::adjacent_find(g.edges.begin(), g.edges.end(), std::greater_equal<>()) != g.edges.end()) {
              throw ConfigError(kKey, "\"" + entry + "\"", "has no spread: its quantile bins coincide");
            }
            for (std::size_t k2 = 0; k2 <= g.edges.size(); ++k2) {
              g.labels.push_back(g.time ? time_bin_label(g.edges, k2) : bin_label(g.edges, k2, g.unit));
            }
          }
        },
        dist.kind);
    if (g.method == Grouping::Method::grid_values) {
      std::vector<double> sorted = g.edges;
      std::sort(sorted.begin(), sorted.end());
      if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) {
        throw ConfigError(kKey, "\"" + entry + "\"", "lists a grid value twice: its groups would not be distinct");
      }
    }
    out.push_back(std::move(g));
  }
  return out;
}

}  // namespace navmc::engine
