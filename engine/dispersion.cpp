/// @file dispersion.cpp
/// Dispersion quantiles, validation and the Monte Carlo / Latin hypercube / grid samplers.
/// See dispersion.hpp for the stream layout and the vector and grid conventions.

#include "engine/dispersion.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>

#include "core/error.hpp"
#include "core/random.hpp"

namespace navmc::engine {
namespace {

/// Φ(x), the standard normal CDF; accurate in the lower tail (erfc of a positive argument).
double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::numbers::sqrt2); }
/// Q(x) = 1 − Φ(x); accurate in the upper tail.
double normal_ccdf(double x) { return 0.5 * std::erfc(x / std::numbers::sqrt2); }

/// normal_quantile on p kept inside the open interval (rounding of p = a + u·m can reach
/// 0 or 1 exactly at the ends).
double safe_normal_quantile(double p) {
  constexpr double kMin = std::numeric_limits<double>::denorm_min();
  constexpr double kMax = 1.0 - std::numeric_limits<double>::epsilon() / 2.0;
  return normal_quantile(std::clamp(p, kMin, kMax));
}

void require_finite(double v, const std::string& field) {
  require(std::isfinite(v), field, v, "must be a finite number");
}
void require_sigma(double sigma, const std::string& field) {
  require_finite(sigma, field);
  require(sigma >= 0.0, field, sigma, "must be >= 0");
}
void require_unit(double u) {
  if (!(u > 0.0 && u < 1.0)) {
    throw ConfigError("u", to_error_string(u), "quantile probability must be in (0, 1)");
  }
}

/// Uniform integer in [0, n) (n ≥ 1) from 64-bit words, by rejection: unbiased.
std::uint64_t uniform_below(RandomStream& s, std::uint64_t n) {
  const std::uint64_t threshold = (0 - n) % n;  // 2⁶⁴ mod n: the words to reject
  for (;;) {
    const std::uint64_t x = s.next_u64();
    if (x >= threshold) return x % n;
  }
}

std::string quoted_field(const std::string& target) { return "dispersions.\"" + target + "\""; }

/// `field` + `name`, plus `[component]` for one component of a vector dispersion
/// (`dispersions."lever_arm".normal.sigma[1]`, as in the campaign file's vector form).
std::string leaf(const std::string& field, const char* name, int component) {
  std::string f = field + name;
  if (component >= 0) f += "[" + std::to_string(component) + "]";
  return f;
}

}  // namespace

// ---- distributions --------------------------------------------------------------------

void Fixed::validate(const std::string& field, int component) const {
  require_finite(value, leaf(field, ".fixed", component));
}
double Fixed::quantile(double /*u*/) const { return value; }

void Uniform::validate(const std::string& field, int component) const {
  const std::string f_lo = leaf(field, ".uniform", component) + "[0]";
  const std::string f_hi = leaf(field, ".uniform", component) + "[1]";
  require_finite(lo, f_lo);
  require_finite(hi, f_hi);
  require(lo < hi, f_hi, hi, ("must be greater than lo = " + to_error_string(lo)).c_str());
}
double Uniform::quantile(double u) const { return std::clamp(lo + u * (hi - lo), lo, hi); }

void Normal::validate(const std::string& field, int component) const {
  require_finite(mean, leaf(field, ".normal.mean", component));
  require_sigma(sigma, leaf(field, ".normal.sigma", component));
}
double Normal::quantile(double u) const { return mean + sigma * safe_normal_quantile(u); }

void TruncatedNormal::validate(const std::string& field, int component) const {
  const std::string f = field + ".truncated_normal";
  require_finite(mean, leaf(f, ".mean", component));
  require_sigma(sigma, leaf(f, ".sigma", component));
  require(sigma > 0.0, leaf(f, ".sigma", component), sigma, "must be > 0 for a truncated normal");
  require(!std::isnan(lo), leaf(f, ".lo", component), lo, "must be a number (or -inf)");
  require(!std::isnan(hi), leaf(f, ".hi", component), hi, "must be a number (or +inf)");
  require(lo < hi, leaf(f, ".hi", component), hi,
          ("must be greater than lo = " + to_error_string(lo)).c_str());
  const double a = (lo - mean) / sigma;
  const double b = (hi - mean) / sigma;
  const double mass = a > 0.0 ? normal_ccdf(a) - normal_ccdf(b) : normal_cdf(b) - normal_cdf(a);
  if (!(mass > 0.0)) {
    throw ConfigError(component >= 0 ? f + "[" + std::to_string(component) + "]" : f,
                      "[" + to_error_string(lo) + ", " + to_error_string(hi) + "]",
                      "truncation interval holds no representable probability mass of N(" +
                          to_error_string(mean) + ", " + to_error_string(sigma) + "^2)");
  }
}
double TruncatedNormal::quantile(double u) const {
  const double a = (lo - mean) / sigma;
  const double b = (hi - mean) / sigma;
  double z;
  if (a > 0.0) {
    // Both bounds above the mean: work on the upper tail, Q(z) = Q(a) − u (Q(a) − Q(b)),
    // and Q⁻¹(q) = −Φ⁻¹(q) keeps full relative accuracy where Φ(z) rounds to 1.
    const double qa = normal_ccdf(a);
    const double qb = normal_ccdf(b);
    z = -safe_normal_quantile(qa - u * (qa - qb));
  } else {
    const double pa = normal_cdf(a);
    const double pb = normal_cdf(b);
    z = safe_normal_quantile(pa + u * (pb - pa));
  }
  return std::clamp(mean + sigma * z, lo, hi);
}

void LogNormal::validate(const std::string& field, int component) const {
  require_finite(mu, leaf(field, ".lognormal.mu", component));
  require_sigma(sigma, leaf(field, ".lognormal.sigma", component));
}
double LogNormal::quantile(double u) const { return std::exp(mu + sigma * safe_normal_quantile(u)); }

void Choice::validate(const std::string& field, int /*component*/) const {
  require(!options.empty(), field + ".choice", "[]", "must list at least one option");
  require(weights.size() == options.size(), field + ".weights", weights.size(),
          ("must have one weight per option (" + std::to_string(options.size()) + ")").c_str());
  double sum = 0.0;
  for (std::size_t k = 0; k < weights.size(); ++k) {
    const std::string f = field + ".weights[" + std::to_string(k) + "]";
    require_finite(weights[k], f);
    require(weights[k] >= 0.0, f, weights[k], "must be >= 0");
    sum += weights[k];
  }
  require(sum > 0.0 && std::isfinite(sum), field + ".weights", sum,
          "must have a positive, finite sum");
  for (std::size_t k = 0; k < options.size(); ++k) {
    require(!options[k].empty(), field + ".choice[" + std::to_string(k) + "]", "\"\"",
            "must not be empty");
  }
}
std::size_t Choice::quantile(double u) const {
  double sum = 0.0;
  for (double w : weights) sum += w;
  const double target = u * sum;  // compare unnormalized: c_k·sum vs u·sum
  double cum = 0.0;
  std::size_t last_positive = 0;
  for (std::size_t k = 0; k < weights.size(); ++k) {
    if (weights[k] > 0.0) last_positive = k;
    cum += weights[k];
    if (weights[k] > 0.0 && target < cum) return k;
  }
  return last_positive;  // u·sum rounded up to the total
}

void UniformTime::validate(const std::string& field, int /*component*/) const {
  require(t0_ns < t1_ns, field + ".uniform_time[1]", t1_ns,
          ("must be later than t0_ns = " + std::to_string(t0_ns)).c_str());
}
std::int64_t UniformTime::quantile(double u) const {
  const std::uint64_t span = static_cast<std::uint64_t>(t1_ns) - static_cast<std::uint64_t>(t0_ns);
  const long double off = std::floor(static_cast<long double>(u) * static_cast<long double>(span));
  std::uint64_t k = off <= 0.0L ? 0 : static_cast<std::uint64_t>(off);
  k = std::min(k, span - 1);
  return static_cast<std::int64_t>(static_cast<std::uint64_t>(t0_ns) + k);
}

void GridValues::validate(const std::string& field, int /*component*/) const {
  require(!values.empty(), field + ".grid", "[]", "must list at least one value");
  for (std::size_t k = 0; k < values.size(); ++k) {
    require_finite(values[k], field + ".grid[" + std::to_string(k) + "]");
  }
}
double GridValues::quantile(double u) const {
  const auto n = values.size();
  const auto k = static_cast<std::size_t>(std::floor(u * static_cast<double>(n)));
  return values[std::min(k, n - 1)];
}

void Distribution::validate(const std::string& field, int component) const {
  std::visit([&](const auto& k) { k.validate(field, component); }, kind);
}

double Distribution::quantile(double u) const {
  require_unit(u);
  return std::visit([&](const auto& k) { return static_cast<double>(k.quantile(u)); }, kind);
}

const char* Distribution::name() const {
  static constexpr const char* kNames[] = {"fixed",     "uniform", "normal",       "truncated_normal",
                                           "lognormal", "choice",  "uniform_time", "grid_values"};
  return kNames[kind.index()];
}

// ---- dispersions -----------------------------------------------------------------------

const Distribution& Dispersion::component(int c) const {
  return per_component.empty() ? dist : per_component.at(static_cast<std::size_t>(c));
}

Dispersion Dispersion::normal_vector(std::string target, const std::vector<double>& mean,
                                     const std::vector<double>& sigma) {
  Dispersion d;
  d.target = std::move(target);
  d.components = static_cast<int>(mean.size());
  d.per_axis = true;
  require(sigma.size() == mean.size(), quoted_field(d.target) + ".normal.sigma", sigma.size(),
          "must have as many entries as mean");
  for (std::size_t c = 0; c < mean.size(); ++c) d.per_component.push_back(Normal{mean[c], sigma[c]});
  if (!d.per_component.empty()) d.dist = d.per_component.front();
  return d;
}

std::string Dispersion::field() const { return quoted_field(target); }

void Dispersion::validate() const {
  const std::string f = field();
  require(!target.empty(), "dispersions", "\"\"", "a dispersion's target must not be empty");
  require(components >= 1, f + ".components", components, "must be >= 1");
  if (per_component.empty()) {
    dist.validate(f);
  } else {
    require(per_component.size() == static_cast<std::size_t>(components), f + ".per_component",
            per_component.size(),
            ("must have one distribution per component (" + std::to_string(components) + ")")
                .c_str());
    for (std::size_t c = 0; c < per_component.size(); ++c) {
        per_component[c].validate(f, static_cast<int>(c));
    }
  }
  for (int c = 0; c < components; ++c) {
    const auto& k = component(c).kind;
    const bool scalar_only = std::holds_alternative<Choice>(k) ||
                             std::holds_alternative<UniformTime>(k) ||
                             std::holds_alternative<GridValues>(k);
    require(!(scalar_only && components != 1), f + ".components", components,
            "choice, uniform_time and grid values are scalar: components must be 1");
  }
}

// ---- sampler ---------------------------------------------------------------------------

DispersionSampler::DispersionSampler(std::vector<Dispersion> dispersions, SamplingMethod method,
                                     std::uint64_t seed, std::uint64_t runs, int grid_repeats)
    : dispersions_(std::move(dispersions)),
      method_(method),
      seed_(seed),
      runs_(runs),
      grid_repeats_(grid_repeats) {
  grid_combinations_ = check(dispersions_, method, runs, grid_repeats);
  if (method_ == SamplingMethod::latin_hypercube) {
    permutations_.resize(dispersions_.size());
    for (std::size_t i = 0; i < dispersions_.size(); ++i) {
      RandomStream s(StreamKey{seed_, kLatinHypercubePermutationRun,
                               StreamSource::dispersion_sampling, static_cast<std::uint32_t>(i)});
      for (int c = 0; c < dispersions_[i].dimensions(); ++c) {
        std::vector<std::uint32_t> perm(runs);
        for (std::uint64_t k = 0; k < runs; ++k) perm[k] = static_cast<std::uint32_t>(k);
        for (std::uint64_t k = runs - 1; k > 0; --k) {  // Fisher–Yates
          std::swap(perm[k], perm[uniform_below(s, k + 1)]);
        }
        permutations_[i].push_back(std::move(perm));
      }
    }
  }
}

std::uint64_t DispersionSampler::check(const std::vector<Dispersion>& dispersions, SamplingMethod method,
                                       std::uint64_t runs, int grid_repeats) {
  require(runs >= 1, "runs", runs, "must be >= 1");
  require(dispersions.size() < (std::uint64_t{1} << 32), "dispersions", dispersions.size(),
          "at most 2^32 - 1 dispersions (the stream instance is 32-bit)");
  for (const auto& d : dispersions) d.validate();

  std::uint64_t combinations = 0;
  if (method == SamplingMethod::grid) {
    require(grid_repeats >= 1, "grid_repeats", grid_repeats, "must be >= 1");
    std::uint64_t product = 1;
    for (const auto& d : dispersions) {
      const auto& k = d.dist.kind;
      std::uint64_t n = 0;
      if (const auto* c = std::get_if<Choice>(&k)) n = c->options.size();
      if (const auto* g = std::get_if<GridValues>(&k)) n = g->values.size();
      require(n > 0 && d.per_component.empty(), d.field(), d.dist.name(),
              "grid sampling needs every dispersion to be a choice or a list of grid values");
      require(product <= std::numeric_limits<std::uint64_t>::max() / n, "runs", runs,
              "the grid has more than 2^64 combinations");
      product *= n;
    }
    combinations = product;
    const auto repeats = static_cast<std::uint64_t>(grid_repeats);
    const bool overflow = product > std::numeric_limits<std::uint64_t>::max() / repeats;
    require(!overflow && product * repeats == runs, "runs", runs,
            ("must equal the grid's " + std::to_string(product) + " combinations x " +
             std::to_string(repeats) + " repeats")
                .c_str());
  }

  if (method == SamplingMethod::latin_hypercube) {
    require(runs <= (std::uint64_t{1} << 32), "runs", runs,
            "Latin hypercube sampling supports at most 2^32 runs");
  }
  return combinations;
}

void DispersionSampler::check_run(std::uint64_t run) const {
  require(run < runs_, "run", run, ("must be < runs = " + std::to_string(runs_)).c_str());
}

std::vector<std::vector<double>> DispersionSampler::unit_samples(std::uint64_t run) const {
  check_run(run);
  std::vector<std::vector<double>> out(dispersions_.size());
  if (method_ == SamplingMethod::grid) return out;
  for (std::size_t i = 0; i < dispersions_.size(); ++i) {
    RandomStream s(StreamKey{seed_, run, StreamSource::dispersion_sampling,
                             static_cast<std::uint32_t>(i)});
    const int dims = dispersions_[i].dimensions();
    out[i].resize(static_cast<std::size_t>(dims));
    for (int c = 0; c < dims; ++c) {
      const double j = s.uniform();
      if (method_ == SamplingMethod::monte_carlo) {
        out[i][c] = j;
      } else {
        const double stratum = permutations_[i][c][run];
        const double u = (stratum + j) / static_cast<double>(runs_);
        // Keep u inside (0, 1) and inside its stratum despite rounding at j ≈ 1.
        const double top = std::nextafter((stratum + 1.0) / static_cast<double>(runs_), 0.0);
        out[i][c] = std::min(u, top);
      }
    }
  }
  return out;
}

SampledValue DispersionSampler::make_value(const Dispersion& d, const std::vector<double>& u) const {
  SampledValue v;
  v.target = d.target;
  v.values.resize(static_cast<std::size_t>(d.components));
  for (int c = 0; c < d.components; ++c) {
    const double uc = u[d.per_axis ? static_cast<std::size_t>(c) : 0];
    const Distribution& dist = d.component(c);
    if (const auto* ch = std::get_if<Choice>(&dist.kind)) {
      const std::size_t k = ch->quantile(uc);
      v.label = ch->options[k];
      v.values[c] = static_cast<double>(k);
    } else if (const auto* t = std::get_if<UniformTime>(&dist.kind)) {
      v.time_ns = t->quantile(uc);
      v.values[c] = static_cast<double>(v.time_ns);
    } else {
      v.values[c] = dist.quantile(uc);
    }
  }
  return v;
}

std::vector<SampledValue> DispersionSampler::sample_grid(std::uint64_t run) const {
  std::uint64_t n = run / static_cast<std::uint64_t>(grid_repeats_);
  std::vector<SampledValue> out;
  out.reserve(dispersions_.size());
  for (const auto& d : dispersions_) {  // first dispersion varies fastest
    SampledValue v;
    v.target = d.target;
    if (const auto* ch = std::get_if<Choice>(&d.dist.kind)) {
      const std::uint64_t k = n % ch->options.size();
      n /= ch->options.size();
      v.label = ch->options[k];
      v.values = {static_cast<double>(k)};
    } else {
      const auto& g = std::get<GridValues>(d.dist.kind);
      const std::uint64_t k = n % g.values.size();
      n /= g.values.size();
      v.values = {g.values[k]};
    }
    out.push_back(std::move(v));
  }
  return out;
}

std::vector<SampledValue> DispersionSampler::sample(std::uint64_t run) const {
  check_run(run);
  if (method_ == SamplingMethod::grid) return sample_grid(run);
  const auto u = unit_samples(run);
  std::vector<SampledValue> out;
  out.reserve(dispersions_.size());
  for (std::size_t i = 0; i < dispersions_.size(); ++i) out.push_back(make_value(dispersions_[i], u[i]));
  return out;
}

std::vector<SampledValue> sample_run(const std::vector<Dispersion>& dispersions,
                                     SamplingMethod method, std::uint64_t seed, std::uint64_t run,
                                     std::uint64_t runs, int grid_repeats) {
  return DispersionSampler(dispersions, method, seed, runs, grid_repeats).sample(run);
}

}  // namespace navmc::engine
