/// @file sp3.cpp
/// SP3-c / SP3-d reader and Lagrange interpolation of the orbits.
///
/// Layout (SP3-c, Hilla 2002/2010; SP3-d, Hilla 2016), 0-based columns:
///  - line 1: `#`, version (1), P/V flag (2), start year I4 (3), month/day/hour/minute I2
///    (8, 11, 14, 17), second F11.8 (20), number of epochs I7 (32), data used A5 (40),
///    coordinate system A5 (46), orbit type A3 (52), agency A4 (56);
///  - line 2: `##`, GPS week I4 (3), seconds of week F15.8 (8), epoch interval F14.8 (24);
///  - `+ ` lines: number of satellites I3 (3) on the first, 17 IDs A3 from column 9;
///  - first `%c` line: time system A3 (9);
///  - epoch line `*  `: the same date fields as line 1;
///  - position record `P`: ID A3 (1), x y z F14.6 [km] (4, 18, 32), clock F14.6 [µs] (46).

#include "gnss/sp3.hpp"

#include <algorithm>
#include <array>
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

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kBadClock_us = 999999.0;      // [µs] 999999.999999 marks a missing clock
constexpr double kMaxRecords = 33554432.0;    // 2^25 satellite-epochs (1 GiB of positions and clocks)
constexpr std::size_t kIdsPerPlusLine = 17;
constexpr std::size_t kPositionRecordWidth = 60;  // through the clock field
constexpr std::size_t kEpochLineWidth = 31;       // through the seconds field
constexpr int kMinYear = 1980;
constexpr int kMaxYear = 2200;
constexpr double kStartMatchTol_s = 1e-6;  // ## line (F15.8 s) vs line 1 (F11.8 s): both exact to 10 ns







/// A fixed-point (Fortran F) field: optional '-', digits and one point; no exponent.
std::optional<double> parse_fixed(std::string_view field) {
  field = trim(field);
  if (field.empty()) return std::nullopt;
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(field.data(), field.data() + field.size(), v, std::chars_format::fixed);
  if (ec != std::errc{} || ptr != field.data() + field.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}


/// "G01" from a 3-character SP3 satellite ID ("G01", "G 1", " 01" = GPS); nullopt if malformed.
std::optional<std::string> normalize_id(std::string_view id) {
  if (id.size() != 3) return std::nullopt;
  std::string s(id);
  if (s[0] == ' ') s[0] = 'G';  // SP3-c: a blank system letter means GPS
  if (s[1] == ' ') s[1] = '0';
  if (s[0] < 'A' || s[0] > 'Z' || s[1] < '0' || s[1] > '9' || s[2] < '0' || s[2] > '9') return std::nullopt;
  if (s[1] == '0' && s[2] == '0') return std::nullopt;  // no satellite number 00 ("  0" is list padding)
  return s;
}

int lut_index(const std::string& id) { return (id[0] - 'A') * 100 + (id[1] - '0') * 10 + (id[2] - '0'); }

class Sp3Parser {
 public:
  Sp3Parser(std::string_view text, const std::string& file_name) : file_(file_name), lines_(split_lines(text)) {}
  Sp3Data run();

 private:
  [[noreturn]] void fail(std::size_t li, const std::string& rule) const {
    throw DataFileError(file_, static_cast<int>(li + 1), rule);
  }
  /// The date in columns 3–30 of line `li` (line 1 and epoch lines share the layout).
  GpsTime parse_date(std::size_t li, const char* what) const;
  double fixed_field(std::size_t li, std::size_t col, std::size_t len, const char* what) const;

  const std::string& file_;
  std::vector<std::string_view> lines_;
};

GpsTime Sp3Parser::parse_date(std::size_t li, const char* what) const {
  const std::string_view l = lines_[li];
  auto int_at = [&](std::size_t col, std::size_t len, const char* part) {
    const std::string_view f = column(l, col, len);
    const std::optional<int> v = parse_int(f);
    if (!v) fail(li, std::string(what) + " " + part + " is not an integer: " + quoted(f));
    return *v;
  };
  const int year = int_at(3, 4, "year");
  const int month = int_at(8, 2, "month");
  const int day = int_at(11, 2, "day");
  const int hour = int_at(14, 2, "hour");
  const int minute = int_at(17, 2, "minute");
  const double second = fixed_field(li, 20, 11, (std::string(what) + " second").c_str());
  const bool ok = year >= kMinYear && year <= kMaxYear && text::valid_date(year, month, day) && hour >= 0 &&
                  hour <= 23 && minute >= 0 && minute <= 59 &&
                  second >= 0.0 && second < 60.0;
  if (!ok) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%04d-%02d-%02d %02d:%02d:%g", year, month, day, hour, minute, second);
    fail(li, std::string(what) + " " + buf + " is not a valid date (years " + std::to_string(kMinYear) + "-" +
                 std::to_string(kMaxYear) + ")");
  }
  return GpsTime::from_calendar(year, month, day, hour, minute, second);
}

double Sp3Parser::fixed_field(std::size_t li, std::size_t col, std::size_t len, const char* what) const {
  const std::string_view f = column(lines_[li], col, len);
  const std::optional<double> v = parse_fixed(f);
  if (!v) fail(li, std::string(what) + " is not a number: " + quoted(f));
  return *v;
}

Sp3Data Sp3Parser::run() {
  Sp3Data out;
  out.file_name = file_;
  if (lines_.empty()) throw DataFileError(file_, 0, "empty file");

  // ---- line 1 ----
  const std::string_view l1 = lines_[0];
  if (l1.size() < 2 || l1[0] != '#' || l1[1] == '#') fail(0, "first line is not an SP3 header line ('#c' or '#d')");
  if (l1[1] != 'c' && l1[1] != 'd') {
    fail(0, "unsupported SP3 version " + quoted(l1.substr(0, 2)) + " (supported: SP3-c '#c', SP3-d '#d')");
  }
  out.version = l1[1];
  if (l1.size() < 3 || (l1[2] != 'P' && l1[2] != 'V')) {
    fail(0, "position/velocity flag " + quoted(column(l1, 2, 1)) + " is neither 'P' nor 'V'");
  }
  const GpsTime start = parse_date(0, "start epoch");
  const std::string_view nf = column(l1, 32, 7);
  const std::optional<int> n_epochs = parse_int(nf);
  if (!n_epochs || *n_epochs < 1) fail(0, "number of epochs is not a positive integer: " + quoted(nf));
  out.coordinate_system = std::string(trim(column(l1, 46, 5)));
  out.agency = std::string(trim(column(l1, 56, 4)));

  // ---- line 2 ----
  if (lines_.size() < 2) fail(0, "missing '##' line");
  const std::string_view l2 = lines_[1];
  if (l2.substr(0, std::min<std::size_t>(2, l2.size())) != "##") fail(1, "second line is not the '##' line");
  const std::string_view wf = column(l2, 3, 4);
  const std::optional<int> week = parse_int(wf);
  if (!week || *week < 0 || *week > 9999) fail(1, "GPS week is not an integer in 0..9999: " + quoted(wf));
  const double sow = fixed_field(1, 8, 15, "seconds of week");
  out.interval_s = fixed_field(1, 24, 14, "epoch interval");
  if (!(out.interval_s > 0.0)) fail(1, "epoch interval " + to_error_string(out.interval_s) + " s is not positive");
  if (!(sow >= 0.0 && sow < static_cast<double>(kSecondsPerWeek))) {
    fail(1, "seconds of week " + to_error_string(sow) + " outside 0..604800");
  }
  if (std::abs(seconds_between(GpsTime::from_week_tow(*week, sow), start)) > kStartMatchTol_s) {
    fail(1, "week/seconds of week disagree with the start epoch of line 1 (" + format_gpst(start) + ")");
  }

  // ---- header lines up to the first epoch ----
  std::size_t li = 2;
  int n_sats_declared = -1;
  std::size_t last_plus_line = 0;
  bool have_time_system = false;
  std::vector<int> lut(26 * 100, -1);  // satellite ID -> index
  for (; li < lines_.size(); ++li) {
    const std::string_view l = lines_[li];
    if (!l.empty() && l[0] == '*') break;
    const std::string_view tag = l.substr(0, std::min<std::size_t>(2, l.size()));
    if (tag == "+ ") {
      last_plus_line = li;
      if (n_sats_declared < 0) {
        const std::string_view cf = column(l, 3, 3);
        const std::optional<int> n = parse_int(cf);
        if (!n || *n < 1) fail(li, "number of satellites is not a positive integer: " + quoted(cf));
        n_sats_declared = *n;
      }
      for (std::size_t k = 0; k < kIdsPerPlusLine; ++k) {
        if (out.satellites.size() >= static_cast<std::size_t>(n_sats_declared)) break;
        const std::string_view f = column(l, 9 + 3 * k, 3);
        const std::optional<std::string> id = normalize_id(f);
        if (!id) fail(li, "satellite ID " + quoted(f) + " in the satellite list is malformed");
        int& slot = lut[static_cast<std::size_t>(lut_index(*id))];
        if (slot >= 0) fail(li, "satellite " + *id + " is listed twice");
        slot = static_cast<int>(out.satellites.size());
        out.satellites.push_back(*id);
      }
    } else if (tag == "%c") {
      if (!have_time_system) {
        have_time_system = true;
        out.time_system = std::string(trim(column(l, 9, 3)));
        if (out.time_system != "GPS") {
          fail(li, "time system " + quoted(out.time_system) + " not supported (only GPS)");
        }
      }
    } else if (tag == "++" || tag == "%f" || tag == "%i" || tag == "/*") {
      // accuracy exponents, base numbers, integers, comments: not used
    } else {
      fail(li, "unexpected line in the header: " + quoted(column(l, 0, 20)));
    }
  }
  if (li >= lines_.size()) fail(lines_.size() - 1, "no epoch line ('*') after the header");
  if (n_sats_declared < 0) fail(li, "missing satellite list ('+ ' lines) in the header");
  if (out.satellites.size() != static_cast<std::size_t>(n_sats_declared)) {
    fail(last_plus_line, "satellite list has " + std::to_string(out.satellites.size()) +
                             " IDs, the header states " + std::to_string(n_sats_declared));
  }
  if (!have_time_system) fail(li, "missing '%c' line (time system) in the header");

  // ---- data ----
  const std::size_t n_sats = out.satellites.size();
  const auto n_exp = static_cast<std::size_t>(*n_epochs);
  // The header's count is checked against the epoch lines the file holds, never trusted to
  // size memory: storage is sized by what is there, and capped (every epoch stores a record
  // of every listed satellite).
  const auto epoch_lines = static_cast<std::size_t>(
      std::count_if(lines_.begin() + static_cast<std::ptrdiff_t>(li), lines_.end(),
                    [](std::string_view l) { return !l.empty() && l[0] == '*'; }));
  if (epoch_lines > 0 && static_cast<double>(epoch_lines) * static_cast<double>(n_sats) > kMaxRecords) {
    fail(0, std::to_string(epoch_lines) + " epochs of " + std::to_string(n_sats) + " satellites are more than the " +
                to_error_string(kMaxRecords) + " records navmc holds from one SP3 file (split the file)");
  }
  const std::size_t n_hold = std::min(n_exp, epoch_lines);
  out.epochs.reserve(n_hold);
  out.r_e_m.assign(n_sats, {});
  out.clock_s.assign(n_sats, {});
  for (std::size_t s = 0; s < n_sats; ++s) {
    out.r_e_m[s].reserve(n_hold);
    out.clock_s[s].reserve(n_hold);
  }
  std::vector<unsigned char> seen(n_sats, 0);  // record already read at the current epoch
  std::size_t last_line = lines_.size() - 1;
  for (; li < lines_.size(); ++li) {
    const std::string_view l = lines_[li];
    if (l.substr(0, std::min<std::size_t>(3, l.size())) == "EOF") {
      last_line = li;
      break;
    }
    if (is_blank(l)) continue;
    if (l[0] == '*') {
      if (l.size() < kEpochLineWidth) fail(li, "epoch line shorter than 31 columns (cut?)");
      const GpsTime t = parse_date(li, "epoch");
      if (out.epochs.empty() && t != start) {
        fail(li, "first epoch " + format_gpst(t) + " differs from the header's start " + format_gpst(start));
      }
      if (!out.epochs.empty() && t <= out.epochs.back()) {
        fail(li, "epoch " + format_gpst(t) + " is not after the previous epoch " + format_gpst(out.epochs.back()));
      }
      if (out.epochs.size() == n_exp) {
        fail(li, "more epochs than the header states (" + std::to_string(n_exp) + ")");
      }
      out.epochs.push_back(t);
      for (std::size_t s = 0; s < n_sats; ++s) {
        out.r_e_m[s].push_back(Vec3::Constant(kNaN));
        out.clock_s[s].push_back(kNaN);
      }
      std::fill(seen.begin(), seen.end(), static_cast<unsigned char>(0));
    } else if (l[0] == 'P') {
      if (out.epochs.empty()) fail(li, "position record before the first epoch line");
      const std::string_view idf = column(l, 1, 3);
      const std::optional<std::string> id = normalize_id(idf);
      if (!id) fail(li, "satellite ID " + quoted(idf) + " is malformed");
      const int s = lut[static_cast<std::size_t>(lut_index(*id))];
      if (s < 0) fail(li, "record for satellite " + *id + ", which is not in the header's satellite list");
      const auto si = static_cast<std::size_t>(s);
      if (seen[si]) fail(li, "second record for " + *id + " at epoch " + format_gpst(out.epochs.back()));
      seen[si] = 1;
      if (l.size() < kPositionRecordWidth) fail(li, "position record for " + *id + " shorter than 60 columns (cut?)");
      const double x = fixed_field(li, 4, 14, "x coordinate");
      const double y = fixed_field(li, 18, 14, "y coordinate");
      const double z = fixed_field(li, 32, 14, "z coordinate");
      const double c = fixed_field(li, 46, 14, "clock");
      if (!(x == 0.0 && y == 0.0 && z == 0.0)) out.r_e_m[si].back() = Vec3(x, y, z) * 1e3;  // km -> m
      if (std::abs(c) < kBadClock_us) out.clock_s[si].back() = c * 1e-6;                     // µs -> s
    } else if (l[0] == 'V' || l.substr(0, std::min<std::size_t>(2, l.size())) == "EP" ||
               l.substr(0, std::min<std::size_t>(2, l.size())) == "EV") {
      // velocity records and correlation records: not used
    } else {
      fail(li, "unexpected line in the data: " + quoted(column(l, 0, 20)));
    }
  }
  if (out.epochs.size() < n_exp) {
    fail(last_line, "truncated: header states " + std::to_string(n_exp) + " epochs, found " +
                        std::to_string(out.epochs.size()));
  }
  return out;
}

/// Active rotation of r about z by angle θ [rad] (x' = x cos θ − y sin θ, y' = x sin θ + y cos θ).
Vec3 rotate_z(const Vec3& r, double theta_rad) {
  const double c = std::cos(theta_rad), s = std::sin(theta_rad);
  return {c * r.x() - s * r.y(), s * r.x() + c * r.y(), r.z()};
}

}  // namespace

int Sp3Data::index_of(std::string_view sat) const {
  for (std::size_t i = 0; i < satellites.size(); ++i) {
    if (satellites[i] == sat) return static_cast<int>(i);
  }
  return -1;
}

Sp3Data parse_sp3(std::string_view text, const std::string& file_name) { return Sp3Parser(text, file_name).run(); }

Sp3Orbit::Sp3Orbit(Sp3Data data, int order) : data_(std::move(data)), order_(order) {
  const std::size_t n = data_.epochs.size();
  if (order < 1 || order > kSp3MaxOrder) {
    throw ConfigError("order", std::to_string(order), "must be in 1.." + std::to_string(kSp3MaxOrder));
  }
  if (static_cast<std::size_t>(order) >= n) {
    // The file's epoch count is at fault: the message names the file (a whole-file error).
    throw ConfigError((data_.file_name.empty() ? std::string() : data_.file_name + ": ") + "epochs",
                      std::to_string(n),
                      "are too few: interpolation of order " + std::to_string(order) + " needs at least " +
                          std::to_string(order + 1));
  }
  for (std::size_t k = 1; k < n; ++k) {
    if (!(data_.epochs[k - 1] < data_.epochs[k])) {
      throw ConfigError("data.epochs", data_.file_name, "epochs must be strictly increasing");
    }
  }
  const std::size_t m = data_.satellites.size();
  bool shape_ok = data_.r_e_m.size() == m && data_.clock_s.size() == m;
  for (std::size_t s = 0; shape_ok && s < m; ++s) {
    shape_ok = data_.r_e_m[s].size() == n && data_.clock_s[s].size() == n;
  }
  if (!shape_ok) {
    throw ConfigError("data", data_.file_name, "r_e_m and clock_s must be [satellite][epoch] for every satellite");
  }
}

std::optional<SatState> Sp3Orbit::state(int sat, GpsTime t) const {
  const auto& ep = data_.epochs;
  if (sat < 0 || static_cast<std::size_t>(sat) >= data_.satellites.size()) return std::nullopt;
  if (t < ep.front() || t > ep.back()) return std::nullopt;
  const auto& r = data_.r_e_m[static_cast<std::size_t>(sat)];
  const auto& clk = data_.clock_s[static_cast<std::size_t>(sat)];
  const std::size_t n = ep.size();
  const auto npts = static_cast<std::size_t>(order_) + 1;

  // k: the last epoch <= t.
  const std::size_t k = static_cast<std::size_t>(std::upper_bound(ep.begin(), ep.end(), t) - ep.begin()) - 1;

  // Window: the npts epochs nearest to t (ties -> the earlier one), which centres it on t and
  // shifts it inward at the ends of the file.
  std::size_t lo = k, hi = k;
  while (hi - lo + 1 < npts) {
    const bool can_left = lo > 0, can_right = hi + 1 < n;
    if (can_left && (!can_right || t.ns - ep[lo - 1].ns <= ep[hi + 1].ns - t.ns)) {
      --lo;
    } else {
      ++hi;
    }
  }
  for (std::size_t j = lo; j <= hi; ++j) {
    if (!r[j].allFinite()) return std::nullopt;
  }

  // Nodes in normalised time s_j = (t_j − t)/span, so that t is s = 0 and the products stay O(1).
  const double span_s = seconds_between(ep[hi], ep[lo]);
  std::array<double, kSp3MaxOrder + 1> a{};   // a_j = 0 − s_j
  std::array<Vec3, kSp3MaxOrder + 1> rr{};    // samples rotated into the ECEF frame of t
  std::size_t zero = npts;                    // index of a node equal to t, if any
  for (std::size_t j = 0; j < npts; ++j) {
    const double tau_s = seconds_between(ep[lo + j], t);
    a[j] = -tau_s / span_s;
    if (ep[lo + j] == t) zero = j;
    // A point fixed in ECEF at t_j sits, in the ECEF axes of t, rotated by +ω (t_j − t) about z.
    rr[j] = rotate_z(r[lo + j], kOmegaEGps_rps * tau_s);
  }
  // Lagrange basis L_j(0) and its derivative dL_j/ds at 0:
  //   L_j = Π_{m≠j} a_m / D_j,  D_j = Π_{m≠j} (s_j − s_m) = Π_{m≠j} (a_m − a_j),
  //   dL_j = Σ_{k≠j} Π_{m≠j,k} a_m / D_j  (= L_j Σ_{m≠j} 1/a_m when no a_m is 0).
  std::array<double, kSp3MaxOrder + 1> inv{};  // 1/a_m (0 for the node at t, never used)
  for (std::size_t m = 0; m < npts; ++m) inv[m] = m == zero ? 0.0 : 1.0 / a[m];
  Vec3 p = Vec3::Zero(), dp = Vec3::Zero();
  for (std::size_t j = 0; j < npts; ++j) {
    double d = 1.0, prod = 1.0, sum = 0.0;
    for (std::size_t m = 0; m < npts; ++m) {
      if (m == j) continue;
      d *= a[m] - a[j];
      if (m != zero) prod *= a[m];
      sum += inv[m];
    }
    double l = 0.0, dl = 0.0;
    if (zero < npts && j != zero) {
      dl = prod / d;  // the product without the vanishing factor a_zero
    } else {
      l = (j == zero) ? 1.0 : prod / d;
      dl = l * sum;
    }
    p += l * rr[j];
    dp += dl * rr[j];
  }
  SatState st;
  st.r_es_e = p;
  const Vec3 v_inertial = dp / span_s;  // d/dt = (1/span) d/ds
  const Vec3 omega(0.0, 0.0, kOmegaEGps_rps);
  st.v_es_e = v_inertial - omega.cross(p);

  // Clock: linear between the bracketing epochs (the sample itself at an epoch).
  const std::size_t c0 = std::min(k, n - 2);
  const double dt_s = seconds_between(ep[c0 + 1], ep[c0]);
  st.clock_drift_sps = (clk[c0 + 1] - clk[c0]) / dt_s;
  if (t == ep[c0]) {
    st.clock_s = clk[c0];
  } else if (t == ep[c0 + 1]) {
    st.clock_s = clk[c0 + 1];
  } else {
    st.clock_s = clk[c0] + st.clock_drift_sps * seconds_between(t, ep[c0]);
  }
  return st;
}

std::optional<SatState> Sp3Orbit::gps_state(int prn, GpsTime t) const {
  if (prn < 1 || prn > 99) return std::nullopt;
  const char id[3] = {'G', static_cast<char>('0' + prn / 10), static_cast<char>('0' + prn % 10)};
  const int s = data_.index_of(std::string_view(id, 3));
  if (s < 0) return std::nullopt;
  return state(s, t);
}

}  // namespace navmc::gnss
