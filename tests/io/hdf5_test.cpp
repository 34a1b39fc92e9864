// Tests of the HDF5 layer (engine/io/hdf5.hpp): round trips of every dataset and attribute type,
// appendable datasets of rank 1-3 with compression, reopen for resume, errors that name the file
// and the object, and a check that h5py (no navmc code) reads what we write.
//
// Every test writes into its own directory under std::filesystem::temp_directory_path() and
// removes it afterwards; nothing depends on the working directory.

#include "engine/io/hdf5.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace io = navmc::io;
namespace fs = std::filesystem;

namespace {

// Units with non-ASCII characters: the round trip must keep UTF-8 bytes intact.
const std::string kAccelPsdUnits = "µg/√Hz";

class Hdf5Test : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::random_device rd;
    dir_ = fs::temp_directory_path() /
           ("navmc_hdf5_test_" + std::to_string(::getpid()) + "_" + info->name() + "_" + std::to_string(rd()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path file(const std::string& name) const { return dir_ / name; }

  fs::path dir_;
};

std::vector<std::uint64_t> bits(const std::vector<double>& v) {
  std::vector<std::uint64_t> out;
  for (const double x : v) {
    out.push_back(std::bit_cast<std::uint64_t>(x));
  }
  return out;
}

struct Filter {
  H5Z_filter_t id;
  std::vector<unsigned> params;
};

std::vector<Filter> filters_of(const io::Dataset& ds) {
  const io::Hid dcpl(H5Dget_create_plist(ds.id()));
  std::vector<Filter> out;
  const int n = H5Pget_nfilters(dcpl.get());
  for (int i = 0; i < n; ++i) {
    unsigned flags = 0;
    std::size_t n_params = 8;
    unsigned params[8] = {};
    char name[64] = {};
    unsigned config = 0;
    const H5Z_filter_t id =
        H5Pget_filter2(dcpl.get(), static_cast<unsigned>(i), &flags, &n_params, params, sizeof name, name, &config);
    out.push_back({id, std::vector<unsigned>(params, params + std::min<std::size_t>(n_params, 8))});
  }
  return out;
}

std::vector<hsize_t> chunk_of(const io::Dataset& ds) {
  const io::Hid dcpl(H5Dget_create_plist(ds.id()));
  std::vector<hsize_t> chunk(ds.dims().size());
  const int rank = H5Pget_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data());
  chunk.resize(rank < 0 ? 0 : static_cast<std::size_t>(rank));
  return chunk;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// ---- Whole datasets -------------------------------------------------------------------------

TEST_F(Hdf5Test, DoubleDatasetRoundTripsBitExactWithShapeAndUnits) {
  // GIVEN a 2x3x4 array with the awkward values: signed zero, infinities, NaN, denormals, extremes
  std::vector<double> data(24);
  for (std::size_t i = 0; i < data.size(); ++i) {
    data[i] = 0.1 * static_cast<double>(i) - 1.0;
  }
  data[0] = -0.0;
  data[1] = std::numeric_limits<double>::infinity();
  data[2] = -std::numeric_limits<double>::infinity();
  data[3] = std::numeric_limits<double>::quiet_NaN();
  data[4] = std::numeric_limits<double>::denorm_min();
  data[5] = std::numeric_limits<double>::max();
  data[6] = std::numeric_limits<double>::lowest();
  const fs::path path = file("double.h5");
  {
    io::File f = io::File::create(path, io::Overwrite::no);
    const io::Group g = io::Group::create(f, "allan");
    const io::Dataset ds = io::write_dataset(g, "adev", data, {2, 3, 4}, kAccelPsdUnits);
    EXPECT_EQ(ds.path(), "/allan/adev");
    EXPECT_EQ(ds.dims(), (io::Dims{2, 3, 4}));
  }
  // WHEN it is read back from a read-only reopen
  const io::File f = io::File::open_read_only(path);
  ASSERT_TRUE(f.read_only());
  const auto a = io::read_dataset<double>(f, "/allan/adev");
  // THEN the bits, the shape and the units are those written
  EXPECT_EQ(a.dims, (io::Dims{2, 3, 4}));
  EXPECT_EQ(bits(a.data), bits(data));
  const io::Dataset ds = io::Dataset::open(f, "allan/adev");
  EXPECT_EQ(io::read_attribute_string(ds, "units"), kAccelPsdUnits);
  EXPECT_EQ(ds.element_count(), 24U);
}

TEST_F(Hdf5Test, IntegerFloatAndFlagDatasetsRoundTripAtTheirLimits) {
  const std::vector<std::int64_t> i64{std::numeric_limits<std::int64_t>::min(), -1, 0, 1,
                                      std::numeric_limits<std::int64_t>::max(), 42};
  const std::vector<std::uint64_t> u64{0, 1, std::numeric_limits<std::uint64_t>::max(), 1ULL << 63};
  const std::vector<std::int32_t> i32{std::numeric_limits<std::int32_t>::min(), 0,
                                      std::numeric_limits<std::int32_t>::max(), -7};
  const std::vector<std::uint8_t> flags{0, 1, 1, 0, 1, 0};
  const std::vector<float> f32{1.5f, -0.0f, std::numeric_limits<float>::max(), 1e-30f};
  const fs::path path = file("ints.h5");
  {
    io::File f = io::File::create(path, io::Overwrite::no);
    io::write_dataset(f, "/runs/index", i64, {3, 2}, "1");
    io::write_dataset(f, "/runs/seed", u64);
    io::write_dataset(f, "/runs/n_sats", i32, {2, 2});
    io::write_dataset(f, "/runs/converged", flags, {}, "1");
    io::write_dataset(f, "/runs/sigma", f32, {}, "m");
    io::write_dataset(f, "/runs/empty", std::vector<double>{}, {0, 3});
  }
  const io::File f = io::File::open_read_only(path);
  const auto a = io::read_dataset<std::int64_t>(f, "runs/index");
  EXPECT_EQ(a.data, i64);
  EXPECT_EQ(a.dims, (io::Dims{3, 2}));
  EXPECT_EQ(io::read_dataset<std::uint64_t>(f, "runs/seed").data, u64);
  const auto n = io::read_dataset<std::int32_t>(f, "runs/n_sats");
  EXPECT_EQ(n.data, i32);
  EXPECT_EQ(n.dims, (io::Dims{2, 2}));
  EXPECT_EQ(io::read_dataset<std::uint8_t>(f, "runs/converged").data, flags);
  EXPECT_EQ(io::read_dataset<float>(f, "runs/sigma").data, f32);
  const auto e = io::read_dataset<double>(f, "runs/empty");
  EXPECT_TRUE(e.data.empty());
  EXPECT_EQ(e.dims, (io::Dims{0, 3}));
  // Widening reads are lossless and allowed.
  EXPECT_EQ(io::read_dataset<std::int64_t>(f, "runs/n_sats").data, (std::vector<std::int64_t>(i32.begin(), i32.end())));
  EXPECT_EQ(io::read_dataset<double>(f, "runs/sigma").data[0], 1.5);
  EXPECT_EQ(io::read_dataset<std::int64_t>(f, "runs/converged").data[1], 1);
}

TEST_F(Hdf5Test, LossyReadsThrowNamingTheStoredType) {
  const fs::path path = file("lossy.h5");
  {
    io::File f = io::File::create(path, io::Overwrite::no);
    io::write_dataset(f, "i64", std::vector<std::int64_t>{1, 2});
    io::write_dataset(f, "u64", std::vector<std::uint64_t>{1, 2});
    io::write_dataset(f, "f64", std::vector<double>{1.0});
    io::write_dataset(f, "s", std::vector<std::string>{"a"});
  }
  const io::File f = io::File::open_read_only(path);
  EXPECT_THROW(io::read_dataset<double>(f, "i64"), io::Hdf5Error);
  EXPECT_THROW(io::read_dataset<std::int64_t>(f, "u64"), io::Hdf5Error);
  EXPECT_THROW(io::read_dataset<std::int32_t>(f, "i64"), io::Hdf5Error);
  EXPECT_THROW(io::read_dataset<float>(f, "f64"), io::Hdf5Error);
  EXPECT_THROW(io::read_dataset<double>(f, "s"), io::Hdf5Error);
  EXPECT_THROW(io::read_dataset<std::string>(f, "f64"), io::Hdf5Error);
  try {
    io::read_dataset<double>(f, "i64");
  } catch (const io::Hdf5Error& e) {
    EXPECT_NE(std::string(e.what()).find("64-bit signed integer"), std::string::npos) << e.what();
    EXPECT_EQ(e.object(), "/i64");
  }
}

TEST_F(Hdf5Test, StringDatasetsRoundTripUtf8InBothStorages) {
  const std::vector<std::string> strings{"ok", "", "diverged: NEES > 1e3", kAccelPsdUnits, "δψ_n", "failed"};
  const fs::path path = file("strings.h5");
  {
    io::File f = io::File::create(path, io::Overwrite::no);
    io::write_dataset(f, "vlen", strings, {3, 2});
    io::write_dataset(f, "fixed", strings, {}, {}, io::StringStorage::fixed);
    io::write_dataset(f, "all_empty", std::vector<std::string>{"", ""}, {}, {}, io::StringStorage::fixed);
  }
  const io::File f = io::File::open_read_only(path);
  const auto v = io::read_dataset<std::string>(f, "vlen");
  EXPECT_EQ(v.data, strings);
  EXPECT_EQ(v.dims, (io::Dims{3, 2}));
  EXPECT_EQ(io::read_dataset<std::string>(f, "fixed").data, strings);
  EXPECT_EQ(io::read_dataset<std::string>(f, "all_empty").data, (std::vector<std::string>{"", ""}));

  // The storage is what was asked for, and both are marked UTF-8.
  const io::Dataset vlen = io::Dataset::open(f, "vlen");
  const io::Dataset fixed = io::Dataset::open(f, "fixed");
  const io::Hid vt(H5Dget_type(vlen.id()));
  const io::Hid ft(H5Dget_type(fixed.id()));
  EXPECT_GT(H5Tis_variable_str(vt.get()), 0);
  EXPECT_EQ(H5Tis_variable_str(ft.get()), 0);
  EXPECT_EQ(H5Tget_size(ft.get()), std::string("diverged: NEES > 1e3").size());
  EXPECT_EQ(H5Tget_cset(vt.get()), H5T_CSET_UTF8);
  EXPECT_EQ(H5Tget_cset(ft.get()), H5T_CSET_UTF8);
}

TEST_F(Hdf5Test, CallerMistakesThrowInvalidArgument) {
  io::File f = io::File::create(file("args.h5"), io::Overwrite::no);
  const std::vector<double> six(6, 1.0);
  EXPECT_THROW(io::write_dataset(f, "x", six, {4, 2}), std::invalid_argument);
  EXPECT_THROW(io::write_dataset(f, "", six), std::invalid_argument);
  EXPECT_THROW(io::write_dataset(f, "s", std::vector<std::string>{std::string("a\0b", 3)}), std::invalid_argument);
  EXPECT_FALSE(f.exists("x"));  // nothing half-made is left behind
  io::AppendableConfig bad;
  bad.deflate_level = 12;
  try {
    bad.validate();
    ADD_FAILURE() << "deflate_level 12 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("deflate_level = 12"), std::string::npos) << e.what();
  }
  EXPECT_THROW(io::AppendableDataset<double>::create(f, "a", {3}, bad), std::invalid_argument);
  EXPECT_THROW(io::AppendableDataset<double>::create(f, "z", {0, 3}), std::invalid_argument);
  auto a = io::AppendableDataset<double>::create(f, "ok", {3});
  EXPECT_THROW(a.append(std::vector<double>(4, 0.0)), std::invalid_argument);
  EXPECT_EQ(a.size(), 0U);
  // Writing over an existing name is an HDF5 failure, not a silent replacement.
  io::write_dataset(f, "once", six);
  EXPECT_THROW(io::write_dataset(f, "once", six), io::Hdf5Error);
}

// ---- Attributes -----------------------------------------------------------------------------

TEST_F(Hdf5Test, AttributesRoundTripOnFileGroupAndDataset) {
  // A campaign text larger than HDF5's 64 KiB compact-attribute limit, with UTF-8 in it.
  std::string campaign = "[campaign]\nname = \"paper_case\"  # µg, √Hz, δψ\n";
  while (campaign.size() < 200 * 1024) {
    campaign += "gyro_bias_instability_dph = 0.5\n";
  }
  const std::vector<double> lever_arm_m{6.2, 0.0, 0.4};
  const std::uint64_t seed = 0xFEDCBA9876543210ULL;  // above INT64_MAX: needs the uint64 overload
  const fs::path path = file("attrs.h5");
  {
    io::File f = io::File::create(path, io::Overwrite::no);
    io::write_attribute(f, "campaign_toml", campaign);
    io::write_attribute(f, "status", "running");
    io::write_attribute(f, "seed", seed);
    io::write_attribute(f, "runs_requested", 1000);  // int -> int64
    const io::Group g = io::Group::create(f, "/sensors/radar_imu");
    io::write_attribute(g, "lever_arm_m", lever_arm_m);
    io::write_attribute(g, "rate_hz", 100.0);
    io::write_attribute(g, "empty", std::vector<double>{});
    const io::Dataset ds = io::write_dataset(g, "adev", std::vector<double>{1, 2, 3}, {}, kAccelPsdUnits);
    io::write_attribute(ds, "offset_ticks", std::int64_t{-5});
    // Replacing an attribute, as the writer does when a campaign completes.
    io::write_attribute(f, "status", "complete");
  }
  const io::File f = io::File::open_read_only(path);
  EXPECT_EQ(io::read_attribute_string(f, "campaign_toml"), campaign);
  EXPECT_EQ(io::read_attribute_string(f, "status"), "complete");
  EXPECT_EQ(io::read_attribute_uint64(f, "seed"), seed);
  EXPECT_EQ(io::read_attribute_int64(f, "runs_requested"), 1000);
  EXPECT_EQ(io::attribute_names(f), (std::vector<std::string>{"campaign_toml", "runs_requested", "seed", "status"}));
  const io::Group g = io::Group::open(f, "sensors/radar_imu");
  EXPECT_EQ(io::read_attribute_doubles(g, "lever_arm_m"), lever_arm_m);
  EXPECT_EQ(io::read_attribute_double(g, "rate_hz"), 100.0);
  EXPECT_TRUE(io::read_attribute_doubles(g, "empty").empty());
  const io::Dataset ds = io::Dataset::open(g, "adev");
  EXPECT_EQ(io::read_attribute_string(ds, "units"), kAccelPsdUnits);
  EXPECT_EQ(io::read_attribute_int64(ds, "offset_ticks"), -5);
  EXPECT_TRUE(io::has_attribute(ds, "units"));
  EXPECT_FALSE(io::has_attribute(ds, "no_such"));
  // Wrong kind or count, and missing attributes, throw naming the attribute and the object.
  EXPECT_THROW(io::read_attribute_double(g, "lever_arm_m"), io::Hdf5Error);  // three values
  EXPECT_THROW(io::read_attribute_int64(g, "rate_hz"), io::Hdf5Error);       // a float
  EXPECT_THROW(io::read_attribute_int64(f, "seed"), io::Hdf5Error);          // u64 does not fit
  EXPECT_THROW(io::read_attribute_string(g, "rate_hz"), io::Hdf5Error);
  try {
    io::read_attribute_string(ds, "description");
    ADD_FAILURE() << "missing attribute read";
  } catch (const io::Hdf5Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'description'"), std::string::npos) << what;
    EXPECT_NE(what.find("/sensors/radar_imu/adev"), std::string::npos) << what;
    EXPECT_NE(what.find(path.string()), std::string::npos) << what;
  }
}

// ---- Appendable datasets --------------------------------------------------------------------

TEST_F(Hdf5Test, AppendableRank1To3GrowInUnevenBatchesAndReadBackExactly) {
  const fs::path path = file("append.h5");
  constexpr std::size_t kRuns = 37;
  constexpr std::size_t kTime = 11;
  constexpr std::size_t kStates = 21;
  const auto value = [](std::size_t r, std::size_t t, std::size_t k) {
    return std::sin(0.1 * static_cast<double>(r)) + 1e-3 * static_cast<double>(t * kStates + k);
  };
  std::vector<std::int64_t> index_all;
  std::vector<double> rms_all, nees_all;
  {
    io::File f = io::File::create(path, io::Overwrite::no);
    auto index = io::AppendableDataset<std::int64_t>::create(f, "/runs/index", {});
    io::AppendableConfig cfg;
    cfg.units = "m";
    auto rms = io::AppendableDataset<double>::create(f, "/runs/rms_pos_m", {3}, cfg);
    cfg.units = "1";
    auto nees = io::AppendableDataset<double>::create(f, "/timeseries/radar/nees", {kTime, kStates}, cfg);
    EXPECT_EQ(nees.row_shape(), (io::Dims{kTime, kStates}));
    EXPECT_EQ(nees.row_elements(), kTime * kStates);
    std::size_t r = 0;
    for (const std::size_t batch : {1, 5, 0, 13, 2, 16}) {
      std::vector<std::int64_t> idx;
      std::vector<double> rm, ne;
      for (std::size_t b = 0; b < batch; ++b, ++r) {
        idx.push_back(static_cast<std::int64_t>(r));
        for (std::size_t k = 0; k < 3; ++k) {
          rm.push_back(value(r, 0, k));
        }
        for (std::size_t t = 0; t < kTime; ++t) {
          for (std::size_t k = 0; k < kStates; ++k) {
            ne.push_back(value(r, t, k));
          }
        }
      }
      index.append(idx);
      rms.append(rm.data(), batch);
      nees.append(ne);
      index_all.insert(index_all.end(), idx.begin(), idx.end());
      rms_all.insert(rms_all.end(), rm.begin(), rm.end());
      nees_all.insert(nees_all.end(), ne.begin(), ne.end());
      EXPECT_EQ(nees.size(), r);
      EXPECT_EQ(nees.dims()[0], r);
      f.flush();
    }
    ASSERT_EQ(r, kRuns);
  }
  const io::File f = io::File::open_read_only(path);
  const auto idx = io::read_dataset<std::int64_t>(f, "runs/index");
  EXPECT_EQ(idx.dims, (io::Dims{kRuns}));
  EXPECT_EQ(idx.data, index_all);
  const auto rms = io::read_dataset<double>(f, "runs/rms_pos_m");
  EXPECT_EQ(rms.dims, (io::Dims{kRuns, 3}));
  EXPECT_EQ(bits(rms.data), bits(rms_all));
  const auto nees = io::read_dataset<double>(f, "timeseries/radar/nees");
  EXPECT_EQ(nees.dims, (io::Dims{kRuns, kTime, kStates}));
  EXPECT_EQ(bits(nees.data), bits(nees_all));

  // One run's history, as `navmc rerun` would read it.
  const io::Dataset ds = io::Dataset::open(f, "timeseries/radar/nees");
  const auto row = io::read_rows<double>(ds, 20, 2);
  EXPECT_EQ(row.dims, (io::Dims{2, kTime, kStates}));
  EXPECT_EQ(bits(row.data), bits(std::vector<double>(nees_all.begin() + 20 * kTime * kStates,
                                                     nees_all.begin() + 22 * kTime * kStates)));
  EXPECT_THROW(io::read_rows<double>(ds, 36, 2), io::Hdf5Error);
  EXPECT_EQ(io::read_attribute_string(ds, "units"), "1");

  // Shape on disk: unlimited first dimension, chunked, shuffle + deflate level 4 in that order.
  const io::Hid space(H5Dget_space(ds.id()));
  hsize_t dims[3], max_dims[3];
  ASSERT_EQ(H5Sget_simple_extent_dims(space.get(), dims, max_dims), 3);
  EXPECT_EQ(max_dims[0], H5S_UNLIMITED);
  EXPECT_EQ(max_dims[1], kTime);
  const auto filters = filters_of(ds);
  ASSERT_EQ(filters.size(), 2U);
  EXPECT_EQ(filters[0].id, H5Z_FILTER_SHUFFLE);
  EXPECT_EQ(filters[1].id, H5Z_FILTER_DEFLATE);
  ASSERT_FALSE(filters[1].params.empty());
  EXPECT_EQ(filters[1].params[0], 4U);
  // Default chunk: about 64 KiB of whole rows (11 * 21 * 8 B = 1848 B per row -> 35 rows).
  EXPECT_EQ(chunk_of(ds), (std::vector<hsize_t>{35, kTime, kStates}));
  EXPECT_EQ(chunk_of(io::Dataset::open(f, "runs/index")), (std::vector<hsize_t>{8192}));
}

TEST_F(Hdf5Test, CompressionShrinksCompressibleDataAndCanBeTurnedOff) {
  const fs::path path = file("compress.h5");
  constexpr std::size_t kRows = 4000;
  constexpr std::size_t kCols = 8;
  std::vector<double> smooth(kRows * kCols);
  for (std::size_t i = 0; i < smooth.size(); ++i) {
    smooth[i] = static_cast<double>(i / kCols);  // integers: highly compressible after shuffle
  }
  const double raw_bytes = static_cast<double>(smooth.size() * sizeof(double));
  io::File f = io::File::create(path, io::Overwrite::no);
  auto packed = io::AppendableDataset<double>::create(f, "packed", {kCols});
  io::AppendableConfig plain_cfg;
  plain_cfg.deflate_level = 0;
  plain_cfg.chunk_rows = 500;
  auto plain = io::AppendableDataset<double>::create(f, "plain", {kCols}, plain_cfg);
  packed.append(smooth);
  plain.append(smooth);
  f.flush();
  const double packed_bytes = static_cast<double>(H5Dget_storage_size(packed.id()));
  const double plain_bytes = static_cast<double>(H5Dget_storage_size(plain.id()));
  EXPECT_LT(packed_bytes, 0.25 * raw_bytes) << "deflate did not compress: " << packed_bytes << " B";
  EXPECT_GE(plain_bytes, raw_bytes);
  EXPECT_TRUE(filters_of(plain).empty());
  EXPECT_EQ(chunk_of(plain), (std::vector<hsize_t>{500, kCols}));
}

TEST_F(Hdf5Test, LongTimeSeriesRowsAreSplitIntoChunksThatFitTheCache) {
  // A 20 000-step, 21-state history per run is 3.4 MB: more than HDF5's 1 MiB chunk cache.
  constexpr std::size_t kTime = 20000;
  constexpr std::size_t kStates = 21;
  io::File f = io::File::create(file("long.h5"), io::Overwrite::no);
  auto ds = io::AppendableDataset<float>::create(f, "sigma", {kTime, kStates});
  const auto chunk = chunk_of(ds);
  ASSERT_EQ(chunk.size(), 3U);
  EXPECT_EQ(chunk[0], 1U);
  EXPECT_EQ(chunk[2], kStates);
  EXPECT_LE(chunk[0] * chunk[1] * chunk[2] * sizeof(float), io::AppendableConfig::kMaxChunkBytes);
  EXPECT_GT(chunk[1] * 2 * kStates * sizeof(float), io::AppendableConfig::kMaxChunkBytes);  // not needlessly small
  std::vector<float> row(kTime * kStates);
  for (std::size_t i = 0; i < row.size(); ++i) {
    row[i] = static_cast<float>(i) * 0.5f;
  }
  ds.append(row);
  ds.append(row);
  const auto back = io::read_rows<float>(ds, 1, 1);
  EXPECT_EQ(back.data, row);
}

TEST_F(Hdf5Test, ResumeReopensAppendsAndTruncatesToTheCheckpoint) {
  const fs::path path = file("resume.h5");
  {
    io::File f = io::File::create(path, io::Overwrite::no);
    io::write_attribute(f, "status", "running");
    auto a = io::AppendableDataset<std::uint8_t>::create(f, "/runs/ok", {});
    a.append(std::vector<std::uint8_t>{1, 1, 0});
    auto s = io::AppendableDataset<std::string>::create(f, "/runs/reason", {});
    s.append(std::vector<std::string>{"", "", "diverged: |δp| > 1 km"});
    f.flush();
  }  // "interrupted"
  {
    io::File f = io::File::open_read_write(path);
    EXPECT_FALSE(f.read_only());
    auto a = io::AppendableDataset<std::uint8_t>::open(f, "runs/ok");
    auto s = io::AppendableDataset<std::string>::open(f, "runs/reason");
    EXPECT_EQ(a.size(), 3U);
    EXPECT_TRUE(a.row_shape().empty());
    // Rows past the checkpoint (say two were written) are dropped, then the campaign continues.
    a.append(std::vector<std::uint8_t>{1, 1});
    a.resize(3);
    a.append(std::vector<std::uint8_t>{1, 0});
    s.append(std::vector<std::string>{"", "failed: GNSS outage"});
    EXPECT_EQ(a.size(), 5U);
    // Reopening with the wrong element type is refused.
    EXPECT_THROW(io::AppendableDataset<std::int64_t>::open(f, "runs/ok"), io::Hdf5Error);
    EXPECT_THROW(io::AppendableDataset<double>::open(f, "runs/reason"), io::Hdf5Error);
    io::write_dataset(f, "fixed_size", std::vector<double>{1.0});
    EXPECT_THROW(io::AppendableDataset<double>::open(f, "fixed_size"), io::Hdf5Error);  // not extendible
    io::write_attribute(f, "status", "complete");
    f.close();
  }
  const io::File f = io::File::open_read_only(path);
  EXPECT_EQ(io::read_dataset<std::uint8_t>(f, "runs/ok").data, (std::vector<std::uint8_t>{1, 1, 0, 1, 0}));
  EXPECT_EQ(io::read_dataset<std::string>(f, "runs/reason").data,
            (std::vector<std::string>{"", "", "diverged: |δp| > 1 km", "", "failed: GNSS outage"}));
  EXPECT_EQ(io::read_attribute_string(f, "status"), "complete");
  // Appending to a read-only file fails as an HDF5 error naming the dataset.
  auto ro = io::AppendableDataset<std::uint8_t>::open(f, "runs/ok");
  try {
    ro.append(std::vector<std::uint8_t>{1});
    ADD_FAILURE() << "appended to a read-only file";
  } catch (const io::Hdf5Error& e) {
    EXPECT_EQ(e.object(), "/runs/ok");
    EXPECT_EQ(e.file(), path.string());
  }
  EXPECT_EQ(ro.size(), 5U);
}

// ---- Files, groups, errors ------------------------------------------------------------------

TEST_F(Hdf5Test, CreateRefusesAnExistingFileUnlessOverwriteIsAsked) {
  const fs::path path = file("exists.h5");
  {
    io::File f = io::File::create(path, io::Overwrite::no);
    io::write_dataset(f, "old", std::vector<double>{1.0});
  }
  try {
    io::File::create(path, io::Overwrite::no);
    ADD_FAILURE() << "an existing file was replaced without Overwrite::yes";
  } catch (const io::Hdf5Error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    EXPECT_EQ(e.operation(), "create file");
  }
  EXPECT_TRUE(io::File::open_read_only(path).exists("old"));  // untouched
  {
    io::File f = io::File::create(path, io::Overwrite::yes);
    EXPECT_FALSE(f.exists("old"));
  }
  EXPECT_FALSE(io::File::open_read_only(path).exists("old"));
}

TEST_F(Hdf5Test, OverwriteRefusesAFileAnotherProcessHoldsOpenAndLeavesItWhole) {
  // GIVEN a file another process holds open for writing (as a running campaign does)
  const fs::path path = file("busy.h5");
  {
    io::File f = io::File::create(path, io::Overwrite::no);
    io::write_dataset(f, "committed", std::vector<double>{1.0, 2.0});
  }
  const auto size = fs::file_size(path);
  int ready[2], go[2];
  ASSERT_EQ(::pipe(ready), 0);
  ASSERT_EQ(::pipe(go), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // the writer: holds the file open until told to close it
    int code = 0;
    try {
      io::File w = io::File::open_read_write(path);
      char c = 'r';
      if (::write(ready[1], &c, 1) != 1) code = 3;
      if (::read(go[0], &c, 1) != 1) code = 4;
    } catch (...) {
      code = 5;
    }
    ::_exit(code);
  }
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  // WHEN this process asks to replace it
  bool refused = false;
  try {
    io::File::create(path, io::Overwrite::yes);
  } catch (const io::Hdf5Error& e) {
    // THEN it is refused, naming the file and why, before anything touches it (HDF5's own
    // refusal came after truncating it: a running campaign then closed an empty file)
    refused = true;
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("open in another process"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(refused) << "a file held open by another process was replaced";
  EXPECT_EQ(fs::file_size(path), size);
  ASSERT_EQ(::write(go[1], &c, 1), 1);
  int status = -1;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  for (int fd : {ready[0], ready[1], go[0], go[1]}) ::close(fd);
  // AND the file is whole, and once closed it may be replaced
  EXPECT_TRUE(io::File::open_read_only(path).exists("committed"));
  EXPECT_FALSE(io::File::create(path, io::Overwrite::yes).exists("committed"));
}

TEST_F(Hdf5Test, MissingFileDatasetAndGroupThrowNamingThePath) {
  const fs::path missing = file("no_such_file.h5");
  try {
    io::File::open_read_only(missing);
    ADD_FAILURE() << "opened a missing file";
  } catch (const io::Hdf5Error& e) {
    EXPECT_EQ(e.file(), missing.string());
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
  }
  EXPECT_THROW(io::File::open_read_write(missing), io::Hdf5Error);

  const fs::path path = file("present.h5");
  io::File f = io::File::create(path, io::Overwrite::no);
  io::Group::create(f, "runs");
  try {
    io::read_dataset<double>(f, "/runs/missing");
    ADD_FAILURE() << "read a missing dataset";
  } catch (const io::Hdf5Error& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.object(), "/runs/missing");
    EXPECT_NE(what.find("/runs/missing"), std::string::npos) << what;
    EXPECT_NE(what.find(path.string()), std::string::npos) << what;
    EXPECT_NE(what.find("open dataset"), std::string::npos) << what;
    EXPECT_FALSE(e.detail().empty());
  }
  const io::Group runs = io::Group::open(f, "runs");
  try {
    io::Group::open(runs, "deeper/still");
    ADD_FAILURE() << "opened a missing group";
  } catch (const io::Hdf5Error& e) {
    EXPECT_EQ(e.object(), "/runs/deeper/still");
  }
}

TEST_F(Hdf5Test, NestedGroupsExistsAndChildNames) {
  io::File f = io::File::create(file("groups.h5"), io::Overwrite::no);
  const io::Group radar = io::Group::create(f, "/timeseries/radar");
  EXPECT_EQ(radar.path(), "/timeseries/radar");
  const io::Group again = io::Group::require(f, "timeseries/radar");
  EXPECT_EQ(again.path(), "/timeseries/radar");
  const io::Group egi = io::Group::require(f, "timeseries/egi");
  EXPECT_THROW(io::Group::create(f, "timeseries/radar"), io::Hdf5Error);
  io::write_dataset(radar, "nees", std::vector<double>{1, 2});
  io::write_dataset(radar, "/stats/radar/anees", std::vector<double>{1});  // absolute, parents made
  EXPECT_TRUE(f.exists("/"));
  EXPECT_TRUE(f.exists("/timeseries"));
  EXPECT_TRUE(io::exists(radar, "nees"));
  EXPECT_TRUE(io::exists(egi, "/timeseries/radar/nees"));
  EXPECT_TRUE(f.exists("stats/radar/anees"));
  EXPECT_FALSE(f.exists("/timeseries/nav"));
  EXPECT_FALSE(f.exists("/no/such/intermediate"));
  EXPECT_FALSE(f.exists("/timeseries/radar/nees/below_a_dataset"));
  EXPECT_EQ(io::child_names(f), (std::vector<std::string>{"stats", "timeseries"}));
  EXPECT_EQ(io::child_names(io::Group::open(f, "timeseries")), (std::vector<std::string>{"egi", "radar"}));
  EXPECT_THROW(io::Group::open(f, "timeseries/radar/nees"), io::Hdf5Error);  // a dataset, not a group
}

TEST_F(Hdf5Test, HandlesAreMoveOnlyAndCloseExactlyOnce) {
  // Hid closes what it owns, once.
  hid_t raw = H5Screate(H5S_SCALAR);
  {
    io::Hid a(raw);
    io::Hid b(std::move(a));
    EXPECT_FALSE(a.valid());
    EXPECT_GT(H5Iis_valid(raw), 0);
  }
  EXPECT_LE(H5Iis_valid(raw), 0);

  static_assert(!std::is_copy_constructible_v<io::File>);
  static_assert(std::is_nothrow_move_constructible_v<io::File>);
  static_assert(std::is_nothrow_destructible_v<io::File>);
  const fs::path path = file("move.h5");
  io::File f = io::File::create(path, io::Overwrite::no);
  io::Dataset ds = io::write_dataset(f, "x", std::vector<double>{3.0, 4.0});
  io::File g = std::move(f);
  EXPECT_FALSE(f.valid());
  EXPECT_THROW(f.flush(), io::Hdf5Error);  // a moved-from handle fails loudly, not silently
  g.flush();
  // A dataset keeps its file open after the File handle is gone.
  g = io::File();
  EXPECT_EQ(io::read_dataset<double>(ds).data, (std::vector<double>{3.0, 4.0}));
  ds = io::Dataset::open(io::File::open_read_only(path), "x");
  EXPECT_EQ(ds.dims(), (io::Dims{2}));
  io::File h = io::File::open_read_only(path);
  h.close();
  EXPECT_THROW(h.flush(), io::Hdf5Error);
}

// An HDF5 automatic error handler that counts, to see whether anything would have printed.
extern "C" herr_t count_error_reports(hid_t, void* count) {
  ++*static_cast<int*>(count);
  return 0;
}

TEST_F(Hdf5Test, FailuresNeverReachTheHdf5ErrorPrinterAndTheCallersSettingSurvives) {
  int reports = 0;
  ASSERT_GE(H5Eset_auto2(H5E_DEFAULT, count_error_reports, &reports), 0);
  // The counter does see a raw failing HDF5 call, so a silent layer is not an accident.
  EXPECT_LT(H5Fopen(file("raw_missing.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), 0);
  const int raw_reports = reports;
  EXPECT_GT(raw_reports, 0);

  EXPECT_THROW(io::File::open_read_only(file("missing.h5")), io::Hdf5Error);
  {
    io::File f = io::File::create(file("quiet.h5"), io::Overwrite::no);
    EXPECT_THROW(io::read_dataset<double>(f, "nope"), io::Hdf5Error);
    EXPECT_THROW(io::read_attribute_double(f, "nope"), io::Hdf5Error);
    EXPECT_FALSE(f.exists("/a/b/c"));
  }
  EXPECT_EQ(reports, raw_reports);

  H5E_auto2_t func = nullptr;
  void* data = nullptr;
  ASSERT_GE(H5Eget_auto2(H5E_DEFAULT, &func, &data), 0);
  EXPECT_EQ(func, &count_error_reports);
  EXPECT_EQ(data, &reports);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

TEST_F(Hdf5Test, IdenticalContentGivesByteIdenticalFiles) {
  // No object timestamps: a file's bytes depend only on what was written (merge == single run).
  const auto write = [](const fs::path& p) {
    io::File f = io::File::create(p, io::Overwrite::no);
    io::write_attribute(f, "status", "complete");
    io::write_dataset(f, "/runs/index", std::vector<std::int64_t>{0, 1, 2});
    auto ts = io::AppendableDataset<double>::create(f, "/timeseries/radar/nis", {4});
    ts.append(std::vector<double>{1, 2, 3, 4, 5, 6, 7, 8});
  };
  write(file("a.h5"));
  write(file("b.h5"));
  const std::string a = slurp(file("a.h5"));
  ASSERT_FALSE(a.empty());
  EXPECT_TRUE(a == slurp(file("b.h5")));
  // Two writes within one second would match even with timestamps, so look at them directly.
  const io::File f = io::File::open_read_only(file("a.h5"));
  for (const char* path : {"/", "/runs", "/runs/index", "/timeseries", "/timeseries/radar/nis"}) {
    const io::Hid obj(H5Oopen(f.id(), path, H5P_DEFAULT));
    ASSERT_TRUE(obj.valid()) << path;
#if H5_VERSION_GE(1, 12, 0)
    H5O_info2_t info{};
    ASSERT_GE(H5Oget_info3(obj.get(), &info, H5O_INFO_TIME), 0) << path;
#else
    H5O_info_t info{};
    ASSERT_GE(H5Oget_info2(obj.get(), &info, H5O_INFO_TIME), 0) << path;
#endif
    EXPECT_EQ(info.ctime, 0) << path << " records a creation timestamp";
  }
}

// ---- A consumer with no navmc code ----------------------------------------------------------

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (const char c : s) {
    out += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  }
  return out + "'";
}

constexpr const char* kSystemPython = "/usr/bin/python3";

constexpr const char* kConsumerScript = R"PY(
import sys
import h5py
import numpy as np

f = h5py.File(sys.argv[1], "r")

adev = f["allan/adev"]
assert adev.shape == (3, 4), adev.shape
assert adev.dtype == np.float64, adev.dtype
assert adev.attrs["units"] == "µg/√Hz", repr(adev.attrs["units"])
assert np.array_equal(adev[...], np.arange(12.0).reshape(3, 4) * 0.5)

assert f["runs/index"].dtype == np.int64
assert f["runs/index"][...].tolist() == [0, 1, 2, 3, 4]
assert f["runs/seed"].dtype == np.uint64 and int(f["runs/seed"][0]) == 2**64 - 1
assert f["runs/ok"].dtype == np.uint8 and f["runs/ok"][...].tolist() == [1, 1, 0, 1, 1]
assert f["runs/n_sats"].dtype == np.int32
assert f["runs/reason"].asstr()[...].tolist() == ["", "", "diverged: δp", "", ""]
assert f["runs/reason_fixed"].dtype.kind == "S"
assert [s.decode() for s in f["runs/reason_fixed"][...]] == ["", "", "diverged: δp", "", ""]

ts = f["timeseries/radar/nees"]
assert ts.shape == (5, 7, 3), ts.shape
assert ts.maxshape == (None, 7, 3), ts.maxshape
assert ts.dtype == np.float64
assert ts.compression == "gzip" and ts.shuffle and ts.chunks is not None
assert ts.attrs["units"] == "1"
r, t, k = np.meshgrid(np.arange(5), np.arange(7), np.arange(3), indexing="ij")
assert np.array_equal(ts[...], r * 100.0 + t * 10.0 + k)

assert f.attrs["status"] == "complete", f.attrs["status"]
assert int(f.attrs["seed"]) == 20210223
assert f.attrs["campaign_toml"].startswith("[campaign]")
assert np.array_equal(f.attrs["lever_arm_m"], [6.2, 0.0, 0.4])
print("h5py consumer ok")
)PY";

TEST_F(Hdf5Test, H5pyReadsShapesDtypesAndUnitsWithNoNavmcCode) {
  if (!fs::exists(kSystemPython)) {
    GTEST_SKIP() << kSystemPython << " not found: install python3-h5py to run the consumer check";
  }
  const std::string probe = std::string(kSystemPython) + " -I -c 'import h5py, numpy' >/dev/null 2>&1";
  if (std::system(probe.c_str()) != 0) {
    GTEST_SKIP() << "`import h5py, numpy` fails under " << kSystemPython
                 << ": install python3-h5py to run the consumer check";
  }
  const fs::path path = file("consumer.h5");
  {
    io::File f = io::File::create(path, io::Overwrite::no);
    io::write_attribute(f, "status", "complete");
    io::write_attribute(f, "seed", std::uint64_t{20210223});
    io::write_attribute(f, "campaign_toml", "[campaign]\nname = \"paper_case\"\n");
    io::write_attribute(f, "lever_arm_m", std::vector<double>{6.2, 0.0, 0.4});
    std::vector<double> adev(12);
    for (std::size_t i = 0; i < adev.size(); ++i) {
      adev[i] = 0.5 * static_cast<double>(i);
    }
    io::write_dataset(f, "allan/adev", adev, {3, 4}, kAccelPsdUnits);
    io::write_dataset(f, "runs/seed", std::vector<std::uint64_t>{std::numeric_limits<std::uint64_t>::max()});
    io::write_dataset(f, "runs/n_sats", std::vector<std::int32_t>{8, 9});
    const std::vector<std::string> reasons{"", "", "diverged: δp", "", ""};
    io::write_dataset(f, "runs/reason", reasons);
    io::write_dataset(f, "runs/reason_fixed", reasons, {}, {}, io::StringStorage::fixed);
    auto index = io::AppendableDataset<std::int64_t>::create(f, "runs/index", {});
    auto ok = io::AppendableDataset<std::uint8_t>::create(f, "runs/ok", {});
    io::AppendableConfig cfg;
    cfg.units = "1";
    auto nees = io::AppendableDataset<double>::create(f, "timeseries/radar/nees", {7, 3}, cfg);
    for (std::int64_t r = 0; r < 5; ++r) {
      index.append(&r, 1);
      const std::uint8_t flag = r == 2 ? 0 : 1;
      ok.append(&flag, 1);
      std::vector<double> row;
      for (int t = 0; t < 7; ++t) {
        for (int k = 0; k < 3; ++k) {
          row.push_back(static_cast<double>(r) * 100.0 + t * 10.0 + k);
        }
      }
      nees.append(row);
    }
  }
  const fs::path script = file("consumer.py");
  std::ofstream(script) << kConsumerScript;
  const std::string cmd =
      std::string(kSystemPython) + " -I " + shell_quote(script.string()) + " " + shell_quote(path.string()) + " 2>&1";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string output;
  char buf[512];
  while (std::fgets(buf, sizeof buf, pipe) != nullptr) {
    output += buf;
  }
  const int status = ::pclose(pipe);
  EXPECT_EQ(status, 0) << output;
  EXPECT_NE(output.find("h5py consumer ok"), std::string::npos) << output;
}

}  // namespace

namespace navmc::io {
namespace {

TEST_F(Hdf5Test, DatasetPathsAndBitwiseComparison) {
  // GIVEN two files with the same nested datasets, one differing in a single element
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> x = {1.0, nan, 3.0, 4.0};
  std::vector<double> y = x;
  y[3] = std::nextafter(4.0, 5.0);
  const std::vector<std::string> s = {"ok", "diverged"};
  const std::vector<std::uint8_t> flags = {0, 1};
  for (const char* name : {"a.h5", "b.h5"}) {
    File f = File::create(file(name), Overwrite::yes);
    write_dataset(f, "runs/x", std::span<const double>(name[0] == 'a' ? x : y), {2, 2}, "m");
    write_dataset(f, "runs/deep/s", std::span<const std::string>(s));
    write_dataset(f, "runs/deep/flag", std::span<const std::uint8_t>(flags));
    write_dataset(f, "other", std::span<const double>(x));
  }
  const File a = File::open_read_only(file("a.h5")), b = File::open_read_only(file("b.h5"));
  // THEN the listing is recursive and in name order
  EXPECT_EQ(dataset_paths(a, "runs"), (std::vector<std::string>{"/runs/deep/flag", "/runs/deep/s", "/runs/x"}));
  // AND the comparison is bitwise (NaN equal to itself), per row and per dataset
  const Dataset ax = Dataset::open(a, "runs/x"), bx = Dataset::open(b, "runs/x");
  EXPECT_TRUE(rows_identical(ax, 0, bx, 0, 1));
  EXPECT_FALSE(rows_identical(ax, 1, bx, 1, 1));
  EXPECT_FALSE(datasets_identical(ax, bx));
  EXPECT_TRUE(datasets_identical(Dataset::open(a, "runs/deep/s"), Dataset::open(b, "runs/deep/s")));
  EXPECT_TRUE(datasets_identical(Dataset::open(a, "runs/deep/flag"), Dataset::open(b, "runs/deep/flag")));
  EXPECT_FALSE(rows_identical(Dataset::open(a, "runs/deep/s"), 0, Dataset::open(b, "runs/deep/s"), 1, 1));
  // AND datasets of different types or shapes are not identical
  EXPECT_FALSE(datasets_identical(Dataset::open(a, "other"), ax));
  EXPECT_FALSE(datasets_identical(Dataset::open(a, "runs/deep/flag"), Dataset::open(a, "runs/deep/s")));
}

}  // namespace
}  // namespace navmc::io
