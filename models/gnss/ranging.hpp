#pragma once
/// @file ranging.hpp
/// What a receiver makes of one satellite's pseudorange and rate before it solves for
/// anything: the satellite's state at transmission from its own ephemeris source, the
/// satellite-clock and group-delay corrections, and the range and line of sight from a given
/// receiver position through the transit time and the Earth's rotation during it (Sagnac).
/// Shared by the single-epoch PVT (pvt.hpp) and the tightly coupled EGI filter
/// (nav/egi_tightly_coupled.hpp), which predicts each pseudorange from its own position.
///
/// References: IS-GPS-200 §20.3.3.3.3 (satellite clock, TGD), §20.3.3.4.3.3.2 (ω_ie);
/// Groves 2nd ed. §8.5.3 (eq. 8.34–8.36: transit time and the frame rotation), §9.4.1.
///
/// The corrected pseudorange is P_c = P + c·dt_sv − c·TGD; with the receiver's atmosphere
/// models I, T subtracted, P_c − I − T = |R_z(−ω_ie τ) r_s(t_tx) − r| + b + ε. The transmission
/// time is t_sv − dt_sv + TGD + (I + T)/c, t_sv = t_rcv − P/c the satellite-clock time the
/// receiver's time tag and the pseudorange give; the satellite is evaluated at t_sv and carried
/// back to transmission along its velocity. The pseudorange rate is Ṗ + c·dṫ_sv = u·(v_s' −
/// v)/(1 − κ) + c·dṪ with κ = u·(dR/dτ r_s − v_s')/c (the rate of the transit time).

#include <optional>

#include "core/types.hpp"
#include "gnss/constellation.hpp"
#include "gnss/gps_time.hpp"
#include "messages/messages.hpp"

namespace navmc::gnss {

/// One satellite's signal as the receiver reconstructs it from its ephemeris source.
struct TransmittedSignal {
  int prn = 0;
  Vec3 r_sv = Vec3::Zero();  ///< [m] position at the satellite-clock time t_sv (whole ns), ECEF of then
  double back_s = 0.0;       ///< [s] from t_sv back to transmission, before the atmosphere: rest + dt_sv − TGD
  Vec3 r_s = Vec3::Zero();   ///< [m] position at transmission (before the atmosphere's share of it)
  Vec3 v_s = Vec3::Zero();   ///< [m/s] velocity at transmission
  double p_corr = 0.0;       ///< [m] P + c dt_sv − c TGD
  double rate_corr = 0.0;    ///< [m/s] Ṗ + c dṫ_sv
};

/// The receiver's time tag of an epoch, whole nanoseconds of GPST plus the sub-ns rest.
struct ReceiverTimeTag {
  GpsTime whole;
  double frac_s = 0.0;
};

struct ObservationEpoch;  // measurements.hpp
/// The time tag the receiver gives a generated epoch: its true time plus its clock offset dT.
ReceiverTimeTag receiver_time_tag(const ObservationEpoch& epoch);

/// The signal of measurement `m` tagged `tag`, or nullopt when `ephemeris` has no state for it.
std::optional<TransmittedSignal> transmitted_signal(const GnssMeasurement& m, const ReceiverTimeTag& tag,
                                                    const SatelliteSource& ephemeris);

/// The geometry of a signal seen from receiver r (ECEF at reception) moving at v.
struct RangeGeometry {
  double range_m = 0.0;     ///< [m] |R_z(−ω_ie τ) r_s − r|
  Vec3 los_e = Vec3::Zero();///< [-] unit line of sight receiver → satellite, ECEF
  double tau_s = 0.0;       ///< [s] transit time
  double rate_mps = 0.0;    ///< [m/s] u·(v_s' − v)/(1 − κ): the range rate (no clocks)
  double rate_gain = 1.0;   ///< [-] 1/(1 − κ): ∂rate/∂(−u·v)
};

/// The geometry of `s` from r, v with the receiver's atmosphere model `atmosphere_m` (I + T),
/// the transit time by three fixed-point iterations from |r_s − r|/c (converged below 1e-15 s).
RangeGeometry range_geometry(const TransmittedSignal& s, double atmosphere_m, const Vec3& r_eb_e, const Vec3& v_eb_e);

/// [m] What a receiver evaluating `receiver` (its broadcast ephemeris) gets wrong of the range
/// of measurement `m`, when the satellites fly `truth`: the pseudorange it explains by its
/// satellite position and clock less what the truth's explain, both seen from the true r, v
/// (ECEF) at the time tag, (P_corr − ρ)_receiver − (P_corr − ρ)_truth = c(dt_rx − dt_true) −
/// c(TGD_rx − TGD_true) − (ρ_rx − ρ_true). It adds to the measurement's own errors in what the
/// receiver sees (orbit and clock errors: a slowly varying error per satellite). 0 where either
/// source has no state for the signal.
double ephemeris_range_error_m(const GnssMeasurement& m, const ReceiverTimeTag& tag, const SatelliteSource& receiver,
                               const SatelliteSource& truth, const Vec3& r_eb_e, const Vec3& v_eb_e);

}  // namespace navmc::gnss
