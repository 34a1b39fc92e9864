// Cost of the aircraft models (models/aircraft):
//   build/tools/bench/navmc_bench --benchmark_filter=Aircraft
// - one F-16 model evaluation (the book's state derivative: tables, engine, atmosphere, forces
//   and moments) at the 502 ft/s trim;
// - one fixed-step RK4 step of the 13 states (four evaluations and the state updates);
// - one evaluation of the 6-DOF equations over WGS-84 (loads, Earth terms, Euler equation)
//   and one RK4 step of them (four evaluations, the stages kept for the dense output), and
//   one dense-output sample;
// - the paper case's truth for both sensors, 100 s at 100 Hz: the 6-DOF flight of the paper
//   route (trims, autopilot, 10 m/s westerly, light turbulence) at the dynamics rate given as
//   the argument, the CG truth (the EGI) by the dense output, and the radar IMU's truth through
//   its mount with the nose vibration, into buffers kept from the previous run (FreshBuffers:
//   new ones each run, the page faults included); "WithInverseIns" adds both IMUs' true
//   increments;
// - one autopilot step (guidance and control laws) and one radar-IMU truth sample
//   (nav::sensor_pva through the nose mount with a vibration);
// - one Dryden turbulence step (moderate, 10,000 ft, 150 m/s) and one vibration step of the
//   nose preset (three modes).

#include <benchmark/benchmark.h>

#include "aircraft/dryden.hpp"
#include "aircraft/f16_model.hpp"
#include "aircraft/f16_trim.hpp"
#include "aircraft/flight.hpp"
#include "aircraft/six_dof.hpp"
#include "nav/inverse_ins.hpp"
#include "nav/sensor_mount.hpp"
#include "aircraft/vibration.hpp"
#include "core/units.hpp"

namespace {

using namespace navmc;
using namespace navmc::aircraft;

f16::State add(const f16::State& x, const f16::State& d, double h) {
  return {x.vt_mps + h * d.vt_mps,       x.alpha_rad + h * d.alpha_rad, x.beta_rad + h * d.beta_rad,
          x.phi_rad + h * d.phi_rad,     x.theta_rad + h * d.theta_rad, x.psi_rad + h * d.psi_rad,
          x.p_rps + h * d.p_rps,         x.q_rps + h * d.q_rps,         x.r_rps + h * d.r_rps,
          x.north_m + h * d.north_m,     x.east_m + h * d.east_m,       x.h_m + h * d.h_m,
          x.power_pct + h * d.power_pct};
}

f16::TrimResult trimmed() {
  f16::TrimRequest req;
  req.vt_mps = 502.0 * units::kFoot_m;
  return f16::trim(req);
}

void BM_AircraftF16Derivative(benchmark::State& state) {
  const f16::TrimResult t = trimmed();
  const f16::Params p;
  f16::State x = t.x;
  for (auto _ : state) {
    benchmark::DoNotOptimize(f16::derivative(x, t.u, p));
    x.alpha_rad += 1e-12;  // keep the optimizer honest
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_AircraftF16Derivative);

void BM_AircraftF16Rk4Step(benchmark::State& state) {
  const f16::TrimResult t = trimmed();
  const f16::Params p;
  f16::State x = t.x;
  constexpr double h = 0.01;  // 100 Hz
  for (auto _ : state) {
    const f16::State k1 = f16::derivative(x, t.u, p).x_dot;
    const f16::State k2 = f16::derivative(add(x, k1, 0.5 * h), t.u, p).x_dot;
    const f16::State k3 = f16::derivative(add(x, k2, 0.5 * h), t.u, p).x_dot;
    const f16::State k4 = f16::derivative(add(x, k3, h), t.u, p).x_dot;
    x = add(add(add(add(x, k1, h / 6.0), k2, h / 3.0), k3, h / 3.0), k4, h / 6.0);
    benchmark::DoNotOptimize(x);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_AircraftF16Rk4Step);

RigidBodyState six_dof_start(const f16::TrimResult& t) {
  RigidBodyState x;
  x.pos = {0.6556, 2.2162, 3048.0};
  x.v_eb_n = Vec3(t.x.vt_mps, 0.0, 0.0);
  x.q_b_n = Quat(Eigen::AngleAxisd(t.x.theta_rad, Vec3::UnitY()));
  x.v_eb_n = x.q_b_n * t.xdot.v_b_mps;
  x.power_pct = t.x.power_pct;
  return x;
}

void BM_AircraftSixDofRates(benchmark::State& state) {
  const f16::TrimResult t = trimmed();
  const f16::Params p;
  RigidBodyState x = six_dof_start(t);
  const AirMotion air;
  for (auto _ : state) {
    benchmark::DoNotOptimize(six_dof_rates(x, t.u, air, p));
    x.omega_ib_b.x() += 1e-15;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_AircraftSixDofRates);

void BM_AircraftSixDofRk4Step(benchmark::State& state) {
  const f16::TrimResult t = trimmed();
  const f16::Params p;
  const RigidBodyState x0 = six_dof_start(t);
  RigidBodyState x = x0;
  const AirMotion air;
  SixDofStep st;
  std::int64_t n = 0;
  for (auto _ : state) {
    st.step(x, t.u, air, p, 0.02);
    benchmark::DoNotOptimize(x);
    if (++n % 1000 == 0) x = x0;  // stay near the trim (the open-loop airframe diverges slowly)
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_AircraftSixDofRk4Step);

void BM_AircraftSixDofDenseSample(benchmark::State& state) {
  const f16::TrimResult t = trimmed();
  const f16::Params p;
  RigidBodyState x = six_dof_start(t), y;
  SixDofStep st;
  st.step(x, t.u, AirMotion{}, p, 0.02);
  RigidBodyRates r;
  double theta = 0.25;
  for (auto _ : state) {
    st.dense(theta, y, r);
    benchmark::DoNotOptimize(y);
    benchmark::DoNotOptimize(r);
    theta = theta > 0.9 ? 0.25 : theta + 0.25;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_AircraftSixDofDenseSample);

FlightConfig paper_case_flight(double dynamics_rate_hz) {
  FlightConfig c = paper_route();
  c.wind.steady_n_mps = Vec3(0.0, 10.0, 0.0);
  c.wind.turbulence.level = DrydenConfig::Level::light;
  c.dynamics_rate_hz = dynamics_rate_hz;
  c.truth_rate_hz = 100.0;
  return c;
}

/// The radar IMU's truth: rigid mount plus the nose vibration (as engine::make_sensor_truth).
void radar_truth(const FlightResult& f, StructuralVibration& vib, std::vector<earth::Pva>& out) {
  nav::SensorMount mount;
  mount.lever_arm_b = Vec3(6.2, 0.0, 0.4);
  mount.q_s_b = Quat(Eigen::AngleAxisd(0.0174533, Vec3::UnitZ()) * Eigen::AngleAxisd(0.0523599, Vec3::UnitY()));
  out.clear();
  out.reserve(f.body.size());
  for (std::size_t k = 0; k < f.body.size(); ++k) {
    const TruthSample& s = f.body[k];
    const VibrationSample v = vib.step(f.w_gust_mps[k]);
    out.push_back(nav::sensor_pva(s.pva, s.omega_nb_b, mount, v.d_m, v.theta_rad, v.v_mps));
  }
}

enum class Buffers { reused, fresh };

void paper_case_truth(benchmark::State& state, Buffers buffers, bool with_inverse_ins) {
  const FlightConfig c = paper_case_flight(static_cast<double>(state.range(0)));
  const Ticks duration = 100'000'000'000;
  std::uint64_t run = 0;
  FlightResult f;
  std::vector<earth::Pva> radar, body;
  std::vector<nav::ImuIncrement> inc_body, inc_radar;
  for (auto _ : state) {
    if (buffers == Buffers::fresh) {
      f = FlightResult{};
      radar = {};
    }
    fly_into(c, duration, 1, run, f, FlyOptions{false});
    StructuralVibration vib(VibrationConfig::nose_preset(), 0.01, 1, run, 1);
    radar_truth(f, vib, radar);
    benchmark::DoNotOptimize(radar.back());
    if (with_inverse_ins) {
      body.clear();
      for (const TruthSample& s : f.body) body.push_back(s.pva);
      inc_body = nav::inverse_ins({}, body, 0.01);
      inc_radar = nav::inverse_ins({}, radar, 0.01);
      benchmark::DoNotOptimize(inc_body.back());
      benchmark::DoNotOptimize(inc_radar.back());
    }
    ++run;
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(std::to_string(state.range(0)) + " Hz dynamics");
}

void BM_AircraftPaperCaseTruth(benchmark::State& state) { paper_case_truth(state, Buffers::reused, false); }
BENCHMARK(BM_AircraftPaperCaseTruth)->Arg(20)->Arg(25)->Arg(50)->Unit(benchmark::kMillisecond);
void BM_AircraftPaperCaseTruthFreshBuffers(benchmark::State& state) { paper_case_truth(state, Buffers::fresh, false); }
BENCHMARK(BM_AircraftPaperCaseTruthFreshBuffers)->Arg(25)->Unit(benchmark::kMillisecond);
void BM_AircraftPaperCaseTruthWithInverseIns(benchmark::State& state) { paper_case_truth(state, Buffers::reused, true); }
BENCHMARK(BM_AircraftPaperCaseTruthWithInverseIns)->Arg(25)->Unit(benchmark::kMillisecond);

void BM_AircraftAutopilotStep(benchmark::State& state) {
  // The autopilot's guidance and control laws over the paper route's first 20 s, state by state.
  const FlightConfig c = paper_case_flight(25.0);
  const FlightResult f = fly(c, 20'000'000'000, 1, 0);
  Autopilot ap(c.autopilot, c.route, f.trim.initial, f.trim.controls);
  const double h = 1.0 / c.dynamics_rate_hz;
  const AirMotion air{c.wind.steady_n_mps, Vec3::Zero()};
  std::vector<RigidBodyState> states;
  for (std::size_t k = 0; k + 1 < f.body.size(); k += 4) {
    RigidBodyState x;
    x.pos = f.body[k].pva.pos;
    x.v_eb_n = f.body[k].pva.v_eb_n;
    x.q_b_n = f.body[k].pva.q_b_n;
    states.push_back(x);
  }
  std::size_t k = 0;
  for (auto _ : state) {
    const RigidBodyState& x = states[k];
    benchmark::DoNotOptimize(ap.step(static_cast<double>(k) * h, x, air_data(x, air), 1.0, h));
    if (++k == states.size()) {
      k = 0;
      state.PauseTiming();
      ap = Autopilot(c.autopilot, c.route, f.trim.initial, f.trim.controls);
      state.ResumeTiming();
    }
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_AircraftAutopilotStep);

void BM_AircraftRadarStationPva(benchmark::State& state) {
  // One sample of the radar IMU's truth: nav::sensor_pva through the nose mount with a vibration.
  earth::Pva b;
  b.pos = {0.6556, 2.2162, 3048.0};
  b.v_eb_n = Vec3(200.0, 10.0, -5.0);
  b.q_b_n = Quat(Eigen::AngleAxisd(0.3, Vec3(0.2, 0.5, 0.1).normalized()));
  nav::SensorMount m;
  m.lever_arm_b = Vec3(6.2, 0.0, 0.4);
  const Vec3 w(0.1, 0.02, 0.03), d(0.0, 0.0, 1.5e-3), theta(0.0, 3e-4, 0.0), v(0.0, 0.0, 0.05);
  for (auto _ : state) {
    benchmark::DoNotOptimize(nav::sensor_pva(b, w, m, d, theta, v));
    b.pos.lat += 1e-12;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_AircraftRadarStationPva);

void BM_AircraftDrydenStep(benchmark::State& state) {
  DrydenConfig c;
  c.level = DrydenConfig::Level::moderate;
  DrydenTurbulence d(c, 0.01, 1, 0);
  for (auto _ : state) benchmark::DoNotOptimize(d.step(150.0, 3048.0));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_AircraftDrydenStep);

void BM_AircraftVibrationStep(benchmark::State& state) {
  StructuralVibration v(VibrationConfig::nose_preset(), 0.01, 1, 0);
  for (auto _ : state) benchmark::DoNotOptimize(v.step(0.5));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_AircraftVibrationStep);

}  // namespace
