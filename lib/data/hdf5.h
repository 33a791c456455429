// A small RAII layer over the HDF5 C API for tempo's files (docs/design.md, "Data"): recordings, prepared
// datasets and model artifacts. The HDF5 headers stay in hdf5.cpp; an HDF5 identifier is an `Hid` here.
//
// Paths name objects from the root: "/data/demo_3/replica/q" ("data/demo_3" is read as "/data/demo_3", "/"
// is the root group). Attributes hang on any object, the root included; error messages name an attribute as
// its object's path joined with its name ("/tempo_kind", "/data/demo_3/task").
//
// Errors (core/error.h):
//  - Reader throws DataError("<file>: <object path>: <what>") for a missing, unreadable, non-HDF5 or corrupt
//    file, a missing object or attribute, the wrong type or the wrong shape; the message says what was
//    expected and what was found ("expected shape [N, 3], got [100, 4]").
//  - Writer throws IoError for anything that fails while writing, with HDF5's own reason where it gives one.
//  - Calling a method of a moved-from or committed Writer is a programmer error (assert).
// The library never prints: HDF5's automatic error-stack printing is switched off before the first call.
// Objects of this header may be used from one thread at a time each.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "core/atomic_file.h"

namespace tempo::h5 {

// HDF5's hid_t (int64_t since HDF5 1.10; checked in hdf5.cpp). Negative values are invalid.
using Hid = std::int64_t;

// Owns one HDF5 identifier (file, group, dataset, attribute, dataspace, datatype or property list) and closes
// it with the matching H5?close in the destructor. Move-only. Library-defined identifiers (H5T_NATIVE_DOUBLE,
// H5P_DEFAULT, ...) must not be wrapped.
class Handle {
 public:
  Handle() = default;
  explicit Handle(Hid id) : id_(id) {}
  ~Handle();
  Handle(Handle&& other) noexcept : id_(other.release()) {}
  Handle& operator=(Handle&& other) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;

  Hid get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  // Gives up ownership without closing.
  Hid release();
  // Closes now; returns false if HDF5 reported a failure (the destructor ignores it, having no one to tell).
  bool Close();

 private:
  Hid id_ = -1;
};

// A row-major 2-D array of doubles: element (r, c) is data[r * cols + c].
struct Matrix {
  std::vector<double> data;
  std::int64_t rows = 0;
  std::int64_t cols = 0;

  double at(std::int64_t r, std::int64_t c) const { return data[static_cast<std::size_t>(r * cols + c)]; }
};

// Writes a new HDF5 file atomically: the file is built at a temporary path beside the target
// (core/atomic_file.h) and renamed over the target by Commit(). Until Commit() an existing file at the target
// is untouched; a Writer destroyed without Commit() removes its temporary file and leaves nothing at the
// target.
//
// Datasets are stored little-endian: doubles as float64, ints as int64, bytes as uint8, strings as
// variable-length UTF-8 (bytes stored as given, up to the first NUL). Numeric datasets of more than
// kCompressAbove elements are chunked and stored with the shuffle filter and gzip (deflate) level 1.
// Intermediate groups are created as needed. Writing a dataset over an existing object is an IoError;
// SetAttr replaces an existing attribute of the same name.
class Writer {
 public:
  static constexpr std::int64_t kCompressAbove = 1000;

  // Creates the temporary file for `path`. Throws IoError (e.g. the directory does not exist).
  static Writer Create(const std::string& path);
  ~Writer();
  Writer(Writer&&) noexcept;
  Writer& operator=(Writer&&) noexcept;
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // The target path (not the temporary one).
  const std::string& path() const;

  // Creates the group and any missing parents; an existing group is left as it is.
  void Group(const std::string& path);

  // `data` holds rows * cols doubles, row-major; stored with shape [rows, cols].
  void WriteMatrix(const std::string& path, const double* data, std::int64_t rows, std::int64_t cols);
  void WriteMatrix(const std::string& path, const Matrix& m);
  // Shape [n] each.
  void WriteVector(const std::string& path, const std::vector<double>& values);
  void WriteInts(const std::string& path, const std::vector<std::int64_t>& values);
  void WriteBytes(const std::string& path, const std::vector<std::uint8_t>& values);
  void WriteStrings(const std::string& path, const std::vector<std::string>& values);

  // Attributes on the object at `object` (a group or a dataset, "/" for the root), which must exist.
  // Scalars are stored as scalar attributes, vectors with shape [n].
  void SetAttr(const std::string& object, const std::string& name, double value);
  void SetAttr(const std::string& object, const std::string& name, std::int64_t value);
  void SetAttr(const std::string& object, const std::string& name, const std::string& value);
  void SetAttr(const std::string& object, const std::string& name, const std::vector<double>& values);
  void SetAttr(const std::string& object, const std::string& name, const std::vector<std::string>& values);
  // Any other integer type (int, size_t, ...) is stored as int64. bool is not accepted, to avoid surprises.
  template <typename T, std::enable_if_t<std::is_integral_v<T> && !std::is_same_v<T, bool> &&
                                             !std::is_same_v<T, std::int64_t>,
                                         int> = 0>
  void SetAttr(const std::string& object, const std::string& name, T value) {
    SetAttr(object, name, static_cast<std::int64_t>(value));
  }

  // Closes the file (flushing it), fsyncs it and renames it over the target. Throws IoError. Call once.
  void Commit();

 private:
  Writer(std::unique_ptr<AtomicOutput> out, Handle file);

  // Declared in this order so that the file is closed before the temporary file is removed.
  std::unique_ptr<AtomicOutput> out_;
  Handle file_;
};

// Reads an HDF5 file. Every method throws DataError naming the file, the object path and what was expected
// and found. Numeric readers convert: ReadMatrix/ReadVector/AttrDouble(s) accept any floating-point type
// (float32, float64) and AttrDouble(s) integers too; ReadInts/AttrInt accept any integer type except uint64;
// ReadBytes accepts any integer type whose values lie in [0, 255]. String readers accept variable- and
// fixed-length strings (ASCII or UTF-8; fixed-length ones lose their padding).
class Reader {
 public:
  // Opens read-only. Throws DataError: "no such file", "is a directory", "empty file", "not an HDF5 file",
  // "cannot open as HDF5 (truncated or corrupt?)", "cannot read: <reason>".
  static Reader Open(const std::string& path);

  const std::string& path() const { return path_; }

  // Whether an object (group or dataset) exists at `path`; never throws for a missing path.
  bool Exists(const std::string& path) const;
  bool IsGroup(const std::string& path) const;
  // The names of a group's children, in natural order (demo_2 before demo_10); see NaturalLess.
  std::vector<std::string> List(const std::string& group) const;
  // A dataset's dimensions ({} for a scalar).
  std::vector<std::int64_t> Shape(const std::string& dataset) const;

  // A 2-D dataset; with expect_cols >= 0 its second dimension must equal it.
  Matrix ReadMatrix(const std::string& path, std::int64_t expect_cols = -1) const;
  // 1-D datasets; with expect_size >= 0 ReadVector's length must equal it.
  std::vector<double> ReadVector(const std::string& path, std::int64_t expect_size = -1) const;
  std::vector<std::int64_t> ReadInts(const std::string& path) const;
  std::vector<std::uint8_t> ReadBytes(const std::string& path) const;
  std::vector<std::string> ReadStrings(const std::string& path) const;

  // False as well when the object itself does not exist.
  bool HasAttr(const std::string& object, const std::string& name) const;
  // Scalar attributes (a one-element [1] attribute is accepted as well).
  double AttrDouble(const std::string& object, const std::string& name) const;
  std::int64_t AttrInt(const std::string& object, const std::string& name) const;
  // AttrInt within int's range (sizes, rates), else a DataError naming the attribute and the value.
  int AttrInt32(const std::string& object, const std::string& name) const;
  std::string AttrString(const std::string& object, const std::string& name) const;
  // Scalar or 1-D attributes.
  std::vector<double> AttrDoubles(const std::string& object, const std::string& name) const;
  std::vector<std::string> AttrStrings(const std::string& object, const std::string& name) const;

 private:
  Reader(std::string path, Handle file) : path_(std::move(path)), file_(std::move(file)) {}

  std::string path_;
  Handle file_;
};

// Natural order: runs of digits compare as numbers ("demo_2" < "demo_10"), the rest byte-wise; names that
// compare equal that way ("a01", "a1") fall back to byte-wise order so that the order is total.
bool NaturalLess(const std::string& a, const std::string& b);

// Self-describing files. The root group carries
//   tempo_kind           (string)  what the file is: "recording", "dataset", "model", ...
//   tempo_schema_version (int64)   the layout version of that kind
//   tempo_version        (string)  the tempo that wrote it, ToolVersion() of core/version.h
void WriteHeader(Writer& writer, const std::string& kind, std::int64_t schema_version);
// Throws DataError unless the file is a tempo file of `expected_kind` and `expected_version`, e.g.
// "<file>: /tempo_kind: expected a tempo recording file, got 'dataset'",
// "<file>: /tempo_schema_version: schema version 2 (written by tempo 0.2.0), this tempo reads 1",
// "<file>: /: not a tempo file (no tempo_kind attribute)".
void CheckHeader(const Reader& reader, const std::string& expected_kind, std::int64_t expected_version);

}  // namespace tempo::h5
