#pragma once
/// @file unscented.hpp
/// The sigma-point spread of the unscented filter (ins_ukf.hpp): the scaled unscented
/// transform of Julier (2002) with Wan & van der Merwe's weights (2000). For an
/// n-dimensional state, λ = α²(n + κ) − n; the 2n + 1 points are x̄ and x̄ ± √(n + λ)·(columns
/// of the Cholesky factor of P); the mean weights W0m = λ/(n + λ), the covariance weight
/// W0c = λ/(n + λ) + 1 − α² + β, and the others 1/(2(n + λ)).

#include <string>

namespace navmc::nav {

struct UnscentedParams {
  /// [-] spread of the points around the mean, (0, 1]. The default 1 with β = 2, κ = 0 gives
  /// λ = 0: every covariance weight ≥ 0, so the sigma-point covariance is positive
  /// semi-definite by construction (a small α makes W0c strongly negative).
  double alpha = 1.0;
  double beta = 2.0;    ///< [-] prior knowledge of the distribution (2: Gaussian), ≥ 0
  double kappa = 0.0;   ///< [-] secondary scaling; n + κ must be > 0
  /// Throws ConfigError naming `prefix.alpha|beta|kappa` and the rule, for a state of n.
  void validate(int n, const std::string& prefix = "unscented") const;
};

}  // namespace navmc::nav
