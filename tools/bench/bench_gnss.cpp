// Cost of the GNSS models (models/gnss):
//   build/tools/bench/navmc_bench --benchmark_filter=Gnss
// - one LNAV orbit + clock evaluation (IS-GPS-200 Table 20-IV with the analytic velocity);
// - measurement generation (pseudorange + rate for every satellite above the mask: transit
//   time, Sagnac, clocks, Klobuchar, Saastamoinen/Niell, error processes for 32 PRNs) and the
//   PVT (WLS position/clock, velocity/drift, covariance, DOPs) for one epoch. The receiver's
//   position and time are chosen so that exactly 12 satellites are above the 5° mask (the
//   issue's case). Every iteration is the same epoch again: the error processes advance as in
//   a run, and the generator's list of satellites far below the horizon (not re-evaluated
//   until they could have risen) is in its steady state, as in a run after its first epoch.
//   The PVT warm-starts 38 m from the solution, as from a previous fix.

#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <stdexcept>

#include "earth/earth.hpp"
#include "gnss/builtin_constellation.hpp"
#include "gnss/measurements.hpp"
#include "gnss/pvt.hpp"
#include "gnss/sky.hpp"
#include "core/units.hpp"

namespace {

using namespace navmc;
using namespace navmc::gnss;

void BM_GnssLnavState(benchmark::State& state) {
  const LnavEphemeris e = BuiltinConstellation::ephemeris_near(BuiltinConstellation::elements()[0],
                                                               GpsTime::from_calendar(2020, 6, 25, 12, 0, 0.0));
  GpsTime t = e.toe;
  for (auto _ : state) {
    benchmark::DoNotOptimize(lnav_state(e, t));
    t.ns += 1'000'000;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_GnssLnavState);

/// The first minute of 2021-02-23 at which a receiver over Seoul sees exactly `n` satellites
/// above `mask`.
GpsTime epoch_with(int n, const SatelliteSource& s, const earth::Lla& rx, double mask) {
  const GpsTime t0 = GpsTime::from_calendar(2021, 2, 23, 0, 0, 0.0);
  for (int k = 0; k < 1440; ++k) {
    const GpsTime t = add_seconds(t0, 60.0 * k);
    if (static_cast<int>(visible_satellites(s, t, rx, mask).size()) == n) return t;
  }
  throw std::runtime_error("no epoch with that many satellites");
}

/// The benchmarks' receiver: over Seoul at 3000 m, 150/120 m/s north/east, 5° mask, at the
/// first epoch with exactly 12 satellites in view.
struct TwelveSatellites {
  std::shared_ptr<const BuiltinConstellation> sats = std::make_shared<const BuiltinConstellation>();
  GnssReceiverConfig cfg = [] {
    GnssReceiverConfig c;
    c.mask_rad = 5.0 * units::kDeg_rad;
    return c;
  }();
  earth::Lla rx{37.5665 * units::kDeg_rad, 126.978 * units::kDeg_rad, 3000.0};
  GpsTime t = epoch_with(12, *sats, rx, cfg.mask_rad);
  Vec3 r = earth::ecef_from_lla(rx);
  Vec3 v = earth::C_n_e(rx.lat, rx.lon) * Vec3(150.0, 120.0, 0.0);
};

void BM_GnssMeasurementsAndPvt12Sats(benchmark::State& state) {
  const TwelveSatellites f;
  MeasurementGenerator gen(f.cfg, f.sats, 1, 0);
  PvtConfig pc;
  pc.assumed = f.cfg.errors;
  const std::optional<Vec3> start = f.r + Vec3(30.0, -20.0, 10.0);  // the last fix: warm start
  int sats_used = 0;
  for (auto _ : state) {
    const ObservationEpoch& ep = gen.generate(f.t, f.r, f.v);
    const PvtSolution s = solve_pvt(ep, *f.sats, pc, start);
    benchmark::DoNotOptimize(s.r_eb_e);
    sats_used = s.num_sats;
  }
  state.counters["satellites"] = sats_used;
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_GnssMeasurementsAndPvt12Sats);

void BM_GnssMeasurementsOnly12Sats(benchmark::State& state) {
  const TwelveSatellites f;
  MeasurementGenerator gen(f.cfg, f.sats, 1, 0);
  for (auto _ : state) benchmark::DoNotOptimize(gen.generate(f.t, f.r, f.v).count);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_GnssMeasurementsOnly12Sats);

}  // namespace
