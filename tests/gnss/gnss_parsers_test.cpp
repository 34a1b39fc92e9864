// RINEX navigation and SP3 readers (models/gnss/rinex_nav, models/gnss/sp3) and SP3 orbit
// interpolation, on the real files of shared/data/gnss (README.md there describes them).
//
// What is checked against what:
//  - parsed records against values written out independently (the worked example of
//    reference/worked_example_G02_2010-07-01.md, header lines quoted from the files);
//  - record counts against an independent scan of the text (first characters of lines);
//  - Lagrange interpolation by leave-one-out: an epoch removed from the data is predicted
//    from its neighbours; the analytic velocity against a central difference of the
//    interpolated position; a point fixed in ECEF must stay fixed with zero velocity;
//  - error handling: each format breach gives DataFileError with the right file and line;
//    a randomized mutation run (fixed seed) allows only success or DataFileError.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.hpp"
#include "gnss/ephemeris.hpp"
#include "gnss/gps_time.hpp"
#include "gnss/rinex_nav.hpp"
#include "gnss/sp3.hpp"
#include "test_data.hpp"

namespace navmc::gnss {
namespace {

constexpr const char* kBrdc = "gnss/brdc1820.10n";
constexpr const char* kMojn = "gnss/MOJN00DNK_R_20201770000_01D_MN.rnx";
constexpr const char* kIgs = "gnss/igs15904.sp3";
constexpr const char* kGrg = "gnss/GRG0MGXFIN_20201770000_01D_15M_ORB.SP3";

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Lines of a text (without "\n"); a last line without "\n" counts.
std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    out.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

std::string join(const std::vector<std::string>& lines) {
  std::string out;
  for (const std::string& l : lines) out += l + "\n";
  return out;
}

/// `text` with 1-based line `n` replaced by `content`.
std::string with_line(const std::string& text, std::size_t n, const std::string& content) {
  std::vector<std::string> l = split(text);
  l.at(n - 1) = content;
  return join(l);
}

/// `text` with columns [col, col+s.size()) of 1-based line `n` overwritten by `s`.
std::string with_columns(const std::string& text, std::size_t n, std::size_t col, const std::string& s) {
  std::vector<std::string> l = split(text);
  std::string& line = l.at(n - 1);
  if (line.size() < col + s.size()) line.resize(col + s.size(), ' ');
  line.replace(col, s.size(), s);
  return join(l);
}

/// The first `n` lines of `text`.
std::string first_lines(const std::string& text, std::size_t n) {
  std::vector<std::string> l = split(text);
  l.resize(std::min(n, l.size()));
  return join(l);
}

/// 1-based number of the first line starting with `prefix`, or 0.
std::size_t find_line(const std::string& text, const std::string& prefix, std::size_t from = 1) {
  const std::vector<std::string> l = split(text);
  for (std::size_t i = from - 1; i < l.size(); ++i) {
    if (l[i].rfind(prefix, 0) == 0) return i + 1;
  }
  return 0;
}

/// Runs `parse` and checks it throws DataFileError for `file` at `line` with `rule_part` in it.
void expect_data_error(const std::function<void()>& parse, const std::string& file, int line,
                       const std::string& rule_part) {
  try {
    parse();
    ADD_FAILURE() << "no DataFileError (expected line " << line << ", '" << rule_part << "')";
  } catch (const DataFileError& e) {
    EXPECT_EQ(e.file(), file);
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(e.rule().find(rule_part), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind(file, 0), 0u) << e.what();
  }
}

// =====================================================================================
// RINEX 2.10: brdc1820.10n
// =====================================================================================

TEST(RinexNav, Rinex2BrdcHeaderAndCounts) {
  NAVMC_REQUIRE_SHARED_DATA(path, kBrdc);
  const RinexNavData nav = parse_rinex_nav(read_text(path), "brdc1820.10n");
  EXPECT_EQ(nav.file_name, "brdc1820.10n");
  EXPECT_EQ(nav.version, 2.0);  // the header writes just "     2"
  EXPECT_EQ(nav.gps.size(), 421u);
  EXPECT_TRUE(nav.skipped.empty());
  ASSERT_TRUE(nav.klobuchar.has_value());
  // ION ALPHA / ION BETA lines of the header (both sides are correctly rounded decimals).
  EXPECT_EQ(nav.klobuchar->alpha, (std::array<double, 4>{0.4657e-08, 0.1490e-07, -0.5960e-07, -0.1192e-06}));
  EXPECT_EQ(nav.klobuchar->beta, (std::array<double, 4>{0.8192e+05, 0.8192e+05, -0.6554e+05, -0.5243e+06}));
  ASSERT_TRUE(nav.leap_seconds.has_value());
  EXPECT_EQ(*nav.leap_seconds, 15);

  // Records follow the 8-line header back to back: record i starts at line 9 + 8 i, and the
  // PRN there (columns 1-2 of the text) is the record's PRN.
  const std::vector<std::string> lines = split(read_text(path));
  std::set<int> prns;
  for (std::size_t i = 0; i < nav.gps.size(); ++i) {
    const LnavEphemeris& e = nav.gps[i];
    ASSERT_EQ(e.source_line, static_cast<int>(9 + 8 * i));
    EXPECT_EQ(std::stoi(lines[static_cast<std::size_t>(e.source_line - 1)].substr(0, 2)), e.prn);
    EXPECT_EQ(e.toe_week, 1590);
    EXPECT_LE(std::abs(seconds_between(e.toe, e.toc)), kHalfWeek_s);
    prns.insert(e.prn);
  }
  EXPECT_EQ(prns.size(), 32u);
}

TEST(RinexNav, Rinex2FirstPrn2RecordEqualsWorkedExample) {
  NAVMC_REQUIRE_SHARED_DATA(path, kBrdc);
  const RinexNavData nav = parse_rinex_nav(read_text(path), "brdc1820.10n");
  const auto it = std::find_if(nav.gps.begin(), nav.gps.end(), [](const LnavEphemeris& e) { return e.prn == 2; });
  ASSERT_NE(it, nav.gps.end());
  const LnavEphemeris& e = *it;
  // reference/worked_example_G02_2010-07-01.md, field by field.
  EXPECT_EQ(e.source_line, 17);
  EXPECT_EQ(e.toc, GpsTime::from_calendar(2010, 7, 1, 0, 0, 0.0));
  EXPECT_EQ(e.toc, GpsTime::from_week_tow(1590, 345600.0));
  EXPECT_EQ(e.af0_s, 2.69108917564e-4);
  EXPECT_EQ(e.af1_sps, 3.18323145621e-12);
  EXPECT_EQ(e.af2_sps2, 0.0);
  EXPECT_EQ(e.iode, 85);
  EXPECT_EQ(e.crs_m, 41.4375);
  EXPECT_EQ(e.delta_n_rps, 5.25557597442e-9);
  EXPECT_EQ(e.m0_rad, 1.65772167412);
  EXPECT_EQ(e.cuc_rad, 2.32271850109e-6);
  EXPECT_EQ(e.e, 9.60697804112e-3);
  EXPECT_EQ(e.cus_rad, 6.17466866970e-6);
  EXPECT_EQ(e.sqrt_a_sqrtm, 5153.59739113);
  EXPECT_EQ(e.toe_s, 345600.0);
  EXPECT_EQ(e.toe_week, 1590);
  EXPECT_EQ(e.toe, GpsTime::from_week_tow(1590, 345600.0));
  EXPECT_EQ(e.cic_rad, -5.58793544769e-9);
  EXPECT_EQ(e.omega0_rad, -1.27458719764);
  EXPECT_EQ(e.cis_rad, 1.67638063431e-7);
  EXPECT_EQ(e.i0_rad, 0.939349150611);
  EXPECT_EQ(e.crc_m, 249.9375);
  EXPECT_EQ(e.omega_rad, 3.09739903949);
  EXPECT_EQ(e.omega_dot_rps, -8.38784952606e-9);
  EXPECT_EQ(e.idot_rps, -2.32152526369e-11);
  EXPECT_EQ(e.codes_l2, 1.0);
  EXPECT_EQ(e.l2p_flag, 0.0);
  EXPECT_EQ(e.sv_accuracy_m, 2.0);
  EXPECT_EQ(e.health, 0);
  EXPECT_EQ(e.tgd_s, -1.72294676304e-8);
  EXPECT_EQ(e.iodc, 85);
  EXPECT_EQ(e.transmission_tow_s, 338418.0);
  EXPECT_EQ(e.fit_interval_h, 4.0);
}

TEST(RinexNav, Rinex2MislabelledPrn1RecordIsKeptAsWritten) {
  // The data trap of README.md: line 937 is PRN 23's 06:00 record labelled PRN 1 (health 0);
  // every other PRN 1 record is health 63. The reader does not screen: it keeps all of them.
  NAVMC_REQUIRE_SHARED_DATA(path, kBrdc);
  const RinexNavData nav = parse_rinex_nav(read_text(path), "brdc1820.10n");
  int n_prn1 = 0, n_healthy = 0;
  const LnavEphemeris* at937 = nullptr;
  const LnavEphemeris* prn23_0600 = nullptr;
  for (const LnavEphemeris& e : nav.gps) {
    if (e.prn == 23 && e.source_line == 1089) prn23_0600 = &e;
    if (e.prn != 1) continue;
    ++n_prn1;
    if (e.source_line == 937) {
      at937 = &e;
      EXPECT_EQ(e.health, 0);
    } else {
      EXPECT_EQ(e.health, 63) << "PRN 1 record at line " << e.source_line;
    }
    if (e.health == 0) ++n_healthy;
  }
  EXPECT_EQ(n_prn1, 14);
  EXPECT_EQ(n_healthy, 1);
  ASSERT_NE(at937, nullptr);
  ASSERT_NE(prn23_0600, nullptr);
  EXPECT_EQ(at937->toc, GpsTime::from_calendar(2010, 7, 1, 6, 0, 0.0));
  EXPECT_EQ(at937->af0_s, prn23_0600->af0_s);
  EXPECT_EQ(at937->m0_rad, prn23_0600->m0_rad);
  EXPECT_EQ(at937->sqrt_a_sqrtm, prn23_0600->sqrt_a_sqrtm);
}

TEST(RinexNav, FitIntervalZeroMeansFourHoursOtherValuesKept) {
  NAVMC_REQUIRE_SHARED_DATA(path, kBrdc);
  const std::string text = read_text(path);
  // Record 1 (lines 9-16): its fit interval (line 16, field 2, columns 23-41) is 0 in the file.
  const RinexNavData a = parse_rinex_nav(text, "a");
  EXPECT_EQ(split(text)[15].substr(22, 19), " 0.000000000000D+00");
  EXPECT_EQ(a.gps[0].fit_interval_h, 4.0);
  const RinexNavData b = parse_rinex_nav(with_columns(text, 16, 22, " 0.600000000000D+01"), "b");
  EXPECT_EQ(b.gps[0].fit_interval_h, 6.0);
  // Fit interval and spares may be blank (line cut after the transmission time).
  const RinexNavData c = parse_rinex_nav(with_line(text, 16, split(text)[15].substr(0, 22)), "c");
  EXPECT_EQ(c.gps[0].fit_interval_h, 4.0);
  EXPECT_EQ(c.gps[0].transmission_tow_s, 341670.0);
}

TEST(RinexNav, NumberFormsAndLineEndings) {
  EXPECT_EQ(parse_rinex_float(" 0.269108917564D-03"), 0.269108917564e-3);
  EXPECT_EQ(parse_rinex_float(" 0.269108917564d-03"), 0.269108917564e-3);
  EXPECT_EQ(parse_rinex_float(" 0.269108917564E-03"), 0.269108917564e-3);
  EXPECT_EQ(parse_rinex_float("-.269108917564e-03"), -0.269108917564e-3);
  EXPECT_EQ(parse_rinex_float("+2.5"), 2.5);
  EXPECT_EQ(parse_rinex_float("     2"), 2.0);
  EXPECT_EQ(parse_rinex_float("  .999999999999e+09"), 999999999.999);
  for (const char* bad : {"", "   ", "abc", "1.2.3", "0.1D+0x", "1e", "--1", "+-1", "inf", "nan", "1e999",
                          "0.1 D+02", "D+02"}) {
    EXPECT_FALSE(parse_rinex_float(bad).has_value()) << "'" << bad << "'";
  }

  NAVMC_REQUIRE_SHARED_DATA(path, kBrdc);
  const std::string text = read_text(path);
  std::string crlf;
  for (char c : text) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  const RinexNavData a = parse_rinex_nav(text, "lf");
  const RinexNavData b = parse_rinex_nav(crlf, "crlf");
  ASSERT_EQ(a.gps.size(), b.gps.size());
  for (std::size_t i = 0; i < a.gps.size(); ++i) {
    EXPECT_EQ(a.gps[i].m0_rad, b.gps[i].m0_rad);
    EXPECT_EQ(a.gps[i].fit_interval_h, b.gps[i].fit_interval_h);
  }
  // Lower-case d exponents and a field without a leading digit in a GPS record (M0, line 10).
  const std::string lower = with_columns(text, 10, 60, " -.307674634178d+01");
  EXPECT_EQ(parse_rinex_nav(lower, "x").gps[0].m0_rad, -3.07674634178);
}

// =====================================================================================
// RINEX 3.05 mixed: MOJN00DNK_R_20201770000_01D_MN.rnx
// =====================================================================================

TEST(RinexNav, Rinex3MixedCountsAgainstIndependentScan) {
  NAVMC_REQUIRE_SHARED_DATA(path, kMojn);
  const std::string text = read_text(path);
  const RinexNavData nav = parse_rinex_nav(text, "MOJN.rnx");
  EXPECT_NEAR(nav.version, 3.05, 1e-12);
  EXPECT_EQ(nav.gps.size(), 240u);
  std::set<int> prns;
  for (const LnavEphemeris& e : nav.gps) prns.insert(e.prn);
  EXPECT_EQ(prns.size(), 31u);

  // Independent scan: after END OF HEADER, a record's first line starts with its system
  // letter; continuation lines start with blanks.
  const std::vector<std::string> lines = split(text);
  const std::size_t end_of_header = find_line(text, std::string(60, ' ') + "END OF HEADER");
  ASSERT_EQ(end_of_header, 208u);
  std::map<char, int> starts;
  for (std::size_t i = end_of_header; i < lines.size(); ++i) {
    if (!lines[i].empty() && lines[i][0] != ' ') ++starts[lines[i][0]];
  }
  EXPECT_EQ(starts['G'], 240);
  for (char sys : {'E', 'R', 'C', 'J', 'S'}) {
    ASSERT_TRUE(nav.skipped.count(sys)) << sys;
    EXPECT_EQ(nav.skipped.at(sys), starts[sys]) << sys;
  }
  EXPECT_EQ(nav.skipped.count('G'), 0u);
  EXPECT_EQ(nav.skipped.size(), 5u);
  // The record lengths of this file (README): the lines add up to the file exactly.
  const std::map<char, int> kLength{{'G', 8}, {'E', 8}, {'C', 8}, {'J', 8}, {'R', 5}, {'S', 4}};
  std::size_t total = end_of_header;
  for (const auto& [sys, n] : starts) total += static_cast<std::size_t>(n * kLength.at(sys));
  EXPECT_EQ(total, lines.size());

  ASSERT_TRUE(nav.klobuchar.has_value());  // GPSA / GPSB lines (not the GAL line)
  EXPECT_EQ(nav.klobuchar->alpha, (std::array<double, 4>{4.6566e-09, 1.4901e-08, -5.9605e-08, -1.1921E-07}));
  EXPECT_EQ(nav.klobuchar->beta, (std::array<double, 4>{8.1920e+04, 9.8304e+04, -6.5536e+04, -5.2429E+05}));
  ASSERT_TRUE(nav.leap_seconds.has_value());
  EXPECT_EQ(*nav.leap_seconds, 18);
}

TEST(RinexNav, Rinex3FirstG01Record) {
  NAVMC_REQUIRE_SHARED_DATA(path, kMojn);
  const RinexNavData nav = parse_rinex_nav(read_text(path), "MOJN.rnx");
  const auto it = std::find_if(nav.gps.begin(), nav.gps.end(), [](const LnavEphemeris& e) { return e.prn == 1; });
  ASSERT_NE(it, nav.gps.end());
  // Lines 16257-16264 of the file.
  EXPECT_EQ(it->source_line, 16257);
  EXPECT_EQ(it->toc, GpsTime::from_calendar(2020, 6, 25, 4, 0, 0.0));
  EXPECT_EQ(it->af0_s, 1.604342833161e-05);
  EXPECT_EQ(it->af1_sps, 7.048583938740e-12);
  EXPECT_EQ(it->iode, 58);
  EXPECT_EQ(it->m0_rad, 6.342094507864e-01);
  EXPECT_EQ(it->sqrt_a_sqrtm, 5.153707128525e+03);
  EXPECT_EQ(it->toe_s, 360000.0);
  EXPECT_EQ(it->toe_week, 2111);
  EXPECT_EQ(it->toe, GpsTime::from_week_tow(2111, 360000.0));
  EXPECT_EQ(it->omega_dot_rps, -8.384634967987e-09);
  EXPECT_EQ(it->tgd_s, 5.122274160385e-09);
  EXPECT_EQ(it->iodc, 58);
  EXPECT_EQ(it->transmission_tow_s, 355746.0);
  EXPECT_EQ(it->fit_interval_h, 4.0);
}

TEST(RinexNav, Rinex3NoLeadingDigitFieldIsReadInSkippedRecords) {
  // `.999999999999e+09` occurs in the GLONASS status lines (RINEX 3.05 line 5, field 2:
  // "not known"). Skipped records are still checked field by field, so the parse reads it.
  NAVMC_REQUIRE_SHARED_DATA(path, kMojn);
  const std::string text = read_text(path);
  const std::vector<std::string> lines = split(text);
  std::size_t n = 0;
  for (std::size_t i = 0; i < lines.size() && n == 0; ++i) {
    if (lines[i].find(".999999999999e+09") != std::string::npos) n = i + 1;
  }
  ASSERT_EQ(n, 18341u);
  EXPECT_EQ(lines[n - 5].substr(0, 3), "R01");  // the record it belongs to
  EXPECT_EQ(parse_rinex_float(lines[n - 1].substr(23, 19)), 999999999.999);
  // Garble it and the reader reports that line.
  expect_data_error([&] { parse_rinex_nav(with_columns(text, n, 23, "  .99999999x999e+09"), "m"); }, "m",
                    static_cast<int>(n), "not a number");
}

// =====================================================================================
// RINEX errors
// =====================================================================================

TEST(RinexNavErrors, TruncatedRecord) {
  NAVMC_REQUIRE_SHARED_DATA(path, kBrdc);
  const std::string text = read_text(path);
  // Cut after line 19: the PRN 2 record (lines 17-24) has 3 of its 8 lines.
  expect_data_error([&] { parse_rinex_nav(first_lines(text, 19), "t.10n"); }, "t.10n", 19,
                    "truncated record for G02 (expected 8 lines, got 3)");
  // Cut inside line 24, the PRN 2 record's last line, in the middle of the fit interval.
  const std::string cut = first_lines(text, 24).substr(0, first_lines(text, 23).size() + 30);
  expect_data_error([&] { parse_rinex_nav(cut, "t.10n"); }, "t.10n", 24, "field 2 (fit interval) is cut short");
  // Lines 20-24 removed: the next record starts where line 20 of the PRN 2 record should be.
  std::vector<std::string> l = split(text);
  l.erase(l.begin() + 19, l.begin() + 24);
  expect_data_error([&] { parse_rinex_nav(join(l), "t.10n"); }, "t.10n", 19,
                    "truncated record for G02 (expected 8 lines, got 3)");

  NAVMC_REQUIRE_SHARED_DATA(path3, kMojn);
  const std::string text3 = read_text(path3);
  expect_data_error([&] { parse_rinex_nav(first_lines(text3, 16257 + 4), "t.rnx"); }, "t.rnx", 16261,
                    "truncated record for G01 (expected 8 lines, got 5)");
  // A GLONASS record of RINEX 3.05 has 5 lines: 4 are a truncation.
  expect_data_error([&] { parse_rinex_nav(first_lines(text3, 18337 + 3), "t.rnx"); }, "t.rnx", 18340,
                    "truncated record for R01 (expected 5 lines, got 4)");
}

TEST(RinexNavErrors, VersionAndFileType) {
  NAVMC_REQUIRE_SHARED_DATA(path, kBrdc);
  const std::string text = read_text(path);
  expect_data_error([&] { parse_rinex_nav(with_columns(text, 1, 0, "     4.00"), "v"); }, "v", 1,
                    "unsupported RINEX version 4.00");
  expect_data_error([&] { parse_rinex_nav(with_columns(text, 1, 0, "     1.00"), "v"); }, "v", 1,
                    "unsupported RINEX version 1.00");
  expect_data_error([&] { parse_rinex_nav(with_columns(text, 1, 0, "     x.yy"), "v"); }, "v", 1,
                    "version is not a number");
  // RINEX 2.11 GLONASS navigation files are type 'G'.
  expect_data_error([&] { parse_rinex_nav(with_columns(text, 1, 20, "G"), "g"); }, "g", 1,
                    "not a GPS navigation file");
  expect_data_error([&] { parse_rinex_nav(with_columns(text, 1, 60, "COMMENT             "), "c"); }, "c", 1,
                    "RINEX VERSION / TYPE");
  // 2.11 is accepted and reads the same records.
  EXPECT_EQ(parse_rinex_nav(with_columns(text, 1, 0, "     2.11"), "v").gps.size(), 421u);

  NAVMC_REQUIRE_SHARED_DATA(path3, kMojn);
  const std::string text3 = read_text(path3);
  expect_data_error([&] { parse_rinex_nav(with_columns(text3, 1, 20, "O"), "o"); }, "o", 1,
                    "not a navigation file");
  expect_data_error([&] { parse_rinex_nav(with_columns(text3, 1, 40, "X"), "x"); }, "x", 1,
                    "unknown satellite system 'X'");
  // A RINEX 3.04 file has 4-line GLONASS records: this 3.05 file then breaks at the first one.
  expect_data_error([&] { parse_rinex_nav(with_columns(text3, 1, 0, "     3.04"), "v"); }, "v", 18341,
                    "expected the first line of a record");
}

TEST(RinexNavErrors, GarbledNumberNamesLineAndField) {
  NAVMC_REQUIRE_SHARED_DATA(path, kBrdc);
  const std::string text = read_text(path);
  // Line 18 = PRN 2 record, line 2: IODE Crs Δn M0; M0 is field 4 (columns 61-79).
  expect_data_error([&] { parse_rinex_nav(with_columns(text, 18, 60, " 0.16577abc4120D+01"), "n"); }, "n", 18,
                    "G02 field 4 (M0) is not a number: ' 0.16577abc4120D+01'");
  expect_data_error([&] { parse_rinex_nav(with_columns(text, 18, 60, " 0.1657.2167412D+01"), "n"); }, "n", 18,
                    "(M0) is not a number");
  // A required field left blank.
  expect_data_error([&] { parse_rinex_nav(with_columns(text, 20, 3, std::string(19, ' ')), "n"); }, "n", 20,
                    "field 1 (toe) is blank");
  // Integer fields: a fractional IODE, a health beyond 6 bits.
  expect_data_error([&] { parse_rinex_nav(with_columns(text, 18, 3, " 0.855000000000D+02"), "n"); }, "n", 18,
                    "IODE = 85.5 is not an integer");
  expect_data_error([&] { parse_rinex_nav(with_columns(text, 23, 22, " 0.640000000000D+02"), "n"); }, "n", 23,
                    "SV health = 64");
  // A week that cannot go with the epoch (a 1024-week roll-over: 1590 - 1024 = 566).
  expect_data_error([&] { parse_rinex_nav(with_columns(text, 22, 41, " 0.566000000000D+03"), "n"); }, "n", 22,
                    "GPS week 566 is inconsistent");
}

TEST(RinexNavErrors, ImpossibleDatesAndPrns) {
  NAVMC_REQUIRE_SHARED_DATA(path, kBrdc);
  const std::string text = read_text(path);
  // Line 17: " 2 10  7  1  0  0  0.0..." (PRN, yy mm dd hh mi ss).
  expect_data_error([&] { parse_rinex_nav(with_columns(text, 17, 6, "13"), "d"); }, "d", 17, "not a valid date");
  expect_data_error([&] { parse_rinex_nav(with_columns(text, 17, 9, "32"), "d"); }, "d", 17, "not a valid date");
  expect_data_error([&] { parse_rinex_nav(with_columns(text, 17, 12, "25"), "d"); }, "d", 17, "not a valid date");
  expect_data_error([&] { parse_rinex_nav(with_columns(text, 17, 6, " 6 31"), "d"); }, "d", 17, "not a valid date");
  expect_data_error([&] { parse_rinex_nav(with_columns(text, 17, 17, " 60.0"), "d"); }, "d", 17, "not a valid date");
  expect_data_error([&] { parse_rinex_nav(with_columns(text, 17, 6, " x"), "d"); }, "d", 17, "month is not an integer");
  expect_data_error([&] { parse_rinex_nav(with_columns(text, 17, 0, "33"), "p"); }, "p", 17,
                    "GPS PRN 33 outside 1..32");
  expect_data_error([&] { parse_rinex_nav(with_columns(text, 17, 0, " 0"), "p"); }, "p", 17,
                    "GPS PRN 0 outside 1..32");
  // Two-digit years: 80-99 -> 19xx, 00-79 -> 20xx. 1999-07-01 is a Thursday like 2010-07-01,
  // so toe = 345600 s stays; its week goes into the record too.
  const GpsTime y1999 = GpsTime::from_calendar(1999, 7, 1, 0, 0, 0.0);
  ASSERT_EQ(y1999.tow_s(), 345600.0);
  char week[32];
  std::snprintf(week, sizeof week, "%19.12E", static_cast<double>(y1999.week()));
  const std::string t99 = with_columns(with_columns(first_lines(text, 24), 17, 3, "99"), 22, 41, week);
  const RinexNavData y99 = parse_rinex_nav(t99, "y");
  EXPECT_EQ(y99.gps[1].toc, y1999);
  EXPECT_EQ(y99.gps[1].toe, y1999);
  EXPECT_EQ(y99.gps[1].toe_week, y1999.week());
  // "00" is 2000-07-01 (GPS week 1068), which the record's week 1590 then contradicts.
  expect_data_error([&] { parse_rinex_nav(with_columns(first_lines(text, 24), 17, 3, "00"), "y"); }, "y", 22,
                    "toc in week 1068");
}

TEST(RinexNavErrors, UnknownSystemLetterAndMissingEndOfHeader) {
  NAVMC_REQUIRE_SHARED_DATA(path3, kMojn);
  const std::string text3 = read_text(path3);
  expect_data_error([&] { parse_rinex_nav(with_columns(text3, 209, 0, "X"), "u"); }, "u", 209,
                    "unknown satellite system 'X'");
  expect_data_error([&] { parse_rinex_nav(with_columns(text3, 16257, 0, "g"), "u"); }, "u", 16257,
                    "unknown satellite system 'g'");

  NAVMC_REQUIRE_SHARED_DATA(path, kBrdc);
  std::vector<std::string> l = split(read_text(path));
  ASSERT_NE(l[7].find("END OF HEADER"), std::string::npos);
  l.erase(l.begin() + 7);
  expect_data_error([&] { parse_rinex_nav(join(l), "h"); }, "h", static_cast<int>(l.size()), "missing END OF HEADER");
  expect_data_error([&] { parse_rinex_nav("", "e"); }, "e", 0, "empty file");
}

// =====================================================================================
// SP3
// =====================================================================================

TEST(Sp3, Igs2010FileContents) {
  NAVMC_REQUIRE_SHARED_DATA(path, kIgs);
  const Sp3Data d = parse_sp3(read_text(path), "igs15904.sp3");
  EXPECT_EQ(d.file_name, "igs15904.sp3");
  EXPECT_EQ(d.version, 'c');
  EXPECT_EQ(d.time_system, "GPS");
  EXPECT_EQ(d.coordinate_system, "IGS05");
  EXPECT_EQ(d.agency, "IGS");
  EXPECT_EQ(d.interval_s, 900.0);
  ASSERT_EQ(d.epochs.size(), 96u);
  for (std::size_t k = 0; k < d.epochs.size(); ++k) {
    EXPECT_EQ(d.epochs[k], GpsTime::from_week_tow(1590, 345600.0 + 900.0 * static_cast<double>(k)));
  }
  ASSERT_EQ(d.satellites.size(), 32u);
  for (int p = 1; p <= 32; ++p) {
    char id[8];
    std::snprintf(id, sizeof id, "G%02d", p);
    EXPECT_EQ(d.index_of(id), p - 1);
  }
  EXPECT_EQ(d.index_of("E01"), -1);
  const auto g02 = static_cast<std::size_t>(d.index_of("G02"));
  constexpr double kKmToMTol_m = 1e-6;  // km × 1000 in double: ~1e-9 m rounding
  EXPECT_NEAR(d.r_e_m[g02][0].x(), -14889160.729, kKmToMTol_m);
  EXPECT_NEAR(d.r_e_m[g02][0].y(), -5131952.946, kKmToMTol_m);
  EXPECT_NEAR(d.r_e_m[g02][0].z(), -21416801.336, kKmToMTol_m);
  EXPECT_NEAR(d.clock_s[g02][0], 269.108429e-6, 1e-18);
  // G01: positions present, clock 999999.999999 at every epoch (README); 137 missing clocks.
  int n_missing = 0;
  for (std::size_t s = 0; s < d.satellites.size(); ++s) {
    for (std::size_t k = 0; k < d.epochs.size(); ++k) {
      EXPECT_TRUE(d.r_e_m[s][k].allFinite());
      if (std::isnan(d.clock_s[s][k])) ++n_missing;
    }
  }
  auto missing = [&](const char* sat) {
    const auto& c = d.clock_s[static_cast<std::size_t>(d.index_of(sat))];
    return std::count_if(c.begin(), c.end(), [](double x) { return std::isnan(x); });
  };
  EXPECT_EQ(missing("G01"), 96);
  EXPECT_EQ(missing("G25"), 39);
  EXPECT_EQ(missing("G30"), 2);
  EXPECT_EQ(missing("G02"), 0);
  EXPECT_EQ(n_missing, 137);
}

TEST(Sp3, Grg2020MultiGnssFileContents) {
  NAVMC_REQUIRE_SHARED_DATA(path, kGrg);
  const Sp3Data d = parse_sp3(read_text(path), "GRG.SP3");
  EXPECT_EQ(d.version, 'c');
  EXPECT_EQ(d.time_system, "GPS");
  EXPECT_EQ(d.coordinate_system, "IGb14");
  EXPECT_EQ(d.agency, "GRGS");
  EXPECT_EQ(d.interval_s, 900.0);
  ASSERT_EQ(d.epochs.size(), 96u);
  EXPECT_EQ(d.epochs.front(), GpsTime::from_calendar(2020, 6, 25, 0, 0, 0.0));
  EXPECT_EQ(d.epochs.back(), GpsTime::from_calendar(2020, 6, 25, 23, 45, 0.0));
  ASSERT_EQ(d.satellites.size(), 75u);
  std::map<char, int> per_system;
  for (const std::string& s : d.satellites) ++per_system[s[0]];
  EXPECT_EQ(per_system['G'], 30);
  EXPECT_EQ(per_system['E'], 24);
  EXPECT_EQ(per_system['R'], 21);
  EXPECT_EQ(d.index_of("G04"), -1);  // not in this file's list
  const auto g02 = static_cast<std::size_t>(d.index_of("G02"));
  EXPECT_NEAR(d.r_e_m[g02][0].x(), 21815313.784, 1e-6);
  EXPECT_NEAR(d.r_e_m[g02][0].y(), -13786051.880, 1e-6);
  EXPECT_NEAR(d.r_e_m[g02][0].z(), -5530292.407, 1e-6);
  EXPECT_NEAR(d.clock_s[g02][0], -477.325536e-6, 1e-18);
  for (const auto& c : d.clock_s) {
    EXPECT_TRUE(std::all_of(c.begin(), c.end(), [](double x) { return std::isfinite(x); }));
  }
}

TEST(Sp3, SatelliteIdWithBlankDigitIsNormalised) {
  NAVMC_REQUIRE_SHARED_DATA(path, kIgs);
  std::string text = read_text(path);
  // "G01" -> "G 1" in the satellite list and in the first record.
  text = with_columns(text, 3, 9, "G 1");
  const std::size_t first_epoch = find_line(text, "*  ");
  text = with_columns(text, first_epoch + 1, 1, "G 1");
  const Sp3Data d = parse_sp3(text, "x");
  EXPECT_EQ(d.satellites[0], "G01");
  EXPECT_NEAR(d.r_e_m[0][0].x(), 18392619.117, 1e-6);
}

TEST(Sp3, Sp3dHeaderReadsTheSame) {
  // SP3-d keeps SP3-c's columns (it lifts the satellite and comment-line limits).
  NAVMC_REQUIRE_SHARED_DATA(path, kIgs);
  const std::string text = read_text(path);
  const Sp3Data c = parse_sp3(text, "c");
  const Sp3Data d = parse_sp3(with_columns(text, 1, 0, "#d"), "d");
  EXPECT_EQ(d.version, 'd');
  EXPECT_EQ(d.epochs, c.epochs);
  EXPECT_EQ(d.satellites, c.satellites);
  EXPECT_EQ(d.r_e_m, c.r_e_m);
}

// =====================================================================================
// SP3 errors
// =====================================================================================

TEST(Sp3Errors, FormatBreaches) {
  NAVMC_REQUIRE_SHARED_DATA(path, kIgs);
  const std::string text = read_text(path);
  // Cut before the 41st epoch line: 40 epochs remain.
  std::size_t cut_at = 0;
  for (int k = 0; k < 41; ++k) cut_at = find_line(text, "*  ", cut_at + 1);
  const std::string cut = first_lines(text, cut_at - 1);
  expect_data_error([&] { parse_sp3(cut, "s"); }, "s", static_cast<int>(cut_at - 1),
                    "truncated: header states 96 epochs, found 40");
  // Cut inside the clock field of the last record (55 of its columns left).
  const std::size_t last_len = split(cut).back().size();
  expect_data_error([&] { parse_sp3(cut.substr(0, cut.size() - 1 - (last_len - 55)), "s"); }, "s",
                    static_cast<int>(cut_at - 1), "shorter than 60 columns");
  expect_data_error([&] { parse_sp3(with_columns(text, 1, 0, "#a"), "s"); }, "s", 1, "unsupported SP3 version '#a'");
  expect_data_error([&] { parse_sp3(with_columns(text, 1, 0, "##"), "s"); }, "s", 1, "not an SP3 header");
  expect_data_error([&] { parse_sp3(with_columns(text, 13, 9, "UTC"), "s"); }, "s", 13,
                    "time system 'UTC' not supported");
  // Non-increasing epochs: the third epoch line given the second one's time.
  const std::size_t e2 = find_line(text, "*  ", find_line(text, "*  ") + 1);
  const std::size_t e3 = find_line(text, "*  ", e2 + 1);
  expect_data_error([&] { parse_sp3(with_line(text, e3, split(text)[e2 - 1]), "s"); }, "s", static_cast<int>(e3),
                    "is not after the previous epoch");
  // Garbled coordinate, garbled epoch, unlisted satellite, duplicate record.
  const std::size_t g05 = find_line(text, "PG05");
  expect_data_error([&] { parse_sp3(with_columns(text, g05, 18, "  -5131.95x946"), "s"); }, "s",
                    static_cast<int>(g05), "y coordinate is not a number: '  -5131.95x946'");
  expect_data_error([&] { parse_sp3(with_columns(text, e2, 8, "13"), "s"); }, "s", static_cast<int>(e2),
                    "not a valid date");
  expect_data_error([&] { parse_sp3(with_columns(text, g05, 1, "E05"), "s"); }, "s", static_cast<int>(g05),
                    "record for satellite E05, which is not in the header's satellite list");
  expect_data_error([&] { parse_sp3(with_columns(text, g05, 1, "G04"), "s"); }, "s", static_cast<int>(g05),
                    "second record for G04");
  // Header count lower than the epochs found; the start epoch and ## line disagreeing.
  expect_data_error([&] { parse_sp3(with_columns(text, 1, 32, "     95"), "s"); }, "s",
                    static_cast<int>(find_line(text, "*  2010  7  1 23 45")), "more epochs than the header states");
  expect_data_error([&] { parse_sp3(with_columns(text, 2, 8, "345700.00000000"), "s"); }, "s", 2,
                    "disagree with the start epoch");
  // 33 satellites stated: the 33rd slot (line 4) is padding "  0"; too few '+ ' lines.
  expect_data_error([&] { parse_sp3(with_columns(text, 3, 3, " 33"), "s"); }, "s", 4,
                    "satellite ID '  0' in the satellite list is malformed");
  std::vector<std::string> l = split(text);
  l.erase(l.begin() + 3, l.begin() + 7);
  expect_data_error([&] { parse_sp3(join(l), "s"); }, "s", 3, "satellite list has 17 IDs, the header states 32");
  expect_data_error([&] { parse_sp3("", "s"); }, "s", 0, "empty file");
}

// =====================================================================================
// Sp3Orbit interpolation
// =====================================================================================

/// `d` without epoch `k`.
Sp3Data without_epoch(const Sp3Data& d, std::size_t k) {
  Sp3Data out = d;
  out.epochs.erase(out.epochs.begin() + static_cast<std::ptrdiff_t>(k));
  for (auto& r : out.r_e_m) r.erase(r.begin() + static_cast<std::ptrdiff_t>(k));
  for (auto& c : out.clock_s) c.erase(c.begin() + static_cast<std::ptrdiff_t>(k));
  return out;
}

// Order-10 Lagrange interpolation of 15-min IGS orbits is good to ~mm (Schenewerk 2003).
// Leaving one epoch out makes the central gap 30 min and the nodes uneven. Measured here over
// every interior epoch: GPS max 8.5 mm, RMS 1.3 mm (both files); GLONASS and Galileo likewise
// below 1 cm, except E14 and E18, the two Galileo satellites left in eccentric orbits (e ≈ 0.16)
// whose faster perigee passage leaves 0.29 m. Tolerances: about twice the maxima.
constexpr double kLeaveOneOutTol_m = 0.02;           // near-circular MEO orbits
constexpr double kLeaveOneOutEccentricTol_m = 0.6;   // E14, E18

TEST(Sp3Orbit, LeaveOneOutPredictsTheRemovedEpoch) {
  for (const char* rel : {kIgs, kGrg}) {
    NAVMC_REQUIRE_SHARED_DATA(path, rel);
    const Sp3Data d = parse_sp3(read_text(path), rel);
    struct Stats {
      double max_m = 0.0, sum_sq = 0.0;
      int n = 0;
      std::string worst;
    };
    std::map<std::string, Stats> groups;  // "GPS", "other circular", "eccentric"
    // Interior epochs whose window of 11 stays centred after the removal.
    for (std::size_t k = 6; k + 6 < d.epochs.size(); ++k) {
      const Sp3Orbit orbit(without_epoch(d, k));
      for (std::size_t s = 0; s < d.satellites.size(); ++s) {
        const std::string& sat = d.satellites[s];
        const std::optional<SatState> st = orbit.state(static_cast<int>(s), d.epochs[k]);
        ASSERT_TRUE(st.has_value()) << sat;
        const double err = (st->r_es_e - d.r_e_m[s][k]).norm();
        const bool eccentric = sat == "E14" || sat == "E18";
        Stats& g = groups[eccentric ? "eccentric" : sat[0] == 'G' ? "GPS" : "other circular"];
        g.sum_sq += err * err;
        ++g.n;
        if (err > g.max_m) {
          g.max_m = err;
          g.worst = sat + " at " + format_gpst(d.epochs[k]);
        }
        EXPECT_LT(err, eccentric ? kLeaveOneOutEccentricTol_m : kLeaveOneOutTol_m)
            << sat << " at " << format_gpst(d.epochs[k]);
      }
    }
    for (const auto& [name, g] : groups) {
      std::printf("[ info     ] %s leave-one-out, %s: %d cases, max %.4f m (%s), RMS %.4f m\n", rel, name.c_str(),
                  g.n, g.max_m, g.worst.c_str(), std::sqrt(g.sum_sq / g.n));
    }
    EXPECT_GT(groups["GPS"].n, 0);
  }
}

TEST(Sp3Orbit, TooFewEpochsForTheOrderNamesTheFile) {
  // A file of fewer epochs than the interpolation needs is the file's fault, not of one line:
  // the error names the file and the count (the SP3 fuzzer's finding: it said "order = 10").
  NAVMC_REQUIRE_SHARED_DATA(path, kIgs);
  Sp3Data d = parse_sp3(read_text(path), "short.sp3");
  while (d.epochs.size() > 10) d = without_epoch(d, d.epochs.size() - 1);
  try {
    const Sp3Orbit orbit(d);
    ADD_FAILURE() << "10 epochs accepted for an order-10 interpolation";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("short.sp3: epochs = 10: are too few", 0), 0u) << e.what();
  }
}

TEST(Sp3Orbit, AtAnEpochReturnsTheSample) {
  NAVMC_REQUIRE_SHARED_DATA(path, kGrg);
  const Sp3Data d = parse_sp3(read_text(path), "GRG.SP3");
  const Sp3Orbit orbit(d);
  constexpr double kAtEpochTol_m = 1e-6;  // L_j(t_i) = δ_ij and the rotation is the identity there
  for (std::size_t s = 0; s < d.satellites.size(); ++s) {
    for (std::size_t k = 0; k < d.epochs.size(); ++k) {
      const std::optional<SatState> st = orbit.state(static_cast<int>(s), d.epochs[k]);
      ASSERT_TRUE(st.has_value());
      EXPECT_LT((st->r_es_e - d.r_e_m[s][k]).norm(), kAtEpochTol_m);
      if (std::isfinite(d.clock_s[s][k])) {
        EXPECT_EQ(st->clock_s, d.clock_s[s][k]);
      }
    }
  }
}

TEST(Sp3Orbit, VelocityMatchesCentralDifferenceOfPosition) {
  // Central difference with h = 0.5 s: truncation h²/6 |d³r/dt³| ≈ 0.04 × 1e-4 m/s³ ≈ 4e-6 m/s,
  // rounding 2.7e7 m × 1e-16 / 0.5 s ≈ 1e-8 m/s; the query points stay 150 s away from the
  // window switches (epoch midpoints), so t ± h use the same polynomial.
  constexpr double kH_s = 0.5;
  constexpr double kVelocityTol_mps = 1e-4;
  for (const char* rel : {kIgs, kGrg}) {
    NAVMC_REQUIRE_SHARED_DATA(path, rel);
    const Sp3Data d = parse_sp3(read_text(path), rel);
    const Sp3Orbit orbit(d);
    double max_dev = 0.0, min_speed = 1e9, max_speed = 0.0;
    for (std::size_t s = 0; s < d.satellites.size(); ++s) {
      for (std::size_t k = 0; k + 1 < d.epochs.size(); k += 5) {
        const GpsTime t = add_seconds(d.epochs[k], 300.0);
        const auto st = orbit.state(static_cast<int>(s), t);
        const auto plus = orbit.state(static_cast<int>(s), add_seconds(t, kH_s));
        const auto minus = orbit.state(static_cast<int>(s), add_seconds(t, -kH_s));
        ASSERT_TRUE(st && plus && minus);
        const Vec3 numeric = (plus->r_es_e - minus->r_es_e) / (2.0 * kH_s);
        max_dev = std::max(max_dev, (st->v_es_e - numeric).norm());
        min_speed = std::min(min_speed, st->v_es_e.norm());
        max_speed = std::max(max_speed, st->v_es_e.norm());
      }
    }
    std::printf("[ info     ] %s velocity vs central difference: max %.2e m/s; ECEF speeds %.0f..%.0f m/s\n", rel,
                max_dev, min_speed, max_speed);
    EXPECT_LT(max_dev, kVelocityTol_mps);
    // MEO satellites (GPS, Galileo, GLONASS) move at 1.5-4 km/s relative to ECEF.
    EXPECT_GT(min_speed, 1000.0);
    EXPECT_LT(max_speed, 4500.0);
  }
}

/// A synthetic SP3 data set: one satellite "G01" with position `r(t)` [m] at `n` epochs 900 s apart.
Sp3Data synthetic(std::size_t n, const std::function<Vec3(double)>& r) {
  Sp3Data d;
  d.file_name = "synthetic";
  d.interval_s = 900.0;
  d.satellites = {"G01"};
  d.r_e_m.resize(1);
  d.clock_s.resize(1);
  for (std::size_t k = 0; k < n; ++k) {
    const double t_s = 900.0 * static_cast<double>(k);
    d.epochs.push_back(GpsTime::from_week_tow(2111, 345600.0 + t_s));
    d.r_e_m[0].push_back(r(t_s));
    d.clock_s[0].push_back(1e-4 + 1e-9 * t_s);
  }
  return d;
}

TEST(Sp3Orbit, PointFixedInEcefStaysFixedWithZeroVelocity) {
  // A fixed ECEF point, seen from an inertial frame, moves on a circle (ω_ie × r ≈ 1.6 km/s at
  // GPS radius): its rotated samples are what is interpolated, so this checks the rotation's
  // sign and the conversion back to ECEF velocity. Interpolating a circle arc of ±ω·5·900 s =
  // ±0.33 rad with degree 10 leaves ~(0.33)^11/11! × r ≈ 1e-6 m; a wrong sign gives km and km/s.
  constexpr double kFixedPointTol_m = 1e-4;
  constexpr double kFixedPointVelTol_mps = 1e-6;
  const Vec3 r0(15.0e6, -12.0e6, 17.0e6);
  const Sp3Orbit orbit(synthetic(24, [&](double) { return r0; }));
  double max_dr = 0.0, max_v = 0.0;
  for (double t_s = 0.0; t_s <= 23.0 * 900.0; t_s += 137.0) {
    const auto st = orbit.state(0, GpsTime::from_week_tow(2111, 345600.0 + t_s));
    ASSERT_TRUE(st.has_value());
    max_dr = std::max(max_dr, (st->r_es_e - r0).norm());
    max_v = std::max(max_v, st->v_es_e.norm());
  }
  std::printf("[ info     ] fixed ECEF point: max position error %.2e m, max speed %.2e m/s\n", max_dr, max_v);
  EXPECT_LT(max_dr, kFixedPointTol_m);
  EXPECT_LT(max_v, kFixedPointVelTol_mps);
}

TEST(Sp3Orbit, ClockIsLinearBetweenEpochs) {
  const Sp3Orbit orbit(synthetic(24, [](double) { return Vec3(2.0e7, 1.0e7, 1.0e7); }));
  const auto st = orbit.state(0, GpsTime::from_week_tow(2111, 345600.0 + 900.0 * 3 + 450.0));
  ASSERT_TRUE(st.has_value());
  EXPECT_NEAR(st->clock_s, 1e-4 + 1e-9 * 3150.0, 1e-18);
  EXPECT_NEAR(st->clock_drift_sps, 1e-9, 1e-20);

  NAVMC_REQUIRE_SHARED_DATA(path, kIgs);
  const Sp3Data d = parse_sp3(read_text(path), "igs15904.sp3");
  const Sp3Orbit grg(d);
  // G25 (clocks missing at epochs 1-36, 40, 41, 43 of 96): find an epoch with a clock whose successor is missing.
  const auto s = static_cast<std::size_t>(d.index_of("G25"));
  std::size_t k = 0;
  while (k + 1 < d.epochs.size() && !(std::isfinite(d.clock_s[s][k]) && std::isnan(d.clock_s[s][k + 1]))) ++k;
  ASSERT_LT(k + 1, d.epochs.size());
  const auto at = grg.state(static_cast<int>(s), d.epochs[k]);
  ASSERT_TRUE(at.has_value());
  EXPECT_EQ(at->clock_s, d.clock_s[s][k]);     // the sample itself
  EXPECT_TRUE(std::isnan(at->clock_drift_sps));  // no slope to a missing clock
  const auto between = grg.state(static_cast<int>(s), add_seconds(d.epochs[k], 450.0));
  ASSERT_TRUE(between.has_value());            // the orbit is still there
  EXPECT_TRUE(std::isnan(between->clock_s));
  // Midway between two good clocks: their mean.
  const auto g02 = static_cast<std::size_t>(d.index_of("G02"));
  const auto mid = grg.gps_state(2, add_seconds(d.epochs[10], 450.0));
  ASSERT_TRUE(mid.has_value());
  EXPECT_NEAR(mid->clock_s, 0.5 * (d.clock_s[g02][10] + d.clock_s[g02][11]), 1e-18);
}

TEST(Sp3Orbit, OutOfRangeMissingDataAndBadOrder) {
  NAVMC_REQUIRE_SHARED_DATA(path, kIgs);
  const Sp3Data d = parse_sp3(read_text(path), "igs15904.sp3");
  const Sp3Orbit orbit(d);
  const GpsTime first = d.epochs.front(), last = d.epochs.back();
  EXPECT_FALSE(orbit.state(1, GpsTime{first.ns - 1}).has_value());
  EXPECT_FALSE(orbit.state(1, GpsTime{last.ns + 1}).has_value());
  ASSERT_TRUE(orbit.state(1, first).has_value());
  ASSERT_TRUE(orbit.state(1, last).has_value());
  EXPECT_EQ(orbit.state(1, last)->r_es_e, d.r_e_m[1].back());
  EXPECT_FALSE(orbit.state(-1, first).has_value());
  EXPECT_FALSE(orbit.state(32, first).has_value());
  EXPECT_FALSE(orbit.gps_state(0, first).has_value());
  EXPECT_FALSE(orbit.gps_state(33, first).has_value());
  ASSERT_TRUE(orbit.gps_state(2, first).has_value());
  EXPECT_EQ(orbit.gps_state(2, first)->r_es_e, d.r_e_m[1][0]);
  // G01 (clock missing all day): the orbit is returned, the clock is NaN.
  const auto g01 = orbit.gps_state(1, add_seconds(first, 1000.0));
  ASSERT_TRUE(g01.has_value());
  EXPECT_TRUE(std::isnan(g01->clock_s));

  // A missing position makes every window that contains it unusable, and only those.
  Sp3Data holed = d;
  holed.r_e_m[1][40] = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  const Sp3Orbit h(holed);
  EXPECT_FALSE(h.state(1, d.epochs[40]).has_value());
  EXPECT_FALSE(h.state(1, add_seconds(d.epochs[44], 300.0)).has_value());  // window 39..49
  EXPECT_TRUE(h.state(1, add_seconds(d.epochs[46], 300.0)).has_value());   // window 41..51
  EXPECT_TRUE(h.state(2, d.epochs[40]).has_value());

  EXPECT_THROW((void)Sp3Orbit(d, 0), ConfigError);
  EXPECT_THROW((void)Sp3Orbit(d, kSp3MaxOrder + 1), ConfigError);
  EXPECT_NO_THROW((void)Sp3Orbit(d, kSp3MaxOrder));
  Sp3Data short_data = d;
  short_data.epochs.resize(10);
  for (auto& r : short_data.r_e_m) r.resize(10);
  for (auto& c : short_data.clock_s) c.resize(10);
  EXPECT_THROW((void)Sp3Orbit(short_data, 10), ConfigError);
  EXPECT_NO_THROW((void)Sp3Orbit(short_data, 9));
  Sp3Data ragged = d;
  ragged.r_e_m[3].pop_back();
  EXPECT_THROW((void)Sp3Orbit(ragged, 10), ConfigError);
}

// =====================================================================================
// Randomized mutation: success or DataFileError, nothing else
// =====================================================================================

constexpr std::uint64_t kMutationSeed = 20100701;  // the 2010 data day; fixed once
constexpr int kMutationsPerFile = 1000;            // × 2 files per parser

std::size_t count_lines(const std::string& text) { return split(text).size(); }

/// 1-3 random edits of `text`: a byte changed (to anything or to a likely character), a line
/// deleted / duplicated / swapped with another, bytes inserted, the text cut.
std::string mutate(std::string text, std::mt19937_64& rng) {
  auto uniform = [&](std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng); };
  static const std::string kLikely = "0123456789 .-+DdEeGRCEJSX*P#%+/\t\r\n";
  const std::size_t n_edits = 1 + uniform(3);
  for (std::size_t e = 0; e < n_edits; ++e) {
    if (text.empty()) break;
    std::vector<std::string> lines = split(text);
    switch (uniform(8)) {
      case 0: text[uniform(text.size())] = static_cast<char>(uniform(256)); break;
      case 1:
      case 2: text[uniform(text.size())] = kLikely[uniform(kLikely.size())]; break;
      case 3:
        lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(uniform(lines.size())));
        text = join(lines);
        break;
      case 4: {
        const std::size_t i = uniform(lines.size());
        lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(i), lines[i]);
        text = join(lines);
        break;
      }
      case 5: std::swap(lines[uniform(lines.size())], lines[uniform(lines.size())]); text = join(lines); break;
      case 6: {
        std::string ins;
        for (std::size_t k = 0, m = 1 + uniform(8); k < m; ++k) ins += static_cast<char>(uniform(256));
        text.insert(uniform(text.size() + 1), ins);
        break;
      }
      default: text.resize(uniform(text.size() + 1)); break;
    }
  }
  return text;
}

struct MutationTally {
  int ok = 0, data_errors = 0;
};

template <class Parse, class Check>
void run_mutations(const std::string& base, const std::string& name, std::mt19937_64& rng, MutationTally& tally,
                   Parse parse, Check check_success) {
  ASSERT_NO_THROW(parse(base, name)) << name << ": the unmutated base must parse";
  for (int i = 0; i < kMutationsPerFile; ++i) {
    const std::string text = mutate(base, rng);
    const auto n_lines = static_cast<int>(count_lines(text));
    try {
      check_success(parse(text, name));
      ++tally.ok;
    } catch (const DataFileError& e) {
      ++tally.data_errors;
      EXPECT_EQ(std::string(e.what()).rfind(name, 0), 0u) << e.what();
      EXPECT_TRUE(e.line() >= 0 && e.line() <= n_lines) << "mutation " << i << ": " << e.what() << " (" << n_lines
                                                         << " lines)";
      EXPECT_FALSE(e.rule().empty());
    } catch (const std::exception& e) {
      ADD_FAILURE() << name << " mutation " << i << ": exception other than DataFileError: " << e.what();
    } catch (...) {
      ADD_FAILURE() << name << " mutation " << i << ": non-std exception";
    }
  }
}

/// The header and the first records of each system of a RINEX 3 mixed file.
std::string rinex3_sample(const std::string& text, std::size_t header_lines, int per_system) {
  const std::vector<std::string> l = split(text);
  std::vector<std::string> out(l.begin(), l.begin() + static_cast<std::ptrdiff_t>(header_lines));
  std::map<char, int> taken;
  bool keep = false;
  for (std::size_t i = header_lines; i < l.size(); ++i) {
    if (!l[i].empty() && l[i][0] != ' ') keep = taken[l[i][0]]++ < per_system;
    if (keep) out.push_back(l[i]);
  }
  return join(out);
}

/// The header and the first `n` epochs of an SP3 file, with the epoch count set to `n`.
std::string sp3_sample(const std::string& text, int n) {
  std::size_t cut = 0;
  for (int k = 0; k <= n; ++k) cut = find_line(text, "*  ", cut + 1);
  char count[8];
  std::snprintf(count, sizeof count, "%7d", n);
  return with_columns(first_lines(text, cut - 1), 1, 32, count) + "EOF\n";
}

TEST(ParserMutation, RinexNavGivesSuccessOrDataFileError) {
  NAVMC_REQUIRE_SHARED_DATA(p2, kBrdc);
  NAVMC_REQUIRE_SHARED_DATA(p3, kMojn);
  std::mt19937_64 rng(kMutationSeed);
  MutationTally tally;
  auto parse = [](const std::string& t, const std::string& n) { return parse_rinex_nav(t, n); };
  auto check = [](const RinexNavData& nav) {
    for (const LnavEphemeris& e : nav.gps) {
      EXPECT_TRUE(e.prn >= 1 && e.prn <= 32);
      EXPECT_LE(std::abs(seconds_between(e.toe, e.toc)), kHalfWeek_s);
    }
  };
  run_mutations(first_lines(read_text(p2), 8 + 8 * 30), "brdc_sample.10n", rng, tally, parse, check);
  run_mutations(rinex3_sample(read_text(p3), 208, 3), "mojn_sample.rnx", rng, tally, parse, check);
  std::printf("[ info     ] RINEX mutations: %d parsed, %d DataFileError\n", tally.ok, tally.data_errors);
  EXPECT_GT(tally.ok, 0);
  EXPECT_GT(tally.data_errors, 0);
}

TEST(ParserMutation, Sp3GivesSuccessOrDataFileError) {
  NAVMC_REQUIRE_SHARED_DATA(pi, kIgs);
  NAVMC_REQUIRE_SHARED_DATA(pg, kGrg);
  std::mt19937_64 rng(kMutationSeed + 1);
  MutationTally tally;
  auto parse = [](const std::string& t, const std::string& n) { return parse_sp3(t, n); };
  auto check = [](const Sp3Data& d) {
    for (std::size_t k = 1; k < d.epochs.size(); ++k) EXPECT_LT(d.epochs[k - 1], d.epochs[k]);
    // A parsed file is always usable by the interpolator (or rejected by it as too short).
    if (d.epochs.size() >= 2) {
      const Sp3Orbit orbit(d, static_cast<int>(std::min<std::size_t>(10, d.epochs.size() - 1)));
      for (std::size_t s = 0; s < d.satellites.size(); ++s) {
        (void)orbit.state(static_cast<int>(s), add_seconds(d.epochs.front(), 100.0));
      }
    }
  };
  run_mutations(sp3_sample(read_text(pi), 6), "igs_sample.sp3", rng, tally, parse, check);
  run_mutations(sp3_sample(read_text(pg), 3), "grg_sample.sp3", rng, tally, parse, check);
  std::printf("[ info     ] SP3 mutations: %d parsed, %d DataFileError\n", tally.ok, tally.data_errors);
  EXPECT_GT(tally.ok, 0);
  EXPECT_GT(tally.data_errors, 0);
}

}  // namespace
}  // namespace navmc::gnss
