// Cost of one 21-state navigation filter over a 100 s run: 100 Hz IMU, 1 Hz GNSS position
// and velocity fixes, covariance propagated at 10 Hz or 100 Hz; extended (0) or unscented (1).
//   build/tools/bench/navmc_bench --benchmark_filter=Filter

#include <benchmark/benchmark.h>

#include <vector>

#include "aircraft/kinematic_trajectory.hpp"
#include "imu/error_model.hpp"
#include "imu/grades.hpp"
#include "nav/inverse_ins.hpp"
#include "nav/fix_source.hpp"
#include "nav/estimators.hpp"

namespace {

using namespace navmc;

struct Inputs {
  earth::Pva start;
  std::vector<nav::ImuIncrement> imu;
  std::vector<nav::GnssFix> fixes;  // one per second
};

const Inputs& inputs() {
  static const Inputs in = [] {
    Inputs out;
    const auto truth = aircraft::KinematicTrajectory(aircraft::paper_weave_north()).sample(10'000'000);
    std::vector<earth::Pva> pva;
    for (const auto& s : truth) pva.push_back(s.pva);
    out.start = pva.front();
    const auto inc = nav::inverse_ins({}, pva, 0.01);
    imu::ImuErrorModel m(imu::grade_preset("tactical_rlg").config, 1, 0, 0, 10'000'000);
    nav::GaussMarkovFixSource gnss({}, 1, 0, 0);
    for (std::size_t k = 0; k < inc.size(); ++k) {
      out.imu.push_back(m.apply(inc[k]));
      if ((k + 1) % 100 == 0) out.fixes.push_back(gnss.fix(0, pva[k + 1].pos, pva[k + 1].v_eb_n));
    }
    return out;
  }();
  return in;
}

void BM_FilterRun100s(benchmark::State& state) {
  const Inputs& in = inputs();
  nav::InsFilterConfig cfg;
  cfg.covariance_rate_hz = static_cast<double>(state.range(0));
  cfg.type = state.range(1) == 0 ? nav::EstimatorType::ekf : nav::EstimatorType::ukf;
  cfg.noise.gyro_psd = 1e-9;
  cfg.noise.accel_psd = 1e-6;
  cfg.noise.gyro_bias.sigma = 5e-6;
  cfg.noise.accel_bias.sigma = 1e-2;
  cfg.noise.gyro_scale.sigma = 1e-4;
  cfg.noise.accel_scale.sigma = 1e-4;
  cfg.gate_probability = 0.0;
  const Mat3 Rp = Vec3(2.25, 2.25, 9.0).asDiagonal(), Rv = Vec3(2.5e-3, 2.5e-3, 1e-2).asDiagonal();
  for (auto _ : state) {
    const std::unique_ptr<nav::InsEstimator> f = nav::make_ins_estimator(cfg, in.start, 0, 10'000'000);
    nav::InnovationRecord rec;
    for (std::size_t k = 0; k < in.imu.size(); ++k) {
      f->propagate(in.imu[k]);
      if ((k + 1) % 100 == 0) {
        const nav::GnssFix& z = in.fixes[(k + 1) / 100 - 1];
        f->update(nav::PositionAtLeverArm(Vec3::Zero(), z.pos), Rp, 0, "gnss_position", rec);
        benchmark::DoNotOptimize(rec.nis);
        f->update(nav::VelocityAtLeverArm(Vec3::Zero(), z.v_n), Rv, 1, "gnss_velocity", rec);
        benchmark::DoNotOptimize(rec.nis);
      }
    }
    benchmark::DoNotOptimize(f->P());
  }
  state.SetLabel(std::string(nav::to_string(cfg.type)) + ", covariance at " + std::to_string(state.range(0)) + " Hz");
}
BENCHMARK(BM_FilterRun100s)->Args({10, 0})->Args({100, 0})->Args({10, 1})->Unit(benchmark::kMillisecond);

}  // namespace
