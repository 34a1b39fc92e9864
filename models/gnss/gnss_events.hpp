#pragma once
/// @file gnss_events.hpp
/// Scheduled events that change what a GNSS receiver tracks, or what one satellite's
/// pseudorange says, for a while: the scenario's `[[scenario.gnss_events]]`. They let a
/// campaign set a loosely coupled EGI (which needs 4 satellites for a fix) against a tightly
/// coupled one (which can use 1, 2 or 3, and sees each range's fault) on the same sky.
///
/// An event is active at flight time t when start ≤ t < start + duration, both taken to the
/// nearest nanosecond as an aiding outage's are (engine/campaign.hpp, AidingOutage). Each
/// kind models:
///  - `mask`:   the elevation mask raised to `mask_rad` — terrain masking, or the airframe
///              shading the antenna in a bank: satellites below it are not tracked;
///  - `remove`: the PRNs `prns` are not tracked — satellite failures (set unhealthy), or
///              jamming of some channels;
///  - `keep`:   only the `keep` satellites of highest elevation are tracked — partial
///              jamming, where the strongest signals (high elevation, antenna gain) survive
///              longest; keep = 0 loses every satellite (full jamming);
///  - `step`:   the pseudorange of PRN `prn` carries `step_m` more — a satellite clock jump
///              or any range fault a receiver's integrity monitor should catch. prn = 0 names
///              the tracked satellite of highest elevation at the first epoch inside the
///              event that tracks any (so a dispersed epoch still hits a visible one); that
///              PRN is kept for the rest of the event.
///
/// Events only filter or edit an epoch the measurement generator (measurements.hpp) already
/// made: the satellites' error processes, the receiver clock and the random streams advance
/// as without them (the world goes on), so a run with events differs from one without only in
/// what the receiver is given. With several events active at once, the ones that choose
/// satellites by what they are (mask, remove) apply first, in file order; then keep (the
/// highest of those left); then the steps, on the satellites still tracked (a step on a PRN
/// not tracked at an epoch changes nothing there).

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "gnss/constellation.hpp"
#include "gnss/measurements.hpp"

namespace navmc::gnss {

/// One scheduled event (SI; the campaign file's degrees are converted once when read).
struct GnssEvent {
  enum class Kind {
    mask,    ///< elevation mask raised to mask_rad
    remove,  ///< the PRNs in `prns` not tracked
    keep,    ///< only the `keep` highest-elevation satellites tracked
    step,    ///< `step_m` added to PRN `prn`'s pseudorange
  };
  Kind kind = Kind::mask;
  double start_s = 0.0;     ///< [s] flight time of the start, ≥ 0
  double duration_s = 0.0;  ///< [s] > 0: active for start ≤ t < start + duration
  double mask_rad = 0.0;    ///< [rad] mask: the raised elevation mask, in [0, π/2)
  std::vector<int> prns;    ///< [-] remove: PRNs 1 … kMaxGpsPrn
  int keep = 0;             ///< [-] keep: satellites kept, 0 … kMaxGpsPrn
  int prn = 0;              ///< [-] step: the PRN, 1 … kMaxGpsPrn, or 0 for the highest tracked
  double step_m = 0.0;      ///< [m] step: added to that pseudorange, finite

  /// Throws ConfigError naming the field (start_s, duration_s, mask_rad, prns, keep, prn,
  /// step_m) unless the values of this kind are in range; the other kinds' fields are not
  /// looked at.
  void validate() const;
};

/// The events of one receiver over one flight, and their state (the PRN a prn = 0 step
/// chose). One per run: build it from the events, then call apply() at every epoch in time
/// order.
class GnssEventSchedule {
 public:
  GnssEventSchedule() = default;
  /// Validates each event (ConfigError, field `events[i].<field>`).
  explicit GnssEventSchedule(std::vector<GnssEvent> events);

  /// Edits `epoch`, the receiver's measurements at flight time t_s [s] (taken to the nearest
  /// ns), for the events active then: removes the observations no longer tracked (the rest
  /// keep their order, `count` follows) and adds each active step to its satellite's
  /// pseudorange_m (nothing else of the observation changes: its truth components stay
  /// the generator's). No allocation.
  void apply(double t_s, ObservationEpoch& epoch);

  /// The PRN step event `event` adds its step to: its `prn`, or for prn = 0 the one chosen
  /// at its first epoch (0 until then). 0 for the other kinds; throws std::out_of_range for
  /// an index past the events.
  int step_prn(std::size_t event) const;

  const std::vector<GnssEvent>& events() const { return events_; }
  bool empty() const { return events_.empty(); }

 private:
  /// An event's window on the ns grid and what apply() needs of it.
  struct Window {
    std::int64_t start_ns = 0, end_ns = 0;  ///< [ns] active for start ≤ t < end
    std::array<bool, kMaxGpsPrn + 1> removed{};  ///< remove: by PRN
    int step_prn = 0;                            ///< step: the PRN hit (0: not chosen yet)
  };
  std::vector<GnssEvent> events_;
  std::vector<Window> windows_;  ///< one per event
};

}  // namespace navmc::gnss
