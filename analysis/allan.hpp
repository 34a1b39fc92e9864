#pragma once
/// @file allan.hpp
/// Allan-deviation analysis of one axis of inertial sensor data, used by `navmc imu allan`
/// to compare simulated IMU errors with their configured coefficients.
///
/// References
///  - IEEE Std 952-1997, "IEEE Standard Specification Format Guide and Test Procedure for
///    Single-Axis Interferometric Fiber Optic Gyros", Annex C (Allan variance method).
///  - IEEE Std 1554-2005, "IEEE Recommended Practice for Inertial Sensor Test Equipment,
///    Instrumentation, Data Acquisition, and Analysis".
///  - W. J. Riley, "Handbook of Frequency Stability Analysis", NIST SP 1065 (2008),
///    §5.2.4 (overlapping Allan variance) and Table 5 (equivalent degrees of freedom, after
///    D. A. Howe, D. W. Allan & J. A. Barnes, Proc. 35th Freq. Control Symp., 1981).
///  - shared/data/imu/GRADES.md §4 (the slopes and constants used here).
///
/// Input is the per-sample increments of one axis — angle increments [rad] of a gyro or
/// velocity increments [m/s] of an accelerometer — at a constant sample interval dt [s].
/// Outputs are in units of rate: ADEV in [rad/s] or [m/s²]; N in [rad/√s] or [m/s/√s];
/// B in [rad/s] or [m/s²]; K in [rad/s/√s] or [m/s²/√s].
///
/// @note Eq. (1), the estimator. With x_0 … x_{N−1} the N increments, the N + 1 cumulative
/// points are θ_0 = 0 and θ_k = Σ_{i<k} x_i (k = 1 … N). For a cluster size m
/// (1 ≤ m ≤ ⌊(N−1)/2⌋) and τ = m·dt,
///
///     σ²(τ) = 1 / (2 τ² (N − 2m + 1)) · Σ_{k=0}^{N−2m} (θ_{k+2m} − 2 θ_{k+m} + θ_k)²
///
/// i.e. half the mean square difference of adjacent overlapping cluster means
/// ȳ_k = (θ_{k+m} − θ_k)/τ over all N − 2m + 1 overlapping pairs (the "clusters" below).
/// The mean increment is removed before summing (σ² is unchanged by a constant rate) and θ
/// is accumulated as an unevaluated double-double sum, so a large constant rate or a long
/// random walk over 10⁷ samples costs no precision in the second differences. Cost: 16 bytes
/// per sample for θ and O(N) per cluster size (10⁷ samples, 65 sizes: ~2 s, one thread).

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace navmc::analysis {

/// An overlapping Allan-deviation curve, Eq. (1), at increasing cluster sizes.
struct AllanCurve {
  double dt_s = 0.0;                        ///< [s] sample interval of the increments
  std::int64_t num_samples = 0;             ///< N, number of increments analysed
  std::vector<std::int64_t> cluster_size;   ///< m, samples per cluster (strictly increasing)
  std::vector<double> tau_s;                ///< [s] τ = m·dt
  std::vector<double> adev;                 ///< [rad/s] or [m/s²] σ(τ), Eq. (1)
  std::vector<std::int64_t> clusters;       ///< N − 2m + 1, the overlapping terms of Eq. (1)

  /// ⌊N/m⌋, the number of non-overlapping clusters at point i. This, not `clusters`, sets
  /// the statistical quality: the relative standard error of σ is ~1/√(2·N/m).
  std::int64_t independent_clusters(std::size_t i) const { return num_samples / cluster_size[i]; }
};

/// The cluster sizes used by overlapping_adev(): round(10^(j/points_per_decade)) for
/// j = 0, 1, …, duplicates dropped, up to m_max = ⌊(N−1)/2⌋, with m_max itself appended
/// when the grid stops short of it. Throws ConfigError naming `num_samples` (< 3) or
/// `points_per_decade` (outside [1, 1000]).
std::vector<std::int64_t> log_spaced_cluster_sizes(std::int64_t num_samples, int points_per_decade);

/// Overlapping ADEV, Eq. (1), at log_spaced_cluster_sizes(increments.size(), points_per_decade).
/// Throws ConfigError naming `dt_s` (must be finite and > 0), `increments.size()` (≥ 3),
/// `increments[k]` (must be finite) or `points_per_decade`.
AllanCurve overlapping_adev(std::span<const double> increments, double dt_s,
                            int points_per_decade = 10);

/// Overlapping ADEV, Eq. (1), at the given cluster sizes, which must be strictly
/// increasing and within [1, ⌊(N−1)/2⌋] (ConfigError naming `cluster_sizes[i]`).
AllanCurve overlapping_adev_at(std::span<const double> increments, double dt_s,
                               std::span<const std::int64_t> cluster_sizes);

/// The noise type assumed by the equivalent-degrees-of-freedom approximation
/// (rate-domain names; the frequency-stability names are in brackets).
enum class AllanNoise {
  white_rate,        ///< angle/velocity random walk, σ ∝ τ^−½ [white FM]
  flicker_rate,      ///< bias instability floor, σ ∝ τ⁰ [flicker FM]
  random_walk_rate,  ///< rate random walk, σ ∝ τ^+½ [random-walk FM]
};

/// Equivalent degrees of freedom of the overlapping Allan variance at cluster size m from
/// N increments (N + 1 cumulative points P), NIST SP 1065 Table 5:
///   white:        [3(P−1)/(2m) − 2(P−2)/P] · 4m²/(4m² + 5)
///   flicker:      m = 1: 2(P−2)²/(2.3P − 4.9);  m ≥ 2: 5P²/(4m(P + 3m))
///   random walk:  (P−2)/(m(P−3)²) · [(P−1)² − 3m(P−1) + 4m²]
/// σ̂²·edf/σ² is then approximately χ²(edf): the confidence interval of σ² at level 1 − α is
/// [σ̂²·edf/χ²_{1−α/2}(edf), σ̂²·edf/χ²_{α/2}(edf)]. Throws ConfigError naming
/// `num_samples` (< 4) or `m` (outside [1, ⌊(N−1)/2⌋]).
double overlapping_avar_edf(AllanNoise noise, std::int64_t num_samples, std::int64_t m);

/// [-] σ_floor/B for flicker rate noise: √(2 ln2/π) = 0.6643 (IEEE Std 952 "0.664").
inline constexpr double kFlickerFloorFactor = 0.6642824702679601;

/// How fit_allan_coefficients() reads the bias instability B (both readings are always
/// reported; this picks the one in AllanFit::B).
enum class BiasInstabilityMethod {
  /// B_floor, the weighted mean of the corrected floor over the floor region (between the N
  /// and K regions); falls back to `minimum` when that is not available. Default: over
  /// seeds it is unbiased, where the minimum of noisy points reads low (allan_test.cpp,
  /// FlickerFloor*).
  floor_region,
  /// B_min_corrected, the single smallest usable σ with N²/τ and K²τ/3 removed (the
  /// IEEE Std 952 reading), else B_raw.
  minimum,
};

/// Options of fit_allan_coefficients(); the defaults are those `navmc imu allan` uses.
struct AllanFitOptions {
  /// [-] a point belongs to the N (K) region when its local log-log slope is within this of
  /// −½ (+½). Must be in (0, 0.25) so the two windows stay apart from each other and from 0.
  double slope_tolerance = 0.1;
  /// Points with fewer than this many non-overlapping clusters (⌊N/m⌋) are ignored by every
  /// fit: the tail of the curve is noisy and biases the minimum low. Must be ≥ 2.
  std::int64_t min_independent_clusters = 10;
  /// The local slope at a point is the least-squares slope of ln σ against ln τ over that
  /// point and this many usable neighbours on each side (fewer at the ends; ≥ 3 points in
  /// all). Must be ≥ 1.
  int slope_half_window_points = 2;
  /// A −½ or +½ region, and the floor region, need at least this many consecutive points. ≥ 1.
  int min_region_points = 3;
  /// Remove the fitted K²τ/3 as well as N²/τ from the floor when correcting B: at the
  /// minimum of N²/τ + c + K²τ/3 both terms are equal, so removing only the white part is
  /// one-sided.
  bool remove_rrw_at_minimum = true;
  /// Which reading AllanFit::B holds.
  BiasInstabilityMethod b_method = BiasInstabilityMethod::floor_region;

  /// Throws ConfigError naming the field, its value and the rule.
  void validate() const;
};

/// The τ range and quality of a fixed-slope fit (N, K, or the floor region of B).
struct SlopeRegion {
  bool found = false;              ///< false: no region with the slope; its coefficient is NaN
  double tau_min_s = std::numeric_limits<double>::quiet_NaN();  ///< [s] first τ used
  double tau_max_s = std::numeric_limits<double>::quiet_NaN();  ///< [s] last τ used
  int points = 0;                  ///< curve points used
  /// [-] weighted rms of ln σ about the fitted line (for B: of the relative deviation of
  /// each corrected floor variance from their mean, halved — ln σ to first order)
  double rms_log_residual = std::numeric_limits<double>::quiet_NaN();
};

/// Which value AllanFit::B holds.
enum class BiasInstabilitySource {
  none,               ///< no usable point: B is NaN
  floor_region,       ///< B = B_floor
  corrected_minimum,  ///< B = B_min_corrected (N and/or K found and removed)
  raw_minimum,        ///< neither N nor K found: nothing to remove, B = B_raw
  upper_bound,        ///< the removal left ≤ 0 (floor explained by N and K): B = B_raw, a bound
};

/// IEEE Std 952 coefficients read off an Allan curve.
struct AllanFit {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

  double N = kNaN;        ///< [rad/√s] or [m/s/√s] white-noise (ARW/VRW) coefficient, σ(1 s)
  double K = kNaN;        ///< [rad/s/√s] or [m/s²/√s] rate random walk, σ(3 s)
  double B = kNaN;        ///< [rad/s] or [m/s²] bias instability: the value named by B_source
  BiasInstabilitySource B_source = BiasInstabilitySource::none;
  double B_floor = kNaN;  ///< [rad/s] or [m/s²] √(weighted mean of σ² − N²/τ − K²τ/3)/0.664 over B_region (NaN if ≤ 0)
  double B_min_corrected = kNaN;  ///< [rad/s] or [m/s²] √(σ_min² − N²/τ_min − K²τ_min/3)/0.664 (NaN if ≤ 0)
  double B_raw = kNaN;    ///< [rad/s] or [m/s²] σ_min/0.664, uncorrected
  double adev_min = kNaN; ///< [rad/s] or [m/s²] σ_min, the smallest usable σ
  double tau_B_s = kNaN;  ///< [s] τ of σ_min
  /// σ_min is at the longest usable τ: the curve may still be falling, so the minimum-based
  /// readings are at most upper bounds of the floor (the record is too short to resolve it).
  bool B_at_longest_tau = false;
  SlopeRegion N_region;   ///< where the −½ line was fitted
  SlopeRegion K_region;   ///< where the +½ line was fitted
  SlopeRegion B_region;   ///< the floor region averaged for B_floor
  int usable_points = 0;  ///< curve points with ≥ min_independent_clusters and σ > 0
};

/// Reads N, B and K off `curve` (IEEE Std 952 Annex C):
///  - usable points: ⌊N/m⌋ ≥ min_independent_clusters and 0 < σ < ∞;
///  - local slope s_i at each usable point: least-squares slope of ln σ on ln τ over the
///    point and slope_half_window_points usable neighbours each side;
///  - regions: the maximal runs of consecutive usable points with |s_i − slope| ≤
///    slope_tolerance and at least min_region_points points; of these the run with the
///    largest total weight w_i = (N − 2m_i + 1)/m_i (∝ 1/var(ln σ̂_i), ≈ 2·edf);
///  - N: on the −½ region the weighted least-squares line ln σ = ln N − ½ ln τ (slope fixed),
///    ln N = Σ w_i (ln σ_i + ½ ln τ_i)/Σ w_i, i.e. σ of the line at τ = 1 s;
///  - K: on the +½ region ln K = Σ w_i (ln σ_i − ½ ln(τ_i/3))/Σ w_i, σ of the line at τ = 3 s;
///    no region: N (K) = NaN and N_region (K_region).found = false;
///  - floor region: the usable points after the N region and before the K region (all of
///    them when neither is found), at least min_region_points of them;
///  - B_floor: over the floor region, c_i = σ_i² − N²/τ_i − K²τ_i/3 (only the terms found; K
///    only if remove_rrw_at_minimum) averaged with weights w_i/σ_i⁴ (∝ 1/var(σ̂_i²)),
///    B_floor = √c̄/0.664 (NaN if c̄ ≤ 0). Averaging the floor with inverse-variance weights
///    instead of taking its single lowest point avoids the downward bias of a minimum over
///    noisy points (for 2 h at 100 Hz of a MEMS gyro the minimum reads ~10 % low on average);
///  - B_min_corrected and B_raw: from σ_min, the smallest usable σ, at τ_min;
///  - B = B_floor (options.b_method = floor_region, when finite), else B_min_corrected if N
///    or K was removed and the difference is positive, else B_raw (see B_source).
/// Throws ConfigError for invalid options or an inconsistent curve (naming the field).
AllanFit fit_allan_coefficients(const AllanCurve& curve, const AllanFitOptions& options = {});

}  // namespace navmc::analysis
