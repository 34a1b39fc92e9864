/// @file sensitivity.cpp
/// Rank correlation, Kruskal–Wallis and the binned first-order index (sensitivity.hpp).

#include "analysis/sensitivity.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/normal.hpp>

#include "analysis/consistency.hpp"
#include "core/random.hpp"

namespace navmc::analysis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// Fieller, Hartley & Pearson (1957): var atanh(ρ_Spearman) ≈ 1.06 / (n − 3) for |ρ| ≲ 0.8.
constexpr double kSpearmanZVarianceFactor = 1.06;

void require_paired(std::size_t nx, std::size_t ny, const char* what) {
  if (nx != ny) {
    throw std::invalid_argument(std::string(what) + ": x has " + std::to_string(nx) + " values, y " +
                                std::to_string(ny) + " (must be paired)");
  }
}

void require_finite(std::span<const double> v, const char* what) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      throw std::invalid_argument(std::string(what) + ": value " + std::to_string(i) + " is not finite");
    }
  }
}

void require_confidence(double c, const char* what) {
  if (!(c > 0.0 && c < 1.0)) throw std::invalid_argument(std::string(what) + ": confidence must be in (0, 1)");
}

/// z_{(1+c)/2}: the two-sided standard normal quantile of confidence c.
double two_sided_z(double confidence) {
  return boost::math::quantile(boost::math::normal_distribution<double>(), 0.5 * (1.0 + confidence));
}

/// Pearson's correlation (compensated sums of centred products); NaN if either is constant.
double pearson(std::span<const double> x, std::span<const double> y) {
  const std::size_t n = x.size();
  CompensatedSum sx, sy;
  for (std::size_t i = 0; i < n; ++i) {
    sx.add(x[i]);
    sy.add(y[i]);
  }
  const double mx = sx.value() / static_cast<double>(n), my = sy.value() / static_cast<double>(n);
  CompensatedSum sxy, sxx, syy;
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = x[i] - mx, dy = y[i] - my;
    sxy.add(dx * dy);
    sxx.add(dx * dx);
    syy.add(dy * dy);
  }
  if (!(sxx.value() > 0.0) || !(syy.value() > 0.0)) return kNaN;
  return std::clamp(sxy.value() / std::sqrt(sxx.value() * syy.value()), -1.0, 1.0);
}

/// The correlation ratio of y over `bin` (0 … bins − 1) using the runs `take` (indices into
/// y, repeats allowed): bias-adjusted (ε²), or as the plug-in SS_between / SS_total (η²).
struct BinnedRatio {
  double adjusted = kNaN, plug_in = kNaN;
};

BinnedRatio binned_ratio(std::span<const double> y, std::span<const std::size_t> bin, std::size_t bins,
                         std::span<const std::size_t> take) {
  std::vector<double> sum(bins, 0.0), sum_sq(bins, 0.0);
  std::vector<std::size_t> count(bins, 0);
  double total = 0.0;
  for (std::size_t i : take) total += y[i];
  const double mean = total / static_cast<double>(take.size());
  // Deviations from the overall mean keep the sums of squares well conditioned.
  for (std::size_t i : take) {
    const double d = y[i] - mean;
    sum[bin[i]] += d;
    sum_sq[bin[i]] += d * d;
    ++count[bin[i]];
  }
  double ss_total = 0.0, ss_between = 0.0;
  std::size_t occupied = 0;
  for (std::size_t b = 0; b < bins; ++b) {
    ss_total += sum_sq[b];
    if (count[b] == 0) continue;
    ++occupied;
    ss_between += sum[b] * sum[b] / static_cast<double>(count[b]);
  }
  const auto n = static_cast<double>(take.size());
  if (!(ss_total > 0.0) || take.size() <= occupied) return {};
  const double ss_within = std::max(0.0, ss_total - ss_between);
  return {1.0 - (ss_within / (n - static_cast<double>(occupied))) / (ss_total / (n - 1.0)),
          std::min(1.0, ss_between / ss_total)};
}

/// The q-quantile of sorted values (linear interpolation between order statistics).
double sorted_quantile(const std::vector<double>& v, double q) {
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(pos));
  const double f = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1.0 - f) + v[i + 1] * f : v[i];
}

}  // namespace

std::vector<double> average_ranks(std::span<const double> x) {
  const std::size_t n = x.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return x[a] < x[b]; });
  std::vector<double> rank(n);
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i + 1;
    while (j < n && x[order[j]] == x[order[i]]) ++j;
    const double r = 0.5 * static_cast<double>(i + 1 + j);  // mean of ranks i+1 … j
    for (std::size_t k = i; k < j; ++k) rank[order[k]] = r;
    i = j;
  }
  return rank;
}

CorrelationEstimate spearman(std::span<const double> x, std::span<const double> y, double confidence) {
  require_paired(x.size(), y.size(), "spearman");
  require_finite(x, "spearman x");
  require_finite(y, "spearman y");
  require_confidence(confidence, "spearman");
  CorrelationEstimate e;
  e.n = x.size();
  e.rho = e.lo = e.hi = kNaN;
  if (e.n < 2) return e;
  const std::vector<double> rx = average_ranks(x), ry = average_ranks(y);
  e.rho = pearson(rx, ry);
  if (std::isnan(e.rho) || e.n < 4) return e;
  const double half = two_sided_z(confidence) * std::sqrt(kSpearmanZVarianceFactor / static_cast<double>(e.n - 3));
  const double z = std::atanh(std::clamp(e.rho, -1.0 + 1e-16, 1.0 - 1e-16));
  e.lo = std::tanh(z - half);
  e.hi = std::tanh(z + half);
  return e;
}

GroupEffect kruskal_wallis(std::span<const std::size_t> group, std::span<const double> y) {
  require_paired(group.size(), y.size(), "kruskal_wallis");
  require_finite(y, "kruskal_wallis y");
  GroupEffect g;
  g.n = y.size();
  g.h = g.p_value = g.eta_squared = kNaN;
  if (g.n == 0) return g;
  const std::vector<double> r = average_ranks(y);
  const std::size_t labels = *std::max_element(group.begin(), group.end()) + 1;
  std::vector<double> rank_sum(labels, 0.0);
  std::vector<std::size_t> count(labels, 0);
  for (std::size_t i = 0; i < g.n; ++i) {
    rank_sum[group[i]] += r[i];
    ++count[group[i]];
  }
  const auto n = static_cast<double>(g.n);
  double s = 0.0;
  for (std::size_t k = 0; k < labels; ++k) {
    if (count[k] == 0) continue;
    ++g.groups;
    s += rank_sum[k] * rank_sum[k] / static_cast<double>(count[k]);
  }
  // Tie correction 1 − Σ (t³ − t) / (n³ − n), over the runs of equal y.
  std::vector<double> sorted(y.begin(), y.end());
  std::sort(sorted.begin(), sorted.end());
  double ties = 0.0;
  for (std::size_t i = 0; i < sorted.size();) {
    std::size_t j = i + 1;
    while (j < sorted.size() && sorted[j] == sorted[i]) ++j;
    const auto t = static_cast<double>(j - i);
    ties += t * t * t - t;
    i = j;
  }
  const double correction = 1.0 - ties / (n * n * n - n);
  if (g.groups < 2 || !(correction > 0.0) || g.n <= g.groups) return g;
  g.h = (12.0 / (n * (n + 1.0)) * s - 3.0 * (n + 1.0)) / correction;
  g.h = std::max(g.h, 0.0);  // rounding of an exactly null effect
  const auto k = static_cast<double>(g.groups);
  g.p_value = boost::math::cdf(boost::math::complement(boost::math::chi_squared_distribution<double>(k - 1.0), g.h));
  g.eta_squared = (g.h - k + 1.0) / (n - k);
  return g;
}

FirstOrderIndex first_order_index(std::span<const double> x, std::span<const double> y,
                                  const FirstOrderOptions& options) {
  require_paired(x.size(), y.size(), "first_order_index");
  require_finite(x, "first_order_index x");
  require_finite(y, "first_order_index y");
  require_confidence(options.confidence, "first_order_index");
  FirstOrderIndex out;
  out.n = x.size();
  out.s = out.lo = out.hi = kNaN;
  out.bins = options.bins ? options.bins
                          : std::clamp<std::size_t>(static_cast<std::size_t>(std::sqrt(static_cast<double>(out.n))), 2, 50);
  if (out.n <= out.bins) return out;
  // Bin of each run by its (average) rank: equal counts, tied x in one bin.
  const std::vector<double> rank = average_ranks(x);
  std::vector<std::size_t> bin(out.n);
  for (std::size_t i = 0; i < out.n; ++i) {
    const double b = std::floor((rank[i] - 0.5) * static_cast<double>(out.bins) / static_cast<double>(out.n));
    bin[i] = std::min(out.bins - 1, static_cast<std::size_t>(std::max(0.0, b)));
  }
  std::vector<std::size_t> all(out.n);
  std::iota(all.begin(), all.end(), std::size_t{0});
  const BinnedRatio whole = binned_ratio(y, bin, out.bins, all);
  out.s = whole.adjusted;
  if (std::isnan(out.s) || options.resamples == 0) return out;

  RandomStream rng(StreamKey{options.seed, options.stream, StreamSource::dispersion_sampling, 0});
  std::vector<double> boot;
  boot.reserve(options.resamples);
  std::vector<std::size_t> take(out.n);
  for (std::size_t r = 0; r < options.resamples; ++r) {
    for (std::size_t& t : take) {
      t = std::min(out.n - 1, static_cast<std::size_t>(rng.uniform() * static_cast<double>(out.n)));
    }
    const double s = binned_ratio(y, bin, out.bins, take).adjusted;
    if (std::isfinite(s)) boot.push_back(s);
  }
  if (boot.size() < 2) return out;
  std::sort(boot.begin(), boot.end());
  // The basic interval: S* − θ_boot stands for S − θ, where θ_boot, the index of the
  // resampled population (the sample itself), is its plug-in ratio η², not the adjusted S
  // (reflecting about S would shift the interval down by the adjustment, ~ (bins − 1)/n).
  const double tail = 0.5 * (1.0 - options.confidence);
  out.lo = out.s - (sorted_quantile(boot, 1.0 - tail) - whole.plug_in);
  out.hi = out.s - (sorted_quantile(boot, tail) - whole.plug_in);
  return out;
}

}  // namespace navmc::analysis
