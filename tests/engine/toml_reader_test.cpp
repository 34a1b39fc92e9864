/// @file toml_reader_test.cpp
/// The strict campaign-file reader: every type with and without defaults, and every kind of
/// user mistake (misspelt key, wrong type, wrong length, out of range, missing, bad syntax)
/// reported at the right file, line, column and key path.

#include "engine/toml_reader.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <string>

namespace navmc::engine {
namespace {

namespace fs = std::filesystem;

/// Writes campaign files into a fresh directory under the system temp dir, removed after.
class TomlReaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::random_device rd;
    dir_ = fs::temp_directory_path() /
           ("navmc_toml_reader_" + std::to_string(rd()) + "_" + std::to_string(rd()));
    ASSERT_TRUE(fs::create_directory(dir_));
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }
  fs::path dir_;
};

/// Runs `f`, which must throw a CampaignError, and returns it.
CampaignError expect_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const CampaignError& e) {
    return e;
  }
  ADD_FAILURE() << "no CampaignError thrown";
  return CampaignError("", 0, 0, "", "");
}

TEST_F(TomlReaderTest, ReadsEveryTypeWithAndWithoutDefaults) {
  const fs::path file = write("ok.toml", R"(
[scenario]
duration_s = 100.0
truth_rate_hz = 100
truth = "aircraft_6dof"
closed_loop = true
start = { lat_deg = 37.5665, alt_ft = 10000 }

[sensors.radar_imu]
grade = "tactical_mems"
lever_arm_m = [6.2, 0, 0.4]
weights = [0.7, 0.3]
)");
  const toml::table root = parse_toml_file(file);
  TableReader r(root);
  EXPECT_EQ(r.file(), file.string());

  TableReader scenario = r.table("scenario", Presence::required);
  EXPECT_EQ(scenario.path(), "scenario");
  EXPECT_DOUBLE_EQ(scenario.number("duration_s", Range::positive()), 100.0);
  EXPECT_DOUBLE_EQ(scenario.number("truth_rate_hz"), 100.0);  // an integer read as a double
  EXPECT_EQ(scenario.integer("truth_rate_hz", Range::positive()), 100);
  EXPECT_EQ(scenario.string("truth"), "aircraft_6dof");
  EXPECT_EQ(scenario.choice("truth", {"kinematic", "aircraft_6dof"}), "aircraft_6dof");
  EXPECT_TRUE(scenario.boolean("closed_loop"));
  EXPECT_TRUE(scenario.has("start"));
  EXPECT_FALSE(scenario.has("route"));

  TableReader start = scenario.table("start");  // an inline table
  EXPECT_EQ(start.path(), "scenario.start");
  EXPECT_DOUBLE_EQ(start.number("lat_deg", Range::in_range(-90.0, 90.0)), 37.5665);
  EXPECT_DOUBLE_EQ(start.number("alt_ft"), 10000.0);
  EXPECT_DOUBLE_EQ(start.number("heading_deg", 0.0), 0.0);

  // Defaults for absent keys of every type.
  EXPECT_DOUBLE_EQ(scenario.number("dt_s", 0.01), 0.01);
  EXPECT_EQ(scenario.integer("seed", 7), 7);
  EXPECT_FALSE(scenario.boolean("verbose", false));
  EXPECT_EQ(scenario.string("route", "paper_weave_north"), "paper_weave_north");
  EXPECT_EQ(scenario.choice("sampling", {"monte_carlo", "grid"}, "monte_carlo"), "monte_carlo");
  EXPECT_EQ(scenario.vec3("wind_mps", {1.0, 2.0, 3.0}), (std::array<double, 3>{1.0, 2.0, 3.0}));
  EXPECT_EQ(scenario.numbers("times_s", {5.0}), std::vector<double>{5.0});
  EXPECT_FALSE(scenario.table("wind").has("speed_mps"));  // a missing optional table is empty

  TableReader imu = r.table("sensors").table("radar_imu");
  EXPECT_EQ(imu.path(), "sensors.radar_imu");
  EXPECT_EQ(imu.string("grade"), "tactical_mems");
  EXPECT_EQ(imu.vec3("lever_arm_m"), (std::array<double, 3>{6.2, 0.0, 0.4}));
  EXPECT_EQ(imu.numbers("weights", Range::in_range(0.0, 1.0)), (std::vector<double>{0.7, 0.3}));

  EXPECT_NO_THROW(r.finish());
}

TEST_F(TomlReaderTest, MisspeltKeyIsReportedAtItsPositionWithTheKnownKeys) {
  const fs::path file = write("misspelt.toml", R"([campaign]
runs = 10

[scenario]
duraton_s = 100.0
)");
  const toml::table root = parse_toml_file(file);
  TableReader r(root);
  EXPECT_EQ(r.table("campaign").integer("runs"), 10);
  TableReader scenario = r.table("scenario");
  EXPECT_DOUBLE_EQ(scenario.number("duration_s", 60.0), 60.0);  // the misspelling is unread
  scenario.string("truth", "kinematic");

  const CampaignError e = expect_error([&] { r.finish(); });
  EXPECT_EQ(e.file(), file.string());
  EXPECT_EQ(e.line(), 5u);
  EXPECT_EQ(e.column(), 1u);
  EXPECT_EQ(e.key_path(), "scenario.duraton_s");
  EXPECT_EQ(e.rule(), "unknown key (did you mean duration_s?)");
  EXPECT_EQ(std::string(e.what()),
            file.string() + ":5:1: scenario.duraton_s: unknown key (did you mean duration_s?)");
}

TEST(ClosestNames, OneSlipInAKeyIsAMisspelling) {
  const std::vector<std::string> known{"duration_s", "truth", "truth_rate_hz", "route"};
  // GIVEN one insertion, deletion, substitution or adjacent transposition
  // THEN the key it came from is the only suggestion
  for (const char* typo : {"duraton_s", "durations_s", "duratiom_s", "durtaion_s", "Duration_s"}) {
    EXPECT_EQ(closest_names(typo, known), std::vector<std::string>{"duration_s"}) << typo;
  }
  EXPECT_EQ(did_you_mean("truht", known), "did you mean truth?");
  // A word far from every key (more than a third of its length away) has no suggestion.
  EXPECT_TRUE(closest_names("gust", known).empty());
  EXPECT_TRUE(closest_names("wind_speed", known).empty());
  EXPECT_EQ(did_you_mean("gust", known), "");
  // An exact key is no suggestion of itself.
  EXPECT_TRUE(closest_names("route", {"route"}).empty());
}

TEST(ClosestNames, TiesGiveTwoInKnownOrderAndLongTargetsAllowMoreSlips) {
  // "rate" is one edit from both "rte" and "ratee": both, in the order known, at most two.
  EXPECT_EQ(closest_names("rate", {"x", "ratee", "rte", "rat"}), (std::vector<std::string>{"ratee", "rte"}));
  EXPECT_EQ(did_you_mean("rate", {"ratee", "rte"}), "did you mean ratee or rte?");
  EXPECT_EQ(closest_names("rate", {"ratee", "rte", "rat"}, 1), std::vector<std::string>{"ratee"});
  // The closer one wins over a farther one listed first.
  EXPECT_EQ(closest_names("lever_arm", {"lever_arm_xyz", "lever_arm_m"}), std::vector<std::string>{"lever_arm_m"});
  // A dotted dispersion target of 27 characters tolerates 5 edits (the cap), not 6.
  const std::string target = "sensors.radar_imu.lever_arm";
  EXPECT_EQ(closest_names(target, {"sensors.radar_imu.lever_arm_m"}).size(), 1u);
  EXPECT_EQ(closest_names(target, {"sensors.radar_imu.lever_arm_abcd"}).size(), 1u);
  EXPECT_TRUE(closest_names(target, {"sensors.radar_imu.lever_arm_abcde"}).empty());
}

TEST_F(TomlReaderTest, UnknownSectionAndFirstUnknownInFileOrder) {
  const toml::table root = parse_toml_string(R"([scenario]
duration_s = 1.0
zeta = 1
alpha = 2

[recrod]
timeseries_rate_hz = 1
)", "sections.toml");
  TableReader r(root);
  r.table("scenario").number("duration_s");
  r.table("record");
  // `zeta` (line 3) comes before `alpha` (line 4) and `recrod` (line 6) in the file,
  // although the table stores keys sorted.
  const CampaignError e = expect_error([&] { r.finish(); });
  EXPECT_EQ(e.key_path(), "scenario.zeta");
  EXPECT_EQ(e.line(), 3u);

  TableReader r2(root);
  TableReader s2 = r2.table("scenario");
  for (const std::string& k : s2.keys()) s2.number(k);
  EXPECT_EQ(s2.keys(), (std::vector<std::string>{"duration_s", "zeta", "alpha"}));
  const CampaignError e2 = expect_error([&] { r2.finish(); });
  EXPECT_EQ(e2.key_path(), "recrod");
  EXPECT_EQ(e2.line(), 6u);
  EXPECT_NE(e2.rule().find("unknown key (known here: scenario)"), std::string::npos);
}

TEST_F(TomlReaderTest, WrongTypeIsReportedAtTheValue) {
  const fs::path file = write("type.toml", "[scenario]\nduration_s = \"100\"\n");
  const toml::table root = parse_toml_file(file);
  TableReader scenario = TableReader(root).table("scenario");
  const CampaignError e = expect_error([&] { scenario.number("duration_s", 1.0); });
  EXPECT_EQ(e.line(), 2u);
  EXPECT_EQ(e.column(), 14u);
  EXPECT_EQ(e.key_path(), "scenario.duration_s");
  EXPECT_EQ(e.rule(), "must be a number (got string)");

  EXPECT_EQ(expect_error([&] { scenario.integer("duration_s"); }).rule(),
            "must be an integer (got string)");
  EXPECT_EQ(expect_error([&] { scenario.boolean("duration_s"); }).rule(),
            "must be a boolean (got string)");
  EXPECT_EQ(expect_error([&] { scenario.table("duration_s"); }).rule(),
            "must be a table (got string)");
}

TEST_F(TomlReaderTest, Vec3OfTwoElementsAndABadElement) {
  const fs::path file = write("vec.toml", R"([sensors.radar_imu]
lever_arm_m = [6.2, 0.0]
mount_deg = [0.0, 1.0, "x"]
rate_hz = 100.0
)");
  const toml::table root = parse_toml_file(file);
  TableReader imu = TableReader(root).table("sensors").table("radar_imu");

  const CampaignError e = expect_error([&] { imu.vec3("lever_arm_m"); });
  EXPECT_EQ(e.line(), 2u);
  EXPECT_EQ(e.column(), 15u);
  EXPECT_EQ(e.key_path(), "sensors.radar_imu.lever_arm_m");
  EXPECT_EQ(e.rule(), "must be an array of 3 numbers (got 2 elements)");

  const CampaignError bad = expect_error([&] { imu.vec3("mount_deg"); });
  EXPECT_EQ(bad.line(), 3u);
  EXPECT_EQ(bad.column(), 24u);
  EXPECT_EQ(bad.key_path(), "sensors.radar_imu.mount_deg[2]");
  EXPECT_EQ(bad.rule(), "must be a number (got string)");

  EXPECT_EQ(expect_error([&] { imu.vec3("rate_hz"); }).rule(),
            "must be an array of 3 numbers (got floating-point)");
}

TEST_F(TomlReaderTest, ValueOutOfRange) {
  const fs::path file = write("range.toml", R"([sensors.egi]
rate_hz = -5
sigma_pos_m = [1.2, -1.2, 1.9]
fraction = 1.5
)");
  const toml::table root = parse_toml_file(file);
  TableReader egi = TableReader(root).table("sensors").table("egi");

  const CampaignError e = expect_error([&] { egi.integer("rate_hz", Range::positive()); });
  EXPECT_EQ(e.line(), 2u);
  EXPECT_EQ(e.column(), 11u);
  EXPECT_EQ(e.key_path(), "sensors.egi.rate_hz");
  EXPECT_EQ(e.rule(), "must be > 0 (got -5)");

  const CampaignError v = expect_error([&] { egi.vec3("sigma_pos_m", Range::non_negative()); });
  EXPECT_EQ(v.line(), 3u);
  EXPECT_EQ(v.column(), 21u);
  EXPECT_EQ(v.key_path(), "sensors.egi.sigma_pos_m[1]");
  EXPECT_EQ(v.rule(), "must be >= 0 (got -1.2)");

  EXPECT_EQ(expect_error([&] { egi.number("fraction", Range::in_range(0.0, 1.0)); }).rule(),
            "must be in [0, 1] (got 1.5)");
}

TEST_F(TomlReaderTest, MissingRequiredKeyIsReportedAtTheEnclosingTable) {
  const fs::path file = write("missing.toml", R"([campaign]
runs = 10

[sensors.egi]
rate_hz = 50
)");
  const toml::table root = parse_toml_file(file);
  TableReader r(root);
  TableReader egi = r.table("sensors").table("egi");

  const CampaignError e = expect_error([&] { egi.choice("mode", {"statistical"}); });
  EXPECT_EQ(e.line(), 4u);
  EXPECT_EQ(e.column(), 1u);
  EXPECT_EQ(e.key_path(), "sensors.egi.mode");
  EXPECT_EQ(e.rule(), "required key is missing");

  const CampaignError t = expect_error([&] { r.table("scenario", Presence::required); });
  EXPECT_EQ(t.key_path(), "scenario");
  EXPECT_EQ(t.rule(), "required key is missing");
}

TEST_F(TomlReaderTest, ChoiceOutsideTheAllowedSet) {
  const toml::table root = parse_toml_string("sampling = \"latin\"\n", "choice.toml");
  TableReader r(root);
  const CampaignError e =
      expect_error([&] { r.choice("sampling", {"monte_carlo", "latin_hypercube", "grid"}); });
  EXPECT_EQ(e.file(), "choice.toml");
  EXPECT_EQ(e.line(), 1u);
  EXPECT_EQ(e.column(), 12u);
  EXPECT_EQ(e.key_path(), "sampling");
  EXPECT_EQ(e.rule(), "must be one of: monte_carlo, latin_hypercube, grid (got \"latin\")");
}

TEST_F(TomlReaderTest, ArrayOfTablesAndQuotedKeys) {
  const toml::table root = parse_toml_string(R"([[scenario.waypoints]]
lat_deg = 37.0
[[scenario.waypoints]]
lat_deg = 38.0
lon_deg = 127.0

[dispersions]
"sensors.radar_imu.grade" = { choice = ["a", "b"] }
)", "tables.toml");
  TableReader r(root);
  TableReader scenario = r.table("scenario");
  std::vector<TableReader> wps = scenario.tables("waypoints");
  ASSERT_EQ(wps.size(), 2u);
  EXPECT_EQ(wps[1].path(), "scenario.waypoints[1]");
  EXPECT_DOUBLE_EQ(wps[0].number("lat_deg"), 37.0);
  EXPECT_DOUBLE_EQ(wps[1].number("lat_deg"), 38.0);

  TableReader dispersions = r.table("dispersions");
  ASSERT_EQ(dispersions.keys(), std::vector<std::string>{"sensors.radar_imu.grade"});
  TableReader d = dispersions.table("sensors.radar_imu.grade");
  EXPECT_EQ(d.path(), "dispersions.\"sensors.radar_imu.grade\"");
  d.numbers("weights", std::vector<double>{});

  const CampaignError e = expect_error([&] { r.finish(); });  // choice unread, lon_deg unread
  EXPECT_EQ(e.key_path(), "scenario.waypoints[1].lon_deg");
  EXPECT_EQ(e.line(), 5u);
  EXPECT_EQ(e.rule(), "unknown key (did you mean lat_deg?)");

  const CampaignError c = expect_error([&] { d.fail("choice", "must name known grades"); });
  EXPECT_EQ(c.key_path(), "dispersions.\"sensors.radar_imu.grade\".choice");
  EXPECT_EQ(c.line(), 8u);
}

TEST_F(TomlReaderTest, MalformedTomlReportsTheParserPosition) {
  const fs::path file = write("bad.toml", "[scenario]\nduration_s = 100.0\nrate_hz = [1, 2\n");
  const CampaignError e = expect_error([&] { parse_toml_file(file); });
  EXPECT_EQ(e.file(), file.string());
  EXPECT_EQ(e.line(), 3u);
  EXPECT_GT(e.column(), 0u);
  EXPECT_FALSE(e.rule().empty());
  EXPECT_TRUE(e.key_path().empty());

  const CampaignError dup = expect_error([&] { parse_toml_string("a = 1\na = 2\n", "dup.toml"); });
  EXPECT_EQ(dup.file(), "dup.toml");
  EXPECT_EQ(dup.line(), 2u);
  EXPECT_FALSE(dup.rule().empty());

  const CampaignError missing = expect_error([&] { parse_toml_file(dir_ / "no_such.toml"); });
  EXPECT_FALSE(missing.rule().empty());
}

}  // namespace
}  // namespace navmc::engine
