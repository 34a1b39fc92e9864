#include "engine/io/hdf5.hpp"
#include "engine/io/probe.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <limits>
#include <optional>
#include <system_error>

namespace navmc::io {
namespace {

// ---- Error handling ---------------------------------------------------------------------------

/// Switches HDF5's automatic error-stack printing off for the lifetime of the guard and restores
/// the caller's setting afterwards. Every entry point of this layer holds one, so the library never
/// prints and no process-wide setting is changed behind anyone's back. (In the thread-safe build the
/// setting is per thread, like the error stack itself.)
class QuietErrors {
 public:
  QuietErrors() noexcept {
    if (H5Eget_auto2(H5E_DEFAULT, &func_, &data_) >= 0) {
      saved_ = H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr) >= 0;
    }
  }
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;
  ~QuietErrors() {
    if (saved_) {
      H5Eset_auto2(H5E_DEFAULT, func_, data_);
    }
  }

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
  bool saved_ = false;
};

extern "C" herr_t collect_innermost(unsigned n, const H5E_error2_t* err, void* client) {
  if (n == 0 && err != nullptr) {
    auto* out = static_cast<std::string*>(client);
    if (err->desc != nullptr && err->desc[0] != '\0') {
      *out = err->desc;
    } else {
      char msg[256] = {};
      if (H5Eget_msg(err->min_num, nullptr, msg, sizeof msg) > 0) {
        *out = msg;
      }
    }
  }
  return 0;
}

/// The value of `key = 'VALUE'` in HDF5's text, or "".
std::string quoted_field(const std::string& d, const std::string& key) {
  const std::size_t at = d.find(key + " = '");
  if (at == std::string::npos) return "";
  const std::size_t from = at + key.size() + 4, to = d.find('\'', from);
  return to == std::string::npos ? "" : d.substr(from, to - from);
}

/// The number after `key = ` in HDF5's text, or "".
std::string number_field(const std::string& d, const std::string& key) {
  const std::size_t at = d.find(key + " = ");
  if (at == std::string::npos) return "";
  const std::size_t from = at + key.size() + 3;
  std::size_t to = from;
  while (to < d.size() && std::isdigit(static_cast<unsigned char>(d[to]))) ++to;
  return d.substr(from, to - from);
}

}  // namespace

std::string plain_hdf5_detail(std::string d) {
  // HDF5's innermost descriptions dump its internal state ("time = …, file descriptor = 4,
  // errno = 27, error message = 'File too large', buf = 0x…"): say what a user can act on.
  const std::string os_message = quoted_field(d, "error message");
  if (d.starts_with("truncated file")) {
    const std::string have = number_field(d, "eof"), want = number_field(d, "stored_eof");
    return "the file is truncated" + (have.empty() || want.empty() ? "" : " (" + have + " of its " + want + " bytes)") +
           ": a copy or a write that did not finish";
  }
  if (d.find("file signature not found") != std::string::npos) return "not an HDF5 file (no HDF5 signature)";
  if (d.starts_with("unable to lock file")) {
    return "the file is locked by another process (a campaign still writing it?)" +
           (os_message.empty() ? "" : ": " + os_message);
  }
  if (!os_message.empty()) {
    if (d.starts_with("file write failed")) return "writing the file failed: " + os_message;
    if (d.starts_with("file read failed")) return "reading the file failed: " + os_message;
    if (d.starts_with("unable to open file")) return os_message;
    return os_message;
  }
  // Any other dump of internal fields ("…: addr = 123, size = 4"): the description before it.
  for (std::size_t i = 0; i + 3 < d.size(); ++i) {
    if ((d[i] == ',' || d[i] == ':') && d[i + 1] == ' ') {
      std::size_t j = i + 2;
      while (j < d.size() && (std::isalnum(static_cast<unsigned char>(d[j])) || d[j] == '_' || d[j] == '-' ||
                              d[j] == '>' || d[j] == '.')) {
        ++j;
      }
      if (j > i + 2 && d.compare(j, 3, " = ") == 0) {
        d.resize(i);
        break;
      }
    }
  }
  return d;
}

namespace {

/// HDF5's most specific description of the error on the default stack, then clears the stack.
std::string take_hdf5_detail() {
  std::string detail;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, collect_innermost, &detail);
  H5Eclear2(H5E_DEFAULT);
  // One line: the library's own text may break lines (a failed write's "time = ...\n, ...").
  std::replace(detail.begin(), detail.end(), '\n', ' ');
  return detail.empty() ? std::string("HDF5 reported no detail") : plain_hdf5_detail(detail);
}

/// What is being done where, for error messages.
struct Where {
  std::string file;
  std::string object;
  std::string operation;
};

[[noreturn]] void fail(const Where& w) { throw Hdf5Error(w.file, w.object, w.operation, take_hdf5_detail()); }
[[noreturn]] void fail(const Where& w, std::string detail) {
  H5Eclear2(H5E_DEFAULT);
  throw Hdf5Error(w.file, w.object, w.operation, std::move(detail));
}

Hid checked(hid_t id, const Where& w) {
  if (id < 0) {
    fail(w);
  }
  return Hid(id);
}
void check(herr_t status, const Where& w) {
  if (status < 0) {
    fail(w);
  }
}
bool check_tri(htri_t value, const Where& w) {
  if (value < 0) {
    fail(w);
  }
  return value > 0;
}

[[noreturn]] void bad_argument(const std::string& file, const std::string& object, const std::string& what) {
  throw std::invalid_argument(file + ": " + object + ": " + what);
}

// ---- Paths ------------------------------------------------------------------------------------

std::vector<std::string> split_path(std::string_view path) {
  std::vector<std::string> parts;
  std::size_t i = 0;
  while (i < path.size()) {
    const std::size_t j = std::min(path.find('/', i), path.size());
    if (j > i && path.substr(i, j - i) != ".") {
      parts.emplace_back(path.substr(i, j - i));
    }
    i = j + 1;
  }
  return parts;
}

/// The absolute, normalized path of `name` seen from the object at `base` (itself absolute).
std::string join_path(const std::string& base, std::string_view name) {
  std::string out;
  if (name.empty() || name.front() != '/') {
    for (const auto& p : split_path(base)) {
      out += '/';
      out += p;
    }
  }
  for (const auto& p : split_path(name)) {
    out += '/';
    out += p;
  }
  return out.empty() ? std::string("/") : out;
}

std::string checked_name(const Object& parent, std::string_view name, const char* what) {
  if (split_path(name).empty()) {
    bad_argument(parent.file_name(), parent.path(), std::string(what) + ": the name is empty");
  }
  return std::string(name);
}

// ---- Property lists ---------------------------------------------------------------------------

/// Object creation properties shared by groups and datasets: no timestamps, so a file's bytes
/// depend only on what was written.
Hid creation_plist(hid_t cls, const Where& w) {
  Hid plist = checked(H5Pcreate(cls), w);
  check(H5Pset_obj_track_times(plist.get(), 0), w);
  return plist;
}

Hid file_access_plist(const Where& w) {
  Hid fapl = checked(H5Pcreate(H5P_FILE_ACCESS), w);
  // 1.8 object format at least: dense attribute storage, compact groups; readable by HDF5 >= 1.8.
  check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_LATEST), w);
#if H5_VERSION_GE(1, 10, 7)
  // Lock the file, but do not fail on file systems that have locking disabled (NFS, Lustre).
  check(H5Pset_file_locking(fapl.get(), 1, 1), w);
#endif
  return fapl;
}

/// Creates the missing groups on the way to `name` (not `name` itself).
void ensure_parents(const Container& parent, std::string_view name, const Where& w) {
  const auto parts = split_path(name);
  if (parts.size() < 2) {
    return;
  }
  std::string prefix = (!name.empty() && name.front() == '/') ? "/" : "";
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    if (!prefix.empty() && prefix.back() != '/') {
      prefix += '/';
    }
    prefix += parts[i];
    const Where here{w.file, join_path(parent.path(), prefix), "create intermediate group"};
    if (!check_tri(H5Lexists(parent.id(), prefix.c_str(), H5P_DEFAULT), here)) {
      Hid gcpl = creation_plist(H5P_GROUP_CREATE, here);
      checked(H5Gcreate2(parent.id(), prefix.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), here);
    }
  }
}

// ---- Types ------------------------------------------------------------------------------------

template <class T>
struct Traits;
template <>
struct Traits<double> {
  static hid_t mem() { return H5T_NATIVE_DOUBLE; }
  static hid_t file() { return H5T_IEEE_F64LE; }
  static constexpr const char* name = "double";
};
template <>
struct Traits<float> {
  static hid_t mem() { return H5T_NATIVE_FLOAT; }
  static hid_t file() { return H5T_IEEE_F32LE; }
  static constexpr const char* name = "float";
};
template <>
struct Traits<std::int64_t> {
  static hid_t mem() { return H5T_NATIVE_INT64; }
  static hid_t file() { return H5T_STD_I64LE; }
  static constexpr const char* name = "int64";
};
template <>
struct Traits<std::uint64_t> {
  static hid_t mem() { return H5T_NATIVE_UINT64; }
  static hid_t file() { return H5T_STD_U64LE; }
  static constexpr const char* name = "uint64";
};
template <>
struct Traits<std::int32_t> {
  static hid_t mem() { return H5T_NATIVE_INT32; }
  static hid_t file() { return H5T_STD_I32LE; }
  static constexpr const char* name = "int32";
};
template <>
struct Traits<std::uint8_t> {
  static hid_t mem() { return H5T_NATIVE_UINT8; }
  static hid_t file() { return H5T_STD_U8LE; }
  static constexpr const char* name = "uint8";
};

template <class T>
std::string type_name() {
  if constexpr (std::same_as<T, std::string>) {
    return "string";
  } else {
    return Traits<T>::name;
  }
}

/// A variable-length UTF-8 string type (owned).
Hid vlen_string_type(const Where& w) {
  Hid t = checked(H5Tcopy(H5T_C_S1), w);
  check(H5Tset_size(t.get(), H5T_VARIABLE), w);
  check(H5Tset_cset(t.get(), H5T_CSET_UTF8), w);
  return t;
}

std::string describe_type(hid_t type) {
  const H5T_class_t cls = H5Tget_class(type);
  const std::size_t bits = 8 * H5Tget_size(type);
  switch (cls) {
    case H5T_INTEGER:
      return std::to_string(bits) + "-bit " + (H5Tget_sign(type) == H5T_SGN_NONE ? "unsigned" : "signed") + " integer";
    case H5T_FLOAT:
      return std::to_string(bits) + "-bit float";
    case H5T_STRING:
      return H5Tis_variable_str(type) > 0 ? "variable-length string" : std::to_string(bits / 8) + "-byte string";
    case H5T_ENUM:
      return "enum";
    case H5T_COMPOUND:
      return "compound";
    case H5T_ARRAY:
      return "array";
    default:
      return "HDF5 type class " + std::to_string(static_cast<int>(cls));
  }
}

/// Whether values of the stored type convert to T without loss (reading).
template <class T>
bool converts_losslessly(hid_t stored) {
  const H5T_class_t cls = H5Tget_class(stored);
  if constexpr (std::same_as<T, std::string>) {
    return cls == H5T_STRING;
  } else if constexpr (std::is_floating_point_v<T>) {
    return cls == H5T_FLOAT && H5Tget_size(stored) <= sizeof(T);
  } else {
    if (cls != H5T_INTEGER) {
      return false;
    }
    const bool stored_signed = H5Tget_sign(stored) != H5T_SGN_NONE;
    const std::size_t size = H5Tget_size(stored);
    if (stored_signed == std::is_signed_v<T>) {
      return size <= sizeof(T);
    }
    return !stored_signed && size < sizeof(T);  // unsigned into a wider signed type
  }
}

/// Whether the stored type is exactly what an AppendableDataset<T> writes (appending).
template <class T>
bool matches_exactly(hid_t stored) {
  if constexpr (std::same_as<T, std::string>) {
    return H5Tget_class(stored) == H5T_STRING && H5Tis_variable_str(stored) > 0;
  } else {
    return H5Tequal(stored, Traits<T>::file()) > 0;
  }
}

std::vector<hsize_t> to_hsize(const Dims& dims) { return {dims.begin(), dims.end()}; }

std::size_t product(const Dims& dims) {
  std::size_t n = 1;
  for (const std::size_t d : dims) {
    if (d != 0 && n > std::numeric_limits<std::size_t>::max() / d) {
      throw std::invalid_argument("navmc::io: dataset shape overflows std::size_t");
    }
    n *= d;
  }
  return n;
}

std::string shape_text(const Dims& dims) {
  std::string s = "{";
  for (std::size_t i = 0; i < dims.size(); ++i) {
    if (i > 0) {
      s += ", ";
    }
    s += std::to_string(dims[i]);
  }
  return s + "}";
}

Dims extent(hid_t space, const Where& w) {
  const int rank = H5Sget_simple_extent_ndims(space);
  if (rank < 0) {
    fail(w);
  }
  std::vector<hsize_t> d(static_cast<std::size_t>(rank));
  if (rank > 0) {
    check(H5Sget_simple_extent_dims(space, d.data(), nullptr), w);
  }
  return {d.begin(), d.end()};
}

/// C strings for HDF5; strings with NUL bytes cannot round-trip and are refused.
std::vector<const char*> c_strings(std::span<const std::string> data, const Where& w) {
  std::vector<const char*> ptrs;
  ptrs.reserve(data.size());
  for (std::size_t i = 0; i < data.size(); ++i) {
    if (data[i].find('\0') != std::string::npos) {
      bad_argument(w.file, w.object, w.operation + ": string " + std::to_string(i) + " contains a NUL byte");
    }
    ptrs.push_back(data[i].c_str());
  }
  return ptrs;
}

void reclaim_vlen(hid_t mem_type, std::size_t n, void* buf) {
  const hsize_t count = n;
  const Hid space(H5Screate_simple(1, &count, nullptr));
  if (space) {
#if H5_VERSION_GE(1, 12, 0)
    H5Treclaim(mem_type, space.get(), H5P_DEFAULT, buf);
#else
    H5Dvlen_reclaim(mem_type, space.get(), H5P_DEFAULT, buf);
#endif
  }
}

// ---- Reading from a dataset or an attribute ---------------------------------------------------

struct Source {
  hid_t id;
  bool attribute;
  Where where;
};

struct RowRange {
  std::size_t first;
  std::size_t count;
};

template <class T>
Array<T> read_source(const Source& src, std::optional<RowRange> rows) {
  const Where& w = src.where;
  Hid ftype = checked(src.attribute ? H5Aget_type(src.id) : H5Dget_type(src.id), w);
  Hid fspace = checked(src.attribute ? H5Aget_space(src.id) : H5Dget_space(src.id), w);
  const H5S_class_t space_class = H5Sget_simple_extent_type(fspace.get());
  if (space_class == H5S_NO_CLASS) {
    fail(w);
  }
  Array<T> out;
  out.dims = extent(fspace.get(), w);
  std::size_t n = space_class == H5S_NULL ? 0 : product(out.dims);

  hid_t mem_space = H5S_ALL;
  hid_t file_space = H5S_ALL;
  Hid mspace;
  if (rows) {
    if (out.dims.empty()) {
      fail(w, "a scalar has no rows");
    }
    if (rows->first > out.dims[0] || rows->count > out.dims[0] - rows->first) {
      fail(w, "rows [" + std::to_string(rows->first) + ", " + std::to_string(rows->first + rows->count) +
                  ") are outside the " + std::to_string(out.dims[0]) + " stored rows");
    }
    out.dims[0] = rows->count;
    n = product(out.dims);
    if (n > 0) {
      std::vector<hsize_t> start(out.dims.size(), 0);
      start[0] = rows->first;
      const auto count = to_hsize(out.dims);
      check(H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr), w);
      const hsize_t flat = n;
      mspace = checked(H5Screate_simple(1, &flat, nullptr), w);
      mem_space = mspace.get();
      file_space = fspace.get();
    }
  }
  if (!converts_losslessly<T>(ftype.get())) {
    fail(w,
         "stored as " + describe_type(ftype.get()) + ", which does not convert to " + type_name<T>() + " without loss");
  }
  if (n == 0) {
    return out;
  }
  const auto read = [&](hid_t mem_type, void* buf) {
    check(src.attribute ? H5Aread(src.id, mem_type, buf)
                        : H5Dread(src.id, mem_type, mem_space, file_space, H5P_DEFAULT, buf),
          w);
  };

  if constexpr (std::same_as<T, std::string>) {
    out.data.reserve(n);
    if (check_tri(H5Tis_variable_str(ftype.get()), w)) {
      Hid mem_type = vlen_string_type(w);
      check(H5Tset_cset(mem_type.get(), H5Tget_cset(ftype.get())), w);
      std::vector<char*> ptrs(n, nullptr);
      read(mem_type.get(), ptrs.data());
      try {
        for (const char* p : ptrs) {
          out.data.emplace_back(p != nullptr ? p : "");
        }
      } catch (...) {
        reclaim_vlen(mem_type.get(), n, ptrs.data());
        throw;
      }
      reclaim_vlen(mem_type.get(), n, ptrs.data());
    } else {
      const std::size_t size = H5Tget_size(ftype.get());
      const H5T_str_t pad = H5Tget_strpad(ftype.get());
      std::vector<char> buf(n * size, '\0');
      read(ftype.get(), buf.data());  // same fixed type in memory: no conversion
      for (std::size_t i = 0; i < n; ++i) {
        std::string_view s(buf.data() + i * size, size);
        if (pad == H5T_STR_SPACEPAD) {
          s = s.substr(0, s.find_last_not_of(' ') + 1);
        } else {
          s = s.substr(0, std::min(s.find('\0'), s.size()));
        }
        out.data.emplace_back(s);
      }
    }
  } else {
    out.data.resize(n);
    read(Traits<T>::mem(), out.data.data());
  }
  return out;
}

Hid open_attribute(const Object& object, std::string_view name, const Where& w) {
  const std::string n(name);
  return checked(H5Aopen(object.id(), n.c_str(), H5P_DEFAULT), w);
}

template <class T>
T read_one_attribute(const Object& object, std::string_view name) {
  const QuietErrors quiet;
  const Where w{object.file_name(), object.path(), "read attribute '" + std::string(name) + "'"};
  const Hid attr = open_attribute(object, name, w);
  Array<T> a = read_source<T>(Source{attr.get(), true, w}, std::nullopt);
  if (a.data.size() != 1) {
    fail(w, "it holds " + std::to_string(a.data.size()) + " values; expected one");
  }
  return std::move(a.data.front());
}

// ---- Writing ----------------------------------------------------------------------------------

/// Replaces attribute `name` of `object` with `n` values of `buf`.
void write_attribute_raw(const Object& object, std::string_view name, hid_t file_type, hid_t mem_type, const Dims* dims,
                         const void* buf) {
  const std::string n(name);
  const Where w{object.file_name(), object.path(), "write attribute '" + n + "'"};
  if (n.empty()) {
    bad_argument(w.file, w.object, "write attribute: the name is empty");
  }
  if (check_tri(H5Aexists(object.id(), n.c_str()), w)) {
    check(H5Adelete(object.id(), n.c_str()), w);
  }
  Hid space;
  if (dims == nullptr) {
    space = checked(H5Screate(H5S_SCALAR), w);
  } else {
    const auto h = to_hsize(*dims);
    space = checked(H5Screate_simple(static_cast<int>(h.size()), h.data(), nullptr), w);
  }
  const Hid attr = checked(H5Acreate2(object.id(), n.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT), w);
  if (dims == nullptr || product(*dims) > 0) {
    check(H5Awrite(attr.get(), mem_type, buf), w);
  }
}

void write_units(const Object& object, std::string_view units) {
  if (!units.empty()) {
    write_attribute(object, "units", units);
  }
}

/// Opens a dataset handle for an object path computed by the caller.
struct DatasetHandle {
  Hid hid;
  std::string path;
};

/// Creates `name` under `parent` and writes `n` elements of `buf`; removes the dataset again if
/// the write fails.
DatasetHandle create_and_write(const Container& parent, std::string_view name, hid_t file_type, hid_t mem_type,
                               const void* buf, std::size_t n, const Dims& dims_in, const char* what) {
  const std::string nm = checked_name(parent, name, what);
  const std::string path = join_path(parent.path(), nm);
  const Where w{parent.file_name(), path, what};
  const Dims dims = dims_in.empty() ? Dims{n} : dims_in;
  if (product(dims) != n) {
    bad_argument(w.file, w.object,
                 std::string(what) + ": shape " + shape_text(dims) + " holds " + std::to_string(product(dims)) +
                     " elements but " + std::to_string(n) + " were given");
  }
  ensure_parents(parent, nm, w);
  const auto h = to_hsize(dims);
  const Hid space = checked(H5Screate_simple(static_cast<int>(h.size()), h.data(), nullptr), w);
  const Hid dcpl = creation_plist(H5P_DATASET_CREATE, w);
  Hid ds =
      checked(H5Dcreate2(parent.id(), nm.c_str(), file_type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT), w);
  if (n > 0 && H5Dwrite(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0) {
    std::string detail = take_hdf5_detail();
    ds.reset();
    H5Ldelete(parent.id(), nm.c_str(), H5P_DEFAULT);
    H5Eclear2(H5E_DEFAULT);
    fail(w, std::move(detail));
  }
  return {std::move(ds), path};
}

}  // namespace

// ---- Hdf5Error, Hid, Object -------------------------------------------------------------------

Hdf5Error::Hdf5Error(std::string file, std::string object, std::string operation, std::string detail)
    : std::runtime_error(file + ": " + object + ": cannot " + operation + ": " + detail),
      file_(std::move(file)),
      object_(std::move(object)),
      operation_(std::move(operation)),
      detail_(std::move(detail)) {}

bool is_read_error(const Hdf5Error& e) {
  const std::string& op = e.operation();
  for (const char* read : {"open file read-only", "open group", "open dataset", "open member", "read", "look up", "list",
                           "compare"}) {
    if (op.starts_with(read)) return true;
  }
  return false;
}

Hid::Hid(Hid&& other) noexcept : id_(std::exchange(other.id_, H5I_INVALID_HID)) {}

Hid& Hid::operator=(Hid&& other) noexcept {
  if (this != &other) {
    reset();
    id_ = std::exchange(other.id_, H5I_INVALID_HID);
  }
  return *this;
}

hid_t Hid::release() noexcept { return std::exchange(id_, H5I_INVALID_HID); }

void Hid::reset() noexcept {
  if (valid()) {
    const QuietErrors quiet;
    (void)close();
    H5Eclear2(H5E_DEFAULT);
  }
}

namespace {
/// Set when a file failed to close (its last writes failed: disk full, file too large): the
/// library still holds the half-closed file, and closing it again at shutdown crashes HDF5.
std::atomic<bool> g_file_close_failed{false};
}  // namespace

void take_over_library_shutdown() noexcept {
  (void)H5dont_atexit();
  // HDF5 keeps freed blocks on free lists of its own, unbounded by default, so a long merge's
  // memory would grow with what it has copied; 4 MiB per kind of list keeps it flat.
  (void)H5set_free_list_limits(4 << 20, 1 << 20, 4 << 20, 1 << 20, 4 << 20, 1 << 20);
}

void shut_down_library() noexcept {
  if (g_file_close_failed.load()) return;  // leave the broken file to the OS (see above)
  const QuietErrors quiet;
  (void)H5close();
}

herr_t Hid::close() noexcept {
  if (!valid()) {
    return 0;
  }
  const hid_t id = release();
  if (H5Iis_valid(id) <= 0) {
    return 0;  // already closed (e.g. the library was shut down first)
  }
  switch (H5Iget_type(id)) {
    case H5I_FILE: {
      const herr_t r = H5Fclose(id);
      if (r < 0) g_file_close_failed.store(true);
      return r;
    }
    case H5I_GROUP:
      return H5Gclose(id);
    case H5I_DATASET:
      return H5Dclose(id);
    case H5I_DATASPACE:
      return H5Sclose(id);
    case H5I_DATATYPE:
      return H5Tclose(id);
    case H5I_ATTR:
      return H5Aclose(id);
    case H5I_GENPROP_LST:
      return H5Pclose(id);
    default:
      return H5Idec_ref(id) < 0 ? -1 : 0;
  }
}

Object::Object(Hid hid, std::string file, std::string path) noexcept
    : hid_(std::move(hid)), file_(std::move(file)), path_(std::move(path)) {}

// ---- File -------------------------------------------------------------------------------------

namespace {

/// Refuses to replace a file another open handle holds locked (a campaign still writing it, a
/// reader): HDF5 truncates a file it creates before it tries the lock, so its own refusal comes
/// after the damage. The probe takes the lock HDF5 takes (flock, exclusive), from its own open
/// file description, and releases it at once; a file system without locks is let through, as
/// HDF5 lets it (file_access_plist). The window between the probe and HDF5's own lock remains.
void refuse_if_in_use(const Where& w) {
  const int fd = ::open(w.file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return;  // HDF5 reports what is wrong with it
  const int locked = ::flock(fd, LOCK_EX | LOCK_NB);
  const int err = errno;
  if (locked == 0) ::flock(fd, LOCK_UN);
  ::close(fd);
  if (locked != 0 && err == EWOULDBLOCK) {
    fail(w, "the file is open in another process (a campaign still writing it, or a reader): not replaced");
  }
}

}  // namespace

File File::create(const std::filesystem::path& path, Overwrite overwrite) {
  const QuietErrors quiet;
  const Where w{path.string(), "/", "create file"};
  std::error_code ec;
  const bool exists = std::filesystem::exists(path, ec);
  if (overwrite == Overwrite::no && exists) {
    fail(w, "the file exists (pass Overwrite::yes to replace it)");
  }
  if (exists) refuse_if_in_use(w);
  Hid fcpl = creation_plist(H5P_FILE_CREATE, w);  // the root group's timestamps
  const Hid fapl = file_access_plist(w);
  const unsigned flags = overwrite == Overwrite::yes ? H5F_ACC_TRUNC : H5F_ACC_EXCL;
  Hid id = checked(H5Fcreate(w.file.c_str(), flags, fcpl.get(), fapl.get()), w);
  return File(std::move(id), w.file, false);
}

File File::create_in_memory(const std::string& name) {
  const QuietErrors quiet;
  const Where w{name, "/", "create in-memory file"};
  Hid fcpl = creation_plist(H5P_FILE_CREATE, w);
  const Hid fapl = file_access_plist(w);
  check(H5Pset_fapl_core(fapl.get(), std::size_t{1} << 22, 0), w);  // grows in 4 MiB steps, never written
  Hid id = checked(H5Fcreate(w.file.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()), w);
  return File(std::move(id), w.file, false);
}

bool is_hdf5_file(const std::filesystem::path& path) {
  const QuietErrors quiet;
  const htri_t r = H5Fis_hdf5(path.string().c_str());
  if (r < 0) H5Eclear2(H5E_DEFAULT);
  return r > 0;
}

File File::open_read_only(const std::filesystem::path& path) {
  const QuietErrors quiet;
  const Where w{path.string(), "/", "open file read-only"};
  probe_if_enabled(path);
  const Hid fapl = file_access_plist(w);
  Hid id = checked(H5Fopen(w.file.c_str(), H5F_ACC_RDONLY, fapl.get()), w);
  return File(std::move(id), w.file, true);
}

File File::open_read_write(const std::filesystem::path& path) {
  const QuietErrors quiet;
  const Where w{path.string(), "/", "open file read-write"};
  probe_if_enabled(path);
  const Hid fapl = file_access_plist(w);
  Hid id = checked(H5Fopen(w.file.c_str(), H5F_ACC_RDWR, fapl.get()), w);
  return File(std::move(id), w.file, false);
}

void File::flush() {
  const QuietErrors quiet;
  check(H5Fflush(id(), H5F_SCOPE_GLOBAL), Where{file_name(), "/", "flush file"});
}

void File::close() {
  const QuietErrors quiet;
  if (hid_.close() < 0) {
    fail(Where{file_name(), "/", "close file"});
  }
}

bool File::exists(std::string_view path) const { return io::exists(*this, path); }

// ---- Group, Dataset ---------------------------------------------------------------------------

Group Group::create(const Container& parent, std::string_view path) {
  const QuietErrors quiet;
  const std::string name = checked_name(parent, path, "create group");
  const Where w{parent.file_name(), join_path(parent.path(), name), "create group"};
  ensure_parents(parent, name, w);
  const Hid gcpl = creation_plist(H5P_GROUP_CREATE, w);
  Hid id = checked(H5Gcreate2(parent.id(), name.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), w);
  return Group(std::move(id), w.file, w.object);
}

Group Group::open(const Container& parent, std::string_view path) {
  const QuietErrors quiet;
  const std::string name(path.empty() ? std::string_view(".") : path);
  const Where w{parent.file_name(), join_path(parent.path(), name), "open group"};
  Hid id = checked(H5Gopen2(parent.id(), name.c_str(), H5P_DEFAULT), w);
  return Group(std::move(id), w.file, w.object);
}

Group Group::require(const Container& parent, std::string_view path) {
  return io::exists(parent, path) ? open(parent, path) : create(parent, path);
}

Dataset Dataset::open(const Container& parent, std::string_view path) {
  const QuietErrors quiet;
  const std::string name = checked_name(parent, path, "open dataset");
  const Where w{parent.file_name(), join_path(parent.path(), name), "open dataset"};
  Hid id = checked(H5Dopen2(parent.id(), name.c_str(), H5P_DEFAULT), w);
  return Dataset(std::move(id), w.file, w.object);
}

Dims Dataset::dims() const {
  const QuietErrors quiet;
  const Where w{file_name(), path(), "read dataset shape"};
  const Hid space = checked(H5Dget_space(id()), w);
  return extent(space.get(), w);
}

std::size_t Dataset::element_count() const { return product(dims()); }

ElementKind Dataset::element_kind() const {
  const QuietErrors quiet;
  const Hid type = checked(H5Dget_type(id()), Where{file_name(), path(), "read dataset type"});
  switch (H5Tget_class(type.get())) {
    case H5T_FLOAT: return ElementKind::floating;
    case H5T_INTEGER:
      return H5Tget_sign(type.get()) == H5T_SGN_NONE ? ElementKind::unsigned_integer : ElementKind::signed_integer;
    case H5T_STRING: return ElementKind::string;
    default: return ElementKind::other;
  }
}

// ---- Whole datasets ---------------------------------------------------------------------------

namespace {
template <class T>
Dataset write_numeric(const Container& parent, std::string_view name, std::span<const T> data, const Dims& dims,
                      std::string_view units) {
  const QuietErrors quiet;
  DatasetHandle h = create_and_write(parent, name, Traits<T>::file(), Traits<T>::mem(), data.data(), data.size(), dims,
                                     "write dataset");
  Dataset ds = Dataset::open(parent, h.path);
  write_units(ds, units);
  return ds;
}
}  // namespace

namespace {
template <class T>
void overwrite_numeric(const Dataset& ds, std::span<const T> data) {
  const QuietErrors quiet;
  const Where w{ds.file_name(), ds.path(), "overwrite dataset"};
  const Hid type = checked(H5Dget_type(ds.id()), w);
  if (!matches_exactly<T>(type.get())) {
    fail(w, "stored as " + describe_type(type.get()) + ", written as " + type_name<T>());
  }
  if (ds.element_count() != data.size()) {
    fail(w, "holds " + std::to_string(ds.element_count()) + " elements but " + std::to_string(data.size()) +
                " were given");
  }
  if (!data.empty()) check(H5Dwrite(ds.id(), Traits<T>::mem(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), w);
}
}  // namespace

void overwrite_dataset(const Dataset& dataset, std::span<const double> data) { overwrite_numeric(dataset, data); }
void overwrite_dataset(const Dataset& dataset, std::span<const std::int64_t> data) {
  overwrite_numeric(dataset, data);
}

void remove(const Container& parent, std::string_view path) {
  const QuietErrors quiet;
  const std::string p(path);
  const Where w{parent.file_name(), p.starts_with('/') ? p : join_path(parent.path(), p), "remove link"};
  check(H5Ldelete(parent.id(), p.c_str(), H5P_DEFAULT), w);
}

Dataset write_dataset(const Container& parent, std::string_view name, std::span<const double> data, const Dims& dims,
                      std::string_view units) {
  return write_numeric(parent, name, data, dims, units);
}
Dataset write_dataset(const Container& parent, std::string_view name, std::span<const float> data, const Dims& dims,
                      std::string_view units) {
  return write_numeric(parent, name, data, dims, units);
}
Dataset write_dataset(const Container& parent, std::string_view name, std::span<const std::int64_t> data,
                      const Dims& dims, std::string_view units) {
  return write_numeric(parent, name, data, dims, units);
}
Dataset write_dataset(const Container& parent, std::string_view name, std::span<const std::uint64_t> data,
                      const Dims& dims, std::string_view units) {
  return write_numeric(parent, name, data, dims, units);
}
Dataset write_dataset(const Container& parent, std::string_view name, std::span<const std::int32_t> data,
                      const Dims& dims, std::string_view units) {
  return write_numeric(parent, name, data, dims, units);
}
Dataset write_dataset(const Container& parent, std::string_view name, std::span<const std::uint8_t> data,
                      const Dims& dims, std::string_view units) {
  return write_numeric(parent, name, data, dims, units);
}

Dataset write_dataset(const Container& parent, std::string_view name, std::span<const std::string> data,
                      const Dims& dims, std::string_view units, StringStorage storage) {
  const QuietErrors quiet;
  const Where w{parent.file_name(), join_path(parent.path(), name), "write string dataset"};
  const std::vector<const char*> ptrs = c_strings(data, w);
  DatasetHandle h;
  if (storage == StringStorage::variable) {
    const Hid type = vlen_string_type(w);
    h = create_and_write(parent, name, type.get(), type.get(), ptrs.data(), data.size(), dims, "write string dataset");
  } else {
    std::size_t width = 1;  // HDF5 has no zero-size strings
    for (const auto& s : data) {
      width = std::max(width, s.size());
    }
    const Hid type = checked(H5Tcopy(H5T_C_S1), w);
    check(H5Tset_size(type.get(), width), w);
    check(H5Tset_strpad(type.get(), H5T_STR_NULLPAD), w);
    check(H5Tset_cset(type.get(), H5T_CSET_UTF8), w);
    std::vector<char> buf(data.size() * width, '\0');
    for (std::size_t i = 0; i < data.size(); ++i) {
      std::memcpy(buf.data() + i * width, data[i].data(), data[i].size());
    }
    h = create_and_write(parent, name, type.get(), type.get(), buf.data(), data.size(), dims, "write string dataset");
  }
  Dataset ds = Dataset::open(parent, h.path);
  write_units(ds, units);
  return ds;
}

template <Element T>
Array<T> read_dataset(const Dataset& dataset) {
  const QuietErrors quiet;
  return read_source<T>(Source{dataset.id(), false, Where{dataset.file_name(), dataset.path(), "read dataset"}},
                        std::nullopt);
}

template <Element T>
Array<T> read_dataset(const Container& parent, std::string_view path) {
  return read_dataset<T>(Dataset::open(parent, path));
}

template <Element T>
Array<T> read_rows(const Dataset& dataset, std::size_t first_row, std::size_t n_rows) {
  const QuietErrors quiet;
  return read_source<T>(Source{dataset.id(), false, Where{dataset.file_name(), dataset.path(), "read rows"}},
                        RowRange{first_row, n_rows});
}

#define NAVMC_IO_INSTANTIATE_READ(T)                                     \
  template Array<T> read_dataset<T>(const Dataset&);                     \
  template Array<T> read_dataset<T>(const Container&, std::string_view); \
  template Array<T> read_rows<T>(const Dataset&, std::size_t, std::size_t);
NAVMC_IO_INSTANTIATE_READ(double)
NAVMC_IO_INSTANTIATE_READ(float)
NAVMC_IO_INSTANTIATE_READ(std::int64_t)
NAVMC_IO_INSTANTIATE_READ(std::uint64_t)
NAVMC_IO_INSTANTIATE_READ(std::int32_t)
NAVMC_IO_INSTANTIATE_READ(std::uint8_t)
NAVMC_IO_INSTANTIATE_READ(std::string)
#undef NAVMC_IO_INSTANTIATE_READ

// ---- Attributes -------------------------------------------------------------------------------

void write_attribute(const Object& object, std::string_view name, std::string_view value) {
  const QuietErrors quiet;
  const std::string v(value);
  const Where w{object.file_name(), object.path(), "write attribute '" + std::string(name) + "'"};
  if (v.find('\0') != std::string::npos) {
    bad_argument(w.file, w.object, w.operation + ": the value contains a NUL byte");
  }
  const Hid type = vlen_string_type(w);
  const char* p = v.c_str();
  write_attribute_raw(object, name, type.get(), type.get(), nullptr, &p);
}

void write_attribute(const Object& object, std::string_view name, double value) {
  const QuietErrors quiet;
  write_attribute_raw(object, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, nullptr, &value);
}

void write_attribute(const Object& object, std::string_view name, std::int64_t value) {
  const QuietErrors quiet;
  write_attribute_raw(object, name, H5T_STD_I64LE, H5T_NATIVE_INT64, nullptr, &value);
}

void write_attribute(const Object& object, std::string_view name, std::uint64_t value) {
  const QuietErrors quiet;
  write_attribute_raw(object, name, H5T_STD_U64LE, H5T_NATIVE_UINT64, nullptr, &value);
}

void write_attribute(const Object& object, std::string_view name, std::span<const double> values) {
  const QuietErrors quiet;
  const Dims dims{values.size()};
  write_attribute_raw(object, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &dims, values.data());
}

bool has_attribute(const Object& object, std::string_view name) {
  const QuietErrors quiet;
  const std::string n(name);
  return check_tri(H5Aexists(object.id(), n.c_str()),
                   Where{object.file_name(), object.path(), "look up attribute '" + n + "'"});
}

std::string read_attribute_string(const Object& object, std::string_view name) {
  return read_one_attribute<std::string>(object, name);
}
double read_attribute_double(const Object& object, std::string_view name) {
  return read_one_attribute<double>(object, name);
}
std::int64_t read_attribute_int64(const Object& object, std::string_view name) {
  return read_one_attribute<std::int64_t>(object, name);
}
std::uint64_t read_attribute_uint64(const Object& object, std::string_view name) {
  return read_one_attribute<std::uint64_t>(object, name);
}

std::vector<double> read_attribute_doubles(const Object& object, std::string_view name) {
  const QuietErrors quiet;
  const Where w{object.file_name(), object.path(), "read attribute '" + std::string(name) + "'"};
  const Hid attr = open_attribute(object, name, w);
  return read_source<double>(Source{attr.get(), true, w}, std::nullopt).data;
}

namespace {
extern "C" herr_t collect_attribute_name(hid_t, const char* name, const H5A_info_t*, void* out) {
  try {
    static_cast<std::vector<std::string>*>(out)->emplace_back(name);
    return 0;
  } catch (...) {
    return -1;
  }
}
extern "C" herr_t collect_link_name(hid_t, const char* name, const H5L_info_t*, void* out) {
  try {
    static_cast<std::vector<std::string>*>(out)->emplace_back(name);
    return 0;
  } catch (...) {
    return -1;
  }
}
}  // namespace

std::vector<std::string> attribute_names(const Object& object) {
  const QuietErrors quiet;
  std::vector<std::string> names;
  check(H5Aiterate2(object.id(), H5_INDEX_NAME, H5_ITER_INC, nullptr, collect_attribute_name, &names),
        Where{object.file_name(), object.path(), "list attributes"});
  return names;
}

// ---- Navigation -------------------------------------------------------------------------------

bool exists(const Container& parent, std::string_view path) {
  const QuietErrors quiet;
  const Where w{parent.file_name(), join_path(parent.path(), path), "look up"};
  const auto parts = split_path(path);
  std::string prefix = (!path.empty() && path.front() == '/') ? "/" : "";
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (!prefix.empty() && prefix.back() != '/') {
      prefix += '/';
    }
    prefix += parts[i];
    if (!check_tri(H5Lexists(parent.id(), prefix.c_str(), H5P_DEFAULT), w)) {
      return false;
    }
    if (!check_tri(H5Oexists_by_name(parent.id(), prefix.c_str(), H5P_DEFAULT), w)) {
      return false;  // a dangling soft or external link
    }
    if (i + 1 < parts.size()) {  // the next component needs a group to live in
      const Hid obj = checked(H5Oopen(parent.id(), prefix.c_str(), H5P_DEFAULT), w);
      if (H5Iget_type(obj.get()) != H5I_GROUP) {
        return false;
      }
    }
  }
  return true;
}

std::vector<std::string> child_names(const Container& parent) {
  const QuietErrors quiet;
  std::vector<std::string> names;
  check(H5Literate(parent.id(), H5_INDEX_NAME, H5_ITER_INC, nullptr, collect_link_name, &names),
        Where{parent.file_name(), parent.path(), "list members"});
  return names;
}

namespace {

/// The file address of an open object (its identity: hard links share it).
haddr_t object_address(hid_t obj, const Where& w) {
  H5O_info_t info;
  check(H5Oget_info2(obj, &info, H5O_INFO_BASIC), w);
  return info.addr;
}

/// dataset_paths() below `g`, whose ancestors (and itself) are at `ancestors`: a group linked
/// into itself or one of its ancestors is a cycle, refused (it would recurse forever).
void collect_dataset_paths(const Group& g, std::vector<haddr_t>& ancestors, std::vector<std::string>& out) {
  constexpr std::size_t kMaxDepth = 64;
  for (const std::string& name : child_names(g)) {
    const QuietErrors quiet;
    const std::string path = join_path(g.path(), name);
    const Where w{g.file_name(), path, "open member"};
    const Hid obj = checked(H5Oopen(g.id(), name.c_str(), H5P_DEFAULT), w);
    if (H5Iget_type(obj.get()) == H5I_GROUP) {
      const haddr_t addr = object_address(obj.get(), w);
      if (std::find(ancestors.begin(), ancestors.end(), addr) != ancestors.end()) {
        fail(w, "the group is linked into itself (a cycle of links): the file is damaged");
      }
      if (ancestors.size() >= kMaxDepth) fail(w, "groups nested deeper than 64 levels: the file is damaged");
      ancestors.push_back(addr);
      collect_dataset_paths(Group::open(g, name), ancestors, out);
      ancestors.pop_back();
    } else if (H5Iget_type(obj.get()) == H5I_DATASET) {
      out.push_back(path);
    }
  }
}

}  // namespace

std::vector<std::string> dataset_paths(const Container& parent, std::string_view group) {
  const Group g = Group::open(parent, group);
  std::vector<haddr_t> ancestors{object_address(g.id(), Where{g.file_name(), g.path(), "list members"})};
  std::vector<std::string> out;
  collect_dataset_paths(g, ancestors, out);
  return out;
}

namespace {

template <Element T>
bool same_rows(const Dataset& a, std::size_t fa, const Dataset& b, std::size_t fb, std::size_t n) {
  const Array<T> x = read_rows<T>(a, fa, n);
  const Array<T> y = read_rows<T>(b, fb, n);
  if (x.dims != y.dims) return false;
  if constexpr (std::same_as<T, std::string>) {
    return x.data == y.data;
  } else {
    return std::memcmp(x.data.data(), y.data.data(), x.data.size() * sizeof(T)) == 0;
  }
}

}  // namespace

bool rows_identical(const Dataset& a, std::size_t first_a, const Dataset& b, std::size_t first_b,
                    std::size_t n_rows) {
  const QuietErrors quiet;
  const Hid ta = checked(H5Dget_type(a.id()), Where{a.file_name(), a.path(), "compare rows"});
  const Hid tb = checked(H5Dget_type(b.id()), Where{b.file_name(), b.path(), "compare rows"});
  const H5T_class_t cls = H5Tget_class(ta.get());
  if (cls != H5Tget_class(tb.get())) return false;
  if (cls == H5T_STRING) return same_rows<std::string>(a, first_a, b, first_b, n_rows);
  if (H5Tequal(ta.get(), tb.get()) <= 0) return false;
  if (matches_exactly<double>(ta.get())) return same_rows<double>(a, first_a, b, first_b, n_rows);
  if (matches_exactly<float>(ta.get())) return same_rows<float>(a, first_a, b, first_b, n_rows);
  if (matches_exactly<std::int64_t>(ta.get())) return same_rows<std::int64_t>(a, first_a, b, first_b, n_rows);
  if (matches_exactly<std::uint64_t>(ta.get())) return same_rows<std::uint64_t>(a, first_a, b, first_b, n_rows);
  if (matches_exactly<std::int32_t>(ta.get())) return same_rows<std::int32_t>(a, first_a, b, first_b, n_rows);
  if (matches_exactly<std::uint8_t>(ta.get())) return same_rows<std::uint8_t>(a, first_a, b, first_b, n_rows);
  fail(Where{a.file_name(), a.path(), "compare rows"}, "unsupported element type " + describe_type(ta.get()));
}

bool datasets_identical(const Dataset& a, const Dataset& b) {
  const Dims da = a.dims(), db = b.dims();
  if (da != db) return false;
  if (da.empty()) fail(Where{a.file_name(), a.path(), "compare datasets"}, "scalar datasets are not compared");
  return rows_identical(a, 0, b, 0, da[0]);
}

// ---- AppendableDataset ------------------------------------------------------------------------

void AppendableConfig::validate() const {
  if (deflate_level < 0 || deflate_level > 9) {
    throw std::invalid_argument("AppendableConfig.deflate_level = " + std::to_string(deflate_level) +
                                ": must be in [0, 9] (0 stores uncompressed)");
  }
  constexpr std::size_t kMaxRows = std::numeric_limits<std::uint32_t>::max();
  if (chunk_rows > kMaxRows) {
    throw std::invalid_argument("AppendableConfig.chunk_rows = " + std::to_string(chunk_rows) +
                                ": must be at most 2^32 - 1 (HDF5 chunk dimension limit)");
  }
}

namespace {

/// Chunk shape {rows, row_shape...} of about kTargetChunkBytes, never above kMaxChunkBytes when
/// an inner dimension can be split (a long time axis in a (runs, time, k) series).
std::vector<hsize_t> chunk_shape(const Dims& row_shape, std::size_t element_bytes, std::size_t chunk_rows,
                                 const Where& w) {
  const std::size_t row_bytes = product(row_shape) * element_bytes;
  std::vector<hsize_t> chunk;
  chunk.push_back(chunk_rows != 0 ? chunk_rows
                                  : std::max<std::size_t>(1, AppendableConfig::kTargetChunkBytes / row_bytes));
  chunk.insert(chunk.end(), row_shape.begin(), row_shape.end());
  if (!row_shape.empty()) {
    const std::size_t inner_bytes = row_bytes / row_shape[0];  // one step of the second dimension
    const std::size_t rows = chunk[0];
    if (rows * row_bytes > AppendableConfig::kMaxChunkBytes) {
      chunk[1] = std::clamp<std::size_t>(AppendableConfig::kMaxChunkBytes / (rows * inner_bytes), 1, row_shape[0]);
    }
  }
  std::size_t bytes = element_bytes;
  for (const hsize_t c : chunk) {
    bytes *= c;
  }
  if (bytes >= (std::size_t{1} << 32)) {
    bad_argument(w.file, w.object,
                 "create appendable dataset: a chunk of " + std::to_string(bytes) +
                     " bytes exceeds HDF5's 4 GiB limit; lower chunk_rows");
  }
  return chunk;
}

template <class T>
constexpr std::size_t element_bytes() {
  if constexpr (std::same_as<T, std::string>) {
    return sizeof(hvl_t);  // what a variable-length element occupies in a chunk
  } else {
    return sizeof(T);
  }
}

}  // namespace

template <Element T>
AppendableDataset<T>::AppendableDataset(Dataset&& dataset, Dims row_shape, std::size_t rows)
    : Dataset(std::move(dataset)), row_shape_(std::move(row_shape)), row_elements_(product(row_shape_)), rows_(rows) {}

template <Element T>
AppendableDataset<T> AppendableDataset<T>::create(const Container& parent, std::string_view name, const Dims& row_shape,
                                                  const AppendableConfig& config) {
  const QuietErrors quiet;
  config.validate();
  const std::string nm = checked_name(parent, name, "create appendable dataset");
  const Where w{parent.file_name(), join_path(parent.path(), nm), "create appendable dataset"};
  if (std::find(row_shape.begin(), row_shape.end(), std::size_t{0}) != row_shape.end()) {
    bad_argument(w.file, w.object,
                 "create appendable dataset: row shape " + shape_text(row_shape) + " has a zero dimension");
  }
  std::vector<hsize_t> dims{0};
  std::vector<hsize_t> max_dims{H5S_UNLIMITED};
  for (const std::size_t d : row_shape) {
    dims.push_back(d);
    max_dims.push_back(d);
  }
  const auto chunk = chunk_shape(row_shape, element_bytes<T>(), config.chunk_rows, w);
  const int rank = static_cast<int>(dims.size());

  ensure_parents(parent, nm, w);
  const Hid space = checked(H5Screate_simple(rank, dims.data(), max_dims.data()), w);
  const Hid dcpl = creation_plist(H5P_DATASET_CREATE, w);
  check(H5Pset_chunk(dcpl.get(), rank, chunk.data()), w);
  constexpr bool kCompressible = !std::same_as<T, std::string>;  // deflate would see only heap ids
  if (kCompressible && config.deflate_level > 0) {
    if (!check_tri(H5Zfilter_avail(H5Z_FILTER_DEFLATE), w)) {
      fail(w, "this HDF5 library has no deflate filter");
    }
    if (config.shuffle) {
      check(H5Pset_shuffle(dcpl.get()), w);
    }
    check(H5Pset_deflate(dcpl.get(), static_cast<unsigned>(config.deflate_level)), w);
  }
  Hid owned_type;
  hid_t file_type;
  if constexpr (std::same_as<T, std::string>) {
    owned_type = vlen_string_type(w);
    file_type = owned_type.get();
  } else {
    file_type = Traits<T>::file();
  }
  // Rows are only appended: the cache needs the chunk being filled, not HDF5's default 1 MiB
  // per dataset, which would keep whole columns of a long campaign in memory (a results file
  // has hundreds of datasets).
  const Hid dapl = checked(H5Pcreate(H5P_DATASET_ACCESS), w);
  std::size_t chunk_bytes = element_bytes<T>();
  for (hsize_t c : chunk) chunk_bytes *= static_cast<std::size_t>(c);
  check(H5Pset_chunk_cache(dapl.get(), 101, std::max<std::size_t>(2 * chunk_bytes, 64 * 1024), 1.0), w);
  Hid id =
      checked(H5Dcreate2(parent.id(), nm.c_str(), file_type, space.get(), H5P_DEFAULT, dcpl.get(), dapl.get()), w);
  AppendableDataset out(Dataset(std::move(id), w.file, w.object), row_shape, 0);
  write_units(out, config.units);
  return out;
}

template <Element T>
AppendableDataset<T> AppendableDataset<T>::open(const Container& parent, std::string_view path) {
  const QuietErrors quiet;
  Dataset ds = Dataset::open(parent, path);
  const Where w{ds.file_name(), ds.path(), "open appendable dataset"};
  const Hid type = checked(H5Dget_type(ds.id()), w);
  if (!matches_exactly<T>(type.get())) {
    fail(w, "stored as " + describe_type(type.get()) + ", not as the " +
                (std::same_as<T, std::string> ? std::string("variable-length string") : type_name<T>()) +
                " rows being appended");
  }
  const Hid dcpl = checked(H5Dget_create_plist(ds.id()), w);
  if (H5Pget_layout(dcpl.get()) != H5D_CHUNKED) {
    fail(w, "the dataset is not chunked, so it cannot grow");
  }
  const Hid space = checked(H5Dget_space(ds.id()), w);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 1) {
    fail(w, "a scalar dataset has no rows");
  }
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank)), max_dims(static_cast<std::size_t>(rank));
  check(H5Sget_simple_extent_dims(space.get(), dims.data(), max_dims.data()), w);
  if (max_dims[0] != H5S_UNLIMITED) {
    fail(w, "the first dimension is not unlimited");
  }
  Dims row_shape(dims.begin() + 1, dims.end());
  return AppendableDataset(std::move(ds), std::move(row_shape), dims[0]);
}

template <Element T>
void AppendableDataset<T>::set_rows(std::size_t n_rows, const char* operation) {
  std::vector<hsize_t> dims{n_rows};
  dims.insert(dims.end(), row_shape_.begin(), row_shape_.end());
  check(H5Dset_extent(id(), dims.data()), Where{file_name(), path(), operation});
  rows_ = n_rows;
}

template <Element T>
void AppendableDataset<T>::resize(std::size_t n_rows) {
  const QuietErrors quiet;
  set_rows(n_rows, "resize appendable dataset");
}

template <Element T>
void AppendableDataset<T>::append(const T* rows, std::size_t n_rows) {
  const QuietErrors quiet;
  const Where w{file_name(), path(), "append " + std::to_string(n_rows) + " rows"};
  if (n_rows == 0) {
    return;
  }
  if (rows == nullptr) {
    bad_argument(w.file, w.object, w.operation + ": the row pointer is null");
  }
  if (n_rows > (std::numeric_limits<std::size_t>::max() - rows_) / row_elements_) {
    bad_argument(w.file, w.object, w.operation + ": the row count overflows");
  }
  const std::size_t n = n_rows * row_elements_;

  Hid owned_type;
  hid_t mem_type;
  std::vector<const char*> ptrs;
  const void* buf = rows;
  if constexpr (std::same_as<T, std::string>) {
    ptrs = c_strings(std::span<const std::string>(rows, n), w);
    owned_type = vlen_string_type(w);
    mem_type = owned_type.get();
    buf = ptrs.data();
  } else {
    mem_type = Traits<T>::mem();
  }

  const std::size_t old_rows = rows_;
  set_rows(old_rows + n_rows, "append rows (extend)");
  const auto write = [&]() -> bool {
    const Hid fspace(H5Dget_space(id()));
    if (!fspace) {
      return false;
    }
    std::vector<hsize_t> start(row_shape_.size() + 1, 0);
    start[0] = old_rows;
    std::vector<hsize_t> count{n_rows};
    count.insert(count.end(), row_shape_.begin(), row_shape_.end());
    if (H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr) < 0) {
      return false;
    }
    const hsize_t flat = n;
    const Hid mspace(H5Screate_simple(1, &flat, nullptr));
    return mspace && H5Dwrite(id(), mem_type, mspace.get(), fspace.get(), H5P_DEFAULT, buf) >= 0;
  };
  if (!write()) {
    std::string detail = take_hdf5_detail();
    std::vector<hsize_t> dims{old_rows};  // leave no half-written rows behind
    dims.insert(dims.end(), row_shape_.begin(), row_shape_.end());
    if (H5Dset_extent(id(), dims.data()) >= 0) {
      rows_ = old_rows;
    }
    fail(w, std::move(detail));
  }
}

template <Element T>
void AppendableDataset<T>::append(std::span<const T> rows) {
  if (rows.size() % row_elements_ != 0) {
    bad_argument(
        file_name(), path(),
        "append: " + std::to_string(rows.size()) + " values are not whole rows of " + std::to_string(row_elements_));
  }
  append(rows.data(), rows.size() / row_elements_);
}

template class AppendableDataset<double>;
template class AppendableDataset<float>;
template class AppendableDataset<std::int64_t>;
template class AppendableDataset<std::uint64_t>;
template class AppendableDataset<std::int32_t>;
template class AppendableDataset<std::uint8_t>;
template class AppendableDataset<std::string>;

}  // namespace navmc::io
