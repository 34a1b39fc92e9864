// Fuzz target: `--set key.path=value` overrides on top of a shipped campaign
// (engine::parse_campaign with overrides, what `navmc validate/run --set` do), then what
// those commands do next with an accepted campaign (describe, sample, apply).
//
// Input format (one override a line, as many `--set` arguments):
//     @paper_case_kinematic          optional first line: the shipped campaign (file stem);
//     scenario.duration_s=10         without it, or for an unknown stem, paper_case_kinematic
//     sensors.radar_imu.grade=tactical_rlg
// At most kMaxOverrides lines are read. An error must name the campaign file or `--set[i]`
// with i one of the overrides given.
// The contract is fuzz_contract.hpp's; tools/fuzz/README.md says how to run it.

#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_campaign_common.hpp"
#include "fuzz_contract.hpp"
#include "fuzz_mutators.hpp"
#include "fuzz_text_target.hpp"

namespace {

using namespace navmc;

constexpr std::size_t kMaxOverrides = 64;
constexpr const char* kDefaultBase = "paper_case_kinematic";

struct Base {
  std::string path, text;
};

/// The shipped campaigns by file stem.
const std::map<std::string, Base>& bases() {
  static const std::map<std::string, Base> b = [] {
    std::map<std::string, Base> out;
    for (const std::string& f : fuzz::shipped_campaigns()) {
      out[std::filesystem::path(f).stem().string()] = Base{f, fuzz::read_file(f)};
    }
    return out;
  }();
  return b;
}

std::vector<std::string> base_names() {
  std::vector<std::string> v;
  for (const auto& [k, b] : bases()) v.push_back(k);
  return v;
}

struct Parsed {
  const Base* base = nullptr;
  std::vector<std::string> overrides;
};

Parsed split(std::string_view text) {
  Parsed p;
  std::vector<std::string> lines;
  std::size_t b = 0;
  while (b < text.size()) {
    const std::size_t nl = text.find('\n', b);
    const std::size_t e = nl == std::string_view::npos ? text.size() : nl;
    lines.emplace_back(text.substr(b, e - b));
    b = e + 1;
  }
  std::size_t first = 0;
  if (!lines.empty() && lines[0].starts_with("@")) {
    const auto it = bases().find(lines[0].substr(1));
    if (it != bases().end()) p.base = &it->second;
    first = 1;
  }
  if (!p.base) {
    const auto it = bases().find(kDefaultBase);
    p.base = it != bases().end() ? &it->second : &bases().begin()->second;
  }
  for (std::size_t i = first; i < lines.size() && p.overrides.size() < kMaxOverrides; ++i) {
    p.overrides.push_back(lines[i]);
  }
  return p;
}

fuzz::Expectation expectation_for(const Parsed& p) {
  fuzz::Expectation e{"set", {p.base->path}, true, fuzz::campaign_whole_file_rules(), false};
  for (std::size_t i = 0; i < p.overrides.size(); ++i) e.names.push_back("--set[" + std::to_string(i) + "]");
  return e;
}

/// A key path as the mutations write it: a known one, or one broken in a way the reader must
/// refuse (an empty or extra segment, a character a bare key cannot hold, a missing '=').
std::string garbled_key(fuzz::Rng& r, const std::string& key) {
  switch (r.below(8)) {
    case 0: return key + ".x";
    case 1: return key.substr(0, key.rfind('.') == std::string::npos ? 0 : key.rfind('.'));
    case 2: return key + "..";
    case 3: return "." + key;
    case 4: return " " + key + " ";
    case 5: return "\"" + key + "\"";
    case 6: return key + "[0]";
    default: {
      std::string k = key;
      if (!k.empty()) k[r.below(k.size())] = " \t\"'=#[]{}\\\x01\xff"[r.below(14)];
      return k;
    }
  }
}

std::string override_value(fuzz::Rng& r) {
  const fuzz::TomlVocabulary& v = fuzz::campaign_vocabulary();
  switch (r.below(5)) {
    case 0: return v.presets.empty() ? "x" : r.pick(v.presets);  // not TOML: taken as a string
    case 1: return "";
    case 2: return " " + fuzz::toml_value(r, v) + " ";
    default: return fuzz::toml_value(r, v);
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::begin_family("set");
  (void)fuzz::campaign_vocabulary();
  if (bases().empty()) {
    std::fprintf(stderr, "fuzz_set: no campaign in %s (set NAVMC_FUZZ_CAMPAIGNS)\n", fuzz::campaigns_dir().c_str());
    std::exit(1);
  }
  fuzz::digest_seeds(fuzz::seed_files(), fuzz::seed_campaigns(), [](const std::string& f) {
    const std::string text = fuzz::read_file(f);
    const Parsed p = split(text);
    return fuzz::campaign_digest(engine::parse_campaign(p.base->text, p.base->path, p.overrides));
  });
  // and the shipped campaigns themselves (one refused for a missing data file has no digest)
  fuzz::digest_seeds(base_names(), fuzz::seed_campaigns(), [](const std::string& k) {
    const Base& b = bases().at(k);
    return fuzz::campaign_digest(engine::parse_campaign(b.text, b.path));
  });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const fuzz::TriedInput scope(data, size);
  const Parsed p = split(std::string_view(reinterpret_cast<const char*>(data), size));
  const fuzz::Expectation e = expectation_for(p);
  engine::Campaign c;
  if (!fuzz::keeps_contract(e, [&] { c = engine::parse_campaign(p.base->text, p.base->path, p.overrides); })) return 0;
  fuzz::count_accepted(fuzz::judge_campaign(c));
  return 0;
}

extern "C" std::size_t LLVMFuzzerCustomMutator(std::uint8_t* data, std::size_t size, std::size_t max_size,
                                               unsigned int seed) {
  fuzz::Rng r(seed);
  if (r.one_in(4)) return LLVMFuzzerMutate(data, size, max_size);
  std::string s(reinterpret_cast<const char*>(data), size);
  const fuzz::TomlVocabulary& v = fuzz::campaign_vocabulary();
  std::vector<std::string> lines;
  for (std::size_t b = 0; b < s.size();) {
    const std::size_t nl = s.find('\n', b);
    const std::size_t e = nl == std::string::npos ? s.size() : nl;
    lines.push_back(s.substr(b, e - b));
    b = e + 1;
  }
  const bool has_base = !lines.empty() && lines[0].starts_with("@");
  const std::size_t first = has_base ? 1 : 0;
  const auto pick_override = [&]() -> std::string* {
    if (lines.size() <= first) return nullptr;
    return &lines[first + r.below(lines.size() - first)];
  };
  switch (r.below(9)) {
    case 0:
    case 1:  // a known key with a random value
      lines.push_back(r.pick(v.keys) + "=" + override_value(r));
      break;
    case 2:  // the value of an override replaced
      if (std::string* o = pick_override()) {
        const std::size_t eq = o->find('=');
        *o = (eq == std::string::npos ? *o : o->substr(0, eq)) + "=" + override_value(r);
      }
      break;
    case 3:  // an override deleted
      if (lines.size() > first) {
        lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(first + r.below(lines.size() - first)));
      }
      break;
    case 4: {  // another base campaign
      const std::string at = "@" + r.pick(base_names());
      if (has_base) {
        lines[0] = at;
      } else {
        lines.insert(lines.begin(), at);
      }
      break;
    }
    case 5:  // a garbled key
      if (std::string* o = pick_override()) {
        const std::size_t eq = o->find('=');
        const std::string key = eq == std::string::npos ? *o : o->substr(0, eq);
        *o = garbled_key(r, key) + (r.one_in(6) || eq == std::string::npos ? "" : o->substr(eq));
      }
      break;
    case 6:  // an override given twice (the later wins), or the same key as a table and a leaf
      if (std::string* o = pick_override()) {
        const std::string copy = *o;
        lines.push_back(r.one_in(2) ? copy : copy.substr(0, copy.find('=')) + ".leaf=1");
      }
      break;
    case 7:  // a number of an override replaced by a boundary value
      if (std::string* o = pick_override()) fuzz::replace_number(*o, r, max_size, false);
      break;
    default:  // a dispersions table written whole (quoted keys cannot be set one by one)
      lines.push_back("dispersions={ " + fuzz::toml_dispersion(r, v) + " }");
      break;
  }
  std::string out;
  for (std::size_t i = 0; i < lines.size(); ++i) out += (i ? "\n" : "") + lines[i];
  if (out.size() > max_size) out.resize(max_size);
  std::memcpy(data, out.data(), out.size());
  return out.size();
}
