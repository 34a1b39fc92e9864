// Tests of the read probe (engine/io/probe.hpp): a file is walked in a child process before it
// is opened, and a file on which libhdf5 crashes or loops is refused, naming the object, as a
// read error (exit 2). The damaged files are made here: a well-formed file written by the io
// layer, its metadata then edited (each byte of the link B-tree leaves in turn; one entry of
// the global heap), and each variant read without the probe in a child process of the test,
// to learn which ones crash or hang this libhdf5 — the probe must refuse those, in a process
// that survives. A libhdf5 that survives every variant skips the test with a message (the
// probe is then insurance the test cannot exercise).

#include "engine/io/probe.hpp"

#include <gtest/gtest.h>
#include <malloc.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <hdf5.h>

#include "engine/io/hdf5.hpp"

namespace io = navmc::io;
namespace fs = std::filesystem;

namespace {

/// The libhdf5 on which the fuzzer found the crash and the loop (Debian 12's).
constexpr bool kLibraryOfTheFindings = H5_VERS_MAJOR == 1 && H5_VERS_MINOR == 10 && H5_VERS_RELEASE == 8;

class Probe : public ::testing::Test {
 protected:
  void SetUp() override {
    std::random_device rd;
    dir_ = fs::temp_directory_path() / ("navmc_probe_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name() + "_" +
                                        std::to_string(rd()));
    fs::create_directories(dir_);
    io::forget_probed_files();
  }
  void TearDown() override {
    io::set_read_probe(io::ReadProbe{});
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path dir_;
};

/// A file like a results file: groups with many links (dense storage: fractal heap and
/// v2 B-trees), variable-length string attributes and datasets (the global heap), chunked
/// appendable datasets (v1 B-tree chunk indexes).
void write_sample(const fs::path& path) {
  io::File f = io::File::create(path, io::Overwrite::yes);
  io::write_attribute(f, "format", "navmc-results 2");
  io::write_attribute(f, "campaign_toml", std::string(600, 'c'));
  io::write_attribute(f, "runs_committed", std::uint64_t{12});
  const io::Group stats = io::Group::create(f, "stats/radar");
  for (int i = 0; i < 24; ++i) {
    const std::vector<double> v(12, 0.5 * i);
    const io::Dataset d = io::write_dataset(stats, "column_" + std::to_string(i), v, {}, "m");
    io::write_attribute(d, "description", "a column of the sample, number " + std::to_string(i));
  }
  const std::vector<std::string> reasons(12, "diverged: the innovation exceeded its gate");
  io::write_dataset(f, "runs/failure_reason", reasons);
  io::AppendableConfig chunks;
  chunks.chunk_rows = 8;
  io::AppendableDataset<double> a = io::AppendableDataset<double>::create(f, "records/radar/error", {3}, chunks);
  for (int k = 0; k < 40; ++k) {
    const std::vector<double> row{1.0 * k, 2.0 * k, 3.0 * k};
    a.append(row);
  }
  f.close();
}

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}
void write_bytes(const fs::path& p, const std::string& b) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(b.data(), static_cast<std::streamsize>(b.size()));
}

/// What the readers do with a file, without the probe: every group's links, every
/// attribute and dataset read. HDF5 errors end it normally.
void read_as_readers(const fs::path& p) {
  try {
    const io::File f = io::File::open_read_only(p);
    for (const std::string& name : io::attribute_names(f)) {
      try {
        (void)io::read_attribute_string(f, name);
      } catch (const io::Hdf5Error&) {
      }
    }
    for (const std::string& d : io::dataset_paths(f, "/")) {
      const io::Dataset ds = io::Dataset::open(f, d);
      for (const std::string& name : io::attribute_names(ds)) {
        try {
          (void)io::read_attribute_string(ds, name);
        } catch (const io::Hdf5Error&) {
        }
      }
      if (ds.element_kind() == io::ElementKind::string) {
        (void)io::read_dataset<std::string>(ds);
      } else {
        (void)io::read_dataset<double>(ds);
      }
    }
  } catch (const std::exception&) {
  }
}

enum class Outcome { survived, crashed, hung };

/// Reads `p` as the readers do in a child process (no probe): what happened to it.
Outcome outcome_without_probe(const fs::path& p, std::chrono::milliseconds limit) {
  const pid_t child = ::fork();
  if (child == 0) {
    io::set_read_probe(io::ReadProbe{});
    // a reader's heap holds old values, not a fresh process's zeros: libhdf5's reads of memory
    // it never wrote see a set pattern, as they see garbage in a long-running reader
    ::mallopt(M_PERTURB, 0x5a);
    H5garbage_collect();
    H5set_free_list_limits(0, 0, 0, 0, 0, 0);
    read_as_readers(p);
    ::_exit(0);
  }
  const auto until = std::chrono::steady_clock::now() + limit;
  int status = 0;
  while (::waitpid(child, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > until) {
      ::kill(child, SIGKILL);
      ::waitpid(child, &status, 0);
      return Outcome::hung;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  // a signal, or a sanitizer's report (its exit status): the child ends with 0 otherwise
  return WIFSIGNALED(status) || WEXITSTATUS(status) != 0 ? Outcome::crashed : Outcome::survived;
}

/// The byte offsets of every block with signature `sig` ("BTLF", "GCOL", ...).
std::vector<std::size_t> blocks(const std::string& bytes, const std::string& sig) {
  std::vector<std::size_t> at;
  for (std::size_t p = bytes.find(sig); p != std::string::npos; p = bytes.find(sig, p + 1)) at.push_back(p);
  return at;
}

/// Variants of `bytes` with one byte of the blocks of signature `sig` changed (its first
/// `span` bytes after the signature, each to `value`), and what each does without the probe.
struct Variant {
  std::size_t offset;
  Outcome outcome;
};
std::vector<Variant> scan(const fs::path& base, const fs::path& variant, const std::string& sig, std::size_t span,
                          char value, std::chrono::milliseconds limit) {
  const std::string bytes = read_bytes(base);
  std::vector<Variant> found;
  for (std::size_t b : blocks(bytes, sig)) {
    for (std::size_t i = b + 4; i < std::min(bytes.size(), b + 4 + span); ++i) {
      if (bytes[i] == value) continue;
      std::string v = bytes;
      v[i] = value;
      write_bytes(variant, v);
      const Outcome o = outcome_without_probe(variant, limit);
      if (o != Outcome::survived) found.push_back({i, o});
    }
  }
  return found;
}

TEST_F(Probe, AWellFormedFileIsWalkedWholeAndLetThrough) {
  const fs::path p = dir_ / "sample.h5";
  write_sample(p);
  EXPECT_NO_THROW(io::probe_file(p, 2.0));
  io::set_read_probe(io::ReadProbe{true, 2.0});
  const io::File f = io::File::open_read_only(p);
  EXPECT_EQ(io::read_attribute_string(f, "format"), "navmc-results 2");
  EXPECT_EQ(io::dataset_paths(f, "/").size(), 26u);
}

TEST_F(Probe, AFileTheLibraryRefusesItselfIsLeftToTheReaderToExplain) {
  const fs::path p = dir_ / "sample.h5";
  write_sample(p);
  const std::string bytes = read_bytes(p);
  write_bytes(p, bytes.substr(0, bytes.size() / 3));  // truncated: HDF5 says so
  EXPECT_NO_THROW(io::probe_file(p, 2.0));
  io::set_read_probe(io::ReadProbe{true, 2.0});
  try {
    (void)io::File::open_read_only(p);
    FAIL() << "a truncated file was opened";
  } catch (const io::Hdf5Error& e) {
    EXPECT_TRUE(io::is_read_error(e)) << e.what();
    EXPECT_NE(e.detail().find("the file is truncated"), std::string::npos) << e.what();
    EXPECT_EQ(e.detail().find("navmc reads a file with first"), std::string::npos) << e.what();
  }
}

TEST_F(Probe, AFileOnWhichTheLibraryCrashesIsRefusedNamingTheObject) {
  const fs::path base = dir_ / "sample.h5", variant = dir_ / "variant.h5";
  write_sample(base);
  // the v2 B-tree leaves of the dense link storage: a byte changed there crashed libhdf5
  // 1.10.8 under H5Literate (H5G__link_release_table) in a results file of the fuzzer
  std::vector<Variant> crashing;
  for (const Variant& v : scan(base, variant, "BTLF", 48, '\x10', std::chrono::seconds(5))) {
    if (v.outcome == Outcome::crashed) crashing.push_back(v);
  }
  // On the library the variants were found against an empty scan is a broken scan (a reader
  // that stops early), not a fixed library: only another version may skip.
  if (crashing.empty() && kLibraryOfTheFindings) FAIL() << "no variant crashes " << H5_VERS_INFO;
  if (crashing.empty()) GTEST_SKIP() << "this libhdf5 (" << H5_VERS_INFO << ") survives every variant";
  io::set_read_probe(io::ReadProbe{true, 5.0});
  const std::string bytes = read_bytes(base);
  for (const Variant& v : crashing) {
    std::string b = bytes;
    b[v.offset] = '\x10';
    write_bytes(variant, b);
    io::forget_probed_files();
    try {
      (void)io::File::open_read_only(variant);
      ADD_FAILURE() << "byte " << v.offset << ": the probe let through a file the library crashes on";
    } catch (const io::Hdf5Error& e) {
      EXPECT_TRUE(io::is_read_error(e)) << e.what();
      EXPECT_EQ(e.file(), variant.string());
      EXPECT_TRUE(e.object().starts_with("/")) << e.what();
      EXPECT_NE(e.detail().find("the file is damaged: reading this object crashed the HDF5 library ("),
                std::string::npos)
          << e.what();
    }
  }
  std::cout << crashing.size() << " crashing variants refused\n";
}

TEST_F(Probe, AFileOnWhichTheLibraryLoopsIsRefusedAtTheStallLimit) {
  const fs::path base = dir_ / "sample.h5", variant = dir_ / "variant.h5";
  write_sample(base);
  // The global heap of the variable-length strings, its second object made a free-space entry
  // of size 0 (heap index and size zeroed): libhdf5 1.10.8's H5HG_read steps over it by 0 bytes,
  // forever (the results fuzzer's hang had one byte changed: an empty string's index to 0).
  std::string b = read_bytes(base);
  const std::size_t heap = b.find("GCOL");
  ASSERT_NE(heap, std::string::npos);
  std::uint64_t first_size = 0;
  std::memcpy(&first_size, b.data() + heap + 24, 8);
  const std::size_t second = heap + 32 + (first_size + 7) / 8 * 8;
  ASSERT_LT(second + 16, b.size());
  std::fill_n(b.begin() + static_cast<std::ptrdiff_t>(second), 2, '\0');
  std::fill_n(b.begin() + static_cast<std::ptrdiff_t>(second + 8), 8, '\0');
  write_bytes(variant, b);
  if (outcome_without_probe(variant, std::chrono::milliseconds(1500)) != Outcome::hung) {
    if (kLibraryOfTheFindings) FAIL() << "the zeroed heap entry no longer hangs " << H5_VERS_INFO;
    GTEST_SKIP() << "this libhdf5 (" << H5_VERS_INFO << ") does not loop on a global heap free-space entry of size 0";
  }
  io::set_read_probe(io::ReadProbe{true, 0.5});
  const auto t0 = std::chrono::steady_clock::now();
  try {
    (void)io::File::open_read_only(variant);
    FAIL() << "the probe let through a file the library loops on";
  } catch (const io::Hdf5Error& e) {
    EXPECT_TRUE(io::is_read_error(e)) << e.what();
    EXPECT_NE(e.detail().find("made no progress for 0.5 s"), std::string::npos) << e.what();
    EXPECT_NE(e.detail().find("NAVMC_HDF5_PROBE_STALL_S"), std::string::npos) << e.what();
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
}

}  // namespace
