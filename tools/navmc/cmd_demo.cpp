// navmc demo / navmc trajectory: the kinematic truth through the inverse INS and the
// strapdown (a closure check), and the paper's case study flown by the campaign pipeline from
// the built-in campaign campaigns/paper_case_kinematic.toml.

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "aircraft/kinematic_trajectory.hpp"
#include "commands.hpp"
#include "core/attitude.hpp"
#include "core/error.hpp"
#include "engine/builtin_campaigns.hpp"
#include "engine/campaign.hpp"
#include "engine/pipeline.hpp"
#include "earth/earth.hpp"
#include "nav/inverse_ins.hpp"
#include "nav/strapdown.hpp"
#include "navmc/version.hpp"
#include "core/units.hpp"

namespace {

using namespace navmc;


aircraft::KinematicTrajectoryConfig preset(const std::string& name) {
  if (name == "paper_weave_north") return aircraft::paper_weave_north();
  if (name == "closure_2g") return aircraft::closure_2g();
  throw ConfigError("--preset", name, "unknown trajectory preset (paper_weave_north, closure_2g)");
}

/// The samples of the preset at --rate-hz are held in memory: at most 10^7 (100 kHz over the
/// 100 s presets).
void require_sample_count(const aircraft::KinematicTrajectory& traj, double rate_hz) {
  require(to_seconds(traj.duration()) * rate_hz <= 1e7, "--rate-hz", rate_hz,
          "gives more than 10^7 samples over the preset (the most the demo holds); lower --rate-hz");
}

struct DemoOptions {
  std::string preset = "paper_weave_north";
  double rate_hz = 100.0;
  bool json = false;
  bool print_campaign = false;
  std::vector<std::string> overrides;  ///< --set, on the built-in campaign
};

constexpr const char* kPaperCase = "paper_case_kinematic";

/// The paper's §2.6 case: one run of the built-in campaign, reduced to the demo's figures.
struct PaperCaseFigures {
  std::int64_t epochs = 0;        ///< record epochs reached (every EGI output)
  double radar_pos_rms_m = 0.0;   ///< [m] the radar filter's 3-D position error RMS over them
  double egi_pos_rms_m = 0.0;     ///< [m] the EGI output's, over every output
  double min_inside = 1.0;        ///< [-] the smallest fraction of epochs with |e_i| ≤ 3σ_i over the states
  std::string worst_state;        ///< the state of min_inside ("att[2]")
  std::vector<double> final_error, final_sigma;  ///< the last epoch's error and 1σ
  int pos = 0, vel = 0, heading = 0;  ///< offsets in them of the position and velocity blocks, and of the heading
  engine::RunStatus status = engine::RunStatus::ok;
  std::string reason;
  int egi_rate_hz = 0;
};

PaperCaseFigures run_paper_case(const std::vector<std::string>& overrides) {
  const engine::BuiltinCampaign& b = engine::builtin_campaign(kPaperCase);
  const engine::Campaign c =
      engine::parse_campaign(b.text, "<built-in campaigns/" + std::string(b.name) + ".toml>", overrides);
  const engine::RunResult r = engine::run_one(c, engine::make_sampler(c), 0, engine::make_shared_truth(c));
  PaperCaseFigures p;
  p.status = r.status;
  p.reason = r.reason;
  p.egi_rate_hz = static_cast<int>(c.nominal.truth.egi.rate_hz);
  const engine::FilterRun& f = r.filter("radar");
  p.epochs = f.recorded;
  p.egi_pos_rms_m = r.egi_output.pos_rms_m;
  p.radar_pos_rms_m = f.blocks.empty() ? std::nan("") : f.blocks[static_cast<std::size_t>(0)].rms;
  const auto n = static_cast<std::size_t>(f.states()), K = static_cast<std::size_t>(f.recorded);
  for (const StateBlock& blk : f.layout.blocks()) {
    for (int a = 0; a < blk.size; ++a) {
      const auto i = static_cast<std::size_t>(blk.offset + a);
      std::size_t inside = 0;
      for (std::size_t k = 0; k < K; ++k) inside += std::abs(f.error[k * n + i]) <= 3.0 * f.sigma[k * n + i] ? 1 : 0;
      const double frac = K > 0 ? static_cast<double>(inside) / static_cast<double>(K) : 0.0;
      if (p.worst_state.empty() || frac < p.min_inside) {
        p.min_inside = frac;
        p.worst_state = blk.name + "[" + std::to_string(a) + "]";
      }
    }
  }
  p.pos = f.layout.at("pos").offset;
  p.vel = f.layout.at("vel").offset;
  p.heading = f.layout.at("att").offset + 2;
  if (K > 0) {
    p.final_error.assign(f.error.end() - static_cast<std::ptrdiff_t>(n), f.error.end());
    p.final_sigma.assign(f.sigma.end() - static_cast<std::ptrdiff_t>(n), f.sigma.end());
  }
  return p;
}

int run_demo(const DemoOptions& o) {
  if (o.print_campaign) {
    std::fwrite(engine::builtin_campaign(kPaperCase).text.data(), 1, engine::builtin_campaign(kPaperCase).text.size(),
                stdout);
    return 0;
  }
  const Ticks period = period_from_rate_hz(o.rate_hz, "--rate-hz");
  const double dt = to_seconds(period);
  const aircraft::KinematicTrajectory traj(preset(o.preset));
  require_sample_count(traj, o.rate_hz);
  const std::vector<aircraft::TruthSample> samples = traj.sample(period);
  std::vector<earth::Pva> truth;
  truth.reserve(samples.size());
  for (const auto& s : samples) truth.push_back(s.pva);

  const nav::StrapdownConfig cfg;
  const std::vector<nav::ImuIncrement> inc = nav::inverse_ins(cfg, truth, dt);
  nav::StrapdownState s = nav::make_strapdown_state(truth.front());
  double max_pos = 0.0, max_vel = 0.0, max_att = 0.0, path_m = 0.0, max_bank = 0.0, max_n = 0.0;
  double min_hdg = 1e9, max_hdg = -1e9;
  for (std::size_t k = 0; k < inc.size(); ++k) {
    nav::strapdown_step(cfg, s, inc[k], dt);
    const earth::Pva& t = truth[k + 1];
    max_pos = std::max(max_pos, earth::ned_offset(t.pos, s.pva.pos).norm());
    max_vel = std::max(max_vel, (s.pva.v_eb_n - t.v_eb_n).norm());
    max_att = std::max(max_att, att::angle_between(s.pva.q_b_n, t.q_b_n));
    path_m += earth::ned_offset(truth[k].pos, t.pos).norm();
    const att::Euler321 e = att::euler_from_quat(t.q_b_n);
    max_bank = std::max(max_bank, std::abs(e.roll));
    const double hdg = std::atan2(t.v_eb_n.y(), t.v_eb_n.x());
    min_hdg = std::min(min_hdg, hdg);
    max_hdg = std::max(max_hdg, hdg);
    max_n = std::max(max_n, inc[k].dv_ib_b.norm() / dt / units::kStandardGravity);
  }
  const earth::Pva& a = truth.front();
  const earth::Pva& b = truth.back();
  const double fin_pos = earth::ned_offset(b.pos, s.pva.pos).norm();
  const double fin_vel = (s.pva.v_eb_n - b.v_eb_n).norm();
  const double fin_att = att::angle_between(s.pva.q_b_n, b.q_b_n);
  // The paper's §2.6 case: IMU errors, statistical EGI and the radar's integrated navigation,
  // flown by the campaign pipeline (the demo's own trajectory options do not change it).
  const bool paper = o.preset == "paper_weave_north" && o.rate_hz == 100.0;
  PaperCaseFigures pc;
  if (paper) pc = run_paper_case(o.overrides);
  if (paper && pc.status != engine::RunStatus::ok) {
    std::fprintf(stderr, "navmc demo: the paper case's run ended %s: %s\n", engine::to_string(pc.status),
                 pc.reason.c_str());
    return 1;
  }
  if (o.json) {
    if (paper) {
      std::printf("{\"paper_case\": {\"radar_position_rms_m\": %.17g, \"egi_position_rms_m\": %.17g, "
                  "\"min_fraction_inside_3sigma\": %.17g, \"worst_state\": \"%s\", \"epochs\": %lld}, ",
                  pc.radar_pos_rms_m, pc.egi_pos_rms_m, pc.min_inside, pc.worst_state.c_str(),
                  static_cast<long long>(pc.epochs));
    } else {
      std::printf("{");
    }
    std::printf(
        "\"preset\": \"%s\", \"rate_hz\": %.17g, \"duration_s\": %.17g, \"samples\": %zu, "
        "\"path_m\": %.17g, \"climb_m\": %.17g, \"heading_min_deg\": %.17g, \"heading_max_deg\": %.17g, "
        "\"max_bank_deg\": %.17g, \"max_specific_force_g\": %.17g, "
        "\"closure\": {\"final_pos_m\": %.17g, \"final_vel_mps\": %.17g, \"final_att_rad\": %.17g, "
        "\"max_pos_m\": %.17g, \"max_vel_mps\": %.17g, \"max_att_rad\": %.17g}}\n",
        o.preset.c_str(), o.rate_hz, to_seconds(traj.duration()), samples.size(), path_m, b.pos.h - a.pos.h,
        min_hdg * units::kRad_deg, max_hdg * units::kRad_deg, max_bank * units::kRad_deg, max_n, fin_pos, fin_vel, fin_att,
        max_pos, max_vel, max_att);
    return 0;
  }
  std::printf("navmc %s (%s) — demo: one run of truth -> inverse INS -> strapdown\n", kVersion, kBuildId);
  std::printf("  flight       %s: %.1f s at %.0f Hz (%zu samples)\n", o.preset.c_str(),
              to_seconds(traj.duration()), o.rate_hz, samples.size());
  std::printf("  start        lat %.6f deg  lon %.6f deg  h %.1f m  speed %.1f m/s\n", a.pos.lat * units::kRad_deg,
              a.pos.lon * units::kRad_deg, a.pos.h, a.v_eb_n.norm());
  std::printf("  end          lat %.6f deg  lon %.6f deg  h %.1f m  speed %.1f m/s\n", b.pos.lat * units::kRad_deg,
              b.pos.lon * units::kRad_deg, b.pos.h, b.v_eb_n.norm());
  std::printf("  path         %.1f m, climb %.1f m, track %.1f .. %.1f deg, max bank %.1f deg, max |f| %.2f g\n",
              path_m, b.pos.h - a.pos.h, min_hdg * units::kRad_deg, max_hdg * units::kRad_deg, max_bank * units::kRad_deg, max_n);
  std::printf("  closure      final: pos %.3e m  vel %.3e m/s  att %.3e rad\n", fin_pos, fin_vel, fin_att);
  std::printf("               max:   pos %.3e m  vel %.3e m/s  att %.3e rad\n", max_pos, max_vel, max_att);
  if (paper) {
    std::printf("  paper case   built-in campaign %s (navmc demo --print-campaign), run 0:\n", kPaperCase);
    std::printf("               radar IMU (tactical MEMS, nose) + statistical EGI (Table 1, %d Hz) -> radar filter\n",
                pc.egi_rate_hz);
    std::printf("               position RMS: radar filter %.3f m, EGI output %.3f m (paper: 0.685 m, 2.171 m)\n",
                pc.radar_pos_rms_m, pc.egi_pos_rms_m);
    std::printf("               every state inside +-3 sigma at >= %.1f %% of %lld epochs (least: %s)\n",
                100.0 * pc.min_inside, static_cast<long long>(pc.epochs), pc.worst_state.c_str());
    const Eigen::Map<const Eigen::VectorXd> e(pc.final_error.data(), static_cast<Eigen::Index>(pc.final_error.size()));
    const Eigen::Map<const Eigen::VectorXd> sg(pc.final_sigma.data(), static_cast<Eigen::Index>(pc.final_sigma.size()));
    std::printf("               final error (1 sigma): pos %.3f (%.3f) m, vel %.4f (%.4f) m/s, heading %.4f (%.4f) deg\n",
                e.segment<3>(pc.pos).norm(), sg.segment<3>(pc.pos).norm(), e.segment<3>(pc.vel).norm(),
                sg.segment<3>(pc.vel).norm(), e[pc.heading] * units::kRad_deg, sg[pc.heading] * units::kRad_deg);
  }
  return 0;
}

struct TrajectoryOptions {
  std::string preset = "paper_weave_north";
  double rate_hz = 100.0;
  std::string out;
  bool imu = false;
};

int run_trajectory(const TrajectoryOptions& o) {
  const Ticks period = period_from_rate_hz(o.rate_hz, "--rate-hz");
  const double dt = to_seconds(period);
  const aircraft::KinematicTrajectory traj(preset(o.preset));
  require_sample_count(traj, o.rate_hz);
  const std::vector<aircraft::TruthSample> samples = traj.sample(period);
  std::ofstream file;
  if (!o.out.empty()) {
    file.open(o.out);
    if (!file) throw std::runtime_error("cannot write " + o.out);
  }
  std::ostream& os = o.out.empty() ? std::cout : file;
  os.precision(17);
  os << "t_s,lat_deg,lon_deg,h_m,v_n_mps,v_e_mps,v_d_mps,roll_deg,pitch_deg,yaw_deg";
  if (o.imu) os << ",dtheta_x_rad,dtheta_y_rad,dtheta_z_rad,dv_x_mps,dv_y_mps,dv_z_mps";
  os << '\n';
  nav::InverseIns inv({}, samples.front().pva);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const earth::Pva& p = samples[k].pva;
    const att::Euler321 e = att::euler_from_quat(p.q_b_n);
    os << to_seconds(samples[k].t) << ',' << p.pos.lat * units::kRad_deg << ',' << p.pos.lon * units::kRad_deg << ','
       << p.pos.h << ',' << p.v_eb_n.x() << ',' << p.v_eb_n.y() << ',' << p.v_eb_n.z() << ','
       << e.roll * units::kRad_deg << ',' << e.pitch * units::kRad_deg << ',' << e.yaw * units::kRad_deg;
    if (o.imu) {
      // Row k carries the increments over [t_{k-1}, t_k] (none on the first row).
      if (k == 0) {
        os << ",,,,,,";
      } else {
        const nav::ImuIncrement inc = inv.step(p, dt);
        os << ',' << inc.dtheta_ib_b.x() << ',' << inc.dtheta_ib_b.y() << ',' << inc.dtheta_ib_b.z() << ','
           << inc.dv_ib_b.x() << ',' << inc.dv_ib_b.y() << ',' << inc.dv_ib_b.z();
      }
    }
    os << '\n';
  }
  return 0;
}


}  // namespace

namespace navmc::cli {

void register_demo(CLI::App& app, std::vector<Command>& commands) {
  auto demo = std::make_shared<DemoOptions>();
  CLI::App* demo_cmd = app.add_subcommand("demo", "The kinematic truth through inverse INS and strapdown, and one run of the paper case (built-in campaign), with figures");
  demo_cmd->add_option("--preset", demo->preset, "Trajectory preset: paper_weave_north, closure_2g")->capture_default_str();
  demo_cmd->add_option("--rate-hz", demo->rate_hz, "IMU and truth rate [Hz]")->capture_default_str();
  demo_cmd->add_flag("--json", demo->json, "Print one JSON object");
  demo_cmd->add_flag("--print-campaign", demo->print_campaign,
                     "Print the built-in paper-case campaign the demo flies (campaigns/paper_case_kinematic.toml) and exit");
  demo_cmd->add_option("--set", demo->overrides, "Override a key of the built-in campaign (key.path=value), repeatable");
  commands.push_back({demo_cmd, [demo] { return run_demo(*demo); }});

  auto trj = std::make_shared<TrajectoryOptions>();
  CLI::App* trj_cmd = app.add_subcommand("trajectory", "Write a kinematic truth trajectory as CSV");
  trj_cmd->add_option("--preset", trj->preset, "Trajectory preset: paper_weave_north, closure_2g")->capture_default_str();
  trj_cmd->add_option("--rate-hz", trj->rate_hz, "Sample rate [Hz]")->capture_default_str();
  trj_cmd->add_option("-o,--output", trj->out, "Output CSV file (default: standard output)");
  trj_cmd->add_flag("--imu", trj->imu, "Add the error-free IMU increments from the inverse INS");
  commands.push_back({trj_cmd, [trj] { return run_trajectory(*trj); }});
}

}  // namespace navmc::cli
