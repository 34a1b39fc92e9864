/// @file campaign_params.cpp
/// The parameter table (campaign_params.hpp), reading one key of it, the dispersion targets
/// it yields, and applying one run's sample to the nominal RunSetup through it.

#include "engine/campaign_params.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

#include "core/text_file.hpp"
#include "engine/campaign_internal.hpp"
#include "imu/grades.hpp"

namespace navmc::engine {
namespace campaign_detail {
namespace {

const Unit kNoUnit{"", "", "", 1.0, "", ""};
const Unit kMetre{"m", "m", "m", 1.0, "", ""};
const Unit kMetrePerSecond{"m/s", "m/s", "m/s", 1.0, "", ""};
const Unit kSecond{"s", "s", "s", 1.0, "", ""};
const Unit kHertz{"Hz", "Hz", "Hz", 1.0, "", ""};
const Unit kOne{"1", "1", "1", 1.0, "", ""};
const Unit kDegree{"degree", "deg", "rad", kDeg_rad, "_deg", "_rad"};
const Unit kFoot{"ft", "ft", "m", units::kFoot_m, "_ft", "_m"};
const Unit kNanosecond{"ns", "ns", "ns", 1.0, "", ""};

using SensorNumber = std::function<double&(SensorSpec&)>;
using SensorVec3 = std::function<Vec3&(SensorSpec&)>;
using SensorFlag = std::function<bool&(SensorSpec&)>;
using ScenarioNumber = std::function<double&(ScenarioSpec&)>;

/// [lo, hi] in the file's unit for every component of a lever arm.
Range lever_arm_range() { return Range::open(-kMaxLeverArm_m, kMaxLeverArm_m); }  // as nav::SensorMount

/// What every entry has; the builders below add the accessor and the flags.
Param entry(std::string path, ParamKind kind, const Unit& unit, Range range, std::string comment) {
  Param p;
  p.path = std::move(path);
  p.kind = kind;
  p.unit = unit;
  p.range = std::move(range);
  p.comment = std::move(comment);
  return p;
}

Param sensor_number(std::string path, const Unit& unit, Range range, SensorNumber field, std::string comment) {
  Param p = entry(std::move(path), ParamKind::number, unit, std::move(range), std::move(comment));
  p.number = [field](RunSetup&, SensorSpec& s) -> double& { return field(s); };
  return p;
}

Param sensor_vec3(std::string path, const Unit& unit, Range range, SensorVec3 field, std::string comment) {
  Param p = entry(std::move(path), ParamKind::vec3, unit, std::move(range), std::move(comment));
  p.vec3 = [field](RunSetup&, SensorSpec& s) -> Vec3& { return field(s); };
  return p;
}

Param sensor_flag(std::string path, SensorFlag field, std::string comment = {}) {
  Param p = entry(std::move(path), ParamKind::flag, kNoUnit, Range::any(), std::move(comment));
  p.dispersible = false;
  p.flag = [field](RunSetup&, SensorSpec& s) -> bool& { return field(s); };
  return p;
}

/// A correlation time [s]: >= 0, or inf.
Param sensor_tau(std::string path, SensorNumber field, std::string comment) {
  Param p = sensor_number(std::move(path), kSecond, Range::non_negative(), field, std::move(comment));
  p.allow_inf = true;
  return p;
}

/// An output rate [Hz] with a whole-ns period; not dispersible (the rates are the structure
/// the rules between keys check once).
Param sensor_rate(std::string path, SensorNumber field, std::string comment) {
  Param p = sensor_number(std::move(path), kHertz, Range::positive(), std::move(field), std::move(comment));
  p.is_rate = true;
  p.dispersible = false;
  return p;
}

/// A preset whose name is the index of an enum or a field of SensorSpec.
Param sensor_preset(std::string path, std::vector<std::string> options,
                    std::function<std::string(const SensorSpec&)> get,
                    std::function<void(SensorSpec&, const std::string&)> set, std::string comment = {}) {
  Param p = entry(std::move(path), ParamKind::preset, kNoUnit, Range::any(), std::move(comment));
  p.options = std::move(options);
  p.get_preset = [get](RunSetup&, SensorSpec& s) { return get(s); };
  p.set_preset = [set](RunSetup&, SensorSpec& s, const std::string& name) { set(s, name); };
  return p;
}

/// A world key of the flight: it moves the body truth trajectory.
Param world_number(std::string path, const Unit& unit, Range range, ScenarioNumber field, std::string comment,
                   std::optional<TruthSource> truth_only = std::nullopt) {
  Param p = entry(std::move(path), ParamKind::number, unit, std::move(range), std::move(comment));
  p.side = Side::world;
  p.changes_trajectory = true;
  p.truth_only = truth_only;
  p.number = [field](RunSetup& s, SensorSpec&) -> double& { return field(s.scenario); };
  return p;
}

void add_sensor_params(std::vector<Param>& v) {
  // An IMU's grade preset and misalignment flag (the EGI's IMU has no other key).
  const auto imu = [&](const std::string& section, ImuSpec SensorSpec::*member, std::string misalignment_comment) {
    v.push_back(sensor_preset(
        section + ".grade", preset_names(), [member](const SensorSpec& s) { return (s.*member).grade; },
        [member](SensorSpec& s, const std::string& name) { (s.*member).grade = name; }));
    v.push_back(sensor_flag(
        section + ".misalignment", [member](SensorSpec& s) -> bool& { return (s.*member).misalignment; },
        std::move(misalignment_comment)));
  };
  imu("sensors.radar_imu", &SensorSpec::radar_imu, "simulate the triad's mounting misalignment");
  v.push_back(sensor_vec3("sensors.radar_imu.lever_arm_m", kMetre, lever_arm_range(),
                          [](SensorSpec& s) -> Vec3& { return s.radar_lever_arm_m; },
                          "m, body axes, from the EGI reference point"));
  v.push_back(sensor_vec3("sensors.radar_imu.mount_deg", kDegree, Range::in_range(-180.0, 180.0),
                          [](SensorSpec& s) -> Vec3& { return s.radar_mount_rad; }, "rad ({file}), roll, pitch, yaw"));
  v.push_back(sensor_preset(
      "sensors.radar_imu.vibration", vibration_names(),
      [](const SensorSpec& s) { return name_of(vibration_names(), s.radar_vibration); },
      [](SensorSpec& s, const std::string& name) {
        s.radar_vibration = enum_of<SensorSpec::Vibration>(vibration_names(), name);
      },
      "structural vibration at the station (world: shakes it; filter: its modes in the radar filter's R)"));
  imu("sensors.egi_imu", &SensorSpec::egi_imu, "");

  Param mode = sensor_preset(
      "sensors.egi.mode", kEgiModeNames,
      [](const SensorSpec& s) { return name_of(kEgiModeNames, s.egi_mode); },
      [](SensorSpec& s, const std::string& name) { s.egi_mode = enum_of<SensorSpec::EgiMode>(kEgiModeNames, name); });
  mode.dispersible = false;
  v.push_back(std::move(mode));
  // The EGI output rate is the world's (what the EGI delivers); the filters take what comes, so
  // it has no filter side. Dispersible, e.g. over a grid of the rates the paper leaves open.
  Param egi_rate = sensor_rate("sensors.egi.rate_hz", [](SensorSpec& s) -> double& { return s.egi.rate_hz; },
                               "Hz, EGI output rate");
  egi_rate.dispersible = true;
  egi_rate.side = Side::world;
  egi_rate.number = [](RunSetup& s, SensorSpec&) -> double& { return s.truth.egi.rate_hz; };
  v.push_back(std::move(egi_rate));
  v.push_back(sensor_vec3("sensors.egi.sigma_pos_m", kMetre, Range::non_negative(),
                          [](SensorSpec& s) -> Vec3& { return s.egi.sigma_pos_m; }, "m, 1 sigma N, E, D"));
  v.push_back(sensor_vec3("sensors.egi.sigma_vel_mps", kMetrePerSecond, Range::non_negative(),
                          [](SensorSpec& s) -> Vec3& { return s.egi.sigma_vel_mps; }, "m/s, 1 sigma N, E, D"));
  v.push_back(sensor_vec3("sensors.egi.sigma_att_deg", kDegree, Range::non_negative(),
                          [](SensorSpec& s) -> Vec3& { return s.egi.sigma_att_rad; }, "rad ({file}), 1 sigma"));
  v.push_back(sensor_tau("sensors.egi.tau_s", [](SensorSpec& s) -> double& { return s.egi.tau_s; },
                         "s (0 = white, inf = constant per run)"));

  v.push_back(sensor_rate("sensors.gnss.rate_hz", [](SensorSpec& s) -> double& { return s.gnss.rate_hz; }, "Hz"));
  v.push_back(sensor_vec3("sensors.gnss.sigma_pos_m", kMetre, Range::non_negative(),
                          [](SensorSpec& s) -> Vec3& { return s.gnss.sigma_pos_m; }, "m, 1 sigma N, E, D"));
  v.push_back(sensor_vec3("sensors.gnss.sigma_vel_mps", kMetrePerSecond, Range::non_negative(),
                          [](SensorSpec& s) -> Vec3& { return s.gnss.sigma_vel_mps; }, "m/s, 1 sigma N, E, D"));
  v.push_back(sensor_tau("sensors.gnss.tau_pos_s", [](SensorSpec& s) -> double& { return s.gnss.tau_pos_s; }, "s"));
  v.push_back(sensor_tau("sensors.gnss.tau_vel_s", [](SensorSpec& s) -> double& { return s.gnss.tau_vel_s; }, "s"));
  v.push_back(sensor_vec3("sensors.gnss.antenna_lever_arm_m", kMetre, lever_arm_range(),
                          [](SensorSpec& s) -> Vec3& { return s.antenna_lever_arm_m; },
                          "m, body axes, from the EGI reference point"));
  Param source = sensor_preset(
      "sensors.gnss.source", kGnssSourceNames,
      [](const SensorSpec& s) { return name_of(kGnssSourceNames, s.gnss_source); },
      [](SensorSpec& s, const std::string& name) {
        s.gnss_source = enum_of<SensorSpec::GnssSource>(kGnssSourceNames, name);
      },
      "the sigma/tau keys above are the gauss_markov source's");
  source.dispersible = false;
  v.push_back(std::move(source));
  // The budget preset resets every budget value: the keys after it start from the preset.
  v.push_back(sensor_preset(
      "sensors.gnss.errors", kGnssErrorNames, [](const SensorSpec& s) { return s.gnss_errors; },
      [](SensorSpec& s, const std::string& name) {
        s.gnss_errors = name;
        s.receiver.errors = gnss::GnssErrorBudget::preset(name);
      },
      "budget preset the values below start from"));
  // The budget's σ (>= 0) and correlation times (>= 0 or inf), in the budget's order.
  const auto budget = [&](const std::string& key, const Unit& unit, double gnss::GnssErrorBudget::*field,
                          std::string comment) {
    SensorNumber ref = [field](SensorSpec& s) -> double& { return s.receiver.errors.*field; };
    v.push_back(unit.si == "s" ? sensor_tau("sensors.gnss." + key, ref, std::move(comment))
                               : sensor_number("sensors.gnss." + key, unit, Range::non_negative(), ref,
                                               std::move(comment)));
  };
  using gnss::GnssErrorBudget;
  budget("pr_markov_sigma_m", kMetre, &GnssErrorBudget::pr_markov_sigma_m, "m, per-satellite Gauss-Markov residual");
  budget("pr_markov_tau_s", kSecond, &GnssErrorBudget::pr_markov_tau_s, "s");
  budget("pr_noise_sigma_m", kMetre, &GnssErrorBudget::pr_noise_sigma_m, "m at zenith, / sin(elevation)");
  budget("multipath_sigma_m", kMetre, &GnssErrorBudget::multipath_sigma_m, "m at zenith, / sin(elevation)");
  budget("multipath_tau_s", kSecond, &GnssErrorBudget::multipath_tau_s, "s");
  budget("prr_common_sigma_mps", kMetrePerSecond, &GnssErrorBudget::prr_common_sigma_mps, "m/s, eq. 11 common chain");
  budget("prr_common_tau_s", kSecond, &GnssErrorBudget::prr_common_tau_s, "s");
  budget("prr_sat_sigma_mps", kMetrePerSecond, &GnssErrorBudget::prr_sat_sigma_mps,
         "m/s, eq. 11 per-satellite white noise");
  // The model accepts [0, 90) degrees; the campaign keeps a mask that leaves some sky.
  v.push_back(sensor_number("sensors.gnss.mask_deg", kDegree, Range::in_range(0.0, 89.0),
                            [](SensorSpec& s) -> double& { return s.receiver.mask_rad; }, "rad ({file})"));
  Param osc = sensor_preset(
      "sensors.gnss.oscillator", kOscillatorNames, [](const SensorSpec& s) { return s.oscillator; },
      [](SensorSpec& s, const std::string& name) {
        s.oscillator = name;
        s.receiver.clock = gnss::ReceiverClockConfig::preset(name);
      });
  osc.dynamic_comment = [](const RunSetup&, const SensorSpec& s) {
    return "h0 = " + num(s.receiver.clock.h0) + " s, h-2 = " + num(s.receiver.clock.h_minus2) + " 1/s";
  };
  v.push_back(std::move(osc));
  v.push_back(sensor_flag("sensors.gnss.ionosphere", [](SensorSpec& s) -> bool& { return s.receiver.ionosphere; },
                          "the signal carries the Klobuchar delay"));
  v.push_back(sensor_flag("sensors.gnss.troposphere", [](SensorSpec& s) -> bool& { return s.receiver.troposphere; },
                          "the signal carries the Saastamoinen/Niell delay"));
  v.push_back(sensor_flag("sensors.gnss.correct_ionosphere",
                          [](SensorSpec& s) -> bool& { return s.correct_ionosphere; }));
  v.push_back(sensor_flag("sensors.gnss.correct_troposphere",
                          [](SensorSpec& s) -> bool& { return s.correct_troposphere; }));

  for (Param& p : v) {
    if (p.section() == "sensors.egi") p.validate = [](RunSetup&, SensorSpec& s) { s.egi.validate(); };
    if (p.section() == "sensors.gnss") {
      p.validate = [](RunSetup&, SensorSpec& s) {
        s.gnss.validate();
        s.receiver.errors.validate();
      };
    }
  }
}

void add_scenario_params(std::vector<Param>& v) {
  const TruthSource kin = TruthSource::kinematic, six = TruthSource::aircraft_6dof;
  // The start of either truth: the kinematic start's fields, or the 6-DOF start's.
  v.push_back(world_number("scenario.start.lat_deg", kDegree, Range::in_range(-90.0, 90.0),
                           [](ScenarioSpec& s) -> double& {
                             return s.is_six_dof() ? s.six_dof.flight.start.pos.lat : s.trajectory.start.pos.lat;
                           },
                           "rad ({file})"));
  v.push_back(world_number("scenario.start.lon_deg", kDegree, Range::in_range(-180.0, 180.0),
                           [](ScenarioSpec& s) -> double& {
                             return s.is_six_dof() ? s.six_dof.flight.start.pos.lon : s.trajectory.start.pos.lon;
                           },
                           "rad ({file})"));
  v.push_back(world_number("scenario.start.alt_ft", kFoot, Range::any(),
                           [](ScenarioSpec& s) -> double& {
                             return s.is_six_dof() ? s.six_dof.flight.start.pos.h : s.trajectory.start.pos.h;
                           },
                           "m above the WGS-84 ellipsoid ({file})"));
  Param heading = world_number("scenario.start.heading_deg", kDegree, Range::in_range(-360.0, 360.0),
                               [](ScenarioSpec& s) -> double& {
                                 return s.is_six_dof() ? s.six_dof.flight.start.course_rad
                                                       : s.trajectory.start.heading_rad;
                               },
                               "rad ({file})");
  heading.comment_six_dof = "rad ({file}), ground track";
  v.push_back(std::move(heading));
  v.push_back(world_number("scenario.start.speed_mps", kMetrePerSecond, Range::positive(),
                           [](ScenarioSpec& s) -> double& { return s.trajectory.start.speed_mps; }, "m/s", kin));
  v.push_back(world_number("scenario.start.airspeed_mps", kMetrePerSecond, Range::positive(),
                           [](ScenarioSpec& s) -> double& { return s.six_dof.flight.start.airspeed_mps; },
                           "m/s, true airspeed of the trim", six));
  Param gamma = world_number("scenario.start.gamma_deg", kDegree, Range::in_range(-90.0, 90.0),
                             [](ScenarioSpec& s) -> double& {
                               return s.is_six_dof() ? s.six_dof.flight.start.gamma_rad : s.trajectory.start.gamma_rad;
                             },
                             "rad ({file})");
  gamma.comment_six_dof = "rad ({file}), air-relative flight path";
  gamma.dispersible = false;
  v.push_back(std::move(gamma));
  for (Param& p : v) {
    if (p.section() != "scenario.start") continue;
    p.validate = [](RunSetup& s, SensorSpec&) {
      if (s.scenario.is_six_dof()) {
        flight_config(s.scenario).validate();
      } else {
        s.scenario.trajectory.validate();
      }
    };
  }

  v.push_back(world_number("scenario.wind.speed_mps", kMetrePerSecond, Range::non_negative(),
                           [](ScenarioSpec& s) -> double& { return s.six_dof.wind_speed_mps; }, "m/s, steady", six));
  v.push_back(world_number("scenario.wind.from_deg", kDegree, Range::in_range(-360.0, 360.0),
                           [](ScenarioSpec& s) -> double& { return s.six_dof.wind_from_rad; },
                           "rad ({file}), blowing from", six));
  const auto world_preset = [&](std::string path, const std::vector<std::string>& names, auto field) {
    Param p = entry(std::move(path), ParamKind::preset, kNoUnit, Range::any(), {});
    p.side = Side::world;
    p.changes_trajectory = true;
    p.truth_only = six;
    p.options = names;
    p.get_preset = [names, field](RunSetup& s, SensorSpec&) {
      return name_of(names, field(s));
    };
    p.set_preset = [names, field](RunSetup& s, SensorSpec&, const std::string& name) {
      auto& f = field(s);
      f = enum_of<std::remove_reference_t<decltype(f)>>(names, name);
    };
    return p;
  };
  Param level = world_preset("scenario.wind.turbulence", turbulence_level_names(),
                             [](RunSetup& s) -> aircraft::DrydenConfig::Level& {
                               return s.scenario.six_dof.flight.wind.turbulence.level;
                             });
  level.dynamic_comment = [](const RunSetup& s, const SensorSpec&) -> std::string {
    return s.scenario.six_dof.flight.wind.turbulence.level == aircraft::DrydenConfig::Level::off
               ? "no turbulence"
               : "Dryden, drawn per run";
  };
  v.push_back(std::move(level));
  Param spec = world_preset("scenario.wind.turbulence_spec", turbulence_spec_names(),
                            [](RunSetup& s) -> aircraft::DrydenConfig::Spec& {
                              return s.scenario.six_dof.flight.wind.turbulence.spec;
                            });
  spec.dispersible = false;
  v.push_back(std::move(spec));
  Param ground = world_number("scenario.wind.ground_height_m", kMetre, Range::any(),
                              [](ScenarioSpec& s) -> double& { return s.six_dof.flight.wind.ground_height_m; },
                              "m above the ellipsoid (turbulence height above ground)", six);
  ground.dispersible = false;
  v.push_back(std::move(ground));
  // The flight's length and rates (not dispersible: the rules between keys check them once).
  const auto structure = [&](Param p) {
    p.changes_trajectory = false;
    p.dispersible = false;
    v.push_back(std::move(p));
  };
  structure(world_number("scenario.duration_s", kSecond, Range::positive(),
                         [](ScenarioSpec& s) -> double& { return s.duration_s; }, "s"));
  Param truth_rate = world_number("scenario.truth_rate_hz", kHertz, Range::positive(),
                                  [](ScenarioSpec& s) -> double& { return s.truth_rate_hz; },
                                  "Hz, truth and IMU sample rate");
  truth_rate.is_rate = true;
  structure(std::move(truth_rate));
  Param dynamics = world_number("scenario.dynamics_rate_hz", kHertz, Range::positive(),
                                [](ScenarioSpec& s) -> double& { return s.six_dof.flight.dynamics_rate_hz; },
                                "Hz, autopilot and gust rate of the 6-DOF flight", six);
  dynamics.is_rate = true;
  structure(std::move(dynamics));
  Param substeps = entry("scenario.integration_substeps", ParamKind::integer, kNoUnit, Range::in_range(1, 16), {});
  substeps.side = Side::world;
  substeps.truth_only = six;
  substeps.integer = [](RunSetup& s, SensorSpec&) -> int& { return s.scenario.six_dof.flight.integration_substeps; };
  substeps.dynamic_comment = [](const RunSetup& s, const SensorSpec&) {
    const aircraft::FlightConfig& f = s.scenario.six_dof.flight;
    return "RK4 steps per dynamics step (" + num(f.dynamics_rate_hz * f.integration_substeps) + " Hz)";
  };
  structure(std::move(substeps));
  v.push_back(world_number("scenario.xcg", kOne, Range::in_range(0.0, 1.0),
                           [](ScenarioSpec& s) -> double& { return s.six_dof.flight.params.xcg; },
                           "1, centre of gravity, fraction of the mean chord", six));
  // The air and the airframe: the 6-DOF model's validation of the flight.
  for (Param& p : v) {
    if (p.section() == "scenario.wind" || p.path == "scenario.xcg") {
      p.validate = [](RunSetup& s, SensorSpec&) { flight_config(s.scenario).validate(); };
    }
  }

  // [[scenario.outages]]: the start and length of each aiding outage (its `aiding` kind is
  // read with the array). Dispersible per element; they change no trajectory.
  const auto outage_number = [&](std::string key, Range range, double AidingOutage::*member, std::string comment) {
    Param p = entry("scenario.outages." + key, ParamKind::number, kSecond, std::move(range), std::move(comment));
    p.side = Side::world;
    p.array = "scenario.outages";
    p.element_number = [member](RunSetup& s, std::size_t i) -> double& {
      std::vector<AidingOutage>& o = s.scenario.outages;
      require(i < o.size(), "scenario.outages", i,
              ("must name one of the campaign's " + std::to_string(o.size()) + " outage(s)").c_str());
      return o[i].*member;
    };
    p.validate = [](RunSetup& s, SensorSpec&) {
      for (std::size_t i = 0; i < s.scenario.outages.size(); ++i) {
        if (const auto bad = outage_violation(s, i)) {
          const AidingOutage& o = s.scenario.outages[i];
          throw ConfigError("scenario.outages[" + std::to_string(i) + "]." + bad->first,
                            bad->first == "aiding" ? name_of(outage_aiding_names(), o.aiding) : num(o.duration_s),
                            bad->second);
        }
      }
    };
    v.push_back(std::move(p));
  };
  outage_number("start_s", Range::non_negative(), &AidingOutage::start_s, "s from the flight's start");
  outage_number("duration_s", Range::positive(), &AidingOutage::duration_s, "s");

  // [[scenario.gnss_events]]: the start and length of each event of the EGI's receiver (its
  // kind and the kind's values are read with the array). Dispersible per element, as above.
  const auto event_number = [&](std::string key, Range range, double gnss::GnssEvent::*member, std::string comment) {
    Param p = entry("scenario.gnss_events." + key, ParamKind::number, kSecond, std::move(range), std::move(comment));
    p.side = Side::world;
    p.array = "scenario.gnss_events";
    p.element_number = [member](RunSetup& s, std::size_t i) -> double& {
      std::vector<gnss::GnssEvent>& e = s.scenario.gnss_events;
      require(i < e.size(), "scenario.gnss_events", i,
              ("must name one of the campaign's " + std::to_string(e.size()) + " GNSS event(s)").c_str());
      return e[i].*member;
    };
    p.validate = [](RunSetup& s, SensorSpec&) {
      for (std::size_t i = 0; i < s.scenario.gnss_events.size(); ++i) {
        if (const auto bad = gnss_event_violation(s, i)) {
          const gnss::GnssEvent& e = s.scenario.gnss_events[i];
          throw ConfigError("scenario.gnss_events[" + std::to_string(i) + "]." + bad->first,
                            bad->first == "kind" ? name_of(gnss_event_kind_names(), e.kind) : num(e.duration_s),
                            bad->second);
        }
      }
    };
    v.push_back(std::move(p));
  };
  event_number("start_s", Range::non_negative(), &gnss::GnssEvent::start_s, "s from the flight's start");
  event_number("duration_s", Range::positive(), &gnss::GnssEvent::duration_s, "s");

  Param epoch = entry("scenario.epoch", ParamKind::time, kNanosecond, Range::any(), {});
  epoch.side = Side::world;
  epoch.time = [](RunSetup& s, SensorSpec&) -> std::int64_t& { return s.scenario.epoch_ns; };
  epoch.dynamic_comment = [](const RunSetup& s, const SensorSpec&) {
    return std::to_string(s.scenario.epoch_ns) + " ns since 1970-01-01T00:00:00Z";
  };
  v.push_back(std::move(epoch));
}

void add_filter_params(std::vector<Param>& v) {
  for (const auto& [name, member] : {std::pair{std::string("radar"), &RunSetup::radar_filter},
                                     std::pair{std::string("egi"), &RunSetup::egi_filter}}) {
    const std::string at = "filters." + name + ".";
    const auto number = [&, m = member](const std::string& key, const Unit& unit, Range range,
                                        double FilterSpec::*field, std::string comment) {
      Param p = entry(at + key, ParamKind::number, unit, std::move(range), std::move(comment));
      p.side = Side::filter;
      p.number = [m, field](RunSetup& s, SensorSpec&) -> double& { return (s.*m).*field; };
      return p;
    };
    const auto vec3 = [&, m = member](const std::string& key, const Unit& unit, Vec3 FilterSpec::*field,
                                      std::string comment) {
      Param p = entry(at + key, ParamKind::vec3, unit, Range::positive(), std::move(comment));
      p.side = Side::filter;
      p.vec3 = [m, field](RunSetup& s, SensorSpec&) -> Vec3& { return (s.*m).*field; };
      return p;
    };
    // The estimator (nav/estimators.hpp) and the unscented filter's sigma-point spread
    // (nav/unscented.hpp; its rules for the n states of these filters' layout, ins_error_layout()).
    Param type = entry(at + "type", ParamKind::preset, kNoUnit, Range::any(), "ekf: extended, ukf: unscented");
    type.side = Side::filter;
    type.options = estimator_type_names();
    type.get_preset = [m = member](RunSetup& s, SensorSpec&) { return name_of(estimator_type_names(), (s.*m).type); };
    type.set_preset = [m = member](RunSetup& s, SensorSpec&, const std::string& name) {
      (s.*m).type = enum_of<nav::EstimatorType>(estimator_type_names(), name);
    };
    v.push_back(std::move(type));
    const auto sigma_point = [&, m = member](const std::string& key, Range range, double nav::UnscentedParams::*field,
                                             std::string comment) {
      Param p = entry(at + key, ParamKind::number, kOne, std::move(range), std::move(comment));
      p.side = Side::filter;
      p.number = [m, field](RunSetup& s, SensorSpec&) -> double& { return (s.*m).unscented.*field; };
      p.validate = [m, at](RunSetup& s, SensorSpec&) { (s.*m).unscented.validate(ins_error_layout().dim(), at + "ukf"); };
      return p;
    };
    v.push_back(sigma_point("ukf_alpha", Range::open_closed(0.0, 1.0), &nav::UnscentedParams::alpha,
                            "1, sigma-point spread (ukf only)"));
    v.push_back(sigma_point("ukf_beta", Range::non_negative(), &nav::UnscentedParams::beta,
                            "1, prior distribution (2: Gaussian; ukf only)"));
    v.push_back(sigma_point("ukf_kappa", Range::greater_than(-static_cast<double>(ins_error_layout().dim())),
                            &nav::UnscentedParams::kappa, "1, secondary scaling, n + kappa > 0 (ukf only)"));
    Param rate = number("covariance_rate_hz", kHertz, Range::positive(), &FilterSpec::covariance_rate_hz, "Hz");
    rate.is_rate = true;
    rate.validate = [m = member](RunSetup& s, SensorSpec&) {
      const double x = (s.*m).covariance_rate_hz;
      const Ticks cov = period_from_rate_hz(x, "covariance_rate_hz");
      const Ticks imu = period_from_rate_hz(s.scenario.truth_rate_hz, "truth_rate_hz");
      require(cov % imu == 0, "covariance_rate_hz", x,
              ("must divide the IMU rate " + num(s.scenario.truth_rate_hz) + " Hz").c_str());
    };
    v.push_back(std::move(rate));
    v.push_back(number("process_noise_scale", kOne, Range::positive(), &FilterSpec::process_noise_scale, "1"));
    v.push_back(number("r_inflation", kOne, Range::positive(), &FilterSpec::r_inflation, "1"));
    static const std::vector<std::string> kBiasModels{"gauss_markov", "random_walk", "split"};
    Param bias = entry(at + "bias_model", ParamKind::preset, kNoUnit, Range::any(),
                       "gauss_markov: the truth's stationary variance, matched over bias_match_s | random_walk: PSD B^2 "
                       "| split: flicker below bias_white_below_s as white noise, the rest gauss_markov");
    bias.side = Side::filter;
    bias.options = kBiasModels;
    bias.get_preset = [m = member](RunSetup& s, SensorSpec&) { return name_of(kBiasModels, (s.*m).bias_model); };
    bias.set_preset = [m = member](RunSetup& s, SensorSpec&, const std::string& value) {
      (s.*m).bias_model = enum_of<FilterSpec::BiasModel>(kBiasModels, value);
    };
    v.push_back(std::move(bias));
    v.push_back(number("bias_match_s", kSecond, Range::positive(), &FilterSpec::bias_match_s,
                       "s, horizon of the Gauss-Markov bias's matched change"));
    v.push_back(number("bias_white_below_s", kSecond, Range::positive(), &FilterSpec::bias_white_below_s,
                       "s, split: flicker components of shorter correlation time taken for white rate noise"));
    v.push_back(number("gyro_bias_match_s", kSecond, Range::non_negative(), &FilterSpec::gyro_bias_match_s,
                       "s, the gyros' bias_match_s (0: bias_match_s)"));
    v.push_back(number("gyro_bias_white_below_s", kSecond, Range::non_negative(), &FilterSpec::gyro_bias_white_below_s,
                       "s, split: the gyros' bias_white_below_s (0: bias_white_below_s)"));
    Param aid = entry(at + "aiding_errors", ParamKind::preset, kNoUnit, Range::any(),
                      "white | inflated | augmented | schmidt (sigma, tau: filter." +
                          std::string(name == "radar" ? "sensors.egi.*" : "sensors.gnss.*") + ")");
    aid.side = Side::filter;
    aid.options = aiding_error_model_names();
    aid.get_preset = [m = member](RunSetup& s, SensorSpec&) {
      return name_of(aiding_error_model_names(), (s.*m).aiding_errors);
    };
    aid.set_preset = [m = member](RunSetup& s, SensorSpec&, const std::string& value) {
      (s.*m).aiding_errors = enum_of<nav::AidingErrorModel>(aiding_error_model_names(), value);
    };
    v.push_back(std::move(aid));
    v.push_back(number("aiding_white_fraction", kOne, Range::open_closed(0.0, 1.0), &FilterSpec::aiding_white_fraction,
                       "1, share of the reported variance left white (augmented, schmidt)"));
    if (name == "radar") {
      Param att = entry(at + "use_attitude", ParamKind::flag, kNoUnit, Range::any(), {});
      att.side = Side::filter;
      att.dispersible = false;
      att.flag = [m = member](RunSetup& s, SensorSpec&) -> bool& { return (s.*m).use_attitude; };
      v.push_back(std::move(att));
      Param pos = entry(at + "use_position", ParamKind::flag, kNoUnit, Range::any(), {});
      pos.side = Side::filter;
      pos.dispersible = false;
      pos.flag = [m = member](RunSetup& s, SensorSpec&) -> bool& { return (s.*m).use_position; };
      v.push_back(std::move(pos));
      Param sensors = entry(at + "egi_sensor_states", ParamKind::flag, kNoUnit, Range::any(), {});
      sensors.side = Side::filter;
      sensors.dispersible = false;
      sensors.flag = [m = member](RunSetup& s, SensorSpec&) -> bool& { return (s.*m).egi_sensor_states; };
      v.push_back(std::move(sensors));
      static const std::vector<std::string> kVibrationModels{"states", "white"};
      Param vib = entry(at + "vibration_model", ParamKind::preset, kNoUnit, Range::any(),
                        "states: the modes (and the gust forcing them) as states (ekf) | white: the modes as R");
      vib.side = Side::filter;
      vib.dispersible = false;
      vib.options = kVibrationModels;
      vib.get_preset = [m = member](RunSetup& s, SensorSpec&) {
        return name_of(kVibrationModels, (s.*m).vibration_model);
      };
      vib.set_preset = [m = member](RunSetup& s, SensorSpec&, const std::string& value) {
        (s.*m).vibration_model = enum_of<FilterSpec::VibrationModel>(kVibrationModels, value);
      };
      v.push_back(std::move(vib));
    }
    v.push_back(vec3("init_sigma_pos_m", kMetre, &FilterSpec::init_sigma_pos_m, "m, 1 sigma N, E, D"));
    v.push_back(vec3("init_sigma_vel_mps", kMetrePerSecond, &FilterSpec::init_sigma_vel_mps, "m/s"));
    v.push_back(vec3("init_sigma_att_deg", kDegree, &FilterSpec::init_sigma_att_rad, "rad ({file})"));
    static const std::vector<std::string> kDraws{"normal", "sign"};
    Param draw = entry(at + "init_error_draw", ParamKind::preset, kNoUnit, Range::any(),
                       "normal: each initial error N(0, sigma^2) | sign: +sigma or -sigma (a fixed magnitude)");
    draw.side = Side::filter;
    draw.dispersible = false;
    draw.options = kDraws;
    draw.get_preset = [m = member](RunSetup& s, SensorSpec&) { return name_of(kDraws, (s.*m).init_error_draw); };
    draw.set_preset = [m = member](RunSetup& s, SensorSpec&, const std::string& value) {
      (s.*m).init_error_draw = enum_of<nav::InitialErrorDraw>(kDraws, value);
    };
    v.push_back(std::move(draw));
    // nav::InsFilterConfig's rule: the gate is a small tail probability.
    Param gate = number("gate_probability", kOne, Range::half_open(0.0, 0.5), &FilterSpec::gate_probability,
                        "1 (0 = no gate)");
    gate.dispersible = false;
    v.push_back(std::move(gate));
    if (name == "egi") {
      // The tightly coupled EGI's receiver (nav/egi_tightly_coupled.hpp).
      Param channels = entry(at + "channels", ParamKind::integer, kNoUnit, Range::in_range(1, 32),
                             "receiver channels (tightly coupled; at most 14 with range-error states)");
      channels.side = Side::filter;
      channels.dispersible = false;
      channels.integer = [m = member](RunSetup& s, SensorSpec&) -> int& { return (s.*m).channels; };
      v.push_back(std::move(channels));
      Param sat_gate = number("satellite_gate_probability", kOne, Range::open(0.0, 0.5),
                              &FilterSpec::satellite_gate_probability,
                              "1, per-satellite gate, chi-square(1) tail (tightly coupled)");
      sat_gate.dispersible = false;
      v.push_back(std::move(sat_gate));
    }
  }
}

/// The value in the file's unit as the description's comment shows it ("3 deg", "10000 ft").
std::string file_value_text(const Param& p, const std::vector<double>& si) {
  std::string s;
  for (std::size_t i = 0; i < si.size(); ++i) s += (i ? ", " : "") + note(si[i] / p.unit.to_si);
  return s + " " + p.unit.short_name;
}

}  // namespace

std::vector<std::string> preset_names() {
  std::vector<std::string> names;
  for (const imu::GradePreset& p : imu::grade_presets()) names.push_back(p.name);
  return names;
}

namespace {

/// The sections outside a RunSetup: the campaign itself, what is recorded, the statistics.
void add_campaign_params(std::vector<Param>& v) {
  const Unit ppm{"1e-6", "ppm", "1", kPpm, "", ""};
  const auto fixed = [](Param p) {
    p.dispersible = false;
    return p;
  };

  Param name = fixed(entry("campaign.name", ParamKind::string, kNoUnit, Range::any(), "recorded in the results"));
  name.required = true;
  name.get_campaign_text = [](const Campaign& c) { return c.name; };
  name.set_campaign_text = [](Campaign& c, const std::string& x) { c.name = x; };
  // The default output is results/<name>.h5: a name must stay a file name in that folder.
  name.campaign_rule = [](const Campaign& c) { return campaign_name_violation(c.name); };
  v.push_back(std::move(name));

  // Run indices are 40-bit (navmc run --runs has the same limit).
  Param runs = fixed(entry("campaign.runs", ParamKind::integer, kOne, Range::in_range(1.0, 1099511627776.0), ""));
  runs.required = true;
  runs.get_campaign_integer = [](const Campaign& c) { return static_cast<std::int64_t>(c.runs); };
  runs.set_campaign_integer = [](Campaign& c, std::int64_t x) { c.runs = static_cast<std::uint64_t>(x); };
  v.push_back(std::move(runs));

  Param seed = fixed(entry("campaign.seed", ParamKind::integer, kOne, Range::non_negative(),
                           "run r's streams are keyed by (seed, r, source)"));
  seed.required = true;
  seed.get_campaign_integer = [](const Campaign& c) { return static_cast<std::int64_t>(c.seed); };
  seed.set_campaign_integer = [](Campaign& c, std::int64_t x) { c.seed = static_cast<std::uint64_t>(x); };
  v.push_back(std::move(seed));

  Param sampling = fixed(entry("campaign.sampling", ParamKind::preset, kNoUnit, Range::any(), ""));
  sampling.options = kSamplingNames;
  sampling.get_campaign_text = [](const Campaign& c) { return name_of(kSamplingNames, c.sampling); };
  sampling.set_campaign_text = [](Campaign& c, const std::string& x) {
    c.sampling = enum_of<SamplingMethod>(kSamplingNames, x);
  };
  v.push_back(std::move(sampling));

  Param repeats = fixed(entry("campaign.grid_repeats", ParamKind::integer, kOne, Range::in_range(1.0, 2147483647.0),
                              "runs per grid combination (grid only)"));
  repeats.get_campaign_integer = [](const Campaign& c) { return static_cast<std::int64_t>(c.grid_repeats); };
  repeats.set_campaign_integer = [](Campaign& c, std::int64_t x) { c.grid_repeats = static_cast<int>(x); };
  repeats.campaign_comment = [](const Campaign& c) {
    return c.sampling == SamplingMethod::grid ? std::string() : std::string("unused (not grid)");
  };
  v.push_back(std::move(repeats));

  Param rate = fixed(entry("record.timeseries_rate_hz", ParamKind::number, kHertz, Range::positive(), "Hz"));
  rate.is_rate = true;
  rate.campaign_number = [](Campaign& c) -> double& { return c.record.timeseries_rate_hz; };
  v.push_back(std::move(rate));

  Param full = fixed(entry("record.full_timeseries_runs", ParamKind::integer, kOne, Range::non_negative(), ""));
  full.get_campaign_integer = [](const Campaign& c) { return c.record.full_timeseries_runs; };
  full.set_campaign_integer = [](Campaign& c, std::int64_t x) { c.record.full_timeseries_runs = x; };
  full.campaign_comment = [](const Campaign& c) {
    const auto kept = std::min<std::uint64_t>(static_cast<std::uint64_t>(c.record.full_timeseries_runs), c.runs);
    return "the first " + std::to_string(kept) + " run(s) keep their time series";
  };
  v.push_back(std::move(full));

  Param chi2 = fixed(entry("analysis.chi2_probability", ParamKind::number, kOne, Range::open(0.0, 1.0),
                           "two-sided, of the ANEES/ANIS bounds"));
  chi2.campaign_number = [](Campaign& c) -> double& { return c.analysis.chi2_probability; };
  v.push_back(std::move(chi2));
  Param group_by = fixed(entry("analysis.group_by", ParamKind::strings, kNoUnit, Range::any(),
                               "targets whose groups of runs get their own statistics"));
  group_by.campaign_strings = [](Campaign& c) -> std::vector<std::string>& { return c.analysis.group_by; };
  group_by.campaign_comment = [](const Campaign& c) {
    return c.analysis.group_by.empty() && c.sampling == SamplingMethod::grid ? std::string("none given: by grid cell")
                                                                              : std::string();
  };
  v.push_back(std::move(group_by));
  Param bins = fixed(entry("analysis.group_bins", ParamKind::integer, kOne, Range::in_range(2.0, 100.0),
                           "equal-probability bins of a continuous target in group_by"));
  bins.get_campaign_integer = [](const Campaign& c) { return static_cast<std::int64_t>(c.analysis.group_bins); };
  bins.set_campaign_integer = [](Campaign& c, std::int64_t x) { c.analysis.group_bins = static_cast<int>(x); };
  v.push_back(std::move(bins));
  const Unit gib{"GiB", "GiB", "GiB", 1.0, "", ""};
  Param memory = fixed(entry("limits.memory_gib", ParamKind::number, gib, Range::non_negative(),
                             "GiB, 0 = 3/4 of this machine's memory"));
  memory.campaign_number = [](Campaign& c) -> double& { return c.limits.memory_gib; };
  memory.campaign_comment = [](const Campaign& c) {
    const CampaignFootprint f = campaign_footprint(c);
    return "limit " + format_bytes(memory_limit_bytes(c)) + "; this campaign: about " + format_bytes(f.run_bytes) +
           " per thread + " + format_bytes(f.statistics_bytes);
  };
  v.push_back(std::move(memory));
  Param samples = fixed(entry("limits.samples_per_run", ParamKind::number, kOne, Range::positive(),
                              "truth samples per run (duration_s × truth_rate_hz)"));
  samples.campaign_number = [](Campaign& c) -> double& { return c.limits.samples_per_run; };
  samples.campaign_comment = [](const Campaign& c) {
    return "this campaign: " + to_error_string(campaign_footprint(c).truth_samples_per_run);
  };
  v.push_back(std::move(samples));
  for (const auto& [key, field] : {std::pair{"accel", &AnalysisSpec::sf_threshold_accel},
                                   std::pair{"gyro", &AnalysisSpec::sf_threshold_gyro}}) {
    Param t = fixed(entry(std::string("analysis.scale_factor_converged_ppm.") + key, ParamKind::number, ppm,
                          Range::positive(), "1 ({file}), the scale-factor convergence threshold"));
    t.campaign_number = [f = field](Campaign& c) -> double& { return c.analysis.*f; };
    v.push_back(std::move(t));
  }
  Param att = fixed(entry("analysis.attitude_converged_deg", ParamKind::number, kDegree, Range::non_negative(),
                          "rad ({file}), the attitude convergence threshold per axis (0 = not measured)"));
  att.campaign_number = [](Campaign& c) -> double& { return c.analysis.attitude_threshold; };
  v.push_back(std::move(att));
  Param at = fixed(entry("analysis.attitude_at_s", ParamKind::numbers, kSecond, Range::positive(),
                         "record epochs at which each run keeps each filter's attitude error and 1 sigma"));
  at.campaign_numbers = [](Campaign& c) -> std::vector<double>& { return c.analysis.attitude_at_s; };
  v.push_back(std::move(at));
}

}  // namespace

std::string Param::si_key() const {
  const std::string k = key();
  if (unit.file_suffix.empty() || !k.ends_with(unit.file_suffix)) return k;
  return k.substr(0, k.size() - unit.file_suffix.size()) + unit.si_suffix;
}

const std::vector<Param>& params() {
  static const std::vector<Param> kParams = [] {
    std::vector<Param> v;
    add_sensor_params(v);
    add_scenario_params(v);
    add_filter_params(v);
    add_campaign_params(v);
    return v;
  }();
  return kParams;
}

const Param* find_param(std::string_view path) {
  for (const Param& p : params()) {
    if (p.path == path) return &p;
  }
  return nullptr;
}

std::pair<const Param*, std::size_t> find_target_param(std::string_view target) {
  const std::size_t open = target.find('[');
  if (open == std::string_view::npos) {
    const Param* p = find_param(target);
    return {p && !p->element() ? p : nullptr, 0};
  }
  const std::size_t close = target.find(']', open);
  if (close == std::string_view::npos || close + 1 >= target.size() || target[close + 1] != '.') return {nullptr, 0};
  std::size_t index = 0;
  const char* first = target.data() + open + 1;
  const char* last = target.data() + close;
  const auto r = std::from_chars(first, last, index);
  if (r.ec != std::errc{} || r.ptr != last) return {nullptr, 0};
  const std::string path = std::string(target.substr(0, open)) + std::string(target.substr(close + 1));
  const Param* p = find_param(path);
  return {p && p->element() ? p : nullptr, index};
}

std::optional<std::pair<std::string, std::string>> outage_violation(const RunSetup& setup, std::size_t i) {
  const AidingOutage& o = setup.scenario.outages.at(i);
  const double end_s = o.start_s + o.duration_s;
  if (!(end_s <= setup.scenario.duration_s)) {
    return std::pair{std::string("duration_s"), "the outage must end within the flight: start_s + duration_s = " +
                                                    num(end_s) + " s > scenario.duration_s = " +
                                                    num(setup.scenario.duration_s) + " s"};
  }
  if (o.aiding == AidingOutage::Aiding::gnss && !setup.truth.egi_filter()) {
    return std::pair{std::string("aiding"), "\"gnss\" needs sensors.egi.mode = \"loosely_coupled\" or "
                                            "\"tightly_coupled\" (the statistical EGI has no GNSS to lose; use \"egi\")"};
  }
  return std::nullopt;
}

std::optional<std::pair<std::string, std::string>> gnss_event_violation(const RunSetup& setup, std::size_t i) {
  const gnss::GnssEvent& e = setup.scenario.gnss_events.at(i);
  const double end_s = e.start_s + e.duration_s;
  if (!(end_s <= setup.scenario.duration_s)) {
    return std::pair{std::string("duration_s"), "the event must end within the flight: start_s + duration_s = " +
                                                    num(end_s) + " s > scenario.duration_s = " +
                                                    num(setup.scenario.duration_s) + " s"};
  }
  if (setup.truth.egi_mode == SensorSpec::EgiMode::statistical) {
    return std::pair{std::string("kind"), "GNSS events need an EGI filter tracking the satellites: sensors.egi.mode = "
                                          "\"statistical\" tracks none (use an EGI filter, e.g. \"loosely_coupled\")"};
  }
  if (setup.truth.gnss_source != SensorSpec::GnssSource::satellites) {
    return std::pair{std::string("kind"), "GNSS events need sensors.gnss.source = \"satellites\" (the "
                                          "\"gauss_markov\" fixes track no satellites)"};
  }
  return std::nullopt;
}

std::size_t element_count(const RunSetup& setup, const std::string& array) {
  if (array == "scenario.outages") return setup.scenario.outages.size();
  if (array == "scenario.gnss_events") return setup.scenario.gnss_events.size();
  throw std::logic_error("element_count: no array of tables " + array);
}

void read_element_param(Section& s, const Param& p, RunSetup& setup, std::size_t index) {
  if (p.kind != ParamKind::number) throw std::logic_error("read_element_param: " + p.path + ": numbers only");
  p.element_number(setup, index) = s.r.number(p.key(), p.range) * p.unit.to_si;
}

void read_param(Section& s, const Param& p, RunSetup& setup, SensorSpec& sensors) {
  const std::string key = p.key();
  switch (p.kind) {
    case ParamKind::number: {
      double& field = p.number(setup, sensors);
      const double current = field / p.unit.to_si;
      const double x = p.allow_inf ? read_tau(s, key, current, p.range) : s.r.number(key, current, p.range);
      field = x * p.unit.to_si;
      if (p.is_rate) (void)rate_period(s, key, field);
      break;
    }
    case ParamKind::vec3: {
      Vec3& field = p.vec3(setup, sensors);
      // The default in the file's unit by the reciprocal (as the reader has always converted
      // it: a default such as 3° does not come back bit for bit otherwise).
      const double k = p.unit.to_si, inv_k = 1.0 / k;
      const std::array<double, 3> x = s.r.vec3(key, {field[0] * inv_k, field[1] * inv_k, field[2] * inv_k}, p.range);
      field = Vec3(x[0], x[1], x[2]) * k;
      break;
    }
    case ParamKind::preset:
      p.set_preset(setup, sensors, s.r.choice(key, p.options, p.get_preset(setup, sensors)));
      break;
    case ParamKind::integer: {
      int& field = p.integer(setup, sensors);
      field = static_cast<int>(s.r.integer(key, field, p.range));
      break;
    }
    case ParamKind::flag: {
      bool& field = p.flag(setup, sensors);
      field = s.r.boolean(key, field);
      break;
    }
    case ParamKind::string:
    case ParamKind::strings:
    case ParamKind::numbers:
      throw std::logic_error("read_param: " + p.path + ": a string or list key is campaign-level");
    case ParamKind::time:
      if (const toml::node* n = s.node(key)) {
        s.mark(key);
        p.time(setup, sensors) = read_epoch_node(s, *n, s.path(key));
      } else {
        s.mark(key);
        (void)s.r.string(key, std::string{});
      }
      break;
  }
}

void read_section(Section& s, const std::string& section, RunSetup& setup, SensorSpec& sensors, TruthSource truth) {
  for (const Param& p : params()) {
    if (p.section() == section && p.applies_to(truth) && !p.campaign_level()) read_param(s, p, setup, sensors);
  }
}

void read_campaign_section(Section& s, const std::string& section, Campaign& c) {
  for (const Param& p : params()) {
    if (p.section() != section || !p.campaign_level()) continue;
    const std::string key = p.key();
    switch (p.kind) {
      case ParamKind::number: {
        double& field = p.campaign_number(c);
        field = (p.required ? s.r.number(key, p.range) : s.r.number(key, field / p.unit.to_si, p.range)) * p.unit.to_si;
        if (p.is_rate) (void)rate_period(s, key, field);
        break;
      }
      case ParamKind::integer:
        p.set_campaign_integer(c, p.required ? s.r.integer(key, p.range)
                                             : s.r.integer(key, p.get_campaign_integer(c), p.range));
        break;
      case ParamKind::string:
        p.set_campaign_text(c, p.required ? s.r.string(key) : s.r.string(key, p.get_campaign_text(c)));
        break;
      case ParamKind::strings: p.campaign_strings(c) = s.r.strings(key, p.campaign_strings(c)); break;
      case ParamKind::numbers: {
        std::vector<double>& field = p.campaign_numbers(c);
        std::vector<double> file;
        for (double x : field) file.push_back(x / p.unit.to_si);
        field = s.r.numbers(key, file, p.range);
        for (double& x : field) x *= p.unit.to_si;
        break;
      }
      case ParamKind::preset:
        p.set_campaign_text(c, p.required ? s.r.choice(key, p.options)
                                          : s.r.choice(key, p.options, p.get_campaign_text(c)));
        break;
      default:
        throw std::logic_error("read_campaign_section: " + p.path + ": no campaign-level reading of this kind");
    }
    if (p.campaign_rule) {
      if (const std::string rule = p.campaign_rule(c); !rule.empty()) s.fail(key, rule);
    }
  }
}

std::string campaign_param_comment(const Param& p, const Campaign& c) {
  if (p.campaign_comment) return p.campaign_comment(c);
  std::string text = p.comment;
  if (const std::size_t at = text.find("{file}"); at != std::string::npos) {
    const double x = p.campaign_number(const_cast<Campaign&>(c)) / p.unit.to_si;  // the accessor only reads here
    text.replace(at, 6, note(x) + " " + p.unit.short_name);
  }
  return text;
}

std::string campaign_value_text(const Param& p, const Campaign& c) {
  switch (p.kind) {
    case ParamKind::number: return num(p.campaign_number(const_cast<Campaign&>(c)));  // the accessor only reads here
    case ParamKind::integer: return std::to_string(p.get_campaign_integer(c));
    case ParamKind::string:
    case ParamKind::preset: return quoted(p.get_campaign_text(c));
    case ParamKind::strings: {
      std::string out;
      for (const std::string& x : p.campaign_strings(const_cast<Campaign&>(c))) out += (out.empty() ? "" : ", ") + quoted(x);
      return "[" + out + "]";
    }
    case ParamKind::numbers: {
      std::string out;
      for (double x : p.campaign_numbers(const_cast<Campaign&>(c))) out += (out.empty() ? "" : ", ") + num(x);
      return "[" + out + "]";
    }
    default: return {};
  }
}

std::string param_comment(const Param& p, RunSetup& setup, SensorSpec& sensors) {
  if (p.dynamic_comment) return p.dynamic_comment(setup, sensors);
  std::string c = setup.scenario.is_six_dof() && !p.comment_six_dof.empty() ? p.comment_six_dof : p.comment;
  const std::size_t at = c.find("{file}");
  if (at == std::string::npos) return c;
  std::vector<double> si;
  if (p.kind == ParamKind::vec3) {
    const Vec3& v = p.vec3(setup, sensors);
    si = {v[0], v[1], v[2]};
  } else {
    si = {p.number(setup, sensors)};
  }
  return c.replace(at, 6, file_value_text(p, si));
}

std::string param_value_text(const Param& p, RunSetup& setup, SensorSpec& sensors) {
  switch (p.kind) {
    case ParamKind::number: return num(p.number(setup, sensors));
    case ParamKind::integer: return std::to_string(p.integer(setup, sensors));
    case ParamKind::vec3: return vec_text(p.vec3(setup, sensors));
    case ParamKind::preset: return quoted(p.get_preset(setup, sensors));
    case ParamKind::flag: return bool_text(p.flag(setup, sensors));
    case ParamKind::time: return format_epoch_utc(p.time(setup, sensors));
    case ParamKind::string:
    case ParamKind::strings:
    case ParamKind::numbers: return {};
  }
  return {};
}

std::pair<Prefix, std::string_view> split_prefix(std::string_view target) {
  if (target.starts_with("truth.")) return {Prefix::truth, target.substr(6)};
  if (target.starts_with("filter.")) return {Prefix::filter, target.substr(7)};
  return {Prefix::none, target};
}

namespace {

std::string sample_text(const SampledValue& v) {
  if (!v.label.empty()) return v.label;
  if (v.values.size() == 1) return num(v.values[0]);
  return vec_text(v.values);
}

/// The range rule with the file's unit, as a sampled value's error says it.
std::string range_rule(const Param& p) {
  const std::string& u = p.unit.short_name;
  return p.range.rule() + (u.empty() || u == "1" ? "" : " " + u);
}

/// Applies one sampled value (in the file's unit); throws ConfigError with the key's name.
void apply_one(RunSetup& s, const Param& p, Prefix prefix, const SampledValue& v, std::size_t index) {
  const std::string key = p.element() ? p.element_path(std::to_string(index)) : p.key();
  const std::size_t n = p.kind == ParamKind::vec3 ? 3 : 1;
  if ((p.kind == ParamKind::number || p.kind == ParamKind::vec3) && v.values.size() != n) {
    throw ConfigError("values", std::to_string(v.values.size()),
                      "must have " + std::to_string(n) + " component(s) for this target");
  }
  if (p.kind == ParamKind::number || p.kind == ParamKind::vec3) {
    for (std::size_t i = 0; i < n; ++i) {
      const bool inf_ok = p.allow_inf && std::isinf(v.values[i]) && v.values[i] > 0;
      require(inf_ok || p.range.contains(v.values[i]), n == 3 ? key + "[" + std::to_string(i) + "]" : key,
              v.values[i], range_rule(p).c_str());
    }
  }
  if (p.kind == ParamKind::preset) {
    require(std::find(p.options.begin(), p.options.end(), v.label) != p.options.end(), key, v.label,
            ("must be one of: " + list_text(p.options)).c_str());
  }
  const auto set = [&](SensorSpec& sn) {
    switch (p.kind) {
      case ParamKind::number:
        (p.element() ? p.element_number(s, index) : p.number(s, sn)) = v.values[0] * p.unit.to_si;
        break;
      case ParamKind::vec3: p.vec3(s, sn) = Vec3(v.values[0], v.values[1], v.values[2]) * p.unit.to_si; break;
      case ParamKind::preset: p.set_preset(s, sn, v.label); break;
      case ParamKind::time: p.time(s, sn) = v.time_ns; break;
      case ParamKind::integer:
      case ParamKind::flag:
      case ParamKind::string:
      case ParamKind::strings:
      case ParamKind::numbers: break;  // never dispersible
    }
    if (p.validate) p.validate(s, sn);
  };
  if (p.side != Side::sensors) {
    set(s.truth);
    return;
  }
  if (prefix != Prefix::filter) set(s.truth);
  if (prefix != Prefix::truth) set(s.assumed);
}

}  // namespace

}  // namespace campaign_detail

using namespace campaign_detail;

const std::vector<TargetInfo>& dispersion_targets() {
  static const std::vector<TargetInfo> kTargets = [] {
    std::vector<TargetInfo> v;
    for (const Param& p : params()) {
      if (!p.dispersible) continue;
      TargetInfo t;
      t.target = p.element() ? p.element_path("i") : p.path;
      t.kind = p.kind == ParamKind::vec3     ? TargetKind::vec3
               : p.kind == ParamKind::preset ? TargetKind::preset
               : p.kind == ParamKind::time   ? TargetKind::time
                                             : TargetKind::number;
      t.units = p.unit.udunits;
      t.prefixable = p.side == Side::sensors;
      t.changes_trajectory = p.changes_trajectory;
      t.options = p.options;
      if (p.truth_only) t.truth_only = name_of(truth_source_names(), *p.truth_only);
      v.push_back(std::move(t));
    }
    return v;
  }();
  return kTargets;
}

const TargetInfo* find_target(std::string_view target) {
  const auto [prefix, base] = split_prefix(target);
  const Param* p = find_target_param(base).first;
  if (!p || !p->dispersible) return nullptr;
  const std::string name = p->element() ? p->element_path("i") : p->path;
  for (const TargetInfo& t : dispersion_targets()) {
    if (t.target == name) return prefix != Prefix::none && !t.prefixable ? nullptr : &t;
  }
  return nullptr;
}

RunSetup apply_sample(const Campaign& campaign, const std::vector<SampledValue>& sample) {
  require(sample.size() == campaign.dispersions.size(), "sample", sample.size(),
          ("must hold one value per dispersion (" + std::to_string(campaign.dispersions.size()) + ")").c_str());
  RunSetup setup = campaign.nominal;
  for (std::size_t i = 0; i < sample.size(); ++i) {
    const std::string& target = campaign.dispersions[i].target;
    const SampledValue& v = sample[i];
    if (v.target != target) {
      throw ConfigError("sample[" + std::to_string(i) + "].target", v.target,
                        "must be the dispersion's target " + target);
    }
    const auto [prefix, base] = split_prefix(target);
    const auto [p, index] = find_target(target) ? find_target_param(base) : std::pair<const Param*, std::size_t>{};
    if (!p) throw ConfigError(target, sample_text(v), "unknown dispersion target");
    try {
      apply_one(setup, *p, prefix, v, index);
    } catch (const ConfigError& e) {
      const std::string value = p->kind == ParamKind::time ? format_epoch_utc(v.time_ns) : sample_text(v);
      throw ConfigError(target, value, e.what());
    }
  }
  return setup;
}

}  // namespace navmc::engine
