#include "analysis/consistency.hpp"

#include <boost/math/distributions/chi_squared.hpp>

#include <algorithm>
#include <string>

#include "core/error.hpp"

namespace navmc::analysis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void require_probability(double p) {
  require(std::isfinite(p) && p > 0.0 && p < 1.0, "probability", p, "must be in the open interval (0, 1)");
}

/// The norm of row k of a block of `size` columns starting at column c0.
double row_norm(const Eigen::Ref<const Eigen::MatrixXd>& m, Eigen::Index k, Eigen::Index c0, Eigen::Index size) {
  return size == 3 ? m.block<1, 3>(k, c0).norm() : m.block(k, c0, 1, size).norm();
}

BlockErrorStats stats_of_block(const Eigen::Ref<const Eigen::MatrixXd>& m, Eigen::Index c0, Eigen::Index size) {
  CompensatedSum sum_sq;
  double max = 0.0;
  bool any_nan = false;
  double n = 0.0;
  for (Eigen::Index k = 0; k < m.rows(); ++k) {
    n = row_norm(m, k, c0, size);
    sum_sq.add(n * n);
    if (std::isnan(n)) any_nan = true;
    if (n > max) max = n;
  }
  BlockErrorStats s;
  s.rms = std::sqrt(sum_sq.value() / static_cast<double>(m.rows()));
  s.final = n;
  s.max = any_nan ? kNaN : max;
  return s;
}

void check_run(std::int64_t run) { require(run >= 0, "run", run, "must be >= 0"); }

/// ExactSum::from_words at in[0 … kWords−1], a ConfigError naming `state` (with the index of
/// the sum in the state) if its flags word is bad.
ExactSum sum_from_state(const std::uint64_t* in, std::size_t index) {
  try {
    return ExactSum::from_words(in);
  } catch (const ConfigError& e) {
    throw ConfigError("state", "sum " + std::to_string(index), e.what());
  }
}

}  // namespace

void nees_blocks(const Eigen::Ref<const Eigen::VectorXd>& e, const Eigen::Ref<const Eigen::MatrixXd>& P,
                 const StateLayout& layout, std::span<double> out) {
  require(out.size() == static_cast<std::size_t>(layout.num_blocks()), "out.size()", out.size(),
          "must be the layout's number of blocks");
  for (int b = 0; b < layout.num_blocks(); ++b) {
    const StateBlock& blk = layout.block(b);
    try {
      if (blk.size == 3) {  // the common block: fixed-size storage and factorization
        const Eigen::Matrix<double, 3, 1> eb = e.segment<3>(blk.offset);
        const Eigen::Matrix<double, 3, 3> Pb = P.block<3, 3>(blk.offset, blk.offset);
        out[static_cast<std::size_t>(b)] = nees<3>(eb, Pb);
      } else {
        out[static_cast<std::size_t>(b)] =
            nees_dynamic(e.segment(blk.offset, blk.size), P.block(blk.offset, blk.offset, blk.size, blk.size));
      }
    } catch (const std::domain_error& err) {
      throw std::domain_error("nees_blocks: block " + blk.name + ": " + err.what());
    }
  }
}

double nees_dynamic(const Eigen::Ref<const Eigen::VectorXd>& e, const Eigen::Ref<const Eigen::MatrixXd>& P) {
  if (e.size() == kInsErrorStates && P.rows() == kInsErrorStates && P.cols() == kInsErrorStates) {
    // The inertial error state: fixed-size storage and factorization (the filters' own).
    const Eigen::Matrix<double, kInsErrorStates, 1> ef = e;
    const Eigen::Matrix<double, kInsErrorStates, kInsErrorStates> Pf = P;
    return nees<kInsErrorStates>(ef, Pf);
  }
  if (e.size() <= kNeesCapacity && P.rows() == e.size() && P.cols() == e.size()) {
    // Up to the capacity (every layout of today's filters): fixed-capacity storage, no heap.
    using CapVec = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kNeesCapacity, 1>;
    using CapMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kNeesCapacity, kNeesCapacity>;
    const CapVec ev = e;
    const CapMat Pm = P;
    if (!Pm.allFinite() || !ev.allFinite()) throw std::domain_error("nees: non-finite entry in e or P");
    const Eigen::LLT<CapMat> llt(Pm);
    if (llt.info() != Eigen::Success) throw std::domain_error("nees: P is not positive definite");
    return llt.matrixL().solve(ev).squaredNorm();
  }
  const Eigen::VectorXd ev = e;
  const Eigen::MatrixXd Pm = P;
  return nees<Eigen::Dynamic>(ev, Pm);
}

ChiSquareBounds average_chi2_bounds(int dof, std::int64_t runs, double probability) {
  require(dof >= 1, "dof", dof, "must be >= 1");
  require(runs >= 1, "runs", runs, "must be >= 1");
  require_probability(probability);
  const double n = static_cast<double>(runs);
  const boost::math::chi_squared chi(static_cast<double>(dof) * n);
  return {boost::math::quantile(chi, 0.5 * (1.0 - probability)) / n,
          boost::math::quantile(chi, 0.5 * (1.0 + probability)) / n};
}

ConvergenceResult convergence_time(std::span<const double> t_s, std::span<const double> error,
                                   std::span<const double> sigma, double threshold) {
  require(std::isfinite(threshold) && threshold > 0.0, "threshold", threshold, "must be finite and > 0");
  require(error.size() == t_s.size(), "error.size()", error.size(), "must equal t_s.size()");
  require(sigma.size() == t_s.size(), "sigma.size()", sigma.size(), "must equal t_s.size()");
  for (std::size_t k = 0; k < t_s.size(); ++k) {
    const std::string at = "[" + std::to_string(k) + "]";
    require(std::isfinite(t_s[k]), "t_s" + at, t_s[k], "must be finite");
    if (k > 0) require(t_s[k] > t_s[k - 1], "t_s" + at, t_s[k], "must be greater than the previous time");
    require(!(sigma[k] < 0.0), "sigma" + at, sigma[k], "must be >= 0");
  }
  const auto by_cov = [&](std::size_t k) { return std::isfinite(sigma[k]) && 3.0 * sigma[k] <= threshold; };
  const auto by_err = [&](std::size_t k) {
    const double a = std::abs(error[k]);
    return std::isfinite(a) && std::isfinite(sigma[k]) && a <= threshold && a <= 3.0 * sigma[k];
  };
  // The first epoch of the final run of epochs satisfying `cond`, scanning back from the end.
  const auto first_of_final_run = [&](auto cond, double& time, bool& flag) {
    std::size_t k = t_s.size();
    while (k > 0 && cond(k - 1)) --k;
    flag = k < t_s.size();
    time = flag ? t_s[k] : kNaN;
  };
  ConvergenceResult r;
  first_of_final_run(by_cov, r.by_covariance_s, r.converged_by_covariance);
  first_of_final_run(by_err, r.by_error_s, r.converged_by_error);
  return r;
}

BlockErrorStats block_error_stats(const Eigen::Ref<const Eigen::MatrixXd>& errors) {
  require(errors.rows() >= 1, "errors.rows()", errors.rows(), "must be >= 1");
  require(errors.cols() == 3, "errors.cols()", errors.cols(), "must be 3");
  return stats_of_block(errors, 0, 3);
}

std::vector<BlockErrorStats> block_error_stats_all(const Eigen::Ref<const Eigen::MatrixXd>& errors,
                                                   const StateLayout& layout) {
  require(errors.rows() >= 1, "errors.rows()", errors.rows(), "must be >= 1");
  require(errors.cols() == layout.dim(), "errors.cols()", errors.cols(), "must be the layout's dimension");
  std::vector<BlockErrorStats> out;
  out.reserve(static_cast<std::size_t>(layout.num_blocks()));
  for (const StateBlock& b : layout.blocks()) out.push_back(stats_of_block(errors, b.offset, b.size));
  return out;
}

// ---------------------------------------------------------------------------------------
EpochAccumulator::EpochAccumulator(std::int64_t epochs) {
  require(epochs >= 0, "epochs", epochs, "must be >= 0");
  const auto n = static_cast<std::size_t>(epochs);
  sum_.resize(n);
  count_.assign(n, 0);
  last_run_.assign(n, -1);
}

void EpochAccumulator::add(std::int64_t run, std::int64_t epoch_index, double value) {
  check_run(run);
  require(epoch_index >= 0 && epoch_index < epochs(), "epoch_index", epoch_index,
          "must be in [0, epochs)");
  require(std::isfinite(value) && value >= 0.0, "value", value, "must be finite and >= 0 (a χ² statistic)");
  const auto k = static_cast<std::size_t>(epoch_index);
  require(last_run_[k] != run, "run", run, "already added a value at this epoch");
  sum_[k].add(value);
  ++count_[k];
  last_run_[k] = run;
}

void EpochAccumulator::add_run(std::int64_t run, std::span<const double> values) {
  require(static_cast<std::int64_t>(values.size()) <= epochs(), "values.size()", values.size(),
          "must be <= epochs");
  for (std::size_t k = 0; k < values.size(); ++k) add(run, static_cast<std::int64_t>(k), values[k]);
}

void EpochAccumulator::merge(const EpochAccumulator& other) {
  require(other.epochs() == epochs(), "other", other.epochs(), "must have the same number of epochs");
  for (std::size_t k = 0; k < sum_.size(); ++k) {
    sum_[k].merge(other.sum_[k]);
    count_[k] += other.count_[k];
    last_run_[k] = std::max(last_run_[k], other.last_run_[k]);
  }
}

EpochChi2Stats EpochAccumulator::finalize(int dof, double probability) const {
  require(dof >= 1, "dof", dof, "must be >= 1");
  require_probability(probability);
  const std::size_t n = sum_.size();
  EpochChi2Stats s;
  s.dof = dof;
  s.probability = probability;
  s.average.assign(n, kNaN);
  s.runs = count_;
  s.lo.assign(n, kNaN);
  s.hi.assign(n, kNaN);
  s.inside.assign(n, 0);
  std::int64_t inside = 0;
  std::int64_t cached_runs = 0;  // the quantiles depend on N only; N rarely changes between epochs
  ChiSquareBounds cached{};
  for (std::size_t k = 0; k < n; ++k) {
    if (count_[k] == 0) continue;
    if (count_[k] != cached_runs) {
      cached = average_chi2_bounds(dof, count_[k], probability);
      cached_runs = count_[k];
    }
    s.average[k] = sum_[k].value() / static_cast<double>(count_[k]);
    s.lo[k] = cached.lo;
    s.hi[k] = cached.hi;
    s.inside[k] = (s.average[k] >= cached.lo && s.average[k] <= cached.hi) ? 1 : 0;
    inside += s.inside[k];
    ++s.epochs_with_data;
  }
  s.fraction_inside =
      s.epochs_with_data > 0 ? static_cast<double>(inside) / static_cast<double>(s.epochs_with_data) : kNaN;
  return s;
}

EpochAccumulator::State EpochAccumulator::state() const {
  State st;
  st.words.resize(ExactSum::kWords * sum_.size());
  for (std::size_t k = 0; k < sum_.size(); ++k) sum_[k].write_words(&st.words[ExactSum::kWords * k]);
  st.count = count_;
  st.last_run = last_run_;
  return st;
}

EpochAccumulator EpochAccumulator::from_state(const State& st) {
  const std::size_t n = st.count.size();
  require(st.words.size() == ExactSum::kWords * n && st.last_run.size() == n, "state", st.words.size(),
          "needs 7 sum words (ExactSum::kWords), 1 count and 1 last run per epoch");
  EpochAccumulator a(static_cast<std::int64_t>(n));
  for (std::size_t k = 0; k < n; ++k) a.sum_[k] = sum_from_state(&st.words[ExactSum::kWords * k], k);
  a.count_ = st.count;
  a.last_run_ = st.last_run;
  return a;
}

// ---------------------------------------------------------------------------------------
ErrorEnvelopeAccumulator::ErrorEnvelopeAccumulator(std::int64_t epochs, int states) : states_(states) {
  require(epochs >= 0, "epochs", epochs, "must be >= 0");
  require(states >= 1, "states", states, "must be >= 1");
  const auto n = static_cast<std::size_t>(epochs);
  cells_.resize(n * static_cast<std::size_t>(states));
  count_.assign(n, 0);
  last_run_.assign(n, -1);
}

void ErrorEnvelopeAccumulator::add(std::int64_t run, std::int64_t epoch_index, std::span<const double> error,
                                   std::span<const double> sigma) {
  check_run(run);
  require(epoch_index >= 0 && epoch_index < epochs(), "epoch_index", epoch_index, "must be in [0, epochs)");
  const auto m = static_cast<std::size_t>(states_);
  require(error.size() == m, "error.size()", error.size(), "must equal states");
  require(sigma.size() == m, "sigma.size()", sigma.size(), "must equal states");
  for (std::size_t i = 0; i < m; ++i) {  // the field names are built only on failure
    if (!std::isfinite(error[i])) require(false, "error[" + std::to_string(i) + "]", error[i], "must be finite");
    if (!(std::isfinite(sigma[i]) && sigma[i] >= 0.0)) {
      require(false, "sigma[" + std::to_string(i) + "]", sigma[i], "must be finite and >= 0");
    }
  }
  const auto k = static_cast<std::size_t>(epoch_index);
  require(last_run_[k] != run, "run", run, "already added a value at this epoch");
  Cell* c = &cells_[k * m];
  for (std::size_t i = 0; i < m; ++i) {
    c[i].e.add(error[i]);
    c[i].e2.add(error[i] * error[i]);
    c[i].sigma.add(sigma[i]);
  }
  ++count_[k];
  last_run_[k] = run;
}

void ErrorEnvelopeAccumulator::add_run(std::int64_t run, const Eigen::Ref<const Eigen::MatrixXd>& errors,
                                       const Eigen::Ref<const Eigen::MatrixXd>& sigmas) {
  require(errors.rows() <= epochs(), "errors.rows()", errors.rows(), "must be <= epochs");
  require(errors.cols() == states_, "errors.cols()", errors.cols(), "must equal states");
  require(sigmas.rows() == errors.rows(), "sigmas.rows()", sigmas.rows(), "must equal errors.rows()");
  require(sigmas.cols() == states_, "sigmas.cols()", sigmas.cols(), "must equal states");
  Eigen::VectorXd e(states_), s(states_);
  for (Eigen::Index k = 0; k < errors.rows(); ++k) {
    e = errors.row(k).transpose();
    s = sigmas.row(k).transpose();
    add(run, k, std::span<const double>(e.data(), static_cast<std::size_t>(states_)),
        std::span<const double>(s.data(), static_cast<std::size_t>(states_)));
  }
}

void ErrorEnvelopeAccumulator::merge(const ErrorEnvelopeAccumulator& other) {
  require(other.epochs() == epochs(), "other", other.epochs(), "must have the same number of epochs");
  require(other.states_ == states_, "other", other.states_, "must have the same number of states");
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    cells_[i].e.merge(other.cells_[i].e);
    cells_[i].e2.merge(other.cells_[i].e2);
    cells_[i].sigma.merge(other.cells_[i].sigma);
  }
  for (std::size_t k = 0; k < count_.size(); ++k) {
    count_[k] += other.count_[k];
    last_run_[k] = std::max(last_run_[k], other.last_run_[k]);
  }
}

ErrorEnvelopeAccumulator::State ErrorEnvelopeAccumulator::state() const {
  constexpr std::size_t kW = ExactSum::kWords;
  State st;
  st.states = states_;
  st.words.resize(3 * kW * cells_.size());
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    std::uint64_t* out = &st.words[3 * kW * i];
    cells_[i].e.write_words(out);
    cells_[i].e2.write_words(out + kW);
    cells_[i].sigma.write_words(out + 2 * kW);
  }
  st.count = count_;
  st.last_run = last_run_;
  return st;
}

ErrorEnvelopeAccumulator ErrorEnvelopeAccumulator::from_state(const State& st) {
  const std::size_t n = st.count.size();
  require(st.states >= 1, "state", st.states, "states must be >= 1");
  const std::size_t cells = n * static_cast<std::size_t>(st.states);
  constexpr std::size_t kW = ExactSum::kWords;
  require(st.words.size() == 3 * kW * cells && st.last_run.size() == n, "state", st.words.size(),
          "needs 21 sum words (3 ExactSum::kWords) per epoch and state, 1 count and 1 last run per epoch");
  ErrorEnvelopeAccumulator a(static_cast<std::int64_t>(n), st.states);
  for (std::size_t i = 0; i < cells; ++i) {
    const std::uint64_t* in = &st.words[3 * kW * i];
    a.cells_[i].e = sum_from_state(in, 3 * i);
    a.cells_[i].e2 = sum_from_state(in + kW, 3 * i + 1);
    a.cells_[i].sigma = sum_from_state(in + 2 * kW, 3 * i + 2);
  }
  a.count_ = st.count;
  a.last_run_ = st.last_run;
  return a;
}

ErrorEnvelope ErrorEnvelopeAccumulator::finalize() const {
  const auto n = static_cast<Eigen::Index>(count_.size());
  ErrorEnvelope out;
  out.runs = count_;
  out.rms = Eigen::MatrixXd::Constant(n, states_, kNaN);
  out.mean_error = out.rms;
  out.mean_sigma = out.rms;
  for (Eigen::Index k = 0; k < n; ++k) {
    const std::int64_t N = count_[static_cast<std::size_t>(k)];
    if (N == 0) continue;
    const double n_runs = static_cast<double>(N);
    const Cell* c = &cells_[static_cast<std::size_t>(k) * static_cast<std::size_t>(states_)];
    for (int i = 0; i < states_; ++i) {
      out.rms(k, i) = std::sqrt(c[i].e2.value() / n_runs);
      out.mean_error(k, i) = c[i].e.value() / n_runs;
      out.mean_sigma(k, i) = c[i].sigma.value() / n_runs;
    }
  }
  return out;
}

}  // namespace navmc::analysis
