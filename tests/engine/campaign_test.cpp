/// @file campaign_test.cpp
/// The campaign-file parser (engine/campaign.hpp, format in campaigns/README.md): the defaults
/// reproduce the paper's case, units are converted once, every dispersion kind becomes the
/// right Distribution, sampled values land on the truth and/or the assumed side by prefix,
/// every kind of mistake is reported at its file, line, column and key path, --set
/// overrides merge into the file and errors in them name "--set[i]", and the resolved
/// description is deterministic. The campaigns/*.toml files are checked by the ctest
/// entries `navmc_validate_*` (tests/cli/CMakeLists.txt), which run `navmc validate` on them.

#include "engine/campaign.hpp"
#include "engine/groups.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "earth/earth.hpp"
#include "engine/toml_reader.hpp"
#include "test_data.hpp"
#include "test_support.hpp"
#include "core/units.hpp"

namespace navmc::engine {
namespace {

namespace fs = std::filesystem;
using navmc::test::expect_config_error;

constexpr double kInf = std::numeric_limits<double>::infinity();

/// The three required keys, lines 1-4; test text appended starts at line 5.
const std::string kHead = "[campaign]\nname = \"t\"\nruns = 10\nseed = 1\n";

Campaign parse(const std::string& text, const std::vector<std::string>& overrides = {}) {
  return parse_campaign(text, "test.toml", overrides);
}

/// Parses `text`, which must fail with a CampaignError, and returns it.
CampaignError parse_error(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    parse(text, overrides);
  } catch (const CampaignError& e) {
    return e;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "threw something other than CampaignError: " << e.what();
    return CampaignError("", 0, 0, "", "");
  }
  ADD_FAILURE() << "no CampaignError thrown";
  return CampaignError("", 0, 0, "", "");
}

/// 1-based column of the first `needle` on 1-based line `line` of `text` (0 if absent),
/// so that expected positions follow the test text instead of being counted by hand.
std::uint32_t column_of(const std::string& text, std::uint32_t line, const std::string& needle) {
  std::size_t begin = 0;
  for (std::uint32_t l = 1; l < line; ++l) begin = text.find('\n', begin) + 1;
  const std::string row = text.substr(begin, text.find('\n', begin) - begin);
  const std::size_t at = row.find(needle);
  return at == std::string::npos ? 0 : static_cast<std::uint32_t>(at + 1);
}

/// Asserts the error's position, key path and (a fragment of) its rule.
void expect_at(const CampaignError& e, const std::string& file, std::uint32_t line, std::uint32_t column,
               const std::string& key_path, const std::string& rule_fragment) {
  EXPECT_EQ(e.file(), file) << e.what();
  EXPECT_EQ(e.line(), line) << e.what();
  EXPECT_EQ(e.column(), column) << e.what();
  EXPECT_GT(column, 0u) << "the expected column was not found in the test text";
  EXPECT_EQ(e.key_path(), key_path) << e.what();
  EXPECT_NE(e.rule().find(rule_fragment), std::string::npos) << e.what();
}

void expect_vec(const Vec3& v, const Vec3& want) {
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(v[i], want[i]) << "component " << i;
}

// ---- defaults and units ------------------------------------------------------------------------

TEST(CampaignDefaults, ReproduceThePaperCase) {
  // GIVEN only the required keys.
  const Campaign c = parse(kHead);
  EXPECT_EQ(c.name, "t");
  EXPECT_EQ(c.runs, 10u);
  EXPECT_EQ(c.seed, 1u);
  EXPECT_EQ(c.sampling, SamplingMethod::monte_carlo);
  EXPECT_EQ(c.grid_repeats, 1);
  EXPECT_EQ(c.file, "test.toml");
  EXPECT_EQ(c.text, kHead);

  // The paper's §2.6 flight: Seoul, 10,000 ft, 100 s weave north at 100 Hz.
  const ScenarioSpec& sc = c.nominal.scenario;
  EXPECT_EQ(sc.truth, TruthSource::kinematic);
  EXPECT_EQ(sc.route, ScenarioSpec::Route::paper_weave_north);
  const aircraft::KinematicTrajectoryConfig preset = aircraft::paper_weave_north();
  EXPECT_DOUBLE_EQ(sc.trajectory.start.pos.lat, 37.5665 * units::kDeg_rad);
  EXPECT_DOUBLE_EQ(sc.trajectory.start.pos.lon, 126.9780 * units::kDeg_rad);
  EXPECT_EQ(sc.trajectory.start.pos.h, 3048.0);  // 10,000 ft exactly
  EXPECT_EQ(sc.trajectory.start.heading_rad, 0.0);
  EXPECT_EQ(sc.trajectory.start.speed_mps, 200.0);
  ASSERT_EQ(sc.trajectory.legs.size(), preset.legs.size());
  EXPECT_EQ(sc.trajectory.legs[1].heading, aircraft::HeadingManeuver::weave);
  EXPECT_DOUBLE_EQ(sc.duration_s, 100.0);
  EXPECT_DOUBLE_EQ(sc.truth_rate_hz, 100.0);
  EXPECT_EQ(sc.epoch_ns, 1'614'038'400'000'000'000);  // 2021-02-23T00:00:00Z

  // Sensors: the struct defaults (tactical MEMS radar IMU, Table 1 EGI at 50 Hz), and the
  // world and the filter agree.
  const SensorSpec& t = c.nominal.truth;
  EXPECT_EQ(t.radar_imu.grade, "tactical_mems");
  EXPECT_FALSE(t.radar_imu.misalignment);
  expect_vec(t.radar_lever_arm_m, Vec3(6.2, 0.0, 0.4));
  expect_vec(t.radar_mount_rad, Vec3(0.0, 3.0 * units::kDeg_rad, 1.0 * units::kDeg_rad));
  EXPECT_EQ(t.egi_mode, SensorSpec::EgiMode::statistical);
  EXPECT_DOUBLE_EQ(t.egi.rate_hz, 50.0);
  expect_vec(t.egi.sigma_pos_m, Vec3(1.2, 1.2, 1.9));
  expect_vec(t.egi.sigma_att_rad, Vec3(0.02 * units::kDeg_rad, 0.02 * units::kDeg_rad, 0.005 * units::kDeg_rad));
  EXPECT_EQ(t.egi_imu.grade, "tactical_rlg");
  EXPECT_DOUBLE_EQ(t.gnss.rate_hz, 1.0);
  EXPECT_EQ(c.nominal.assumed.radar_imu.grade, t.radar_imu.grade);
  expect_vec(c.nominal.assumed.radar_lever_arm_m, t.radar_lever_arm_m);

  const FilterSpec& f = c.nominal.radar_filter;
  EXPECT_DOUBLE_EQ(f.covariance_rate_hz, 10.0);
  EXPECT_DOUBLE_EQ(f.process_noise_scale, 1.0);
  EXPECT_TRUE(f.use_attitude);
  expect_vec(f.init_sigma_att_rad, FilterSpec{}.init_sigma_att_rad);  // exactly the header's rad
  EXPECT_DOUBLE_EQ(c.record.timeseries_rate_hz, 1.0);
  EXPECT_EQ(c.record.full_timeseries_runs, 20);
  EXPECT_DOUBLE_EQ(c.analysis.sf_threshold_accel, 100e-6);
  EXPECT_DOUBLE_EQ(c.analysis.chi2_probability, 0.95);
  EXPECT_TRUE(c.dispersions.empty());
  EXPECT_TRUE(trajectory_shared(c));
  EXPECT_TRUE(radar_truth_shared(c));
}

TEST(CampaignUnits, FileUnitsAreConvertedToSiOnce) {
  const std::string text = kHead + R"(
[scenario]
route = "legs"
truth_rate_hz = 200
duration_s = 50.0
epoch = "2021-02-23T09:00:00+09:00"
start = { lat_deg = 45.0, lon_deg = -7.5, alt_ft = 10000, heading_deg = 90.0, speed_mps = 180.0, gamma_deg = 1.0 }
[[scenario.legs]]
duration_s = 20
gamma_deg = 0.0
gamma_ramp_s = 5
[[scenario.legs]]
heading = "turn"
heading_change_deg = -45.0
turn_rate_dps = 3.0
ramp_s = 2.0
[[scenario.legs]]
duration_s = 80
heading = "weave"
weave_amplitude_deg = 5.0
weave_period_s = 40
speed_mps = 200

[sensors.radar_imu]
mount_deg = [1.0, -2.0, 90.0]
[sensors.egi]
sigma_att_deg = [0.1, 0.2, 0.3]
tau_s = inf
[sensors.gnss]
tau_pos_s = "inf"
[filters.egi]
init_sigma_att_deg = [1.0, 2.0, 3.0]
[analysis]
scale_factor_converged_ppm = { accel = 150.0, gyro = 250.0 }
)";
  const Campaign c = parse(text);
  const aircraft::KinematicTrajectoryConfig& tr = c.nominal.scenario.trajectory;
  EXPECT_DOUBLE_EQ(tr.start.pos.lat, 45.0 * units::kDeg_rad);
  EXPECT_DOUBLE_EQ(tr.start.pos.lon, -7.5 * units::kDeg_rad);
  EXPECT_EQ(tr.start.pos.h, 3048.0);  // ft -> m with the exact international foot
  EXPECT_DOUBLE_EQ(tr.start.heading_rad, 90.0 * units::kDeg_rad);
  EXPECT_DOUBLE_EQ(tr.start.gamma_rad, 1.0 * units::kDeg_rad);
  ASSERT_EQ(tr.legs.size(), 3u);
  EXPECT_DOUBLE_EQ(*tr.legs[0].gamma_rad, 0.0);
  EXPECT_DOUBLE_EQ(tr.legs[0].gamma_ramp_s, 5.0);
  EXPECT_EQ(tr.legs[1].heading, aircraft::HeadingManeuver::turn);
  EXPECT_DOUBLE_EQ(tr.legs[1].heading_change_rad, -45.0 * units::kDeg_rad);
  EXPECT_DOUBLE_EQ(*tr.legs[1].turn_rate_rps, 3.0 * units::kDeg_rad);
  EXPECT_FALSE(tr.legs[1].bank_rad.has_value());
  EXPECT_EQ(tr.legs[1].duration_s, 0.0);  // the turn's own length
  EXPECT_DOUBLE_EQ(tr.legs[2].weave_amplitude_rad, 5.0 * units::kDeg_rad);
  EXPECT_DOUBLE_EQ(*tr.legs[2].speed_mps, 200.0);
  EXPECT_DOUBLE_EQ(c.nominal.scenario.truth_rate_hz, 200.0);
  EXPECT_DOUBLE_EQ(c.nominal.scenario.duration_s, 50.0);
  EXPECT_EQ(c.nominal.scenario.epoch_ns, 1'614'038'400'000'000'000);  // 09:00+09:00 = 00:00Z

  expect_vec(c.nominal.truth.radar_mount_rad, Vec3(1.0 * units::kDeg_rad, -2.0 * units::kDeg_rad, 90.0 * units::kDeg_rad));
  expect_vec(c.nominal.truth.egi.sigma_att_rad, Vec3(0.1 * units::kDeg_rad, 0.2 * units::kDeg_rad, 0.3 * units::kDeg_rad));
  EXPECT_EQ(c.nominal.truth.egi.tau_s, kInf);
  EXPECT_EQ(c.nominal.truth.gnss.tau_pos_s, kInf);
  expect_vec(c.nominal.egi_filter.init_sigma_att_rad, Vec3(1.0 * units::kDeg_rad, 2.0 * units::kDeg_rad, 3.0 * units::kDeg_rad));
  EXPECT_DOUBLE_EQ(c.analysis.sf_threshold_accel, 150e-6);
  EXPECT_DOUBLE_EQ(c.analysis.sf_threshold_gyro, 250e-6);

  const Campaign m = parse(kHead + "[scenario.start]\nalt_m = 1000.5\n");
  EXPECT_EQ(m.nominal.scenario.trajectory.start.pos.h, 1000.5);
}

TEST(CampaignUnits, EpochAsTomlDateTimeAndFormatting) {
  const Campaign c = parse(kHead + "[scenario]\nepoch = 2020-06-25T12:30:00.25Z\n");
  EXPECT_EQ(c.nominal.scenario.epoch_ns, 1'593'088'200'250'000'000);
  EXPECT_EQ(format_epoch_utc(c.nominal.scenario.epoch_ns), "2020-06-25T12:30:00.25Z");
  EXPECT_EQ(format_epoch_utc(0), "1970-01-01T00:00:00Z");
  EXPECT_EQ(format_epoch_utc(-1), "1969-12-31T23:59:59.999999999Z");
}

// ---- dispersion kinds ----------------------------------------------------------------------------

TEST(CampaignDispersions, EveryKindBecomesTheRightDistribution) {
  const std::string text = kHead + R"(
[dispersions]
"filters.radar.r_inflation" = { fixed = 2.0 }
"filter.sensors.radar_imu.lever_arm_m" = { fixed = [6.0, 0.1, 0.3] }
"filters.radar.process_noise_scale" = { uniform = [0.5, 2.0] }
"filter.sensors.radar_imu.mount_deg" = { uniform = [-0.1, 0.1] }
"truth.sensors.radar_imu.mount_deg" = { uniform = { lo = [-1.0, 0.25, 0.0], hi = 0.5 } }
"scenario.start.speed_mps" = { normal = { mean = 200.0, sigma = 10.0 } }
"truth.sensors.radar_imu.lever_arm_m" = { normal = { mean = [6.2, 0.0, 0.4], sigma = [0.01, 0.02, 0.03] } }
"sensors.egi.tau_s" = { truncated_normal = { mean = 10.0, sigma = 5.0, lo = 0.0 } }
"truth.sensors.egi.sigma_pos_m" = { lognormal = { mu = 0.1, sigma = 0.2 }, per_axis = false }
"sensors.radar_imu.grade" = { choice = ["tactical_mems", "navigation"], weights = [3.0, 1.0] }
"sensors.egi_imu.grade" = { choice = ["tactical_rlg", "navigation"] }
"scenario.epoch" = { uniform_time = [2020-06-25T00:00:00Z, "2020-06-26T00:00:00Z"] }
"filters.egi.covariance_rate_hz" = { grid = [5, 10, 20] }
)";
  const Campaign c = parse(text);
  ASSERT_EQ(c.dispersions.size(), 13u);
  std::map<std::string, const Dispersion*> by;
  for (const Dispersion& d : c.dispersions) by[d.target] = &d;
  // Kept in file order, targets as written (with prefix).
  EXPECT_EQ(c.dispersions[0].target, "filters.radar.r_inflation");
  EXPECT_EQ(c.dispersions[12].target, "filters.egi.covariance_rate_hz");

  const Dispersion& fixed = *by.at("filters.radar.r_inflation");
  EXPECT_EQ(fixed.components, 1);
  EXPECT_EQ(std::get<Fixed>(fixed.dist.kind).value, 2.0);

  const Dispersion& fixed3 = *by.at("filter.sensors.radar_imu.lever_arm_m");
  ASSERT_EQ(fixed3.components, 3);
  ASSERT_EQ(fixed3.per_component.size(), 3u);
  EXPECT_EQ(std::get<Fixed>(fixed3.component(1).kind).value, 0.1);

  const Uniform& u = std::get<Uniform>(by.at("filters.radar.process_noise_scale")->dist.kind);
  EXPECT_EQ(u.lo, 0.5);
  EXPECT_EQ(u.hi, 2.0);

  // A scalar interval on a vec3: one distribution for every component, independent draws.
  const Dispersion& broadcast = *by.at("filter.sensors.radar_imu.mount_deg");
  EXPECT_EQ(broadcast.components, 3);
  EXPECT_TRUE(broadcast.per_axis);
  EXPECT_TRUE(broadcast.per_component.empty());
  EXPECT_EQ(std::get<Uniform>(broadcast.dist.kind).lo, -0.1);
  EXPECT_EQ(broadcast.dimensions(), 3);

  // Per-component lo with a broadcast hi.
  const Dispersion& perc = *by.at("truth.sensors.radar_imu.mount_deg");
  ASSERT_EQ(perc.per_component.size(), 3u);
  EXPECT_EQ(std::get<Uniform>(perc.component(0).kind).lo, -1.0);
  EXPECT_EQ(std::get<Uniform>(perc.component(2).kind).lo, 0.0);
  EXPECT_EQ(std::get<Uniform>(perc.component(1).kind).hi, 0.5);

  const Normal& n = std::get<Normal>(by.at("scenario.start.speed_mps")->dist.kind);
  EXPECT_EQ(n.mean, 200.0);
  EXPECT_EQ(n.sigma, 10.0);

  const Dispersion& nv = *by.at("truth.sensors.radar_imu.lever_arm_m");
  ASSERT_EQ(nv.per_component.size(), 3u);
  EXPECT_TRUE(nv.per_axis);
  EXPECT_EQ(std::get<Normal>(nv.component(2).kind).mean, 0.4);
  EXPECT_EQ(std::get<Normal>(nv.component(1).kind).sigma, 0.02);

  const TruncatedNormal& tn = std::get<TruncatedNormal>(by.at("sensors.egi.tau_s")->dist.kind);
  EXPECT_EQ(tn.mean, 10.0);
  EXPECT_EQ(tn.sigma, 5.0);
  EXPECT_EQ(tn.lo, 0.0);
  EXPECT_EQ(tn.hi, kInf);  // hi omitted: one-sided

  const Dispersion& ln = *by.at("truth.sensors.egi.sigma_pos_m");
  EXPECT_FALSE(ln.per_axis);
  EXPECT_EQ(ln.dimensions(), 1);  // one shared draw for N, E, D
  EXPECT_EQ(std::get<LogNormal>(ln.dist.kind).mu, 0.1);
  EXPECT_EQ(std::get<LogNormal>(ln.dist.kind).sigma, 0.2);

  const Choice& ch = std::get<Choice>(by.at("sensors.radar_imu.grade")->dist.kind);
  EXPECT_EQ(ch.options, (std::vector<std::string>{"tactical_mems", "navigation"}));
  EXPECT_EQ(ch.weights, (std::vector<double>{3.0, 1.0}));
  EXPECT_EQ(std::get<Choice>(by.at("sensors.egi_imu.grade")->dist.kind).weights,
            (std::vector<double>{1.0, 1.0}));  // default: equal

  const UniformTime& ut = std::get<UniformTime>(by.at("scenario.epoch")->dist.kind);
  EXPECT_EQ(ut.t0_ns, 1'593'043'200'000'000'000);  // a TOML date-time
  EXPECT_EQ(ut.t1_ns, 1'593'129'600'000'000'000);  // an RFC 3339 string

  EXPECT_EQ(std::get<GridValues>(by.at("filters.egi.covariance_rate_hz")->dist.kind).values,
            (std::vector<double>{5.0, 10.0, 20.0}));

  // Scenario start targets change the trajectory; a world-side mount dispersion the radar truth.
  EXPECT_FALSE(trajectory_shared(c));
  EXPECT_FALSE(radar_truth_shared(c));
}

TEST(CampaignDispersions, SharingFlagsFollowTheTargetsAndPrefixes) {
  const auto with = [](const std::string& target) {
    return parse(kHead + "[dispersions]\n\"" + target + "\" = { normal = { mean = 1.0, sigma = 0.01 } }\n");
  };
  EXPECT_TRUE(radar_truth_shared(with("filter.sensors.radar_imu.lever_arm_m")));  // software only
  EXPECT_FALSE(radar_truth_shared(with("truth.sensors.radar_imu.lever_arm_m")));
  EXPECT_FALSE(radar_truth_shared(with("sensors.radar_imu.mount_deg")));
  EXPECT_TRUE(radar_truth_shared(with("sensors.egi.tau_s")));
  const Campaign alt = with("scenario.start.alt_ft");
  EXPECT_FALSE(trajectory_shared(alt));
  EXPECT_FALSE(radar_truth_shared(alt));
}

TEST(CampaignDispersions, TargetRegistry) {
  const TargetInfo* lever = find_target("truth.sensors.radar_imu.lever_arm_m");
  ASSERT_NE(lever, nullptr);
  EXPECT_EQ(lever->target, "sensors.radar_imu.lever_arm_m");
  EXPECT_EQ(lever->kind, TargetKind::vec3);
  EXPECT_EQ(lever->units, "m");
  EXPECT_TRUE(lever->prefixable);
  EXPECT_EQ(find_target("filter.sensors.radar_imu.grade")->options.size(), 5u);
  EXPECT_EQ(find_target("scenario.start.alt_ft")->units, "ft");
  EXPECT_TRUE(find_target("scenario.start.heading_deg")->changes_trajectory);
  EXPECT_EQ(find_target("scenario.epoch")->kind, TargetKind::time);
  EXPECT_EQ(find_target("filters.egi.init_sigma_att_deg")->units, "degree");
  EXPECT_EQ(find_target("truth.scenario.epoch"), nullptr);  // not prefixable
  EXPECT_EQ(find_target("sensors.radar_imu.lever_arm"), nullptr);
  for (const TargetInfo& t : dispersion_targets()) {
    // Every sensors.* target but the EGI output rate (the world's alone: a filter takes what comes).
    EXPECT_EQ(t.prefixable, t.target.starts_with("sensors.") && t.target != "sensors.egi.rate_hz") << t.target;
    // Every world setting of the flight but its epoch, its aiding outages and its GNSS events
    // changes the trajectory.
    EXPECT_EQ(t.changes_trajectory, t.target.starts_with("scenario.") && t.target != "scenario.epoch" &&
                                        !t.target.starts_with("scenario.outages[") &&
                                        !t.target.starts_with("scenario.gnss_events["))
        << t.target;
    EXPECT_EQ(t.kind == TargetKind::preset, !t.options.empty()) << t.target;
    // Only the flight's own settings belong to one truth source.
    if (!t.truth_only.empty()) {
      EXPECT_TRUE(t.target.starts_with("scenario.")) << t.target;
    }
  }
  EXPECT_EQ(find_target("scenario.wind.turbulence")->options,
            (std::vector<std::string>{"off", "light", "moderate", "severe"}));
  EXPECT_EQ(find_target("scenario.wind.from_deg")->units, "degree");
  EXPECT_EQ(find_target("scenario.xcg")->truth_only, "aircraft_6dof");
  EXPECT_EQ(find_target("scenario.start.speed_mps")->truth_only, "kinematic");
  EXPECT_EQ(find_target("scenario.start.lat_deg")->truth_only, "");
}

// ---- apply_sample --------------------------------------------------------------------------------

SampledValue value(std::string target, std::vector<double> values) {
  SampledValue v;
  v.target = std::move(target);
  v.values = std::move(values);
  return v;
}

/// A campaign with one dispersion on `target` (its kind does not matter to apply_sample).
Campaign one(const std::string& target, const std::string& dist) {
  return parse(kHead + "[dispersions]\n\"" + target + "\" = " + dist + "\n");
}

TEST(CampaignApply, PrefixSelectsTheWorldTheFilterOrBoth) {
  const std::string normal3 = "{ normal = { mean = [6.2, 0.0, 0.4], sigma = 0.01 } }";
  const Vec3 nominal(6.2, 0.0, 0.4), sampled(6.25, -0.01, 0.41);
  const std::vector<double> s{6.25, -0.01, 0.41};

  // truth.: the world's lever arm changes, the filter keeps the nominal.
  const Campaign t = one("truth.sensors.radar_imu.lever_arm_m", normal3);
  const RunSetup rt = apply_sample(t, {value("truth.sensors.radar_imu.lever_arm_m", s)});
  expect_vec(rt.truth.radar_lever_arm_m, sampled);
  expect_vec(rt.assumed.radar_lever_arm_m, nominal);

  // filter.: the other way round.
  const Campaign f = one("filter.sensors.radar_imu.lever_arm_m", normal3);
  const RunSetup rf = apply_sample(f, {value("filter.sensors.radar_imu.lever_arm_m", s)});
  expect_vec(rf.truth.radar_lever_arm_m, nominal);
  expect_vec(rf.assumed.radar_lever_arm_m, sampled);

  // No prefix: both.
  const Campaign b = one("sensors.radar_imu.lever_arm_m", normal3);
  const RunSetup rb = apply_sample(b, {value("sensors.radar_imu.lever_arm_m", s)});
  expect_vec(rb.truth.radar_lever_arm_m, sampled);
  expect_vec(rb.assumed.radar_lever_arm_m, sampled);

  // The nominal itself is untouched.
  expect_vec(b.nominal.truth.radar_lever_arm_m, nominal);
}

TEST(CampaignApply, ValuesInFileUnitsAreConvertedWhenApplied) {
  const Campaign m = one("truth.sensors.radar_imu.mount_deg", "{ uniform = [-1.0, 1.0] }");
  const RunSetup rm = apply_sample(m, {value("truth.sensors.radar_imu.mount_deg", {0.5, 3.0, -1.0})});
  expect_vec(rm.truth.radar_mount_rad, Vec3(0.5 * units::kDeg_rad, 3.0 * units::kDeg_rad, -1.0 * units::kDeg_rad));
  expect_vec(rm.assumed.radar_mount_rad, m.nominal.assumed.radar_mount_rad);

  const Campaign a = one("scenario.start.alt_ft", "{ uniform = [5000.0, 20000.0] }");
  EXPECT_EQ(apply_sample(a, {value("scenario.start.alt_ft", {20000.0})}).scenario.trajectory.start.pos.h, 6096.0);

  const Campaign h = one("scenario.start.heading_deg", "{ uniform = [0.0, 360.0] }");
  EXPECT_DOUBLE_EQ(apply_sample(h, {value("scenario.start.heading_deg", {90.0})}).scenario.trajectory.start.heading_rad,
                   90.0 * units::kDeg_rad);

  const Campaign g = one("filters.egi.init_sigma_att_deg", "{ uniform = [0.01, 1.0] }");
  const RunSetup rg = apply_sample(g, {value("filters.egi.init_sigma_att_deg", {0.1, 0.2, 0.3})});
  expect_vec(rg.egi_filter.init_sigma_att_rad, Vec3(0.1 * units::kDeg_rad, 0.2 * units::kDeg_rad, 0.3 * units::kDeg_rad));
  expect_vec(rg.radar_filter.init_sigma_att_rad, g.nominal.radar_filter.init_sigma_att_rad);

  const Campaign e = one("truth.sensors.egi.sigma_att_deg", "{ uniform = [0.01, 1.0] }");
  const RunSetup re = apply_sample(e, {value("truth.sensors.egi.sigma_att_deg", {0.04, 0.04, 0.01})});
  expect_vec(re.truth.egi.sigma_att_rad, Vec3(0.04 * units::kDeg_rad, 0.04 * units::kDeg_rad, 0.01 * units::kDeg_rad));
  expect_vec(re.assumed.egi.sigma_att_rad, e.nominal.assumed.egi.sigma_att_rad);  // what the EGI reports
}

TEST(CampaignApply, PresetLabelAndTime) {
  const Campaign c = parse(kHead + R"([dispersions]
"filter.sensors.radar_imu.grade" = { choice = ["navigation", "consumer"] }
"scenario.epoch" = { uniform_time = ["2020-06-25T00:00:00Z", "2020-06-26T00:00:00Z"] }
"filters.radar.process_noise_scale" = { lognormal = { mu = 0.0, sigma = 0.3 } }
)");
  SampledValue grade = value("filter.sensors.radar_imu.grade", {1.0});
  grade.label = "consumer";
  SampledValue epoch = value("scenario.epoch", {0.0});
  epoch.time_ns = 1'593'050'000'123'456'789;
  const RunSetup r = apply_sample(c, {grade, epoch, value("filters.radar.process_noise_scale", {1.5})});
  EXPECT_EQ(r.assumed.radar_imu.grade, "consumer");
  EXPECT_EQ(r.truth.radar_imu.grade, "tactical_mems");
  EXPECT_EQ(r.scenario.epoch_ns, 1'593'050'000'123'456'789);
  EXPECT_EQ(r.radar_filter.process_noise_scale, 1.5);
  EXPECT_EQ(r.egi_filter.process_noise_scale, 1.0);

  // The sampler's own output applies (one value per dispersion, in order).
  const DispersionSampler sampler = make_sampler(c);
  for (std::uint64_t run = 0; run < c.runs; ++run) {
    const std::vector<SampledValue> s = sampler.sample(run);
    const RunSetup rs = apply_sample(c, s);
    EXPECT_EQ(rs.assumed.radar_imu.grade, s[0].label);
    EXPECT_EQ(rs.scenario.epoch_ns, s[1].time_ns);
    EXPECT_EQ(rs.radar_filter.process_noise_scale, s[2].values[0]);
  }
}

TEST(CampaignApply, InvalidSampledValueIsAConfigErrorNamingTheTarget) {
  // A sampled covariance rate that does not divide the 100 Hz IMU rate: a failed run.
  const Campaign c = one("filters.radar.covariance_rate_hz", "{ grid = [10, 40] }");
  EXPECT_NO_THROW(apply_sample(c, {value("filters.radar.covariance_rate_hz", {10.0})}));
  const ConfigError e =
      expect_config_error([&] { apply_sample(c, {value("filters.radar.covariance_rate_hz", {40.0})}); });
  EXPECT_EQ(e.field(), "filters.radar.covariance_rate_hz");
  EXPECT_EQ(e.value(), "40");
  EXPECT_NE(e.rule().find("must divide the IMU rate"), std::string::npos) << e.what();

  // A negative σ drawn for the EGI: the model's validate() rule, named by the target.
  const Campaign s = one("truth.sensors.egi.sigma_pos_m", "{ normal = { mean = 1.0, sigma = 1.0 } }");
  const ConfigError es = expect_config_error(
      [&] { apply_sample(s, {value("truth.sensors.egi.sigma_pos_m", {1.0, -0.2, 1.0})}); });
  EXPECT_EQ(es.field(), "truth.sensors.egi.sigma_pos_m");
  EXPECT_NE(es.rule().find("sigma_pos_m[1]"), std::string::npos) << es.what();

  // A start speed below the model's minimum.
  const Campaign v = one("scenario.start.speed_mps", "{ normal = { mean = 200.0, sigma = 50.0 } }");
  EXPECT_EQ(expect_config_error([&] { apply_sample(v, {value("scenario.start.speed_mps", {10.0})}); }).field(),
            "scenario.start.speed_mps");

  // The sample must match the dispersions.
  EXPECT_EQ(expect_config_error([&] { apply_sample(v, {}); }).field(), "sample");
}

TEST(CampaignApply, SampledValuesAreHeldToTheRuleOfTheirKey) {
  // GIVEN a true mask dispersed past the [0, 89] deg the file's mask_deg is read in
  const Campaign c = one("truth.sensors.gnss.mask_deg", "{ uniform = [80.0, 89.5] }");
  // WHEN a run draws 89.5 THEN it fails with the key's own rule; 89 is still a mask
  const ConfigError e = expect_config_error([&] { apply_sample(c, {value("truth.sensors.gnss.mask_deg", {89.5})}); });
  EXPECT_EQ(e.field(), "truth.sensors.gnss.mask_deg");
  EXPECT_NE(e.rule().find("mask_deg = 89.5: must be in [0, 89] deg"), std::string::npos) << e.what();
  EXPECT_NO_THROW(apply_sample(c, {value("truth.sensors.gnss.mask_deg", {89.0})}));

  // A vec3 names the component that breaks the rule.
  const Campaign l = one("sensors.radar_imu.lever_arm_m", "{ normal = { mean = [6.2, 0.0, 0.4], sigma = 1.0 } }");
  const ConfigError el = expect_config_error(
      [&] { apply_sample(l, {value("sensors.radar_imu.lever_arm_m", {6.2, 1500.0, 0.4})}); });
  EXPECT_NE(el.rule().find("lever_arm_m[1] = 1500: must be in (-1000, 1000) m"), std::string::npos) << el.what();
}

// ---- sampling ------------------------------------------------------------------------------------

TEST(CampaignSampling, GridAndLatinHypercubeThroughMakeSampler) {
  const Campaign g = parse(R"([campaign]
name = "grid"
runs = 20
seed = 3
sampling = "grid"
grid_repeats = 2
[dispersions]
"filters.radar.process_noise_scale" = { grid = [0.5, 1.0, 2.0, 4.0, 8.0] }
"filters.radar.r_inflation" = { grid = [1.0, 2.0] }
"filters.radar.covariance_rate_hz" = { fixed = 20 }
)");
  // A fixed value under grid sampling is a one-point grid.
  EXPECT_EQ(std::get<GridValues>(g.dispersions[2].dist.kind).values, std::vector<double>{20.0});
  const DispersionSampler gs = make_sampler(g);
  EXPECT_EQ(gs.grid_combinations(), 10u);
  EXPECT_EQ(gs.sample(0)[0].values[0], 0.5);
  EXPECT_EQ(gs.sample(1)[0].values[0], 0.5);  // repeats are consecutive
  EXPECT_EQ(gs.sample(2)[0].values[0], 1.0);
  EXPECT_EQ(gs.sample(19)[1].values[0], 2.0);
  EXPECT_EQ(gs.sample(9)[1].values[0], 1.0);

  const Campaign l = parse(R"([campaign]
name = "lhs"
runs = 500
seed = 4
sampling = "latin_hypercube"
[dispersions]
"sensors.radar_imu.grade" = { choice = ["navigation", "tactical_rlg", "tactical_mems", "industrial_mems", "consumer"] }
)");
  const DispersionSampler ls = make_sampler(l);
  std::map<std::string, int> count;
  for (std::uint64_t r = 0; r < l.runs; ++r) ++count[ls.sample(r)[0].label];
  for (const auto& [grade, n] : count) EXPECT_EQ(n, 100) << grade;  // stratified: exactly 100 each
}

// ---- errors --------------------------------------------------------------------------------------

TEST(CampaignErrors, MalformedToml) {
  const std::string text = kHead + "[scenario]\nduration_s = [1.0, 2.0\n";
  const CampaignError e = parse_error(text);
  EXPECT_EQ(e.file(), "test.toml");
  EXPECT_EQ(e.line(), 6u);
  EXPECT_GT(e.column(), 0u);
  EXPECT_TRUE(e.key_path().empty());
  EXPECT_FALSE(e.rule().empty());
}

TEST(CampaignErrors, MisspeltKeyInASection) {
  const std::string text = kHead + "[sensors.radar_imu]\nlever_arm = [6.2, 0.0, 0.4]\n";
  expect_at(parse_error(text), "test.toml", 6, 1, "sensors.radar_imu.lever_arm",
            "unknown key (did you mean lever_arm_m?)");
  // A key close to none of the section's keys lists them all.
  const std::string far = kHead + "[sensors.radar_imu]\nantenna = [6.2, 0.0, 0.4]\n";
  expect_at(parse_error(far), "test.toml", 6, 1, "sensors.radar_imu.antenna",
            "unknown key (known here: grade, misalignment, lever_arm_m, mount_deg, vibration)");
}

TEST(CampaignErrors, UnknownKeyIsReportedBeforeRulesBetweenKeys) {
  // The covariance rate does not divide the truth rate, but the misspelling (which may be
  // its cause) is reported first.
  const std::string text = kHead + "[filters.radar]\ncovariance_rate_hz = 40\n[record]\ntimeseries_rte_hz = 2\n";
  expect_at(parse_error(text), "test.toml", 8, 1, "record.timeseries_rte_hz", "unknown key");
  const std::string alone = kHead + "[filters.radar]\ncovariance_rate_hz = 40\n";
  expect_at(parse_error(alone), "test.toml", 6, column_of(alone, 6, "40"), "filters.radar.covariance_rate_hz",
            "must divide truth_rate_hz = 100 Hz");
}

TEST(CampaignErrors, WrongType) {
  const std::string text = kHead + "[sensors.radar_imu]\nlever_arm_m = \"6.2\"\n";
  expect_at(parse_error(text), "test.toml", 6, column_of(text, 6, "\"6.2\""), "sensors.radar_imu.lever_arm_m",
            "must be an array of 3 numbers (got string)");
  const std::string runs = "[campaign]\nname = \"t\"\nruns = 10.0\nseed = 1\n";
  expect_at(parse_error(runs), "test.toml", 3, column_of(runs, 3, "10.0"), "campaign.runs",
            "must be an integer (got floating-point)");
}

TEST(CampaignErrors, MissingRequiredKeyAndEmptyName) {
  const std::string text = "[campaign]\nname = \"t\"\nseed = 1\n";
  expect_at(parse_error(text), "test.toml", 1, 1, "campaign.runs", "required key is missing");
  const std::string empty = "[campaign]\nname = \"\"\nruns = 1\nseed = 1\n";
  expect_at(parse_error(empty), "test.toml", 2, column_of(empty, 2, "\"\""), "campaign.name", "must not be empty");
}

TEST(CampaignErrors, UnknownPresetListsThePresets) {
  const std::string text = kHead + "[sensors.radar_imu]\ngrade = \"tactical_memz\"\n";
  expect_at(parse_error(text), "test.toml", 6, column_of(text, 6, "\"tactical_memz\""), "sensors.radar_imu.grade",
            "must be one of: navigation, tactical_rlg, tactical_mems, industrial_mems, consumer");
}

TEST(CampaignErrors, UnknownTruthSourceListsTheTwo) {
  const std::string text = kHead + "[scenario]\ntruth = \"aircraft_3dof\"\n";
  expect_at(parse_error(text), "test.toml", 6, column_of(text, 6, "\"aircraft_3dof\""), "scenario.truth",
            "must be one of: kinematic, aircraft_6dof");
}

TEST(CampaignErrors, NegativeSigmaInADispersion) {
  const std::string text =
      kHead + "[dispersions]\n\"filters.radar.r_inflation\" = { normal = { mean = 1.0, sigma = -0.5 } }\n";
  expect_at(parse_error(text), "test.toml", 6, column_of(text, 6, "-0.5"),
            "dispersions.\"filters.radar.r_inflation\".normal.sigma", "must be >= 0 (got -0.5)");

  // One component of a vector parameter: at that element.
  const std::string vec = kHead +
      "[dispersions]\n"
      "\"sensors.gnss.sigma_pos_m\" = { normal = { mean = [1.5, 1.5, 3.0], sigma = [0.1, -0.1, 0.2] } }\n";
  expect_at(parse_error(vec), "test.toml", 6, column_of(vec, 6, "-0.1"),
            "dispersions.\"sensors.gnss.sigma_pos_m\".normal.sigma[1]", "must be >= 0 (got -0.10000000000000001)");

  // A broadcast scalar that is bad for every component: at the scalar.
  const std::string bc = kHead +
      "[dispersions]\n\"sensors.gnss.sigma_pos_m\" = { normal = { mean = [1.5, 1.5, 3.0], sigma = -1.0 } }\n";
  expect_at(parse_error(bc), "test.toml", 6, column_of(bc, 6, "-1.0"),
            "dispersions.\"sensors.gnss.sigma_pos_m\".normal.sigma", "[0] = -1: must be >= 0");
}

TEST(CampaignErrors, TheNavigatorsRulesAreReportedAtTheirKeys) {
  // Found by the campaign fuzzer: each component within range, the lever arm's length not
  // (the radar navigator refused it in every run, with no line).
  const std::string arm = kHead + "[sensors.radar_imu]\nlever_arm_m = [6.2, 999.99, 0.4]\n";
  expect_at(parse_error(arm), "test.toml", 6, column_of(arm, 6, "["), "sensors.radar_imu.lever_arm_m",
            "must be finite and shorter than 1 km");
  // A component of 1 km is refused at the component, as nav::SensorMount refuses it.
  const std::string km = kHead + "[sensors.radar_imu]\nlever_arm_m = [6.2, 1000.0, 0.4]\n";
  expect_at(parse_error(km), "test.toml", 6, column_of(km, 6, "1000.0"), "sensors.radar_imu.lever_arm_m[1]",
            "must be in (-1000, 1000)");
  // Found by the --set fuzzer (`@full_chain filters.radar.type="ukf"`): an unscented filter
  // asked to carry the (Gauss-Markov) EGI errors as states.
  const std::string ukf =
      kHead + "[sensors.egi]\ntau_s = 60.0\n[filters.radar]\ntype = \"ukf\"\naiding_errors = \"augmented\"\n";
  expect_at(parse_error(ukf), "test.toml", 9, column_of(ukf, 9, "\"augmented\""), "filters.radar.aiding_errors",
            "needs type = \"ekf\"");
}

TEST(CampaignErrors, UnknownTargetSuggestsTheClosestOrListsTheKnownOnes) {
  // GIVEN a misspelt target THEN the closest known target, and only it
  const std::string text =
      kHead + "[dispersions]\n\"sensors.radar_imu.lever_arm\" = { normal = { mean = 1.0, sigma = 0.1 } }\n";
  const CampaignError e = parse_error(text);
  expect_at(e, "test.toml", 6, column_of(text, 6, "{"), "dispersions.\"sensors.radar_imu.lever_arm\"",
            "unknown dispersion target (did you mean sensors.radar_imu.lever_arm_m?)");
  EXPECT_EQ(e.rule(), "unknown dispersion target (did you mean sensors.radar_imu.lever_arm_m?)");
  // a misspelt prefix: the prefixed spelling
  const std::string prefixed =
      kHead + "[dispersions]\n\"truht.sensors.egi.tau_s\" = { uniform = [0.0, 1.0] }\n";
  EXPECT_EQ(parse_error(prefixed).rule(), "unknown dispersion target (did you mean truth.sensors.egi.tau_s?)");
  // GIVEN a target close to none THEN the list of the known ones
  const std::string far = kHead + "[dispersions]\n\"sensors.radome.loss_db\" = { uniform = [0.0, 1.0] }\n";
  expect_at(parse_error(far), "test.toml", 6, column_of(far, 6, "{"), "dispersions.\"sensors.radome.loss_db\"",
            "unknown dispersion target (known: sensors.radar_imu.grade, sensors.radar_imu.lever_arm_m,");
  const std::string prefix = kHead + "[dispersions]\n\"truth.filters.radar.r_inflation\" = { fixed = 1.0 }\n";
  expect_at(parse_error(prefix), "test.toml", 6, column_of(prefix, 6, "{"),
            "dispersions.\"truth.filters.radar.r_inflation\"", "takes no truth./filter. prefix");
}

TEST(CampaignErrors, KindMustSuitTheTarget) {
  const std::string choice = kHead + "[dispersions]\n\"sensors.radar_imu.lever_arm_m\" = { choice = [\"a\", \"b\"] }\n";
  expect_at(parse_error(choice), "test.toml", 6, column_of(choice, 6, "{"),
            "dispersions.\"sensors.radar_imu.lever_arm_m\"", "choice is for preset targets only");
  const std::string preset = kHead + "[dispersions]\n\"sensors.radar_imu.grade\" = { uniform = [0.0, 1.0] }\n";
  expect_at(parse_error(preset), "test.toml", 6, column_of(preset, 6, "{"), "dispersions.\"sensors.radar_imu.grade\"",
            "choice is the only dispersion for a preset target");
  const std::string grid3 = kHead + "[dispersions]\n\"sensors.radar_imu.lever_arm_m\" = { grid = [1.0, 2.0] }\n";
  expect_at(parse_error(grid3), "test.toml", 6, column_of(grid3, 6, "{"),
            "dispersions.\"sensors.radar_imu.lever_arm_m\"", "grid is for number targets only");
  const std::string option =
      kHead + "[dispersions]\n\"sensors.radar_imu.grade\" = { choice = [\"navigation\", \"tactical\"] }\n";
  expect_at(parse_error(option), "test.toml", 6, column_of(option, 6, "\"tactical\""),
            "dispersions.\"sensors.radar_imu.grade\".choice[1]", "must be one of: navigation,");
  const std::string two = kHead + "[dispersions]\n\"filters.radar.r_inflation\" = { fixed = 1.0, grid = [1.0] }\n";
  expect_at(parse_error(two), "test.toml", 6, column_of(two, 6, "[1.0]"),
            "dispersions.\"filters.radar.r_inflation\".grid", "one distribution per dispersion (also has fixed)");
  const std::string order =
      kHead + "[dispersions]\n\"sensors.radar_imu.mount_deg\" = { uniform = { lo = [0.0, 1.0, 0.0], hi = 0.5 } }\n";
  expect_at(parse_error(order), "test.toml", 6, column_of(order, 6, "0.5"),
            "dispersions.\"sensors.radar_imu.mount_deg\".uniform.hi", "must be greater than lo (component 1:");
  const std::string axis = kHead + "[dispersions]\n\"filters.radar.r_inflation\" = { fixed = 1.0, per_axis = false }\n";
  expect_at(parse_error(axis), "test.toml", 6, column_of(axis, 6, "false"),
            "dispersions.\"filters.radar.r_inflation\".per_axis", "is for vec3 targets only");
}

TEST(CampaignErrors, UnknownKeyNextToValuesTheReaderCannotRead) {
  // choice and uniform_time are read from the TOML table directly: their neighbours are
  // still checked for misspellings.
  const std::string text =
      kHead + "[dispersions]\n\"sensors.radar_imu.grade\" = { choice = [\"navigation\"], wieghts = [1.0] }\n";
  expect_at(parse_error(text), "test.toml", 6, column_of(text, 6, "wieghts"),
            "dispersions.\"sensors.radar_imu.grade\".wieghts", "unknown key");
}

TEST(CampaignErrors, GridWithWrongRuns) {
  const std::string text = R"([campaign]
name = "g"
runs = 7
seed = 1
sampling = "grid"
grid_repeats = 2
[dispersions]
"filters.radar.r_inflation" = { grid = [1.0, 2.0] }
)";
  expect_at(parse_error(text), "test.toml", 3, column_of(text, 3, "7"), "campaign.runs",
            "must equal the grid's 2 combinations x 2 repeats");
  const std::string normal = R"([campaign]
name = "g"
runs = 2
seed = 1
sampling = "grid"
[dispersions]
"filters.radar.r_inflation" = { normal = { mean = 1.0, sigma = 0.1 } }
)";
  expect_at(parse_error(normal), "test.toml", 7, column_of(normal, 7, "{"), "dispersions.\"filters.radar.r_inflation\"",
            "grid sampling takes grid and fixed dispersions only (got normal)");
}

TEST(CampaignErrors, DuplicateTarget) {
  const std::string text = kHead + R"([dispersions]
"sensors.radar_imu.lever_arm_m" = { normal = { mean = [6.2, 0.0, 0.4], sigma = 0.01 } }
"filter.sensors.radar_imu.mount_deg" = { uniform = [-0.1, 0.1] }
"truth.sensors.radar_imu.mount_deg" = { uniform = [-0.1, 0.1] }
"truth.sensors.radar_imu.lever_arm_m" = { normal = { mean = [6.2, 0.0, 0.4], sigma = 0.01 } }
)";
  // truth. and filter. of one setting are two sides; no prefix and truth. collide.
  expect_at(parse_error(text), "test.toml", 9, column_of(text, 9, "{"),
            "dispersions.\"truth.sensors.radar_imu.lever_arm_m\"",
            "disperses the same setting as dispersions.\"sensors.radar_imu.lever_arm_m\"");
}

TEST(CampaignErrors, UniformTimeOutOfOrderAndWithoutOffset) {
  const std::string text = kHead +
      "[dispersions]\n\"scenario.epoch\" = { uniform_time = [\"2020-06-26T00:00:00Z\", 2020-06-25T00:00:00Z] }\n";
  expect_at(parse_error(text), "test.toml", 6, column_of(text, 6, "2020-06-25"),
            "dispersions.\"scenario.epoch\".uniform_time[1]",
            "must be later than uniform_time[0] = 2020-06-26T00:00:00Z");
  const std::string local = kHead + "[scenario]\nepoch = 2020-06-25T00:00:00\n";
  expect_at(parse_error(local), "test.toml", 6, column_of(local, 6, "2020"), "scenario.epoch",
            "must carry a UTC offset");
  const std::string bad = kHead + "[scenario]\nepoch = \"June 25\"\n";
  expect_at(parse_error(bad), "test.toml", 6, column_of(bad, 6, "\"June"), "scenario.epoch", "must be an RFC 3339");
}

TEST(CampaignErrors, InfeasibleLegIsReportedAtItsFileKey) {
  const std::string text = kHead + R"([scenario]
route = "legs"
start = { lat_deg = 45.0, lon_deg = 7.0, alt_m = 1000.0, heading_deg = 0.0, speed_mps = 200.0 }
[[scenario.legs]]
duration_s = 10
[[scenario.legs]]
duration_s = 30
heading = "turn"
heading_change_deg = 90
turn_rate_dps = 20
)";
  // 20 deg/s at 200 m/s needs ~82 deg of bank (limit 80): blamed on the rate, in the file's unit's key.
  expect_at(parse_error(text), "test.toml", 14, column_of(text, 14, "20"), "scenario.legs[1].turn_rate_dps",
            "exceeds max_bank_rad");
  const std::string missing = kHead + "[scenario]\nroute = \"legs\"\nstart = { lat_deg = 1.0 }\n";
  expect_at(parse_error(missing), "test.toml", 7, column_of(missing, 7, "{"), "scenario.start.lon_deg",
            "required key is missing");
  const std::string preset = kHead + "[scenario]\nroute = \"closure_2g\"\n[[scenario.legs]]\nduration_s = 1\n";
  expect_at(parse_error(preset), "test.toml", 7, 1, "scenario.legs", "is used with route = \"legs\" only");
  const std::string hold = kHead + R"([scenario]
route = "legs"
start = { lat_deg = 45.0, lon_deg = 7.0, alt_m = 1000.0, heading_deg = 0.0, speed_mps = 200.0 }
[[scenario.legs]]
duration_s = 10
bank_deg = 30
)";
  expect_at(parse_error(hold), "test.toml", 10, column_of(hold, 10, "30"), "scenario.legs[0].bank_deg",
            "is used by heading = \"turn\" legs only");
}

TEST(CampaignErrors, RatesMustDivideEachOther) {
  // 8 Hz (125 ms) is not a whole number of 100 Hz truth periods.
  const std::string record = kHead + "[record]\ntimeseries_rate_hz = 8\n[sensors.egi]\nrate_hz = 20\n";
  expect_at(parse_error(record), "test.toml", 6, column_of(record, 6, "8"), "record.timeseries_rate_hz",
            "must divide truth_rate_hz = 100 Hz");
  // 20 Hz (50 ms) is not a whole number of 50 Hz (20 ms) EGI periods, nor of the radar
  // filter's 10 Hz covariance periods (which do not divide the aiding period either).
  const std::string aiding = kHead + "[record]\ntimeseries_rate_hz = 20\n[sensors.egi]\nrate_hz = 50\n";
  expect_at(parse_error(aiding), "test.toml", 6, column_of(aiding, 6, "20"), "record.timeseries_rate_hz",
            "must be a whole number of the radar filter's aiding periods");
  // With the covariance at 100 Hz (10 ms: it divides the 20 ms aiding and the 50 ms record
  // periods), P is current at every record epoch.
  const Campaign c = parse_campaign(aiding + "[filters.radar]\ncovariance_rate_hz = 100\n", "test.toml");
  EXPECT_DOUBLE_EQ(c.record.timeseries_rate_hz, 20.0);
  const std::string whole = kHead + "[scenario]\ntruth_rate_hz = 3\n";
  expect_at(parse_error(whole), "test.toml", 6, column_of(whole, 6, "3"), "scenario.truth_rate_hz",
            "must divide one second into a whole number of nanoseconds");
  const std::string dur = kHead + "[scenario]\nduration_s = 100.5\n";
  expect_at(parse_error(dur), "test.toml", 6, column_of(dur, 6, "100.5"), "scenario.duration_s",
            "must be <= the route's length 100 s");
}

// ---- --set overrides -----------------------------------------------------------------------------

TEST(CampaignOverrides, NumberArrayStringAndNewTables) {
  const std::string text = kHead + "[sensors.radar_imu]\ngrade = \"tactical_mems\"\n";
  const Campaign c = parse(text, {"campaign.runs=200", "sensors.radar_imu.lever_arm_m=[6.0, 0, 0.5]",
                                  "sensors.radar_imu.grade=tactical_rlg", "filters.radar.r_inflation = 2.5",
                                  "scenario.epoch=2020-06-25T12:00:00Z", "campaign.name=my run"});
  EXPECT_EQ(c.runs, 200u);
  expect_vec(c.nominal.truth.radar_lever_arm_m, Vec3(6.0, 0.0, 0.5));
  EXPECT_EQ(c.nominal.truth.radar_imu.grade, "tactical_rlg");  // not TOML: taken as a string
  EXPECT_EQ(c.nominal.radar_filter.r_inflation, 2.5);          // [filters] created
  EXPECT_EQ(c.nominal.scenario.epoch_ns, 1'593'086'400'000'000'000);
  EXPECT_EQ(c.name, "my run");
  EXPECT_EQ(c.overrides.size(), 6u);

  // Later overrides win; a quoted TOML string works too.
  const Campaign d = parse(kHead, {"campaign.runs=5", "campaign.runs=6", "sensors.egi.mode=\"loosely_coupled\""});
  EXPECT_EQ(d.runs, 6u);
  EXPECT_EQ(d.nominal.truth.egi_mode, SensorSpec::EgiMode::loosely_coupled);

  // A whole inline table replaces the leaf, including the dispersions.
  const Campaign e = parse(kHead, {R"(dispersions={"filters.radar.r_inflation"={uniform=[1,2]}})"});
  ASSERT_EQ(e.dispersions.size(), 1u);
  EXPECT_EQ(std::get<Uniform>(e.dispersions[0].dist.kind).hi, 2.0);
}

TEST(CampaignOverrides, ErrorsNameTheOverride) {
  const std::string text = kHead + "[sensors.radar_imu]\ngrade = \"tactical_mems\"\n";
  // The value's column inside the --set argument.
  expect_at(parse_error(text, {"sensors.radar_imu.grade=foo"}), "--set[0]", 1, 25, "sensors.radar_imu.grade",
            "must be one of:");
  expect_at(parse_error(text, {"campaign.runs=5", "sensors.radar_imu.lever_arm_m=[1, 2]"}), "--set[1]", 1, 31,
            "sensors.radar_imu.lever_arm_m", "must be an array of 3 numbers (got 2 elements)");
  expect_at(parse_error(text, {"campaign.runs=0"}), "--set[0]", 1, 15, "campaign.runs", "must be in [1, 1099511627776] (got 0)");
  // Run indices are 40-bit, as navmc run --runs: 2^63 − 1 is refused at the key.
  expect_at(parse_error(text, {"campaign.runs=9223372036854775807"}), "--set[0]", 1, 15, "campaign.runs",
            "must be in [1, 1099511627776]");
  expect_at(parse_error(text, {"analysis.chi2_probability=1"}), "--set[0]", 1, 27, "analysis.chi2_probability",
            "must be in (0, 1) (got 1)");
  expect_at(parse_error(text, {"campaign.name=\"\""}), "--set[0]", 1, 15, "campaign.name", "must not be empty");
  // Rules checked after reading (here: the truth rate divides the covariance rate) too.
  expect_at(parse_error(text, {"filters.radar.covariance_rate_hz=40"}), "--set[0]", 1, 34,
            "filters.radar.covariance_rate_hz", "must divide truth_rate_hz");
  // A start override that makes the preset's flight infeasible.
  expect_at(parse_error(text, {"scenario.start.speed_mps=20"}), "--set[0]", 1, 26, "scenario.start.speed_mps",
            "min_speed_mps");

  // An unknown key in an override is reported like any unknown key, at the override.
  const CampaignError u = parse_error(text, {"sensors.radar_imu.lever=1"});
  EXPECT_EQ(u.file(), "--set[0]");
  EXPECT_EQ(u.line(), 1u);
  EXPECT_EQ(u.key_path(), "sensors.radar_imu.lever");
  EXPECT_NE(u.rule().find("unknown key"), std::string::npos) << u.what();

  // The file's own errors still name the file.
  EXPECT_EQ(parse_error(kHead + "[record]\nfull_timeseries_runs = -1\n", {"campaign.runs=5"}).file(), "test.toml");

  // Malformed overrides.
  EXPECT_EQ(parse_error(kHead, {"campaign.runs"}).file(), "--set[0]");
  EXPECT_EQ(parse_error(kHead, {"campaign.\"runs\"=5"}).rule().find("bare keys") != std::string::npos, true);
}

// ---- describe and files --------------------------------------------------------------------------

TEST(CampaignDescribe, DeterministicAndMentionsEverySection) {
  const std::string text = kHead + R"([dispersions]
"truth.sensors.radar_imu.lever_arm_m" = { normal = { mean = [6.2, 0.0, 0.4], sigma = 0.01 } }
"sensors.radar_imu.grade" = { choice = ["tactical_mems", "tactical_rlg"], weights = [0.7, 0.3] }
"scenario.epoch" = { uniform_time = ["2020-06-25T00:00:00Z", "2020-06-26T00:00:00Z"] }
)";
  const std::string a = describe(parse(text));
  EXPECT_EQ(a, describe(parse(text)));
  for (const char* section :
       {"[campaign]", "[scenario]", "[scenario.start]", "[[scenario.legs]]", "[sensors.radar_imu]", "[sensors.egi]",
        "[sensors.egi_imu]", "[sensors.gnss]", "[filters.radar]", "[filters.egi]", "[record]", "[analysis]",
        "[dispersions]", "# sampling: monte_carlo, 10 runs, seed 1"}) {
    EXPECT_NE(a.find(section), std::string::npos) << section << "\n" << a;
  }
  // SI values with their units.
  EXPECT_NE(a.find("lever_arm_m = [6.2, 0, 0.4]"), std::string::npos) << a;
  EXPECT_NE(a.find("alt_m = 3048"), std::string::npos) << a;
  EXPECT_NE(a.find("# m above the WGS-84 ellipsoid (10000 ft)"), std::string::npos) << a;
  EXPECT_NE(a.find("epoch = 2021-02-23T00:00:00Z"), std::string::npos) << a;
  EXPECT_NE(a.find("\"truth.sensors.radar_imu.lever_arm_m\" = { normal = { mean = [6.2, 0, 0.4], "
                   "sigma = [0.01, 0.01, 0.01] }, per_axis = true }  # m; world only"),
            std::string::npos)
      << a;
  EXPECT_NE(a.find("uniform_time = [2020-06-25T00:00:00Z, 2020-06-26T00:00:00Z]"), std::string::npos) << a;
  // A different campaign describes differently.
  EXPECT_NE(a, describe(parse(text, {"campaign.runs=11"})));
}

TEST(CampaignFiles, LoadCampaignReadsAFileAndNamesIt) {
  std::random_device rd;
  const fs::path dir = fs::temp_directory_path() / ("navmc_campaign_" + std::to_string(rd()) + std::to_string(rd()));
  ASSERT_TRUE(fs::create_directory(dir));
  const fs::path file = dir / "c.toml";
  std::ofstream(file) << kHead << "[sensors.radar_imu]\nlever_arm = 1\n";
  const std::function<void()> load = [&] { load_campaign(file); };
  try {
    load();
    ADD_FAILURE() << "no error";
  } catch (const CampaignError& e) {
    EXPECT_EQ(e.file(), file.string());
    EXPECT_EQ(e.line(), 6u);
  }
  std::ofstream(file) << kHead;
  const Campaign c = load_campaign(file, {"campaign.seed=9"});
  EXPECT_EQ(c.seed, 9u);
  EXPECT_EQ(c.file, file.string());
  EXPECT_EQ(c.text, kHead);
  EXPECT_THROW(load_campaign(dir / "missing.toml"), CampaignError);
  fs::remove_all(dir);
}


// ---- the GNSS receiver (sensors.gnss) ------------------------------------------------------------

TEST(CampaignGnss, KeysSetTheReceiverOnBothSides) {
  const Campaign c = parse(kHead + R"([sensors.gnss]
errors = "sps_l1"
pr_markov_sigma_m = 2.0
mask_deg = 15.0
oscillator = "ocxo"
correct_ionosphere = false
)");
  for (const SensorSpec* s : {&c.nominal.truth, &c.nominal.assumed}) {
    EXPECT_EQ(s->gnss_source, SensorSpec::GnssSource::satellites);
    EXPECT_EQ(s->gnss_errors, "sps_l1");
    EXPECT_EQ(s->receiver.errors.pr_markov_sigma_m, 2.0);                       // the override
    EXPECT_EQ(s->receiver.errors.pr_noise_sigma_m, gnss::GnssErrorBudget::preset("sps_l1").pr_noise_sigma_m);
    EXPECT_DOUBLE_EQ(s->receiver.mask_rad, 15.0 * units::kDeg_rad);
    EXPECT_EQ(s->receiver.clock.h0, gnss::ReceiverClockConfig::preset("ocxo").h0);
    EXPECT_FALSE(s->correct_ionosphere);
    EXPECT_TRUE(s->correct_troposphere);
  }
  EXPECT_EQ(c.constellation, "builtin");
  ASSERT_TRUE(c.satellites);
  EXPECT_EQ(c.satellites->prns().size(), 31u);
  // The defaults: the paper's budget, the satellite source.
  const Campaign d = parse(kHead);
  EXPECT_EQ(d.nominal.truth.receiver.errors.pr_markov_sigma_m, 15.0);
  EXPECT_EQ(parse(kHead + "[sensors.gnss]\nsource = \"gauss_markov\"\n").nominal.truth.gnss_source,
            SensorSpec::GnssSource::gauss_markov);
}

TEST(CampaignGnss, BudgetDispersionsFollowThePrefix) {
  const Campaign c = parse(kHead + R"([dispersions]
"filter.sensors.gnss.pr_markov_sigma_m" = { uniform = [1.0, 20.0] }
"sensors.gnss.errors" = { choice = ["paper", "dual_frequency"] }
"truth.sensors.gnss.mask_deg" = { uniform = [5.0, 30.0] }
)");
  SampledValue preset = value("sensors.gnss.errors", {1.0});
  preset.label = "dual_frequency";
  // In order: the assumed residual σ, then both sides reset to the preset, then the true mask.
  const RunSetup r = apply_sample(c, {value("filter.sensors.gnss.pr_markov_sigma_m", {7.0}), preset,
                                      value("truth.sensors.gnss.mask_deg", {20.0})});
  EXPECT_EQ(r.truth.receiver.errors.pr_markov_sigma_m, 1.0);
  EXPECT_EQ(r.assumed.receiver.errors.pr_markov_sigma_m, 1.0);
  EXPECT_EQ(r.truth.gnss_errors, "dual_frequency");
  EXPECT_DOUBLE_EQ(r.truth.receiver.mask_rad, 20.0 * units::kDeg_rad);
  EXPECT_DOUBLE_EQ(r.assumed.receiver.mask_rad, 10.0 * units::kDeg_rad);
  const Campaign f = parse(kHead + "[dispersions]\n\"filter.sensors.gnss.pr_markov_sigma_m\" = { uniform = [1.0, 20.0] }\n");
  const RunSetup rf = apply_sample(f, {value("filter.sensors.gnss.pr_markov_sigma_m", {7.0})});
  EXPECT_EQ(rf.assumed.receiver.errors.pr_markov_sigma_m, 7.0);
  EXPECT_EQ(rf.truth.receiver.errors.pr_markov_sigma_m, 15.0);
  // A sampled value that breaks the model is a ConfigError naming the target (the run fails).
  const ConfigError e = expect_config_error([&] {
    (void)apply_sample(f, {value("filter.sensors.gnss.pr_markov_sigma_m", {-1.0})});
  });
  EXPECT_EQ(e.field(), "filter.sensors.gnss.pr_markov_sigma_m");
}

TEST(CampaignGnss, BadPresetsAndConstellationFilesAreReportedAtTheirKeys) {
  const std::string bad_errors = kHead + "[sensors.gnss]\nerrors = \"sps_l2\"\n";
  expect_at(parse_error(bad_errors), "test.toml", 6, column_of(bad_errors, 6, "\"sps_l2\""), "sensors.gnss.errors",
            "sps_l1");
  const std::string missing = kHead + "[sensors.gnss]\nconstellation = \"no_such_file.nav\"\n";
  expect_at(parse_error(missing), "test.toml", 6, column_of(missing, 6, "\"no_such"), "sensors.gnss.constellation",
            "cannot open");
  // A garbled navigation file: the error names that file and its line, at the campaign key.
  std::random_device rd;
  const fs::path dir = fs::temp_directory_path() / ("navmc_campaign_" + std::to_string(rd()) + std::to_string(rd()));
  ASSERT_TRUE(fs::create_directory(dir));
  std::ofstream(dir / "bad.nav") << "     2.10           N: GPS NAV DATA                         RINEX VERSION / TYPE\n"
                                 << "                                                            END OF HEADER\n"
                                 << " 1 10  7  1  0  0  0.0-0.136290676892D-03-0.397903932026D-11 garbage\n";
  std::ofstream(dir / "c.toml") << kHead << "[sensors.gnss]\nconstellation = \"bad.nav\"\n";
  try {
    (void)load_campaign(dir / "c.toml");
    ADD_FAILURE() << "no error";
  } catch (const CampaignError& e) {
    EXPECT_EQ(e.key_path(), "sensors.gnss.constellation");
    EXPECT_NE(e.rule().find((dir / "bad.nav").string() + ":3:"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(CampaignGnss, ARealNavigationFileBecomesTheConstellation) {
  NAVMC_REQUIRE_SHARED_DATA(nav, "gnss/MOJN00DNK_R_20201770000_01D_MN.rnx");
  const Campaign c = parse(kHead + "[scenario]\nepoch = 2020-06-25T10:00:00Z\n[sensors.gnss]\nconstellation = \"" +
                           nav.string() + "\"\n");
  ASSERT_TRUE(c.satellites);
  EXPECT_EQ(c.satellites->prns().size(), 31u);
  EXPECT_NE(c.satellites->describe().find("broadcast"), std::string::npos);
}


TEST(CampaignGnss, AFlightOutsideTheFilesDataIsRefusedAtTheEpoch) {
  NAVMC_REQUIRE_SHARED_DATA(nav, "gnss/MOJN00DNK_R_20201770000_01D_MN.rnx");
  NAVMC_REQUIRE_SHARED_DATA(sp3, "gnss/GRG0MGXFIN_20201770000_01D_15M_ORB.SP3");
  const std::string gnss = "[sensors.egi]\nmode = \"loosely_coupled\"\n[sensors.gnss]\nconstellation = \"" +
                           nav.string() + "\"\ntruth_orbits = \"" + sp3.string() + "\"\n";
  // The default epoch (2021-02-23) is months after the file's day.
  const std::string late = kHead + gnss;
  const CampaignError e = parse_error(late);
  EXPECT_EQ(e.key_path(), "scenario.epoch");
  EXPECT_NE(e.rule().find("outside the satellite data of sensors.gnss.constellation"), std::string::npos) << e.what();
  // Inside the day: accepted, with the precise orbits as the true satellites.
  const Campaign c = parse(kHead + "[scenario]\nepoch = 2020-06-25T10:00:00Z\n" + gnss);
  EXPECT_NE(c.true_satellites, c.satellites);
  EXPECT_NE(c.true_satellites->describe().find("precise"), std::string::npos);
  // A uniform_time range reaching past the SP3 file's last epoch (23:45 GPST; the broadcast
  // records reach 02:00 the next day) is refused at the dispersion.
  const CampaignError d = parse_error(kHead + "[scenario]\nepoch = 2020-06-25T10:00:00Z\n" + gnss +
                                      "[dispersions]\n\"scenario.epoch\" = { uniform_time = [\"2020-06-25T06:00:00Z\", "
                                      "\"2020-06-26T00:30:00Z\"] }\n");
  EXPECT_EQ(d.key_path(), "dispersions.\"scenario.epoch\"");
  EXPECT_NE(d.rule().find("truth_orbits"), std::string::npos) << d.what();
  // truth_orbits must be an SP3 file.
  const CampaignError x = parse_error(kHead + "[sensors.gnss]\ntruth_orbits = \"" + nav.string() + "\"\n");
  EXPECT_EQ(x.key_path(), "sensors.gnss.truth_orbits");
  EXPECT_NE(x.rule().find("not an SP3 file"), std::string::npos) << x.what();
}


// ---- the 6-DOF truth ---------------------------------------------------------------------------

const std::string kSixDof = kHead + "[scenario]\ntruth = \"aircraft_6dof\"\n";  // lines 5-6

TEST(CampaignSixDof, PresetRouteWindAndAirframeKeys) {
  // GIVEN the 6-DOF truth on its preset route, in a westerly with turbulence
  const std::string text = kSixDof + R"(dynamics_rate_hz = 25
integration_substeps = 2
xcg = 0.3
[scenario.wind]
speed_mps = 10.0
from_deg = 270.0
turbulence = "moderate"
turbulence_spec = "mil_hdbk_1797"
ground_height_m = 120.0
)";
  const Campaign c = parse(text);
  const ScenarioSpec& sc = c.nominal.scenario;
  // THEN the route defaults to the paper's, the duration to the paper's 100 s
  EXPECT_TRUE(sc.is_six_dof());
  EXPECT_EQ(sc.route, ScenarioSpec::Route::paper_route);
  EXPECT_DOUBLE_EQ(sc.duration_s, 100.0);
  const aircraft::FlightConfig f = flight_config(sc);
  const aircraft::FlightConfig preset = aircraft::paper_route();
  ASSERT_EQ(f.route.size(), preset.route.size());
  for (std::size_t i = 0; i < f.route.size(); ++i) {  // the start did not move: the preset bit for bit
    EXPECT_EQ(f.route[i].pos.lat, preset.route[i].pos.lat) << i;
    EXPECT_EQ(f.route[i].pos.lon, preset.route[i].pos.lon) << i;
    EXPECT_EQ(f.route[i].pos.h, preset.route[i].pos.h) << i;
  }
  EXPECT_EQ(f.start.airspeed_mps, 200.0);
  EXPECT_EQ(f.dynamics_rate_hz, 25.0);
  EXPECT_EQ(f.integration_substeps, 2);
  EXPECT_EQ(flight_config(parse(kSixDof).nominal.scenario).dynamics_rate_hz, aircraft::FlightConfig{}.dynamics_rate_hz);
  EXPECT_EQ(f.truth_rate_hz, 100.0);
  EXPECT_EQ(f.params.xcg, 0.3);
  // AND a westerly (from 270°) is air moving east
  EXPECT_NEAR(f.wind.steady_n_mps.x(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(f.wind.steady_n_mps.y(), 10.0);
  EXPECT_EQ(f.wind.steady_n_mps.z(), 0.0);
  EXPECT_DOUBLE_EQ(sc.six_dof.wind_from_rad, 270.0 * units::kDeg_rad);
  EXPECT_EQ(f.wind.turbulence.level, aircraft::DrydenConfig::Level::moderate);
  EXPECT_EQ(f.wind.turbulence.spec, aircraft::DrydenConfig::Spec::mil_hdbk_1797);
  EXPECT_EQ(f.wind.ground_height_m, 120.0);
  // AND turbulence (the run's own stream) keeps every run's truth its own; still air shares it
  EXPECT_FALSE(trajectory_shared(c));
  EXPECT_FALSE(radar_truth_shared(c));
  EXPECT_TRUE(trajectory_shared(parse(kSixDof)));
  EXPECT_TRUE(radar_truth_shared(parse(kSixDof)));
  // AND the resolved description shows the new keys, and no kinematic legs
  const std::string d = describe(c);
  for (const char* key : {"truth = \"aircraft_6dof\"", "route = \"paper_route\"", "dynamics_rate_hz = 25",
                          "integration_substeps = 2", "xcg = 0.3", "[scenario.start]", "airspeed_mps = 200", "[[scenario.waypoints]]  # 5",
                          "[scenario.wind]", "speed_mps = 10", "from_rad = 4.71238898038469",
                          "turbulence = \"moderate\"", "turbulence_spec = \"mil_hdbk_1797\"",
                          "ground_height_m = 120", "steady_n_mps = [", "body truth trajectory shared by every run: no"}) {
    EXPECT_NE(d.find(key), std::string::npos) << key << "\n" << d;
  }
  EXPECT_EQ(d.find("[[scenario.legs]]"), std::string::npos) << d;
  EXPECT_EQ(d.find("\nspeed_mps = 200"), std::string::npos) << "the kinematic start's speed\n" << d;
}

TEST(CampaignSixDof, WindFromTheCompassPoints) {
  const auto close = [](const Vec3& a, const Vec3& b) { return (a - b).norm() < 1e-12; };
  EXPECT_TRUE(close(wind_from_direction_n(5.0, 0.0), Vec3(-5.0, 0.0, 0.0)));            // a northerly blows south
  EXPECT_TRUE(close(wind_from_direction_n(5.0, 90.0 * units::kDeg_rad), Vec3(0.0, -5.0, 0.0)));    // an easterly blows west
  EXPECT_TRUE(close(wind_from_direction_n(5.0, 180.0 * units::kDeg_rad), Vec3(5.0, 0.0, 0.0)));
  EXPECT_TRUE(close(wind_from_direction_n(5.0, 270.0 * units::kDeg_rad), Vec3(0.0, 5.0, 0.0)));
  EXPECT_TRUE(close(wind_from_direction_n(5.0, -90.0 * units::kDeg_rad), Vec3(0.0, 5.0, 0.0)));
}

TEST(CampaignSixDof, ExplicitWaypointsInFeetOrMetres) {
  const std::string text = kSixDof + R"(route = "waypoints"
start = { lat_deg = 37.0, lon_deg = 127.0, alt_ft = 10000.0, heading_deg = 90.0, airspeed_mps = 180.0, gamma_deg = 1.0 }
[[scenario.waypoints]]
lat_deg = 37.0
lon_deg = 127.1
alt_m = 3100.0
airspeed_mps = 190.0
[[scenario.waypoints]]
lat_deg = 37.05
lon_deg = 127.2
alt_ft = 11000.0
airspeed_mps = 200.0
)";
  const Campaign c = parse(text);
  const SixDofSpec& d = c.nominal.scenario.six_dof;
  EXPECT_FALSE(d.route_relative);
  const aircraft::FlightConfig f = flight_config(c.nominal.scenario);
  EXPECT_DOUBLE_EQ(f.start.pos.lat, 37.0 * units::kDeg_rad);
  EXPECT_DOUBLE_EQ(f.start.pos.lon, 127.0 * units::kDeg_rad);
  EXPECT_DOUBLE_EQ(f.start.pos.h, 3048.0);
  EXPECT_DOUBLE_EQ(f.start.course_rad, 90.0 * units::kDeg_rad);
  EXPECT_EQ(f.start.airspeed_mps, 180.0);
  EXPECT_DOUBLE_EQ(f.start.gamma_rad, 1.0 * units::kDeg_rad);
  ASSERT_EQ(f.route.size(), 2u);
  EXPECT_DOUBLE_EQ(f.route[0].pos.lon, 127.1 * units::kDeg_rad);
  EXPECT_EQ(f.route[0].pos.h, 3100.0);
  EXPECT_EQ(f.route[0].airspeed_mps, 190.0);
  EXPECT_DOUBLE_EQ(f.route[1].pos.lat, 37.05 * units::kDeg_rad);
  EXPECT_DOUBLE_EQ(f.route[1].pos.h, 11000.0 * 0.3048);
  EXPECT_EQ(f.route[1].airspeed_mps, 200.0);
  // A moved start leaves explicit waypoints where they are.
  const Campaign moved = parse(text, {"scenario.start.lat_deg=36.9"});
  EXPECT_EQ(flight_config(moved.nominal.scenario).route[0].pos.lat, f.route[0].pos.lat);
}

TEST(CampaignSixDof, APresetRouteMovesAndTurnsWithItsStart) {
  // GIVEN the paper route started at 45 N 7 E, 1000 m, on course east
  const std::string text = kSixDof + "start = { lat_deg = 45.0, lon_deg = 7.0, alt_m = 1000.0, heading_deg = 90.0 }\n";
  const aircraft::FlightConfig f = flight_config(parse(text).nominal.scenario);
  const aircraft::FlightConfig preset = aircraft::paper_route();
  // THEN each waypoint keeps its offset from the start, turned by 90°: north becomes east,
  // east becomes south (the curvilinear metres the preset was laid out in)
  const earth::Radii R = earth::radii(f.start.pos.lat), R0 = earth::radii(preset.start.pos.lat);
  for (std::size_t i = 0; i < f.route.size(); ++i) {
    const auto offset = [](const earth::Lla& from, const earth::Lla& to, const earth::Radii& r) {
      return Vec3((to.lat - from.lat) * (r.meridian + from.h),
                  (to.lon - from.lon) * (r.transverse + from.h) * std::cos(from.lat), from.h - to.h);
    };
    const Vec3 was = offset(preset.start.pos, preset.route[i].pos, R0);
    const Vec3 now = offset(f.start.pos, f.route[i].pos, R);
    EXPECT_NEAR(now.x(), -was.y(), 1e-6) << i;
    EXPECT_NEAR(now.y(), was.x(), 1e-6) << i;
    EXPECT_NEAR(now.z(), was.z(), 1e-9) << i;
  }
  // AND a dispersed start heading turns it the same way
  const Campaign c = parse(kSixDof + "[dispersions]\n\"scenario.start.heading_deg\" = { uniform = [0.0, 180.0] }\n");
  SampledValue east;
  east.target = "scenario.start.heading_deg";
  east.values = {90.0};
  const aircraft::FlightConfig g = flight_config(apply_sample(c, {east}).scenario);
  const aircraft::FlightConfig h = flight_config(parse(kSixDof + "start = { heading_deg = 90.0 }\n").nominal.scenario);
  for (std::size_t i = 0; i < g.route.size(); ++i) {
    EXPECT_EQ(g.route[i].pos.lat, h.route[i].pos.lat) << i;
    EXPECT_EQ(g.route[i].pos.lon, h.route[i].pos.lon) << i;
  }
}

TEST(CampaignSixDof, DispersionsOfTheAirAndTheAirframe) {
  const Campaign c = parse(kSixDof + R"([dispersions]
"scenario.wind.speed_mps" = { uniform = [0.0, 20.0] }
"scenario.wind.from_deg" = { uniform = [0.0, 360.0] }
"scenario.wind.turbulence" = { choice = ["off", "light", "severe"] }
"scenario.xcg" = { normal = { mean = 0.35, sigma = 0.01 } }
"scenario.start.airspeed_mps" = { uniform = [190.0, 210.0] }
)");
  EXPECT_FALSE(trajectory_shared(c));
  const auto v = [](const std::string& target, double x) {
    SampledValue s;
    s.target = target;
    s.values = {x};
    return s;
  };
  SampledValue severe;
  severe.target = "scenario.wind.turbulence";
  severe.label = "severe";
  const RunSetup r = apply_sample(c, {v("scenario.wind.speed_mps", 12.0), v("scenario.wind.from_deg", 180.0), severe,
                                      v("scenario.xcg", 0.33), v("scenario.start.airspeed_mps", 205.0)});
  const aircraft::FlightConfig f = flight_config(r.scenario);
  EXPECT_NEAR((f.wind.steady_n_mps - Vec3(12.0, 0.0, 0.0)).norm(), 0.0, 1e-12);  // from the south: blowing north
  EXPECT_EQ(f.wind.turbulence.level, aircraft::DrydenConfig::Level::severe);
  EXPECT_EQ(f.params.xcg, 0.33);
  EXPECT_EQ(f.start.airspeed_mps, 205.0);
  // A sampled value the flight cannot take is the run's failure, naming the target.
  const auto failing = [&](const SampledValue& bad, const std::string& fragment) {
    try {
      (void)apply_sample(c, {bad, v("scenario.wind.from_deg", 0.0), severe, v("scenario.xcg", 0.35),
                             v("scenario.start.airspeed_mps", 200.0)});
      ADD_FAILURE() << "no ConfigError for " << bad.target;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.field(), "scenario.wind.speed_mps") << e.what();
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  failing(v("scenario.wind.speed_mps", -1.0), "must be >= 0 m/s");
  failing(v("scenario.wind.speed_mps", 150.0), "slower than half the start airspeed");
}

// ---- the transfer-alignment manoeuvres (issue 18) ------------------------------------------

/// The legs of two kinematic configurations agree field by field.
void expect_same_legs(const aircraft::KinematicTrajectoryConfig& got, const aircraft::KinematicTrajectoryConfig& want) {
  ASSERT_EQ(got.legs.size(), want.legs.size());
  for (std::size_t i = 0; i < got.legs.size(); ++i) {
    const aircraft::Leg& a = got.legs[i];
    const aircraft::Leg& b = want.legs[i];
    EXPECT_EQ(a.heading, b.heading) << "leg " << i;
    EXPECT_EQ(a.duration_s, b.duration_s) << "leg " << i;
    EXPECT_EQ(a.heading_change_rad, b.heading_change_rad) << "leg " << i;
    EXPECT_EQ(a.bank_rad.value_or(-1.0), b.bank_rad.value_or(-1.0)) << "leg " << i;
    EXPECT_EQ(a.wing_rock_bank_rad, b.wing_rock_bank_rad) << "leg " << i;
    EXPECT_EQ(a.wing_rock_period_s, b.wing_rock_period_s) << "leg " << i;
  }
}

TEST(CampaignAlignment, EachManoeuvreIsAPresetRouteOfBothTruths) {
  using Route = ScenarioSpec::Route;
  struct Case {
    const char* name;
    Route route;
    aircraft::KinematicTrajectoryConfig (*legs)();
    aircraft::FlightConfig (*waypoints)();
  };
  const Case cases[] = {
      {"alignment_straight", Route::alignment_straight, aircraft::alignment_straight, aircraft::alignment_straight_route},
      {"alignment_wing_rock", Route::alignment_wing_rock, aircraft::alignment_wing_rock,
       aircraft::alignment_wing_rock_route},
      {"alignment_s_turns", Route::alignment_s_turns, aircraft::alignment_s_turns, aircraft::alignment_s_turns_route},
  };
  for (const Case& k : cases) {
    SCOPED_TRACE(k.name);
    // GIVEN the route for the kinematic truth
    const Campaign kin = parse(kHead + "[scenario]\nroute = \"" + k.name + "\"\n");
    const ScenarioSpec& sk = kin.nominal.scenario;
    // THEN it is the generator's preset, 300 s from the paper's start
    EXPECT_EQ(sk.route, k.route);
    expect_same_legs(sk.trajectory, k.legs());
    EXPECT_DOUBLE_EQ(sk.trajectory.start.pos.lat, 37.5665 * units::kDeg_rad);
    EXPECT_EQ(sk.trajectory.start.pos.h, 3048.0);
    EXPECT_DOUBLE_EQ(sk.duration_s, 300.0);
    const std::string dk = describe(kin);
    EXPECT_NE(dk.find("route = \"" + std::string(k.name) + "\""), std::string::npos) << dk;
    // AND for the 6-DOF truth it is the autopilot's route of the same name
    const Campaign six = parse(kSixDof + "route = \"" + k.name + "\"\nduration_s = 300\n");
    const ScenarioSpec& ss = six.nominal.scenario;
    EXPECT_EQ(ss.route, k.route);
    EXPECT_TRUE(ss.six_dof.route_relative);
    EXPECT_DOUBLE_EQ(ss.duration_s, 300.0);
    const aircraft::FlightConfig f = flight_config(ss);
    const aircraft::FlightConfig preset = k.waypoints();
    ASSERT_EQ(f.route.size(), preset.route.size());
    for (std::size_t i = 0; i < f.route.size(); ++i) {  // the start did not move: the preset bit for bit
      EXPECT_EQ(f.route[i].pos.lat, preset.route[i].pos.lat) << i;
      EXPECT_EQ(f.route[i].pos.lon, preset.route[i].pos.lon) << i;
      EXPECT_EQ(f.route[i].pos.h, preset.route[i].pos.h) << i;
    }
    EXPECT_EQ(f.autopilot.wing_rock.bank_rad, preset.autopilot.wing_rock.bank_rad);
    EXPECT_EQ(f.autopilot.wing_rock.period_s, preset.autopilot.wing_rock.period_s);
    EXPECT_EQ(f.autopilot.wing_rock.start_s, preset.autopilot.wing_rock.start_s);
    EXPECT_EQ(f.autopilot.wing_rock.end_s, preset.autopilot.wing_rock.end_s);
    const std::string ds = describe(six);
    EXPECT_NE(ds.find("route = \"" + std::string(k.name) + "\""), std::string::npos) << ds;
    EXPECT_EQ(ds.find("# bank_rad = ") != std::string::npos, k.route == Route::alignment_wing_rock) << ds;
  }
  // AND the 6-DOF preset's wing rock really is on, and the paper route's is off
  EXPECT_EQ(flight_config(parse(kSixDof + "route = \"alignment_wing_rock\"\n").nominal.scenario)
                .autopilot.wing_rock.bank_rad,
            20.0 * units::kDeg_rad);
  EXPECT_EQ(flight_config(parse(kSixDof).nominal.scenario).autopilot.wing_rock.bank_rad, 0.0);
  // AND a route of neither truth still lists both truths' routes
  const std::string bad = kHead + "[scenario]\nroute = \"wing_rock\"\n";
  expect_at(parse_error(bad), "test.toml", 6, column_of(bad, 6, "\"wing_rock\""), "scenario.route",
            "alignment_straight, alignment_wing_rock, alignment_s_turns");
}

TEST(CampaignAlignment, WingRockLegIsReadInSIAndDescribed) {
  const std::string text = kHead + R"([scenario]
route = "legs"
start = { lat_deg = 45.0, lon_deg = 7.0, alt_m = 1000.0, heading_deg = 0.0, speed_mps = 200.0 }
[[scenario.legs]]
duration_s = 10
[[scenario.legs]]
duration_s = 40
heading = "wing_rock"
wing_rock_bank_deg = -25.0
wing_rock_period_s = 8
)";
  const Campaign c = parse(text);
  const aircraft::KinematicTrajectoryConfig& tr = c.nominal.scenario.trajectory;
  ASSERT_EQ(tr.legs.size(), 2u);
  EXPECT_EQ(tr.legs[1].heading, aircraft::HeadingManeuver::wing_rock);
  EXPECT_DOUBLE_EQ(tr.legs[1].wing_rock_bank_rad, -25.0 * units::kDeg_rad);
  EXPECT_EQ(tr.legs[1].wing_rock_period_s, 8.0);
  EXPECT_EQ(tr.legs[0].wing_rock_bank_rad, 0.0);
  EXPECT_DOUBLE_EQ(c.nominal.scenario.duration_s, 50.0);
  const std::string d = describe(c);
  for (const char* key : {"heading = \"wing_rock\"", "wing_rock_bank_rad = -0.4363323129985824", "wing_rock_period_s = 8"}) {
    EXPECT_NE(d.find(key), std::string::npos) << key << "\n" << d;
  }
}

TEST(CampaignAlignment, WingRockKeysOfAnotherLegAndInfeasibleWingRocksAreRefusedAtTheirKey) {
  const std::string head = kHead + R"([scenario]
route = "legs"
start = { lat_deg = 45.0, lon_deg = 7.0, alt_m = 1000.0, heading_deg = 0.0, speed_mps = 200.0 }
[[scenario.legs]]
duration_s = 40
)";  // lines 5-9; the second leg starts at line 10
  // A wing rock key on a weave leg names the key, at its value
  const std::string on_weave = head + R"([[scenario.legs]]
duration_s = 40
heading = "weave"
weave_amplitude_deg = 5.0
weave_period_s = 20
wing_rock_bank_deg = 20.0
)";
  expect_at(parse_error(on_weave), "test.toml", 15, column_of(on_weave, 15, "20.0"), "scenario.legs[1].wing_rock_bank_deg",
            "is used by heading = \"wing_rock\" legs only");
  const std::string period_on_hold = head + "[[scenario.legs]]\nduration_s = 10\nwing_rock_period_s = 10\n";
  expect_at(parse_error(period_on_hold), "test.toml", 12, column_of(period_on_hold, 12, "10"),
            "scenario.legs[1].wing_rock_period_s", "is used by heading = \"wing_rock\" legs only");
  // ... and a weave key on a wing rock leg the weave's
  const std::string on_rock = head + R"([[scenario.legs]]
duration_s = 40
heading = "wing_rock"
wing_rock_bank_deg = 20.0
wing_rock_period_s = 10
weave_period_s = 20
)";
  expect_at(parse_error(on_rock), "test.toml", 15, column_of(on_rock, 15, "20"), "scenario.legs[1].weave_period_s",
            "is used by heading = \"weave\" legs only");
  // The model's rules, mapped to the file's keys: whole periods, and the bank limit
  const std::string partial = head + R"([[scenario.legs]]
duration_s = 45
heading = "wing_rock"
wing_rock_bank_deg = 20.0
wing_rock_period_s = 10
)";
  expect_at(parse_error(partial), "test.toml", 11, column_of(partial, 11, "45"), "scenario.legs[1].duration_s",
            "whole number (>= 1) of wing_rock_period_s");
  const std::string steep = head + R"([[scenario.legs]]
duration_s = 40
heading = "wing_rock"
wing_rock_bank_deg = 85.0
wing_rock_period_s = 10
)";
  expect_at(parse_error(steep), "test.toml", 13, column_of(steep, 13, "85.0"), "scenario.legs[1].wing_rock_bank_deg",
            "below max_bank_rad");
}

TEST(CampaignSixDof, KeysOfTheOtherTruthSourceAreErrors) {
  // Kinematic campaigns reject the 6-DOF keys...
  const std::string wind = kHead + "[scenario.wind]\nspeed_mps = 5.0\n";
  expect_at(parse_error(wind), "test.toml", 5, 1, "scenario.wind", "is used with truth = \"aircraft_6dof\" only");
  const std::string dyn = kHead + "[scenario]\ndynamics_rate_hz = 50\n";
  expect_at(parse_error(dyn), "test.toml", 6, column_of(dyn, 6, "50"), "scenario.dynamics_rate_hz",
            "is used with truth = \"aircraft_6dof\" only");
  const std::string xcg = kHead + "[scenario]\nxcg = 0.3\n";
  expect_at(parse_error(xcg), "test.toml", 6, column_of(xcg, 6, "0.3"), "scenario.xcg", "aircraft_6dof");
  const std::string wps = kHead + "[scenario]\n[[scenario.waypoints]]\nlat_deg = 1.0\n";
  expect_at(parse_error(wps), "test.toml", 6, 1, "scenario.waypoints", "the kinematic truth flies [[scenario.legs]]");
  const std::string route = kHead + "[scenario]\nroute = \"paper_route\"\n";
  expect_at(parse_error(route), "test.toml", 6, column_of(route, 6, "\"paper_route\""), "scenario.route",
            "\"paper_route\" is a route of truth = \"aircraft_6dof\"; truth = \"kinematic\" flies: paper_weave_north, "
            "closure_2g, legs");
  const std::string airspeed = kHead + "[scenario.start]\nairspeed_mps = 200.0\n";
  expect_at(parse_error(airspeed), "test.toml", 6, column_of(airspeed, 6, "200.0"), "scenario.start.airspeed_mps",
            "is used with truth = \"aircraft_6dof\" only");
  const std::string disp = kHead + "[dispersions]\n\"scenario.wind.speed_mps\" = { uniform = [0.0, 5.0] }\n";
  expect_at(parse_error(disp), "test.toml", 6, column_of(disp, 6, "{"), "dispersions.\"scenario.wind.speed_mps\"",
            "applies to truth = \"aircraft_6dof\" only (this campaign's scenario.truth is \"kinematic\")");
  // ...and 6-DOF campaigns the kinematic ones.
  const std::string legs = kSixDof + "[[scenario.legs]]\nduration_s = 10\n";
  expect_at(parse_error(legs), "test.toml", 7, 1, "scenario.legs", "is used with truth = \"kinematic\" only");
  const std::string weave = kSixDof + "route = \"paper_weave_north\"\n";
  expect_at(parse_error(weave), "test.toml", 7, column_of(weave, 7, "\"paper"), "scenario.route",
            "is a route of truth = \"kinematic\"; truth = \"aircraft_6dof\" flies: paper_route, waypoints");
  const std::string speed = kSixDof + "start = { speed_mps = 200.0 }\n";
  expect_at(parse_error(speed), "test.toml", 7, column_of(speed, 7, "200.0"), "scenario.start.speed_mps",
            "the 6-DOF start (truth = \"aircraft_6dof\") takes airspeed_mps");
  const std::string kdisp = kSixDof + "[dispersions]\n\"scenario.start.speed_mps\" = { uniform = [190.0, 210.0] }\n";
  expect_at(parse_error(kdisp), "test.toml", 8, column_of(kdisp, 8, "{"), "dispersions.\"scenario.start.speed_mps\"",
            "applies to truth = \"kinematic\" only");
}

TEST(CampaignSixDof, BadValuesAreReportedAtTheirKeys) {
  const auto at_value = [](const std::string& text, std::uint32_t line, const std::string& needle,
                           const std::string& key_path, const std::string& rule) {
    SCOPED_TRACE(key_path);
    expect_at(parse_error(text), "test.toml", line, column_of(text, line, needle), key_path, rule);
  };
  const std::string w = kSixDof + "[scenario.wind]\n";  // keys from line 8
  at_value(w + "turbulence = \"strong\"\n", 8, "\"strong\"", "scenario.wind.turbulence",
           "must be one of: off, light, moderate, severe");
  at_value(w + "turbulence_spec = \"dryden\"\n", 8, "\"dryden\"", "scenario.wind.turbulence_spec",
           "must be one of: mil_f_8785c, mil_hdbk_1797");
  at_value(w + "speed_mps = -1.0\n", 8, "-1.0", "scenario.wind.speed_mps", "must be >= 0");
  at_value(w + "from_deg = 400.0\n", 8, "400.0", "scenario.wind.from_deg", "must be in [-360, 360]");
  at_value(w + "speed_mps = 150.0\n", 8, "150.0", "scenario.wind.speed_mps",
           "must be finite and slower than half the start airspeed (got wind.steady_n_mps = 150 in SI)");
  at_value(w + "gust = 1.0\n", 8, "gust", "scenario.wind.gust", "unknown key (known here: speed_mps, from_deg, "
                                                                 "turbulence, turbulence_spec, ground_height_m)");
  at_value(kSixDof + "xcg = 1.5\n", 7, "1.5", "scenario.xcg", "must be in [0, 1]");
  // 40 Hz steps (25 ms) are not a whole number of 100 Hz truth periods (10 ms)
  at_value(kSixDof + "dynamics_rate_hz = 40\n", 7, "40", "scenario.dynamics_rate_hz",
           "must divide truth_rate_hz = 100 Hz (the truth samples are the dense output of whole dynamics steps)");
  at_value(kSixDof + "dynamics_rate_hz = 200\n", 7, "200", "scenario.dynamics_rate_hz", "must divide truth_rate_hz");
  at_value(kSixDof + "dynamics_rate_hz = 5\ntruth_rate_hz = 10\n", 7, "5", "scenario.dynamics_rate_hz",
           "must be in [10, 1000] Hz");
  at_value(kSixDof + "duration_s = 10.01\n", 7, "10.01", "scenario.duration_s",
           "must be a whole number of dynamics steps (0.04 s at 25 Hz)");
  // 3 RK4 steps do not divide the 4 truth samples of a 25 Hz step at 100 Hz
  at_value(kSixDof + "integration_substeps = 3\n", 7, "3", "scenario.integration_substeps",
           "must be in [1, 16] and divide truth_rate_hz / dynamics_rate_hz");
  at_value(kSixDof + "integration_substeps = 32\n", 7, "32", "scenario.integration_substeps", "must be in [1, 16]");
  at_value(kSixDof + "integration_substeps = 2.0\n", 7, "2.0", "scenario.integration_substeps", "must be an integer");
  // The start must trim: 40 m/s is below what the F-16 can hold at 10,000 ft (at 60 m/s it
  // still trims, at 27° angle of attack).
  at_value(kSixDof + "start = { airspeed_mps = 40.0 }\n", 7, "40.0", "scenario.start.airspeed_mps",
           "the F-16 cannot be trimmed at this start");
}

TEST(CampaignSixDof, BadWaypointsAreReportedAtTheirKeys) {
  const std::string head = kSixDof + "route = \"waypoints\"\n";  // line 7
  const std::string start =
      "start = { lat_deg = 37.0, lon_deg = 127.0, alt_m = 3000.0, heading_deg = 0.0, airspeed_mps = 200.0 }\n";
  const std::string wp = "[[scenario.waypoints]]\nlat_deg = 37.1\nlon_deg = 127.0\nalt_m = 3000.0\n";  // lines 9-12
  // No start, no waypoints
  expect_at(parse_error(head), "test.toml", 5, 1, "scenario.start", "is required with route = \"waypoints\"");
  expect_at(parse_error(head + start), "test.toml", 5, 1, "scenario.waypoints", "is required with route = \"waypoints\"");
  const std::string no_speed = head + start.substr(0, start.find(", airspeed")) + " }\n" + wp + "airspeed_mps = 200.0\n";
  expect_at(parse_error(no_speed), "test.toml", 8, column_of(no_speed, 8, "{"), "scenario.start.airspeed_mps",
            "required key is missing");
  // A waypoint without its airspeed, with two altitudes, or too slow for the model
  const CampaignError missing = parse_error(head + start + wp);
  EXPECT_EQ(missing.key_path(), "scenario.waypoints[0].airspeed_mps") << missing.what();
  EXPECT_NE(missing.rule().find("required key is missing"), std::string::npos) << missing.what();
  EXPECT_EQ(missing.line(), 9u) << missing.what();
  const std::string both = head + start + wp + "alt_ft = 9000.0\nairspeed_mps = 200.0\n";
  expect_at(parse_error(both), "test.toml", 12, column_of(both, 12, "3000.0"), "scenario.waypoints[0].alt_m",
            "give the altitude once: alt_ft or alt_m, not both");
  const std::string slow = head + start + wp + "airspeed_mps = 40.0\n";
  expect_at(parse_error(slow), "test.toml", 13, column_of(slow, 13, "40.0"), "scenario.waypoints[0].airspeed_mps",
            "must be in (50, 1000] m/s (got 40)");
  const std::string high =
      head + start + "[[scenario.waypoints]]\nlat_deg = 37.1\nlon_deg = 127.0\nalt_m = 20000.0\nairspeed_mps = 200.0\n";
  expect_at(parse_error(high), "test.toml", 12, column_of(high, 12, "20000.0"), "scenario.waypoints[0].alt_m",
            "must be in [-500, 15240] m");
  // Explicit waypoints with the preset route, and an override naming its --set
  const std::string preset = kSixDof + wp + "airspeed_mps = 200.0\n";
  expect_at(parse_error(preset), "test.toml", 7, 1, "scenario.waypoints", "is used with route = \"waypoints\" only");
  expect_at(parse_error(kSixDof, {"scenario.wind.turbulence=gusty"}), "--set[0]", 1, 26, "scenario.wind.turbulence",
            "must be one of: off, light, moderate, severe");
  EXPECT_EQ(parse(kSixDof, {"scenario.wind.turbulence=severe"}).nominal.scenario.six_dof.flight.wind.turbulence.level,
            aircraft::DrydenConfig::Level::severe);
}

// ---- the estimator and its sigma points ---------------------------------------------------------

TEST(CampaignFilters, EstimatorTypeAndSigmaPointsAreRead) {
  // GIVEN the radar filter unscented with its own spread, the EGI's left extended
  const Campaign c = parse(kHead + "[filters.radar]\ntype = \"ukf\"\nukf_alpha = 0.5\nukf_beta = 2.0\nukf_kappa = 1.0\n");
  // THEN each filter carries its type and parameters
  EXPECT_EQ(c.nominal.radar_filter.type, nav::EstimatorType::ukf);
  EXPECT_EQ(c.nominal.radar_filter.unscented.alpha, 0.5);
  EXPECT_EQ(c.nominal.radar_filter.unscented.kappa, 1.0);
  EXPECT_EQ(c.nominal.egi_filter.type, nav::EstimatorType::ekf);
  // AND the type is a dispersion target of its own (a choice compares the estimators in one campaign)
  const TargetInfo* t = find_target("filters.radar.type");
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->kind, TargetKind::preset);
  EXPECT_EQ(t->options, (std::vector<std::string>{"ekf", "ukf"}));
}

TEST(CampaignFilters, InvalidSigmaPointParametersNameTheKeyAndTheRule) {
  const std::string alpha = kHead + "[filters.radar]\nukf_alpha = 0.0\n";
  expect_at(parse_error(alpha), "test.toml", 6, column_of(alpha, 6, "0.0"), "filters.radar.ukf_alpha", "(0, 1]");
  const std::string beta = kHead + "[filters.egi]\nukf_beta = -1.0\n";
  expect_at(parse_error(beta), "test.toml", 6, column_of(beta, 6, "-1.0"), "filters.egi.ukf_beta", ">= 0");
  const std::string kappa = kHead + "[filters.radar]\nukf_kappa = -21.0\n";
  expect_at(parse_error(kappa), "test.toml", 6, column_of(kappa, 6, "-21.0"), "filters.radar.ukf_kappa", "> -21");
  const std::string type = kHead + "[filters.radar]\ntype = \"pf\"\n";
  expect_at(parse_error(type), "test.toml", 6, column_of(type, 6, "\"pf\""), "filters.radar.type", "ekf");
}

}  // namespace
}  // namespace navmc::engine

namespace navmc::engine {
namespace {

TEST(CampaignGroups, EachKindOfTargetGroupsAsItsDistributionSays) {
  // GIVEN a campaign grouped by a choice, a normal (4 equal-probability bins), a vector's
  // component and a uniform epoch
  const Campaign c = parse(kHead +
                           "[analysis]\ngroup_by = [\"sensors.radar_imu.grade\", \"filters.radar.r_inflation\", "
                           "\"truth.sensors.radar_imu.lever_arm_m[1]\", \"scenario.epoch\"]\n"
                           "[dispersions]\n"
                           "\"sensors.radar_imu.grade\" = { choice = [\"tactical_mems\", \"consumer\", \"navigation\"] }\n"
                           "\"filters.radar.r_inflation\" = { normal = { mean = 2.0, sigma = 0.5 } }\n"
                           "\"truth.sensors.radar_imu.lever_arm_m\" = { uniform = { lo = [6.0, -0.1, 0.3], hi = [6.4, 0.1, 0.5] } }\n"
                           "\"scenario.epoch\" = { uniform_time = [2021-02-23T00:00:00Z, 2021-02-24T00:00:00Z] }\n");
  const std::vector<Grouping> g = make_groupings(c);
  ASSERT_EQ(g.size(), 4u);
  // THEN the choice has one group per option, in option order
  EXPECT_EQ(g[0].method, Grouping::Method::choice);
  EXPECT_EQ(g[0].labels, (std::vector<std::string>{"tactical_mems", "consumer", "navigation"}));
  // AND the normal's bins are split at its quartiles, mean ± 0.6745 σ
  ASSERT_EQ(g[1].edges.size(), 3u);
  EXPECT_NEAR(g[1].edges[0], 2.0 - 0.5 * 0.6744897501960817, 1e-12);
  EXPECT_NEAR(g[1].edges[1], 2.0, 1e-12);
  EXPECT_NEAR(g[1].edges[2], 2.0 + 0.5 * 0.6744897501960817, 1e-12);
  EXPECT_EQ(g[1].labels.front(), "[-inf, 1.66276)");
  // AND the vector's component 1 is binned on [−0.1, 0.1] at −0.05, 0, 0.05
  EXPECT_EQ(g[2].component, 1);
  EXPECT_NEAR(g[2].edges[0], -0.05, 1e-15);
  EXPECT_EQ(g[2].labels[3], "[0.05, inf) m");
  // AND the epoch in 6-hour bins, labelled in UTC
  EXPECT_TRUE(g[3].time);
  EXPECT_EQ(g[3].labels[1], "[2021-02-23T06:00:00Z, 2021-02-23T12:00:00Z)");
  // AND every run of the sampler falls in the group its value says
  const DispersionSampler sampler = make_sampler(c);
  for (std::uint64_t r = 0; r < c.runs; ++r) {
    const auto s = sampler.sample(r);
    EXPECT_EQ(g[0].group_of(s, r, 1), static_cast<std::size_t>(s[0].values[0]));
    const std::size_t k = g[1].group_of(s, r, 1);
    if (k > 0) {
      EXPECT_GE(s[1].values[0], g[1].edges[k - 1]);
    }
    if (k < 3) {
      EXPECT_LT(s[1].values[0], g[1].edges[k]);
    }
  }
}

TEST(CampaignGroups, GridCampaignsGroupByCellAndBadEntriesAreRefusedAtTheKey) {
  const Campaign grid = parse(
      "[campaign]\nname = \"t\"\nruns = 12\nseed = 1\nsampling = \"grid\"\ngrid_repeats = 2\n"
      "[dispersions]\n\"filters.radar.process_noise_scale\" = { grid = [0.5, 1.0, 2.0] }\n"
      "\"filters.radar.r_inflation\" = { grid = [1.0, 4.0] }\n");
  const std::vector<Grouping> g = make_groupings(grid);
  ASSERT_EQ(g.size(), 1u);
  EXPECT_EQ(g[0].name, "cell");
  ASSERT_EQ(g[0].size(), 6u);
  EXPECT_EQ(g[0].labels[4], "process_noise_scale = 1, r_inflation = 4");
  EXPECT_EQ(g[0].group_of({}, 9, 2), 4u);  // runs 8 and 9 fly combination 4
  const std::string disp = "[dispersions]\n\"truth.sensors.radar_imu.lever_arm_m\" = { normal = { mean = [6.2, 0.0, 0.4], sigma = 0.01 } }\n";
  expect_at(parse_error(kHead + "[analysis]\ngroup_by = [\"sensors.radar_imu.grade\"]\n" + disp), "test.toml", 6, 12,
            "analysis.group_by", "is not a dispersed target of this campaign");
  expect_at(parse_error(kHead + "[analysis]\ngroup_by = [\"truth.sensors.radar_imu.lever_arm_m\"]\n" + disp), "test.toml",
            6, 12, "analysis.group_by", "group by one, e.g. \"truth.sensors.radar_imu.lever_arm_m[0]\"");
  expect_at(parse_error(kHead + "[analysis]\ngroup_by = [\"cell\"]\n" + disp), "test.toml", 6, 12, "analysis.group_by",
            "the campaign's sampling must be \"grid\"");
  expect_at(parse_error(kHead + "[analysis]\ngroup_bins = 1\n"), "test.toml", 6, 14, "analysis.group_bins",
            "must be in [2, 100]");
}

// [[scenario.outages]]: read, described, dispersed per element, and every rule at its key.
const std::string kOutage = kHead + R"([[scenario.outages]]
aiding = "egi"
start_s = 50.0
duration_s = 20.0
)";

TEST(CampaignOutages, ReadDescribedAndDispersible) {
  const Campaign c = parse(kOutage);
  ASSERT_EQ(c.nominal.scenario.outages.size(), 1u);
  const AidingOutage& o = c.nominal.scenario.outages[0];
  EXPECT_EQ(o.aiding, AidingOutage::Aiding::egi);
  EXPECT_DOUBLE_EQ(o.start_s, 50.0);
  EXPECT_DOUBLE_EQ(o.duration_s, 20.0);
  EXPECT_NE(describe(c).find("[[scenario.outages]]  # 0"), std::string::npos);

  const TargetInfo* t = find_target("scenario.outages[0].duration_s");
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->target, "scenario.outages[i].duration_s");
  EXPECT_EQ(t->units, "s");
  EXPECT_FALSE(t->changes_trajectory);
  EXPECT_EQ(find_target("truth.scenario.outages[0].start_s"), nullptr);  // a world key takes no prefix
  EXPECT_EQ(find_target("scenario.outages[x].start_s"), nullptr);

  const Campaign d = parse(kOutage + "[dispersions]\n\"scenario.outages[0].start_s\" = { uniform = [10.0, 60.0] }\n");
  const DispersionSampler sampler = make_sampler(d);
  for (std::uint64_t run = 0; run < 5; ++run) {
    const std::vector<SampledValue> v = sampler.sample(run);
    const RunSetup s = apply_sample(d, v);
    EXPECT_DOUBLE_EQ(s.scenario.outages[0].start_s, v[0].values[0]);
    EXPECT_DOUBLE_EQ(s.scenario.outages[0].duration_s, 20.0);
  }
  // A sampled start that pushes the outage past the flight's end fails that run, naming the rule.
  const Campaign late = parse(kOutage + "[dispersions]\n\"scenario.outages[0].start_s\" = { fixed = 90.0 }\n");
  try {
    (void)apply_sample(late, make_sampler(late).sample(0));
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("the outage must end within the flight"), std::string::npos) << e.what();
  }
}

TEST(CampaignOutages, ErrorsNameTheElementKey) {
  const std::string gnss = kHead + "[[scenario.outages]]\naiding = \"gnss\"\nstart_s = 1.0\nduration_s = 2.0\n";
  expect_at(parse_error(gnss), "test.toml", 6, column_of(gnss, 6, "\"gnss\""), "scenario.outages[0].aiding",
            "needs sensors.egi.mode");
  const std::string late = kHead + "[[scenario.outages]]\naiding = \"egi\"\nstart_s = 90.0\nduration_s = 20.0\n";
  expect_at(parse_error(late), "test.toml", 8, column_of(late, 8, "20.0"), "scenario.outages[0].duration_s",
            "start_s + duration_s = 110 s > scenario.duration_s = 100 s");
  const std::string negative = kHead + "[[scenario.outages]]\naiding = \"egi\"\nstart_s = -1.0\nduration_s = 2.0\n";
  expect_at(parse_error(negative), "test.toml", 7, column_of(negative, 7, "-1.0"), "scenario.outages[0].start_s",
            "must be >= 0");
  const std::string zero = kHead + "[[scenario.outages]]\naiding = \"egi\"\nstart_s = 1.0\nduration_s = 0.0\n";
  expect_at(parse_error(zero), "test.toml", 8, column_of(zero, 8, "0.0"), "scenario.outages[0].duration_s",
            "must be > 0");
  const std::string kind = kHead + "[[scenario.outages]]\naiding = \"radar\"\nstart_s = 1.0\nduration_s = 2.0\n";
  expect_at(parse_error(kind), "test.toml", 6, column_of(kind, 6, "\"radar\""), "scenario.outages[0].aiding",
            "must be one of: egi, gnss");
  const std::string missing = kHead + "[[scenario.outages]]\naiding = \"egi\"\nstart_s = 1.0\n";
  EXPECT_NE(std::string(parse_error(missing).what()).find("scenario.outages[0].duration_s"), std::string::npos);
  const std::string index = kOutage + "[dispersions]\n\"scenario.outages[1].start_s\" = { uniform = [0.0, 1.0] }\n";
  expect_at(parse_error(index), "test.toml", 10, column_of(index, 10, "{"), "dispersions.\"scenario.outages[1].start_s\"",
            "names element 1 of scenario.outages, which has 1 element(s)");
}

}  // namespace
}  // namespace navmc::engine
