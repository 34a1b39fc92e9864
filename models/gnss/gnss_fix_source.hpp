#pragma once
/// @file gnss_fix_source.hpp
/// A GNSS receiver as a fix source for the loosely coupled EGI: satellites → pseudoranges and
/// rates (measurements.hpp) → least-squares PVT (pvt.hpp) → a position / velocity fix with
/// the covariance the receiver computes, resolved in NED.
///
/// The receiver evaluates the satellites from `receiver_ephemeris` (normally the same
/// broadcast data as `truth`: the orbit and clock errors then live in the error budget) and
/// weights and reports with the assumed budget. Each fix warm-starts from the last one carried
/// forward by its velocity. An
/// epoch with fewer than 4 usable satellites gives valid = false (an outage the EGI coasts
/// through), not an error.
///
/// Scheduled events (gnss_events.hpp: a raised mask, satellites lost, jamming, a range
/// fault) edit a copy of each generated epoch before the solution; the generator's epoch and
/// its error processes are untouched by them.
///
/// Time: run time t [ns] maps to GPS time epoch + t.

#include <memory>
#include <optional>

#include "gnss/gnss_events.hpp"
#include "gnss/measurements.hpp"
#include "gnss/pvt.hpp"
#include "messages/messages.hpp"

namespace navmc::gnss {

class SatelliteFixSource : public FixSource {
 public:
  /// `truth_cfg` drives the measurements (true budget, clock, mask, atmosphere); `pvt_cfg`
  /// is the receiver's (assumed budget, corrections); `events` edit what it tracks (none by
  /// default). Validates both configurations (ConfigError).
  SatelliteFixSource(const GnssReceiverConfig& truth_cfg, const PvtConfig& pvt_cfg,
                     std::shared_ptr<const SatelliteSource> truth, std::shared_ptr<const SatelliteSource> receiver_ephemeris,
                     GpsTime epoch, std::uint64_t seed, std::uint64_t run, std::uint32_t instance = 0,
                     GnssEventSchedule events = {});

  Ticks period() const override { return period_; }
  GnssFix fix(Ticks t, const earth::Lla& true_pos, const Vec3& true_v_n) override;

  /// The last epoch's measurements (after the events: what the solution used) and solution.
  const ObservationEpoch& last_epoch() const { return *last_epoch_; }
  const PvtSolution& last_solution() const { return last_; }
  /// The events and their state (the PRN each step hit).
  const GnssEventSchedule& events() const { return events_; }

  /// Truth, for analysis: the fix the receiver would have solved from the last epoch's
  /// measurements without their multipath and code noise (ε_mp, ε_n) and without the rates'
  /// per-satellite white noise, so that its error is the last fix's Gauss–Markov part: the
  /// truth of a loosely coupled filter's fix-error states, whose model takes the rest of the
  /// fix error for white measurement noise. Same satellites, same weights; valid = false
  /// where the last fix was invalid. Solves a second PVT: call it only where it is scored.
  GnssFix correlated_fix();

 private:
  MeasurementGenerator gen_;
  PvtConfig pvt_;
  std::shared_ptr<const SatelliteSource> receiver_;
  GpsTime epoch_;
  Ticks period_;
  GnssEventSchedule events_;
  ObservationEpoch edited_;  ///< the generator's epoch after the events (used when there are any)
  ObservationEpoch correlated_;  ///< the last epoch without its white errors (correlated_fix)
  const ObservationEpoch* last_epoch_ = nullptr;
  PvtSolution last_;
  std::optional<Vec3> last_r_;  ///< [m] warm start of the next solution
};

}  // namespace navmc::gnss
