// navmc aircraft trim: steady wings-level flight or a coordinated turn of the Stevens & Lewis
// F-16 model (models/aircraft/f16_trim.hpp). Inputs in the book's units (ft/s, ft), as the
// issue and the book state them; converted to SI once here.
// navmc aircraft fly: one run of a 6-DOF campaign's truth (engine/pipeline.hpp make_body_truth,
// make_sensor_truth) with the flight log, the waypoint passes and the trim, into an HDF5 file
// (engine/io/hdf5.hpp) and a short summary.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "aircraft/f16_trim.hpp"
#include "aircraft/flight.hpp"
#include "commands.hpp"
#include "core/attitude.hpp"
#include "core/error.hpp"
#include "engine/campaign.hpp"
#include "engine/io/hdf5.hpp"
#include "engine/pipeline.hpp"
#include "navmc/version.hpp"
#include "outputs.hpp"
#include "core/units.hpp"

namespace navmc::cli {
namespace {

struct TrimOptions {
  double vt_fps = 0.0, alt_ft = 0.0, xcg = 0.35, gamma_deg = 0.0, turn_rate_rps = 0.0;
  bool json = false;
};

std::string trim_json(const aircraft::f16::TrimResult& r) {
  return "{\"throttle\": " + json_number(r.u.throttle) + ", \"elevator_deg\": " +
         json_number(r.u.elevator_rad / units::kDeg_rad) + ", \"aileron_deg\": " + json_number(r.u.aileron_rad / units::kDeg_rad) +
         ", \"rudder_deg\": " + json_number(r.u.rudder_rad / units::kDeg_rad) + ", \"alpha_rad\": " +
         json_number(r.x.alpha_rad) + ", \"beta_rad\": " + json_number(r.x.beta_rad) + ", \"phi_rad\": " +
         json_number(r.x.phi_rad) + ", \"theta_rad\": " + json_number(r.x.theta_rad) + ", \"p_rps\": " +
         json_number(r.x.p_rps) + ", \"q_rps\": " + json_number(r.x.q_rps) + ", \"r_rps\": " + json_number(r.x.r_rps) +
         ", \"power_pct\": " + json_number(r.x.power_pct) + ", \"residual\": " + json_number(r.residual) +
         ", \"iterations\": " + std::to_string(r.iterations) + ", \"controls_at_bound\": " +
         json_string(r.at_bound.describe()) + "}";
}

int run_trim(const TrimOptions& o) {
  aircraft::f16::TrimRequest req;
  req.vt_mps = o.vt_fps * units::kFoot_m;
  req.h_m = o.alt_ft * units::kFoot_m;
  req.xcg = o.xcg;
  req.gamma_rad = o.gamma_deg * units::kDeg_rad;
  req.turn_rate_rps = o.turn_rate_rps;
  aircraft::f16::TrimResult r;
  try {
    r = aircraft::f16::trim(req);
  } catch (const aircraft::f16::TrimError& e) {
    std::cerr << "navmc: error: cannot trim: " << e.what() << '\n';
    return 2;
  }
  if (o.json) {
    std::printf("%s\n", trim_json(r).c_str());
    return 0;
  }
  std::printf("F-16 trim (Stevens & Lewis model): V_T %.6g ft/s, h %.6g ft, xcg %.4g, gamma %.6g deg, turn rate %.6g rad/s\n",
              o.vt_fps, o.alt_ft, o.xcg, o.gamma_deg, o.turn_rate_rps);
  std::printf("  throttle  %12.7f\n  elevator  %12.7f deg\n  aileron   %12.7f deg\n  rudder    %12.7f deg\n",
              r.u.throttle, r.u.elevator_rad / units::kDeg_rad, r.u.aileron_rad / units::kDeg_rad, r.u.rudder_rad / units::kDeg_rad);
  std::printf("  alpha     %12.8f rad\n  beta      %12.8f rad\n  phi       %12.8f rad\n  theta     %12.8f rad\n",
              r.x.alpha_rad, r.x.beta_rad, r.x.phi_rad, r.x.theta_rad);
  std::printf("  p q r     %12.8f %12.8f %12.8f rad/s\n  power     %12.6f %%\n", r.x.p_rps, r.x.q_rps, r.x.r_rps,
              r.x.power_pct);
  std::printf("  residual  %12.3e (cost of the weighted state rates), %d iterations, on a bound: %s\n", r.residual,
              r.iterations, r.at_bound.describe().c_str());
  return 0;
}

// ---- navmc aircraft fly -------------------------------------------------------------------------

struct FlyOptions {
  std::string campaign;
  std::string out;
  std::uint64_t run = 0;
  std::vector<std::string> sets;
  bool json = false;
  bool overwrite = false;
};

using Rows = std::vector<double>;

void put(const io::Container& g, const std::string& name, const Rows& v, std::size_t cols, const char* units) {
  if (cols == 1) {
    io::write_dataset(g, name, std::span<const double>(v), {}, units);
  } else {
    io::write_dataset(g, name, std::span<const double>(v), {v.size() / cols, cols}, units);
  }
}

/// One trajectory (the CG, or the radar IMU through its mount) and its true IMU increments.
void write_trajectory(const io::Group& g, const std::vector<Ticks>& t, const std::vector<earth::Pva>& pva,
                      const std::vector<nav::ImuIncrement>& inc, const std::string& frame) {
  Rows t_s, lat, lon, h, v, q, e, dth, dv;
  for (std::size_t k = 0; k < pva.size(); ++k) {
    const earth::Pva& p = pva[k];
    t_s.push_back(to_seconds(t[k]));
    lat.push_back(p.pos.lat);
    lon.push_back(p.pos.lon);
    h.push_back(p.pos.h);
    v.insert(v.end(), {p.v_eb_n.x(), p.v_eb_n.y(), p.v_eb_n.z()});
    q.insert(q.end(), {p.q_b_n.w(), p.q_b_n.x(), p.q_b_n.y(), p.q_b_n.z()});
    const att::Euler321 a = att::euler_from_quat(p.q_b_n);
    e.insert(e.end(), {a.roll, a.pitch, a.yaw});
  }
  for (const nav::ImuIncrement& d : inc) {
    dth.insert(dth.end(), {d.dtheta_ib_b.x(), d.dtheta_ib_b.y(), d.dtheta_ib_b.z()});
    dv.insert(dv.end(), {d.dv_ib_b.x(), d.dv_ib_b.y(), d.dv_ib_b.z()});
  }
  io::write_attribute(g, "frame", frame);
  put(g, "t_s", t_s, 1, "s");
  put(g, "lat", lat, 1, "rad");
  put(g, "lon", lon, 1, "rad");
  put(g, "h", h, 1, "m");
  put(g, "v_eb_n", v, 3, "m/s");
  put(g, "q_b_n", q, 4, "1");
  put(g, "euler", e, 3, "rad");
  io::write_attribute(io::Dataset::open(g, "lat"), "meaning", "geodetic latitude (WGS-84)");
  io::write_attribute(io::Dataset::open(g, "h"), "meaning", "height above the WGS-84 ellipsoid");
  io::write_attribute(io::Dataset::open(g, "v_eb_n"), "meaning", "velocity relative to the Earth, N, E, D");
  io::write_attribute(io::Dataset::open(g, "q_b_n"), "meaning", "attitude quaternion, axes to NED, (w, x, y, z)");
  io::write_attribute(io::Dataset::open(g, "euler"), "meaning", "roll, pitch, yaw (z-y-x rotation order)");
  put(g, "imu/dtheta_ib_b", dth, 3, "rad");
  put(g, "imu/dv_ib_b", dv, 3, "m/s");
  io::write_attribute(io::Group::open(g, "imu"), "meaning",
                      "the true (error-free) IMU increments over [t_k, t_k+1] by the inverse INS, row k");
}

void write_flight_h5(const std::filesystem::path& path, const FlyOptions& o, const engine::Campaign& c, const engine::ScenarioSpec& sc,
                     const aircraft::FlightConfig& cfg, const engine::BodyTruth& body, const engine::SensorTruth& radar,
                     const aircraft::FlightResult& f) {
  io::File file = io::File::create(path, io::Overwrite::yes);
  io::write_attribute(file, "navmc_version", kVersion);
  io::write_attribute(file, "build_id", kBuildId);
  io::write_attribute(file, "content", "one run's truth of a 6-DOF campaign (navmc aircraft fly)");
  io::write_attribute(file, "campaign_name", c.name);
  io::write_attribute(file, "campaign_file", c.file);
  io::write_attribute(file, "campaign_toml", c.text);
  std::string sets;
  for (std::size_t i = 0; i < c.overrides.size(); ++i) sets += (i ? "\n" : "") + c.overrides[i];
  io::write_attribute(file, "campaign_overrides", sets);
  io::write_attribute(file, "seed", c.seed);
  io::write_attribute(file, "run", o.run);
  io::write_attribute(file, "duration_s", sc.duration_s);
  io::write_attribute(file, "truth_rate_hz", cfg.truth_rate_hz);
  io::write_attribute(file, "dynamics_rate_hz", cfg.dynamics_rate_hz);
  io::write_attribute(file, "xcg", cfg.params.xcg);
  const Vec3& w = cfg.wind.steady_n_mps;
  const double wind[3] = {w.x(), w.y(), w.z()};
  io::write_attribute(file, "wind_steady_n_mps", std::span<const double>(wind));
  io::write_attribute(file, "turbulence",
                      engine::turbulence_level_names()[static_cast<std::size_t>(cfg.wind.turbulence.level)]);

  std::vector<Ticks> t;
  std::vector<earth::Pva> cg;
  Rows a, omega, gust;
  for (std::size_t k = 0; k < body.body.size(); ++k) {
    const aircraft::TruthSample& s = body.body[k];
    t.push_back(s.t);
    cg.push_back(s.pva);
    a.insert(a.end(), {s.a_eb_n.x(), s.a_eb_n.y(), s.a_eb_n.z()});
    omega.insert(omega.end(), {s.omega_nb_b.x(), s.omega_nb_b.y(), s.omega_nb_b.z()});
    gust.push_back(k < body.w_gust_mps.size() ? body.w_gust_mps[k] : 0.0);
  }
  const io::Group g_body = io::Group::create(file, "body");
  write_trajectory(g_body, t, cg, body.egi_imu, "the body axes at the centre of gravity (the EGI reference point)");
  put(g_body, "a_eb_n", a, 3, "m/s2");
  put(g_body, "omega_nb_b", omega, 3, "rad/s");
  put(g_body, "w_gust", gust, 1, "m/s");
  io::write_attribute(io::Dataset::open(g_body, "w_gust"), "meaning",
                      "vertical gust (body z) at each truth sample: the structural vibration's input");
  const io::Group g_radar = io::Group::create(file, "radar_imu");
  write_trajectory(g_radar, t, radar.radar, radar.radar_imu,
                   "the radar IMU's axes at its station (b = the sensor): the true mount and vibration of the run");

  // The dynamics-rate log.
  Rows lt, thr, ele, ail, rud, vt, al, be, an, eu, gn;
  for (const aircraft::FlightLogRow& r : f.log) {
    lt.push_back(r.t_s);
    thr.push_back(r.controls.throttle);
    ele.push_back(r.controls.elevator_rad);
    ail.push_back(r.controls.aileron_rad);
    rud.push_back(r.controls.rudder_rad);
    vt.push_back(r.vt_mps);
    al.push_back(r.alpha_rad);
    be.push_back(r.beta_rad);
    an.push_back(r.an_g);
    eu.insert(eu.end(), {r.euler_rad.x(), r.euler_rad.y(), r.euler_rad.z()});
    gn.insert(gn.end(), {r.gust_n_mps.x(), r.gust_n_mps.y(), r.gust_n_mps.z()});
  }
  const io::Group g_log = io::Group::create(file, "flight/log");
  io::write_attribute(g_log, "meaning", "one row per dynamics step, at its start t_k: the controls held over it");
  put(g_log, "t_s", lt, 1, "s");
  put(g_log, "throttle", thr, 1, "1");
  put(g_log, "elevator", ele, 1, "rad");
  put(g_log, "aileron", ail, 1, "rad");
  put(g_log, "rudder", rud, 1, "rad");
  put(g_log, "airspeed", vt, 1, "m/s");
  put(g_log, "alpha", al, 1, "rad");
  put(g_log, "beta", be, 1, "rad");
  put(g_log, "load_factor", an, 1, "1");
  io::write_attribute(io::Dataset::open(g_log, "load_factor"), "meaning", "normal load factor -f_z / g0 [g0]");
  put(g_log, "euler", eu, 3, "rad");
  put(g_log, "gust_n", gn, 3, "m/s");

  std::vector<std::int64_t> pi;
  Rows pt, pl, pv;
  for (const aircraft::WaypointPass& p : f.passes) {
    pi.push_back(static_cast<std::int64_t>(p.index));
    pt.push_back(p.t_s);
    pl.push_back(p.lateral_m);
    pv.push_back(p.vertical_m);
  }
  const io::Group g_pass = io::Group::create(file, "flight/passes");
  io::write_dataset(g_pass, "index", std::span<const std::int64_t>(pi), {}, "1");
  put(g_pass, "t_s", pt, 1, "s");
  put(g_pass, "lateral_miss", pl, 1, "m");
  put(g_pass, "vertical_miss", pv, 1, "m");
  io::write_attribute(io::Dataset::open(g_pass, "lateral_miss"), "meaning",
                      "signed horizontal miss, > 0 right of the waypoint seen along the leg");
  io::write_attribute(io::Dataset::open(g_pass, "vertical_miss"), "meaning", "height minus the waypoint's height");

  Rows rl, rlo, rh, rv;
  for (const aircraft::Waypoint& wp : cfg.route) {
    rl.push_back(wp.pos.lat);
    rlo.push_back(wp.pos.lon);
    rh.push_back(wp.pos.h);
    rv.push_back(wp.airspeed_mps);
  }
  const io::Group g_route = io::Group::create(file, "flight/route");
  put(g_route, "lat", rl, 1, "rad");
  put(g_route, "lon", rlo, 1, "rad");
  put(g_route, "h", rh, 1, "m");
  put(g_route, "airspeed", rv, 1, "m/s");

  const io::Group g_flight = io::Group::open(file, "flight");
  const engine::FlightSummary& m = body.flight;
  io::write_attribute(g_flight, "route_complete", static_cast<std::int64_t>(f.route_complete ? 1 : 0));
  io::write_attribute(g_flight, "waypoints_passed", m.waypoints_passed);
  io::write_attribute(g_flight, "max_lateral_miss_m", m.max_lateral_miss_m);
  io::write_attribute(g_flight, "max_vertical_miss_m", m.max_vertical_miss_m);
  const aircraft::ControlUsage& u = f.usage;
  io::write_attribute(g_flight, "saturated_steps", static_cast<std::int64_t>(u.saturated_steps));
  io::write_attribute(g_flight, "max_abs_elevator_rad", u.max_abs_elevator_rad);
  io::write_attribute(g_flight, "max_abs_aileron_rad", u.max_abs_aileron_rad);
  io::write_attribute(g_flight, "max_abs_rudder_rad", u.max_abs_rudder_rad);
  io::write_attribute(g_flight, "min_throttle", u.min_throttle);
  io::write_attribute(g_flight, "max_throttle", u.max_throttle);
  io::write_attribute(g_flight, "max_abs_bank_rad", u.max_abs_bank_rad);
  io::write_attribute(g_flight, "max_load_factor_g", u.max_load_factor);
  io::write_attribute(g_flight, "min_load_factor_g", u.min_load_factor);

  const aircraft::WindTrim& tr = f.trim;
  const io::Group g_trim = io::Group::create(file, "flight/trim");
  io::write_attribute(g_trim, "meaning",
                      "the book trim in still air at the start, then the steady state in the steady wind");
  io::write_attribute(g_trim, "throttle", tr.controls.throttle);
  io::write_attribute(g_trim, "elevator_rad", tr.controls.elevator_rad);
  io::write_attribute(g_trim, "aileron_rad", tr.controls.aileron_rad);
  io::write_attribute(g_trim, "rudder_rad", tr.controls.rudder_rad);
  io::write_attribute(g_trim, "alpha_rad", tr.alpha_rad);
  io::write_attribute(g_trim, "beta_rad", tr.beta_rad);
  io::write_attribute(g_trim, "theta_rad", tr.theta_rad);
  io::write_attribute(g_trim, "power_pct", tr.initial.power_pct);
  io::write_attribute(g_trim, "still_air_throttle", tr.still_air.u.throttle);
  io::write_attribute(g_trim, "still_air_elevator_rad", tr.still_air.u.elevator_rad);
  io::write_attribute(g_trim, "still_air_alpha_rad", tr.still_air.x.alpha_rad);
  io::write_attribute(g_trim, "still_air_residual", tr.still_air.residual);
  io::write_attribute(g_trim, "still_air_residual_in_the_wind", tr.still_air_residual);
  io::write_attribute(g_trim, "still_air_iterations", static_cast<std::int64_t>(tr.still_air.iterations));
  io::write_attribute(g_trim, "controls_at_bound", tr.still_air.at_bound.describe());
  io::write_attribute(g_trim, "heading_rad", tr.heading_rad);
  io::write_attribute(g_trim, "wind_correction_rad", tr.wind_correction_rad);
  io::write_attribute(g_trim, "ground_speed_mps", tr.ground_speed_mps);
  io::write_attribute(g_trim, "residual", tr.residual);
  file.close();
}

int run_fly(const FlyOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  std::error_code exists_ec;  // a path the OS cannot look up is taken as absent; opening it then says why
  if (!o.out.empty() && !o.overwrite && std::filesystem::exists(o.out, exists_ec)) {
    throw ConfigError("-o", o.out, "exists; pass --overwrite to replace it");
  }
  if (!o.out.empty()) refuse_output_over_input(o.out, "-o", {o.campaign});
  const engine::Campaign c = engine::load_campaign(o.campaign, o.sets);
  if (!c.nominal.scenario.is_six_dof()) {
    throw ConfigError("scenario.truth",
                      engine::truth_source_names()[static_cast<std::size_t>(c.nominal.scenario.truth)],
                      "must be \"aircraft_6dof\" for navmc aircraft fly (the kinematic truth has no flight to fly)");
  }
  if (o.run >= c.runs) {
    throw ConfigError("--run", std::to_string(o.run), "must be below campaign.runs = " + std::to_string(c.runs));
  }
  const engine::DispersionSampler sampler = engine::make_sampler(c);
  const engine::RunSetup setup = engine::apply_sample(c, sampler.sample(o.run));
  const engine::ScenarioSpec& sc = setup.scenario;
  const aircraft::FlightConfig cfg = engine::flight_config(sc);
  aircraft::FlightResult f;
  std::shared_ptr<const engine::BodyTruth> body;
  try {
    body = engine::make_body_truth(sc, c.seed, o.run, &f);
  } catch (const aircraft::f16::TrimError& e) {
    std::cerr << "navmc: error: run " << o.run << ": cannot trim: " << e.what() << '\n';
    return 2;
  }
  const std::shared_ptr<const engine::SensorTruth> radar = engine::make_sensor_truth(*body, setup.truth, c.seed, o.run);
  if (!o.out.empty()) {  // under a temporary name, renamed once whole
    PendingOutput out(o.out, "-o", o.overwrite);
    write_flight_h5(out.path(), o, c, sc, cfg, *body, *radar, f);
    out.commit();
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const engine::FlightSummary& m = body->flight;
  const aircraft::ControlUsage& u = f.usage;
  if (o.json) {
    std::printf(
        "{\"campaign\": %s, \"run\": %llu, \"seed\": %llu, \"duration_s\": %s, \"truth_samples\": %zu, "
        "\"dynamics_steps\": %zu, \"waypoints\": %zu, \"waypoints_passed\": %lld, \"route_complete\": %s, "
        "\"max_lateral_miss_m\": %s, \"max_vertical_miss_m\": %s, \"saturated_steps\": %lld, "
        "\"trim_residual\": %s, \"still_air_trim_residual\": %s, \"max_abs_bank_deg\": %s, \"max_load_factor_g\": %s, "
        "\"wall_time_s\": %s, \"output\": %s}\n",
        json_string(c.name).c_str(), static_cast<unsigned long long>(o.run), static_cast<unsigned long long>(c.seed),
        json_number(sc.duration_s).c_str(), body->body.size(), f.log.size(), cfg.route.size(),
        static_cast<long long>(m.waypoints_passed), m.route_complete ? "true" : "false",
        json_number(m.max_lateral_miss_m).c_str(), json_number(m.max_vertical_miss_m).c_str(),
        static_cast<long long>(m.saturated_steps), json_number(m.trim_residual).c_str(),
        json_number(f.trim.still_air.residual).c_str(), json_number(u.max_abs_bank_rad / units::kDeg_rad).c_str(),
        json_number(u.max_load_factor).c_str(), json_number(wall).c_str(),
        o.out.empty() ? "null" : json_string(o.out).c_str());
    return 0;
  }
  const aircraft::WindTrim& tr = f.trim;
  std::printf("navmc aircraft fly — %s, run %llu (seed %llu): %.6g s, truth %.6g Hz, dynamics %.6g Hz, "
              "turbulence %s\n",
              c.name.c_str(), static_cast<unsigned long long>(o.run), static_cast<unsigned long long>(c.seed),
              sc.duration_s, cfg.truth_rate_hz, cfg.dynamics_rate_hz,
              engine::turbulence_level_names()[static_cast<std::size_t>(cfg.wind.turbulence.level)].c_str());
  std::printf("  trim      still air: throttle %.4f, elevator %.3f deg, alpha %.3f deg (residual %.2e; %.2e on WGS-84 "
              "in the wind)\n",
              tr.still_air.u.throttle, tr.still_air.u.elevator_rad / units::kDeg_rad, tr.still_air.x.alpha_rad / units::kDeg_rad,
              tr.still_air.residual, tr.still_air_residual);
  std::printf("            in the wind on WGS-84: throttle %.4f, elevator %.3f deg, rudder %.3f deg, alpha %.3f deg, "
              "beta %.4f deg, heading %.3f deg (WCA %.3f deg), ground speed %.2f m/s, residual %.2e\n",
              tr.controls.throttle, tr.controls.elevator_rad / units::kDeg_rad, tr.controls.rudder_rad / units::kDeg_rad,
              tr.alpha_rad / units::kDeg_rad, tr.beta_rad / units::kDeg_rad, tr.heading_rad / units::kDeg_rad, tr.wind_correction_rad / units::kDeg_rad,
              tr.ground_speed_mps, tr.residual);
  std::printf("  route     %lld of %zu waypoints passed%s; max miss: lateral %.2f m, vertical %.2f m\n",
              static_cast<long long>(m.waypoints_passed), cfg.route.size(), m.route_complete ? " (complete)" : "",
              m.max_lateral_miss_m, m.max_vertical_miss_m);
  std::printf("  controls  saturated at %lld of %zu steps; max |bank| %.2f deg, load factor %.2f .. %.2f g, "
              "throttle %.3f .. %.3f\n",
              static_cast<long long>(m.saturated_steps), f.log.size(), u.max_abs_bank_rad / units::kDeg_rad, u.min_load_factor,
              u.max_load_factor, u.min_throttle, u.max_throttle);
  std::printf("  wall time %.3f s\n", wall);
  if (!o.out.empty()) std::printf("  truth written to %s\n", o.out.c_str());
  return 0;
}

}  // namespace

void register_aircraft(CLI::App& app, std::vector<Command>& commands) {
  CLI::App* ac = app.add_subcommand("aircraft", "the F-16 6-DOF model: trim, and one run's 6-DOF truth");
  ac->require_subcommand(1);
  auto o = std::make_shared<TrimOptions>();
  CLI::App* t = ac->add_subcommand("trim", "steady wings-level flight, climb or coordinated turn");
  t->add_option("--vt-fps", o->vt_fps, "true airspeed [ft/s]")->required();
  t->add_option("--alt-ft", o->alt_ft, "altitude [ft]")->required();
  t->add_option("--xcg", o->xcg, "centre of gravity, fraction of the mean chord (default 0.35)");
  t->add_option("--gamma-deg", o->gamma_deg, "flight-path angle [deg] (default 0)");
  t->add_option("--turn-rate-rps", o->turn_rate_rps, "turn rate [rad/s], > 0 right (default 0: wings level)");
  t->add_flag("--json", o->json, "print JSON");
  commands.push_back({t, [o] { return run_trim(*o); }});

  auto fo = std::make_shared<FlyOptions>();
  CLI::App* fly = ac->add_subcommand(
      "fly", "Fly one run of a 6-DOF campaign (scenario.truth = \"aircraft_6dof\") and write its truth trajectories");
  fly->add_option("campaign", fo->campaign, "Campaign file (TOML)")->required()->check(CLI::ExistingFile);
  fly->add_option("-o,--output", fo->out,
                  "Write the truth (CG, radar IMU, flight log, passes, trim) to this HDF5 file");
  fly->add_flag("--overwrite", fo->overwrite, "Replace an existing output file");
  fly->add_option("--run", fo->run, "Run index: its dispersions and its turbulence and vibration streams (default 0)");
  fly->add_option("--set", fo->sets, "Override a campaign key: --set key.path=value (repeatable)");
  fly->add_flag("--json", fo->json, "Print one JSON object");
  commands.push_back({fly, [fo] { return run_fly(*fo); }});
}

}  // namespace navmc::cli
