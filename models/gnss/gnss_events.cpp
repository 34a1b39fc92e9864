#include "gnss/gnss_events.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "core/error.hpp"
#include "core/time.hpp"

namespace navmc::gnss {
namespace {

/// [ns] a time in seconds to the nearest ns (as the engine takes an outage's start and end).
std::int64_t nearest_ns(double t_s) { return std::llround(t_s * static_cast<double>(kTicksPerSecond)); }

/// Keeps the observations `keep(i, o)` accepts (o the i-th of the epoch as it came), in
/// their order; `count` follows.
template <class Keep>
void filter(ObservationEpoch& epoch, Keep keep) {
  int n = 0;
  for (int i = 0; i < epoch.count; ++i) {
    const Observation& o = epoch.obs[static_cast<std::size_t>(i)];
    if (!keep(i, o)) continue;
    if (n != i) epoch.obs[static_cast<std::size_t>(n)] = o;
    ++n;
  }
  epoch.count = n;
}

/// Whether a ranks above b by elevation (ties, which the geometry makes exact only by
/// accident, to the lower PRN, so that the order is total).
bool higher(const Observation& a, const Observation& b) {
  return a.elevation_rad > b.elevation_rad || (a.elevation_rad == b.elevation_rad && a.prn < b.prn);
}

}  // namespace

void GnssEvent::validate() const {
  require(std::isfinite(start_s) && start_s >= 0.0, "start_s", start_s, "must be >= 0");
  require(std::isfinite(duration_s) && duration_s > 0.0, "duration_s", duration_s, "must be > 0");
  switch (kind) {
    case Kind::mask:
      require(mask_rad >= 0.0 && mask_rad < 0.5 * std::numbers::pi, "mask_rad", mask_rad, "must be in [0, pi/2)");
      break;
    case Kind::remove:
      require(!prns.empty(), "prns", "[]", "must name at least one PRN");
      for (std::size_t k = 0; k < prns.size(); ++k) {
        require(prns[k] >= 1 && prns[k] <= kMaxGpsPrn, "prns[" + std::to_string(k) + "]", prns[k],
                "must be a GPS PRN in [1, 32]");
      }
      break;
    case Kind::keep: require(keep >= 0 && keep <= kMaxGpsPrn, "keep", keep, "must be in [0, 32]"); break;
    case Kind::step:
      require(prn >= 0 && prn <= kMaxGpsPrn, "prn", prn, "must be in [0, 32] (0: the highest tracked satellite)");
      require(std::isfinite(step_m), "step_m", step_m, "must be finite");
      break;
  }
}

GnssEventSchedule::GnssEventSchedule(std::vector<GnssEvent> events) : events_(std::move(events)) {
  windows_.reserve(events_.size());
  for (std::size_t i = 0; i < events_.size(); ++i) {
    const GnssEvent& e = events_[i];
    try {
      e.validate();
    } catch (const ConfigError& err) {
      throw ConfigError("events[" + std::to_string(i) + "]." + err.field(), err.value(), err.rule());
    }
    Window w;
    w.start_ns = nearest_ns(e.start_s);
    w.end_ns = nearest_ns(e.start_s + e.duration_s);
    for (int p : e.prns) w.removed[static_cast<std::size_t>(p)] = true;
    if (e.kind == GnssEvent::Kind::step) w.step_prn = e.prn;
    windows_.push_back(w);
  }
}

void GnssEventSchedule::apply(double t_s, ObservationEpoch& epoch) {
  const std::int64_t t = nearest_ns(t_s);
  const auto active = [&](std::size_t i) { return t >= windows_[i].start_ns && t < windows_[i].end_ns; };
  using Kind = GnssEvent::Kind;
  // What the satellites are: below the raised mask, or removed.
  for (std::size_t i = 0; i < events_.size(); ++i) {
    if (!active(i)) continue;
    const GnssEvent& e = events_[i];
    if (e.kind == Kind::mask) {
      filter(epoch, [&](int, const Observation& o) { return o.elevation_rad >= e.mask_rad; });
    } else if (e.kind == Kind::remove) {
      const Window& w = windows_[i];
      filter(epoch, [&](int, const Observation& o) { return !w.removed[static_cast<std::size_t>(o.prn)]; });
    }
  }
  // How many survive: the highest `keep` of those left (a rank by counting, n ≤ 32).
  for (std::size_t i = 0; i < events_.size(); ++i) {
    if (!active(i) || events_[i].kind != Kind::keep || epoch.count <= events_[i].keep) continue;
    std::array<bool, kMaxGnssChannels> kept{};
    for (int a = 0; a < epoch.count; ++a) {
      int above = 0;
      for (int b = 0; b < epoch.count; ++b) {
        above += higher(epoch.obs[static_cast<std::size_t>(b)], epoch.obs[static_cast<std::size_t>(a)]) ? 1 : 0;
      }
      kept[static_cast<std::size_t>(a)] = above < events_[i].keep;
    }
    filter(epoch, [&](int a, const Observation&) { return kept[static_cast<std::size_t>(a)]; });
  }
  // The faults, on the satellites still tracked.
  for (std::size_t i = 0; i < events_.size(); ++i) {
    if (!active(i) || events_[i].kind != Kind::step) continue;
    Window& w = windows_[i];
    if (w.step_prn == 0) {  // chosen at the first epoch that tracks a satellite, then kept
      const Observation* highest = nullptr;
      for (int k = 0; k < epoch.count; ++k) {
        const Observation& o = epoch.obs[static_cast<std::size_t>(k)];
        if (!highest || higher(o, *highest)) highest = &o;
      }
      if (highest) w.step_prn = highest->prn;
    }
    for (int k = 0; k < epoch.count; ++k) {
      Observation& o = epoch.obs[static_cast<std::size_t>(k)];
      if (o.prn == w.step_prn) o.pseudorange_m += events_[i].step_m;
    }
  }
}

int GnssEventSchedule::step_prn(std::size_t event) const {
  if (event >= events_.size()) {
    throw std::out_of_range("GnssEventSchedule::step_prn: event " + std::to_string(event) + " of " +
                            std::to_string(events_.size()));
  }
  return windows_[event].step_prn;
}

}  // namespace navmc::gnss
