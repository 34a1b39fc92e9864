#pragma once
/// @file builtin_constellation.hpp
/// The built-in GPS constellation: usable at any epoch, with no file.
///
/// Source: the broadcast ephemerides of a real day, 2020-06-25 (GPS week 2111), as logged in
/// the RINEX 3.05 navigation file MOJN00DNK_R_20201770000_01D_MN.rnx (station MOJN, Denmark;
/// IGS data, via the georust/rinex test resources; sha256 f5f4d3f8…a883d, see
/// shared/data/gnss/PROVENANCE.md): for each of the 31 GPS satellites broadcasting that day
/// (G23 did not appear in the file), the healthy record whose toe is closest to
/// 2020-06-25T12:00:00 GPST, transcribed with its line number in that file.
///
/// Kept, almanac style (IS-GPS-200 §20.3.3.5.2.1 evaluates the almanac with the ephemeris
/// equations and zero corrections): √A, e, i0, Ω0, Ω̇, ω, M0, Δn, af0, af1 at toe. Dropped:
/// the harmonic corrections (Crs, Crc, Cus, Cuc, Cis, Cic: a few hundred metres) and IDOT
/// (whose linear growth would tilt the planes by ~1° per year away from the reference day).
///
/// Any epoch: the elements are carried by whole weeks to the week nearest t — mean anomaly by
/// n·Δ, node by (Ω̇ − ω_ie)·Δ — so the orbits precess with the secular J2 node rate; the
/// clock repeats its reference-week polynomial. Near 2020-06-25 the positions are within a
/// few kilometres of the real satellites (tests/gnss/gnss_test.cpp compares with the IGS precise
/// orbits of that day); months or years away the along-track phases drift (no drag-free
/// resonance or manoeuvres modelled), so the sky is a realistic 31-satellite geometry, not
/// the real sky of that date. Load a navigation file for the real one.

#include "gnss/constellation.hpp"

namespace navmc::gnss {

/// Almanac-level elements of one satellite at its reference time toe.
struct AlmanacElements {
  int prn = 0;
  int source_line = 0;         ///< [-] line of the record in the source RINEX file
  int toe_week = 0;            ///< [-] full GPS week of toe
  double toe_s = 0.0;          ///< [s] toe, time of week
  double sqrt_a_sqrtm = 0.0;   ///< [√m]
  double e = 0.0;              ///< [-]
  double i0_rad = 0.0;         ///< [rad]
  double omega0_rad = 0.0;     ///< [rad] longitude of the ascending node at the weekly epoch
  double omega_dot_rps = 0.0;  ///< [rad/s]
  double omega_rad = 0.0;      ///< [rad] argument of perigee
  double m0_rad = 0.0;         ///< [rad] mean anomaly at toe
  double delta_n_rps = 0.0;    ///< [rad/s]
  double af0_s = 0.0;          ///< [s]
  double af1_sps = 0.0;        ///< [s/s]
};

class BuiltinConstellation : public SatelliteSource {
 public:
  BuiltinConstellation();
  const std::vector<int>& prns() const override { return prns_; }
  std::optional<SatState> state(int prn, GpsTime t) const override;
  std::string describe() const override;

  /// The transcribed table.
  static const std::vector<AlmanacElements>& elements();
  /// The ephemeris record equivalent to satellite `prn`'s elements carried to the week
  /// nearest t (no corrections, IDOT = 0); the building block of state().
  static LnavEphemeris ephemeris_near(const AlmanacElements& a, GpsTime t);

 private:
  std::vector<int> prns_;
  std::vector<int> index_;  ///< [prn] row in elements(), or -1
};

}  // namespace navmc::gnss
