// Fuzz target: the campaign reader on TOML text (engine::parse_campaign, what `navmc
// validate` and `navmc run` read a campaign file with), then what those commands do next
// with an accepted campaign (describe, sample, apply). The input is named as a file in the
// shipped campaigns' folder, so that its relative data paths (`sensors.gnss.constellation =
// "../data/gnss/brdc1820.10n"`) resolve as the shipped files' do.
// The contract is fuzz_contract.hpp's; tools/fuzz/README.md says how to run it.

#include <cstring>
#include <string>
#include <string_view>

#include "fuzz_campaign_common.hpp"
#include "fuzz_contract.hpp"
#include "fuzz_mutators.hpp"
#include "fuzz_text_target.hpp"

namespace {

using namespace navmc;

const std::string& input_name() {
  static const std::string n = fuzz::campaigns_dir() + "/fuzz-input.toml";
  return n;
}

const fuzz::Expectation& expectation() {
  static const fuzz::Expectation e{"campaign", {input_name()}, true, fuzz::campaign_whole_file_rules(), false};
  return e;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::begin_family("campaign");
  (void)fuzz::campaign_vocabulary();
  std::vector<std::string> seeds = fuzz::seed_files();
  if (seeds.empty()) seeds = fuzz::shipped_campaigns();
  fuzz::digest_seeds(seeds, fuzz::seed_campaigns(), [](const std::string& f) {
    return fuzz::campaign_digest(engine::parse_campaign(fuzz::read_file(f), input_name()));
  });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const fuzz::TriedInput scope(data, size);
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  engine::Campaign c;
  if (!fuzz::keeps_contract(expectation(), [&] { c = engine::parse_campaign(text, input_name()); })) return 0;
  fuzz::count_accepted(fuzz::judge_campaign(c));
  return 0;
}

extern "C" std::size_t LLVMFuzzerCustomMutator(std::uint8_t* data, std::size_t size, std::size_t max_size,
                                               unsigned int seed) {
  static const std::vector<std::string> kDictionary = {
      "[", "]", "[[", "]]", " = ", "\"", "'", "\"\"\"", "'''", "{", "}", ",", ".", "#", "\\u0000", "inf", "nan",
      "true", "false", "1979-05-27T07:32:00Z", "[dispersions]", "[campaign]", "[scenario]", "[sensors.egi]",
      "[[scenario.legs]]", "[[scenario.outages]]", "\n"};
  fuzz::Rng r(seed);
  if (r.one_in(3)) return LLVMFuzzerMutate(data, size, max_size);
  std::string s(reinterpret_cast<const char*>(data), size);
  switch (r.below(6)) {
    case 0: fuzz::mutate_lines(s, r, max_size); break;
    case 1: fuzz::replace_number(s, r, max_size, false); break;
    case 2: fuzz::mutate_bytes(s, r, max_size, kDictionary); break;
    default: fuzz::mutate_toml(s, r, max_size, fuzz::campaign_vocabulary()); break;
  }
  if (s.size() > max_size) s.resize(max_size);
  std::memcpy(data, s.data(), s.size());
  return s.size();
}
