// Cost of the IMU error model per sample (both triads), per grade preset.
//   build/tools/bench/navmc_bench --benchmark_filter=ImuErrorModel

#include <benchmark/benchmark.h>

#include "imu/error_model.hpp"
#include "imu/grades.hpp"

namespace {

using namespace navmc;

void BM_ImuErrorModel(benchmark::State& state, const char* grade) {
  const imu::ImuErrorConfig& cfg = imu::grade_preset(grade).config;
  imu::ImuErrorModel m(cfg, 1, 0, 0, 10'000'000);
  ImuIncrement in;
  in.dtheta_ib_b = Vec3(3e-3, -2e-3, 5e-3);
  in.dv_ib_b = Vec3(0.015, -0.007, -0.0981);
  for (auto _ : state) {
    ImuIncrement out = m.apply(in);
    benchmark::DoNotOptimize(out);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK_CAPTURE(BM_ImuErrorModel, navigation, "navigation");
BENCHMARK_CAPTURE(BM_ImuErrorModel, tactical_rlg, "tactical_rlg");
BENCHMARK_CAPTURE(BM_ImuErrorModel, tactical_mems, "tactical_mems");
BENCHMARK_CAPTURE(BM_ImuErrorModel, industrial_mems, "industrial_mems");
BENCHMARK_CAPTURE(BM_ImuErrorModel, consumer, "consumer");

}  // namespace
