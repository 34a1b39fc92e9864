#include "engine/pipeline.hpp"

#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "aircraft/kinematic_trajectory.hpp"
#include "aircraft/vibration.hpp"
#include "core/attitude.hpp"
#include "core/error.hpp"
#include "core/random.hpp"
#include "gnss/gnss_fix_source.hpp"
#include "imu/error_model.hpp"
#include "imu/grades.hpp"
#include "imu/inverse_ins.hpp"
#include "nav/egi_statistical.hpp"
#include "nav/fix_source.hpp"
#include "nav/navigators.hpp"
#include "nav/sensor_mount.hpp"

namespace navmc::engine {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kStandardGravity = 9.80665;  // [m/s²] for the g-sensitivity (per g) of the gyro bias

nav::SensorMount radar_mount(const SensorSpec& s) {
  nav::SensorMount m;
  m.lever_arm_b = s.radar_lever_arm_m;
  m.q_s_b = att::quat_from_euler({s.radar_mount_rad.x(), s.radar_mount_rad.y(), s.radar_mount_rad.z()});
  return m;
}

/// The filter's model of a triad's bias: the turn-on part, the flicker generator's total
/// variance (one Gauss–Markov process per decade, σ_i² = B² ln10/π) and a g-sensitive part as
/// the initial σ; in-run change as a random walk of PSD B² (conservative: over 100 s it allows
/// 10·B).
nav::SensorStateConfig bias_assumption(const imu::TriadErrorConfig& c, double g_part, double psd_scale) {
  nav::SensorStateConfig s;
  s.model = nav::SensorStateModel::random_walk;
  const double decades = std::floor(std::log10(100.0 * c.flicker_tau_max_s / c.flicker_tau_min_s) + 1e-9) + 1.0;
  const double flicker_var = decades * c.bias_instability * c.bias_instability * std::log(10.0) / std::numbers::pi;
  s.sigma = std::sqrt(c.bias_repeatability * c.bias_repeatability + flicker_var + g_part * g_part);
  s.psd = psd_scale * c.bias_instability * c.bias_instability;
  return s;
}

}  // namespace

imu::ImuErrorConfig imu_errors(const ImuSpec& spec, const std::string& field) {
  imu::ImuErrorConfig c = imu::grade_preset(spec.grade, field).config;
  if (!spec.misalignment) c.gyro.misalignment_rad = c.accel.misalignment_rad = 0.0;
  return c;
}

nav::InsFilterConfig filter_config(const ImuSpec& assumed_imu, const FilterSpec& f, const std::string& field) {
  const imu::ImuErrorConfig imu_cfg = imu::grade_preset(assumed_imu.grade, field).config;
  nav::InsFilterConfig fc;
  const double k = f.process_noise_scale;
  fc.noise.gyro_psd = k * imu_cfg.gyro.noise_density * imu_cfg.gyro.noise_density;
  fc.noise.accel_psd = k * imu_cfg.accel.noise_density * imu_cfg.accel.noise_density;
  fc.noise.gyro_bias =
      bias_assumption(imu_cfg.gyro, imu_cfg.gyro_g_sensitivity * kStandardGravity * std::sqrt(3.0), k);
  fc.noise.accel_bias = bias_assumption(imu_cfg.accel, 0.0, k);
  fc.noise.gyro_scale.sigma = imu_cfg.gyro.scale_factor;
  fc.noise.accel_scale.sigma = imu_cfg.accel.scale_factor;
  fc.covariance_rate_hz = f.covariance_rate_hz;
  fc.init_sigma_pos_m = f.init_sigma_pos_m;
  fc.init_sigma_vel_mps = f.init_sigma_vel_mps;
  fc.init_sigma_att_rad = f.init_sigma_att_rad;
  fc.gate_probability = f.gate_probability;
  return fc;
}

namespace {

nav::FilterTruth filter_truth(const earth::Pva& pva, const imu::ImuErrorModel& m) {
  nav::FilterTruth t;
  t.pva = pva;
  t.accel_bias = m.accel_bias();
  t.gyro_bias = m.gyro_bias();
  t.accel_scale = m.turn_on().scale_factor_a;
  t.gyro_scale = m.turn_on().scale_factor_g;
  return t;
}

/// The metrics of a run that did not end ok.
void set_all_nan(FilterRun& f) {
  for (auto& b : f.blocks) b = {kNaN, kNaN, kNaN};
  f.nees_mean = kNaN;
  f.nees_block_mean.fill(kNaN);
  f.nis_mean.fill(kNaN);
  f.sf_accel.fill(analysis::ConvergenceResult{});
  f.sf_gyro.fill(analysis::ConvergenceResult{});
}

/// Records one filter at its record epochs and accumulates its NIS.
class Recorder {
 public:
  Recorder(FilterRun& out, std::int64_t epochs, Ticks record_period, bool full_rate)
      : out_(out), record_period_(record_period) {
    out_.epochs = epochs;
    const auto n = static_cast<std::size_t>(epochs);
    out_.error.reserve(n * FilterRun::kStates);
    out_.sigma.reserve(n * FilterRun::kStates);
    out_.nees.reserve(n);
    out_.nees_block.reserve(n * FilterRun::kBlocks);
    out_.nis.reserve(n * FilterRun::kTypes);
    if (full_rate) out_.full = std::make_unique<FilterRun::Full>();
  }

  /// After the updates `rec[0..n)` at time t of filter f, whose truth is `truth`.
  void after_update(const nav::InsFilter& f, const nav::FilterTruth& truth, const nav::InnovationRecord* rec,
                    int n) {
    std::array<double, FilterRun::kTypes> nis;
    nis.fill(kNaN);
    for (int i = 0; i < n; ++i) {
      const auto type = static_cast<std::size_t>(rec[i].type);
      nis[type] = rec[i].nis;
      nis_sum_[type].add(rec[i].nis);
      ++out_.nis_count[type];
    }
    const Ticks t = f.time();
    const bool record = t % record_period_ == 0 && out_.recorded < out_.epochs;
    if (!record && !out_.full) return;
    const nav::StateVec e = f.error_against(truth);
    const nav::StateVec s = f.P().diagonal().cwiseSqrt();
    const double nees = analysis::nees<nav::kNumStates>(e, f.P());
    if (out_.full) {
      FilterRun::Full& full = *out_.full;
      const auto blocks = analysis::nees_blocks(e, f.P());
      full.nees_block.insert(full.nees_block.end(), blocks.begin(), blocks.end());
      full.t_s.push_back(to_seconds(t));
      full.error.insert(full.error.end(), e.data(), e.data() + FilterRun::kStates);
      full.sigma.insert(full.sigma.end(), s.data(), s.data() + FilterRun::kStates);
      full.nees.push_back(nees);
      full.nis.insert(full.nis.end(), nis.begin(), nis.end());
    }
    if (!record) return;
    const auto blocks = analysis::nees_blocks(e, f.P());
    out_.error.insert(out_.error.end(), e.data(), e.data() + FilterRun::kStates);
    out_.sigma.insert(out_.sigma.end(), s.data(), s.data() + FilterRun::kStates);
    out_.nees.push_back(nees);
    out_.nees_block.insert(out_.nees_block.end(), blocks.begin(), blocks.end());
    out_.nis.insert(out_.nis.end(), nis.begin(), nis.end());
    t_s_.push_back(to_seconds(t));
    ++out_.recorded;
  }

  /// The per-run metrics of a run that ended ok.
  void finish(const AnalysisSpec& a) {
    for (int i = 0; i < FilterRun::kTypes; ++i) {
      const auto k = static_cast<std::size_t>(i);
      out_.nis_mean[k] = out_.nis_count[k] > 0 ? nis_sum_[k].value() / static_cast<double>(out_.nis_count[k]) : kNaN;
    }
    const auto K = static_cast<std::size_t>(out_.recorded);
    if (K == 0) {
      set_all_nan(out_);
      return;
    }
    const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, FilterRun::kStates, Eigen::RowMajor>> err(
        out_.error.data(), out_.recorded, FilterRun::kStates);
    out_.blocks = analysis::block_error_stats_all(err);
    analysis::CompensatedSum nees;
    std::array<analysis::CompensatedSum, FilterRun::kBlocks> block;
    for (std::size_t k = 0; k < K; ++k) {
      nees.add(out_.nees[k]);
      for (std::size_t b = 0; b < FilterRun::kBlocks; ++b) block[b].add(out_.nees_block[k * FilterRun::kBlocks + b]);
    }
    out_.nees_mean = nees.value() / static_cast<double>(K);
    for (std::size_t b = 0; b < FilterRun::kBlocks; ++b) out_.nees_block_mean[b] = block[b].value() / static_cast<double>(K);
    std::vector<double> e(K), s(K);
    for (int axis = 0; axis < 3; ++axis) {
      for (int which = 0; which < 2; ++which) {
        const int state = (which == 0 ? 15 : 18) + axis;  // δs_a, δs_g
        for (std::size_t k = 0; k < K; ++k) {
          e[k] = out_.error[k * FilterRun::kStates + static_cast<std::size_t>(state)];
          s[k] = out_.sigma[k * FilterRun::kStates + static_cast<std::size_t>(state)];
        }
        const double threshold = which == 0 ? a.sf_threshold_accel : a.sf_threshold_gyro;
        (which == 0 ? out_.sf_accel : out_.sf_gyro)[static_cast<std::size_t>(axis)] =
            analysis::convergence_time(t_s_, e, s, threshold);
      }
    }
  }

 private:
  FilterRun& out_;
  Ticks record_period_;
  std::array<analysis::CompensatedSum, FilterRun::kTypes> nis_sum_{};
  std::vector<double> t_s_;
};

nav::EgiOutput egi_output_from_filter(const nav::InsFilter& f) {
  nav::EgiOutput o;
  o.t = f.time();
  o.pva = f.pva();
  const nav::StateVec s = f.P().diagonal().cwiseSqrt();
  o.sigma_pos_n = s.segment<3>(0);
  o.sigma_vel_n = s.segment<3>(3);
  o.sigma_att_n = s.segment<3>(6);
  return o;
}

/// The simulation proper; throws on divergence or bad settings.
void simulate(const Campaign& c, const RunSetup& setup, std::uint64_t run, const SharedTruth& shared,
              const RunOptions& options, RunResult& r, Ticks& sim_time) {
  const std::uint64_t seed = c.seed;
  if (!shared.failure.empty()) throw std::runtime_error(shared.failure);
  std::shared_ptr<const BodyTruth> body = shared.body ? shared.body : make_body_truth(setup.scenario, seed, run);
  r.flight = body->flight;
  std::shared_ptr<const SensorTruth> sensors =
      shared.sensors ? shared.sensors : make_sensor_truth(*body, setup.truth, seed, run);
  const Ticks dt = body->period;
  const Ticks duration = static_cast<Ticks>(body->body.size() - 1) * dt;
  const Ticks egi_period = period_from_rate_hz(setup.truth.egi.rate_hz, "sensors.egi.rate_hz");
  const Ticks record_period = period_from_rate_hz(c.record.timeseries_rate_hz, "record.timeseries_rate_hz");
  require(egi_period % dt == 0, "sensors.egi.rate_hz", setup.truth.egi.rate_hz, "must divide the truth rate");
  require(record_period % egi_period == 0, "record.timeseries_rate_hz", c.record.timeseries_rate_hz,
          "must divide the EGI rate");

  // The radar IMU and its filter.
  imu::ImuErrorModel radar_imu(imu_errors(setup.truth.radar_imu, "sensors.radar_imu.grade"), seed, run, 1, dt);
  nav::RadarNavigatorConfig nc;
  nc.filter = filter_config(setup.assumed.radar_imu, setup.radar_filter, "sensors.radar_imu.grade");
  nc.r_inflation = setup.radar_filter.r_inflation;
  nc.use_attitude = setup.radar_filter.use_attitude;
  const nav::SensorMount assumed_mount = radar_mount(setup.assumed);
  nc.lever_arm_to_egi_s = assumed_mount.q_s_b.conjugate() * (-assumed_mount.lever_arm_b);
  nc.q_egi_s = assumed_mount.q_s_b.conjugate();
  RandomStream radar_init({seed, run, StreamSource::filter_init, 1});
  nav::RadarNavigator radar(nc, nav::perturbed_initial_estimate(sensors->radar.front(), nc.filter, radar_init), 0, dt);
  Recorder radar_rec(r.radar, record_epochs(duration, record_period), record_period, options.full_rate);

  // The EGI.
  const bool loosely = setup.truth.egi_mode == SensorSpec::EgiMode::loosely_coupled;
  std::optional<nav::StatisticalEgi> stat_egi;
  std::optional<imu::ImuErrorModel> egi_imu;
  std::unique_ptr<nav::FixSource> gnss;
  const bool gnss_satellites = setup.truth.gnss_source == SensorSpec::GnssSource::satellites;
  std::optional<nav::EgiLooselyCoupled> egi_filter;
  std::optional<Recorder> egi_rec;
  nav::SensorMount antenna;
  Ticks gnss_period = 0;
  if (loosely) {
    r.has_egi_filter = true;
    egi_imu.emplace(imu_errors(setup.truth.egi_imu, "sensors.egi_imu.grade"), seed, run, 0, dt);
    if (gnss_satellites) {
      gnss::GnssReceiverConfig rc = setup.truth.receiver;
      rc.rate_hz = setup.truth.gnss.rate_hz;
      gnss::PvtConfig pc;
      pc.assumed = setup.assumed.receiver.errors;
      pc.correct_ionosphere = setup.assumed.correct_ionosphere;
      pc.correct_troposphere = setup.assumed.correct_troposphere;
      gnss = std::make_unique<gnss::SatelliteFixSource>(rc, pc, c.true_satellites, c.satellites,
                                                        gnss::gps_from_utc(setup.scenario.epoch_ns), seed, run, 0);
    } else {
      gnss = std::make_unique<nav::GaussMarkovFixSource>(setup.truth.gnss, seed, run, 0);
    }
    gnss_period = gnss->period();
    require(gnss_period % dt == 0, "sensors.gnss.rate_hz", setup.truth.gnss.rate_hz, "must divide the truth rate");
    require(record_period % gnss_period == 0, "record.timeseries_rate_hz", c.record.timeseries_rate_hz,
            "must divide the GNSS rate");
    antenna.lever_arm_b = setup.truth.antenna_lever_arm_m;
    nav::EgiLooselyCoupledConfig ec;
    ec.filter = filter_config(setup.assumed.egi_imu, setup.egi_filter, "sensors.egi_imu.grade");
    ec.antenna_lever_arm_b = setup.assumed.antenna_lever_arm_m;
    ec.r_inflation = setup.egi_filter.r_inflation;
    RandomStream egi_init({seed, run, StreamSource::filter_init, 0});
    egi_filter.emplace(ec, nav::perturbed_initial_estimate(body->body.front().pva, ec.filter, egi_init), 0, dt);
    egi_rec.emplace(r.egi, record_epochs(duration, record_period), record_period, options.full_rate);
  } else {
    stat_egi.emplace(setup.truth.egi, seed, run);
  }

  double sats_sum = 0.0, pdop_sum = 0.0;  // over the GNSS solutions
  const std::size_t N = sensors->radar_imu.size();
  nav::InnovationRecord gnss_innov[2], radar_innov[3];  // reused every update
  for (std::size_t k = 0; k < N; ++k) {
    const Ticks t = static_cast<Ticks>(k + 1) * dt;
    const aircraft::TruthSample& ts = body->body[k + 1];
    if (loosely) {
      egi_filter->propagate(egi_imu->apply(body->egi_imu[k]));
      if (t % gnss_period == 0) {
        const earth::Pva ant = nav::sensor_pva(ts.pva, ts.omega_nb_b, antenna);
        nav::GnssFix fix = gnss->fix(t, ant.pos, ant.v_eb_n);
        if (!gnss_satellites) {  // the satellite receiver reports its own covariance
          fix.sigma_pos_n = setup.assumed.gnss.sigma_pos_m;  // what the receiver reports
          fix.sigma_vel_n = setup.assumed.gnss.sigma_vel_mps;
        }
        if (fix.valid) {
          ++r.gnss.fixes;
          sats_sum += fix.num_sats;
          pdop_sum += fix.pdop;
        } else {
          ++r.gnss.outages;
        }
        const int n = egi_filter->update(fix, gnss_innov);
        egi_rec->after_update(egi_filter->filter(), filter_truth(ts.pva, *egi_imu), gnss_innov, n);
      }
    }
    radar.propagate(radar_imu.apply(sensors->radar_imu[k]));
    sim_time = t;
    if (t % egi_period != 0) continue;
    nav::EgiOutput out;
    if (loosely) {
      out = egi_output_from_filter(egi_filter->filter());
    } else {
      out = stat_egi->measure(t, ts.pva);
      out.sigma_pos_n = setup.assumed.egi.sigma_pos_m;  // what the EGI reports
      out.sigma_vel_n = setup.assumed.egi.sigma_vel_mps;
      out.sigma_att_n = setup.assumed.egi.sigma_att_rad;
    }
    const int n = radar.update(out, radar_innov);
    radar_rec.after_update(radar.filter(), filter_truth(sensors->radar[k + 1], radar_imu), radar_innov, n);
  }
  radar_rec.finish(c.analysis);
  if (egi_rec) egi_rec->finish(c.analysis);
  if (loosely) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    r.gnss.mean_satellites = r.gnss.fixes > 0 ? sats_sum / static_cast<double>(r.gnss.fixes) : nan;
    r.gnss.mean_pdop = r.gnss.fixes > 0 ? pdop_sum / static_cast<double>(r.gnss.fixes) : nan;
  }
}

}  // namespace

const char* to_string(RunStatus s) {
  switch (s) {
    case RunStatus::ok: return "ok";
    case RunStatus::diverged: return "diverged";
    case RunStatus::failed: return "failed";
  }
  return "unknown";
}

std::int64_t record_epochs(Ticks duration, Ticks record_period) { return duration / record_period; }

FlightSummary summarize_flight(const aircraft::FlightResult& f) {
  FlightSummary s;
  s.flown = true;
  for (const aircraft::WaypointPass& p : f.passes) {
    const double lat = std::abs(p.lateral_m), ver = std::abs(p.vertical_m);
    s.max_lateral_miss_m = std::isnan(s.max_lateral_miss_m) ? lat : std::max(s.max_lateral_miss_m, lat);
    s.max_vertical_miss_m = std::isnan(s.max_vertical_miss_m) ? ver : std::max(s.max_vertical_miss_m, ver);
  }
  s.waypoints_passed = static_cast<std::int64_t>(f.passes.size());
  s.route_complete = f.route_complete;
  s.saturated_steps = static_cast<std::int64_t>(f.usage.saturated_steps);
  s.trim_residual = f.trim.residual;
  return s;
}

std::shared_ptr<const BodyTruth> make_body_truth(const ScenarioSpec& scenario, std::uint64_t seed, std::uint64_t run,
                                                 aircraft::FlightResult* flight) {
  require(scenario.truth == TruthSource::kinematic || scenario.is_six_dof(), "scenario.truth",
          static_cast<int>(scenario.truth), "must be \"kinematic\" or \"aircraft_6dof\"");
  auto out = std::make_shared<BodyTruth>();
  out->period = period_from_rate_hz(scenario.truth_rate_hz, "scenario.truth_rate_hz");
  const Ticks duration = ticks_from_seconds(scenario.duration_s, "scenario.duration_s");
  if (scenario.is_six_dof()) {
    aircraft::FlightResult f;
    aircraft::FlyOptions options;
    options.keep_log = flight != nullptr;  // a campaign run needs the truth, not the log
    aircraft::fly_into(flight_config(scenario), duration, seed, run, f, options);
    require(f.body.size() >= 2 && f.body[1].t - f.body[0].t == out->period, "scenario.truth_rate_hz",
            scenario.truth_rate_hz, "must be the 6-DOF flight's truth rate");
    out->flight = summarize_flight(f);
    if (flight) {
      out->body = f.body;
      out->w_gust_mps = f.w_gust_mps;
      *flight = std::move(f);
    } else {
      out->body = std::move(f.body);
      out->w_gust_mps = std::move(f.w_gust_mps);
    }
  } else {
    const aircraft::KinematicTrajectory traj(scenario.trajectory);
    require(duration > 0 && duration <= traj.duration(), "scenario.duration_s", scenario.duration_s,
            "must be > 0 and no longer than the route");
    require(duration % out->period == 0, "scenario.duration_s", scenario.duration_s,
            "must be a whole number of truth periods");
    out->body = traj.sample(out->period);
    out->body.resize(static_cast<std::size_t>(duration / out->period) + 1);
  }
  std::vector<earth::Pva> pva;
  pva.reserve(out->body.size());
  for (const auto& s : out->body) pva.push_back(s.pva);
  out->egi_imu = imu::inverse_ins({}, pva, to_seconds(out->period));
  return out;
}

std::shared_ptr<const SensorTruth> make_sensor_truth(const BodyTruth& body, const SensorSpec& truth_sensors,
                                                     std::uint64_t seed, std::uint64_t run) {
  auto out = std::make_shared<SensorTruth>();
  const nav::SensorMount mount = radar_mount(truth_sensors);
  mount.validate("sensors.radar_imu");
  out->radar.reserve(body.body.size());
  if (truth_sensors.radar_vibration == SensorSpec::Vibration::off) {
    for (const auto& s : body.body) out->radar.push_back(nav::sensor_pva(s.pva, s.omega_nb_b, mount));
  } else {
    require(truth_sensors.radar_vibration == SensorSpec::Vibration::nose, "sensors.radar_imu.vibration",
            static_cast<int>(truth_sensors.radar_vibration), "must be \"off\" or \"nose\"");
    aircraft::StructuralVibration vib(aircraft::VibrationConfig::nose_preset(), to_seconds(body.period), seed, run, 1);
    for (std::size_t k = 0; k < body.body.size(); ++k) {
      const aircraft::TruthSample& s = body.body[k];
      // The vertical gust at sample k drives the step from k (turbulence buffeting).
      const aircraft::VibrationSample v = vib.step(k < body.w_gust_mps.size() ? body.w_gust_mps[k] : 0.0);
      out->radar.push_back(nav::sensor_pva(s.pva, s.omega_nb_b, mount, v.d_m, v.theta_rad, v.v_mps));
    }
  }
  out->radar_imu = imu::inverse_ins({}, out->radar, to_seconds(body.period));
  return out;
}

SharedTruth make_shared_truth(const Campaign& campaign) {
  SharedTruth s;
  if (!trajectory_shared(campaign)) return s;
  try {
    s.body = make_body_truth(campaign.nominal.scenario, campaign.seed, 0);
    if (radar_truth_shared(campaign)) s.sensors = make_sensor_truth(*s.body, campaign.nominal.truth);
  } catch (const std::exception& e) {
    s = SharedTruth{};
    s.failure = e.what();
  }
  return s;
}

namespace {

/// One run; `setup` null means: apply `sample` to the campaign (a failure there is the run's).
RunResult run_impl(const Campaign& campaign, const RunSetup* setup, std::vector<SampledValue> sample,
                   std::uint64_t run, const SharedTruth& shared, const RunOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  RunResult r;
  r.run = run;
  r.sample = std::move(sample);
  Ticks sim_time = 0;
  try {
    RunSetup applied;
    if (!setup) applied = apply_sample(campaign, r.sample);
    simulate(campaign, setup ? *setup : applied, run, shared, options, r, sim_time);
  } catch (const nav::DivergenceError& e) {
    r.status = RunStatus::diverged;
    r.reason = e.what();
    sim_time = e.time();
  } catch (const std::exception& e) {
    r.status = RunStatus::failed;
    r.reason = e.what();
  }
  if (r.status != RunStatus::ok) {
    set_all_nan(r.radar);
    set_all_nan(r.egi);
  }
  r.end_time_s = to_seconds(sim_time);
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace

RunResult run_setup(const Campaign& campaign, const RunSetup& setup, std::vector<SampledValue> sample,
                    std::uint64_t run, const SharedTruth& shared, const RunOptions& options) {
  return run_impl(campaign, &setup, std::move(sample), run, shared, options);
}

RunResult run_one(const Campaign& campaign, const DispersionSampler& sampler, std::uint64_t run,
                  const SharedTruth& shared, const RunOptions& options) {
  return run_impl(campaign, nullptr, sampler.sample(run), run, shared, options);
}

}  // namespace navmc::engine
