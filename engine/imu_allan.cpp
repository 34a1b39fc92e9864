#include "engine/imu_allan.hpp"

#include <cmath>
#include <vector>

#include "core/error.hpp"
#include "core/time.hpp"
#include "nav/inverse_ins.hpp"

namespace navmc::engine {

void StaticAllanOptions::validate() const {
  require(std::isfinite(hours) && hours > 0.0 && hours <= 240.0, "--hours", hours, "must be in (0, 240] hours");
  (void)period_from_rate_hz(rate_hz, "--rate");
  // The record is held in memory (six increments per sample): 10^8 samples is 240 h at 116 Hz.
  require(hours * 3600.0 * rate_hz <= 1e8, "--rate", rate_hz,
          "gives more than 10^8 samples over --hours (the most navmc imu allan holds: 4.5 GiB); lower --rate or --hours");
  require(points_per_decade >= 1 && points_per_decade <= 100, "points_per_decade", points_per_decade,
          "must be in [1, 100]");
}

StaticAllanResult static_imu_allan(const imu::ImuErrorConfig& cfg, const StaticAllanOptions& o) {
  o.validate();
  const Ticks period = period_from_rate_hz(o.rate_hz, "--rate");
  const double dt = to_seconds(period);
  const auto n = static_cast<std::int64_t>(std::llround(o.hours * 3600.0 * o.rate_hz));
  require(n >= 16, "--hours", o.hours, "gives fewer than 16 samples at this rate");

  // The true increments of a motionless, level IMU: Earth rate and the reaction to gravity.
  earth::Pva still;
  still.pos = o.site;
  nav::InverseIns inverse({}, still);
  (void)inverse.step(still, dt);  // first interval has no history; the second is the steady one
  const nav::ImuIncrement truth = inverse.step(still, dt);

  imu::ImuErrorModel model(cfg, o.seed, 0, 0, period);
  std::array<std::vector<double>, 6> err;
  for (auto& e : err) e.resize(static_cast<std::size_t>(n));
  for (std::int64_t k = 0; k < n; ++k) {
    const nav::ImuIncrement m = model.apply(truth);
    const Vec3 eg = m.dtheta_ib_b - truth.dtheta_ib_b;
    const Vec3 ea = m.dv_ib_b - truth.dv_ib_b;
    for (int i = 0; i < 3; ++i) {
      err[i][static_cast<std::size_t>(k)] = eg[i];
      err[3 + i][static_cast<std::size_t>(k)] = ea[i];
    }
  }

  StaticAllanResult r;
  r.options = o;
  r.samples = n;
  for (int i = 0; i < 3; ++i) {
    r.gyro[i].curve = analysis::overlapping_adev(err[i], dt, o.points_per_decade);
    r.gyro[i].fit = analysis::fit_allan_coefficients(r.gyro[i].curve);
    r.accel[i].curve = analysis::overlapping_adev(err[3 + i], dt, o.points_per_decade);
    r.accel[i].fit = analysis::fit_allan_coefficients(r.accel[i].curve);
  }
  return r;
}

}  // namespace navmc::engine
