/// @file rinex_nav.cpp
/// RINEX 2.xx / 3.00–3.05 navigation-file reader (GPS LNAV records; other systems skipped).
///
/// Layout (RINEX 2.11 Table A4, RINEX 3.05 Tables A6–A16), 0-based columns:
///  - header: label in columns 60–79; version F9.2 at 0, file type at 20, system (v3) at 40;
///  - RINEX 2 record, first line: PRN I2 at 0, yy mm dd hh mi (I2 at 3, 6, 9, 12, 15), seconds
///    F5.1 at 17, then 3 D19.12 at 22; seven more lines 3X,4D19.12 (fields at 3, 22, 41, 60);
///  - RINEX 3 record, first line: system letter at 0, PRN I2 at 1, yyyy at 4, mm dd hh mi ss
///    (I2 at 9, 12, 15, 18, 21), then 3 D19.12 at 23; further lines 4X,4D19.12 (fields at 4,
///    23, 42, 61). Record lengths: G/E/C/J/I 8 lines, R 4 lines (5 in 3.05), S 4 lines.
/// Records of other systems are checked as strictly as GPS ones (line structure, epoch,
/// every field blank or a number) and then skipped.

#include "gnss/rinex_nav.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <system_error>

#include "core/error.hpp"
#include "gnss/text_fields.hpp"

namespace navmc::gnss {
namespace {

using text::column;
using text::is_blank;
using text::parse_int;
using text::quoted;
using text::split_lines;
using text::trim;

constexpr std::size_t kFieldWidth = 19;     // D19.12
constexpr int kGpsRecordLines = 8;
constexpr int kMaxGpsPrnInFile = 32;        // LnavEphemeris: PRN 1..32 (G01..G32)
constexpr int kMaxWeek = 9999;              // [-] GPS week sanity bound (year ~2171)
constexpr int kMinYear = 1980;              // GPS time starts 1980-01-06
constexpr int kMaxYear = 2200;              // keeps GpsTime's int64 ns far from overflow
constexpr double kMaxFitInterval_h = 168.0; // [h] a week: LNAV fit intervals are 4 h to a few days
constexpr double kMaxTransmissionTime_s = 1e9;  // [s] |time of week|: 0.999999999999E+09 marks "unknown"

/// Field names of the 31 numeric fields of a GPS record, in file order.
constexpr std::array<const char*, 31> kGpsFieldNames{
    "af0",         "af1",          "af2",                                        // line 1
    "IODE",        "Crs",          "Delta n",   "M0",                            // line 2
    "Cuc",         "e",            "Cus",       "sqrt(A)",                       // line 3
    "toe",         "Cic",          "OMEGA0",    "Cis",                           // line 4
    "i0",          "Crc",          "omega",     "OMEGA DOT",                     // line 5
    "IDOT",        "codes on L2",  "GPS week",  "L2 P flag",                     // line 6
    "SV accuracy", "SV health",    "TGD",       "IODC",                          // line 7
    "transmission time", "fit interval", "spare", "spare"};                      // line 8
/// First field index that may be blank: the fit interval and the spares of the last line.
constexpr std::size_t kFirstOptionalField = 28;








struct Epoch {
  int year = 0, month = 0, day = 0, hour = 0, minute = 0;
  double second = 0.0;
};

std::string label_of(std::string_view line) {
  std::string_view l = column(line, 60, 20);
  while (!l.empty() && l.back() == ' ') l.remove_suffix(1);
  return std::string(l);
}

/// The parse of one file: the text's lines and the error context.
class NavParser {
 public:
  NavParser(std::string_view text, const std::string& file_name)
      : file_(file_name), lines_(split_lines(text)) {}

  RinexNavData run();

 private:
  [[noreturn]] void fail(std::size_t line_index, const std::string& rule) const {
    throw DataFileError(file_, static_cast<int>(line_index + 1), rule);
  }
  [[noreturn]] void fail_at_line(int line_no, const std::string& rule) const {
    throw DataFileError(file_, line_no, rule);
  }

  std::size_t parse_header(RinexNavData& out);
  std::array<double, 4> header_floats(std::size_t li, std::size_t first_col, const char* what) const;
  Epoch parse_epoch(std::size_t li, const std::string& sat) const;
  GpsTime check_epoch(std::size_t li, const std::string& sat, const Epoch& e) const;
  /// The D19.12 field at column `col` of line `li` (0-based): nullopt when blank; an error when
  /// cut short by the end of the line or not a number. `number_on_line` (1-based) and `name`
  /// are for the message.
  std::optional<double> record_field(std::size_t li, std::size_t col, int number_on_line, const char* name,
                                     const std::string& sat) const;
  void parse_gps(std::size_t first, int prn, RinexNavData& out) const;
  void check_other(std::size_t first, int n_lines, const std::string& sat) const;
  int record_lines(char sys, std::size_t li) const;

  const std::string& file_;
  std::vector<std::string_view> lines_;
  int major_ = 0;            // 2 or 3
  double version_ = 0.0;
  std::size_t indent_ = 0;   // blank columns before the fields of continuation lines
  std::size_t first_col_ = 0; // column of the first field of a record's first line
};

std::array<double, 4> NavParser::header_floats(std::size_t li, std::size_t first_col, const char* what) const {
  std::array<double, 4> v{};
  for (std::size_t k = 0; k < 4; ++k) {
    const std::string_view f = column(lines_[li], first_col + 12 * k, 12);
    const std::optional<double> x = parse_rinex_float(f);
    if (!x) fail(li, std::string(what) + " coefficient " + std::to_string(k + 1) + " is not a number: " + quoted(f));
    v[k] = *x;
  }
  return v;
}

std::size_t NavParser::parse_header(RinexNavData& out) {
  if (lines_.empty()) throw DataFileError(file_, 0, "empty file");
  const std::string_view first = lines_[0];
  if (label_of(first) != "RINEX VERSION / TYPE") {
    fail(0, "first line is not 'RINEX VERSION / TYPE' (label in columns 61-80)");
  }
  const std::string_view vfield = column(first, 0, 9);
  const std::optional<double> version = parse_rinex_float(vfield);
  if (!version) fail(0, "RINEX version is not a number: " + quoted(vfield));
  constexpr double kVersionEps = 1e-6;  // versions are written with two decimals
  if (*version >= 2.0 - kVersionEps && *version < 3.0 - kVersionEps) {
    major_ = 2;
  } else if (*version >= 3.0 - kVersionEps && *version <= 3.05 + kVersionEps) {
    major_ = 3;
  } else {
    fail(0, "unsupported RINEX version " + std::string(trim(vfield)) + " (supported: 2.xx and 3.00-3.05)");
  }
  version_ = *version;
  out.version = *version;
  indent_ = major_ == 2 ? 3 : 4;
  first_col_ = major_ == 2 ? 22 : 23;

  const char type = first.size() > 20 ? first[20] : ' ';
  if (major_ == 2) {
    if (type != 'N') {
      fail(0, "not a GPS navigation file (RINEX 2 file type " + quoted(std::string_view(&type, 1)) +
                  ", expected 'N')");
    }
  } else {
    if (type != 'N') {
      fail(0, "not a navigation file (file type " + quoted(std::string_view(&type, 1)) + ", expected 'N')");
    }
    const char sys = first.size() > 40 ? first[40] : ' ';
    if (std::string_view(" GRECJISM").find(sys) == std::string_view::npos) {
      fail(0, "unknown satellite system " + quoted(std::string_view(&sys, 1)) + " in the header");
    }
  }

  std::optional<std::array<double, 4>> alpha, beta;
  for (std::size_t li = 1; li < lines_.size(); ++li) {
    const std::string label = label_of(lines_[li]);
    if (label == "END OF HEADER") {
      if (alpha && beta) out.klobuchar = KlobucharCoefficients{*alpha, *beta};
      return li + 1;
    }
    if (label == "ION ALPHA") {
      alpha = header_floats(li, 2, "ION ALPHA");
    } else if (label == "ION BETA") {
      beta = header_floats(li, 2, "ION BETA");
    } else if (label == "IONOSPHERIC CORR") {
      const std::string_view kind = column(lines_[li], 0, 4);
      if (kind == "GPSA") alpha = header_floats(li, 5, "GPSA");
      if (kind == "GPSB") beta = header_floats(li, 5, "GPSB");
    } else if (label == "LEAP SECONDS") {
      const std::string_view f = column(lines_[li], 0, 6);
      const std::optional<int> n = parse_int(f);
      if (!n) fail(li, "LEAP SECONDS is not an integer: " + quoted(f));
      out.leap_seconds = *n;
    }
  }
  fail(lines_.size() - 1, "missing END OF HEADER");
}

Epoch NavParser::parse_epoch(std::size_t li, const std::string& sat) const {
  const std::string_view l = lines_[li];
  auto int_at = [&](std::size_t col, std::size_t len, const char* what) {
    const std::string_view f = column(l, col, len);
    const std::optional<int> v = parse_int(f);
    if (!v) fail(li, sat + " epoch " + what + " is not an integer: " + quoted(f));
    return *v;
  };
  Epoch e;
  if (major_ == 2) {
    const int yy = int_at(3, 2, "year");
    if (yy < 0 || yy > 99) fail(li, sat + " epoch year " + std::to_string(yy) + " is not two digits");
    e.year = yy >= 80 ? 1900 + yy : 2000 + yy;  // RINEX 2: 80-99 -> 19xx, 00-79 -> 20xx
    e.month = int_at(6, 2, "month");
    e.day = int_at(9, 2, "day");
    e.hour = int_at(12, 2, "hour");
    e.minute = int_at(15, 2, "minute");
    const std::string_view sf = column(l, 17, 5);
    const std::optional<double> s = parse_rinex_float(sf);
    if (!s) fail(li, sat + " epoch second is not a number: " + quoted(sf));
    e.second = *s;
  } else {
    e.year = int_at(4, 4, "year");
    e.month = int_at(9, 2, "month");
    e.day = int_at(12, 2, "day");
    e.hour = int_at(15, 2, "hour");
    e.minute = int_at(18, 2, "minute");
    e.second = int_at(21, 2, "second");
  }
  return e;
}

GpsTime NavParser::check_epoch(std::size_t li, const std::string& sat, const Epoch& e) const {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02d %02d:%02d:%g", e.year, e.month, e.day, e.hour, e.minute,
                e.second);
  const bool ok = e.year >= kMinYear && e.year <= kMaxYear && text::valid_date(e.year, e.month, e.day) &&
                  e.hour >= 0 && e.hour <= 23 && e.minute >= 0 &&
                  e.minute <= 59 && e.second >= 0.0 && e.second < 60.0;
  if (!ok) fail(li, sat + " epoch " + buf + " is not a valid date (years " + std::to_string(kMinYear) + "-" +
                        std::to_string(kMaxYear) + ")");
  return GpsTime::from_calendar(e.year, e.month, e.day, e.hour, e.minute, e.second);
}

std::optional<double> NavParser::record_field(std::size_t li, std::size_t col, int number_on_line,
                                              const char* name, const std::string& sat) const {
  const std::string_view l = lines_[li];
  const std::string_view f = column(l, col, kFieldWidth);
  if (is_blank(f)) return std::nullopt;
  auto what = [&] { return sat + " field " + std::to_string(number_on_line) + " (" + name + ")"; };
  if (f.size() < kFieldWidth) fail(li, what() + " is cut short by the end of the line: " + quoted(f));
  const std::optional<double> v = parse_rinex_float(f);
  if (!v) fail(li, what() + " is not a number: " + quoted(f));
  return v;
}

int NavParser::record_lines(char sys, std::size_t li) const {
  switch (sys) {
    case 'G': case 'E': case 'C': case 'J': case 'I':
      return 8;
    case 'R':
      return version_ >= 3.05 - 1e-6 ? 5 : 4;  // RINEX 3.05 adds the GLONASS status line
    case 'S':
      return 4;
    default:
      break;
  }
  if (sys == ' ') fail(li, "expected the first line of a record (system letter and PRN in columns 1-3)");
  fail(li, "unknown satellite system " + quoted(std::string_view(&sys, 1)));
}

void NavParser::check_other(std::size_t first, int n_lines, const std::string& sat) const {
  (void)check_epoch(first, sat, parse_epoch(first, sat));
  for (int k = 0; k < 3; ++k) {
    (void)record_field(first, first_col_ + kFieldWidth * static_cast<std::size_t>(k), k + 1, "orbit field", sat);
  }
  for (int ln = 1; ln < n_lines; ++ln) {
    const std::size_t li = first + static_cast<std::size_t>(ln);
    for (int k = 0; k < 4; ++k) {
      (void)record_field(li, indent_ + kFieldWidth * static_cast<std::size_t>(k), k + 1, "orbit field", sat);
    }
  }
}

void NavParser::parse_gps(std::size_t first, int prn, RinexNavData& out) const {
  const std::string sat = gps_sat_id(prn);
  const GpsTime toc = check_epoch(first, sat, parse_epoch(first, sat));

  std::array<double, 31> f{};
  std::array<std::size_t, 31> line_of{};
  std::size_t idx = 0;
  for (int k = 0; k < 3; ++k, ++idx) {
    line_of[idx] = first;
    const std::optional<double> v =
        record_field(first, first_col_ + kFieldWidth * static_cast<std::size_t>(k), k + 1, kGpsFieldNames[idx], sat);
    if (!v) fail(first, sat + " field " + std::to_string(k + 1) + " (" + kGpsFieldNames[idx] + ") is blank");
    f[idx] = *v;
  }
  for (int ln = 1; ln < kGpsRecordLines; ++ln) {
    const std::size_t li = first + static_cast<std::size_t>(ln);
    for (int k = 0; k < 4; ++k, ++idx) {
      line_of[idx] = li;
      const std::optional<double> v =
          record_field(li, indent_ + kFieldWidth * static_cast<std::size_t>(k), k + 1, kGpsFieldNames[idx], sat);
      if (!v && idx < kFirstOptionalField) {
        fail(li, sat + " field " + std::to_string(k + 1) + " (" + kGpsFieldNames[idx] + ") is blank");
      }
      f[idx] = v.value_or(0.0);
    }
  }

  // Integer-valued fields: integral and within the range of their bits in the message.
  auto integer = [&](std::size_t i, int lo, int hi) {
    const double v = f[i];
    if (!(v >= lo && v <= hi) || v != std::floor(v)) {
      fail(line_of[i], sat + " " + kGpsFieldNames[i] + " = " + to_error_string(v) + " is not an integer in " +
                           std::to_string(lo) + ".." + std::to_string(hi));
    }
    return static_cast<int>(v);
  };

  LnavEphemeris e;
  e.prn = prn;
  e.toc = toc;
  e.af0_s = f[0];
  e.af1_sps = f[1];
  e.af2_sps2 = f[2];
  e.iode = integer(3, 0, 255);         // 8 bits (IS-GPS-200 §20.3.4.4)
  e.crs_m = f[4];
  e.delta_n_rps = f[5];
  e.m0_rad = f[6];
  e.cuc_rad = f[7];
  e.e = f[8];
  e.cus_rad = f[9];
  e.sqrt_a_sqrtm = f[10];
  e.toe_s = f[11];
  e.cic_rad = f[12];
  e.omega0_rad = f[13];
  e.cis_rad = f[14];
  e.i0_rad = f[15];
  e.crc_m = f[16];
  e.omega_rad = f[17];
  e.omega_dot_rps = f[18];
  e.idot_rps = f[19];
  e.codes_l2 = f[20];
  int week = integer(21, 0, kMaxWeek);  // continuous GPS week (RINEX >= 2.10)
  e.l2p_flag = f[22];
  e.sv_accuracy_m = f[23];
  e.health = integer(24, 0, 63);        // 6 bits
  e.tgd_s = f[25];
  e.iodc = integer(26, 0, 1023);        // 10 bits
  e.transmission_tow_s = f[27];
  // Seconds of the week, a little outside it near a week's turn, or RINEX's "unknown" (1e9):
  // beyond that it is no time (and would leave GpsTime's range).
  if (!(std::abs(f[27]) <= kMaxTransmissionTime_s)) {
    fail(line_of[27], sat + " transmission time = " + to_error_string(f[27]) + " s is not within +-" +
                          to_error_string(kMaxTransmissionTime_s) + " s");
  }
  // RINEX: fit interval 0 = "not known"; for LNAV that is the nominal 4 h (IS-GPS-200 §20.3.4.4).
  // Beyond a week it is no fit interval (and toe +- fit/2 would leave GpsTime's range).
  if (!(f[28] >= 0.0 && f[28] <= kMaxFitInterval_h)) {
    fail(line_of[28], sat + " fit interval = " + to_error_string(f[28]) + " h is not in 0.." +
                          to_error_string(kMaxFitInterval_h) + " h");
  }
  e.fit_interval_h = f[28] == 0.0 ? 4.0 : f[28];
  e.source_line = static_cast<int>(first + 1);

  if (!(e.toe_s >= 0.0 && e.toe_s < static_cast<double>(kSecondsPerWeek))) {
    fail(line_of[11], sat + " toe = " + to_error_string(e.toe_s) + " s is not a time of week (0 <= toe < 604800)");
  }
  // The week refers to the transmission time; place toe within half a week of toc.
  GpsTime toe = GpsTime::from_week_tow(week, e.toe_s);
  const double d = seconds_between(toe, toc);
  if (d > kHalfWeek_s) {
    --week;
  } else if (d < -kHalfWeek_s) {
    ++week;
  }
  toe = GpsTime::from_week_tow(week, e.toe_s);
  if (std::abs(seconds_between(toe, toc)) > kHalfWeek_s) {
    fail(line_of[21], sat + " GPS week " + to_error_string(f[21]) + " is inconsistent with the epoch (toc in week " +
                          std::to_string(toc.week()) + ")");
  }
  e.toe = toe;
  e.toe_week = week;
  out.gps.push_back(e);
}

RinexNavData NavParser::run() {
  RinexNavData out;
  out.file_name = file_;
  std::size_t li = parse_header(out);
  out.gps.reserve((lines_.size() - li) / kGpsRecordLines + 1);

  while (li < lines_.size()) {
    const std::string_view l = lines_[li];
    if (is_blank(l)) {  // tolerated between records (e.g. a trailing empty line)
      ++li;
      continue;
    }
    char sys = 'G';
    int prn = 0;
    std::string sat;
    if (major_ == 2) {
      const std::string_view pf = column(l, 0, 2);
      if (is_blank(pf)) fail(li, "expected the first line of a record (PRN in columns 1-2)");
      const std::optional<int> p = parse_int(pf);
      if (!p) fail(li, "PRN is not an integer: " + quoted(pf));
      prn = *p;
      sat = gps_sat_id(prn);
    } else {
      sys = l[0];
      (void)record_lines(sys, li);  // rejects unknown letters
      std::string digits(column(l, 1, 2));
      if (!digits.empty() && digits[0] == ' ') digits[0] = '0';  // "G 1" -> G01
      const std::optional<int> p = digits.size() == 2 && digits[1] != ' ' ? parse_int(digits) : std::nullopt;
      if (!p || *p < 0) fail(li, "satellite number is not two digits: " + quoted(column(l, 0, 3)));
      prn = *p;
      sat = std::string(1, sys) + digits;
    }
    const int n_lines = major_ == 2 ? kGpsRecordLines : record_lines(sys, li);
    // Every following line of the record must be a continuation line (leading blanks).
    for (int k = 1; k < n_lines; ++k) {
      const std::size_t lk = li + static_cast<std::size_t>(k);
      if (lk >= lines_.size() || !is_blank(column(lines_[lk], 0, indent_))) {
        fail_at_line(static_cast<int>(lk),  // 1-based number of the record's last line present
                     "truncated record for " + sat + " (expected " + std::to_string(n_lines) + " lines, got " +
                         std::to_string(k) + ")");
      }
    }
    if (sys == 'G') {
      if (prn < 1 || prn > kMaxGpsPrnInFile) {
        fail(li, "GPS PRN " + std::to_string(prn) + " outside 1.." + std::to_string(kMaxGpsPrnInFile));
      }
      parse_gps(li, prn, out);
    } else {
      check_other(li, n_lines, sat);
      ++out.skipped[sys];
    }
    li += static_cast<std::size_t>(n_lines);
  }
  return out;
}

}  // namespace

std::optional<double> parse_rinex_float(std::string_view field) {
  field = trim(field);
  if (field.empty() || field.size() > 64) return std::nullopt;
  char buf[64];
  std::size_t n = 0;
  std::size_t i = 0;
  if (field[0] == '+') {  // std::from_chars takes '-' but not '+'
    if (field.size() < 2 || field[1] == '+' || field[1] == '-') return std::nullopt;
    i = 1;
  }
  for (; i < field.size(); ++i) {
    const char c = field[i];
    buf[n++] = (c == 'D' || c == 'd') ? 'E' : c;
  }
  if (n == 0) return std::nullopt;
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(buf, buf + n, v, std::chars_format::general);
  if (ec != std::errc{} || ptr != buf + n || !std::isfinite(v)) return std::nullopt;
  return v;
}

RinexNavData parse_rinex_nav(std::string_view text, const std::string& file_name) {
  return NavParser(text, file_name).run();
}

}  // namespace navmc::gnss
