#pragma once
/// @file sensitivity.hpp
/// Which dispersed inputs of a campaign drive a per-run metric: rank correlation with a
/// confidence interval for numeric inputs, a rank test across the options of a categorical
/// input, and a first-order variance-based index. Pure functions of the samples, no I/O;
/// `navmc sensitivity` (tools/navmc/cmd_sensitivity.cpp) applies them to a results file.
///
/// References:
/// - Spearman's ρ and its interval: Fisher's z = atanh ρ with var z = 1.06 / (n − 3)
///   (Fieller, Hartley & Pearson, "Tests for rank correlation coefficients. I", Biometrika 44,
///   1957, 470–481; recommended by Bonett & Wright, Psychometrika 65, 2000, 23–28).
/// - Kruskal & Wallis, "Use of ranks in one-criterion variance analysis", JASA 47, 1952,
///   583–621 (H with the tie correction, χ²(k − 1) reference); its effect size
///   η²_H = (H − k + 1) / (n − k) (Tomczak & Tomczak, Trends Sport Sci. 21, 2014, 19–25).
/// - The first-order index S_i = Var(E[Y | X_i]) / Var(Y) by the correlation ratio over
///   quantile bins of X_i (Saltelli et al., *Global Sensitivity Analysis: The Primer*, Wiley
///   2008, §1.2.5 and §5.5 "scatterplot" estimates; valid for independently sampled inputs,
///   e.g. Monte Carlo or Latin hypercube), bias-adjusted as ε² (Kelley 1935), with a basic
///   bootstrap interval over runs (Davison & Hinkley, *Bootstrap Methods and their
///   Application*, 1997, eq. 5.6) centred on the resampled population's plug-in ratio. In
///   simulation checks of this estimator (uniform inputs, n = 100 … 2000, 300 resamples) the
///   95 % interval covered the true index in 90–94 % of samples with an effect, and held 0 in
///   ≥ 99 % without one (conservative).
///
/// Every function takes paired samples of equal length with finite values (the caller drops
/// runs that did not end ok and pairs with a NaN); std::invalid_argument otherwise.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace navmc::analysis {

/// Ranks 1 … n of `x`, ties sharing their average rank.
std::vector<double> average_ranks(std::span<const double> x);

/// A correlation and its two-sided confidence interval.
struct CorrelationEstimate {
  double rho = 0.0;  ///< [-] Spearman's ρ (NaN when x or y is constant)
  double lo = 0.0;   ///< [-] interval bounds (NaN when n < 4 or ρ is NaN)
  double hi = 0.0;
  std::size_t n = 0;
  /// True if the interval lies entirely on one side of 0.
  bool excludes_zero() const { return lo > 0.0 || hi < 0.0; }
};

/// Spearman's ρ of (x, y) (Pearson's correlation of the average ranks) with the Fieller–
/// Hartley–Pearson interval at `confidence`: tanh(atanh ρ ± z_{(1+c)/2} √(1.06 / (n − 3))).
CorrelationEstimate spearman(std::span<const double> x, std::span<const double> y, double confidence = 0.95);

/// A categorical input's effect on y.
struct GroupEffect {
  double h = 0.0;            ///< [-] Kruskal–Wallis H, tie-corrected (NaN: fewer than 2 groups or y constant)
  double p_value = 0.0;      ///< [-] P(χ²(groups − 1) ≥ H)
  double eta_squared = 0.0;  ///< [-] η²_H = (H − groups + 1) / (n − groups); ~0 without an effect, 1 at most
  std::size_t n = 0;
  std::size_t groups = 0;    ///< groups that occur
};

/// Kruskal–Wallis over the groups `group[i]` (any labels 0, 1, …; labels that do not occur
/// do not count).
GroupEffect kruskal_wallis(std::span<const std::size_t> group, std::span<const double> y);

/// Options of first_order_index().
struct FirstOrderOptions {
  /// Quantile bins of x; 0 chooses ⌊√n⌋ clamped to [2, 50] (enough runs per bin for the
  /// conditional mean, enough bins to follow a non-linear E[Y | X]).
  std::size_t bins = 0;
  std::size_t resamples = 1000;  ///< bootstrap resamples for the interval (0: no interval)
  double confidence = 0.95;
  /// The bootstrap's random stream (navmc::RandomStream keyed (seed, stream)): the same
  /// inputs and key give the same interval.
  std::uint64_t seed = 0;
  std::uint64_t stream = 0;
};

/// A first-order sensitivity index and its interval.
struct FirstOrderIndex {
  double s = 0.0;   ///< [-] S_i estimate (bias-adjusted; may be slightly negative without an effect)
  double lo = 0.0;  ///< [-] basic bootstrap interval (NaN when options.resamples = 0)
  double hi = 0.0;
  std::size_t n = 0;
  std::size_t bins = 0;
  bool excludes_zero() const { return lo > 0.0; }
};

/// S_i of y on x: x's runs in `bins` bins of (nearly) equal count by rank (tied x in one bin),
/// S = 1 − [SS_within / (n − bins)] / [SS_total / (n − 1)]. The interval resamples runs
/// with replacement, keeping each run's bin: [S − (q_hi − η²), S − (q_lo − η²)] with q the
/// resampled estimates' quantiles and η² = SS_between / SS_total of the whole sample.
/// Needs n > bins; NaN when y is constant.
FirstOrderIndex first_order_index(std::span<const double> x, std::span<const double> y,
                                  const FirstOrderOptions& options = {});

}  // namespace navmc::analysis
