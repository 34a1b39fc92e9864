#include "nav/estimators.hpp"

#include "core/error.hpp"
#include "nav/ins_filter.hpp"
#include "nav/ins_ukf.hpp"

namespace navmc::nav {

std::unique_ptr<InsEstimator> make_ins_estimator(const InsFilterConfig& cfg, const earth::Pva& initial, Ticks t0,
                                                 Ticks imu_period) {
  switch (cfg.type) {
    case EstimatorType::ekf: return std::make_unique<InsFilter>(cfg, initial, t0, imu_period);
    case EstimatorType::ukf: return std::make_unique<InsUkf>(cfg, initial, t0, imu_period);
  }
  throw ConfigError("type", std::to_string(static_cast<int>(cfg.type)), "is not an estimator type");
}

}  // namespace navmc::nav
