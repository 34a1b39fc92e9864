// Cost of one strapdown mechanization step and one inverse-INS step, on increments and
// truth from the 2 g closure flight at 100 Hz (so the trigonometry sees realistic angles).
//   build/tools/bench/navmc_bench --benchmark_filter=Strapdown

#include <benchmark/benchmark.h>

#include <vector>

#include "aircraft/kinematic_trajectory.hpp"
#include "nav/inverse_ins.hpp"
#include "nav/strapdown.hpp"

namespace {

using namespace navmc;

struct Flight {
  std::vector<earth::Pva> truth;
  std::vector<nav::ImuIncrement> inc;
  double dt = 0.01;
};

const Flight& flight() {
  static const Flight f = [] {
    Flight out;
    const aircraft::KinematicTrajectory traj(aircraft::closure_2g());
    for (const auto& s : traj.sample(10'000'000)) out.truth.push_back(s.pva);
    out.inc = nav::inverse_ins({}, out.truth, out.dt);
    return out;
  }();
  return f;
}

void BM_StrapdownStep(benchmark::State& state) {
  const Flight& f = flight();
  const nav::StrapdownConfig cfg;
  nav::StrapdownState s = nav::make_strapdown_state(f.truth.front());
  std::size_t k = 0;
  for (auto _ : state) {
    nav::strapdown_step(cfg, s, f.inc[k], f.dt);
    benchmark::DoNotOptimize(s.pva.q_b_n);
    if (++k == f.inc.size()) {
      k = 0;
      s = nav::make_strapdown_state(f.truth.front());
    }
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_StrapdownStep);

void BM_InverseInsStep(benchmark::State& state) {
  const Flight& f = flight();
  nav::InverseIns inv({}, f.truth.front());
  std::size_t k = 1;
  for (auto _ : state) {
    nav::ImuIncrement inc = inv.step(f.truth[k], f.dt);
    benchmark::DoNotOptimize(inc);
    if (++k == f.truth.size()) {
      k = 1;
      inv = nav::InverseIns({}, f.truth.front());
    }
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_InverseInsStep);

}  // namespace
