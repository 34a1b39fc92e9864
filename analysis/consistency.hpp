#pragma once
/// @file consistency.hpp
/// Consistency statistics of the campaign engine: per-run NEES (full and per 3-state
/// block), per-run error summaries per block, scale-factor convergence times, and the
/// campaign reductions over runs at common record epochs (ANEES/ANIS with two-sided χ²
/// bounds, fraction of epochs inside, RMS error histories, mean ±3σ envelopes).
///
/// References
///  - Y. Bar-Shalom, X. R. Li & T. Kirubarajan, *Estimation with Applications to Tracking
///    and Navigation*, Wiley 2001, §5.4.2 (NEES, NIS, their χ² distributions and the
///    two-sided acceptance regions of the run-averaged statistics).
///  - A. Neumaier, "Rundungsfehleranalyse einiger Verfahren zur Summation endlicher
///    Summen", ZAMM 54 (1974) 39–51 (CompensatedSum, for sums within one run).
///  - U. Kulisch & W. L. Miranker, SIAM Review 28 (1986) 1–40 (the exact fixed-point
///    accumulator of the campaign sums, analysis/exact_sum.hpp).
///
/// This layer does not depend on the navigation library. It assumes the 21-state
/// error-state layout of models/nav/error_state.hpp, "estimate minus truth":
///
///   block 0  pos  δp_n  [m]      states  0..2
///   block 1  vel  δv_n  [m/s]    states  3..5
///   block 2  att  δψ_n  [rad]    states  6..8
///   block 3  b_a  δb_a  [m/s²]   states  9..11
///   block 4  b_g  δb_g  [rad/s]  states 12..14
///   block 5  s_a  δs_a  [-]      states 15..17
///   block 6  s_g  δs_g  [-]      states 18..20
///
/// @note Eq. (1), NEES of an n-vector e with covariance P: ε = eᵀ P⁻¹ e, computed as
/// ‖L⁻¹ e‖² with P = L Lᵀ (Cholesky), so ε ≥ 0 by construction. For a consistent filter
/// ε ~ χ²(n).
/// @note Eq. (2), the average over N runs ε̄ = (1/N) Σ ε_r of independent χ²(n) values is
/// χ²(N·n)/N, with the two-sided acceptance region of probability p
///   [χ²⁻¹((1−p)/2; N·n)/N, χ²⁻¹((1+p)/2; N·n)/N]   (Bar-Shalom et al. eq. 5.4.2-8).
///
/// Sums over runs. The campaign accumulators (EpochAccumulator, ErrorEnvelopeAccumulator)
/// keep exact sums (ExactSum: each value truncated onto the 2⁻¹⁹² grid, then summed exactly
/// in 384-bit fixed point, rounded once to the nearest double when finalized). Their results
/// are therefore bit-identical for any order of the runs and any partition of the runs into
/// accumulators that are merged afterwards (shards, MPI ranks, resumed segments), in any
/// merge order. A value with |x| ≥ 2¹²⁸ makes its sum +∞ (see exact_sum.hpp).
/// Memory is O(epochs × states), independent of the number of runs.

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "analysis/exact_sum.hpp"
#include "core/state_layout.hpp"

namespace navmc::analysis {

/// A compensated (Neumaier) running sum, ~2 ulp of the exact sum for non-negative addends;
/// it depends on the order of the addends in the last bits (the campaign accumulators use
/// ExactSum instead).
class CompensatedSum {
 public:
  void add(double x) {
    const double t = sum_ + x;
    if (std::abs(sum_) >= std::abs(x)) {
      comp_ += (sum_ - t) + x;
    } else {
      comp_ += (x - t) + sum_;
    }
    sum_ = t;
  }
  double value() const { return sum_ + comp_; }
  /// The running sum and its compensation, for checkpoints: from_parts(parts) continues
  /// exactly where this sum stopped.
  std::array<double, 2> parts() const { return {sum_, comp_}; }
  static CompensatedSum from_parts(double sum, double compensation) {
    CompensatedSum s;
    s.sum_ = sum;
    s.comp_ = compensation;
    return s;
  }

 private:
  double sum_ = 0.0;
  double comp_ = 0.0;
};

/// Eq. (1): ε = eᵀ P⁻¹ e by Cholesky of P (only the lower triangle of P is read).
/// Throws std::domain_error if P (or e) has a non-finite entry or P is not positive
/// definite (a non-positive pivot in the factorization).
template <int N>
double nees(const Eigen::Matrix<double, N, 1>& e, const Eigen::Matrix<double, N, N>& P) {
  if (P.rows() != e.rows() || P.cols() != e.rows()) {
    throw std::domain_error("nees: P is " + std::to_string(P.rows()) + "x" + std::to_string(P.cols()) +
                            " but e has " + std::to_string(e.rows()) + " rows");
  }
  if (!P.allFinite() || !e.allFinite()) throw std::domain_error("nees: non-finite entry in e or P");
  const Eigen::LLT<Eigen::Matrix<double, N, N>> llt(P);
  if (llt.info() != Eigen::Success) throw std::domain_error("nees: P is not positive definite");
  return llt.matrixL().solve(e).squaredNorm();
}

/// Eq. (1) for each block b of `layout`: e_b ᵀ P_bb⁻¹ e_b, with P_bb the block's diagonal
/// block of P (cross-block covariances are ignored, as for a marginal); out has one value per
/// block. Each value ~ χ²(size of b) for a consistent filter. Throws std::domain_error as
/// nees() for any block whose P_bb is not positive definite, naming the block.
void nees_blocks(const Eigen::Ref<const Eigen::VectorXd>& e, const Eigen::Ref<const Eigen::MatrixXd>& P,
                 const StateLayout& layout, std::span<double> out);
/// The largest state nees_dynamic() takes without the heap (21 inertial states and the most
/// aiding-error states a filter carries, nav::kMaxAidingErrorStates = 32, with room).
inline constexpr int kNeesCapacity = 64;
/// Eq. (1) over the whole state, any size (up to kNeesCapacity states without allocating).
double nees_dynamic(const Eigen::Ref<const Eigen::VectorXd>& e, const Eigen::Ref<const Eigen::MatrixXd>& P);

/// Two-sided acceptance region of an averaged χ² statistic, Eq. (2).
struct ChiSquareBounds {
  double lo = 0.0;  ///< [-] lower bound of the run-averaged statistic
  double hi = 0.0;  ///< [-] upper bound
};

/// Eq. (2): [χ²⁻¹((1−p)/2; dof·runs)/runs, χ²⁻¹((1+p)/2; dof·runs)/runs] (Boost.Math
/// quantiles). Throws ConfigError naming `dof` (≥ 1), `runs` (≥ 1) or `probability`
/// (in the open interval (0, 1)).
ChiSquareBounds average_chi2_bounds(int dof, std::int64_t runs, double probability = 0.95);

/// Convergence of one axis (e.g. one scale-factor state) at the recorded epochs.
///
/// "The first time after which C holds" for a per-epoch condition C is the recorded time
/// t_s[k] of the first epoch k of the final run of consecutive epochs k, k+1, …, last that
/// all satisfy C. If C fails at the last epoch there is no such run: "never", reported as
/// NaN with the flag false. Conditions, with T = threshold:
///  - by covariance: σ_k is finite and 3σ_k ≤ T;
///  - by error: e_k and σ_k are finite, |e_k| ≤ T and |e_k| ≤ 3σ_k.
/// A non-finite sample fails the condition (it breaks a run of converged epochs).
struct ConvergenceResult {
  double by_covariance_s = std::numeric_limits<double>::quiet_NaN();  ///< [s] NaN if never
  double by_error_s = std::numeric_limits<double>::quiet_NaN();       ///< [s] NaN if never
  bool converged_by_covariance = false;
  bool converged_by_error = false;
};

/// Convergence times of one axis as defined above. t_s [s] strictly increasing; error and
/// sigma (1σ, same unit as threshold) the same length as t_s; threshold finite and > 0.
/// An empty series never converges. Throws ConfigError naming `threshold`,
/// `error.size()`, `sigma.size()`, `t_s[k]` (not finite or not increasing) or `sigma[k]`
/// (negative).
ConvergenceResult convergence_time(std::span<const double> t_s, std::span<const double> error,
                                   std::span<const double> sigma, double threshold);

/// Error summary of one block over the recorded epochs of one run, from the norm ‖e_k‖ of
/// the block's error at each epoch k = 0 … K−1.
struct BlockErrorStats {
  double rms = 0.0;    ///< [unit] √((1/K) Σ_k ‖e_k‖²)
  double final = 0.0;  ///< [unit] ‖e_{K−1}‖
  double max = 0.0;    ///< [unit] max_k ‖e_k‖ (NaN if any ‖e_k‖ is NaN)
};

/// Summary of one block from its (epochs × 3) errors. Throws ConfigError naming
/// `errors.rows()` (≥ 1) or `errors.cols()` (= 3).
BlockErrorStats block_error_stats(const Eigen::Ref<const Eigen::MatrixXd>& errors);

/// Summaries of every block of `layout` from a run's (epochs × layout.dim()) errors.
/// Throws ConfigError naming `errors.rows()` (≥ 1) or `errors.cols()` (≠ layout.dim()).
std::vector<BlockErrorStats> block_error_stats_all(const Eigen::Ref<const Eigen::MatrixXd>& errors,
                                                   const StateLayout& layout);

/// Campaign reduction of one scalar χ² statistic at each record epoch, Eq. (2).
struct EpochChi2Stats {
  int dof = 0;                         ///< n of the χ²(n) statistic
  double probability = 0.0;            ///< two-sided probability of the bounds
  std::vector<double> average;         ///< [-] ε̄ per epoch (NaN where runs = 0)
  std::vector<std::int64_t> runs;      ///< N per epoch: the runs that contributed there
  std::vector<double> lo, hi;          ///< [-] Eq. (2) bounds for that epoch's N (NaN where N = 0)
  std::vector<std::uint8_t> inside;    ///< 1 if lo ≤ ε̄ ≤ hi (0 where N = 0)
  std::int64_t epochs_with_data = 0;   ///< epochs with N ≥ 1
  double fraction_inside = 0.0;        ///< inside epochs / epochs_with_data (NaN if none)
};

/// Accumulates one scalar χ² statistic (full NEES, one block's NEES, or the NIS of one
/// measurement type on its own update-epoch grid) over runs at common record epochs.
///
/// Only runs that ended ok are added (N = runs that ended ok). A run that ended early
/// contributes only to the epochs it recorded, so N is per epoch: the number of runs that
/// added a value at that epoch. Memory: 72 bytes per epoch (a 56-byte ExactSum, N, last run).
///
/// The engine streams run by run: all of one run's add() calls come before the next run's.
/// Under that contract a second value of one run at one epoch is detected (ConfigError
/// naming `run`); if runs interleave the check is partial, and the sums stay correct.
///
/// Accumulators over disjoint sets of runs merge() into the accumulator of their union, bit
/// for bit the same as if one accumulator had added every run, in any order.
class EpochAccumulator {
 public:
  /// Throws ConfigError naming `epochs` (must be ≥ 0).
  explicit EpochAccumulator(std::int64_t epochs);

  /// Adds run `run`'s value at epoch `epoch_index`. Throws ConfigError naming `run`
  /// (negative, or that run already added this epoch), `epoch_index` (outside [0, epochs))
  /// or `value` (not finite or negative).
  void add(std::int64_t run, std::int64_t epoch_index, double value);
  /// Adds run `run`'s values at epochs 0 … values.size()−1 (a run that ended early passes
  /// fewer values). Same errors as add(); values.size() ≤ epochs.
  void add_run(std::int64_t run, std::span<const double> values);

  /// Adds the runs of `other`, an accumulator over a disjoint set of runs with the same
  /// epochs: per epoch the sums are merged exactly, N added, and the last run is the later
  /// of the two. Throws ConfigError naming `other` if its epochs differ. Overlapping run
  /// sets are not detected (a run in both would count twice).
  void merge(const EpochAccumulator& other);

  /// Per-epoch averages (the exact sum rounded once, over N), N, Eq. (2) bounds (dof,
  /// probability) and the fraction of epochs inside. Throws ConfigError naming `dof` (≥ 1)
  /// or `probability` (in (0, 1)).
  EpochChi2Stats finalize(int dof, double probability = 0.95) const;

  std::int64_t epochs() const { return static_cast<std::int64_t>(sum_.size()); }

  /// The complete internal state, for checkpoints (a resumed campaign continues the sums
  /// bit for bit). `words` holds each epoch's ExactSum::write_words(), epoch after epoch.
  struct State {
    std::vector<std::uint64_t> words;    ///< ExactSum::kWords (7) per epoch
    std::vector<std::int64_t> count;     ///< 1 per epoch
    std::vector<std::int64_t> last_run;  ///< 1 per epoch
  };
  State state() const;
  /// Rebuilds an accumulator from state(). Throws ConfigError naming `state` if the sizes
  /// are inconsistent or a sum's flags word is neither 0 nor 1.
  static EpochAccumulator from_state(const State& state);
  /// N at one epoch so far.
  std::int64_t runs_at(std::int64_t epoch_index) const { return count_.at(static_cast<std::size_t>(epoch_index)); }

 private:
  std::vector<ExactSum> sum_;
  std::vector<std::int64_t> count_;
  std::vector<std::int64_t> last_run_;  ///< the run that last added at each epoch, −1 if none
};

/// Campaign error histories over runs, per epoch and state.
struct ErrorEnvelope {
  std::vector<std::int64_t> runs;  ///< N per epoch (runs that recorded it)
  Eigen::MatrixXd rms;             ///< [unit] (epochs × states) √((1/N) Σ_r e²)     (NaN where N = 0)
  Eigen::MatrixXd mean_error;      ///< [unit] (epochs × states) (1/N) Σ_r e         (NaN where N = 0)
  Eigen::MatrixXd mean_sigma;      ///< [unit] (epochs × states) (1/N) Σ_r σ, filter 1σ (NaN where N = 0)
  /// [unit] 3 × mean_sigma: the half-width of the mean ±3σ envelope reported per epoch.
  Eigen::MatrixXd mean_3sigma() const { return 3.0 * mean_sigma; }
};

/// Accumulates per-state errors (estimate minus truth) and filter σ over runs at common
/// record epochs. Same run contract as EpochAccumulator (runs that ended ok, early ends
/// tolerated, N per epoch, merge() of disjoint run sets bit-identical to adding them all).
/// Memory: 168 bytes per epoch and state (3 ExactSum of 7 words: 3·7·8) plus 16 per epoch.
class ErrorEnvelopeAccumulator {
 public:
  /// Throws ConfigError naming `epochs` (≥ 0) or `states` (≥ 1).
  ErrorEnvelopeAccumulator(std::int64_t epochs, int states);

  /// Adds run `run`'s error and σ vectors (each `states` long) at epoch `epoch_index`.
  /// Throws ConfigError naming `run`, `epoch_index`, `error.size()`, `sigma.size()`,
  /// `error[i]` (not finite) or `sigma[i]` (not finite or negative).
  void add(std::int64_t run, std::int64_t epoch_index, std::span<const double> error,
           std::span<const double> sigma);
  /// Adds run `run`'s (recorded epochs × states) errors and σ at epochs 0 … rows−1.
  void add_run(std::int64_t run, const Eigen::Ref<const Eigen::MatrixXd>& errors,
               const Eigen::Ref<const Eigen::MatrixXd>& sigmas);

  /// Adds the runs of `other`, an accumulator over a disjoint set of runs with the same
  /// epochs and states (as EpochAccumulator::merge). Throws ConfigError naming `other` if
  /// its epochs or states differ.
  void merge(const ErrorEnvelopeAccumulator& other);

  ErrorEnvelope finalize() const;

  std::int64_t epochs() const { return static_cast<std::int64_t>(count_.size()); }
  int states() const { return states_; }

  /// The complete internal state, for checkpoints. `words` holds, per epoch and state
  /// (epoch-major: epoch k, state i at cell k·states + i), the ExactSum::write_words() of
  /// Σe, Σe² and Σσ in that order: 3 · ExactSum::kWords = 21 words per cell.
  struct State {
    int states = 0;
    std::vector<std::uint64_t> words;    ///< 3 · ExactSum::kWords (21) per epoch and state
    std::vector<std::int64_t> count;     ///< 1 per epoch
    std::vector<std::int64_t> last_run;  ///< 1 per epoch
  };
  State state() const;
  /// Rebuilds an accumulator from state(). Throws ConfigError naming `state` if the sizes
  /// are inconsistent or a sum's flags word is neither 0 nor 1.
  static ErrorEnvelopeAccumulator from_state(const State& state);

 private:
  struct Cell {
    ExactSum e;      ///< [unit]  Σ_r e
    ExactSum e2;     ///< [unit²] Σ_r e²
    ExactSum sigma;  ///< [unit]  Σ_r σ
  };
  int states_;
  std::vector<Cell> cells_;  ///< epoch-major: cells_[k * states_ + i]
  std::vector<std::int64_t> count_;
  std::vector<std::int64_t> last_run_;
};

}  // namespace navmc::analysis
