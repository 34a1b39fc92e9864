#pragma once
/// @file dispersion.hpp
/// Typed campaign dispersions and the three ways of sampling them (plain Monte Carlo,
/// Latin hypercube, grid sweeps). A dispersion replaces one campaign parameter (its
/// `target`, the key path in the campaign file) by a distribution; the campaign parser
/// builds these structs, this file knows nothing of TOML.
///
/// Every distribution maps a probability u ∈ (0, 1) to a value through its inverse CDF
/// (`quantile(u)`). Monte Carlo feeds it independent uniforms; Latin hypercube feeds it
/// stratified ones. Because every kind goes through the same monotone map, stratification
/// in u is stratification in the parameter, for every kind (including categorical ones).
///
/// Random numbers (ARCHITECTURE.md, "Random numbers and reproducibility"):
/// - The uniforms of run r for dispersion i come from
///   RandomStream{seed, r, StreamSource::dispersion_sampling, instance = i}, drawn in
///   component order (one draw when the dispersion is scalar or broadcast). A Monte Carlo
///   run's sample therefore depends only on (seed, run index, dispersion index and the
///   dispersion itself): never on the number of runs or on other runs.
/// - Latin hypercube: dimension (i, c) (dispersion i, component c) has one random
///   permutation `perm` of the R strata, drawn by Fisher–Yates from
///   RandomStream{seed, kLatinHypercubePermutationRun, dispersion_sampling, instance = i}
///   (component 0's permutation first, then component 1's, ...). Run r takes
///   u = (perm[r] + j) / R, with the jitter j ∈ (0, 1) the same draw the run's own stream
///   would give Monte Carlo. kLatinHypercubePermutationRun = UINT64_MAX is reserved: it is
///   never a run index, because run < runs ≤ UINT64_MAX. An LHS sample depends on R
///   (inherent to the method: the strata are 1/R wide).
/// - Grid: no random numbers. Run r takes combination index n = r / repeats (so the
///   `repeats` copies of a combination are consecutive runs) and decodes it in mixed radix
///   with the FIRST dispersion varying fastest: index_0 = n mod K_0,
///   index_1 = (n / K_0) mod K_1, ...
///
/// Vector dispersions (lever arms, winds): `components` > 1 values.
/// - `per_axis = true`: each component has its own independent uniform (own LHS stratum).
/// - `per_axis = false`: one uniform is shared by all components (comonotone). With one
///   distribution for every component this broadcasts one draw to all of them.
/// - Per-component parameters: fill `per_component` with one distribution per component
///   (e.g. Normal{6.2, 0.01}, Normal{0.0, 0.01}, Normal{0.4, 0.01}); otherwise `dist` is used
///   for every component. `Dispersion::normal_vector` builds the common case.
/// Choice, UniformTime and GridValues are scalar only (components = 1).

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

namespace navmc::engine {

/// A constant (no dispersion; keeps a parameter listed in the sampled-parameter table).
struct Fixed {
  double value = 0.0;
  void validate(const std::string& field, int component = -1) const;
  double quantile(double u) const;
};

/// Uniform on [lo, hi]; quantile lo + u (hi − lo).
struct Uniform {
  double lo = 0.0;
  double hi = 1.0;
  void validate(const std::string& field, int component = -1) const;  ///< finite, lo < hi
  double quantile(double u) const;
};

/// Normal N(mean, sigma²); quantile mean + sigma Φ⁻¹(u). sigma = 0 is allowed (a constant).
struct Normal {
  double mean = 0.0;
  double sigma = 1.0;
  void validate(const std::string& field, int component = -1) const;  ///< finite, sigma ≥ 0
  double quantile(double u) const;
};

/// N(mean, sigma²) restricted to [lo, hi]. lo may be −∞ and hi +∞ (one-sided truncation).
/// quantile: with a = (lo − mean)/σ, b = (hi − mean)/σ, x = mean + σ Φ⁻¹(Φ(a) + u (Φ(b) − Φ(a))),
/// computed on the upper tail Q = 1 − Φ (Q(a) − u (Q(a) − Q(b)), then −Φ⁻¹ of the lower
/// tail) when a > 0, so an interval far out in the upper tail keeps full relative accuracy.
/// Φ and Q come from std::erfc. The result is clamped into [lo, hi].
struct TruncatedNormal {
  double mean = 0.0;
  double sigma = 1.0;
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  /// finite mean, finite sigma > 0, lo < hi (not NaN), and the interval holds a
  /// representable probability mass (> 0 in double) of the untruncated normal.
  void validate(const std::string& field, int component = -1) const;
  double quantile(double u) const;
};

/// Lognormal: exp(Y) with Y ~ N(mu, sigma²). mu and sigma are the mean and standard
/// deviation of the underlying normal (of ln X), not of X; the median of X is exp(mu).
struct LogNormal {
  double mu = 0.0;
  double sigma = 1.0;
  void validate(const std::string& field, int component = -1) const;  ///< finite, sigma ≥ 0
  double quantile(double u) const;                ///< exp(mu + sigma Φ⁻¹(u))
};

/// Categorical (IMU grade presets, modes). Weights need not sum to one: they are
/// normalized. Category k owns the probability interval [c_{k−1}, c_k) of the normalized
/// cumulative weights; a zero-weight category is never chosen by sampling.
struct Choice {
  std::vector<std::string> options;
  std::vector<double> weights;
  /// options non-empty, weights of the same length, finite, ≥ 0, positive sum.
  void validate(const std::string& field, int component = -1) const;
  std::size_t quantile(double u) const;  ///< index into options
};

/// An integer epoch range [t0_ns, t1_ns) (e.g. the satellite epoch, ns since an epoch the
/// caller chooses). quantile t0 + floor(u (t1 − t0)), clamped to [t0, t1 − 1]; the product is
/// taken in long double (64-bit mantissa on x86-64), exact for spans up to ~2⁵³ ns (104 days).
struct UniformTime {
  std::int64_t t0_ns = 0;
  std::int64_t t1_ns = 1;
  void validate(const std::string& field, int component = -1) const;  ///< t0 < t1
  std::int64_t quantile(double u) const;
};

/// A list of values for grid sweeps. Under Monte Carlo or Latin hypercube it is a discrete
/// uniform over the list: quantile values[floor(u n)].
struct GridValues {
  std::vector<double> values;
  void validate(const std::string& field, int component = -1) const;  ///< non-empty, finite
  double quantile(double u) const;
};

/// One distribution of any kind.
struct Distribution {
  using Kind = std::variant<Fixed, Uniform, Normal, TruncatedNormal, LogNormal, Choice,
                            UniformTime, GridValues>;
  Kind kind = Fixed{};

  Distribution() = default;
  template <class K>
    requires(!std::is_same_v<std::remove_cvref_t<K>, Distribution> &&
             std::is_constructible_v<Kind, K>)
  Distribution(K&& k) : kind(std::forward<K>(k)) {}  // NOLINT: implicit from any kind, by design

  /// Throws ConfigError naming `field` (the dispersion, `dispersions."<target>"`) plus the
  /// parameter as the campaign file spells it (`.normal.sigma`, `.uniform[1]`, `.choice`,
  /// `.weights[1]`, `.truncated_normal.lo`, `.lognormal.mu`, `.uniform_time[1]`, `.grid[2]`),
  /// with `[component]` after vector parameters when component ≥ 0.
  void validate(const std::string& field, int component = -1) const;
  /// The inverse CDF at u ∈ (0, 1), as a double: Choice gives the option index,
  /// UniformTime the epoch in ns (rounded to double; use UniformTime::quantile for the
  /// exact integer).
  double quantile(double u) const;
  /// The kind's name as in the campaign file: "fixed", "uniform", "normal", ...
  const char* name() const;
};

/// One dispersed campaign parameter.
struct Dispersion {
  std::string target;       ///< campaign key path, e.g. "sensors.radar_imu.grade"
  Distribution dist;        ///< used for every component unless per_component is filled
  int components = 1;       ///< 1 = scalar; 3 for lever arms, winds, ...
  bool per_axis = false;    ///< true: independent draw per component; false: one shared draw
  std::vector<Distribution> per_component;  ///< empty, or one distribution per component

  /// The distribution of component c.
  const Distribution& component(int c) const;
  /// Independent per-axis Normal{mean[c], sigma[c]} components.
  static Dispersion normal_vector(std::string target, const std::vector<double>& mean,
                                  const std::vector<double>& sigma);
  /// Throws ConfigError naming `dispersions."<target>"…`.
  void validate() const;
  /// `dispersions."<target>"`: the field path used in error messages.
  std::string field() const;
  /// Number of uniforms one run draws for this dispersion (components if per_axis, else 1).
  int dimensions() const { return per_axis ? components : 1; }
};

enum class SamplingMethod { monte_carlo, latin_hypercube, grid };

/// Run index whose stream holds the Latin hypercube permutations (never a real run).
inline constexpr std::uint64_t kLatinHypercubePermutationRun =
    std::numeric_limits<std::uint64_t>::max();

/// One sampled parameter of one run.
struct SampledValue {
  std::string target;
  std::vector<double> values;  ///< one per component (Choice: the option index;
                               ///< UniformTime: time_ns as a double)
  std::string label;           ///< Choice: the chosen option; otherwise empty
  std::int64_t time_ns = 0;    ///< UniformTime: the exact epoch [ns]; otherwise 0
};

/// Validates a campaign's dispersions and sampling settings once and samples any run.
/// Construction precomputes the Latin hypercube permutations (4 bytes per run and
/// dimension; LHS requires runs ≤ 2³²), so sampling all R runs costs O(R · D), not O(R² · D).
class DispersionSampler {
 public:
  /// Throws ConfigError naming the dispersion field, "runs" (runs = 0, or a grid whose
  /// combinations × repeats ≠ runs) or "grid_repeats" (< 1).
  DispersionSampler(std::vector<Dispersion> dispersions, SamplingMethod method,
                    std::uint64_t seed, std::uint64_t runs, int grid_repeats = 1);

  /// The constructor's rules without building anything (O(dispersions), where construction
  /// is O(runs · dimensions) under a Latin hypercube): what a reader checks. Returns the
  /// number of grid combinations (0 unless method = grid).
  static std::uint64_t check(const std::vector<Dispersion>& dispersions, SamplingMethod method, std::uint64_t runs,
                             int grid_repeats = 1);

  /// The sampled values of run `run` (< runs), in dispersion order.
  std::vector<SampledValue> sample(std::uint64_t run) const;
  /// The probabilities u fed to the quantiles for run `run`: one vector per dispersion,
  /// dimensions() long. Empty vectors for grid sampling.
  std::vector<std::vector<double>> unit_samples(std::uint64_t run) const;

  /// Number of grid combinations (product of the list lengths); 0 unless method = grid.
  std::uint64_t grid_combinations() const { return grid_combinations_; }
  const std::vector<Dispersion>& dispersions() const { return dispersions_; }

 private:
  void check_run(std::uint64_t run) const;
  SampledValue make_value(const Dispersion& d, const std::vector<double>& u) const;
  std::vector<SampledValue> sample_grid(std::uint64_t run) const;

  std::vector<Dispersion> dispersions_;
  SamplingMethod method_;
  std::uint64_t seed_;
  std::uint64_t runs_;
  int grid_repeats_;
  std::uint64_t grid_combinations_ = 0;
  /// LHS: permutations_[i][c] = the stratum of each run for dispersion i, dimension c.
  std::vector<std::vector<std::vector<std::uint32_t>>> permutations_;
};

/// One run's sample (validates and, for Latin hypercube, rebuilds the permutations each
/// call: use DispersionSampler when sampling many runs).
std::vector<SampledValue> sample_run(const std::vector<Dispersion>& dispersions,
                                     SamplingMethod method, std::uint64_t seed,
                                     std::uint64_t run, std::uint64_t runs,
                                     int grid_repeats = 1);

}  // namespace navmc::engine
