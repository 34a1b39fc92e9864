#pragma once
/// @file gauss_markov.hpp
/// A three-axis first-order Gauss–Markov (discrete AR(1)) error process, the building block
/// of the statistical sensor-error models (GNSS fixes, the statistical EGI).
///
/// Per axis i, sampled every dt (the exact discretization of ẋ = −x/τ + w, w white with PSD
/// 2σ²/τ; Brown & Hwang, *Introduction to Random Signals and Applied Kalman Filtering*, 4th
/// ed., 2012, on Gauss–Markov processes; Gelb, *Applied Optimal Estimation*, 1974, ch. 3):
///
///     x_0     = σ_i w_0                              (stationary start, x_0 ~ N(0, σ_i²))
///     x_{k+1} = φ x_k + σ_i √(1 − φ²) w_{k+1},       φ = exp(−dt/τ),  w ~ N(0, 1)
///
/// so Var x_k = σ_i² for every k and Corr(x_k, x_{k+1}) = φ. The limits are explicit:
///  - τ = 0:    φ = 0, white noise, x_k = σ_i w_k at every step;
///  - τ = +∞:   φ = 1, a random constant, x_k = x_0 = σ_i w_0 for the whole run.
/// √(1 − φ²) is formed as √(−expm1(−2 dt/τ)) so that long correlation times keep their
/// precision.
///
/// Random numbers: every call to next() draws exactly three normals, in the order x, y, z,
/// whatever σ and τ are (so the stream position never depends on the configuration). The
/// first call returns x_0; each later call advances one step of dt. No allocation.

#include <cmath>
#include <string>

#include "core/error.hpp"
#include "core/random.hpp"
#include "core/types.hpp"

namespace navmc::nav {

/// Throws ConfigError naming `field[i]` unless every component of a σ vector is finite and >= 0.
inline void require_sigma3(const Vec3& v, const char* field) {
  for (int i = 0; i < 3; ++i) {
    require(std::isfinite(v[i]) && v[i] >= 0.0, std::string(field) + "[" + std::to_string(i) + "]", v[i],
            "must be finite and >= 0");
  }
}

class GaussMarkov3 {
 public:
  /// A zero process (σ = 0): next() returns zeros (and still draws its three normals).
  GaussMarkov3() = default;

  /// σ per axis [unit of x], correlation time τ [s] (0 = white, +inf = random constant),
  /// sample interval dt [s]. Throws ConfigError naming `<name>.sigma[i]`, `<name>.tau_s` or
  /// `<name>.dt_s` (the caller's field names go in `name`) unless every σ is finite and
  /// >= 0, τ is >= 0 (not NaN; +inf allowed) and dt is finite and > 0.
  GaussMarkov3(const Vec3& sigma, double tau_s, double dt_s, const std::string& name = "gauss_markov")
      : sigma_(sigma), tau_s_(tau_s), dt_s_(dt_s) {
    validate(sigma, tau_s, dt_s, name);
    if (tau_s == 0.0) {
      phi_ = 0.0;
      drive_ = 1.0;
    } else if (std::isinf(tau_s)) {
      phi_ = 1.0;
      drive_ = 0.0;
    } else {
      phi_ = std::exp(-dt_s / tau_s);
      drive_ = std::sqrt(-std::expm1(-2.0 * dt_s / tau_s));  // √(1 − φ²)
    }
  }

  /// The checks the constructor makes, for configs that validate before constructing.
  static void validate(const Vec3& sigma, double tau_s, double dt_s, const std::string& name) {
    for (int i = 0; i < 3; ++i) {
      require(std::isfinite(sigma[i]) && sigma[i] >= 0.0, name + ".sigma[" + std::to_string(i) + "]",
              sigma[i], "must be finite and >= 0");
    }
    require(!std::isnan(tau_s) && tau_s >= 0.0, name + ".tau_s", tau_s,
            "must be >= 0 (0 = white noise, inf = random constant)");
    require(std::isfinite(dt_s) && dt_s > 0.0, name + ".dt_s", dt_s, "must be a finite, positive sample interval");
  }

  /// x_0 on the first call, then x_{k+1} from x_k (three normals per call, x then y then z).
  Vec3 next(RandomStream& s) {
    const double w0 = s.normal();
    const double w1 = s.normal();
    const double w2 = s.normal();
    const Vec3 w(w0, w1, w2);
    if (!started_) {
      x_ = sigma_.cwiseProduct(w);
      started_ = true;
    } else {
      x_ = phi_ * x_ + drive_ * sigma_.cwiseProduct(w);
    }
    return x_;
  }

  /// The value returned by the last next() (zero before the first).
  const Vec3& current() const { return x_; }
  /// Forget the state: the next call draws a fresh stationary x_0.
  void restart() {
    started_ = false;
    x_.setZero();
  }

  const Vec3& sigma() const { return sigma_; }    ///< [unit of x] stationary σ per axis
  double tau_s() const { return tau_s_; }         ///< [s] correlation time
  double dt_s() const { return dt_s_; }           ///< [s] sample interval
  double phi() const { return phi_; }             ///< [-] lag-one correlation exp(−dt/τ)

 private:
  Vec3 sigma_ = Vec3::Zero();
  double tau_s_ = 0.0;
  double dt_s_ = 1.0;
  double phi_ = 0.0;     ///< exp(−dt/τ)
  double drive_ = 1.0;   ///< √(1 − φ²)
  Vec3 x_ = Vec3::Zero();
  bool started_ = false;
};

}  // namespace navmc::nav
