/// `[[scenario.gnss_events]]` in campaign files: every mistake is refused at the file's line
/// with its key (a kind that does not exist, values out of range, an event past the flight's
/// end, events where no receiver tracks satellites), the start and duration disperse per
/// event and a dispersed one is checked again; and the engine flies them: a loosely coupled
/// EGI on the built-in constellation loses its fix at every epoch of a jamming event
/// (only 2 satellites kept) or of a mask raised to 89.9°, and coasts through it.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "core/units.hpp"
#include "engine/campaign.hpp"
#include "engine/pipeline.hpp"
#include "engine/toml_reader.hpp"

namespace navmc::engine {
namespace {

/// A short loosely coupled campaign on the built-in constellation: the 100 s of the kinematic
/// paper weave, fixes at 1 Hz, the EGI's output to the radar filter at 10 Hz.
const std::string kSatelliteCampaign = R"([campaign]
name = "gnss_events"
runs = 1
seed = 20210223

[scenario]
route = "paper_weave_north"
duration_s = 100.0

[sensors.egi]
mode = "loosely_coupled"
rate_hz = 10

[sensors.gnss]
source = "satellites"
rate_hz = 1

# The radar filter is not under test: no gate, so the EGI's jump when a faulty satellite
# pulls its fix (the step) does not end the run.
[filters.radar]
gate_probability = 0

[record]
timeseries_rate_hz = 1
full_timeseries_runs = 0
)";

/// One event table, 60 s from 20 s: the fix epochs t = 20, 21, …, 79 s.
std::string event_table(const std::string& kind_keys, double start_s = 20.0, double duration_s = 60.0) {
  return "\n[[scenario.gnss_events]]\n" + kind_keys + "\nstart_s = " + std::to_string(start_s) +
         "\nduration_s = " + std::to_string(duration_s) + "\n";
}
constexpr std::int64_t kEventEpochs = 60;  ///< [-] 1 Hz fixes at 20 ≤ t < 80 s

/// 1-based line of the first `needle` in `text` (0 if absent).
std::uint32_t line_of(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  if (at == std::string::npos) return 0;
  return 1 + static_cast<std::uint32_t>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

/// Parses `text`, which must be refused, and returns the error.
CampaignError refusal(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    (void)parse_campaign(text, "events.toml", overrides);
  } catch (const CampaignError& e) {
    return e;
  }
  ADD_FAILURE() << "accepted:\n" << text;
  return CampaignError("", 0, 0, "", "");
}

/// The error is at `needle`'s line of `text`, names `key_path` and says `rule_fragment`.
void expect_refused_at(const CampaignError& e, const std::string& text, const std::string& needle,
                       const std::string& key_path, const std::string& rule_fragment) {
  EXPECT_EQ(e.file(), "events.toml") << e.what();
  EXPECT_EQ(e.line(), line_of(text, needle)) << e.what();
  EXPECT_GT(line_of(text, needle), 0u) << needle << " is not in the test text";
  EXPECT_EQ(e.key_path(), key_path) << e.what();
  EXPECT_NE(e.rule().find(rule_fragment), std::string::npos) << e.what();
}

TEST(GnssEventCampaign, ReadsEveryKindInSi) {
  const Campaign c = parse_campaign(kSatelliteCampaign + event_table("kind = \"mask\"\nmask_deg = 45.0") +
                                        event_table("kind = \"remove\"\nprns = [3, 17]", 10.0, 5.0) +
                                        event_table("kind = \"keep\"\nkeep = 0") +
                                        event_table("kind = \"step\"\nprn = 0\nstep_m = -25.5", 0.0, 100.0),
                                    "events.toml");
  const std::vector<gnss::GnssEvent>& e = c.nominal.scenario.gnss_events;
  ASSERT_EQ(e.size(), 4u);
  EXPECT_EQ(e[0].kind, gnss::GnssEvent::Kind::mask);
  EXPECT_DOUBLE_EQ(e[0].mask_rad, 45.0 * units::kDeg_rad);
  EXPECT_EQ(e[1].kind, gnss::GnssEvent::Kind::remove);
  EXPECT_EQ(e[1].prns, (std::vector<int>{3, 17}));
  EXPECT_EQ(e[1].start_s, 10.0);
  EXPECT_EQ(e[1].duration_s, 5.0);
  EXPECT_EQ(e[2].kind, gnss::GnssEvent::Kind::keep);
  EXPECT_EQ(e[2].keep, 0);
  EXPECT_EQ(e[3].kind, gnss::GnssEvent::Kind::step);
  EXPECT_EQ(e[3].prn, 0);
  EXPECT_EQ(e[3].step_m, -25.5);
  EXPECT_NO_THROW(gnss::GnssEventSchedule{e});  // the model accepts what the reader accepted
  EXPECT_NE(describe(c).find("[[scenario.gnss_events]]  # 3"), std::string::npos);
}

TEST(GnssEventCampaign, MistakesAreRefusedAtTheirKey) {
  const std::string& base = kSatelliteCampaign;
  {
    const std::string t = base + event_table("kind = \"blink\"");
    expect_refused_at(refusal(t), t, "kind = \"blink\"", "scenario.gnss_events[0].kind", "must be one of");
  }
  {
    const std::string t = base + event_table("kind = \"step\"\nprn = 33\nstep_m = 10.0");
    expect_refused_at(refusal(t), t, "prn = 33", "scenario.gnss_events[0].prn", "[0, 32]");
  }
  {
    const std::string t = base + event_table("kind = \"keep\"\nkeep = -1");
    expect_refused_at(refusal(t), t, "keep = -1", "scenario.gnss_events[0].keep", "[0, 32]");
  }
  {
    const std::string t = base + event_table("kind = \"mask\"\nmask_deg = 95.0");
    expect_refused_at(refusal(t), t, "mask_deg = 95", "scenario.gnss_events[0].mask_deg", "[0, 90)");
  }
  {  // the second event's PRN list: a PRN out of range, at its element
    const std::string t =
        base + event_table("kind = \"keep\"\nkeep = 4") + event_table("kind = \"remove\"\nprns = [5, 33]");
    expect_refused_at(refusal(t), t, "prns = [5, 33]", "scenario.gnss_events[1].prns[1]", "[1, 32]");
  }
  {  // a key of another kind
    const std::string t = base + event_table("kind = \"keep\"\nkeep = 4\nmask_deg = 20.0");
    expect_refused_at(refusal(t), t, "mask_deg = 20", "scenario.gnss_events[0].mask_deg", "kind = \"mask\"");
  }
  {  // the kind's value missing
    const std::string t = base + event_table("kind = \"step\"\nprn = 3");
    EXPECT_EQ(refusal(t).key_path(), "scenario.gnss_events[0].step_m");
  }
  {
    const std::string t = base + event_table("kind = \"keep\"\nkeep = 2", 50.0, 60.0);
    expect_refused_at(refusal(t), t, "duration_s = 60", "scenario.gnss_events[0].duration_s", "within the flight");
  }
  {
    const std::string t = base + event_table("kind = \"keep\"\nkeep = 2");
    expect_refused_at(refusal(t, {"sensors.egi.mode=statistical"}), t, "kind = \"keep\"",
                      "scenario.gnss_events[0].kind", "statistical");
    expect_refused_at(refusal(t, {"sensors.gnss.source=gauss_markov"}), t, "kind = \"keep\"",
                      "scenario.gnss_events[0].kind", "sensors.gnss.source = \"satellites\"");
  }
}

TEST(GnssEventCampaign, StartAndDurationDisperseAndAreCheckedPerRun) {
  // GIVEN a 60 s jamming event whose start is dispersed
  const std::string t = kSatelliteCampaign + event_table("kind = \"keep\"\nkeep = 0") +
                        "\n[dispersions]\n\"scenario.gnss_events[0].start_s\" = { uniform = [10.0, 30.0] }\n";
  const Campaign c = parse_campaign(t, "events.toml");
  const TargetInfo* info = find_target("scenario.gnss_events[0].start_s");
  ASSERT_NE(info, nullptr);
  EXPECT_EQ(info->units, "s");
  EXPECT_FALSE(info->changes_trajectory);
  // WHEN a run samples 30 s, and another 50 s (the event would end at 110 s of a 100 s flight)
  const RunSetup ok = apply_sample(c, {SampledValue{"scenario.gnss_events[0].start_s", {30.0}, "", 0}});
  EXPECT_EQ(ok.scenario.gnss_events.at(0).start_s, 30.0);
  try {
    (void)apply_sample(c, {SampledValue{"scenario.gnss_events[0].start_s", {50.0}, "", 0}});
    ADD_FAILURE() << "a start ending the event past the flight was applied";
  } catch (const ConfigError& e) {
    // THEN that run is refused, naming the target and the rule
    EXPECT_EQ(e.field(), "scenario.gnss_events[0].start_s");
    EXPECT_NE(std::string(e.what()).find("within the flight"), std::string::npos) << e.what();
  }
  // AND a dispersion of an event the campaign does not have is refused at its target
  const std::string missing = kSatelliteCampaign + event_table("kind = \"keep\"\nkeep = 0") +
                              "\n[dispersions]\n\"scenario.gnss_events[1].duration_s\" = { uniform = [1.0, 5.0] }\n";
  const CampaignError e = refusal(missing);
  EXPECT_EQ(e.key_path(), "dispersions.\"scenario.gnss_events[1].duration_s\"") << e.what();
}

/// An event's keys on one line, for the printout.
std::string one_line(std::string keys) {
  std::replace(keys.begin(), keys.end(), '\n', ' ');
  return keys;
}

/// The one run of `c`, which must end ok.
RunResult fly(const Campaign& c) {
  const DispersionSampler sampler = make_sampler(c);
  const SharedTruth shared = make_shared_truth(c);
  RunResult r = run_one(c, sampler, 0, shared);
  EXPECT_EQ(r.status, RunStatus::ok) << r.reason;
  return r;
}

// GIVEN a loosely coupled EGI on the built-in constellation (100 s, 1 Hz fixes), with no event,
// with only the 2 highest satellites tracked for 60 s (jamming), and with the mask raised to
// 89.9° for 60 s WHEN each flies THEN every epoch of the event is an outage (fewer than 4
// satellites: no fix), the count rising by exactly the event's 60 epochs, and the run stays
// ok: the EGI coasts. A 100 m step on the highest satellite instead leaves every fix there (the
// receiver solves through it: a fault, not an outage).
TEST(GnssEventCampaign, JammingAndARaisedMaskTurnEveryEpochOfTheEventIntoAnOutage) {
  const RunResult base = fly(parse_campaign(kSatelliteCampaign, "events.toml"));
  ASSERT_GT(base.gnss.fixes, 90) << "the built-in sky should give fixes through the flight";
  const std::pair<const char*, std::int64_t> cases[] = {
      {"kind = \"keep\"\nkeep = 2", kEventEpochs},
      {"kind = \"mask\"\nmask_deg = 89.9", kEventEpochs},
      {"kind = \"step\"\nprn = 0\nstep_m = 100.0", 0},
  };
  for (const auto& [keys, lost] : cases) {
    SCOPED_TRACE(keys);
    const RunResult r = fly(parse_campaign(kSatelliteCampaign + event_table(keys), "events.toml"));
    EXPECT_EQ(r.gnss.outages, base.gnss.outages + lost);
    EXPECT_EQ(r.gnss.fixes, base.gnss.fixes - lost);
    std::printf("%-45s %3lld fixes, %3lld outages (without the event: %lld, %lld)\n",
                one_line(keys).c_str(),
                static_cast<long long>(r.gnss.fixes), static_cast<long long>(r.gnss.outages),
                static_cast<long long>(base.gnss.fixes), static_cast<long long>(base.gnss.outages));
  }
}

}  // namespace
}  // namespace navmc::engine
