// Cost of the campaign sums: ExactSum::add (the exact 384-bit accumulator of the campaign
// statistics) against CompensatedSum::add (Neumaier), over 1e5 pre-generated doubles of a
// wide dynamic range, random signs or non-negative; ExactSum::value(); and the per-run
// reduction of one 100-epoch run of a 48-state filter: the error envelope (Σe, Σe², Σσ per
// epoch and state: 14,400 adds) and the NEES accumulators (the whole state and 16 blocks of
// 3: 1,700 adds).
//   build/tools/bench/navmc_bench --benchmark_filter='ExactSum|CompensatedSum|Accumulator'

#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "analysis/consistency.hpp"
#include "analysis/exact_sum.hpp"
#include "core/random.hpp"

namespace {

using namespace navmc;

const StreamKey kBenchKey{0x243f6a8885a308d3, 0, StreamSource::filter_init, 7};
constexpr int kValues = 100'000;
constexpr int kEpochs = 100, kStates = 48, kBlocks = 16;

/// Errors-like values: N(0, 1) scaled by e^(4·N(0, 1)) (magnitudes ~1e-5 … 1e5), random
/// signs (as Σe) or their magnitudes (as Σe², Σσ).
const std::vector<double>& values(bool non_negative) {
  static const std::array<std::vector<double>, 2> v = [] {
    RandomStream rs(kBenchKey);
    std::array<std::vector<double>, 2> out;
    out[0].resize(kValues);
    for (double& x : out[0]) x = rs.normal() * std::exp(4.0 * rs.normal());
    out[1] = out[0];
    for (double& x : out[1]) x = std::abs(x);
    return out;
  }();
  return v[non_negative ? 1 : 0];
}

template <class Sum>
void add_all(benchmark::State& state, bool non_negative) {
  const std::vector<double>& v = values(non_negative);
  for (auto _ : state) {
    Sum s;
    for (double x : v) s.add(x);
    benchmark::DoNotOptimize(s);
  }
  state.SetItemsProcessed(state.iterations() * kValues);
}

void BM_ExactSumAdd(benchmark::State& state) { add_all<analysis::ExactSum>(state, false); }
BENCHMARK(BM_ExactSumAdd);
void BM_ExactSumAddNonNegative(benchmark::State& state) { add_all<analysis::ExactSum>(state, true); }
BENCHMARK(BM_ExactSumAddNonNegative);
void BM_CompensatedSumAdd(benchmark::State& state) { add_all<analysis::CompensatedSum>(state, false); }
BENCHMARK(BM_CompensatedSumAdd);
void BM_CompensatedSumAddNonNegative(benchmark::State& state) { add_all<analysis::CompensatedSum>(state, true); }
BENCHMARK(BM_CompensatedSumAddNonNegative);

void BM_ExactSumValue(benchmark::State& state) {
  analysis::ExactSum s;
  for (double x : values(false)) s.add(x);
  for (auto _ : state) benchmark::DoNotOptimize(s.value());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ExactSumValue);

/// One run's recorded errors and σ (100 epochs × 48 states) and its NEES values.
struct Run {
  Eigen::MatrixXd errors, sigmas;
  std::vector<double> nees;                       // 100
  std::vector<std::vector<double>> block_nees;    // 16 × 100
};

/// Distinct runs the benchmarks cycle through, so that the branch predictor cannot learn one
/// run's signs (16 × 4,800 random-sign errors).
constexpr int kDistinctRuns = 16;

const Run& run(std::int64_t r) {
  static const std::vector<Run> runs = [] {
    RandomStream rs(kBenchKey);
    std::vector<Run> out(kDistinctRuns);
    for (Run& x : out) {
      x.errors.resize(kEpochs, kStates);
      x.sigmas.resize(kEpochs, kStates);
      for (int k = 0; k < kEpochs; ++k)
        for (int i = 0; i < kStates; ++i) {
          x.sigmas(k, i) = std::exp(4.0 * rs.normal());
          x.errors(k, i) = x.sigmas(k, i) * rs.normal();
        }
      x.nees.resize(kEpochs);
      for (double& v : x.nees) v = 48.0 * std::exp(0.2 * rs.normal());
      x.block_nees.assign(kBlocks, std::vector<double>(kEpochs));
      for (auto& b : x.block_nees)
        for (double& v : b) v = 3.0 * std::exp(0.5 * rs.normal());
    }
    return out;
  }();
  return runs[static_cast<std::size_t>(r % kDistinctRuns)];
}

void BM_ErrorEnvelopeAccumulatorAddRun(benchmark::State& state) {
  analysis::ErrorEnvelopeAccumulator acc(kEpochs, kStates);
  std::int64_t run_index = 0;
  for (auto _ : state) {
    const Run& r = run(run_index);
    acc.add_run(run_index++, r.errors, r.sigmas);
  }
  benchmark::DoNotOptimize(acc);
  state.SetItemsProcessed(state.iterations() * 3 * kEpochs * kStates);  // items: adds
  state.SetLabel("100 epochs x 48 states");
}
BENCHMARK(BM_ErrorEnvelopeAccumulatorAddRun);

void BM_EpochAccumulatorAddRun(benchmark::State& state) {
  analysis::EpochAccumulator acc(kEpochs);
  std::int64_t run_index = 0;
  for (auto _ : state) {
    acc.add_run(run_index, run(run_index).nees);
    ++run_index;
  }
  benchmark::DoNotOptimize(acc);
  state.SetItemsProcessed(state.iterations() * kEpochs);
  state.SetLabel("100 epochs");
}
BENCHMARK(BM_EpochAccumulatorAddRun);

/// The whole per-run reduction of a 48-state run: envelope plus NEES of the state and of its
/// 16 blocks.
void BM_AccumulatorsAddRun48States(benchmark::State& state) {
  analysis::ErrorEnvelopeAccumulator env(kEpochs, kStates);
  analysis::EpochAccumulator full(kEpochs);
  std::vector<analysis::EpochAccumulator> blocks(kBlocks, analysis::EpochAccumulator(kEpochs));
  std::int64_t run_index = 0;
  for (auto _ : state) {
    const Run& r = run(run_index);
    env.add_run(run_index, r.errors, r.sigmas);
    full.add_run(run_index, r.nees);
    for (int b = 0; b < kBlocks; ++b) blocks[static_cast<std::size_t>(b)].add_run(run_index, r.block_nees[static_cast<std::size_t>(b)]);
    ++run_index;
  }
  benchmark::DoNotOptimize(env);
  state.SetItemsProcessed(state.iterations());  // items: runs
  state.SetLabel("100 epochs x 48 states, 17 NEES series");
}
BENCHMARK(BM_AccumulatorsAddRun48States);

}  // namespace
