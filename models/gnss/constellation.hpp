#pragma once
/// @file constellation.hpp
/// Where satellite states come from. A SatelliteSource answers "where is GPS PRN p at GPS
/// time t, and what is its clock" — from broadcast ephemerides (broadcast.hpp), precise SP3
/// orbits (Sp3Source below) or the built-in constellation (builtin_constellation.hpp). The
/// measurement model evaluates the true satellites through one source and the receiver its
/// own view of them through another (normally the same broadcast data).
///
/// Sources are immutable after construction and safe to share between threads.

#include <memory>
#include <optional>
#include <utility>
#include <string>
#include <vector>

#include "gnss/ephemeris.hpp"
#include "gnss/rinex_nav.hpp"
#include "gnss/sp3.hpp"

namespace navmc::gnss {

inline constexpr int kMaxGpsPrn = 32;

class SatelliteSource {
 public:
  virtual ~SatelliteSource() = default;
  /// GPS PRNs the source may provide, ascending.
  virtual const std::vector<int>& prns() const = 0;
  /// State of `prn` at t (ECEF at t, no transit-time correction), or nullopt when the source
  /// has no usable data for it then (unhealthy, outside every fit interval, outside the file).
  virtual std::optional<SatState> state(int prn, GpsTime t) const = 0;
  /// Broadcast ionosphere coefficients the source carries, if any.
  virtual std::optional<KlobucharCoefficients> klobuchar() const { return std::nullopt; }
  /// One line naming the source (file name, or "built-in ...").
  virtual std::string describe() const = 0;
  /// The time span the source has data for; nullopt = any epoch.
  struct Span {
    GpsTime first, last;
  };
  virtual std::optional<Span> coverage() const { return std::nullopt; }
};

/// Precise orbits from an SP3 file (GPS satellites only). The clock gets the periodic
/// relativistic term −2 r·v/c² that IGS clocks leave out, so that it compares with a
/// broadcast clock (af0 + af1 Δt + af2 Δt² + Δt_r). TGD = 0: SP3 clocks refer to the
/// ionosphere-free P1/P2 combination, as the broadcast af0 does.
class Sp3Source : public SatelliteSource {
 public:
  explicit Sp3Source(Sp3Data data, int order = 10);
  const std::vector<int>& prns() const override { return prns_; }
  /// nullopt also when the clock is missing (a satellite without a clock cannot be ranged).
  std::optional<SatState> state(int prn, GpsTime t) const override;
  std::string describe() const override;
  std::optional<Span> coverage() const override;
  const Sp3Orbit& orbit() const { return orbit_; }

 private:
  Sp3Orbit orbit_;
  std::vector<int> prns_;
};

/// A truth source with the L1 group delays of another: the states of `orbits` (precise orbits
/// and clocks, which carry no TGD) with each satellite's TGD from `delays` (the broadcast
/// ephemerides of the same day, the only source of it). The true L1 pseudorange contains the
/// satellite's real group delay c·TGD, which a receiver removes with the broadcast value; a
/// truth without it would add −c·TGD (0.4–6 m per satellite) to every simulated range.
/// A satellite that `delays` has no state for at t keeps TGD = 0. The ionosphere the signals
/// carry is the broadcast model of `delays` too (precise orbits have none): the receiver's
/// model then removes the modelled delay, and what it cannot remove is the budget's residual,
/// as with a single source for both (without it the receiver's Klobuchar model, corrected with
/// the day's coefficients, and the signals' default one differ by metres per satellite).
class WithGroupDelays : public SatelliteSource {
 public:
  WithGroupDelays(std::shared_ptr<const SatelliteSource> orbits, std::shared_ptr<const SatelliteSource> delays)
      : orbits_(std::move(orbits)), delays_(std::move(delays)) {}
  const std::vector<int>& prns() const override { return orbits_->prns(); }
  std::optional<SatState> state(int prn, GpsTime t) const override {
    std::optional<SatState> s = orbits_->state(prn, t);
    if (s) {
      if (const std::optional<SatState> d = delays_->state(prn, t)) s->tgd_s = d->tgd_s;
    }
    return s;
  }
  std::optional<KlobucharCoefficients> klobuchar() const override {
    const std::optional<KlobucharCoefficients> k = orbits_->klobuchar();
    return k ? k : delays_->klobuchar();
  }
  std::string describe() const override { return orbits_->describe() + ", L1 group delays from " + delays_->describe(); }
  std::optional<Span> coverage() const override { return orbits_->coverage(); }

 private:
  std::shared_ptr<const SatelliteSource> orbits_, delays_;
};

}  // namespace navmc::gnss
