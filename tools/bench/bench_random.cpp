// Cost of one variate from a RandomStream (Philox4x64-10, one 64-bit word per variate; a
// counter block is generated every fourth draw, so the figure is the amortized cost).
//   build/tools/bench/navmc_bench --benchmark_filter=Random

#include <benchmark/benchmark.h>

#include "core/random.hpp"

namespace {

using namespace navmc;

const StreamKey kBenchKey{0x243f6a8885a308d3, 0, StreamSource::gyro_noise, 0};

void BM_RandomUniform(benchmark::State& state) {
  RandomStream s(kBenchKey);
  for (auto _ : state) benchmark::DoNotOptimize(s.uniform());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RandomUniform);

void BM_RandomNormal(benchmark::State& state) {
  RandomStream s(kBenchKey);
  for (auto _ : state) benchmark::DoNotOptimize(s.normal());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RandomNormal);

}  // namespace
