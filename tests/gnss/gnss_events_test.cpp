// Scheduled GNSS events (models/gnss/gnss_events.hpp) on epochs the measurement generator
// makes from the built-in constellation: each kind removes exactly what it names, or adds
// exactly its step to one pseudorange, only while active, and never touches the generator.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/units.hpp"
#include "earth/earth.hpp"
#include "gnss/builtin_constellation.hpp"
#include "gnss/gnss_events.hpp"
#include "gnss/gnss_fix_source.hpp"
#include "gnss/measurements.hpp"
#include "gnss_flight.hpp"

namespace navmc::gnss {
namespace {

using test::builtin_source;
using test::Flight;  // north-east at 200 m/s, 3 km up over Seoul

/// The flight's start in GPS time: 2021-02-23 03:00, with ≥ 8 satellites above 10°.
const GpsTime kT0 = GpsTime::from_calendar(2021, 2, 23, 3, 0, 0.0);

/// The generator's epoch at flight time t_s (one epoch per fresh generator: the same key).
ObservationEpoch generated_epoch(double t_s) {
  MeasurementGenerator gen(GnssReceiverConfig{}, builtin_source(), 1, 0);
  const Flight f;
  return gen.generate(add_seconds(kT0, t_s), f.r_e(t_s), f.v_e());
}

GnssEvent event(GnssEvent::Kind kind, double start_s, double duration_s) {
  GnssEvent e;
  e.kind = kind;
  e.start_s = start_s;
  e.duration_s = duration_s;
  return e;
}

/// Every field of two observations, bit for bit (doubles compared with ==: no tolerance).
void expect_same(const Observation& a, const Observation& b) {
  EXPECT_EQ(a.prn, b.prn);
  EXPECT_EQ(a.pseudorange_m, b.pseudorange_m) << "G" << a.prn;
  EXPECT_EQ(a.range_rate_mps, b.range_rate_mps) << "G" << a.prn;
  EXPECT_EQ(a.doppler_hz, b.doppler_hz) << "G" << a.prn;
  EXPECT_EQ(a.azimuth_rad, b.azimuth_rad) << "G" << a.prn;
  EXPECT_EQ(a.elevation_rad, b.elevation_rad) << "G" << a.prn;
  EXPECT_EQ(a.range_m, b.range_m) << "G" << a.prn;
  EXPECT_EQ(a.iono_m, b.iono_m) << "G" << a.prn;
  EXPECT_EQ(a.tropo_m, b.tropo_m) << "G" << a.prn;
  EXPECT_EQ(a.error_m, b.error_m) << "G" << a.prn;
  EXPECT_EQ(a.rate_error_mps, b.rate_error_mps) << "G" << a.prn;
  EXPECT_EQ(a.transit_s, b.transit_s) << "G" << a.prn;
}

/// The epoch-level fields and every observation, bit for bit.
void expect_same(const ObservationEpoch& a, const ObservationEpoch& b) {
  EXPECT_EQ(a.t.ns, b.t.ns);
  EXPECT_EQ(a.receiver_time_offset_s, b.receiver_time_offset_s);
  EXPECT_EQ(a.clock.bias_s, b.clock.bias_s);
  EXPECT_EQ(a.clock.drift_sps, b.clock.drift_sps);
  ASSERT_EQ(a.count, b.count);
  for (int i = 0; i < a.count; ++i) expect_same(a.obs[static_cast<std::size_t>(i)], b.obs[static_cast<std::size_t>(i)]);
}

/// The observations of `all` that `keep` accepts, in order: what an event should leave.
template <class Keep>
ObservationEpoch expected_subset(const ObservationEpoch& all, Keep keep) {
  ObservationEpoch out = all;
  out.count = 0;
  for (int i = 0; i < all.count; ++i) {
    const Observation& o = all.obs[static_cast<std::size_t>(i)];
    if (keep(o)) out.obs[static_cast<std::size_t>(out.count++)] = o;
  }
  return out;
}

TEST(GnssEvents, MaskDropsExactlyTheSatellitesBelowTheRaisedMask) {
  // GIVEN an epoch with satellites above and below 35°
  const ObservationEpoch all = generated_epoch(0.0);
  constexpr double kMask_rad = 35.0 * units::kDeg_rad;
  const auto above = [&](const Observation& o) { return o.elevation_rad >= kMask_rad; };
  const auto n_above = std::count_if(all.obs.begin(), all.obs.begin() + all.count, above);
  ASSERT_GE(n_above, 2);
  ASSERT_LT(n_above, all.count);
  // WHEN the mask is raised to 35° for the epoch
  GnssEvent e = event(GnssEvent::Kind::mask, 0.0, 10.0);
  e.mask_rad = kMask_rad;
  GnssEventSchedule events({e});
  ObservationEpoch edited = all;
  events.apply(0.0, edited);
  // THEN exactly those above it are left, in their order, unchanged
  expect_same(edited, expected_subset(all, above));
}

TEST(GnssEvents, RemoveDropsThePrnsNamed) {
  // GIVEN an epoch, and an event naming its first and third satellites and one not in view
  const ObservationEpoch all = generated_epoch(0.0);
  ASSERT_GE(all.count, 5);
  const int p0 = all.obs[0].prn, p2 = all.obs[2].prn;
  int unseen = 1;
  const auto in_view = [&](int prn) {
    return std::any_of(all.obs.begin(), all.obs.begin() + all.count, [&](const Observation& o) { return o.prn == prn; });
  };
  while (in_view(unseen)) ++unseen;
  GnssEvent e = event(GnssEvent::Kind::remove, 0.0, 10.0);
  e.prns = {p2, unseen, p0};
  GnssEventSchedule events({e});
  // WHEN applied
  ObservationEpoch edited = all;
  events.apply(0.0, edited);
  // THEN the two in view are gone and nothing else changed
  expect_same(edited, expected_subset(all, [&](const Observation& o) { return o.prn != p0 && o.prn != p2; }));
  EXPECT_EQ(edited.count, all.count - 2);
}

TEST(GnssEvents, KeepNKeepsTheHighestElevationsAndKeepZeroEmptiesTheEpoch) {
  const ObservationEpoch all = generated_epoch(0.0);
  ASSERT_GE(all.count, 6);
  for (const int n : {0, 1, 4, all.count, all.count + 3}) {
    SCOPED_TRACE("keep = " + std::to_string(n));
    // GIVEN the N-th highest elevation of the epoch (N = keep), the lowest one kept
    std::vector<double> el;
    for (int i = 0; i < all.count; ++i) el.push_back(all.obs[static_cast<std::size_t>(i)].elevation_rad);
    std::sort(el.begin(), el.end(), std::greater<>());
    GnssEvent e = event(GnssEvent::Kind::keep, 0.0, 10.0);
    e.keep = n;
    GnssEventSchedule events({e});
    // WHEN applied
    ObservationEpoch edited = all;
    events.apply(0.0, edited);
    // THEN min(N, count) satellites are left: those at or above the N-th elevation, in order
    const int kept = std::min(n, all.count);
    ASSERT_EQ(edited.count, kept);
    if (kept == 0) continue;
    const double lowest = el[static_cast<std::size_t>(kept - 1)];
    expect_same(edited, expected_subset(all, [&](const Observation& o) { return o.elevation_rad >= lowest; }));
  }
}

TEST(GnssEvents, StepAddsExactlyItsStepToOnePseudorange) {
  // GIVEN an epoch and a 150 m step on its second satellite
  const ObservationEpoch all = generated_epoch(0.0);
  ASSERT_GE(all.count, 4);
  constexpr double kStep_m = 150.0;
  GnssEvent e = event(GnssEvent::Kind::step, 0.0, 10.0);
  e.prn = all.obs[1].prn;
  e.step_m = kStep_m;
  GnssEventSchedule events({e});
  EXPECT_EQ(events.step_prn(0), e.prn);
  // WHEN applied
  ObservationEpoch edited = all;
  events.apply(0.0, edited);
  // THEN that pseudorange is the generated one + 150 m, and every other value is as generated
  ObservationEpoch expected = all;
  expected.obs[1].pseudorange_m = all.obs[1].pseudorange_m + kStep_m;
  expect_same(edited, expected);
  EXPECT_NE(edited.obs[1].pseudorange_m, all.obs[1].pseudorange_m);
}

TEST(GnssEvents, StepOnPrnZeroPicksTheHighestTrackedSatelliteAndKeepsIt) {
  // GIVEN a step on "the highest satellite" from 1 s, not yet chosen
  GnssEvent e = event(GnssEvent::Kind::step, 1.0, 60.0);
  e.prn = 0;
  e.step_m = -40.0;
  GnssEventSchedule events({e});
  EXPECT_EQ(events.step_prn(0), 0);
  ObservationEpoch before = generated_epoch(0.0);
  events.apply(0.0, before);
  EXPECT_EQ(events.step_prn(0), 0) << "chosen before the event";
  // WHEN its first epoch comes
  const ObservationEpoch first = generated_epoch(1.0);
  const Observation& highest = *std::max_element(
      first.obs.begin(), first.obs.begin() + first.count,
      [](const Observation& a, const Observation& b) { return a.elevation_rad < b.elevation_rad; });
  ObservationEpoch edited = first;
  events.apply(1.0, edited);
  // THEN it hits the highest satellite
  ASSERT_EQ(events.step_prn(0), highest.prn);
  const int chosen = highest.prn;
  // AND at a later epoch where another satellite is (made) the highest, it stays on the first choice
  ObservationEpoch later = generated_epoch(2.0);
  const auto other = std::find_if(later.obs.begin(), later.obs.begin() + later.count,
                                  [&](const Observation& o) { return o.prn != chosen; });
  ASSERT_NE(other, later.obs.begin() + later.count);
  other->elevation_rad = 0.5 * std::numbers::pi - 1e-3;
  ObservationEpoch later_edited = later;
  events.apply(2.0, later_edited);
  EXPECT_EQ(events.step_prn(0), chosen);
  for (int i = 0; i < later.count; ++i) {
    const Observation &a = later.obs[static_cast<std::size_t>(i)], &b = later_edited.obs[static_cast<std::size_t>(i)];
    EXPECT_EQ(b.pseudorange_m, a.prn == chosen ? a.pseudorange_m + e.step_m : a.pseudorange_m) << "G" << a.prn;
  }
}

TEST(GnssEvents, InactiveBeforeTheStartAndAtStartPlusDuration) {
  // GIVEN every kind active for [10, 15) s
  const ObservationEpoch all = generated_epoch(0.0);
  GnssEvent mask = event(GnssEvent::Kind::mask, 10.0, 5.0), remove = event(GnssEvent::Kind::remove, 10.0, 5.0),
            keep = event(GnssEvent::Kind::keep, 10.0, 5.0), step = event(GnssEvent::Kind::step, 10.0, 5.0);
  mask.mask_rad = 89.0 * units::kDeg_rad;
  remove.prns = {all.obs[0].prn};
  keep.keep = 0;
  step.prn = all.obs[0].prn;
  step.step_m = 1e3;
  for (const GnssEvent& e : {mask, remove, keep, step}) {
    SCOPED_TRACE("kind " + std::to_string(static_cast<int>(e.kind)));
    GnssEventSchedule events({e});
    // WHEN applied just before the start, at the start, just before the end and at the end
    for (const auto& [t_s, active] : {std::pair{9.999999999, false}, std::pair{10.0, true},
                                      std::pair{14.999999999, true}, std::pair{15.0, false}}) {
      ObservationEpoch edited = all;
      events.apply(t_s, edited);
      // THEN the epoch changes exactly inside [start, start + duration)
      const bool changed = edited.count != all.count || edited.obs[0].pseudorange_m != all.obs[0].pseudorange_m;
      EXPECT_EQ(changed, active) << "t = " << t_s << " s";
      if (!active) expect_same(edited, all);
    }
  }
}

TEST(GnssEvents, TheGeneratorsLaterEpochsAreBitIdenticalWithAndWithoutEvents) {
  // GIVEN two receivers of the same key, one with full jamming in [3, 6) s and a step in [2, 8) s
  GnssReceiverConfig cfg;
  const PvtConfig pvt;
  GnssEvent jam = event(GnssEvent::Kind::keep, 3.0, 3.0), fault = event(GnssEvent::Kind::step, 2.0, 6.0);
  jam.keep = 0;
  fault.prn = 0;
  fault.step_m = 30.0;
  SatelliteFixSource plain(cfg, pvt, builtin_source(), builtin_source(), kT0, 4, 2, 0);
  SatelliteFixSource evented(cfg, pvt, builtin_source(), builtin_source(), kT0, 4, 2, 0,
                             GnssEventSchedule({jam, fault}));
  const Flight f;
  for (int k = 0; k <= 12; ++k) {
    // WHEN both fly the same epochs
    const double t_s = k;
    const earth::Lla pos = earth::lla_from_ecef(f.r_e(t_s));
    const GnssFix a = plain.fix(static_cast<Ticks>(k) * kTicksPerSecond, pos, f.v_n);
    const GnssFix b = evented.fix(static_cast<Ticks>(k) * kTicksPerSecond, pos, f.v_n);
    SCOPED_TRACE("t = " + std::to_string(k) + " s");
    // THEN they see the same epoch outside the events, none while jammed, and the generator
    // under the events went on as without them
    EXPECT_TRUE(a.valid);
    if (k >= 3 && k < 6) {
      EXPECT_EQ(evented.last_epoch().count, 0);
      EXPECT_FALSE(b.valid);
    } else if (k < 2 || k >= 8) {
      expect_same(evented.last_epoch(), plain.last_epoch());
      EXPECT_TRUE(b.valid);
    } else {  // the step only: one pseudorange 30 m longer
      ObservationEpoch expected = plain.last_epoch();
      for (int i = 0; i < expected.count; ++i) {
        Observation& o = expected.obs[static_cast<std::size_t>(i)];
        if (o.prn == evented.events().step_prn(1)) o.pseudorange_m += fault.step_m;
      }
      expect_same(evented.last_epoch(), expected);
    }
  }
  EXPECT_NE(evented.events().step_prn(1), 0);
}

TEST(SatelliteFixSource, TheCorrelatedFixIsTheFixOfTheSameSkyWithoutItsMultipathAndNoise) {
  // GIVEN two receivers of the same key and the same assumed budget (so the same weights), one
  // flying the SPS budget and one the same without multipath, code noise and per-satellite
  // rate noise (the generator draws every error's normals whatever its σ: the same ε_gm and
  // the same common rate chain)
  GnssReceiverConfig full;
  full.errors = GnssErrorBudget::preset("sps_l1");
  GnssReceiverConfig markov_only = full;
  markov_only.errors.multipath_sigma_m = markov_only.errors.pr_noise_sigma_m = 0.0;
  markov_only.errors.prr_sat_sigma_mps = 0.0;
  PvtConfig pvt;
  pvt.assumed = full.errors;
  SatelliteFixSource a(full, pvt, builtin_source(), builtin_source(), kT0, 9, 3, 0);
  SatelliteFixSource b(markov_only, pvt, builtin_source(), builtin_source(), kT0, 9, 3, 0);
  const Flight f;
  double moved_m = 0.0;
  for (int k = 0; k <= 20; ++k) {
    const earth::Lla pos = earth::lla_from_ecef(f.r_e(k));
    const GnssFix fa = a.fix(static_cast<Ticks>(k) * kTicksPerSecond, pos, f.v_n);
    const GnssFix fb = b.fix(static_cast<Ticks>(k) * kTicksPerSecond, pos, f.v_n);
    ASSERT_TRUE(fa.valid && fb.valid);
    // WHEN the first gives its correlated fix
    const GnssFix c = a.correlated_fix();
    ASSERT_TRUE(c.valid);
    // THEN it is the second's fix (to a millimetre and a micrometre per second), which the
    // multipath and noise move by decimetres
    SCOPED_TRACE("t = " + std::to_string(k) + " s");
    EXPECT_LT((earth::ecef_from_lla(c.pos) - earth::ecef_from_lla(fb.pos)).norm(), 1e-3);
    EXPECT_LT((c.v_n - fb.v_n).norm(), 1e-6);
    EXPECT_EQ(c.num_sats, fa.num_sats);
    moved_m = std::max(moved_m, (earth::ecef_from_lla(fa.pos) - earth::ecef_from_lla(fb.pos)).norm());
  }
  EXPECT_GT(moved_m, 0.1);
}

/// The field a schedule of `events` is refused for, or "(accepted)".
std::string refused_field(const std::vector<GnssEvent>& events) {
  try {
    GnssEventSchedule s(events);
  } catch (const ConfigError& e) {
    return e.field();
  }
  return "(accepted)";
}

TEST(GnssEvents, BadEventsNameTheField) {
  const GnssEvent ok = event(GnssEvent::Kind::mask, 0.0, 1.0);
  EXPECT_EQ(refused_field({ok, GnssEvent{}}), "events[1].duration_s");  // the default has no duration
  GnssEvent late = ok;
  late.start_s = -1.0;
  EXPECT_EQ(refused_field({late}), "events[0].start_s");
  GnssEvent mask = ok;
  mask.mask_rad = 0.5 * std::numbers::pi;
  EXPECT_EQ(refused_field({mask}), "events[0].mask_rad");
  GnssEvent remove = event(GnssEvent::Kind::remove, 0.0, 1.0);
  EXPECT_EQ(refused_field({remove}), "events[0].prns");
  remove.prns = {3, 33};
  EXPECT_EQ(refused_field({remove}), "events[0].prns[1]");
  GnssEvent keep = event(GnssEvent::Kind::keep, 0.0, 1.0);
  keep.keep = -1;
  EXPECT_EQ(refused_field({keep}), "events[0].keep");
  keep.keep = 33;
  EXPECT_EQ(refused_field({keep}), "events[0].keep");
  GnssEvent step = event(GnssEvent::Kind::step, 0.0, 1.0);
  step.prn = 33;
  EXPECT_EQ(refused_field({step}), "events[0].prn");
  step.prn = 0;
  step.step_m = std::numeric_limits<double>::infinity();
  EXPECT_EQ(refused_field({step}), "events[0].step_m");
  step.step_m = 10.0;
  EXPECT_EQ(refused_field({ok, step}), "(accepted)");
}

}  // namespace
}  // namespace navmc::gnss
