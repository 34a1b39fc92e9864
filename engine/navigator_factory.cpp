#include "engine/navigator_factory.hpp"

#include <cmath>
#include <numbers>

#include "aircraft/dryden.hpp"
#include "aircraft/vibration.hpp"
#include "core/attitude.hpp"
#include "core/random.hpp"
#include "core/units.hpp"
#include "imu/grades.hpp"
#include "core/error.hpp"
#include "gnss/gps_time.hpp"
#include "nav/egi_tightly_coupled.hpp"
#include "nav/navigators.hpp"
#include "nav/sensor_mount.hpp"

namespace navmc::engine {
namespace {

/// The filter's model of a triad's in-run bias, one state per axis. The truth's bias (imu/
/// error_model.hpp) is a turn-on constant, a g-sensitive part and the flicker bank (one Gauss–
/// Markov process per decade, σ_i² = B² ln10/π): stationary, of variance σ_b² = σ_rep² + σ_g² +
/// Σσ_i², its change over T growing as the logarithm of T (D(T), flicker_change_variance).
///  - gauss_markov: a first-order Gauss–Markov process of that σ_b, its correlation time τ such
///    that its change over the horizon T = `bias_match_s` is the truth's: 2σ_b²(1 − e^{−T/τ}) =
///    D(T). An axis the aiding does not observe keeps the truth's σ_b instead of growing without
///    bound; one it observes forgets at the truth's rate at T. With a rate random walk K in the
///    assumed grade the bias is not stationary: a random walk of PSD D(T)/T + K² from σ_b.
///  - split: the bank's components of τ_i below `bias_white_below_s` c taken for white rate
///    noise of PSD Σ 2σ_i²τ_i (their PSD below the corner: over spans much longer than τ_i they
///    are indistinguishable from it; added to the ARW², flicker_white_psd), the state the rest:
///    σ_b² = σ_rep² + σ_g² + Σ_{τ_i ≥ c} σ_i², matched at T to those components' D(T). A single
///    state for the whole bank must forget at the fast components' rate, and so forgets the
///    slow ones' (the turn-on bias and decades of τ ≫ the run) at it too; split keeps them.
///    The truth of such a state is the bias less the fast components (bias_truth_cut_s).
///  - random_walk: the former model, σ_b and a random walk of PSD B² (over 100 s it allows
///    100 B² of change, about 18 × the bank's).
/// `process_noise_scale` k multiplies the driving PSD (for the Gauss–Markov process, τ/k).
nav::SensorStateConfig bias_assumption(const imu::TriadErrorConfig& c, double g_part, const FilterSpec& f,
                                        FilterSpec::Triad triad) {
  nav::SensorStateConfig s;
  const double k = f.process_noise_scale;
  const double cut = f.bias_truth_cut_s(triad);  // 0: the whole bank
  s.sigma = std::sqrt(c.bias_repeatability * c.bias_repeatability + imu::flicker_variance(c, cut) + g_part * g_part);
  if (f.bias_model == FilterSpec::BiasModel::random_walk) {
    s.model = nav::SensorStateModel::random_walk;
    s.psd = k * c.bias_instability * c.bias_instability;
    return s;
  }
  const double T = f.match_s(triad);
  const double d = imu::flicker_change_variance(c, T, cut);
  const double K2 = c.rate_random_walk * c.rate_random_walk;
  if (K2 > 0.0) {
    s.model = nav::SensorStateModel::random_walk;
    s.psd = k * (d / T + K2);
  } else if (d > 0.0) {
    // d < 2 Σσ_i² ≤ 2σ_b², so the logarithm's argument is in (0, 1).
    s.model = nav::SensorStateModel::gauss_markov;
    s.tau_s = -T / std::log1p(-d / (2.0 * s.sigma * s.sigma)) / k;
  } else {
    s.model = nav::SensorStateModel::random_constant;  // no in-run change assumed
  }
  return s;
}

bool egi_filter_flies(const RunSetup& setup) { return setup.truth.egi_filter(); }

BiasCuts bias_cuts(const FilterSpec& f) {
  return {f.bias_truth_cut_s(FilterSpec::Triad::accel), f.bias_truth_cut_s(FilterSpec::Triad::gyro)};
}

}  // namespace

std::array<Mat3, 3> vibration_measurement_covariance(const aircraft::VibrationConfig& v, const Quat& q_b_s,
                                                     const Vec3& lever_to_egi_s) {
  // The modes' geometry as the mode states have it (g = T + R × l, R, ω), summed.
  const nav::StationModes s = station_modes(v, q_b_s, lever_to_egi_s, aircraft::DrydenConfig{}, 0.0);
  std::array<Mat3, 3> c{Mat3::Zero(), Mat3::Zero(), Mat3::Zero()};
  for (int i = 0; i < s.count; ++i) {
    const nav::StationMode& m = s.modes[static_cast<std::size_t>(i)];
    const Vec3& g = m.displacement_s;
    const double w = m.omega_rps;
    c[0] += g * g.transpose();
    c[1] += w * w * g * g.transpose();
    c[2] += m.rotation_s * m.rotation_s.transpose();
  }
  return c;
}

nav::StationModes station_modes(const aircraft::VibrationConfig& v, const Quat& q_b_s, const Vec3& lever_to_egi_s,
                                const aircraft::DrydenConfig& turbulence, double h_agl_m) {
  nav::StationModes s;
  s.count = v.num_modes;
  for (int i = 0; i < v.num_modes; ++i) {
    const aircraft::StructuralMode& m = v.modes[static_cast<std::size_t>(i)];
    nav::StationMode& o = s.modes[static_cast<std::size_t>(i)];
    o.omega_rps = 2.0 * std::numbers::pi * m.frequency_hz;
    o.zeta = m.damping_ratio;
    const Vec3 T = q_b_s * m.translation_m, R = q_b_s * m.rotation_rad;
    o.displacement_s = T + R.cross(lever_to_egi_s);
    o.rotation_s = R;
    o.gust_gain = m.turbulence_gain;
  }
  if (turbulence.level != aircraft::DrydenConfig::Level::off) {
    s.sigma_w_mps = aircraft::dryden_intensities_mps(turbulence, h_agl_m).z();
    s.length_w_m = aircraft::dryden_filter_lengths_m(turbulence.spec, h_agl_m).z();
  }
  return s;
}

double vibration_rate_window_s(const aircraft::VibrationConfig& v) {
  double f_min = 0.0;
  for (int i = 0; i < v.num_modes; ++i) {
    const double f = v.modes[static_cast<std::size_t>(i)].frequency_hz;
    if (f_min == 0.0 || f < f_min) f_min = f;
  }
  return f_min > 0.0 ? kVibrationWindowPeriods / f_min : 0.0;
}

nav::SensorMount radar_mount(const SensorSpec& s) {
  nav::SensorMount m;
  m.lever_arm_b = s.radar_lever_arm_m;
  m.q_s_b = att::quat_from_euler({s.radar_mount_rad.x(), s.radar_mount_rad.y(), s.radar_mount_rad.z()});
  return m;
}

nav::InsFilterConfig filter_config(const ImuSpec& assumed_imu, const FilterSpec& f, const std::string& field) {
  const imu::ImuErrorConfig imu_cfg = imu::grade_preset(assumed_imu.grade, field).config;
  nav::InsFilterConfig fc;
  fc.type = f.type;
  fc.unscented = f.unscented;
  const double k = f.process_noise_scale;
  using Triad = FilterSpec::Triad;  // split: the fast flicker components as white noise
  fc.noise.gyro_psd = k * imu_cfg.gyro.noise_density * imu_cfg.gyro.noise_density +
                      k * imu::flicker_white_psd(imu_cfg.gyro, f.bias_truth_cut_s(Triad::gyro));
  fc.noise.accel_psd = k * imu_cfg.accel.noise_density * imu_cfg.accel.noise_density +
                       k * imu::flicker_white_psd(imu_cfg.accel, f.bias_truth_cut_s(Triad::accel));
  fc.noise.gyro_bias = bias_assumption(imu_cfg.gyro, imu_cfg.gyro_g_sensitivity * units::kStandardGravity * std::sqrt(3.0),
                                       f, Triad::gyro);
  fc.noise.accel_bias = bias_assumption(imu_cfg.accel, 0.0, f, Triad::accel);
  fc.noise.gyro_scale.sigma = imu_cfg.gyro.scale_factor;
  fc.noise.accel_scale.sigma = imu_cfg.accel.scale_factor;
  fc.covariance_rate_hz = f.covariance_rate_hz;
  fc.init_sigma_pos_m = f.init_sigma_pos_m;
  fc.init_sigma_vel_mps = f.init_sigma_vel_mps;
  fc.init_sigma_att_rad = f.init_sigma_att_rad;
  fc.gate_probability = f.gate_probability;
  return fc;
}

std::vector<NavigatorSlot> make_navigators(const Campaign& campaign, const RunSetup& setup, std::uint64_t seed,
                                           std::uint64_t run, const earth::Pva& egi_truth0,
                                           const earth::Pva& radar_truth0, Ticks imu_period) {
  std::vector<NavigatorSlot> out;
  // An EGI filter reports its error transition when the radar filter carries its errors as states.
  const bool radar_states = setup.radar_filter.aiding_errors == nav::AidingErrorModel::augmented ||
                            setup.radar_filter.aiding_errors == nav::AidingErrorModel::schmidt;
  const bool track = radar_states && setup.egi_filter.type == nav::EstimatorType::ekf;
  if (setup.truth.egi_mode == SensorSpec::EgiMode::tightly_coupled) {
    nav::EgiTightlyCoupledConfig tc;
    tc.filter = filter_config(setup.assumed.egi_imu, setup.egi_filter, "sensors.egi_imu.grade");
    tc.filter.track_output_errors = track;
    tc.antenna_lever_arm_b = setup.assumed.antenna_lever_arm_m;
    tc.r_inflation = setup.egi_filter.r_inflation;
    tc.assumed = setup.assumed.receiver.errors;
    tc.clock = setup.assumed.receiver.clock;
    tc.correct_ionosphere = setup.assumed.correct_ionosphere;
    tc.correct_troposphere = setup.assumed.correct_troposphere;
    tc.range_errors = setup.egi_filter.aiding_errors;
    tc.channels = setup.egi_filter.channels;
    tc.satellite_gate_probability = setup.egi_filter.satellite_gate_probability;
    tc.rate_hz = setup.truth.gnss.rate_hz;
    tc.ephemeris = campaign.satellites;
    tc.epoch = gnss::gps_from_utc(setup.scenario.epoch_ns);
    RandomStream init({seed, run, StreamSource::filter_init, 0});
    try {
      out.push_back({std::make_unique<nav::EgiTightlyCoupled>(
                         tc, nav::perturbed_initial_estimate(egi_truth0, tc.filter, init, setup.egi_filter.init_error_draw), 0, imu_period),
                     ImuSource::egi_imu, AidingSource::gnss,
                     period_from_rate_hz(setup.truth.gnss.rate_hz, "sensors.gnss.rate_hz"), bias_cuts(setup.egi_filter)});
    } catch (const ConfigError& e) {
      throw ConfigError("filters.egi." + e.field(), e.value(), e.rule());
    }
  } else if (egi_filter_flies(setup)) {
    nav::EgiLooselyCoupledConfig ec;
    ec.filter = filter_config(setup.assumed.egi_imu, setup.egi_filter, "sensors.egi_imu.grade");
    ec.filter.track_output_errors = track;
    ec.antenna_lever_arm_b = setup.assumed.antenna_lever_arm_m;
    ec.r_inflation = setup.egi_filter.r_inflation;
    ec.gnss_errors.model = setup.egi_filter.aiding_errors;
    ec.gnss_errors.white_fraction = setup.egi_filter.aiding_white_fraction;
    ec.gnss_errors.aiding_period_s = 1.0 / setup.truth.gnss.rate_hz;
    ec.gnss_errors.errors[0] = {setup.assumed.gnss.sigma_pos_m, setup.assumed.gnss.tau_pos_s};
    ec.gnss_errors.errors[1] = {setup.assumed.gnss.sigma_vel_mps, setup.assumed.gnss.tau_vel_s};
    RandomStream init({seed, run, StreamSource::filter_init, 0});
    out.push_back({std::make_unique<nav::EgiLooselyCoupled>(
                       ec, nav::perturbed_initial_estimate(egi_truth0, ec.filter, init, setup.egi_filter.init_error_draw), 0, imu_period),
                   ImuSource::egi_imu, AidingSource::gnss,
                   period_from_rate_hz(setup.truth.gnss.rate_hz, "sensors.gnss.rate_hz"), bias_cuts(setup.egi_filter)});
  }
  nav::RadarNavigatorConfig nc;
  nc.filter = filter_config(setup.assumed.radar_imu, setup.radar_filter, "sensors.radar_imu.grade");
  nc.r_inflation = setup.radar_filter.r_inflation;
  nc.use_attitude = setup.radar_filter.use_attitude;
  nc.use_position = setup.radar_filter.use_position;
  nc.egi_errors.model = setup.radar_filter.aiding_errors;
  if (radar_states) {  // the gyro's white noise per sample (a split model's fast flicker is not white at it)
    const double N = imu::grade_preset(setup.assumed.radar_imu.grade, "sensors.radar_imu.grade").config.gyro.noise_density;
    nc.rate_noise_var = setup.radar_filter.process_noise_scale * N * N / to_seconds(imu_period);
  }
  nc.egi_errors.white_fraction = setup.radar_filter.aiding_white_fraction;
  nc.egi_errors.aiding_period_s = 1.0 / setup.truth.egi.rate_hz;
  const nav::StatisticalEgiConfig& egi = setup.assumed.egi;
  nc.egi_errors.errors = {nav::CorrelatedError{egi.sigma_pos_m, egi.tau_s}, nav::CorrelatedError{egi.sigma_vel_mps, egi.tau_s},
                          nav::CorrelatedError{egi.sigma_att_rad, egi.tau_s}};
  // A filter EGI handing over its errors: the radar filter carries its sensor errors too.
  nc.egi_sensor_states = setup.radar_filter.egi_sensor_states && track && egi_filter_flies(setup) && egi.tau_s > 0.0;
  const nav::SensorMount assumed_mount = radar_mount(setup.assumed);
  nc.lever_arm_to_egi_s = assumed_mount.q_s_b.conjugate() * (-assumed_mount.lever_arm_b);
  nc.q_egi_s = assumed_mount.q_s_b.conjugate();
  if (setup.assumed.radar_vibration == SensorSpec::Vibration::nose) {
    const aircraft::VibrationConfig preset = aircraft::VibrationConfig::nose_preset();
    const Quat q_b_s = assumed_mount.q_s_b.conjugate();
    nc.filter.rate_window_s = vibration_rate_window_s(preset);
    // As states (the extended filter only carries aiding-error states), else as white R.
    if (setup.radar_filter.vibration_model == FilterSpec::VibrationModel::states &&
        setup.radar_filter.type == nav::EstimatorType::ekf) {
      // The gust forcing the modes, in the turbulence the scenario names (6-DOF), at its start altitude.
      aircraft::DrydenConfig turbulence;  // off
      double h_agl_m = 0.0;
      if (setup.scenario.is_six_dof()) {
        const aircraft::FlightConfig& flight = setup.scenario.six_dof.flight;
        turbulence = flight.wind.turbulence;
        h_agl_m = flight.start.pos.h - flight.wind.ground_height_m;
      }
      nc.modes = station_modes(preset, q_b_s, nc.lever_arm_to_egi_s, turbulence, h_agl_m);
    } else {
      nc.vibration_cov_s = vibration_measurement_covariance(preset, q_b_s, nc.lever_arm_to_egi_s);
    }
  }
  RandomStream init({seed, run, StreamSource::filter_init, 1});
  out.push_back({std::make_unique<nav::RadarNavigator>(
                     nc, nav::perturbed_initial_estimate(radar_truth0, nc.filter, init, setup.radar_filter.init_error_draw), 0, imu_period),
                 ImuSource::radar_imu, AidingSource::egi,
                 period_from_rate_hz(setup.truth.egi.rate_hz, "sensors.egi.rate_hz"), bias_cuts(setup.radar_filter)});
  return out;
}

std::vector<NavigatorPlan> navigator_plans(const Campaign& c) { return navigator_plans(c, c.nominal); }

std::vector<NavigatorPlan> navigator_plans(const Campaign& c, const RunSetup& setup) {
  const Ticks imu_period = period_from_rate_hz(c.nominal.scenario.truth_rate_hz, "scenario.truth_rate_hz");
  std::vector<NavigatorPlan> plans;
  for (const NavigatorSlot& s : make_navigators(c, setup, c.seed, 0, earth::Pva{}, earth::Pva{}, imu_period)) {
    const nav::Navigator& n = *s.navigator;
    plans.push_back({n.name(), n.layout(), {n.measurement_types().begin(), n.measurement_types().end()},
                     s.aiding_period});
  }
  return plans;
}

}  // namespace navmc::engine
