/// @file allan.cpp
/// Overlapping Allan deviation and IEEE Std 952 coefficient fits (see allan.hpp).

#include "analysis/allan.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "core/error.hpp"

namespace navmc::analysis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// One cumulative point θ_k as the unevaluated sum hi + lo (double-double).
struct Cumulative {
  double hi = 0.0;
  double lo = 0.0;
};

std::string indexed(const char* name, std::size_t i) {
  return std::string(name) + "[" + std::to_string(i) + "]";
}

void validate_increments(std::span<const double> increments, double dt_s) {
  require(std::isfinite(dt_s) && dt_s > 0.0, "dt_s", dt_s, "must be finite and positive");
  require(increments.size() >= 3, "increments.size()", increments.size(),
          "needs at least 3 samples (cluster size m = 1 with two overlapping terms)");
  for (std::size_t k = 0; k < increments.size(); ++k) {
    require(std::isfinite(increments[k]), indexed("increments", k), increments[k],
            "must be finite");
  }
}

/// Neumaier-compensated mean of the increments.
double compensated_mean(std::span<const double> x) {
  double sum = 0.0;
  double comp = 0.0;
  for (const double v : x) {
    const double t = sum + v;
    comp += (std::abs(sum) >= std::abs(v)) ? (sum - t) + v : (v - t) + sum;
    sum = t;
  }
  return (sum + comp) / static_cast<double>(x.size());
}

/// θ_0 … θ_N of Eq. (1) for the increments with their mean removed, each as hi + lo: hi is
/// the running double sum and lo collects the exact rounding error of every addition
/// (Knuth's TwoSum), so θ_k is carried to ~2⁻¹⁰⁶ relative.
std::vector<Cumulative> cumulative_points(std::span<const double> x) {
  const double mean = compensated_mean(x);
  std::vector<Cumulative> theta(x.size() + 1);
  double hi = 0.0;
  double lo = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double y = x[i] - mean;
    const double s = hi + y;
    const double bp = s - hi;
    lo += (hi - (s - bp)) + (y - bp);
    hi = s;
    theta[i + 1] = {hi, lo};
  }
  return theta;
}

/// Σ_{k=0}^{N−2m} (θ_{k+2m} − 2θ_{k+m} + θ_k)², Eq. (1). The squares are summed in four
/// interleaved partial sums per block of 1024 terms (all terms are ≥ 0, so the block error is
/// ≤ 256·2⁻⁵³ relative) and the block totals are added with Neumaier compensation.
double sum_of_squared_second_differences(const std::vector<Cumulative>& theta, std::int64_t m) {
  const std::size_t n = theta.size() - 1;
  const auto um = static_cast<std::size_t>(m);
  const std::size_t terms = n - 2 * um + 1;
  const Cumulative* a = theta.data();
  const Cumulative* b = theta.data() + um;
  const Cumulative* c = theta.data() + 2 * um;
  auto second_difference_sq = [&](std::size_t k) {
    const double d_hi = (c[k].hi - b[k].hi) - (b[k].hi - a[k].hi);
    const double d_lo = (c[k].lo - b[k].lo) - (b[k].lo - a[k].lo);
    const double d = d_hi + d_lo;
    return d * d;
  };
  constexpr std::size_t kBlock = 1024;
  double total = 0.0;
  double comp = 0.0;
  for (std::size_t start = 0; start < terms; start += kBlock) {
    const std::size_t end = std::min(terms, start + kBlock);
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
    std::size_t k = start;
    for (; k + 4 <= end; k += 4) {
      s0 += second_difference_sq(k);
      s1 += second_difference_sq(k + 1);
      s2 += second_difference_sq(k + 2);
      s3 += second_difference_sq(k + 3);
    }
    for (; k < end; ++k) s0 += second_difference_sq(k);
    const double block = (s0 + s1) + (s2 + s3);
    const double t = total + block;
    comp += (total >= block) ? (total - t) + block : (block - t) + total;
    total = t;
  }
  return total + comp;
}

std::int64_t max_cluster_size(std::int64_t num_samples) { return (num_samples - 1) / 2; }

/// The run [begin, end) of consecutive points whose local slope is within
/// options.slope_tolerance of `slope`, with at least options.min_region_points points and the
/// largest total weight; {0, 0} if there is none.
std::pair<std::size_t, std::size_t> best_slope_run(const std::vector<double>& weight,
                                                   const std::vector<double>& local_slope,
                                                   double slope, const AllanFitOptions& options) {
  const std::size_t u = weight.size();
  auto qualifies = [&](std::size_t i) {
    return std::isfinite(local_slope[i]) &&
           std::abs(local_slope[i] - slope) <= options.slope_tolerance;
  };
  std::size_t best_begin = 0;
  std::size_t best_end = 0;
  double best_weight = 0.0;
  std::size_t j = 0;
  while (j < u) {
    if (!qualifies(j)) {
      ++j;
      continue;
    }
    const std::size_t begin = j;
    double w = 0.0;
    while (j < u && qualifies(j)) w += weight[j++];
    if (static_cast<int>(j - begin) >= options.min_region_points && w > best_weight) {
      best_begin = begin;
      best_end = j;
      best_weight = w;
    }
  }
  return {best_begin, best_end};
}

/// Weighted fixed-slope fit over the run [begin, end) of points.
/// Returns the coefficient C of ln σ = ln C + slope·ln τ − offset (offset = slope·ln τ_ref,
/// so that C is σ at τ_ref) and fills `region`.
double fit_slope_region(const std::vector<double>& ln_tau, const std::vector<double>& ln_adev,
                        const std::vector<double>& weight,
                        std::pair<std::size_t, std::size_t> run, double slope, double ln_tau_ref,
                        SlopeRegion& region) {
  const auto [best_begin, best_end] = run;
  region = SlopeRegion{};
  if (best_end == best_begin) return kNaN;

  // ln C = Σ w (ln σ − slope·(ln τ − ln τ_ref)) / Σ w
  double sw = 0.0;
  double swy = 0.0;
  for (std::size_t i = best_begin; i < best_end; ++i) {
    sw += weight[i];
    swy += weight[i] * (ln_adev[i] - slope * (ln_tau[i] - ln_tau_ref));
  }
  const double ln_c = swy / sw;
  double swr2 = 0.0;
  for (std::size_t i = best_begin; i < best_end; ++i) {
    const double r = ln_adev[i] - (ln_c + slope * (ln_tau[i] - ln_tau_ref));
    swr2 += weight[i] * r * r;
  }
  region.found = true;
  region.tau_min_s = std::exp(ln_tau[best_begin]);
  region.tau_max_s = std::exp(ln_tau[best_end - 1]);
  region.points = static_cast<int>(best_end - best_begin);
  region.rms_log_residual = std::sqrt(swr2 / sw);
  return std::exp(ln_c);
}

void validate_curve(const AllanCurve& curve) {
  require(std::isfinite(curve.dt_s) && curve.dt_s > 0.0, "curve.dt_s", curve.dt_s,
          "must be finite and positive");
  require(curve.num_samples >= 3, "curve.num_samples", curve.num_samples, "must be at least 3");
  const std::size_t n = curve.cluster_size.size();
  require(curve.tau_s.size() == n && curve.adev.size() == n && curve.clusters.size() == n,
          "curve.tau_s.size()", curve.tau_s.size(),
          "tau_s, adev, clusters and cluster_size must have the same length");
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t m = curve.cluster_size[i];
    require(m >= 1 && m <= max_cluster_size(curve.num_samples) &&
                (i == 0 || m > curve.cluster_size[i - 1]),
            indexed("curve.cluster_size", i), m,
            "must be strictly increasing within [1, (num_samples - 1)/2]");
    require(std::isfinite(curve.adev[i]) && curve.adev[i] >= 0.0, indexed("curve.adev", i),
            curve.adev[i], "must be finite and non-negative");
  }
}

}  // namespace

std::vector<std::int64_t> log_spaced_cluster_sizes(std::int64_t num_samples, int points_per_decade) {
  require(num_samples >= 3, "num_samples", num_samples,
          "needs at least 3 samples (cluster size m = 1 with two overlapping terms)");
  require(points_per_decade >= 1 && points_per_decade <= 1000, "points_per_decade",
          points_per_decade, "must be in [1, 1000]");
  const std::int64_t m_max = max_cluster_size(num_samples);
  std::vector<std::int64_t> sizes;
  for (int j = 0;; ++j) {
    const double v = std::pow(10.0, static_cast<double>(j) / points_per_decade);
    if (v > static_cast<double>(m_max) + 0.5) break;
    const auto m = static_cast<std::int64_t>(std::llround(v));
    if (m > m_max) break;
    if (sizes.empty() || m > sizes.back()) sizes.push_back(m);
  }
  if (sizes.back() < m_max) sizes.push_back(m_max);
  return sizes;
}

AllanCurve overlapping_adev(std::span<const double> increments, double dt_s, int points_per_decade) {
  validate_increments(increments, dt_s);
  const std::vector<std::int64_t> sizes =
      log_spaced_cluster_sizes(static_cast<std::int64_t>(increments.size()), points_per_decade);
  return overlapping_adev_at(increments, dt_s, sizes);
}

AllanCurve overlapping_adev_at(std::span<const double> increments, double dt_s,
                               std::span<const std::int64_t> cluster_sizes) {
  validate_increments(increments, dt_s);
  const auto n = static_cast<std::int64_t>(increments.size());
  const std::int64_t m_max = max_cluster_size(n);
  for (std::size_t i = 0; i < cluster_sizes.size(); ++i) {
    const std::int64_t m = cluster_sizes[i];
    require(m >= 1 && m <= m_max && (i == 0 || m > cluster_sizes[i - 1]),
            indexed("cluster_sizes", i), m,
            "must be strictly increasing within [1, (increments.size() - 1)/2]");
  }

  const std::vector<Cumulative> theta = cumulative_points(increments);
  AllanCurve curve;
  curve.dt_s = dt_s;
  curve.num_samples = n;
  curve.cluster_size.assign(cluster_sizes.begin(), cluster_sizes.end());
  curve.tau_s.reserve(cluster_sizes.size());
  curve.adev.reserve(cluster_sizes.size());
  curve.clusters.reserve(cluster_sizes.size());
  for (const std::int64_t m : cluster_sizes) {
    const double tau_s = static_cast<double>(m) * dt_s;
    const std::int64_t terms = n - 2 * m + 1;
    const double avar = sum_of_squared_second_differences(theta, m) /
                        (2.0 * tau_s * tau_s * static_cast<double>(terms));
    curve.tau_s.push_back(tau_s);
    curve.adev.push_back(std::sqrt(avar));
    curve.clusters.push_back(terms);
  }
  return curve;
}

double overlapping_avar_edf(AllanNoise noise, std::int64_t num_samples, std::int64_t m) {
  require(num_samples >= 4, "num_samples", num_samples, "must be at least 4");
  require(m >= 1 && m <= max_cluster_size(num_samples), "m", m,
          "must be within [1, (num_samples - 1)/2]");
  const double p = static_cast<double>(num_samples) + 1.0;  // cumulative (phase) points
  const double md = static_cast<double>(m);
  switch (noise) {
    case AllanNoise::white_rate:
      return (3.0 * (p - 1.0) / (2.0 * md) - 2.0 * (p - 2.0) / p) * (4.0 * md * md) /
             (4.0 * md * md + 5.0);
    case AllanNoise::flicker_rate:
      if (m == 1) return 2.0 * (p - 2.0) * (p - 2.0) / (2.3 * p - 4.9);
      return 5.0 * p * p / (4.0 * md * (p + 3.0 * md));
    case AllanNoise::random_walk_rate:
      return (p - 2.0) / (md * (p - 3.0) * (p - 3.0)) *
             ((p - 1.0) * (p - 1.0) - 3.0 * md * (p - 1.0) + 4.0 * md * md);
  }
  return kNaN;
}

void AllanFitOptions::validate() const {
  require(std::isfinite(slope_tolerance) && slope_tolerance > 0.0 && slope_tolerance < 0.25,
          "slope_tolerance", slope_tolerance,
          "must be in (0, 0.25) so the -1/2, 0 and +1/2 slope windows do not overlap");
  require(min_independent_clusters >= 2, "min_independent_clusters", min_independent_clusters,
          "must be at least 2");
  require(slope_half_window_points >= 1, "slope_half_window_points", slope_half_window_points,
          "must be at least 1");
  require(min_region_points >= 1, "min_region_points", min_region_points, "must be at least 1");
}

AllanFit fit_allan_coefficients(const AllanCurve& curve, const AllanFitOptions& options) {
  options.validate();
  validate_curve(curve);

  // Usable points and their log coordinates.
  std::vector<double> ln_tau, ln_adev, weight, tau, adev;
  for (std::size_t i = 0; i < curve.cluster_size.size(); ++i) {
    if (curve.independent_clusters(i) < options.min_independent_clusters) continue;
    if (!(curve.adev[i] > 0.0)) continue;
    tau.push_back(curve.tau_s[i]);
    adev.push_back(curve.adev[i]);
    ln_tau.push_back(std::log(curve.tau_s[i]));
    ln_adev.push_back(std::log(curve.adev[i]));
    weight.push_back(static_cast<double>(curve.clusters[i]) /
                     static_cast<double>(curve.cluster_size[i]));
  }
  const std::size_t u = ln_tau.size();
  AllanFit fit;
  fit.usable_points = static_cast<int>(u);
  if (u == 0) return fit;

  // Local log-log slopes: unweighted least squares over a window of usable neighbours.
  std::vector<double> local_slope(u, kNaN);
  const auto h = static_cast<std::size_t>(options.slope_half_window_points);
  for (std::size_t j = 0; j < u; ++j) {
    const std::size_t lo = j >= h ? j - h : 0;
    const std::size_t hi = std::min(u - 1, j + h);
    const std::size_t count = hi - lo + 1;
    if (count < 3) continue;
    double mx = 0.0, my = 0.0;
    for (std::size_t i = lo; i <= hi; ++i) {
      mx += ln_tau[i];
      my += ln_adev[i];
    }
    mx /= static_cast<double>(count);
    my /= static_cast<double>(count);
    double sxx = 0.0, sxy = 0.0;
    for (std::size_t i = lo; i <= hi; ++i) {
      sxx += (ln_tau[i] - mx) * (ln_tau[i] - mx);
      sxy += (ln_tau[i] - mx) * (ln_adev[i] - my);
    }
    local_slope[j] = sxy / sxx;
  }

  // N: σ = N/√τ, read at τ = 1 s.  K: σ = K·√(τ/3), read at τ = 3 s.
  const auto n_run = best_slope_run(weight, local_slope, -0.5, options);
  const auto k_run = best_slope_run(weight, local_slope, +0.5, options);
  fit.N = fit_slope_region(ln_tau, ln_adev, weight, n_run, -0.5, 0.0, fit.N_region);
  fit.K = fit_slope_region(ln_tau, ln_adev, weight, k_run, +0.5, std::log(3.0), fit.K_region);

  // B, the IEEE 952 reading: the smallest usable σ.
  const auto it_min = std::min_element(adev.begin(), adev.end());
  const auto j_min = static_cast<std::size_t>(it_min - adev.begin());
  fit.adev_min = adev[j_min];
  fit.tau_B_s = tau[j_min];
  fit.B_at_longest_tau = (j_min == u - 1);
  fit.B_raw = fit.adev_min / kFlickerFloorFactor;

  // The fitted white-noise and rate-random-walk variances, removed from the floor.
  const bool remove_n = fit.N_region.found;
  const bool remove_k = fit.K_region.found && options.remove_rrw_at_minimum;
  auto floor_variance = [&](std::size_t j) {
    double v = adev[j] * adev[j];
    if (remove_n) v -= fit.N * fit.N / tau[j];
    if (remove_k) v -= fit.K * fit.K * tau[j] / 3.0;
    return v;
  };
  if (remove_n || remove_k) {
    const double v = floor_variance(j_min);
    if (v > 0.0) fit.B_min_corrected = std::sqrt(v) / kFlickerFloorFactor;
  } else {
    fit.B_min_corrected = fit.B_raw;
  }

  // B over the floor region, the usable points after the N region and before the K region:
  // inverse-variance weighted mean of the corrected floor variance, weights
  // (N − 2m + 1)/m / σ⁴ ∝ edf/σ⁴ ∝ 1/var(σ̂²).
  std::vector<double> floor_var(u), floor_weight(u);
  for (std::size_t j = 0; j < u; ++j) {
    floor_var[j] = floor_variance(j);
    floor_weight[j] = weight[j] / (adev[j] * adev[j] * adev[j] * adev[j]);
  }
  fit.B_region = SlopeRegion{};
  const std::size_t flat_begin = fit.N_region.found ? n_run.second : 0;
  std::size_t flat_end = (fit.K_region.found && k_run.first >= flat_begin) ? k_run.first : u;
  if (static_cast<int>(flat_end - flat_begin) < options.min_region_points) flat_end = flat_begin;
  if (flat_end > flat_begin) {
    double sw = 0.0, swv = 0.0;
    for (std::size_t j = flat_begin; j < flat_end; ++j) {
      sw += floor_weight[j];
      swv += floor_weight[j] * floor_var[j];
    }
    const double mean_var = swv / sw;
    fit.B_region.found = true;
    fit.B_region.tau_min_s = tau[flat_begin];
    fit.B_region.tau_max_s = tau[flat_end - 1];
    fit.B_region.points = static_cast<int>(flat_end - flat_begin);
    if (mean_var > 0.0) {
      double swr2 = 0.0;
      for (std::size_t j = flat_begin; j < flat_end; ++j) {
        const double r = floor_var[j] / mean_var - 1.0;
        swr2 += floor_weight[j] * r * r;
      }
      fit.B_region.rms_log_residual = 0.5 * std::sqrt(swr2 / sw);
      fit.B_floor = std::sqrt(mean_var) / kFlickerFloorFactor;
    }
  }

  if (options.b_method == BiasInstabilityMethod::floor_region && std::isfinite(fit.B_floor)) {
    fit.B = fit.B_floor;
    fit.B_source = BiasInstabilitySource::floor_region;
  } else if (!remove_n && !remove_k) {
    fit.B = fit.B_raw;
    fit.B_source = BiasInstabilitySource::raw_minimum;
  } else if (std::isfinite(fit.B_min_corrected)) {
    fit.B = fit.B_min_corrected;
    fit.B_source = BiasInstabilitySource::corrected_minimum;
  } else {
    fit.B = fit.B_raw;
    fit.B_source = BiasInstabilitySource::upper_bound;
  }
  return fit;
}

}  // namespace navmc::analysis
