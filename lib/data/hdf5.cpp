#include "data/hdf5.h"

#include <fcntl.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cassert>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/version.h"

static_assert(std::is_same_v<hid_t, tempo::h5::Hid>, "tempo::h5::Hid must be HDF5's hid_t (HDF5 >= 1.10)");

namespace tempo::h5 {

namespace {

// HDF5 must not close files itself at exit: a file whose close failed (a disk that filled up) stays open in
// the library, and its own clean-up at exit then crashes (H5F__close_cb from H5_term_library, measured with
// HDF5 1.10.8) after tempo has reported the error and removed the temporary file. tempo closes every file it
// opens, on success and on error, so nothing is lost. This must run before the library starts, so it runs
// as this file's objects are initialised, before main.
const bool kNoHdf5AtExit = H5dont_atexit() >= 0;

// HDF5 prints its error stack to stderr by default; tempo reports errors itself in one line. The setting is
// per thread in a thread-safe HDF5 build (Debian's is one), so every thread that enters this file switches it
// off once. TEMPO_HDF5_ERRORS=1 in the environment keeps HDF5's own stack (for a bug report).
void SilenceHdf5() {
  thread_local bool silenced = false;
  if (silenced) return;
  const char* keep = std::getenv("TEMPO_HDF5_ERRORS");
  silenced = (keep && *keep && std::string(keep) != "0") || H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr) >= 0;
}

herr_t KeepInnermost(unsigned n, const H5E_error2_t* err, void* out) {
  // Walking upward, entry 0 is where HDF5 first detected the error: the most specific reason.
  if (n == 0 && err != nullptr && err->desc != nullptr) *static_cast<std::string*>(out) = err->desc;
  return 0;
}

// HDF5's file drivers describe a failed system call in one long line ("file write failed: time = ...,
// filename = '...', file descriptor = 3, errno = 28, error message = 'No space left on device', buf = ...");
// the user's line keeps what failed and the system's words: "file write failed: No space left on device".
std::string PlainReason(const std::string& desc) {
  const std::size_t errno_at = desc.find("errno = ");
  if (errno_at == std::string::npos) return desc;
  const std::size_t colon = desc.find(':');
  const std::string what = colon == std::string::npos || colon > errno_at ? "" : desc.substr(0, colon);
  const std::size_t number = errno_at + std::strlen("errno = ");
  const int code = std::atoi(desc.c_str() + number);
  const std::string system = code > 0 ? std::strerror(code) : "system error";
  return what.empty() ? system : what + ": " + system;
}

// HDF5's own reason for the last failure of this thread, "" if it gave none.
std::string Hdf5Reason() {
  std::string reason;
  if (H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, KeepInnermost, &reason) < 0) return "";
  return PlainReason(reason);
}

std::string WithReason(const std::string& what) {
  std::string reason = Hdf5Reason();
  return reason.empty() ? what : what + ": " + reason;
}

std::string ErrnoText() { return std::strerror(errno); }

// "/a/b" from "a//b/", "/" for the root.
std::string Normalize(const std::string& path) {
  std::string out;
  std::size_t begin = 0;
  while (begin <= path.size()) {
    std::size_t end = path.find('/', begin);
    if (end == std::string::npos) end = path.size();
    if (end > begin) out += "/" + path.substr(begin, end - begin);
    begin = end + 1;
  }
  return out.empty() ? "/" : out;
}

std::string Parent(const std::string& norm) {
  std::size_t slash = norm.rfind('/');
  return slash == 0 ? "/" : norm.substr(0, slash);
}

// How error messages name an attribute: its object's path joined with its name.
std::string AttrField(const std::string& norm_object, const std::string& name) {
  return norm_object == "/" ? "/" + name : norm_object + "/" + name;
}

std::string JoinNames(const std::vector<std::string>& names, std::size_t max_names = 20) {
  std::string s;
  for (std::size_t i = 0; i < names.size() && i < max_names; ++i) s += (i ? ", " : "") + names[i];
  if (names.size() > max_names) s += ", ... (" + std::to_string(names.size()) + " in all)";
  return s;
}

std::string ShapeText(const std::vector<std::int64_t>& dims) {
  if (dims.empty()) return "a scalar";
  std::string s = "[";
  for (std::size_t i = 0; i < dims.size(); ++i) s += (i ? ", " : "") + std::to_string(dims[i]);
  return s + "]";
}

// Whether every link on the way to `norm` exists and the last one leads to an object. H5Lexists needs each
// parent to exist, hence the walk; a failing call (a parent that is a dataset) counts as "no".
bool ObjectExists(hid_t file, const std::string& norm) {
  if (norm == "/") return true;
  std::size_t pos = 0;
  while (pos != std::string::npos) {
    pos = norm.find('/', pos + 1);
    if (H5Lexists(file, norm.substr(0, pos).c_str(), H5P_DEFAULT) <= 0) return false;
  }
  return H5Oexists_by_name(file, norm.c_str(), H5P_DEFAULT) > 0;
}

// H5I_GROUP, H5I_DATASET, H5I_DATATYPE, or H5I_BADID when the object cannot be opened.
H5I_type_t ObjectType(hid_t file, const std::string& norm) {
  Handle obj(H5Oopen(file, norm.c_str(), H5P_DEFAULT));
  if (!obj.valid()) return H5I_BADID;
  return H5Iget_type(obj.get());
}

// The first ancestor of `norm` that exists and is not a group, "" if there is none. Nothing can be created
// below it, and HDF5's own reason for that ("message type not found") does not say why.
std::string NonGroupAncestor(hid_t file, const std::string& norm) {
  std::size_t pos = 0;
  while ((pos = norm.find('/', pos + 1)) != std::string::npos) {
    std::string prefix = norm.substr(0, pos);
    if (!ObjectExists(file, prefix)) return "";
    if (ObjectType(file, prefix) != H5I_GROUP) return prefix;
  }
  return "";
}

const char* ObjectNoun(H5I_type_t type) {
  switch (type) {
    case H5I_GROUP:
      return "a group";
    case H5I_DATASET:
      return "a dataset";
    case H5I_DATATYPE:
      return "a named datatype";
    default:
      return "an object of unknown kind";
  }
}

// The names of a group's links; false if the group cannot be listed.
bool LinkNames(hid_t group, std::vector<std::string>* names) {
  H5G_info_t info;
  if (H5Gget_info(group, &info) < 0) return false;
  names->clear();
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    ssize_t size = H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (size < 0) return false;
    std::string name(static_cast<std::size_t>(size) + 1, '\0');
    if (H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), name.size(), H5P_DEFAULT) <
        0)
      return false;
    name.resize(static_cast<std::size_t>(size));
    names->push_back(std::move(name));
  }
  std::sort(names->begin(), names->end(), NaturalLess);
  return true;
}

herr_t CollectAttrName(hid_t /*object*/, const char* name, const H5A_info_t* /*info*/, void* out) {
  try {
    static_cast<std::vector<std::string>*>(out)->emplace_back(name);
    return 0;
  } catch (...) {
    return -1;  // exceptions must not cross HDF5's C frames
  }
}

// Why `norm` is missing, for "no such dataset (...)": the first missing part of the path, or what its parent
// group holds.
std::string MissingHint(hid_t file, const std::string& norm) {
  std::size_t pos = 0;
  std::string prefix;
  while (pos != std::string::npos) {
    pos = norm.find('/', pos + 1);
    prefix = norm.substr(0, pos);
    if (!ObjectExists(file, prefix)) break;
  }
  std::string parent = Parent(prefix);
  H5I_type_t parent_type = ObjectType(file, parent);
  if (parent_type != H5I_GROUP) return std::string(" (") + parent + " is " + ObjectNoun(parent_type) + ")";
  if (prefix != norm) return " (" + prefix + " does not exist)";
  Handle group(H5Gopen2(file, parent.c_str(), H5P_DEFAULT));
  std::vector<std::string> names;
  if (!group.valid() || !LinkNames(group.get(), &names)) return "";
  if (names.empty()) return " (the group " + parent + " is empty)";
  return " (the group " + parent + " has: " + JoinNames(names) + ")";
}

std::string TypeText(hid_t type) {
  std::size_t bits = H5Tget_size(type) * 8;
  switch (H5Tget_class(type)) {
    case H5T_INTEGER:
      return (H5Tget_sign(type) == H5T_SGN_NONE ? "uint" : "int") + std::to_string(bits);
    case H5T_FLOAT:
      return "float" + std::to_string(bits);
    case H5T_STRING:
      return H5Tis_variable_str(type) > 0 ? "a variable-length string" : "a fixed-length string";
    case H5T_BITFIELD:
      return "a bitfield";
    case H5T_OPAQUE:
      return "opaque data";
    case H5T_COMPOUND:
      return "a compound type";
    case H5T_REFERENCE:
      return "a reference";
    case H5T_ENUM:
      return "an enum";
    case H5T_VLEN:
      return "a variable-length sequence";
    case H5T_ARRAY:
      return "an array type";
    default:
      return "an unknown type";
  }
}

// ---------------------------------------------------------------------------------------------------------
// Writing

[[noreturn]] void ThrowWrite(const std::string& file, const std::string& object, const std::string& what) {
  throw IoError(file + ": " + object + ": " + what);
}

// After a failed HDF5 call: appends HDF5's reason.
[[noreturn]] void ThrowHdf5Write(const std::string& file, const std::string& object,
                                 const std::string& what) {
  ThrowWrite(file, object, WithReason(what));
}

// Links created through this list create their missing parent groups.
// Objects are created without modification times (HDF5 records them by default), so that the same content
// gives the same bytes: a rerun with the same config and seed writes the same file, with the same sha256.
Handle UntimedGroupCreationList(const std::string& file, const std::string& object) {
  Handle gcpl(H5Pcreate(H5P_GROUP_CREATE));
  if (!gcpl.valid() || H5Pset_obj_track_times(gcpl.get(), 0) < 0)
    ThrowHdf5Write(file, object, "cannot make a group creation property list");
  return gcpl;
}

// Creates the groups on the way to `norm` that do not exist yet (and `norm` itself with `including_self`).
void CreateMissingGroups(hid_t file, const std::string& file_name, const std::string& norm,
                         bool including_self) {
  Handle gcpl = UntimedGroupCreationList(file_name, norm);
  for (size_t slash = norm.find('/', 1);; slash = norm.find('/', slash + 1)) {
    const bool self = slash == std::string::npos;
    if (self && !including_self) return;
    const std::string prefix = self ? norm : norm.substr(0, slash);
    if (!ObjectExists(file, prefix)) {
      Handle group(H5Gcreate2(file, prefix.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT));
      if (!group.valid()) ThrowHdf5Write(file_name, prefix, "cannot create the group");
    }
    if (self) return;
  }
}

Handle Utf8StringType(const std::string& file, const std::string& object) {
  Handle type(H5Tcopy(H5T_C_S1));
  if (!type.valid() || H5Tset_size(type.get(), H5T_VARIABLE) < 0 ||
      H5Tset_cset(type.get(), H5T_CSET_UTF8) < 0)
    ThrowHdf5Write(file, object, "cannot make the UTF-8 string type");
  return type;
}

Handle SimpleSpace(const std::vector<hsize_t>& dims, const std::string& file, const std::string& object) {
  Handle space(dims.empty() ? H5Screate(H5S_SCALAR)
                            : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr));
  if (!space.valid()) ThrowHdf5Write(file, object, "cannot make a dataspace");
  return space;
}

std::vector<const char*> CStrings(const std::vector<std::string>& values) {
  std::vector<const char*> ptrs;
  ptrs.reserve(values.size());
  for (const std::string& v : values) ptrs.push_back(v.c_str());
  return ptrs;
}

// ---------------------------------------------------------------------------------------------------------
// Reading: a dataset or an attribute, with its file type and dataspace.

struct Source {
  Handle object;      // the dataset or the attribute
  bool is_attribute;  // which of the two `object` is
  std::string field;  // how error messages name it
  Handle type;
  Handle space;
  bool null_space = false;         // H5S_NULL: no elements at all
  std::vector<std::int64_t> dims;  // {} for a scalar
  std::size_t count = 0;

  const char* noun() const { return is_attribute ? "attribute" : "dataset"; }
};

}  // namespace

// ---------------------------------------------------------------------------------------------------------
// Handle

Handle::~Handle() { Close(); }

Handle& Handle::operator=(Handle&& other) noexcept {
  if (this != &other) {
    Close();
    id_ = other.release();
  }
  return *this;
}

Hid Handle::release() {
  Hid id = id_;
  id_ = -1;
  return id;
}

bool Handle::Close() {
  if (id_ < 0) return true;
  SilenceHdf5();
  hid_t id = release();
  herr_t status = -1;
  switch (H5Iget_type(id)) {
    case H5I_FILE:
      status = H5Fclose(id);
      break;
    case H5I_GROUP:
      status = H5Gclose(id);
      break;
    case H5I_DATASET:
      status = H5Dclose(id);
      break;
    case H5I_ATTR:
      status = H5Aclose(id);
      break;
    case H5I_DATASPACE:
      status = H5Sclose(id);
      break;
    case H5I_DATATYPE:
      status = H5Tclose(id);
      break;
    case H5I_GENPROP_LST:
      status = H5Pclose(id);
      break;
    case H5I_BADID:
      status = -1;
      break;
    default:
      status = H5Idec_ref(id) < 0 ? -1 : 0;
      break;
  }
  return status >= 0;
}

// ---------------------------------------------------------------------------------------------------------
// Writer

namespace {

// Datasets this large are chunked ~kChunkElements at a time (128 KiB of doubles), whole rows per chunk.
constexpr hsize_t kChunkElements = hsize_t{1} << 14;

// A dataset creation property list: chunked, shuffled and deflated above Writer::kCompressAbove elements.
Handle DatasetCreationList(const std::vector<hsize_t>& dims, const std::string& file,
                           const std::string& object) {
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
  if (!dcpl.valid() || H5Pset_obj_track_times(dcpl.get(), 0) < 0)
    ThrowHdf5Write(file, object, "cannot make a dataset creation property list");
  hsize_t count = 1;
  for (hsize_t d : dims) count *= d;
  if (dims.empty() || count <= static_cast<hsize_t>(Writer::kCompressAbove)) return dcpl;
  // Every dimension is non-zero here. Chunks hold whole rows (the last dimension) so that a row reads from
  // one chunk; a chunk may not exceed the dataset's dimensions.
  std::vector<hsize_t> chunk(dims.size(), 1);
  chunk.back() = dims.back();
  if (dims.size() >= 2)
    chunk[dims.size() - 2] =
        std::min(dims[dims.size() - 2], std::max<hsize_t>(1, kChunkElements / dims.back()));
  else
    chunk[0] = std::min(dims[0], kChunkElements);
  if (H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()) < 0 ||
      H5Pset_shuffle(dcpl.get()) < 0 || H5Pset_deflate(dcpl.get(), 1) < 0)
    ThrowHdf5Write(file, object, "cannot set up chunking and compression");
  return dcpl;
}

}  // namespace

Writer::Writer(std::unique_ptr<AtomicOutput> out, Handle file)
    : out_(std::move(out)), file_(std::move(file)) {}
Writer::~Writer() = default;
Writer::Writer(Writer&&) noexcept = default;
Writer& Writer::operator=(Writer&&) noexcept = default;

Writer Writer::Create(const std::string& path) {
  SilenceHdf5();
  auto out = std::make_unique<AtomicOutput>(path);
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS));
  // The 1.8 format at both ends: readable by any HDF5 >= 1.8 (h5py included) and free of the 64 KiB limit on
  // an object's attributes of the 1.6 format. A strong close makes Commit's H5Fclose really close the file.
  // Locking is used where the file system supports it.
  if (!fapl.valid() || H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_V18) < 0 ||
      H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG) < 0 || H5Pset_file_locking(fapl.get(), 1, 1) < 0)
    throw IoError(path + ": " + WithReason("cannot make the file access property list"));
  Handle fcpl(H5Pcreate(H5P_FILE_CREATE));
  if (!fcpl.valid() || H5Pset_obj_track_times(fcpl.get(), 0) < 0)
    throw IoError(path + ": " + WithReason("cannot make the file creation property list"));
  Handle file(H5Fcreate(out->temp_path().c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()));
  if (!file.valid())
    throw IoError(path + ": " + WithReason("cannot create the HDF5 file " + out->temp_path()));
  return Writer(std::move(out), std::move(file));
}

const std::string& Writer::path() const {
  assert(out_);
  return out_->target_path();
}

void Writer::Group(const std::string& path) {
  assert(file_.valid());
  std::string norm = Normalize(path);
  if (ObjectExists(file_.get(), norm)) {
    H5I_type_t type = ObjectType(file_.get(), norm);
    if (type != H5I_GROUP)
      ThrowWrite(this->path(), norm, std::string("cannot create a group: the path is ") + ObjectNoun(type));
    return;
  }
  std::string blocker = NonGroupAncestor(file_.get(), norm);
  if (!blocker.empty())
    ThrowWrite(this->path(), norm,
               "cannot create a group: " + blocker + " is " + ObjectNoun(ObjectType(file_.get(), blocker)));
  CreateMissingGroups(file_.get(), this->path(), norm, true);
}

namespace {

// Creates the dataset `norm` of `file_type` and shape `dims` and writes `data` (in `mem_type`) to it.
void WriteDataset(hid_t file, const std::string& file_name, const std::string& norm, hid_t file_type,
                  hid_t mem_type, const std::vector<hsize_t>& dims, const void* data) {
  if (ObjectExists(file, norm))
    ThrowWrite(
        file_name, norm,
        std::string("cannot create a dataset: the path is already ") + ObjectNoun(ObjectType(file, norm)));
  std::string blocker = NonGroupAncestor(file, norm);
  if (!blocker.empty())
    ThrowWrite(file_name, norm,
               "cannot create a dataset: " + blocker + " is " + ObjectNoun(ObjectType(file, blocker)));
  Handle space = SimpleSpace(dims, file_name, norm);
  Handle dcpl = DatasetCreationList(dims, file_name, norm);
  CreateMissingGroups(file, file_name, norm, false);
  Handle dset(H5Dcreate2(file, norm.c_str(), file_type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT));
  if (!dset.valid()) ThrowHdf5Write(file_name, norm, "cannot create the dataset");
  hsize_t count = 1;
  for (hsize_t d : dims) count *= d;
  // HDF5 refuses a null buffer even for zero elements; there is nothing to write then.
  if (count > 0 && H5Dwrite(dset.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    ThrowHdf5Write(file_name, norm, "cannot write the dataset");
  if (!dset.Close()) ThrowHdf5Write(file_name, norm, "cannot close the dataset");
}

}  // namespace

void Writer::WriteMatrix(const std::string& path, const double* data, std::int64_t rows, std::int64_t cols) {
  assert(file_.valid());
  assert(rows >= 0 && cols >= 0);
  assert(data != nullptr || rows * cols == 0);
  WriteDataset(file_.get(), this->path(), Normalize(path), H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
               {static_cast<hsize_t>(rows), static_cast<hsize_t>(cols)}, data);
}

void Writer::WriteMatrix(const std::string& path, const Matrix& m) {
  assert(m.data.size() == static_cast<std::size_t>(m.rows * m.cols));
  WriteMatrix(path, m.data.data(), m.rows, m.cols);
}

void Writer::WriteVector(const std::string& path, const std::vector<double>& values) {
  assert(file_.valid());
  WriteDataset(file_.get(), this->path(), Normalize(path), H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {values.size()},
               values.data());
}

void Writer::WriteInts(const std::string& path, const std::vector<std::int64_t>& values) {
  assert(file_.valid());
  WriteDataset(file_.get(), this->path(), Normalize(path), H5T_STD_I64LE, H5T_NATIVE_INT64, {values.size()},
               values.data());
}

void Writer::WriteBytes(const std::string& path, const std::vector<std::uint8_t>& values) {
  assert(file_.valid());
  WriteDataset(file_.get(), this->path(), Normalize(path), H5T_STD_U8LE, H5T_NATIVE_UINT8, {values.size()},
               values.data());
}

void Writer::WriteStrings(const std::string& path, const std::vector<std::string>& values) {
  assert(file_.valid());
  std::string norm = Normalize(path);
  Handle type = Utf8StringType(this->path(), norm);
  std::vector<const char*> ptrs = CStrings(values);
  WriteDataset(file_.get(), this->path(), norm, type.get(), type.get(), {values.size()}, ptrs.data());
}

namespace {

// Creates (or replaces) the attribute `name` of `norm_object` and writes `data` to it.
void WriteAttribute(hid_t file, const std::string& file_name, const std::string& norm_object,
                    const std::string& name, hid_t file_type, hid_t mem_type,
                    const std::vector<hsize_t>& dims, const void* data) {
  std::string field = AttrField(norm_object, name);
  if (!ObjectExists(file, norm_object))
    ThrowWrite(file_name, field, "cannot set an attribute: no object " + norm_object);
  Handle object(H5Oopen(file, norm_object.c_str(), H5P_DEFAULT));
  if (!object.valid()) ThrowHdf5Write(file_name, field, "cannot open the object to set an attribute");
  htri_t exists = H5Aexists(object.get(), name.c_str());
  if (exists < 0) ThrowHdf5Write(file_name, field, "cannot check for the attribute");
  if (exists > 0 && H5Adelete(object.get(), name.c_str()) < 0)
    ThrowHdf5Write(file_name, field, "cannot replace the attribute");
  Handle space = SimpleSpace(dims, file_name, field);
  Handle attr(H5Acreate2(object.get(), name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT));
  if (!attr.valid()) ThrowHdf5Write(file_name, field, "cannot create the attribute");
  hsize_t count = 1;
  for (hsize_t d : dims) count *= d;
  if (count > 0 && H5Awrite(attr.get(), mem_type, data) < 0)
    ThrowHdf5Write(file_name, field, "cannot write the attribute");
  if (!attr.Close()) ThrowHdf5Write(file_name, field, "cannot close the attribute");
}

}  // namespace

void Writer::SetAttr(const std::string& object, const std::string& name, double value) {
  assert(file_.valid());
  WriteAttribute(file_.get(), path(), Normalize(object), name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {}, &value);
}

void Writer::SetAttr(const std::string& object, const std::string& name, std::int64_t value) {
  assert(file_.valid());
  WriteAttribute(file_.get(), path(), Normalize(object), name, H5T_STD_I64LE, H5T_NATIVE_INT64, {}, &value);
}

void Writer::SetAttr(const std::string& object, const std::string& name, const std::string& value) {
  assert(file_.valid());
  std::string norm = Normalize(object);
  Handle type = Utf8StringType(path(), AttrField(norm, name));
  const char* ptr = value.c_str();
  WriteAttribute(file_.get(), path(), norm, name, type.get(), type.get(), {}, &ptr);
}

void Writer::SetAttr(const std::string& object, const std::string& name, const std::vector<double>& values) {
  assert(file_.valid());
  WriteAttribute(file_.get(), path(), Normalize(object), name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                 {values.size()}, values.data());
}

void Writer::SetAttr(const std::string& object, const std::string& name,
                     const std::vector<std::string>& values) {
  assert(file_.valid());
  std::string norm = Normalize(object);
  Handle type = Utf8StringType(path(), AttrField(norm, name));
  std::vector<const char*> ptrs = CStrings(values);
  WriteAttribute(file_.get(), path(), norm, name, type.get(), type.get(), {values.size()}, ptrs.data());
}

void Writer::Commit() {
  assert(out_ && file_.valid());
  if (!file_.Close())
    throw IoError(path() + ": " + WithReason("cannot close the HDF5 file " + out_->temp_path()));
  out_->Commit();
}

// ---------------------------------------------------------------------------------------------------------
// Reader

namespace {

[[noreturn]] void ThrowData(const std::string& file, const std::string& field, const std::string& what) {
  throw DataError(file, field, what);
}

// Fills type, space, dims and count of a source whose `object` is open.
void Describe(const std::string& file, Source* src) {
  src->type = Handle(src->is_attribute ? H5Aget_type(src->object.get()) : H5Dget_type(src->object.get()));
  src->space = Handle(src->is_attribute ? H5Aget_space(src->object.get()) : H5Dget_space(src->object.get()));
  if (!src->type.valid() || !src->space.valid())
    ThrowData(file, src->field,
              WithReason(std::string("cannot read the ") + src->noun() + "'s type and shape"));
  H5S_class_t space_class = H5Sget_simple_extent_type(src->space.get());
  if (space_class == H5S_NULL) {
    src->null_space = true;
    return;
  }
  if (space_class != H5S_SCALAR && space_class != H5S_SIMPLE)
    ThrowData(file, src->field, WithReason(std::string("cannot read the ") + src->noun() + "'s shape"));
  int rank = H5Sget_simple_extent_ndims(src->space.get());
  if (rank < 0)
    ThrowData(file, src->field, WithReason(std::string("cannot read the ") + src->noun() + "'s shape"));
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (rank > 0 && H5Sget_simple_extent_dims(src->space.get(), dims.data(), nullptr) < 0)
    ThrowData(file, src->field, WithReason(std::string("cannot read the ") + src->noun() + "'s shape"));
  // A declared shape is not data: a chunked dataset of [1e10, 3] is a few bytes on disk. Refuse what no tempo
  // file holds (kMaxValues: 8 GB of doubles) before allocating it, and any product that would overflow.
  constexpr std::size_t kMaxValues = std::size_t{1} << 30;
  for (hsize_t d : dims) src->dims.push_back(static_cast<std::int64_t>(d));
  src->count = 1;
  for (hsize_t d : dims) {
    if (d != 0 && src->count > kMaxValues / d)
      ThrowData(file, src->field,
                std::string("the ") + src->noun() + " declares " + ShapeText(src->dims) +
                    ", more than the 2^30 values a tempo file may hold");
    src->count *= static_cast<std::size_t>(d);
  }
}

Source OpenDatasetSource(hid_t file, const std::string& file_name, const std::string& path) {
  std::string norm = Normalize(path);
  if (!ObjectExists(file, norm)) ThrowData(file_name, norm, "no such dataset" + MissingHint(file, norm));
  H5I_type_t type = ObjectType(file, norm);
  if (type != H5I_DATASET)
    ThrowData(file_name, norm, std::string("expected a dataset, found ") + ObjectNoun(type));
  Source src{Handle(H5Dopen2(file, norm.c_str(), H5P_DEFAULT)), false, norm, {}, {}, false, {}, 0};
  if (!src.object.valid()) ThrowData(file_name, norm, WithReason("cannot open the dataset"));
  Describe(file_name, &src);
  return src;
}

std::vector<std::string> AttributeNames(hid_t file, const std::string& norm_object) {
  std::vector<std::string> names;
  Handle object(H5Oopen(file, norm_object.c_str(), H5P_DEFAULT));
  if (!object.valid() ||
      H5Aiterate2(object.get(), H5_INDEX_NAME, H5_ITER_INC, nullptr, CollectAttrName, &names) < 0)
    return {};
  std::sort(names.begin(), names.end(), NaturalLess);
  return names;
}

Source OpenAttributeSource(hid_t file, const std::string& file_name, const std::string& object,
                           const std::string& name) {
  std::string norm = Normalize(object);
  std::string field = AttrField(norm, name);
  if (!ObjectExists(file, norm))
    ThrowData(file_name, norm,
              "no such object (looking for its attribute '" + name + "')" + MissingHint(file, norm));
  htri_t exists = H5Aexists_by_name(file, norm.c_str(), name.c_str(), H5P_DEFAULT);
  if (exists < 0) ThrowData(file_name, field, WithReason("cannot look up the attribute"));
  if (exists == 0) {
    std::vector<std::string> names = AttributeNames(file, norm);
    ThrowData(file_name, field,
              "no such attribute" + (names.empty() ? std::string(" (") + norm + " has no attributes)"
                                                   : " (" + norm + " has: " + JoinNames(names) + ")"));
  }
  Source src{Handle(H5Aopen_by_name(file, norm.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT)),
             true,
             field,
             {},
             {},
             false,
             {},
             0};
  if (!src.object.valid()) ThrowData(file_name, field, WithReason("cannot open the attribute"));
  Describe(file_name, &src);
  return src;
}

void ReadRaw(const std::string& file, const Source& src, hid_t mem_type, void* buffer) {
  if (src.count == 0) return;
  herr_t status = src.is_attribute
                      ? H5Aread(src.object.get(), mem_type, buffer)
                      : H5Dread(src.object.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer);
  if (status < 0)
    ThrowData(file, src.field, WithReason(std::string("cannot read the ") + src.noun() + " (corrupt?)"));
}

// Shape rules. A dataset reader needs exactly its rank; attribute readers also take a scalar for [1].
void RequireRank1(const std::string& file, const Source& src) {
  if (src.null_space) return;
  if (src.dims.size() == 1 || (src.is_attribute && src.dims.empty())) return;
  ThrowData(file, src.field, "expected shape [N], got " + ShapeText(src.dims));
}

void RequireSingle(const std::string& file, const Source& src) {
  if (!src.null_space && src.count == 1 && src.dims.size() <= 1) return;
  ThrowData(
      file, src.field,
      "expected a single value, got " + (src.null_space ? std::string("no value") : ShapeText(src.dims)));
}

std::vector<double> ReadDoubles(const std::string& file, const Source& src, bool accept_integers) {
  H5T_class_t cls = H5Tget_class(src.type.get());
  if (cls != H5T_FLOAT && !(accept_integers && cls == H5T_INTEGER))
    ThrowData(file, src.field,
              std::string("expected a floating-point ") + src.noun() + ", got " + TypeText(src.type.get()));
  std::vector<double> values(src.count);
  ReadRaw(file, src, H5T_NATIVE_DOUBLE, values.data());
  return values;
}

std::vector<std::int64_t> ReadIntegers(const std::string& file, const Source& src) {
  if (H5Tget_class(src.type.get()) != H5T_INTEGER)
    ThrowData(file, src.field,
              std::string("expected an integer ") + src.noun() + ", got " + TypeText(src.type.get()));
  std::vector<std::int64_t> values(src.count);
  if (H5Tget_sign(src.type.get()) == H5T_SGN_NONE && H5Tget_size(src.type.get()) >= sizeof(std::int64_t)) {
    // HDF5 would clamp uint64 values above INT64_MAX without a word; check them instead.
    std::vector<std::uint64_t> wide(src.count);
    ReadRaw(file, src, H5T_NATIVE_UINT64, wide.data());
    for (std::size_t i = 0; i < wide.size(); ++i) {
      if (wide[i] > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
        ThrowData(
            file, src.field,
            "value " + std::to_string(wide[i]) + " at index " + std::to_string(i) + " does not fit int64");
      values[i] = static_cast<std::int64_t>(wide[i]);
    }
    return values;
  }
  ReadRaw(file, src, H5T_NATIVE_INT64, values.data());
  return values;
}

// Frees what HDF5 allocated for variable-length strings, also when copying them out throws.
class VlenBuffer {
 public:
  VlenBuffer(hid_t mem_type, hid_t space, std::size_t count)
      : mem_type_(mem_type), space_(space), ptrs_(count) {}
  ~VlenBuffer() {
    // A failure here can only leak; there is no one to tell from a destructor.
    if (!ptrs_.empty() && H5Dvlen_reclaim(mem_type_, space_, H5P_DEFAULT, ptrs_.data()) < 0) return;
  }
  VlenBuffer(const VlenBuffer&) = delete;
  VlenBuffer& operator=(const VlenBuffer&) = delete;
  char** data() { return ptrs_.data(); }
  const std::vector<char*>& ptrs() const { return ptrs_; }

 private:
  hid_t mem_type_;
  hid_t space_;
  std::vector<char*> ptrs_;
};

std::vector<std::string> ReadStringValues(const std::string& file, const Source& src) {
  hid_t ftype = src.type.get();
  if (H5Tget_class(ftype) != H5T_STRING)
    ThrowData(file, src.field, std::string("expected a string ") + src.noun() + ", got " + TypeText(ftype));
  H5T_cset_t cset = H5Tget_cset(ftype);
  htri_t variable = H5Tis_variable_str(ftype);
  std::size_t size = H5Tget_size(ftype);
  if (cset == H5T_CSET_ERROR || variable < 0 || size == 0)
    ThrowData(file, src.field, WithReason("cannot read the string type"));
  // The memory type keeps the file's character set: HDF5 does not convert between ASCII and UTF-8.
  Handle mem_type(H5Tcopy(H5T_C_S1));
  if (!mem_type.valid() || H5Tset_size(mem_type.get(), variable > 0 ? H5T_VARIABLE : size) < 0 ||
      H5Tset_cset(mem_type.get(), cset) < 0)
    ThrowData(file, src.field, WithReason("cannot make the string memory type"));
  std::vector<std::string> values;
  values.reserve(src.count);
  if (variable > 0) {
    VlenBuffer buffer(mem_type.get(), src.space.get(), src.count);
    ReadRaw(file, src, mem_type.get(), buffer.data());
    for (const char* p : buffer.ptrs()) values.emplace_back(p != nullptr ? p : "");
    return values;
  }
  H5T_str_t pad = H5Tget_strpad(ftype);
  if (pad == H5T_STR_ERROR || H5Tset_strpad(mem_type.get(), pad) < 0)
    ThrowData(file, src.field, WithReason("cannot read the string padding"));
  std::vector<char> raw(src.count * size);
  ReadRaw(file, src, mem_type.get(), raw.data());
  for (std::size_t i = 0; i < src.count; ++i) {
    std::string s(raw.data() + i * size, size);
    s.resize(std::min(s.find('\0'), s.size()));
    if (pad == H5T_STR_SPACEPAD) s.erase(s.find_last_not_of(' ') + 1);
    values.push_back(std::move(s));
  }
  return values;
}

}  // namespace

Reader Reader::Open(const std::string& path) {
  SilenceHdf5();
  CheckInputFile(path, ExitCode::kBadData, "an HDF5 file", true);
  int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) ThrowData(path, "", "cannot read: " + ErrnoText());
  ::close(fd);
  htri_t is_hdf5 = H5Fis_hdf5(path.c_str());
  if (is_hdf5 == 0) ThrowData(path, "", "not an HDF5 file (no HDF5 signature)");
  if (is_hdf5 < 0) ThrowData(path, "", WithReason("cannot open as HDF5 (truncated or corrupt?)"));
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS));
  if (!fapl.valid() || H5Pset_file_locking(fapl.get(), 1, 1) < 0)
    ThrowData(path, "", WithReason("cannot make the file access property list"));
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get()));
  if (!file.valid()) ThrowData(path, "", WithReason("cannot open as HDF5 (truncated or corrupt?)"));
  return Reader(path, std::move(file));
}

bool Reader::Exists(const std::string& path) const { return ObjectExists(file_.get(), Normalize(path)); }

bool Reader::IsGroup(const std::string& path) const {
  std::string norm = Normalize(path);
  return ObjectExists(file_.get(), norm) && ObjectType(file_.get(), norm) == H5I_GROUP;
}

std::vector<std::string> Reader::List(const std::string& group) const {
  std::string norm = Normalize(group);
  if (!ObjectExists(file_.get(), norm))
    ThrowData(path_, norm, "no such group" + MissingHint(file_.get(), norm));
  H5I_type_t type = ObjectType(file_.get(), norm);
  if (type != H5I_GROUP) ThrowData(path_, norm, std::string("expected a group, found ") + ObjectNoun(type));
  Handle g(H5Gopen2(file_.get(), norm.c_str(), H5P_DEFAULT));
  std::vector<std::string> names;
  if (!g.valid() || !LinkNames(g.get(), &names)) ThrowData(path_, norm, WithReason("cannot list the group"));
  return names;
}

std::vector<std::int64_t> Reader::Shape(const std::string& dataset) const {
  Source src = OpenDatasetSource(file_.get(), path_, dataset);
  return src.dims;
}

Matrix Reader::ReadMatrix(const std::string& path, std::int64_t expect_cols) const {
  Source src = OpenDatasetSource(file_.get(), path_, path);
  if (src.null_space || src.dims.size() != 2 || (expect_cols >= 0 && src.dims[1] != expect_cols)) {
    std::string expected = expect_cols >= 0 ? "[N, " + std::to_string(expect_cols) + "]" : "[N, M]";
    ThrowData(path_, src.field,
              "expected shape " + expected + ", got " + (src.null_space ? "no data" : ShapeText(src.dims)));
  }
  Matrix m;
  m.rows = src.dims[0];
  m.cols = src.dims[1];
  m.data = ReadDoubles(path_, src, false);
  return m;
}

std::vector<double> Reader::ReadVector(const std::string& path, std::int64_t expect_size) const {
  Source src = OpenDatasetSource(file_.get(), path_, path);
  if (src.null_space || src.dims.size() != 1 || (expect_size >= 0 && src.dims[0] != expect_size)) {
    std::string expected = expect_size >= 0 ? "[" + std::to_string(expect_size) + "]" : "[N]";
    ThrowData(path_, src.field,
              "expected shape " + expected + ", got " + (src.null_space ? "no data" : ShapeText(src.dims)));
  }
  return ReadDoubles(path_, src, false);
}

std::vector<std::int64_t> Reader::ReadInts(const std::string& path) const {
  Source src = OpenDatasetSource(file_.get(), path_, path);
  RequireRank1(path_, src);
  return ReadIntegers(path_, src);
}

std::vector<std::uint8_t> Reader::ReadBytes(const std::string& path) const {
  Source src = OpenDatasetSource(file_.get(), path_, path);
  RequireRank1(path_, src);
  std::vector<std::int64_t> wide = ReadIntegers(path_, src);
  std::vector<std::uint8_t> bytes(wide.size());
  for (std::size_t i = 0; i < wide.size(); ++i) {
    if (wide[i] < 0 || wide[i] > 255)
      ThrowData(
          path_, src.field,
          "expected bytes in [0, 255], got " + std::to_string(wide[i]) + " at index " + std::to_string(i));
    bytes[i] = static_cast<std::uint8_t>(wide[i]);
  }
  return bytes;
}

std::vector<std::string> Reader::ReadStrings(const std::string& path) const {
  Source src = OpenDatasetSource(file_.get(), path_, path);
  RequireRank1(path_, src);
  return ReadStringValues(path_, src);
}

bool Reader::HasAttr(const std::string& object, const std::string& name) const {
  std::string norm = Normalize(object);
  return ObjectExists(file_.get(), norm) &&
         H5Aexists_by_name(file_.get(), norm.c_str(), name.c_str(), H5P_DEFAULT) > 0;
}

double Reader::AttrDouble(const std::string& object, const std::string& name) const {
  Source src = OpenAttributeSource(file_.get(), path_, object, name);
  RequireSingle(path_, src);
  return ReadDoubles(path_, src, true)[0];
}

std::int64_t Reader::AttrInt(const std::string& object, const std::string& name) const {
  Source src = OpenAttributeSource(file_.get(), path_, object, name);
  RequireSingle(path_, src);
  return ReadIntegers(path_, src)[0];
}

int Reader::AttrInt32(const std::string& object, const std::string& name) const {
  const std::int64_t v = AttrInt(object, name);
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
    ThrowData(path_, AttrField(Normalize(object), name), std::to_string(v) + " is out of range");
  return static_cast<int>(v);
}

std::string Reader::AttrString(const std::string& object, const std::string& name) const {
  Source src = OpenAttributeSource(file_.get(), path_, object, name);
  RequireSingle(path_, src);
  return ReadStringValues(path_, src)[0];
}

std::vector<double> Reader::AttrDoubles(const std::string& object, const std::string& name) const {
  Source src = OpenAttributeSource(file_.get(), path_, object, name);
  RequireRank1(path_, src);
  return ReadDoubles(path_, src, true);
}

std::vector<std::string> Reader::AttrStrings(const std::string& object, const std::string& name) const {
  Source src = OpenAttributeSource(file_.get(), path_, object, name);
  RequireRank1(path_, src);
  return ReadStringValues(path_, src);
}

// ---------------------------------------------------------------------------------------------------------

bool NaturalLess(const std::string& a, const std::string& b) {
  auto is_digit = [](char c) { return c >= '0' && c <= '9'; };
  std::size_t i = 0;
  std::size_t j = 0;
  while (i < a.size() && j < b.size()) {
    if (is_digit(a[i]) && is_digit(b[j])) {
      std::size_t i_end = i;
      std::size_t j_end = j;
      while (i_end < a.size() && is_digit(a[i_end])) ++i_end;
      while (j_end < b.size() && is_digit(b[j_end])) ++j_end;
      // Without leading zeros, a longer run of digits is a larger number.
      while (i + 1 < i_end && a[i] == '0') ++i;
      while (j + 1 < j_end && b[j] == '0') ++j;
      if (i_end - i != j_end - j) return i_end - i < j_end - j;
      int c = a.compare(i, i_end - i, b, j, j_end - j);
      if (c != 0) return c < 0;
      i = i_end;
      j = j_end;
    } else {
      if (a[i] != b[j]) return static_cast<unsigned char>(a[i]) < static_cast<unsigned char>(b[j]);
      ++i;
      ++j;
    }
  }
  if (i < a.size() || j < b.size()) return i == a.size();
  return a < b;
}

void WriteHeader(Writer& writer, const std::string& kind, std::int64_t schema_version) {
  writer.SetAttr("/", "tempo_kind", kind);
  writer.SetAttr("/", "tempo_schema_version", schema_version);
  writer.SetAttr("/", "tempo_version", ToolVersion());
}

void CheckHeader(const Reader& reader, const std::string& expected_kind, std::int64_t expected_version) {
  if (!reader.HasAttr("/", "tempo_kind"))
    ThrowData(reader.path(), "/", "not a tempo file (no tempo_kind attribute)");
  std::string kind = reader.AttrString("/", "tempo_kind");
  if (kind != expected_kind)
    ThrowData(reader.path(), "/tempo_kind",
              "expected a tempo " + expected_kind + " file, got '" + kind + "'");
  std::int64_t version = reader.AttrInt("/", "tempo_schema_version");
  if (version != expected_version) {
    std::string written_by;
    if (reader.HasAttr("/", "tempo_version")) {
      try {
        written_by = " (written by " + reader.AttrString("/", "tempo_version") + ")";
      } catch (const DataError&) {
        // A tempo_version of another type only loses the hint.
      }
    }
    ThrowData(reader.path(), "/tempo_schema_version",
              "schema version " + std::to_string(version) + written_by + ", this tempo reads " +
                  std::to_string(expected_version));
  }
}

}  // namespace tempo::h5
