// GPS time, the IS-GPS-200 orbit and clock, broadcast screening and selection, broadcast −
// precise orbits on the two reference days, the built-in constellation, sky and DOP, the
// pseudorange / rate measurement model and the least-squares PVT.
//
// Reference data (shared/data/gnss, see its README and PROVENANCE): two days of broadcast
// ephemerides and IGS / MGEX precise orbits, RTKLIB 2.4.3 b34 evaluations of every (epoch,
// satellite), and one record written out with every intermediate quantity. Tests needing
// them skip when the folder is absent.
//
// Statistical checks use fixed keys chosen once; each bound is stated where it is used.

#include <gtest/gtest.h>

#include <boost/math/distributions/chi_squared.hpp>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "earth/earth.hpp"
#include "gnss/broadcast.hpp"
#include "gnss/builtin_constellation.hpp"
#include "gnss/measurements.hpp"
#include "gnss/orbit_check.hpp"
#include "gnss/pvt.hpp"
#include "gnss/ranging.hpp"
#include "gnss/rinex_nav.hpp"
#include "gnss/sky.hpp"
#include "gnss/sp3.hpp"
#include "test_data.hpp"
#include "core/units.hpp"
#include "gnss_flight.hpp"

namespace navmc::gnss {
namespace {

std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

/// The first PRN 2 record of brdc1820.10n, transcribed from
/// shared/data/gnss/reference/worked_example_G02_2010-07-01.md (so that this test needs no file).
LnavEphemeris worked_example_g02() {
  LnavEphemeris e;
  e.prn = 2;
  e.toc = GpsTime::from_week_tow(1590, 345600.0);
  e.af0_s = 0.269108917564e-03;
  e.af1_sps = 0.318323145621e-11;
  e.af2_sps2 = 0.0;
  e.iode = 85;
  e.crs_m = 0.414375000000e+02;
  e.delta_n_rps = 0.525557597442e-08;
  e.m0_rad = 0.165772167412e+01;
  e.cuc_rad = 0.232271850109e-05;
  e.e = 0.960697804112e-02;
  e.cus_rad = 0.617466866970e-05;
  e.sqrt_a_sqrtm = 0.515359739113e+04;
  e.toe_s = 345600.0;
  e.toe_week = 1590;
  e.toe = GpsTime::from_week_tow(1590, 345600.0);
  e.cic_rad = -0.558793544769e-08;
  e.omega0_rad = -0.127458719764e+01;
  e.cis_rad = 0.167638063431e-06;
  e.i0_rad = 0.939349150611e+00;
  e.crc_m = 0.249937500000e+03;
  e.omega_rad = 0.309739903949e+01;
  e.omega_dot_rps = -0.838784952606e-08;
  e.idot_rps = -0.232152526369e-10;
  e.tgd_s = -0.172294676304e-07;
  e.iodc = 85;
  e.sv_accuracy_m = 2.0;
  return e;
}

// ---------------------------------------------------------------- time

TEST(GpsTime, CalendarWeekAndLeapSeconds) {
  const GpsTime t = GpsTime::from_calendar(2010, 7, 1, 0, 0, 0.0);
  EXPECT_EQ(t.week(), 1590);
  EXPECT_DOUBLE_EQ(t.tow_s(), 345600.0);
  EXPECT_EQ(GpsTime::from_calendar(2020, 6, 25, 0, 0, 0.0), GpsTime::from_week_tow(2111, 345600.0));
  EXPECT_EQ(GpsTime::from_calendar(1980, 1, 6, 0, 0, 0.0).ns, 0);
  // 2017-01-01T00:00:00Z is 1483228800 s after 1970 and the first instant of GPST − UTC = 18 s.
  const std::int64_t utc = 1'483'228'800LL * kNsPerSecond;
  EXPECT_EQ(leap_seconds_at_utc(utc), 18);
  EXPECT_EQ(leap_seconds_at_utc(utc - 1), 17);
  EXPECT_EQ(utc_from_gps(gps_from_utc(utc)), utc);
  EXPECT_EQ(utc_from_gps(gps_from_utc(utc - kNsPerSecond)), utc - kNsPerSecond);
  EXPECT_EQ(format_gpst(GpsTime::from_calendar(2010, 7, 1, 6, 45, 0.5)), "2010-07-01T06:45:00.5 GPST");
  EXPECT_NEAR(day_of_year(GpsTime::from_calendar(2020, 6, 25, 12, 0, 0.0)), 177.5, 1e-12);
}

// ---------------------------------------------------------------- the orbit (IS-GPS-200)

TEST(LnavOrbit, WorkedExampleIntermediatesAndPositions) {
  const LnavEphemeris e = worked_example_g02();
  // Table of the worked example: tk = 0, +3600, −7200.
  struct Row {
    double tow, mk, ek, nuk, uk, rk, ik, omk, dtr;
  };
  const Row rows[] = {
      {345600, 1.65772167412, 1.66728396701205, 1.67684198459465, 4.7742379572303, 26583894.2594413,
       0.939349135471571, -26.4761371446352, -2.18942482932849e-8},
      {349200, 2.18283810247863, 2.1906577881863, 2.19845585405363, 5.29584830286193, 26707656.2616565,
       0.93934891508056, -26.7386834861747, -1.79042978908908e-8},
      {338400, 0.607488817402735, 0.613016066982978, 0.618565232275304, 3.7159708560709, 26351008.9999835,
       0.939349468399607, -25.9510444615562, -1.26554348475796e-8},
  };
  constexpr double kAngleTol_rad = 1e-12;  // the example prints 15 digits
  for (const Row& r : rows) {
    const LnavIntermediate q = lnav_intermediate(e, GpsTime::from_week_tow(1590, r.tow));
    EXPECT_NEAR(q.mk_rad, r.mk, kAngleTol_rad);
    EXPECT_NEAR(q.ek_rad, r.ek, kAngleTol_rad);
    EXPECT_NEAR(q.nuk_rad, r.nuk, kAngleTol_rad);
    EXPECT_NEAR(q.uk_rad, r.uk, kAngleTol_rad);
    EXPECT_NEAR(q.rk_m, r.rk, 1e-5);
    EXPECT_NEAR(q.ik_rad, r.ik, kAngleTol_rad);
    EXPECT_NEAR(q.omegak_rad, r.omk, kAngleTol_rad);
    EXPECT_NEAR(q.dtr_s, r.dtr, 1e-20);
  }
  struct Pos {
    double tow, x, y, z, clk;
  };
  const Pos pos[] = {
      {345600, -14889160.5615, -5131952.9655, -21416801.5943, 2.690870233157e-04},
      {346500, -14399063.3966, -7514993.1228, -21086733.7963, 2.690903530062e-04},
      {349200, -13666506.8459, -14242200.4258, -17991254.0044, 2.691024728993e-04},
      {342000, -17897215.9390, 3896004.4053, -19086200.2924, 2.690774588290e-04},
      {352800, -13852364.3007, -20737425.6681, -9790994.6138, 2.691226743762e-04},
      {338400, -21289271.2414, 10372904.8250, -11556186.6902, 2.690733428627e-04},
  };
  constexpr double kPrintedPos_m = 1e-4;   // printed to 0.1 mm
  constexpr double kPrintedClock_s = 1e-16;  // printed to 13 significant digits
  for (const Pos& p : pos) {
    const SatState s = lnav_state(e, GpsTime::from_week_tow(1590, p.tow));
    EXPECT_NEAR(s.r_es_e.x(), p.x, kPrintedPos_m) << p.tow;
    EXPECT_NEAR(s.r_es_e.y(), p.y, kPrintedPos_m) << p.tow;
    EXPECT_NEAR(s.r_es_e.z(), p.z, kPrintedPos_m) << p.tow;
    EXPECT_NEAR(s.clock_s, p.clk, kPrintedClock_s) << p.tow;
    EXPECT_EQ(s.tgd_s, e.tgd_s);
  }
}

TEST(LnavOrbit, WeekCrossoverReducesTimeFromEphemeris) {
  EXPECT_DOUBLE_EQ(time_from_ephemeris_s(302401.0), -302399.0);
  EXPECT_DOUBLE_EQ(time_from_ephemeris_s(-302401.0), 302399.0);
  EXPECT_DOUBLE_EQ(time_from_ephemeris_s(-7200.0), -7200.0);
  // An ephemeris of the end of a week evaluated early in the next one.
  LnavEphemeris e = worked_example_g02();
  e.toe_s = 597600.0;
  e.toe = GpsTime::from_week_tow(1590, 597600.0);
  const LnavIntermediate q = lnav_intermediate(e, GpsTime::from_week_tow(1591, 3600.0));
  EXPECT_DOUBLE_EQ(q.tk_s, 10800.0);
}

/// Max |analytic − central-difference| velocity of one record over its fit interval.
double velocity_closure_mps(const LnavEphemeris& e) {
  constexpr double kStep_s = 1.0;  // truncation (h²/6)·jerk ~ 1e-9 m/s, rounding ~ 1e-9 m/s
  double worst = 0.0;
  for (double tk = -7200.0; tk <= 7200.0; tk += 450.0) {
    const GpsTime t = add_seconds(e.toe, tk);
    const Vec3 v = lnav_state(e, t).v_es_e;
    const Vec3 num = (lnav_state(e, add_seconds(t, kStep_s)).r_es_e - lnav_state(e, add_seconds(t, -kStep_s)).r_es_e) /
                     (2.0 * kStep_s);
    worst = std::max(worst, (v - num).norm());
    const double drift_num = (lnav_state(e, add_seconds(t, kStep_s)).clock_s - lnav_state(e, add_seconds(t, -kStep_s)).clock_s) /
                             (2.0 * kStep_s);
    EXPECT_NEAR(lnav_state(e, t).clock_drift_sps, drift_num, 1e-17);
  }
  return worst;
}

TEST(LnavOrbit, AnalyticVelocityEqualsTheNumericalDerivative) {
  constexpr double kVelTol_mps = 1e-4;  // the bound, 0.1 mm/s
  const double worst = velocity_closure_mps(worked_example_g02());
  EXPECT_LT(worst, kVelTol_mps);
  RecordProperty("max_velocity_error_mps", std::to_string(worst));
  std::printf("G02 worked example: max |v_analytic - v_numerical| = %.3e m/s\n", worst);
}

TEST(LnavOrbit, AnalyticVelocityOnEveryHealthyRecordOfBothDays) {
  for (const char* name : {"gnss/brdc1820.10n", "gnss/MOJN00DNK_R_20201770000_01D_MN.rnx"}) {
    NAVMC_REQUIRE_SHARED_DATA(path, name);
    const RinexNavData nav = parse_rinex_nav(slurp(path), path.string());
    double worst = 0.0;
    for (const LnavEphemeris& e : nav.gps) worst = std::max(worst, velocity_closure_mps(e));
    EXPECT_LT(worst, 1e-4) << name;
    std::printf("%s: %zu records, max |v_analytic - v_numerical| = %.3e m/s\n", name, nav.gps.size(), worst);
  }
}

// ---------------------------------------------------------------- broadcast vs RTKLIB and SP3

struct ReferenceRow {
  GpsTime t;
  int prn, iode;
  GpsTime toe;
  Vec3 r, v;
  double clk;
  double d_radial, d_along, d_cross;
};

std::vector<ReferenceRow> read_reference(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::string line;
  std::getline(f, line);  // header
  std::vector<ReferenceRow> rows;
  while (std::getline(f, line)) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) c.push_back(cell);
    if (c.size() < 26) continue;
    ReferenceRow r;
    r.t = GpsTime::from_week_tow(std::stoi(c[0]), std::stod(c[1]));
    r.prn = std::stoi(c[3].substr(1));
    r.iode = std::stoi(c[4]);
    r.toe = GpsTime::from_week_tow(std::stoi(c[5]), std::stod(c[6]));
    r.r = Vec3(std::stod(c[8]), std::stod(c[9]), std::stod(c[10]));
    r.v = Vec3(std::stod(c[11]), std::stod(c[12]), std::stod(c[13]));
    r.clk = std::stod(c[14]);
    r.d_radial = std::stod(c[23]);
    r.d_along = std::stod(c[24]);
    r.d_cross = std::stod(c[25]);
    rows.push_back(r);
  }
  return rows;
}

struct DayPair {
  const char* nav;
  const char* sp3;
  const char* reference;
  int n;             // README: number of comparisons
  double rms_3d_m;   // README: RMS 3-D
};
const DayPair kDays[] = {
    {"gnss/brdc1820.10n", "gnss/igs15904.sp3", "gnss/reference/rtklib_brdc1820.10n_vs_igs15904.sp3.csv", 2880, 1.87},
    {"gnss/MOJN00DNK_R_20201770000_01D_MN.rnx", "gnss/GRG0MGXFIN_20201770000_01D_15M_ORB.SP3",
     "gnss/reference/rtklib_MOJN00DNK_R_20201770000_01D_MN_vs_GRG0MGXFIN_20201770000.csv", 2081, 1.41},
};

TEST(BroadcastOrbits, EveryReferenceRowReproducedToAMillimetre) {
  for (const DayPair& day : kDays) {
    NAVMC_REQUIRE_SHARED_DATA(nav_path, day.nav);
    NAVMC_REQUIRE_SHARED_DATA(ref_path, day.reference);
    const BroadcastEphemerides brdc(parse_rinex_nav(slurp(nav_path), nav_path.string()));
    const std::vector<ReferenceRow> rows = read_reference(ref_path);
    ASSERT_GT(rows.size(), 2000u);
    constexpr double kPosTol_m = 1e-3;     // the bound (the CSV prints 0.1 mm)
    constexpr double kVelTol_mps = 1e-3;   // RTKLIB's velocity is a 1 ms forward difference (~0.3 mm/s off)
    constexpr double kClockTol_s = 1e-15;  // the CSV prints 13 significant digits
    double worst_r = 0.0, worst_v = 0.0, worst_c = 0.0;
    int compared = 0, trap = 0;
    for (const ReferenceRow& r : rows) {
      const LnavEphemeris* e = brdc.select(r.prn, r.t);
      if (day.n == 2880 && r.prn == 1) {
        // Every G01 row of 2010-07-01 comes from the mislabelled record (README "data trap"):
        // screening must have removed it.
        EXPECT_EQ(e, nullptr) << format_gpst(r.t);
        ++trap;
        continue;
      }
      ASSERT_NE(e, nullptr) << "G" << r.prn << " " << format_gpst(r.t);
      EXPECT_EQ(e->iode, r.iode) << "G" << r.prn << " " << format_gpst(r.t);
      EXPECT_EQ(e->toe, r.toe) << "G" << r.prn << " " << format_gpst(r.t);
      const SatState s = lnav_state(*e, r.t);
      worst_r = std::max(worst_r, (s.r_es_e - r.r).norm());
      worst_v = std::max(worst_v, (s.v_es_e - r.v).norm());
      worst_c = std::max(worst_c, std::abs(s.clock_s - r.clk));
      ++compared;
    }
    EXPECT_LT(worst_r, kPosTol_m) << day.nav;
    EXPECT_LT(worst_v, kVelTol_mps) << day.nav;
    EXPECT_LT(worst_c, kClockTol_s) << day.nav;
    EXPECT_EQ(compared, day.n) << day.nav;
    std::printf("%s: %d rows, max |dr| = %.2e m, max |dv| = %.2e m/s, max |dclk| = %.2e s (%d trap rows)\n", day.nav,
                compared, worst_r, worst_v, worst_c, trap);
  }
}

TEST(BroadcastOrbits, ScreeningRemovesTheMislabelledRecordAndNamesItsTwin) {
  NAVMC_REQUIRE_SHARED_DATA(nav_path, "gnss/brdc1820.10n");
  const BroadcastEphemerides brdc(parse_rinex_nav(slurp(nav_path), nav_path.string()));
  const auto it = std::find_if(brdc.excluded().begin(), brdc.excluded().end(),
                               [](const ExcludedRecord& x) { return x.source_line == 937; });
  ASSERT_NE(it, brdc.excluded().end());
  EXPECT_EQ(it->prn, 1);
  EXPECT_NE(it->reason.find("G23 record at line 1089"), std::string::npos) << it->reason;
  // Its twin stays in, and nothing healthy other than the trap is excluded on that day.
  for (const ExcludedRecord& x : brdc.excluded()) {
    EXPECT_NE(x.source_line, 1089);
    if (x.source_line != 937) {
      EXPECT_NE(x.reason.find("unhealthy"), std::string::npos) << x.reason;
    }
  }
  EXPECT_TRUE(brdc.usable(1).empty());
  EXPECT_EQ(brdc.select(23, GpsTime::from_calendar(2010, 7, 1, 6, 0, 0.0))->source_line, 1089);
}

TEST(BroadcastOrbits, ElementsBeyondWhatTheirBroadcastFieldsEncodeAreScreenedOut) {
  // Found by the RINEX fuzzer: a finite but absurd element (delta n = 1.8e308 rad/s) passed the
  // screening and gave a state that is not finite.
  NAVMC_REQUIRE_SHARED_DATA(nav_path, "gnss/brdc1820.10n");
  RinexNavData nav = parse_rinex_nav(slurp(nav_path), nav_path.string());
  std::vector<std::size_t> healthy;
  for (std::size_t i = 0; i < nav.gps.size() && healthy.size() < 3; ++i) {
    if (nav.gps[i].health == 0 && nav.gps[i].source_line != 937) healthy.push_back(i);
  }
  ASSERT_EQ(healthy.size(), 3u);
  nav.gps[healthy[0]].delta_n_rps = 1.797e308;
  nav.gps[healthy[1]].crs_m = 1e6;
  nav.gps[healthy[2]].af2_sps2 = 1e-6;
  const std::pair<std::size_t, const char*> expected[] = {{healthy[0], "delta n = 1.797e+308 is beyond its broadcast field"},
                                                          {healthy[1], "Crs = 1e+06 is beyond"},
                                                          {healthy[2], "af2 = 1e-06 is beyond"}};
  const int lines[] = {nav.gps[healthy[0]].source_line, nav.gps[healthy[1]].source_line, nav.gps[healthy[2]].source_line};
  const BroadcastEphemerides brdc(nav);
  for (int k = 0; k < 3; ++k) {
    const auto it = std::find_if(brdc.excluded().begin(), brdc.excluded().end(),
                                 [&](const ExcludedRecord& x) { return x.source_line == lines[k]; });
    ASSERT_NE(it, brdc.excluded().end()) << "the record at line " << lines[k] << " was kept";
    EXPECT_NE(it->reason.find(expected[k].second), std::string::npos) << it->reason;
  }
  for (int prn : brdc.prns()) {
    for (const LnavEphemeris& e : brdc.usable(prn)) {
      const std::optional<SatState> st = brdc.state(prn, e.toe);
      ASSERT_TRUE(st.has_value());
      EXPECT_TRUE(st->r_es_e.allFinite() && st->v_es_e.allFinite() && std::isfinite(st->clock_s)) << "G" << prn;
    }
  }
}

TEST(BroadcastOrbits, BroadcastMinusPreciseMatchesTheReadme) {
  for (const DayPair& day : kDays) {
    NAVMC_REQUIRE_SHARED_DATA(nav_path, day.nav);
    NAVMC_REQUIRE_SHARED_DATA(sp3_path, day.sp3);
    NAVMC_REQUIRE_SHARED_DATA(ref_path, day.reference);
    const BroadcastEphemerides brdc(parse_rinex_nav(slurp(nav_path), nav_path.string()));
    const OrbitCheck oc = check_broadcast_against_sp3(brdc, parse_sp3(slurp(sp3_path), sp3_path.string()));
    constexpr double kReadmeTol_m = 0.1;  // the bound; the README prints 0.01 m
    EXPECT_EQ(oc.n, day.n) << day.nav;
    EXPECT_NEAR(oc.rms_3d_m, day.rms_3d_m, kReadmeTol_m) << day.nav;
    EXPECT_LT(oc.max_3d_m, 6.0) << day.nav;
    EXPECT_LT(oc.mean_radial_m, 0.0) << day.nav;  // phase centre vs centre of mass
    std::printf("%s: n %d, rms 3d %.3f m (radial %.3f along %.3f cross %.3f), mean radial %.3f, p95 %.3f, max %.3f\n",
                day.nav, oc.n, oc.rms_3d_m, oc.rms_radial_m, oc.rms_along_m, oc.rms_cross_m, oc.mean_radial_m,
                oc.p95_3d_m, oc.max_3d_m);
    // The radial / along / cross split equals RTKLIB's row by row (same frame definition).
    std::map<std::pair<std::int64_t, int>, ReferenceRow> ref;
    for (const ReferenceRow& r : read_reference(ref_path)) ref[{r.t.ns, r.prn}] = r;
    double worst = 0.0;
    for (const OrbitDifference& d : oc.rows) {
      const auto it = ref.find({d.t.ns, d.prn});
      ASSERT_NE(it, ref.end());
      worst = std::max({worst, std::abs(d.radial_m - it->second.d_radial), std::abs(d.along_m - it->second.d_along),
                        std::abs(d.cross_m - it->second.d_cross)});
    }
    EXPECT_LT(worst, 2e-4) << day.nav;  // the CSV prints 0.1 mm
  }
}

TEST(PreciseOrbits, Sp3SourceClockCarriesTheRelativisticTermLikeTheBroadcastClock) {
  NAVMC_REQUIRE_SHARED_DATA(nav_path, "gnss/brdc1820.10n");
  NAVMC_REQUIRE_SHARED_DATA(sp3_path, "gnss/igs15904.sp3");
  const BroadcastEphemerides brdc(parse_rinex_nav(slurp(nav_path), nav_path.string()));
  const Sp3Data data = parse_sp3(slurp(sp3_path), sp3_path.string());
  const Sp3Source precise(data);
  // Broadcast − precise clock per (epoch, satellite), with and without the relativistic
  // term; the broadcast clock is good to a few ns, the term itself reaches ~45 ns.
  double ss_with = 0.0, ss_without = 0.0, worst_pos = 0.0;
  int n = 0;
  for (std::size_t e = 0; e < data.epochs.size(); e += 4) {
    const GpsTime t = data.epochs[e];
    for (int prn : precise.prns()) {
      const LnavEphemeris* eph = brdc.select(prn, t);
      const std::optional<SatState> p = precise.state(prn, t);
      if (eph == nullptr || !p) continue;
      const SatState b = lnav_state(*eph, t);
      const double raw = data.clock_s[static_cast<std::size_t>(data.index_of(gps_sat_id(prn)))][e];  // without the term
      ss_with += std::pow(b.clock_s - p->clock_s, 2);
      ss_without += std::pow(b.clock_s - raw, 2);
      worst_pos = std::max(worst_pos, (b.r_es_e - p->r_es_e).norm());
      ++n;
    }
  }
  const double rms_with = std::sqrt(ss_with / n), rms_without = std::sqrt(ss_without / n);
  std::printf("broadcast - SP3 clock over %d samples: rms %.2f ns with the relativistic term, %.2f ns without\n", n,
              rms_with * 1e9, rms_without * 1e9);
  EXPECT_LT(rms_with, 5e-9);
  EXPECT_GT(rms_without, 1.5 * rms_with);
  EXPECT_LT(worst_pos, 6.0);  // the same 1–6 m as the orbit check (the interpolant is exact at a node)
}

TEST(PreciseOrbits, AsTheTruthTheyCarryTheBroadcastGroupDelays) {
  // GIVEN the precise orbits of 2010-07-01 as a campaign's truth, with the broadcast
  // ephemerides of the same day as the receiver's
  NAVMC_REQUIRE_SHARED_DATA(nav_path, "gnss/brdc1820.10n");
  NAVMC_REQUIRE_SHARED_DATA(sp3_path, "gnss/igs15904.sp3");
  auto brdc = std::make_shared<BroadcastEphemerides>(parse_rinex_nav(slurp(nav_path), nav_path.string()));
  auto sp3 = std::make_shared<Sp3Source>(parse_sp3(slurp(sp3_path), sp3_path.string()));
  const WithGroupDelays truth(sp3, brdc);
  const GpsTime t = sp3->orbit().data().epochs[40];
  int with_tgd = 0;
  for (int prn : truth.prns()) {
    const std::optional<SatState> a = truth.state(prn, t), p = sp3->state(prn, t), b = brdc->state(prn, t);
    if (!a || !p || !b) continue;
    // THEN each state is the precise one (position, clock) with the broadcast TGD (which the
    // SP3 source itself does not have): the L1 range's real group delay, 0.4–6 m
    EXPECT_EQ(a->r_es_e, p->r_es_e);
    EXPECT_EQ(a->clock_s, p->clock_s);
    EXPECT_EQ(p->tgd_s, 0.0);
    EXPECT_EQ(a->tgd_s, b->tgd_s) << gps_sat_id(prn);
    with_tgd += b->tgd_s != 0.0 ? 1 : 0;
  }
  EXPECT_GT(with_tgd, 20);
}

// ---------------------------------------------------------------- built-in constellation, sky

TEST(BuiltinConstellation, NearItsReferenceDayItIsWithinKilometresOfThePreciseOrbits) {
  NAVMC_REQUIRE_SHARED_DATA(sp3_path, "gnss/GRG0MGXFIN_20201770000_01D_15M_ORB.SP3");
  const Sp3Data sp3 = parse_sp3(slurp(sp3_path), sp3_path.string());
  const BuiltinConstellation builtin;
  EXPECT_EQ(builtin.prns().size(), 31u);
  double worst = 0.0, ss = 0.0;
  int n = 0;
  for (std::size_t e = 0; e < sp3.epochs.size(); ++e) {
    for (int prn : builtin.prns()) {
      const int k = sp3.index_of(gps_sat_id(prn));
      if (k < 0 || !sp3.r_e_m[static_cast<std::size_t>(k)][e].allFinite()) continue;
      const double d = (builtin.state(prn, sp3.epochs[e])->r_es_e - sp3.r_e_m[static_cast<std::size_t>(k)][e]).norm();
      worst = std::max(worst, d);
      ss += d * d;
      ++n;
    }
  }
  // Dropping the harmonic corrections and IDOT costs ~1 km near toe; one day away from a
  // single record, Keplerian propagation drifts by several km. Measured: printed below.
  std::printf("built-in vs GRG SP3 on 2020-06-25: %d comparisons, rms %.0f m, max %.0f m\n", n, std::sqrt(ss / n), worst);
  EXPECT_GT(n, 2000);
  EXPECT_LT(worst, 50e3);
}

TEST(BuiltinConstellation, AnyEpochKeepsTheOrbitShape) {
  const BuiltinConstellation builtin;
  for (int year : {1995, 2020, 2031, 2045}) {
    const GpsTime t = GpsTime::from_calendar(year, 3, 1, 0, 0, 0.0);
    for (int prn : builtin.prns()) {
      const SatState s = *builtin.state(prn, t);
      EXPECT_NEAR(s.r_es_e.norm(), 26.56e6, 0.7e6) << year << " G" << prn;
      const Vec3 v_inertial = s.v_es_e + Vec3(0, 0, kOmegaEGps_rps).cross(s.r_es_e);
      EXPECT_NEAR(v_inertial.norm(), 3874.0, 120.0) << year << " G" << prn;
    }
  }
}

TEST(Sky, LookAnglesAndDopsOfAKnownGeometry) {
  const earth::Lla rx{37.5665 * units::kDeg_rad, 126.978 * units::kDeg_rad, 50.0};
  const Vec3 r = earth::ecef_from_lla(rx);
  // A point straight up is at 90° elevation; one due east on the horizon plane at 0°, az 90°.
  const Mat3 C_n_e = earth::C_n_e(rx.lat, rx.lon);
  const LookAngles up = look_angles(r, rx, r + C_n_e * Vec3(0, 0, -2e7));
  EXPECT_NEAR(up.elevation_rad, 0.5 * std::numbers::pi, 1e-9);
  const LookAngles east = look_angles(r, rx, r + C_n_e * Vec3(0, 1e7, 0));
  EXPECT_NEAR(east.elevation_rad, 0.0, 1e-12);
  EXPECT_NEAR(east.azimuth_rad, 0.5 * std::numbers::pi, 1e-12);
  // Zenith + three at elevation 0 spaced 120°: H^T H is diagonal by symmetry,
  // N = E = 3/2, D = 1 + 0, clock 4 with D–clock coupling −1 → closed form below.
  std::vector<Vec3> u{Vec3(0, 0, -1)};
  for (double az : {0.0, 120.0, 240.0}) u.emplace_back(std::cos(az * units::kDeg_rad), std::sin(az * units::kDeg_rad), 0.0);
  const Dops d = *dops_from_lines_of_sight(u);
  // [[1.5,0,0,0],[0,1.5,0,0],[0,0,1,1],[0,0,1,4]]^-1: N, E = 2/3; D = 4/3; clock = 1/3.
  EXPECT_NEAR(d.hdop, std::sqrt(4.0 / 3.0), 1e-12);
  EXPECT_NEAR(d.vdop, std::sqrt(4.0 / 3.0), 1e-12);
  EXPECT_NEAR(d.tdop, std::sqrt(1.0 / 3.0), 1e-12);
  EXPECT_NEAR(d.pdop, std::sqrt(8.0 / 3.0), 1e-12);
  EXPECT_NEAR(d.gdop, std::sqrt(3.0), 1e-12);
  EXPECT_FALSE(dops_from_lines_of_sight(std::span<const Vec3>(u.data(), 3)).has_value());
}

TEST(Sky, StaticReceiverOnTheBuiltInConstellationFor24Hours) {
  // Seoul (the paper's case), 10° mask, every 60 s over one day.
  const BuiltinConstellation builtin;
  const earth::Lla rx{37.5665 * units::kDeg_rad, 126.978 * units::kDeg_rad, 50.0};
  std::vector<int> visible;
  std::vector<double> pdop;
  const GpsTime t0 = GpsTime::from_calendar(2021, 2, 23, 0, 0, 0.0);
  for (int k = 0; k < 1440; ++k) {
    const std::vector<SkySatellite> sky = visible_satellites(builtin, add_seconds(t0, 60.0 * k), rx, 10.0 * units::kDeg_rad);
    std::vector<Vec3> u;
    for (const SkySatellite& s : sky) u.push_back(s.look.u_n);
    visible.push_back(static_cast<int>(sky.size()));
    const std::optional<Dops> d = dops_from_lines_of_sight(u);
    pdop.push_back(d ? d->pdop : 99.0);
  }
  std::sort(visible.begin(), visible.end());
  std::sort(pdop.begin(), pdop.end());
  std::printf("24 h static at Seoul, 10 deg mask, built-in constellation: visible min %d median %d max %d; "
              "PDOP min %.2f median %.2f max %.2f\n",
              visible.front(), visible[visible.size() / 2], visible.back(), pdop.front(), pdop[pdop.size() / 2],
              pdop.back());
  // A 31-satellite GPS constellation keeps at least 5 in view with a 10° mask at mid latitude
  // and PDOP well under 6 (SPS Performance Standard: PDOP <= 6 98 % of the time, 24 slots).
  EXPECT_GE(visible.front(), 5);
  EXPECT_LE(visible.back(), 16);
  EXPECT_LT(pdop.back(), 6.0);
  EXPECT_GT(pdop.front(), 1.0);
}

// ---------------------------------------------------------------- measurements and PVT

using test::builtin_source;
using test::Flight;  // north-east at 200 m/s, 3 km up over Seoul

GnssReceiverConfig error_free_receiver() {
  GnssReceiverConfig c;
  c.errors = GnssErrorBudget::preset("error_free");
  return c;
}

/// The built-in constellation with every satellite's clock `clock_s` late and its position
/// moved by `radial_m` away from the Earth's centre: an ephemeris with known errors.
class OffsetSource final : public SatelliteSource {
 public:
  OffsetSource(double clock_s, double radial_m) : clock_s_(clock_s), radial_m_(radial_m) {}
  const std::vector<int>& prns() const override { return builtin_source()->prns(); }
  std::optional<SatState> state(int prn, GpsTime t) const override {
    std::optional<SatState> s = builtin_source()->state(prn, t);
    if (s) {
      s->clock_s += clock_s_;
      s->r_es_e += radial_m_ * s->r_es_e.normalized();
    }
    return s;
  }
  std::string describe() const override { return "offset built-in"; }

 private:
  double clock_s_, radial_m_;
};

TEST(GnssRanging, TheEphemerisRangeErrorIsTheReceiversClockLessItsRangeAlongTheLineOfSight) {
  // GIVEN satellites flying the built-in constellation, and receivers evaluating it exactly,
  // with every clock 10 ns late, or with every satellite 5 m higher
  GnssReceiverConfig cfg = error_free_receiver();
  MeasurementGenerator gen(cfg, builtin_source(), 1, 0);
  const Flight f;
  const GpsTime t = GpsTime::from_calendar(2021, 2, 23, 3, 0, 0.0);
  const ObservationEpoch& ep = gen.generate(t, f.r_e(0), f.v_e());
  ASSERT_GE(ep.count, 5);
  const ReceiverTimeTag tag = receiver_time_tag(ep);
  const OffsetSource clock(10e-9, 0.0), higher(0.0, 5.0);
  for (int i = 0; i < ep.count; ++i) {
    const Observation& o = ep.obs[static_cast<std::size_t>(i)];
    SCOPED_TRACE("G" + std::to_string(o.prn));
    // THEN the exact ephemeris gets nothing wrong, a late clock gets c·10 ns too much range
    // (the receiver adds c dt_sv), and a higher satellite the radial offset's share along the
    // line of sight too little (5 m × the cosine of the angle at the satellite, just under 1)
    EXPECT_NEAR(ephemeris_range_error_m(o, tag, *builtin_source(), *builtin_source(), f.r_e(0), f.v_e()), 0.0, 1e-9);
    EXPECT_NEAR(ephemeris_range_error_m(o, tag, clock, *builtin_source(), f.r_e(0), f.v_e()),
                kSpeedOfLight_mps * 10e-9, 1e-4);
    const std::optional<SatState> s = builtin_source()->state(o.prn, GpsTime{t.ns - std::llround(o.transit_s * 1e9)});
    ASSERT_TRUE(s);
    const Vec3 los = (s->r_es_e - f.r_e(0)).normalized();
    const double along = 5.0 * los.dot(s->r_es_e.normalized());
    EXPECT_NEAR(ephemeris_range_error_m(o, tag, higher, *builtin_source(), f.r_e(0), f.v_e()), -along, 1e-3);
    EXPECT_GT(along, 4.8);
  }
}

TEST(GnssMeasurements, SagnacTermEqualsItsClosedForm) {
  // ρ − |r_s(t_tx) − r_r| = ω_ie (x_s y_r − y_s x_r) / c to first order (Ashby 2003, eq. 27).
  GnssReceiverConfig cfg = error_free_receiver();
  cfg.ionosphere = cfg.troposphere = false;
  MeasurementGenerator gen(cfg, builtin_source(), 1, 0);
  const Flight f;
  const GpsTime t = GpsTime::from_calendar(2021, 2, 23, 3, 0, 0.0);
  const ObservationEpoch& ep = gen.generate(t, f.r_e(0), f.v_e());
  ASSERT_GE(ep.count, 5);
  for (int i = 0; i < ep.count; ++i) {
    const Observation& o = ep.obs[static_cast<std::size_t>(i)];
    const SatState s = *builtin_source()->state(o.prn, GpsTime{t.ns - std::llround(o.transit_s * 1e9)});
    const Vec3 rr = f.r_e(0);
    const double sagnac = kOmegaEGps_rps * (s.r_es_e.x() * rr.y() - s.r_es_e.y() * rr.x()) / kSpeedOfLight_mps;
    EXPECT_NEAR(o.range_m - (s.r_es_e - rr).norm(), sagnac, 2e-3) << "G" << o.prn;  // second-order terms ~1 mm
    EXPECT_NEAR(o.transit_s, o.range_m / kSpeedOfLight_mps, 1e-12);
  }
}

TEST(GnssMeasurements, TheMessageIsWhatTheReceiverReports) {
  // GIVEN an epoch of a receiver with its clock errors on
  MeasurementGenerator gen(GnssReceiverConfig{}, builtin_source(), 1, 0);
  const Flight f;
  const GpsTime t = GpsTime::from_calendar(2021, 2, 23, 3, 0, 0.0);
  const ObservationEpoch& ep = gen.generate(t, f.r_e(0), f.v_e());
  ASSERT_GE(ep.count, 5);
  ASSERT_NE(ep.receiver_time_offset_s, 0.0);
  // WHEN it becomes the message a navigator consumes
  const GnssObservationEpoch m = ep.message(123'000'000'000);
  // THEN it carries the simulation time, the receiver's time tag t + dT (whole ns plus the rest,
  // exact to rounding) and every measured value, satellite by satellite
  EXPECT_EQ(m.t, 123'000'000'000);
  EXPECT_NEAR(static_cast<double>(m.time_tag_gps_ns - t.ns) * 1e-9 + m.time_tag_frac_s, ep.receiver_time_offset_s, 1e-18);
  EXPECT_LE(std::abs(m.time_tag_frac_s), 0.5e-9);
  ASSERT_EQ(m.count, ep.count);
  for (int i = 0; i < ep.count; ++i) {
    const GnssMeasurement& a = m.meas[static_cast<std::size_t>(i)];
    const Observation& o = ep.obs[static_cast<std::size_t>(i)];
    EXPECT_EQ(a.prn, o.prn);
    EXPECT_EQ(a.pseudorange_m, o.pseudorange_m);
    EXPECT_EQ(a.range_rate_mps, o.range_rate_mps);
    EXPECT_EQ(a.doppler_hz, o.doppler_hz);
    EXPECT_EQ(a.elevation_rad, o.elevation_rad);
    EXPECT_EQ(a.azimuth_rad, o.azimuth_rad);
  }
  EXPECT_EQ(m.meas[static_cast<std::size_t>(ep.count)].prn, 0);  // nothing past the tracked ones
}

TEST(GnssMeasurements, PseudorangeRateIsTheDerivativeOfThePseudorange) {
  GnssReceiverConfig cfg = error_free_receiver();
  cfg.ionosphere = cfg.troposphere = false;
  cfg.clock.h0 = cfg.clock.h_minus2 = 0.0;
  cfg.clock.initial_bias_sigma_s = cfg.clock.initial_drift_sigma_sps = 0.0;
  const Flight f;
  const GpsTime t = GpsTime::from_calendar(2021, 2, 23, 3, 0, 0.0);
  constexpr double kH_s = 0.05;
  MeasurementGenerator g0(cfg, builtin_source(), 1, 0), gm(cfg, builtin_source(), 1, 0), gp(cfg, builtin_source(), 1, 0);
  const ObservationEpoch& e0 = g0.generate(t, f.r_e(0), f.v_e());
  const ObservationEpoch& em = gm.generate(add_seconds(t, -kH_s), f.r_e(-kH_s), f.v_e());
  const ObservationEpoch& ep = gp.generate(add_seconds(t, kH_s), f.r_e(kH_s), f.v_e());
  ASSERT_EQ(e0.count, em.count);
  ASSERT_EQ(e0.count, ep.count);
  double worst = 0.0;
  for (int i = 0; i < e0.count; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    const double num = (ep.obs[k].pseudorange_m - em.obs[k].pseudorange_m) / (2 * kH_s);
    worst = std::max(worst, std::abs(num - e0.obs[k].range_rate_mps));
  }
  std::printf("max |rate - dP/dt| = %.2e m/s\n", worst);
  EXPECT_LT(worst, 1e-5);  // central difference over 0.1 s: ~1e-7 m/s truncation
}

TEST(GnssPvt, ErrorFreePseudorangesGiveTheTruthToAMillimetreAndANanosecond) {
  const Flight f;
  GnssReceiverConfig cfg = error_free_receiver();  // ionosphere, troposphere and clock on
  MeasurementGenerator gen(cfg, builtin_source(), 7, 3);
  PvtConfig pc;
  pc.assumed = GnssErrorBudget::preset("sps_l1");
  const GpsTime t0 = GpsTime::from_calendar(2021, 2, 23, 0, 0, 0.0);
  double worst_r = 0.0, worst_v = 0.0, worst_b = 0.0, worst_d = 0.0;
  for (int k = 0; k < 3600; k += 7) {
    const double ts = k;
    const ObservationEpoch& ep = gen.generate(add_seconds(t0, ts), f.r_e(ts), f.v_e());
    const PvtSolution s = solve_pvt(ep, *builtin_source(), pc);
    ASSERT_TRUE(s.valid()) << to_string(s.status);
    worst_r = std::max(worst_r, (s.r_eb_e - f.r_e(ts)).norm());
    worst_v = std::max(worst_v, (s.v_eb_e - f.v_e()).norm());
    worst_b = std::max(worst_b, std::abs(s.clock_bias_s - ep.clock.bias_s));
    worst_d = std::max(worst_d, std::abs(s.clock_drift_sps - ep.clock.drift_sps));
  }
  std::printf("error-free PVT: max |dr| %.2e m, |dv| %.2e m/s, |dT| %.2e s, |dTdot| %.2e s/s\n", worst_r, worst_v,
              worst_b, worst_d);
  EXPECT_LT(worst_r, 1e-3);
  EXPECT_LT(worst_b, 1e-9);
  EXPECT_LT(worst_v, 1e-3);
  EXPECT_LT(worst_d, 1e-11);
}

TEST(GnssPvt, PreciseTruthAndBroadcastReceiverGiveTheRealOrbitAndClockErrors) {
  // GIVEN the true satellites flying the MGEX precise orbits and clocks of 2020-06-25 while the
  // receiver computes them from the broadcast ephemerides of that day, and no other error
  NAVMC_REQUIRE_SHARED_DATA(nav_path, "gnss/MOJN00DNK_R_20201770000_01D_MN.rnx");
  NAVMC_REQUIRE_SHARED_DATA(sp3_path, "gnss/GRG0MGXFIN_20201770000_01D_15M_ORB.SP3");
  auto brdc = std::make_shared<const BroadcastEphemerides>(parse_rinex_nav(slurp(nav_path), nav_path.string()));
  auto precise = std::make_shared<const Sp3Source>(parse_sp3(slurp(sp3_path), sp3_path.string()));
  GnssReceiverConfig cfg = error_free_receiver();
  MeasurementGenerator gen(cfg, precise, 3, 0);
  PvtConfig pc;
  pc.assumed = GnssErrorBudget::preset("sps_l1");
  // A static receiver at MOJN's latitude (the station that logged the file) for 2 h.
  const earth::Lla rx{55.6 * units::kDeg_rad, 12.4 * units::kDeg_rad, 50.0};
  const Vec3 r = earth::ecef_from_lla(rx);
  const GpsTime t0 = GpsTime::from_calendar(2020, 6, 25, 10, 0, 0.0);
  double ss = 0.0, worst = 0.0;
  int n = 0;
  for (int k = 0; k < 7200; k += 30) {
    const ObservationEpoch& ep = gen.generate(add_seconds(t0, k), r, Vec3::Zero());
    const PvtSolution s = solve_pvt(ep, *brdc, pc);
    if (!s.valid()) continue;
    const double e = (s.r_eb_e - r).norm();
    ss += e * e;
    worst = std::max(worst, e);
    ++n;
  }
  // THEN the position errs by the broadcast orbit and clock errors (RMS 1.4 m in orbit plus a
  // few ns of clock, times the DOP): metres, neither zero nor tens of metres
  const double rms = std::sqrt(ss / n);
  std::printf("precise truth, broadcast receiver, no other error: %d fixes, position error rms %.2f m, max %.2f m\n", n,
              rms, worst);
  EXPECT_GT(n, 200);
  EXPECT_GT(rms, 0.3);
  EXPECT_LT(rms, 6.0);
  EXPECT_LT(worst, 15.0);
}

TEST(GnssPvt, FewerThanFourSatellitesIsAnOutage) {
  const Flight f;
  GnssReceiverConfig cfg = error_free_receiver();
  cfg.mask_rad = 75.0 * units::kDeg_rad;  // almost nothing this high
  MeasurementGenerator gen(cfg, builtin_source(), 1, 0);
  const ObservationEpoch& ep = gen.generate(GpsTime::from_calendar(2021, 2, 23, 0, 0, 0.0), f.r_e(0), f.v_e());
  ASSERT_LT(ep.count, 4);
  const PvtSolution s = solve_pvt(ep, *builtin_source(), PvtConfig{});
  EXPECT_FALSE(s.valid());
  EXPECT_EQ(s.status, PvtStatus::too_few_satellites);
}

/// NEES of the position over independent epochs against the two-sided 99 % χ² interval.
void expect_position_nees_consistent(const std::vector<double>& nees, const char* what) {
  const double n = static_cast<double>(nees.size());
  double sum = 0.0;
  for (double x : nees) sum += x;
  const boost::math::chi_squared chi2(3.0 * n);
  const double lo = boost::math::quantile(chi2, 0.005) / n, hi = boost::math::quantile(chi2, 0.995) / n;
  std::printf("%s: mean position NEES %.3f over %.0f epochs (99%% bounds [%.3f, %.3f])\n", what, sum / n, n, lo, hi);
  EXPECT_GT(sum / n, lo) << what;
  EXPECT_LT(sum / n, hi) << what;
}

TEST(GnssPvt, PositionErrorIsConsistentWithTheReportedCovariance) {
  const Flight f;
  const GpsTime t0 = GpsTime::from_calendar(2021, 2, 23, 0, 0, 0.0);
  // (a) White errors (every τ = 0): 1000 consecutive epochs of one run are independent.
  {
    GnssReceiverConfig cfg;
    cfg.errors = GnssErrorBudget::preset("sps_l1");
    cfg.errors.pr_markov_tau_s = cfg.errors.multipath_tau_s = 0.0;
    MeasurementGenerator gen(cfg, builtin_source(), 11, 0);
    PvtConfig pc;
    pc.assumed = cfg.errors;
    std::vector<double> nees;
    for (int k = 0; k < 1000; ++k) {
      const ObservationEpoch& ep = gen.generate(add_seconds(t0, k), f.r_e(k), f.v_e());
      const PvtSolution s = solve_pvt(ep, *builtin_source(), pc);
      ASSERT_TRUE(s.valid());
      const earth::Lla p = earth::lla_from_ecef(f.r_e(k));
      const Vec3 e_n = earth::C_e_n(p.lat, p.lon) * (s.r_eb_e - f.r_e(k));
      nees.push_back(e_n.dot(s.P_pos_n.ldlt().solve(e_n)));
    }
    expect_position_nees_consistent(nees, "white sps_l1 errors");
  }
  // (b) The paper's budget (correlated): one epoch from each of 1000 independent runs, at
  // epochs spread over a day.
  {
    GnssReceiverConfig cfg;  // paper preset
    PvtConfig pc;
    pc.assumed = cfg.errors;
    std::vector<double> nees;
    for (int run = 0; run < 1000; ++run) {
      MeasurementGenerator gen(cfg, builtin_source(), 12, static_cast<std::uint64_t>(run));
      const double ts = 86.4 * run;
      const ObservationEpoch& ep = gen.generate(add_seconds(t0, ts), f.r_e(0), f.v_e());
      const PvtSolution s = solve_pvt(ep, *builtin_source(), pc);
      ASSERT_TRUE(s.valid());
      const earth::Lla p = earth::lla_from_ecef(f.r_e(0));
      const Vec3 e_n = earth::C_e_n(p.lat, p.lon) * (s.r_eb_e - f.r_e(0));
      nees.push_back(e_n.dot(s.P_pos_n.ldlt().solve(e_n)));
    }
    expect_position_nees_consistent(nees, "paper budget, independent runs");
  }
}

TEST(GnssPvt, VelocityErrorIsConsistentWithTheReportedCovarianceTheCommonRateErrorBeingTheDrifts) {
  // GIVEN the paper's rate budget (eq. 11: 0.2 m/s common to every satellite, 0.1 m/s each),
  // one epoch from each of 1000 independent runs
  const Flight f;
  const GpsTime t0 = GpsTime::from_calendar(2021, 2, 23, 0, 0, 0.0);
  GnssReceiverConfig cfg;  // paper preset
  PvtConfig pc;
  pc.assumed = cfg.errors;
  GnssReceiverConfig no_common = cfg;  // the same streams, without the common chain
  no_common.errors.prr_common_sigma_mps = 0.0;
  std::vector<double> nees;
  double worst_mps = 0.0;
  for (int run = 0; run < 1000; ++run) {
    MeasurementGenerator gen(cfg, builtin_source(), 13, static_cast<std::uint64_t>(run));
    MeasurementGenerator gen0(no_common, builtin_source(), 13, static_cast<std::uint64_t>(run));
    const ObservationEpoch& ep = gen.generate(add_seconds(t0, 86.4 * run), f.r_e(0), f.v_e());
    const PvtSolution s = solve_pvt(ep, *builtin_source(), pc);
    ASSERT_TRUE(s.valid());
    const PvtSolution s0 = solve_pvt(gen0.generate(add_seconds(t0, 86.4 * run), f.r_e(0), f.v_e()), *builtin_source(), pc);
    ASSERT_TRUE(s0.valid());
    worst_mps = std::max(worst_mps, (s.v_eb_e - s0.v_eb_e).norm());
    const earth::Lla p = earth::lla_from_ecef(f.r_e(0));
    const Vec3 e_n = earth::C_e_n(p.lat, p.lon) * (s.v_eb_e - f.v_e());
    nees.push_back(e_n.dot(s.P_vel_n.ldlt().solve(e_n)));
  }
  // THEN the common error leaves the velocity untouched (it is the drift's: the drift's column
  // of the velocity rows is all ones), to rounding
  std::printf("velocity with and without the common chain: largest difference %.3g m/s\n", worst_mps);
  EXPECT_LT(worst_mps, 1e-9);
  // AND the velocity's NEES against the reported covariance, which holds the per-satellite
  // noise only, is inside its 99 % bounds (with the whole rate σ it would be 3 × 0.2 here)
  double sum = 0.0;
  for (double x : nees) sum += x;
  const double n = static_cast<double>(nees.size());
  const boost::math::chi_squared chi2(3.0 * n);
  const double lo = boost::math::quantile(chi2, 0.005) / n, hi = boost::math::quantile(chi2, 0.995) / n;
  std::printf("velocity NEES %.3f over %.0f runs (99%% bounds [%.3f, %.3f])\n", sum / n, n, lo, hi);
  EXPECT_GT(sum / n, lo);
  EXPECT_LT(sum / n, hi);
}

TEST(GnssMeasurements, PseudorangeRateErrorsHaveTheConfiguredCommonAndPerSatelliteVariances) {
  // Eq. 11: Var ε_s = σ_c² + σ_w², Cov(ε_s, ε_s') = σ_c². Over M independent runs (one epoch each),
  // for a pair of satellites in view: the sample variances against the χ² interval (99.9 %), and
  // the sample covariance within 4.5 standard errors.
  GnssReceiverConfig cfg;
  cfg.errors.prr_common_sigma_mps = 0.3;
  cfg.errors.prr_sat_sigma_mps = 0.1;
  const Flight f;
  const GpsTime t = GpsTime::from_calendar(2021, 2, 23, 0, 0, 0.0);
  constexpr int kRuns = 4000;
  std::vector<double> a, b, single;
  for (int run = 0; run < kRuns; ++run) {
    MeasurementGenerator gen(cfg, builtin_source(), 21, static_cast<std::uint64_t>(run));
    const ObservationEpoch& ep = gen.generate(t, f.r_e(0), f.v_e());
    ASSERT_GE(ep.count, 2);
    a.push_back(ep.obs[0].rate_error_mps);
    b.push_back(ep.obs[1].rate_error_mps);
  }
  const double sc2 = 0.09, sw2 = 0.01, var = sc2 + sw2;
  double saa = 0.0, sbb = 0.0, sab = 0.0;
  for (int i = 0; i < kRuns; ++i) {
    saa += a[static_cast<std::size_t>(i)] * a[static_cast<std::size_t>(i)];
    sbb += b[static_cast<std::size_t>(i)] * b[static_cast<std::size_t>(i)];
    sab += a[static_cast<std::size_t>(i)] * b[static_cast<std::size_t>(i)];
  }
  const boost::math::chi_squared chi2(kRuns);
  const double lo = boost::math::quantile(chi2, 0.0005) / kRuns, hi = boost::math::quantile(chi2, 0.9995) / kRuns;
  EXPECT_GT(saa / kRuns / var, lo);
  EXPECT_LT(saa / kRuns / var, hi);
  EXPECT_GT(sbb / kRuns / var, lo);
  EXPECT_LT(sbb / kRuns / var, hi);
  // Sample covariance of a bivariate normal: standard error √((σ_a²σ_b² + c²)/M).
  const double se = std::sqrt((var * var + sc2 * sc2) / kRuns);
  EXPECT_NEAR(sab / kRuns, sc2, 4.5 * se);
  std::printf("rate errors: var %.4f %.4f (configured %.4f), cov %.4f (configured %.4f)\n", saa / kRuns, sbb / kRuns,
              var, sab / kRuns, sc2);
}

TEST(GnssMeasurements, SameKeySameMeasurementsAndErrorsIndependentOfTheMask) {
  const Flight f;
  const GpsTime t = GpsTime::from_calendar(2021, 2, 23, 5, 0, 0.0);
  GnssReceiverConfig cfg;
  MeasurementGenerator g1(cfg, builtin_source(), 5, 9), g2(cfg, builtin_source(), 5, 9);
  cfg.mask_rad = 30.0 * units::kDeg_rad;
  MeasurementGenerator g3(cfg, builtin_source(), 5, 9);
  for (int k = 0; k < 5; ++k) {
    const ObservationEpoch& a = g1.generate(add_seconds(t, k), f.r_e(k), f.v_e());
    const ObservationEpoch& b = g2.generate(add_seconds(t, k), f.r_e(k), f.v_e());
    const ObservationEpoch& c = g3.generate(add_seconds(t, k), f.r_e(k), f.v_e());
    ASSERT_EQ(a.count, b.count);
    for (int i = 0; i < a.count; ++i) {
      EXPECT_EQ(a.obs[static_cast<std::size_t>(i)].pseudorange_m, b.obs[static_cast<std::size_t>(i)].pseudorange_m);
      for (int j = 0; j < c.count; ++j) {
        if (c.obs[static_cast<std::size_t>(j)].prn == a.obs[static_cast<std::size_t>(i)].prn) {
          EXPECT_EQ(c.obs[static_cast<std::size_t>(j)].pseudorange_m, a.obs[static_cast<std::size_t>(i)].pseudorange_m);
        }
      }
    }
  }
}

TEST(GnssMeasurements, BadConfigurationNamesTheField) {
  GnssErrorBudget b;
  b.pr_markov_sigma_m = -1.0;
  try {
    b.validate();
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "pr_markov_sigma_m");
  }
  try {
    (void)GnssErrorBudget::preset("sps_l2");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("sps_l1"), std::string::npos);
  }
}

}  // namespace
}  // namespace navmc::gnss
