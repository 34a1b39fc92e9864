#pragma once
/// @file fuzz_text_target.hpp
/// What the two orbit-file targets (fuzz_rinex.cpp, fuzz_sp3.cpp) share: the seeds' digests
/// (an accepted input whose parse equals a seed's changed nothing the reader keeps), and the
/// text mutator for fixed-column formats.

#include <cstdint>
#include <cstring>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz_contract.hpp"
#include "fuzz_mutators.hpp"

/// libFuzzer's (or the standalone driver's) byte mutator.
extern "C" std::size_t LLVMFuzzerMutate(std::uint8_t* data, std::size_t size, std::size_t max_size);

namespace navmc::fuzz {

/// The seed files a target judges accepted inputs against: $NAVMC_FUZZ_SEEDS, folders or
/// files separated by ':' (the driver sets it from its corpus arguments).
inline std::vector<std::string> seed_files() {
  std::vector<std::string> out;
  std::stringstream list(env_or("NAVMC_FUZZ_SEEDS", ""));
  for (std::string item; std::getline(list, item, ':');) {
    if (item.empty()) continue;
    std::error_code ec;
    if (std::filesystem::is_directory(item, ec)) {
      for (const std::string& f : files_in(item)) out.push_back(f);
    } else {
      out.push_back(item);
    }
  }
  return out;
}

/// FNV-1a over the bytes of values, for digests of parsed data.
class Digest {
 public:
  template <class T>
  void add(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    for (unsigned char c : b) h_ = (h_ ^ c) * 0x100000001b3ULL;
  }
  void add(const std::string& s) {
    for (char c : s) add(c);
    add(s.size());
  }
  std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_ = 0xcbf29ce484222325ULL;
};

/// A mutation of a fixed-column text file: half libFuzzer's (or the driver's) byte
/// mutations, half line and number mutations (numbers also in their field's width, RINEX's
/// D exponents among them), and dictionary tokens.
inline std::size_t mutate_fixed_columns(std::uint8_t* data, std::size_t size, std::size_t max_size, unsigned seed,
                                        const std::vector<std::string>& dictionary) {
  Rng r(seed);
  if (r.one_in(2)) return LLVMFuzzerMutate(data, size, max_size);
  std::string s(reinterpret_cast<const char*>(data), size);
  switch (r.below(5)) {
    case 0:
    case 1: mutate_lines(s, r, max_size); break;
    case 2: replace_number(s, r, max_size, true, r.one_in(2) ? rinex_numbers() : boundary_numbers()); break;
    case 3: replace_number(s, r, max_size, false); break;
    default: mutate_bytes(s, r, max_size, dictionary); break;
  }
  if (s.size() > max_size) s.resize(max_size);
  std::memcpy(data, s.data(), s.size());
  return s.size();
}

}  // namespace navmc::fuzz
