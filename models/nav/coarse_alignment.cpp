#include "nav/coarse_alignment.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "core/error.hpp"
#include "earth/wgs84.hpp"

namespace navmc::nav {
namespace {

using Mat37 = Eigen::Matrix<double, 3, 7>;
using Mat7 = Eigen::Matrix<double, 7, 7>;

/// [rad²] variance of a heading uniform on the circle: nothing known of it.
constexpr double kUniformHeadingVariance = std::numbers::pi * std::numbers::pi / 3.0;

bool finite_symmetric_psd_diagonal(const Mat3& M) {
  if (!M.allFinite()) return false;
  const double scale = M.cwiseAbs().maxCoeff();
  if ((M - M.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale) return false;
  return M.diagonal().minCoeff() >= 0.0;
}

bool nonneg_finite(double x) { return std::isfinite(x) && x >= 0.0; }

bool errors_ok(const AlignmentSensorErrors& e) {
  return finite_symmetric_psd_diagonal(e.accel_cov_b) && finite_symmetric_psd_diagonal(e.gyro_cov_b) &&
         nonneg_finite(e.accel_noise_density) && nonneg_finite(e.gyro_noise_density);
}

bool config_ok(const CoarseAlignmentConfig& c) {
  return c.max_heading_sigma_rad > 0.0 && c.min_specific_force_ratio > 0.0 && c.min_specific_force_ratio < 1.0;
}

Mat3 rot_y(double a) { return att::dcm_from_euler({0.0, a, 0.0}); }
Mat3 rot_z(double a) { return att::dcm_from_euler({0.0, 0.0, a}); }

/// [rad] yaw of C_b_n (3-2-1).
double yaw_of(const Mat3& C) { return std::atan2(C(1, 0), C(0, 0)); }

/// The covariance Σ of [δf_n, δω_n, δh] for the attitude C (body errors resolved in NED).
Mat7 error_covariance(const Mat3& C, const AlignmentSensorErrors& e, double T, double sigma_h) {
  const Mat3 P_f = e.accel_cov_b + (e.accel_noise_density * e.accel_noise_density / T) * Mat3::Identity();
  const Mat3 P_w = e.gyro_cov_b + (e.gyro_noise_density * e.gyro_noise_density / T) * Mat3::Identity();
  Mat7 S = Mat7::Zero();
  S.block<3, 3>(0, 0) = C * P_f * C.transpose();
  S.block<3, 3>(3, 3) = C * P_w * C.transpose();
  S(6, 6) = sigma_h * sigma_h;
  return S;
}

/// The map A of eq. 1–3 from [δf_n, δω_n, δh] to δψ_n, set up in the plumb-line frame l (z_l
/// along g_n, y_l east; C_l_n = R_y(β)), where eq. 1–2 hold exactly to first order, and rotated
/// to NED (with β = 0 it is eq. 1–3 as written in the header). The rows of δψ_l:
///   x: −δf_l,y / g,   y: +δf_l,x / g,
///   z (gyrocompass): (δψ_l,x Ω_l,z − δω_l,y) / Ω_l,x, from the vanishing east part of
///     δψ_l × ω_ie_l + δω_l with ω_ie_l = [Ω_l,x, 0, Ω_l,z];
///   z (external): such that the yaw row c = [tan θ cos ψ, tan θ sin ψ, 1] of C_b_n gives c·δψ_n = δh;
///   z (none): 0.
enum class HeadingRow { gyrocompass, external, none };
Mat37 error_map(const Mat3& C_l_n, double g, const Vec3& omega_ie_l, HeadingRow heading, const att::Euler321& e) {
  const Mat3 R = C_l_n.transpose();  // NED → l
  Mat37 L = Mat37::Zero();           // δψ_l
  L.block<1, 3>(0, 0) = -R.row(1) / g;
  L.block<1, 3>(1, 0) = R.row(0) / g;
  if (heading == HeadingRow::gyrocompass) {
    L.row(2) = L.row(0) * (omega_ie_l.z() / omega_ie_l.x());
    L.block<1, 3>(2, 3) -= R.row(1) / omega_ie_l.x();
    return C_l_n * L;
  }
  Mat37 A = C_l_n * L;
  if (heading == HeadingRow::external) {
    const Eigen::RowVector3d c(std::tan(e.pitch) * std::cos(e.yaw), std::tan(e.pitch) * std::sin(e.yaw), 1.0);
    Eigen::Matrix<double, 1, 7> z = -c * A;
    z(6) += 1.0;
    A += C_l_n.col(2) * (z / c.dot(C_l_n.col(2)));
  }
  return A;
}

Mat3 symmetric(const Mat3& P) { return 0.5 * (P + P.transpose()); }

}  // namespace

AlignmentSensorErrors AlignmentSensorErrors::from_sigmas(double accel_bias_sigma_mps2, double gyro_bias_sigma_radps,
                                                         double vrw_mps_per_rts, double arw_rad_per_rts) {
  AlignmentSensorErrors e;
  e.accel_cov_b = accel_bias_sigma_mps2 * accel_bias_sigma_mps2 * Mat3::Identity();
  e.gyro_cov_b = gyro_bias_sigma_radps * gyro_bias_sigma_radps * Mat3::Identity();
  e.accel_noise_density = vrw_mps_per_rts;
  e.gyro_noise_density = arw_rad_per_rts;
  return e;
}

void AlignmentSensorErrors::validate(const std::string& prefix) const {
  const char* rule = "must be finite and symmetric with a non-negative diagonal";
  require(finite_symmetric_psd_diagonal(accel_cov_b), prefix + ".accel_cov_b", accel_cov_b.norm(), rule);
  require(finite_symmetric_psd_diagonal(gyro_cov_b), prefix + ".gyro_cov_b", gyro_cov_b.norm(), rule);
  require(nonneg_finite(accel_noise_density), prefix + ".accel_noise_density", accel_noise_density,
          "must be finite and >= 0");
  require(nonneg_finite(gyro_noise_density), prefix + ".gyro_noise_density", gyro_noise_density,
          "must be finite and >= 0");
}

void CoarseAlignmentConfig::validate() const {
  require(max_heading_sigma_rad > 0.0, "max_heading_sigma_rad", max_heading_sigma_rad, "must be > 0 (+inf accepts any)");
  require(min_specific_force_ratio > 0.0 && min_specific_force_ratio < 1.0, "min_specific_force_ratio",
          min_specific_force_ratio, "must be in (0, 1)");
}

const char* to_string(GyrocompassStatus s) {
  switch (s) {
    case GyrocompassStatus::accepted: return "gyrocompassing accepted";
    case GyrocompassStatus::sigma_above_limit:
      return "predicted heading sigma above the limit: the gyros' errors are too large against the horizontal "
             "Earth rate";
    case GyrocompassStatus::no_horizontal_earth_rate: return "at a pole: no horizontal Earth rate";
    case GyrocompassStatus::not_attempted: return "not attempted (external heading only)";
    case GyrocompassStatus::not_levelled: return "not levelled: the mean specific force is far below gravity";
  }
  return "unknown";
}

const char* to_string(HeadingSource s) {
  switch (s) {
    case HeadingSource::gyrocompass: return "gyrocompass";
    case HeadingSource::external: return "external";
    case HeadingSource::none: return "none";
  }
  return "unknown";
}

CoarseAlignment coarse_align(const AlignmentSums& sums, const earth::Lla& site, const AlignmentSensorErrors& errors,
                             const CoarseAlignmentConfig& cfg, const std::optional<ExternalHeading>& external) {
  // Input rules, checked without building strings unless one is broken.
  const double T = sums.duration_s;
  if (!(std::isfinite(T) && T > 0.0)) throw ConfigError("sums.duration_s", to_error_string(T), "must be finite and > 0");
  if (!sums.dv_ib_b.allFinite())
    throw ConfigError("sums.dv_ib_b", to_error_string(sums.dv_ib_b.norm()), "must be finite");
  if (!sums.dtheta_ib_b.allFinite())
    throw ConfigError("sums.dtheta_ib_b", to_error_string(sums.dtheta_ib_b.norm()), "must be finite");
  if (!(std::isfinite(site.lat) && std::abs(site.lat) <= 0.5 * std::numbers::pi))
    throw ConfigError("site.lat", to_error_string(site.lat), "must be in [-pi/2, pi/2]");
  if (!std::isfinite(site.h)) throw ConfigError("site.h", to_error_string(site.h), "must be finite");
  if (!errors_ok(errors)) errors.validate("errors");
  if (!config_ok(cfg)) cfg.validate();
  if (external) {
    if (!std::isfinite(external->heading_rad))
      throw ConfigError("external.heading_rad", to_error_string(external->heading_rad), "must be finite");
    if (!(std::isfinite(external->sigma_rad) && external->sigma_rad > 0.0))
      throw ConfigError("external.sigma_rad", to_error_string(external->sigma_rad), "must be finite and > 0");
  }

  CoarseAlignment out;
  out.f_ib_b = sums.dv_ib_b / T;
  out.omega_ib_b = sums.dtheta_ib_b / T;
  const double sin_lat = std::sin(site.lat), cos_lat = std::cos(site.lat);
  const Vec3 g_n = earth::gravity_n(sin_lat, cos_lat, site.h);
  const double g = g_n.norm();
  const double f_norm = out.f_ib_b.norm();
  out.gravity_mps2 = g;
  out.specific_force_mismatch_mps2 = f_norm - g;
  out.horizontal_earth_rate_radps = wgs84::kOmegaIE_rps * cos_lat;

  if (!(f_norm >= cfg.min_specific_force_ratio * g)) {
    out.levelled = false;
    out.heading_source = HeadingSource::none;
    out.gyrocompass = GyrocompassStatus::not_levelled;
    out.P_psi_n.setConstant(std::numeric_limits<double>::quiet_NaN());
    out.gyrocompass_sigma_rad = std::numeric_limits<double>::quiet_NaN();
    out.euler = att::euler_from_dcm(out.C_b_n);
    return out;
  }
  out.levelled = true;

  // Levelling: C_b_L turns −f̄ onto the down axis of L; C_l_n tilts the plumb line by β.
  const Vec3& f = out.f_ib_b;
  const double roll = std::atan2(-f.y(), -f.z());
  const double pitch = std::atan2(f.x(), std::hypot(f.y(), f.z()));
  const Mat3 C_b_L = att::dcm_from_euler({roll, pitch, 0.0});
  const Mat3 C_l_n = rot_y(std::atan2(g_n.x(), g_n.z()));

  // Gyrocompassing: the horizontal part of the rate in L turned onto north.
  const Vec3 w_L = C_b_L * out.omega_ib_b;
  const Mat3 C_gc = C_l_n * rot_z(std::atan2(-w_L.y(), w_L.x())) * C_b_L;

  const Vec3 omega_ie_l = C_l_n.transpose() * earth::omega_ie_n(site.lat);
  const bool pole = cos_lat < kMinCosLatitude;
  Mat3 P_gc = Mat3::Zero();
  if (pole) {
    out.gyrocompass_sigma_rad = std::numeric_limits<double>::infinity();
  } else {
    const Mat37 A = error_map(C_l_n, g, omega_ie_l, HeadingRow::gyrocompass, {});
    P_gc = symmetric(A * error_covariance(C_gc, errors, T, 0.0) * A.transpose());
    out.gyrocompass_sigma_rad = std::sqrt(P_gc(2, 2));
  }

  if (cfg.heading_policy == HeadingPolicy::external_only) {
    out.gyrocompass = GyrocompassStatus::not_attempted;
  } else if (pole) {
    out.gyrocompass = GyrocompassStatus::no_horizontal_earth_rate;
  } else {
    out.gyrocompass = out.gyrocompass_sigma_rad <= cfg.max_heading_sigma_rad ? GyrocompassStatus::accepted
                                                                              : GyrocompassStatus::sigma_above_limit;
  }

  if (out.gyrocompass == GyrocompassStatus::accepted) {
    out.heading_source = HeadingSource::gyrocompass;
    out.C_b_n = C_gc;
    out.P_psi_n = P_gc;
  } else if (external) {
    // The heading ψ_L in L whose C_b_n has the external yaw: yaw(C_l_n R_z(ψ_L) C_b_L) differs from
    // ψ_L by O(β) ≤ 1e-6 rad, so each fixed-point pass shrinks the mismatch by that factor.
    out.heading_source = HeadingSource::external;
    double psi_L = external->heading_rad;
    Mat3 C = C_l_n * rot_z(psi_L) * C_b_L;
    for (int i = 0; i < 3; ++i) {
      psi_L += std::remainder(external->heading_rad - yaw_of(C), 2.0 * std::numbers::pi);
      C = C_l_n * rot_z(psi_L) * C_b_L;
    }
    out.C_b_n = C;
    const Mat37 A = error_map(C_l_n, g, omega_ie_l, HeadingRow::external, att::euler_from_dcm(C));
    out.P_psi_n = symmetric(A * error_covariance(C, errors, T, external->sigma_rad) * A.transpose());
  } else {
    out.heading_source = HeadingSource::none;
    out.C_b_n = C_l_n * C_b_L;
    const Mat37 A = error_map(C_l_n, g, omega_ie_l, HeadingRow::none, {});
    out.P_psi_n = symmetric(A * error_covariance(out.C_b_n, errors, T, 0.0) * A.transpose());
    out.P_psi_n.row(2).setZero();
    out.P_psi_n.col(2).setZero();
    out.P_psi_n(2, 2) = kUniformHeadingVariance;
  }
  out.q_b_n = att::quat_from_dcm(out.C_b_n);
  out.euler = att::euler_from_dcm(out.C_b_n);
  return out;
}

}  // namespace navmc::nav
