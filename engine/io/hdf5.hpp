#pragma once
// A thin RAII layer over the HDF5 C API (libhdf5 1.10, serial): the only code in navmc that
// reads or writes HDF5 files. It is used by `navmc imu allan -o FILE.h5` and by the campaign
// results writer (docs: shared/design/ARCHITECTURE.md, "Results file (HDF5)").
//
// What the files look like, so that h5py, pandas (through h5py) and HDFView read them with no
// navmc code:
//   - numbers are stored little-endian in the standard HDF5 types (f64, f32, i64, u64, i32, u8);
//     flags are u8 (0/1), which h5py reads as numpy uint8;
//   - strings are UTF-8; datasets choose variable- or fixed-length storage (StringStorage), and
//     string attributes are variable-length, which h5py returns as `str`;
//   - a dataset's unit is the string attribute "units" (UDUNITS spelling, "1" for
//     dimensionless); passing no unit writes no attribute;
//   - files use the HDF5 1.8 object format (readable by any HDF5 >= 1.8, dense attribute
//     storage allowed) and record no object timestamps, so the bytes depend only on the data;
//   - files are locked while open, except on file systems without locking (NFS, Lustre), where
//     HDF5 is told to carry on rather than fail.
//
// Errors. Every failing HDF5 call throws Hdf5Error, whose message names the file, the object
// path and the operation, followed by HDF5's own most specific description. Contents that do
// not match what the caller asked for (reading an int64 dataset as double, reopening a
// fixed-size dataset as appendable) also throw Hdf5Error. Caller mistakes that need no file to
// detect (dims that do not multiply to the data size, a bad AppendableConfig, strings with NUL
// bytes) throw std::invalid_argument.
// The library never prints: each call into this layer switches HDF5's automatic error-stack
// printing off for its own duration (H5Eget_auto2/H5Eset_auto2, restored on return), so other
// HDF5 users in the process keep their settings. There is no static initializer and no
// process-wide state of ours.
//
// Threads. Not for concurrent use: the results file has one writer thread by design
// (ARCHITECTURE.md). Debian's libhdf5 is built thread-safe behind one global lock, so calls from
// several threads would be serialized, not parallel; the objects here hold no locks of their
// own, so one File/Group/Dataset must not be used from two threads at once.
//
// Lifetime. Objects hold HDF5 identifiers with unique ownership and close them in their
// destructors, which never throw. Objects opened from a file keep it open: the file is closed
// when its File and every Group/Dataset opened from it are gone (HDF5's "weak" close degree).
//
// Crash safety. File::flush() writes every buffer and cached chunk to disk, so a file flushed
// after each batch of rows can be reopened at that state. Without SWMR, a crash in the middle of
// a write may still leave the file unreadable; the writer should flush at checkpoints it can
// resume from.

#include <hdf5.h>

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace navmc::io {

/// A dataset's shape, outermost dimension first (row-major, as in C and numpy).
using Dims = std::vector<std::size_t>;

/// An HDF5 call that failed, or file contents that do not match the request.
class Hdf5Error : public std::runtime_error {
 public:
  /// @param file       the file's path as given by the caller
  /// @param object     the absolute object path inside the file ("/" for the root)
  /// @param operation  what was being done, e.g. "open dataset", "append rows"
  /// @param detail     the reason (HDF5's innermost error description, or our own)
  Hdf5Error(std::string file, std::string object, std::string operation, std::string detail);

  const std::string& file() const noexcept { return file_; }
  const std::string& object() const noexcept { return object_; }
  const std::string& operation() const noexcept { return operation_; }
  const std::string& detail() const noexcept { return detail_; }

 private:
  std::string file_, object_, operation_, detail_;
};

/// HDF5's description of an error in words a user can act on: the operating system's message
/// where HDF5 dumps its internal state around one ("file write failed: time = …, errno = 27,
/// error message = 'File too large', …" → "writing the file failed: File too large"), a
/// truncated or non-HDF5 file said plainly, and any other dump of internal fields cut off.
std::string plain_hdf5_detail(std::string detail);

/// True if `e` arose reading a file (opening it read-only, reading or listing its objects):
/// the file given to the command is bad input (exit 2), where a failed write is not (exit 1).
bool is_read_error(const Hdf5Error& e);

/// Unique ownership of one HDF5 identifier; the destructor calls the H5?close that matches the
/// identifier's type (file, group, dataset, dataspace, datatype, attribute, property list).
/// Never wrap a library-owned identifier such as H5T_NATIVE_DOUBLE.
class Hid {
 public:
  Hid() noexcept = default;
  explicit Hid(hid_t id) noexcept : id_(id) {}
  Hid(const Hid&) = delete;
  Hid& operator=(const Hid&) = delete;
  Hid(Hid&& other) noexcept;
  Hid& operator=(Hid&& other) noexcept;
  ~Hid() { reset(); }

  hid_t get() const noexcept { return id_; }
  bool valid() const noexcept { return id_ >= 0; }
  explicit operator bool() const noexcept { return valid(); }
  /// Gives up ownership without closing.
  hid_t release() noexcept;
  /// Closes the identifier (errors are swallowed: a destructor must not throw).
  void reset() noexcept;
  /// Closes the identifier and reports failure; returns the H5?close status (< 0 on failure).
  herr_t close() noexcept;

 private:
  hid_t id_ = H5I_INVALID_HID;
};

/// Anything that carries attributes: the file's root, a group or a dataset. Remembers the file
/// name and its own absolute path for error messages.
class Object {
 public:
  Object(const Object&) = delete;
  Object& operator=(const Object&) = delete;
  virtual ~Object() = default;

  /// The raw identifier, for HDF5 calls this layer does not wrap; ownership stays here.
  hid_t id() const noexcept { return hid_.get(); }
  bool valid() const noexcept { return hid_.valid(); }
  /// The file's path as given when it was opened.
  const std::string& file_name() const noexcept { return file_; }
  /// The object's absolute path in the file ("/" for the root).
  const std::string& path() const noexcept { return path_; }

 protected:
  Object() = default;
  Object(Hid hid, std::string file, std::string path) noexcept;
  Object(Object&&) noexcept = default;
  Object& operator=(Object&&) noexcept = default;

  Hid hid_;
  std::string file_;
  std::string path_;
};

/// An object that holds named links to groups and datasets: a File (its root group) or a Group.
class Container : public Object {
 protected:
  Container() = default;
  Container(Hid hid, std::string file, std::string path) noexcept
      : Object(std::move(hid), std::move(file), std::move(path)) {}
  Container(Container&&) noexcept = default;
  Container& operator=(Container&&) noexcept = default;
};

enum class Overwrite : bool { no = false, yes = true };

/// An open HDF5 file. Move-only; closes in the destructor (never throws) or in close() (throws).
class File : public Container {
 public:
  /// Creates a new file. Throws Hdf5Error if it exists and `overwrite` is Overwrite::no;
  /// with Overwrite::yes an existing file is truncated.
  static File create(const std::filesystem::path& path, Overwrite overwrite);
  /// Creates a file that lives in memory only (HDF5's core driver, no backing store): a view
  /// assembled for a reader, gone when closed. `name` is what error messages call it.
  static File create_in_memory(const std::string& name);
  /// Opens an existing file for reading only.
  static File open_read_only(const std::filesystem::path& path);
  /// Opens an existing file for reading and writing (appending, resuming, updating attributes).
  static File open_read_write(const std::filesystem::path& path);

  File() = default;  ///< an empty handle; every call on it throws Hdf5Error
  File(File&&) noexcept = default;
  File& operator=(File&&) noexcept = default;
  ~File() override = default;

  /// Writes every buffer of the whole file to disk (H5Fflush, global scope).
  void flush();
  /// Closes now and reports failure (the destructor swallows it). The file stays open in HDF5
  /// until every Group/Dataset opened from it is closed as well.
  void close();
  bool read_only() const noexcept { return read_only_; }
  /// True if the absolute or root-relative `path` names a group or dataset.
  bool exists(std::string_view path) const;

 private:
  File(Hid hid, std::string file, bool read_only) noexcept
      : Container(std::move(hid), std::move(file), "/"), read_only_(read_only) {}
  bool read_only_ = false;
};

/// A group, opened by path relative to a container or absolute ("/timeseries/radar").
class Group : public Container {
 public:
  /// Creates the group and any missing intermediate groups; throws if `path` already exists.
  static Group create(const Container& parent, std::string_view path);
  /// Opens an existing group; throws Hdf5Error naming the path if it is missing.
  static Group open(const Container& parent, std::string_view path);
  /// Opens the group if it exists, else creates it (and its intermediates).
  static Group require(const Container& parent, std::string_view path);

  Group(Group&&) noexcept = default;
  Group& operator=(Group&&) noexcept = default;
  ~Group() override = default;

 private:
  Group(Hid hid, std::string file, std::string path) noexcept
      : Container(std::move(hid), std::move(file), std::move(path)) {}
};

/// The element types datasets and appendable datasets hold.
template <class T>
concept Element = std::same_as<T, double> || std::same_as<T, float> || std::same_as<T, std::int64_t> ||
    std::same_as<T, std::uint64_t> || std::same_as<T, std::int32_t> || std::same_as<T, std::uint8_t> ||
    std::same_as<T, std::string>;

template <Element T>
class AppendableDataset;

/// The class of a dataset's stored elements, for readers that follow what a file holds:
/// each reads losslessly with read_dataset/read_rows as the type named.
enum class ElementKind {
  floating,          ///< f32 or f64: read as double
  signed_integer,    ///< signed integers: read as std::int64_t
  unsigned_integer,  ///< unsigned integers: read as std::uint64_t
  string,            ///< fixed- or variable-length strings: read as std::string
  other,             ///< anything else (compound, enum, array, ...)
};

/// An open dataset of any type.
class Dataset : public Object {
 public:
  /// Opens an existing dataset; throws Hdf5Error naming the path if it is missing.
  static Dataset open(const Container& parent, std::string_view path);

  Dataset(Dataset&&) noexcept = default;
  Dataset& operator=(Dataset&&) noexcept = default;
  ~Dataset() override = default;

  /// The current shape.
  Dims dims() const;
  /// The shape's number of elements.
  std::size_t element_count() const;
  /// The class of the stored elements.
  ElementKind element_kind() const;

 protected:
  template <Element T>
  friend class AppendableDataset;
  Dataset(Hid hid, std::string file, std::string path) noexcept
      : Object(std::move(hid), std::move(file), std::move(path)) {}
};

/// How a string dataset stores its strings. Both are UTF-8 and read back by read_dataset.
enum class StringStorage {
  variable,  ///< one heap string per element; h5py returns bytes (use .asstr() for str)
  fixed,     ///< every element padded with NULs to the longest string's byte length; h5py: |S<n>
};

// ---- Whole datasets -----------------------------------------------------------------------------
// `name` is relative to `parent` or absolute; missing intermediate groups are created. `dims`
// empty means {data.size()}; otherwise its product must equal data.size() (std::invalid_argument).
// `units` non-empty writes the "units" attribute. The dataset is contiguous and uncompressed; use
// AppendableDataset for large or streamed data. Throws Hdf5Error if `name` exists.

Dataset write_dataset(const Container& parent, std::string_view name, std::span<const double> data,
                      const Dims& dims = {}, std::string_view units = {});
Dataset write_dataset(const Container& parent, std::string_view name, std::span<const float> data,
                      const Dims& dims = {}, std::string_view units = {});
Dataset write_dataset(const Container& parent, std::string_view name, std::span<const std::int64_t> data,
                      const Dims& dims = {}, std::string_view units = {});
Dataset write_dataset(const Container& parent, std::string_view name, std::span<const std::uint64_t> data,
                      const Dims& dims = {}, std::string_view units = {});
Dataset write_dataset(const Container& parent, std::string_view name, std::span<const std::int32_t> data,
                      const Dims& dims = {}, std::string_view units = {});
/// Bool-like flags: store 0 or 1.
Dataset write_dataset(const Container& parent, std::string_view name, std::span<const std::uint8_t> data,
                      const Dims& dims = {}, std::string_view units = {});
/// Strings must not contain NUL bytes (std::invalid_argument): HDF5 strings are C strings.
Dataset write_dataset(const Container& parent, std::string_view name, std::span<const std::string> data,
                      const Dims& dims = {}, std::string_view units = {},
                      StringStorage storage = StringStorage::variable);

/// A dataset read back: elements in row-major order and the shape.
template <Element T>
struct Array {
  std::vector<T> data;
  Dims dims;
};

/// Reads a whole dataset. The stored type must convert to T without loss: the same class
/// (float / integer / string) and a range that fits (e.g. i32 -> int64 is fine, u64 -> int64 or
/// f64 -> float throw Hdf5Error). Fixed- and variable-length strings are both accepted.
template <Element T>
Array<T> read_dataset(const Container& parent, std::string_view path);
template <Element T>
Array<T> read_dataset(const Dataset& dataset);
/// Reads rows [first_row, first_row + n_rows) of the first dimension; dims = {n_rows, rest...}.
template <Element T>
Array<T> read_rows(const Dataset& dataset, std::size_t first_row, std::size_t n_rows);

/// Overwrites every element of an existing numeric dataset in place (same element count, the
/// stored type must hold T exactly: e.g. a checkpoint rewritten at each flush). Throws
/// Hdf5Error on a type or size mismatch.
void overwrite_dataset(const Dataset& dataset, std::span<const double> data);
void overwrite_dataset(const Dataset& dataset, std::span<const std::int64_t> data);

/// Removes the link `path` (relative to `parent` or absolute) to a group or dataset. The space
/// is reused by later writes while the file is open (h5repack reclaims it for good).
void remove(const Container& parent, std::string_view path);

// ---- Attributes ---------------------------------------------------------------------------------
// On a file (its root group), a group or a dataset. Writing replaces an existing attribute of the
// same name, so a status can go from "running" to "complete".

void write_attribute(const Object& object, std::string_view name, std::string_view value);
void write_attribute(const Object& object, std::string_view name, double value);
void write_attribute(const Object& object, std::string_view name, std::int64_t value);
void write_attribute(const Object& object, std::string_view name, std::uint64_t value);
/// A 1-D double array attribute.
void write_attribute(const Object& object, std::string_view name, std::span<const double> values);
/// Other integer types go to the int64 / uint64 overloads (not bool: say what a flag means).
template <std::integral I>
requires(!std::same_as<I, bool> && !std::same_as<I, std::int64_t> &&
         !std::same_as<I, std::uint64_t>) void write_attribute(const Object& object, std::string_view name, I value) {
  if constexpr (std::is_signed_v<I>) {
    write_attribute(object, name, static_cast<std::int64_t>(value));
  } else {
    write_attribute(object, name, static_cast<std::uint64_t>(value));
  }
}
inline void write_attribute(const Object& object, std::string_view name, const char* value) {
  write_attribute(object, name, std::string_view(value));
}

bool has_attribute(const Object& object, std::string_view name);
/// Reads a string attribute (fixed or variable length); throws Hdf5Error if missing or not a
/// single string.
std::string read_attribute_string(const Object& object, std::string_view name);
/// Scalar readers accept a scalar or one-element attribute of a compatible class (float for
/// double; integer that fits for int64/uint64).
double read_attribute_double(const Object& object, std::string_view name);
std::int64_t read_attribute_int64(const Object& object, std::string_view name);
std::uint64_t read_attribute_uint64(const Object& object, std::string_view name);
/// All elements of a float attribute of any shape, row-major.
std::vector<double> read_attribute_doubles(const Object& object, std::string_view name);
/// Attribute names in name order.
std::vector<std::string> attribute_names(const Object& object);

// ---- Navigation ---------------------------------------------------------------------------------

/// True if `path` is a readable HDF5 file (H5Fis_hdf5: the HDF5 signature is where HDF5
/// looks for it); false for any other file, an empty one, or one that cannot be read.
bool is_hdf5_file(const std::filesystem::path& path);

/// A program that ends the HDF5 library itself: take_over_library_shutdown() first thing in
/// main (before any other HDF5 call; the library then registers no exit handler), and
/// shut_down_library() on the way out. The latter closes the library unless a file failed to
/// close (disk full, file too large), where HDF5's own shutdown would crash closing it again
/// ("segmentation fault" or "infinite loop closing library" after the real error): the
/// process then ends with the error it reported and the OS reclaims the rest.
void take_over_library_shutdown() noexcept;
void shut_down_library() noexcept;

/// True if `path` (relative to `parent` or absolute) names a group or dataset. A missing
/// intermediate group is not an error, and "/" always exists.
bool exists(const Container& parent, std::string_view path);
/// Names of the direct children (groups and datasets) of `parent`, in name order.
std::vector<std::string> child_names(const Container& parent);

/// Absolute paths of every dataset below the group `group` (relative to `parent` or absolute),
/// recursively, in name order.
std::vector<std::string> dataset_paths(const Container& parent, std::string_view group);

/// True if `n_rows` rows of `a` from `first_a` equal `n_rows` rows of `b` from `first_b` bit for
/// bit: the same stored element type and row shape, the same bytes (NaN equals the same NaN),
/// for strings the same text. Throws Hdf5Error if a row range is out of bounds.
bool rows_identical(const Dataset& a, std::size_t first_a, const Dataset& b, std::size_t first_b,
                    std::size_t n_rows);
/// True if `a` and `b` have the same shape and every row is identical as above (not for scalar
/// datasets: Hdf5Error).
bool datasets_identical(const Dataset& a, const Dataset& b);

// ---- Appendable datasets ------------------------------------------------------------------------

/// Storage of an AppendableDataset.
struct AppendableConfig {
  /// Rows per chunk; 0 chooses about kTargetChunkBytes per chunk (at least one row, and inner
  /// dimensions are split when one row exceeds kMaxChunkBytes).
  std::size_t chunk_rows = 0;
  /// zlib level 1..9; 0 stores uncompressed. Ignored for strings (stored uncompressed).
  int deflate_level = 4;
  /// Byte-shuffle before deflate (helps floats and small integers a lot); only with deflate.
  bool shuffle = true;
  /// Written as the "units" attribute when non-empty.
  std::string units;

  /// [B] default chunk size: large enough for deflate to work well, small enough that reading
  /// one run's row does not decompress much else.
  static constexpr std::size_t kTargetChunkBytes = 64 * 1024;
  /// [B] HDF5's default per-dataset chunk cache; bigger chunks bypass it and partial writes of
  /// them become read-modify-write cycles.
  static constexpr std::size_t kMaxChunkBytes = 1024 * 1024;
  /// Throws std::invalid_argument naming the field, its value and the rule.
  void validate() const;
};

/// A dataset whose first dimension is unlimited, grown by appending whole rows. A row has shape
/// `row_shape`: {} for one value per row (rank 1), {k} (rank 2), {t, k} (rank 3), and so on.
/// Chunked; compressed with deflate (+ shuffle) unless configured off.
template <Element T>
class AppendableDataset : public Dataset {
 public:
  /// Creates an empty dataset of shape {0, row_shape...} with maximum {unlimited, row_shape...}.
  static AppendableDataset create(const Container& parent, std::string_view name, const Dims& row_shape,
                                  const AppendableConfig& config = {});
  /// Reopens an existing one (for resume). Throws Hdf5Error if it is not chunked with an
  /// unlimited first dimension, or its element type is not T.
  static AppendableDataset open(const Container& parent, std::string_view path);

  AppendableDataset(AppendableDataset&&) noexcept = default;
  AppendableDataset& operator=(AppendableDataset&&) noexcept = default;
  ~AppendableDataset() override = default;

  /// Appends `n_rows` rows of row_elements() values each, row-major. If the write fails the
  /// dataset is shrunk back to its previous size before Hdf5Error is thrown.
  void append(const T* rows, std::size_t n_rows);
  /// Appends rows.size() / row_elements() rows; the size must be a multiple of row_elements().
  void append(std::span<const T> rows);
  /// Shrinks or grows to `n_rows` rows (new rows hold the fill value 0 / ""). Used on resume to
  /// drop rows written after the last checkpoint.
  void resize(std::size_t n_rows);

  /// Number of rows.
  std::size_t size() const noexcept { return rows_; }
  const Dims& row_shape() const noexcept { return row_shape_; }
  std::size_t row_elements() const noexcept { return row_elements_; }

 private:
  AppendableDataset(Dataset&& dataset, Dims row_shape, std::size_t rows);
  void set_rows(std::size_t n_rows, const char* operation);

  Dims row_shape_;
  std::size_t row_elements_ = 1;
  std::size_t rows_ = 0;
};

extern template class AppendableDataset<double>;
extern template class AppendableDataset<float>;
extern template class AppendableDataset<std::int64_t>;
extern template class AppendableDataset<std::uint64_t>;
extern template class AppendableDataset<std::int32_t>;
extern template class AppendableDataset<std::uint8_t>;
extern template class AppendableDataset<std::string>;

}  // namespace navmc::io
