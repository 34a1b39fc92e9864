#include "nav/aiding_error.hpp"

#include <cmath>

#include "core/error.hpp"

namespace navmc::nav {

const char* to_string(AidingErrorUse u) {
  switch (u) {
    case AidingErrorUse::estimated: return "estimated";
    case AidingErrorUse::considered: return "considered";
  }
  return "unknown";
}

void AidingErrorConfig::validate(const std::string& prefix) const {
  require(dim() <= kMaxAidingErrorStates, prefix, dim(), "aiding-error states exceed kMaxAidingErrorStates = 32");
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const AidingErrorGroup& a = groups[g];
    const std::string p = prefix + "." + a.block;
    const bool clock = a.dynamics == AidingErrorDynamics::clock;
    require(a.size >= 1 && (!clock || a.size == 2) && (a.type < 0 || a.size == 3), p + ".size", a.size,
            "must be 3 for a measurement type's group, 2 for a clock, >= 1 otherwise");
    require(static_cast<int>(a.sigma.size()) == a.size, p + ".sigma", static_cast<double>(a.sigma.size()),
            "must have one sigma per state");
    for (int i = 0; i < a.size; ++i) {
      const double s = a.sigma[static_cast<std::size_t>(i)];
      require(std::isfinite(s) && s > 0.0, p + ".sigma[" + std::to_string(i) + "]", s, "must be finite and positive");
    }
    if (clock) {
      require(std::isfinite(a.clock_psd_bias) && a.clock_psd_bias >= 0.0, p + ".clock_psd_bias", a.clock_psd_bias,
              "must be finite and >= 0");
      require(std::isfinite(a.clock_psd_drift) && a.clock_psd_drift >= 0.0, p + ".clock_psd_drift",
              a.clock_psd_drift, "must be finite and >= 0");
    } else {
      require(a.tau_s > 0.0, p + ".tau_s", a.tau_s, "must be positive (+inf: a random constant)");
    }
    for (std::size_t h = 0; h < g; ++h) {
      require(a.type < 0 || groups[h].type != a.type, p + ".type", a.type, "has another aiding-error group already");
    }
  }
}

const char* to_string(AidingErrorModel m) {
  switch (m) {
    case AidingErrorModel::white: return "white";
    case AidingErrorModel::inflated: return "inflated";
    case AidingErrorModel::augmented: return "augmented";
    case AidingErrorModel::schmidt: return "schmidt";
  }
  return "unknown";
}

void AidingErrorAssumption::validate(const std::string& prefix) const {
  require(std::isfinite(white_fraction) && white_fraction > 0.0 && white_fraction <= 1.0,
          prefix + ".white_fraction", white_fraction, "must be in (0, 1]");
  require(std::isfinite(aiding_period_s) && aiding_period_s > 0.0, prefix + ".aiding_period_s", aiding_period_s,
          "must be positive");
  for (const CorrelatedError& e : errors) {
    require(e.tau_s >= 0.0, prefix + ".tau_s", e.tau_s, "must be >= 0 (0: white, inf: constant)");
    require(model != AidingErrorModel::inflated || std::isfinite(e.tau_s), prefix + ".tau_s", e.tau_s,
            "must be finite for the inflated model (a random constant does not average out)");
  }
}

double AidingErrorAssumption::r_factor(AidingQuantity q) const {
  const CorrelatedError& e = errors[static_cast<std::size_t>(q)];
  if (e.tau_s == 0.0) return 1.0;  // white: its reported covariance as it is, whatever the model
  switch (model) {
    case AidingErrorModel::white: return 1.0;
    case AidingErrorModel::inflated: {
      if (e.tau_s == 0.0) return 1.0;
      const double phi = std::exp(-aiding_period_s / e.tau_s);
      return (1.0 + phi) / (1.0 - phi);
    }
    case AidingErrorModel::augmented:
    case AidingErrorModel::schmidt: return white_fraction;
  }
  return 1.0;
}

}  // namespace navmc::nav
