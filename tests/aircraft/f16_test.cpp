/// @file f16_test.cpp
/// Tests of the Stevens & Lewis F-16 model and trim (models/aircraft/f16_*.hpp):
///  - the tables in f16_data.cpp equal the shared CSV files number for number;
///  - the book's lookup returns table values at grid points, interpolates linearly between
///    them and extrapolates linearly from the end intervals outside the grid;
///  - the state derivative reproduces the book's Table 3.5-2 check case;
///  - the navigation and force equations agree with kinematics rebuilt here from Eigen
///    rotations (not from the model's own expressions);
///  - the trim reproduces the book's Table 3.6-3 and §3.6 turn example, is an equilibrium to
///    1e-10, satisfies its constraints, and refuses untrimmable requests with a typed error.
///
/// Book units appear only here, at the comparison with published numbers: 1 ft = 0.3048 m
/// exactly, angles 180/pi deg per rad; rates in rad/s are unit-free in the comparison.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "core/units.hpp"
#include "aircraft/f16_data.hpp"
#include "aircraft/f16_model.hpp"
#include "aircraft/f16_trim.hpp"
#include "core/error.hpp"
#include "test_data.hpp"
#include "test_support.hpp"

namespace {

namespace f16 = navmc::aircraft::f16;
namespace data = navmc::aircraft::f16::data;
namespace book = navmc::aircraft::f16::book;
using f16::kDegPerRad;
using navmc::units::kFoot_m;
using navmc::Vec3;

constexpr double kRad = 1.0 / kDegPerRad;  // [rad] one degree

// ---------------------------------------------------------------------------------------------
// CSV transcription
// ---------------------------------------------------------------------------------------------

std::vector<std::vector<std::string>> read_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

/// Compares a 2-D CSV (header row of column breakpoints, first column of row breakpoints) with
/// a transcribed table and its breakpoints: every number must be equal (strtod of the file's
/// text and the C++ literal of the same text give the same double).
template <std::size_t R, std::size_t C, std::size_t NR, std::size_t NC>
void expect_table_equals_csv(const std::string& file, const data::Table<R, C>& table,
                             const std::array<double, NR>& row_grid, const std::array<double, NC>* col_grid) {
  static_assert(NR == R);
  NAVMC_REQUIRE_SHARED_DATA(path, "f16/" + file);
  const auto rows = read_csv(path);
  ASSERT_EQ(rows.size(), R + 1) << file;
  ASSERT_EQ(rows[0].size(), C + 1) << file;
  if (col_grid) {
    for (std::size_t j = 0; j < C; ++j) EXPECT_EQ(std::stod(rows[0][j + 1]), (*col_grid)[j]) << file << " column " << j;
  }
  for (std::size_t i = 0; i < R; ++i) {
    ASSERT_EQ(rows[i + 1].size(), C + 1) << file << " row " << i;
    EXPECT_EQ(std::stod(rows[i + 1][0]), row_grid[i]) << file << " row breakpoint " << i;
    for (std::size_t j = 0; j < C; ++j) {
      EXPECT_EQ(std::stod(rows[i + 1][j + 1]), table[i][j]) << file << " [" << i << "][" << j << "]";
    }
  }
}

TEST(F16Data, TranscriptionMatchesSharedCsv) {
  NAVMC_REQUIRE_SHARED_DATA(dir, "f16/README.md");
  expect_table_equals_csv("cx.csv", data::kCx, data::kAlphaGrid_deg, &data::kElevatorGrid_deg);
  expect_table_equals_csv("cm.csv", data::kCm, data::kAlphaGrid_deg, &data::kElevatorGrid_deg);
  expect_table_equals_csv("cl.csv", data::kCl, data::kAlphaGrid_deg, &data::kAbsBetaGrid_deg);
  expect_table_equals_csv("cn.csv", data::kCn, data::kAlphaGrid_deg, &data::kAbsBetaGrid_deg);
  expect_table_equals_csv("dlda.csv", data::kDlda, data::kAlphaGrid_deg, &data::kBetaGrid_deg);
  expect_table_equals_csv("dldr.csv", data::kDldr, data::kAlphaGrid_deg, &data::kBetaGrid_deg);
  expect_table_equals_csv("dnda.csv", data::kDnda, data::kAlphaGrid_deg, &data::kBetaGrid_deg);
  expect_table_equals_csv("dndr.csv", data::kDndr, data::kAlphaGrid_deg, &data::kBetaGrid_deg);
  expect_table_equals_csv<12, 9, 12, 9>("damp.csv", data::kDamp, data::kAlphaGrid_deg, nullptr);
  expect_table_equals_csv("thrust_idle.csv", data::kThrustIdle_lbf, data::kThrustAltGrid_ft, &data::kThrustMachGrid);
  expect_table_equals_csv("thrust_mil.csv", data::kThrustMil_lbf, data::kThrustAltGrid_ft, &data::kThrustMachGrid);
  expect_table_equals_csv("thrust_max.csv", data::kThrustMax_lbf, data::kThrustAltGrid_ft, &data::kThrustMachGrid);

  // damp.csv's header names the columns in the order of the kDamp* indices
  const auto damp = read_csv(dir.parent_path() / "damp.csv");
  const std::vector<std::string> names = {"alpha_deg", "CXq", "CYr", "CYp", "CZq", "Clr", "Clp", "Cmq", "Cnr", "Cnp"};
  EXPECT_EQ(damp[0], names);

  // cz0.csv is one column
  const auto cz0 = read_csv(dir.parent_path() / "cz0.csv");
  ASSERT_EQ(cz0.size(), 13u);
  for (std::size_t i = 0; i < 12; ++i) {
    EXPECT_EQ(std::stod(cz0[i + 1][0]), data::kAlphaGrid_deg[i]);
    EXPECT_EQ(std::stod(cz0[i + 1][1]), data::kCz0[i]) << "cz0 row " << i;
  }
}

// ---------------------------------------------------------------------------------------------
// Lookup
// ---------------------------------------------------------------------------------------------

// [-] grid coordinates are formed as 0.2 alpha, beta / 12, ...; 0.2 is not exact in binary, so a
// grid point may sit 1 ulp off its breakpoint and pick up a weight of ~4e-16 of the neighbour.
constexpr double kGridTol = 1e-15;

TEST(F16Lookup, GridPointsReturnTableValues) {
  for (std::size_t i = 0; i < 12; ++i) {
    const double a = data::kAlphaGrid_deg[i];
    for (std::size_t j = 0; j < 5; ++j) {
      const double de = data::kElevatorGrid_deg[j];
      EXPECT_NEAR(book::cx(a, de), data::kCx[i][j], kGridTol) << a << " " << de;
      EXPECT_NEAR(book::cm(a, de), data::kCm[i][j], kGridTol) << a << " " << de;
    }
    for (std::size_t j = 0; j < 7; ++j) {
      const double b = data::kAbsBetaGrid_deg[j];
      EXPECT_NEAR(book::cl(a, b), data::kCl[i][j], kGridTol);
      EXPECT_NEAR(book::cn(a, b), data::kCn[i][j], kGridTol);
      EXPECT_NEAR(book::cl(a, -b), -data::kCl[i][j], kGridTol) << "CL is odd in beta";
      EXPECT_NEAR(book::cn(a, -b), -data::kCn[i][j], kGridTol) << "CN is odd in beta";
      const double bs = data::kBetaGrid_deg[j];
      EXPECT_NEAR(book::dlda(a, bs), data::kDlda[i][j], kGridTol);
      EXPECT_NEAR(book::dldr(a, bs), data::kDldr[i][j], kGridTol);
      EXPECT_NEAR(book::dnda(a, bs), data::kDnda[i][j], kGridTol);
      EXPECT_NEAR(book::dndr(a, bs), data::kDndr[i][j], kGridTol);
    }
    for (std::size_t k = 0; k < 9; ++k) EXPECT_NEAR(book::damp(a, k), data::kDamp[i][k], kGridTol);
    EXPECT_NEAR(book::cz(a, 0.0, 0.0), data::kCz0[i], kGridTol);
  }
  for (std::size_t i = 0; i < 6; ++i) {
    for (std::size_t j = 0; j < 6; ++j) {
      const double h = data::kThrustAltGrid_ft[i], m = data::kThrustMachGrid[j];
      // [lbf] 1 ulp weights on values of up to 3e4 lbf
      constexpr double kThrustGridTol_lbf = 1e-10;
      EXPECT_NEAR(book::thrust_lbf(0.0, h, m), data::kThrustIdle_lbf[i][j], kThrustGridTol_lbf);
      EXPECT_NEAR(book::thrust_lbf(50.0, h, m), data::kThrustMil_lbf[i][j], kThrustGridTol_lbf);
      EXPECT_NEAR(book::thrust_lbf(100.0, h, m), data::kThrustMax_lbf[i][j], kThrustGridTol_lbf);
    }
  }
}

TEST(F16Lookup, BilinearBetweenGridPoints) {
  // alpha = 2.5 deg, de = 6 deg: the mean of the four surrounding entries
  const double cx_mid = 0.25 * (data::kCx[2][2] + data::kCx[2][3] + data::kCx[3][2] + data::kCx[3][3]);
  EXPECT_NEAR(book::cx(2.5, 6.0), cx_mid, kGridTol);
  // beta = 7.5 deg on the |beta| grid of CL, alpha on a breakpoint (10 deg, row 4)
  EXPECT_NEAR(book::cl(10.0, 7.5), 0.5 * (data::kCl[4][1] + data::kCl[4][2]), kGridTol);
  EXPECT_NEAR(book::cl(10.0, -7.5), -0.5 * (data::kCl[4][1] + data::kCl[4][2]), kGridTol);
  // thrust at 5000 ft, M 0.1, mil power
  const auto& t = data::kThrustMil_lbf;
  EXPECT_NEAR(book::thrust_lbf(50.0, 5000.0, 0.1), 0.25 * (t[0][0] + t[0][1] + t[1][0] + t[1][1]), 1e-9);
}

TEST(F16Lookup, LinearExtrapolationOutsideGrid) {
  // alpha 50 deg: one interval beyond 45 using the 40..45 slope (rows 10, 11); de = 0 (column 2)
  EXPECT_NEAR(book::cx(50.0, 0.0), data::kCx[11][2] + (data::kCx[11][2] - data::kCx[10][2]), kGridTol);
  // alpha -15 deg: one interval below -10 using the -10..-5 slope
  EXPECT_NEAR(book::cm(-15.0, 0.0), data::kCm[0][2] + (data::kCm[0][2] - data::kCm[1][2]), kGridTol);
  // de = 30 deg: half an interval beyond 24 using the 12..24 slope (alpha 0 = row 2)
  EXPECT_NEAR(book::cx(0.0, 30.0), data::kCx[2][4] + 0.5 * (data::kCx[2][4] - data::kCx[2][3]), kGridTol);
  EXPECT_NEAR(book::cm(0.0, -30.0), data::kCm[2][0] + 0.5 * (data::kCm[2][0] - data::kCm[2][1]), kGridTol);
  // |beta| = 35 deg on CL, CN: one interval beyond 30 with the 25..30 slope, odd in beta
  EXPECT_NEAR(book::cl(0.0, 35.0), data::kCl[2][6] + (data::kCl[2][6] - data::kCl[2][5]), kGridTol);
  EXPECT_NEAR(book::cn(0.0, -35.0), -(data::kCn[2][6] + (data::kCn[2][6] - data::kCn[2][5])), kGridTol);
  // beta = 40 / -40 deg on DLDA: one interval (10 deg) beyond the ends
  EXPECT_NEAR(book::dlda(0.0, 40.0), data::kDlda[2][6] + (data::kDlda[2][6] - data::kDlda[2][5]), kGridTol);
  EXPECT_NEAR(book::dndr(0.0, -40.0), data::kDndr[2][0] + (data::kDndr[2][0] - data::kDndr[2][1]), kGridTol);
  // damping at alpha 55 deg: two intervals beyond 45
  EXPECT_NEAR(book::damp(55.0, data::kDampCmq), data::kDamp[11][6] + 2.0 * (data::kDamp[11][6] - data::kDamp[10][6]),
              kGridTol);
  // thrust at 60 000 ft, M 1.2 (max power): one interval beyond the last row and column
  const auto& t = data::kThrustMax_lbf;
  const double row5 = t[5][5] + (t[5][5] - t[5][4]);  // 50 000 ft extrapolated to M 1.2
  const double row4 = t[4][5] + (t[4][5] - t[4][4]);  // 40 000 ft
  EXPECT_NEAR(book::thrust_lbf(100.0, 60000.0, 1.2), row5 + (row5 - row4), 1e-9);
}

TEST(F16Engine, GearingLagAndThrustBlend) {
  // TGEAR's two branches (the book's constants leave a 0.0012 % step at the 0.77 kink:
  // 64.94 * 0.77 = 50.0038, 217.38 * 0.77 - 117.38 = 50.0026)
  EXPECT_NEAR(book::tgear(0.77), 64.94 * 0.77, 1e-12);
  EXPECT_NEAR(book::tgear(0.8), 217.38 * 0.8 - 117.38, 1e-12);
  EXPECT_DOUBLE_EQ(book::tgear(1.0), 100.0);
  EXPECT_DOUBLE_EQ(book::tgear(0.0), 0.0);
  // In equilibrium the lag is zero in every branch
  for (double pc : {10.0, 49.0, 50.0, 80.0, 100.0}) EXPECT_EQ(book::pdot(pc, pc), 0.0) << pc;
  // Branches of PDOT (README engine model)
  EXPECT_DOUBLE_EQ(book::pdot(60.0, 90.0), 5.0 * 30.0);         // P, Pc >= 50: 1/tau = 5
  // P < 50 <= Pc: target 60, 1/tau = rtau(40) = 1.9 - 0.036 * 40
  EXPECT_NEAR(book::pdot(20.0, 90.0), (1.9 - 0.036 * 40.0) * 40.0, 1e-12);
  EXPECT_DOUBLE_EQ(book::pdot(70.0, 10.0), 5.0 * (40.0 - 70.0));  // Pc < 50 <= P: target 40
  EXPECT_DOUBLE_EQ(book::pdot(10.0, 30.0), 1.0 * 20.0);           // both < 50, rtau(20) = 1
  EXPECT_DOUBLE_EQ(book::rtau(60.0), 0.1);
  // Thrust blend: idle..mil below 50 %, mil..max above
  const double ti = book::thrust_lbf(0.0, 0.0, 0.0), tm = book::thrust_lbf(50.0, 0.0, 0.0);
  const double tx = book::thrust_lbf(100.0, 0.0, 0.0);
  EXPECT_NEAR(book::thrust_lbf(25.0, 0.0, 0.0), 0.5 * (ti + tm), 1e-9);
  EXPECT_NEAR(book::thrust_lbf(75.0, 0.0, 0.0), 0.5 * (tm + tx), 1e-9);
}

TEST(F16Atmosphere, AdcFormulas) {
  const book::Adc sl = book::adc(500.0, 0.0);
  EXPECT_DOUBLE_EQ(sl.rho_slugpft3, 2.377e-3);
  EXPECT_DOUBLE_EQ(sl.temp_R, 519.0);
  EXPECT_NEAR(sl.mach, 500.0 / std::sqrt(1.4 * 1716.3 * 519.0), 1e-15);
  EXPECT_NEAR(sl.qbar_psf, 0.5 * 2.377e-3 * 500.0 * 500.0, 1e-12);
  const book::Adc hi = book::adc(500.0, 40000.0);  // above 35 000 ft: T = 390 R, density formula kept
  EXPECT_DOUBLE_EQ(hi.temp_R, 390.0);
  EXPECT_NEAR(hi.rho_slugpft3, 2.377e-3 * std::pow(1.0 - 0.703e-5 * 40000.0, 4.14), 1e-18);
  EXPECT_NEAR(hi.ps_psf, 1715.0 * hi.rho_slugpft3 * 390.0, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// State derivative
// ---------------------------------------------------------------------------------------------

/// The book's check-case state and controls (Table 3.5-2), in SI.
f16::State check_state() {
  return {500.0 * navmc::units::kFoot_m, 0.5, -0.2, -1.0, 1.0, -1.0, 0.7, -0.8, 0.9, 1000.0 * navmc::units::kFoot_m, 900.0 * navmc::units::kFoot_m,
          10000.0 * navmc::units::kFoot_m, 90.0};
}
f16::Controls check_controls() { return {0.9, 20.0 * kRad, -15.0 * kRad, -20.0 * kRad}; }

/// The derivative in the book's units (ft/s^2 for V_T, ft/s for north, east, h; rad/s, rad/s^2, %/s).
std::array<double, 13> to_book_units(const f16::State& xd) {
  return {xd.vt_mps / navmc::units::kFoot_m, xd.alpha_rad, xd.beta_rad, xd.phi_rad, xd.theta_rad, xd.psi_rad,
          xd.p_rps, xd.q_rps, xd.r_rps, xd.north_m / navmc::units::kFoot_m, xd.east_m / navmc::units::kFoot_m, xd.h_m / navmc::units::kFoot_m, xd.power_pct};
}

TEST(F16Model, StevensLewisCheckCaseTable352) {
  // Published derivatives of Stevens, Lewis & Johnson, 3rd ed., Table 3.5-2 (xcg = 0.4), as
  // reproduced in AlexS12/FlightMechanicsSimulator.jl test/f16/sixdof.jl ("page 185 table 3.5-2";
  // found with the search tool, also identical in several other public F-16 ports). Note the
  // sign of phi_dot: +2.505734 in every source (and the kinematics p + tan(theta)(q sin(phi) +
  // r cos(phi)) = +2.5057 for this state), not -2.505734.
  const std::array<double, 13> published = {-75.23724, -0.8813491, -0.4759990, 2.505734, 0.3250820,
                                            2.145926,  12.62679,   0.9649671,  0.5809759, 342.4439,
                                            -266.7707, 248.1241,   -58.68999};
  const char* names[13] = {"VT", "alpha", "beta", "phi", "theta", "psi", "p", "q", "r", "north", "east", "h", "pow"};
  // [-] the acceptance criterion: 0.05 %. Measured: 10 derivatives within 3e-7, q_dot 6.5e-5,
  // r_dot 1.0e-4, p_dot 2.0e-4 (shared/data/f16/README.md reports the same pattern).
  constexpr double kCheckCaseRelTol = 5e-4;
  f16::Params params;
  params.xcg = 0.4;
  params.validate();
  const f16::Derivative d = f16::derivative(check_state(), check_controls(), params);
  const auto got = to_book_units(d.x_dot);
  for (int i = 0; i < 13; ++i) {
    const double rel = (got[i] - published[i]) / published[i];
    EXPECT_LT(std::fabs(rel), kCheckCaseRelTol) << names[i] << ": " << got[i] << " vs " << published[i];
    std::printf("  check case %-5s %+.7e  published %+.7e  rel.err %+.2e\n", names[i], got[i], published[i], rel);
  }
}

/// C_b_n for 3-2-1 Euler angles, from Eigen rotations (independent of the model's expressions).
navmc::Mat3 c_b_n(double phi, double theta, double psi) {
  return (Eigen::AngleAxisd(psi, Vec3::UnitZ()) * Eigen::AngleAxisd(theta, Vec3::UnitY()) *
          Eigen::AngleAxisd(phi, Vec3::UnitX()))
      .toRotationMatrix();
}

TEST(F16Model, NavigationAndForceEquationsMatchKinematics) {
  // GIVEN a generic state (no symmetry: all angles and rates non-zero)
  const f16::State x{180.0, 0.21, -0.07, 0.6, -0.3, 2.2, 0.15, -0.05, 0.11, 10.0, -20.0, 3000.0, 55.0};
  const f16::Controls u{0.6, -2.0 * kRad, 3.0 * kRad, -4.0 * kRad};
  const f16::Derivative d = f16::derivative(x, u, f16::Params{});
  const f16::State& xd = d.x_dot;
  // THEN the body velocity is V (cos a cos b, sin b, sin a cos b)
  const Vec3 v_b = x.vt_mps * Vec3(std::cos(x.alpha_rad) * std::cos(x.beta_rad), std::sin(x.beta_rad),
                                   std::sin(x.alpha_rad) * std::cos(x.beta_rad));
  constexpr double kVelTol_mps = 1e-12;  // a few ulps of 180 m/s
  EXPECT_LT((d.v_b_mps - v_b).norm(), kVelTol_mps);
  // and north, east, h rates are the NED velocity C_b_n v_b (h = -down)
  const navmc::Mat3 cbn = c_b_n(x.phi_rad, x.theta_rad, x.psi_rad);
  const Vec3 v_n = cbn * v_b;
  EXPECT_NEAR(xd.north_m, v_n.x(), kVelTol_mps);
  EXPECT_NEAR(xd.east_m, v_n.y(), kVelTol_mps);
  EXPECT_NEAR(xd.h_m, -v_n.z(), kVelTol_mps);
  // and the Euler rates map back to the body rates: omega_b = [phi_dot - psi_dot s(th),
  // th_dot c(phi) + psi_dot c(th) s(phi), -th_dot s(phi) + psi_dot c(th) c(phi)]
  const double sph = std::sin(x.phi_rad), cph = std::cos(x.phi_rad);
  const double sth = std::sin(x.theta_rad), cth = std::cos(x.theta_rad);
  constexpr double kRateTol_rps = 1e-14;
  EXPECT_NEAR(xd.phi_rad - xd.psi_rad * sth, x.p_rps, kRateTol_rps);
  EXPECT_NEAR(xd.theta_rad * cph + xd.psi_rad * cth * sph, x.q_rps, kRateTol_rps);
  EXPECT_NEAR(-xd.theta_rad * sph + xd.psi_rad * cth * cph, x.r_rps, kRateTol_rps);
  // and the wind-axis rates follow from dv_b/dt = f_b + C_n_b g_n - omega x v_b with the
  // model's specific force f_b (what an accelerometer at the CG senses)
  const Vec3 g_n(0.0, 0.0, data::kG0_ftps2 * navmc::units::kFoot_m);
  const Vec3 omega(x.p_rps, x.q_rps, x.r_rps);
  const Vec3 vdot_b = d.f_b_mps2 + cbn.transpose() * g_n - omega.cross(v_b);
  const double vt_dot = v_b.dot(vdot_b) / x.vt_mps;
  const double uu = v_b.x(), ww = v_b.z();
  const double alpha_dot = (uu * vdot_b.z() - ww * vdot_b.x()) / (uu * uu + ww * ww);
  const double beta_dot = (vdot_b.y() * x.vt_mps - v_b.y() * vt_dot) / (x.vt_mps * x.vt_mps * std::cos(x.beta_rad));
  constexpr double kAccTol = 1e-11;  // [m/s^2, rad/s] rounding of ~10 m/s^2 terms
  EXPECT_NEAR(xd.vt_mps, vt_dot, kAccTol);
  EXPECT_NEAR(xd.alpha_rad, alpha_dot, kAccTol);
  EXPECT_NEAR(xd.beta_rad, beta_dot, kAccTol);
  // and the load factors are the specific force in g0
  EXPECT_NEAR(d.an_g, -d.f_b_mps2.z() / (data::kG0_ftps2 * navmc::units::kFoot_m), 1e-12);
  EXPECT_NEAR(d.ay_g, d.f_b_mps2.y() / (data::kG0_ftps2 * navmc::units::kFoot_m), 1e-12);
}

TEST(F16Model, ParamsValidateNamesTheField) {
  f16::Params p;
  p.xcg = 1.5;
  EXPECT_EQ(navmc::test::expect_config_error([&] { p.validate(); }).field(), "xcg");
  p = f16::Params{};
  p.jxz_kgm2 = 1e9;
  EXPECT_EQ(navmc::test::expect_config_error([&] { p.validate(); }).field(), "jxz_kgm2");
  EXPECT_NO_THROW(f16::Params{}.validate());
}

// ---------------------------------------------------------------------------------------------
// Trim
// ---------------------------------------------------------------------------------------------

f16::TrimRequest request_502(double xcg, double turn_rate_rps) {
  f16::TrimRequest r;
  r.vt_mps = 502.0 * navmc::units::kFoot_m;
  r.h_m = 0.0;
  r.xcg = xcg;
  r.turn_rate_rps = turn_rate_rps;
  return r;
}

/// Every trimmed rate the residual weights (and the others that must vanish) is below this.
constexpr double kEquilibriumTol = 1e-10;  // [m/s^2, rad/s, rad/s^2] the brief's criterion

void expect_equilibrium(const f16::TrimResult& t, double turn_rate_rps) {
  const f16::State& xd = t.xdot.x_dot;
  EXPECT_LT(t.residual, 1e-20);
  EXPECT_LT(std::fabs(xd.vt_mps), kEquilibriumTol);
  EXPECT_LT(std::fabs(xd.alpha_rad), kEquilibriumTol);
  EXPECT_LT(std::fabs(xd.beta_rad), kEquilibriumTol);
  EXPECT_LT(std::fabs(xd.p_rps), kEquilibriumTol);
  EXPECT_LT(std::fabs(xd.q_rps), kEquilibriumTol);
  EXPECT_LT(std::fabs(xd.r_rps), kEquilibriumTol);
  EXPECT_EQ(xd.power_pct, 0.0) << "power = TGEAR(throttle) is an exact engine equilibrium";
  // Euler rates of a steady level turn: phi, theta constant, psi_dot = the request
  constexpr double kEulerRateTol_rps = 1e-14;  // the constraints make these exact up to rounding
  EXPECT_NEAR(xd.phi_rad, 0.0, kEulerRateTol_rps);
  EXPECT_NEAR(xd.theta_rad, 0.0, kEulerRateTol_rps);
  EXPECT_NEAR(xd.psi_rad, turn_rate_rps, kEulerRateTol_rps);
  EXPECT_NEAR(xd.h_m, 0.0, 1e-12) << "gamma = 0: no climb";
  EXPECT_FALSE(t.at_bound.any()) << t.at_bound.describe();
}

TEST(F16Trim, WingsLevel502FtPerSecTable363) {
  // GIVEN V_T = 502 ft/s at sea level, xcg = 0.35, wings level, gamma = 0
  const f16::TrimResult t = f16::trim(request_502(0.35, 0.0));
  // THEN the book's Table 3.6-3 (nominal column: throttle 0.1385, elevator -0.7588 deg,
  // alpha 0.03691 rad; as in AlexS12/FlightMechanicsSimulator.jl test/f16/trimmer.jl) holds to
  // its printed digits (half a unit of the last digit)
  EXPECT_NEAR(t.u.throttle, 0.1385, 5e-5);
  EXPECT_NEAR(t.u.elevator_rad * kDegPerRad, -0.7588, 5e-5);
  EXPECT_NEAR(t.x.alpha_rad, 0.03691, 5e-6);
  EXPECT_NEAR(t.x.theta_rad, t.x.alpha_rad, 1e-15) << "gamma = 0, wings level: theta = alpha";
  EXPECT_EQ(t.x.phi_rad, 0.0);
  constexpr double kLateralTol = 1e-9;  // [rad] symmetric flight: lateral unknowns stay ~0
  EXPECT_LT(std::fabs(t.x.beta_rad), kLateralTol);
  EXPECT_LT(std::fabs(t.u.aileron_rad), kLateralTol);
  EXPECT_LT(std::fabs(t.u.rudder_rad), kLateralTol);
  expect_equilibrium(t, 0.0);
  std::printf("  level 502 ft/s: throttle %.7f elevator %.7f deg alpha %.8f rad residual %.2e iterations %d\n",
              t.u.throttle, t.u.elevator_rad * kDegPerRad, t.x.alpha_rad, t.residual, t.iterations);
}

void expect_coordinated(const f16::TrimResult& t, double turn_rate_rps) {
  // Body rates of a turn about the vertical (the constraint), and the turn-coordination
  // constraint (book eq. 3.6-5) as it is defined: zero lateral specific force in body axes.
  const double sth = std::sin(t.x.theta_rad), cth = std::cos(t.x.theta_rad);
  EXPECT_NEAR(t.x.p_rps, -turn_rate_rps * sth, 1e-15);
  EXPECT_NEAR(t.x.q_rps, turn_rate_rps * cth * std::sin(t.x.phi_rad), 1e-15);
  EXPECT_NEAR(t.x.r_rps, turn_rate_rps * cth * std::cos(t.x.phi_rad), 1e-15);
  // In the steady turn v_b is constant, so f_b = omega x v_b - C_n_b g_n; coordination zeroes
  // the body-y component of the gravity + centripetal resultant.
  const Vec3 omega(t.x.p_rps, t.x.q_rps, t.x.r_rps);
  const navmc::Mat3 cbn = c_b_n(t.x.phi_rad, t.x.theta_rad, t.x.psi_rad);
  const Vec3 g_n(0.0, 0.0, data::kG0_ftps2 * navmc::units::kFoot_m);
  const Vec3 f_b = omega.cross(t.xdot.v_b_mps) - cbn.transpose() * g_n;
  constexpr double kSpecificForceTol_mps2 = 1e-9;  // the equilibrium tolerance times V ~ 150 m/s
  EXPECT_LT((f_b - t.xdot.f_b_mps2).norm(), kSpecificForceTol_mps2) << "steady: v_b_dot = 0";
  EXPECT_NEAR(t.xdot.ay_g, 0.0, 1e-10) << "coordinated: no lateral specific force";
}

TEST(F16Trim, CoordinatedTurnTable363Column4) {
  // GIVEN the book's Table 3.6-3 coordinated-turn column: 502 ft/s, sea level, psi_dot 0.3 rad/s,
  // xcg = 0.3 (published, as in AlexS12/FlightMechanicsSimulator.jl test/f16/trimmer.jl "Coordinated
  // turn (fourth column)": throttle 0.8499, elevator -6.256, aileron 0.09891, rudder -0.4218 deg,
  // alpha 0.2485, beta 4.8e-4, phi 1.367, theta 0.05185 rad, p -0.01555, q 0.2934, r 0.06071 rad/s)
  const f16::TrimResult t = f16::trim(request_502(0.3, 0.3));
  // THEN every printed value holds to half a unit of its last digit, except the aileron:
  EXPECT_NEAR(t.u.throttle, 0.8499, 5e-5);
  EXPECT_NEAR(t.u.elevator_rad * kDegPerRad, -6.256, 5e-4);
  EXPECT_NEAR(t.u.rudder_rad * kDegPerRad, -0.4218, 5e-5);
  EXPECT_NEAR(t.x.alpha_rad, 0.2485, 5e-5);
  EXPECT_NEAR(t.x.beta_rad, 4.8e-4, 5e-6);
  EXPECT_NEAR(t.x.phi_rad, 1.367, 5e-4);
  EXPECT_NEAR(t.x.theta_rad, 0.05185, 5e-6);
  EXPECT_NEAR(t.x.p_rps, -0.01555, 5e-6);
  EXPECT_NEAR(t.x.q_rps, 0.2934, 5e-5);
  EXPECT_NEAR(t.x.r_rps, 0.06071, 5e-6);
  // The aileron comes out 0.098887 deg vs the printed 0.09891 (2.3e-5 deg, 2.3e-4 relative).
  // The book's minimizer stops short of the exact trim: its §3.6 example printed to 7 digits
  // (next test) leaves p_dot = -4.9e-6 rad/s^2 in this model, and ~1e-5 deg of aileron is what
  // that roll acceleration is worth. Tolerance: 3e-5 deg (measured 2.3e-5).
  constexpr double kBookAileronConvergence_deg = 3e-5;
  EXPECT_NEAR(t.u.aileron_rad * kDegPerRad, 0.09891, kBookAileronConvergence_deg);
  expect_equilibrium(t, 0.3);
  expect_coordinated(t, 0.3);
}

TEST(F16Trim, CoordinatedTurnSection36Example) {
  // GIVEN the coordinated turn printed to 7 digits in the book's §3.6 (502 ft/s, sea level,
  // xcg = 0.35, psi_dot = 0.3 rad/s), as reproduced in AlexS12/FlightMechanics.jl
  // test/aircrafts/f16.jl ("trim test - coord turn") and other public ports (search: "2.392628e-1"):
  const f16::TrimResult t = f16::trim(request_502(0.35, 0.3));
  // THEN alpha, phi, q and r hold to all 7 printed digits ...
  EXPECT_NEAR(t.x.alpha_rad, 2.392628e-1, 5e-8);
  EXPECT_NEAR(t.x.phi_rad, 1.366289, 5e-7);
  EXPECT_NEAR(t.x.q_rps, 2.933811e-1, 5e-8);
  EXPECT_NEAR(t.x.r_rps, 6.084932e-2, 5e-9);
  // ... and the rest to 1.3e-4 relative (measured: aileron -1.17e-4, beta 1.05e-4, rudder
  // -5.8e-6, elevator 1.2e-6, p 9e-7, theta 8e-7, power -3.2e-7, throttle -1e-7). The published
  // point is not an exact trim of this model (at the printed values: V_dot 4.8e-6 ft/s^2,
  // p_dot -4.9e-6, r_dot -5.5e-7 rad/s^2): the book's simplex stopped at a cost of ~3e-10.
  constexpr double kBookTurnConvergenceRel = 1.3e-4;  // [-] measured max 1.17e-4 (aileron)
  auto rel = [](double got, double pub) { return std::fabs((got - pub) / pub); };
  EXPECT_LT(rel(t.u.throttle, 8.349601e-1), kBookTurnConvergenceRel);
  EXPECT_LT(rel(t.u.elevator_rad * kDegPerRad, -1.481766), kBookTurnConvergenceRel);
  EXPECT_LT(rel(t.u.aileron_rad * kDegPerRad, 9.553108e-2), kBookTurnConvergenceRel);
  EXPECT_LT(rel(t.u.rudder_rad * kDegPerRad, -4.118124e-1), kBookTurnConvergenceRel);
  EXPECT_LT(rel(t.x.beta_rad, 5.061803e-4), kBookTurnConvergenceRel);
  EXPECT_LT(rel(t.x.theta_rad, 5.000808e-2), kBookTurnConvergenceRel);
  EXPECT_LT(rel(t.x.p_rps, -1.499617e-2), kBookTurnConvergenceRel);
  EXPECT_LT(rel(t.x.power_pct, 6.412363e1), kBookTurnConvergenceRel);
  expect_equilibrium(t, 0.3);
  expect_coordinated(t, 0.3);
  std::printf("  turn 0.3 rad/s xcg 0.35: throttle %.8f elev %.7f ail %.8f rud %.7f deg; alpha %.8f beta %.7e "
              "phi %.7f theta %.8f rad; residual %.2e iterations %d\n",
              t.u.throttle, t.u.elevator_rad * kDegPerRad, t.u.aileron_rad * kDegPerRad, t.u.rudder_rad * kDegPerRad,
              t.x.alpha_rad, t.x.beta_rad, t.x.phi_rad, t.x.theta_rad, t.residual, t.iterations);
}

TEST(F16Trim, WingsLevelSpeedSweepTable362) {
  // GIVEN the book's Table 3.6-2 (level flight at sea level, xcg = 0.35), values as reproduced
  // in AlexS12/FlightMechanicsSimulator.jl test/f16/trimmer.jl ("page 193 table 3.6-2"):
  // V_T [ft/s], throttle, alpha [deg], elevator [deg]. The book prints 3 significant digits; the
  // transcription drops trailing zeros (0.16, 0.2, -0.9, -0.09), so each tolerance is half a unit
  // of the last digit as written, never finer than the 3rd significant digit.
  struct Row {
    double vt_ftps, throttle, alpha_deg, elevator_deg;
  };
  const Row rows[] = {{130, 0.816, 45.6, 20.1},   {140, 0.736, 40.3, -1.36},  {150, 0.619, 34.6, 0.173},
                      {170, 0.464, 27.2, 0.621},  {200, 0.287, 19.7, 0.723},  {260, 0.148, 11.6, -0.09},
                      {300, 0.122, 8.49, -0.591}, {350, 0.107, 5.87, -0.539}, {400, 0.108, 4.16, -0.591},
                      {440, 0.113, 3.19, -0.671}, {500, 0.137, 2.14, -0.756}, {540, 0.16, 1.63, -0.798},
                      {600, 0.2, 1.04, -0.846},   {640, 0.23, 0.742, -0.871}, {700, 0.282, 0.382, -0.9},
                      {800, 0.378, -0.045, -0.943}};
  // half a unit of the 3rd significant digit, or of the last written digit if coarser
  auto tol = [](double v, int written_decimals) {
    const double third = 0.5 * std::pow(10.0, std::floor(std::log10(std::fabs(v))) - 2.0);
    return std::max(third, 0.5 * std::pow(10.0, -written_decimals));
  };
  auto decimals = [](double v) {  // digits after the point as written in `rows`
    for (int d = 0; d < 6; ++d)
      if (std::fabs(v * std::pow(10.0, d) - std::round(v * std::pow(10.0, d))) < 1e-9) return d;
    return 6;
  };
  for (const Row& r : rows) {
    f16::TrimRequest req = request_502(0.35, 0.0);
    req.vt_mps = r.vt_ftps * navmc::units::kFoot_m;
    const f16::TrimResult t = f16::trim(req);
    EXPECT_NEAR(t.u.throttle, r.throttle, tol(r.throttle, decimals(r.throttle))) << r.vt_ftps;
    EXPECT_NEAR(t.x.alpha_rad * kDegPerRad, r.alpha_deg, tol(r.alpha_deg, decimals(r.alpha_deg))) << r.vt_ftps;
    EXPECT_NEAR(t.u.elevator_rad * kDegPerRad, r.elevator_deg, tol(r.elevator_deg, decimals(r.elevator_deg)))
        << r.vt_ftps;
    EXPECT_LT(t.residual, 1e-20) << r.vt_ftps;
  }
}

TEST(F16Trim, UntrimmableRequestsThrowTrimError) {
  // 80 ft/s at sea level: qbar S = 2300 lbf cannot carry 20 500 lbf at any alpha
  f16::TrimRequest slow = request_502(0.35, 0.0);
  slow.vt_mps = 80.0 * navmc::units::kFoot_m;
  try {
    f16::trim(slow);
    FAIL() << "80 ft/s trimmed";
  } catch (const f16::TrimError& e) {
    EXPECT_GT(e.residual(), 1e-6);
    EXPECT_NE(std::string(e.what()).find("best residual"), std::string::npos) << e.what();
    EXPECT_TRUE(e.best().at_bound.any()) << e.what();
    EXPECT_NE(std::string(e.what()).find("at bound: "), std::string::npos) << e.what();
  }
  // 3000 ft/s (Mach 2.7) at sea level: drag exceeds full (extrapolated) afterburner thrust
  f16::TrimRequest fast = request_502(0.35, 0.0);
  fast.vt_mps = 3000.0 * navmc::units::kFoot_m;
  try {
    f16::trim(fast);
    FAIL() << "3000 ft/s trimmed";
  } catch (const f16::TrimError& e) {
    EXPECT_GT(e.residual(), 1e-6);
    EXPECT_TRUE(e.best().at_bound.throttle) << e.what();
    EXPECT_NE(std::string(e.what()).find("throttle"), std::string::npos) << e.what();
  }
}

TEST(F16Trim, RequestValidateNamesTheField) {
  f16::TrimRequest r = request_502(0.35, 0.0);
  r.vt_mps = 0.0;
  EXPECT_EQ(navmc::test::expect_config_error([&] { f16::trim(r); }).field(), "vt_mps");
  r = request_502(0.35, 0.0);
  r.h_m = 20000.0;
  EXPECT_EQ(navmc::test::expect_config_error([&] { f16::trim(r); }).field(), "h_m");
  r = request_502(0.35, 0.0);
  r.gamma_rad = 2.0;
  EXPECT_EQ(navmc::test::expect_config_error([&] { f16::trim(r); }).field(), "gamma_rad");
  f16::TrimOptions o;
  o.max_iterations = 0;
  EXPECT_EQ(navmc::test::expect_config_error([&] { f16::trim(request_502(0.35, 0.0), o); }).field(),
            "max_iterations");
}

}  // namespace
