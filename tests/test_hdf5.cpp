// Tests of data/hdf5.h: round trips of every type, atomic writing, natural listing order, and the DataError
// of every kind of bad input file.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/version.h"
#include "data/hdf5.h"

namespace tempo::h5 {
namespace {

namespace fs = std::filesystem;

::testing::AssertionResult HasSubstr(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

// The message of the DataError that `f` throws ("" and a failure if it throws none).
template <typename F>
std::string DataErrorOf(F&& f) {
  try {
    f();
  } catch (const DataError& e) {
    EXPECT_EQ(e.code(), ExitCode::kBadData);
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected a DataError, got another exception: " << e.what();
    return "";
  }
  ADD_FAILURE() << "expected a DataError, nothing was thrown";
  return "";
}

template <typename F>
std::string IoErrorOf(F&& f) {
  try {
    f();
  } catch (const IoError& e) {
    EXPECT_EQ(e.code(), ExitCode::kIo);
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected an IoError, got another exception: " << e.what();
    return "";
  }
  ADD_FAILURE() << "expected an IoError, nothing was thrown";
  return "";
}

class Hdf5Test : public ::testing::Test {
 protected:
  void SetUp() override {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) /
           ("tempo_test_hdf5_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  std::string PathOf(const std::string& name) const { return (dir_ / name).string(); }

  static void WriteText(const std::string& path, const std::string& text) {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f << text;
    ASSERT_TRUE(f.good()) << path;
  }
  static std::string ReadAll(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::ostringstream ss;
    ss << f.rdbuf();
    return ss.str();
  }
  std::vector<std::string> DirEntries() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }

  // A small valid file: /data/demo_3/replica/{dq, tau} and attributes on /data/demo_3.
  std::string WriteSmallRecording(const std::string& name) {
    std::string path = PathOf(name);
    Writer w = Writer::Create(path);
    w.WriteVector("/data/demo_3/replica/dq", {1.0, 2.0, 3.0});
    w.WriteVector("/data/demo_3/replica/tau", {4.0, 5.0, 6.0});
    w.SetAttr("/data/demo_3", "task", std::string("circle"));
    w.SetAttr("/data/demo_3", "trial", std::int64_t{7});
    w.Commit();
    return path;
  }

  fs::path dir_;
};

// --- round trips
// ---------------------------------------------------------------------------------------------

TEST_F(Hdf5Test, AMatrixReadsBackWithItsShapeAndRowMajorValues) {
  const std::int64_t rows = 3;
  const std::int64_t cols = 4;
  std::vector<double> values;
  for (std::int64_t r = 0; r < rows; ++r)
    for (std::int64_t c = 0; c < cols; ++c)
      values.push_back(10.0 * static_cast<double>(r) + static_cast<double>(c));
  std::string path = PathOf("m.h5");
  Writer w = Writer::Create(path);
  w.WriteMatrix("/q", values.data(), rows, cols);
  w.Commit();

  Reader r = Reader::Open(path);
  EXPECT_EQ(r.Shape("/q"), (std::vector<std::int64_t>{3, 4}));
  Matrix m = r.ReadMatrix("/q", 4);
  EXPECT_EQ(m.rows, 3);
  EXPECT_EQ(m.cols, 4);
  EXPECT_EQ(m.data, values);
  EXPECT_EQ(m.at(2, 1), 21.0);
  EXPECT_EQ(m.at(1, 3), 13.0);
}

TEST_F(Hdf5Test, VectorsIntsBytesAndStringsReadBackIdentically) {
  const std::vector<double> vec = {0.0,
                                   -0.0,
                                   1.5,
                                   -2.25e-300,
                                   1e300,
                                   std::numeric_limits<double>::infinity(),
                                   std::numeric_limits<double>::quiet_NaN(),
                                   std::nextafter(1.0, 2.0)};
  const std::vector<std::int64_t> ints = {0, -1, 42, std::numeric_limits<std::int64_t>::min(),
                                          std::numeric_limits<std::int64_t>::max()};
  std::vector<std::uint8_t> bytes;
  for (int i = 0; i < 256; ++i) bytes.push_back(static_cast<std::uint8_t>(i));
  const std::vector<std::string> strings = {"lstm.weight_ih_l0", "", "Gelenk \xc3\xa4 \xe2\x86\x92 q",
                                            std::string(5000, 'x')};
  std::string path = PathOf("v.h5");
  Writer w = Writer::Create(path);
  w.WriteVector("/vec", vec);
  w.WriteInts("/ints", ints);
  w.WriteBytes("/masks/train", bytes);
  w.WriteStrings("/names", strings);
  w.Commit();

  Reader r = Reader::Open(path);
  std::vector<double> vec_read = r.ReadVector("/vec", static_cast<std::int64_t>(vec.size()));
  ASSERT_EQ(vec_read.size(), vec.size());
  for (std::size_t i = 0; i < vec.size(); ++i) {
    if (std::isnan(vec[i])) {
      EXPECT_TRUE(std::isnan(vec_read[i])) << i;
    } else {
      EXPECT_EQ(vec_read[i], vec[i]) << i;
      EXPECT_EQ(std::signbit(vec_read[i]), std::signbit(vec[i])) << i;
    }
  }
  EXPECT_EQ(r.ReadInts("/ints"), ints);
  EXPECT_EQ(r.ReadBytes("/masks/train"), bytes);
  EXPECT_EQ(r.ReadStrings("/names"), strings);
}

TEST_F(Hdf5Test, EmptyDatasetsReadBackEmpty) {
  std::string path = PathOf("empty.h5");
  Writer w = Writer::Create(path);
  w.WriteMatrix("/m", nullptr, 0, 3);
  w.WriteVector("/v", {});
  w.WriteInts("/i", {});
  w.WriteBytes("/b", {});
  w.WriteStrings("/s", {});
  w.SetAttr("/", "no_doubles", std::vector<double>{});
  w.SetAttr("/", "no_strings", std::vector<std::string>{});
  w.Commit();

  Reader r = Reader::Open(path);
  Matrix m = r.ReadMatrix("/m", 3);
  EXPECT_EQ(m.rows, 0);
  EXPECT_EQ(m.cols, 3);
  EXPECT_TRUE(m.data.empty());
  EXPECT_TRUE(r.ReadVector("/v").empty());
  EXPECT_TRUE(r.ReadInts("/i").empty());
  EXPECT_TRUE(r.ReadBytes("/b").empty());
  EXPECT_TRUE(r.ReadStrings("/s").empty());
  EXPECT_TRUE(r.AttrDoubles("/", "no_doubles").empty());
  EXPECT_TRUE(r.AttrStrings("/", "no_strings").empty());
}

TEST_F(Hdf5Test, AttributesOfEveryKindReadBackOnTheRootGroupsAndDatasets) {
  std::string path = PathOf("attrs.h5");
  Writer w = Writer::Create(path);
  w.Group("/data/demo_1");
  w.WriteVector("/data/demo_1/t", {0.0, 0.001});
  w.SetAttr("/", "rate_hz", 1000.0);
  w.SetAttr("/", "seed", std::int64_t{-12345678901});
  w.SetAttr("/", "note", std::string("r\xc3\xa9plique"));
  w.SetAttr("/data/demo_1", "completion_time_s", std::vector<double>{12.5, 12.75});
  w.SetAttr("/data/demo_1", "joints", std::vector<std::string>{"q1", "q2", ""});
  w.SetAttr("/data/demo_1/t", "unit", std::string("s"));
  w.SetAttr("/data/demo_1/t", "count", 2);  // an int is stored as int64
  w.Commit();

  Reader r = Reader::Open(path);
  EXPECT_EQ(r.AttrDouble("/", "rate_hz"), 1000.0);
  EXPECT_EQ(r.AttrInt("/", "seed"), -12345678901);
  EXPECT_EQ(r.AttrString("/", "note"), "r\xc3\xa9plique");
  EXPECT_EQ(r.AttrDoubles("/data/demo_1", "completion_time_s"), (std::vector<double>{12.5, 12.75}));
  EXPECT_EQ(r.AttrStrings("/data/demo_1", "joints"), (std::vector<std::string>{"q1", "q2", ""}));
  EXPECT_EQ(r.AttrString("/data/demo_1/t", "unit"), "s");
  EXPECT_EQ(r.AttrInt("/data/demo_1/t", "count"), 2);
  // A scalar reads as a one-element vector, and an integer attribute as a double.
  EXPECT_EQ(r.AttrDoubles("/", "rate_hz"), (std::vector<double>{1000.0}));
  EXPECT_EQ(r.AttrStrings("/", "note"), (std::vector<std::string>{"r\xc3\xa9plique"}));
  EXPECT_EQ(r.AttrDouble("/data/demo_1/t", "count"), 2.0);
  EXPECT_TRUE(r.HasAttr("/", "rate_hz"));
  EXPECT_TRUE(r.HasAttr("data/demo_1/", "joints"));  // paths are normalised
  EXPECT_FALSE(r.HasAttr("/", "joints"));
  EXPECT_FALSE(r.HasAttr("/no/such/object", "joints"));
}

TEST_F(Hdf5Test, SetAttrReplacesAnAttributeOfTheSameName) {
  std::string path = PathOf("replace.h5");
  Writer w = Writer::Create(path);
  w.SetAttr("/", "task", std::string("circle"));
  w.SetAttr("/", "task", std::vector<double>{1.0, 2.0});
  w.Commit();
  EXPECT_EQ(Reader::Open(path).AttrDoubles("/", "task"), (std::vector<double>{1.0, 2.0}));
}

TEST_F(Hdf5Test, LargeDatasetsAreCompressedAndReadBackExactly) {
  // A slowly varying signal compresses well with shuffle + deflate; random values must survive bit for bit.
  const std::size_t n = 200000;
  std::vector<double> smooth(n);
  for (std::size_t i = 0; i < n; ++i) smooth[i] = std::round(std::sin(static_cast<double>(i) * 1e-3) * 100.0);
  std::mt19937_64 rng(42);
  std::normal_distribution<double> normal(0.0, 1.0);
  const std::int64_t rows = 5000;
  const std::int64_t cols = 7;
  std::vector<double> random(static_cast<std::size_t>(rows * cols));
  for (double& x : random) x = normal(rng);
  std::vector<std::int64_t> ticks(n);
  for (std::size_t i = 0; i < n; ++i) ticks[i] = static_cast<std::int64_t>(i);
  std::vector<std::uint8_t> mask(n);
  for (std::size_t i = 0; i < n; ++i) mask[i] = (i % 10 < 8) ? 1 : 0;

  std::string path = PathOf("large.h5");
  Writer w = Writer::Create(path);
  w.WriteVector("/smooth", smooth);
  w.WriteInts("/ticks", ticks);
  w.WriteBytes("/mask", mask);
  w.WriteMatrix("/random", random.data(), rows, cols);
  w.Commit();

  const std::uintmax_t raw_bytes = n * 8 + n * 8 + n + random.size() * 8;
  const std::uintmax_t random_bytes = random.size() * 8;
  // Uncompressed the file would exceed raw_bytes; compressed the three regular datasets nearly vanish.
  EXPECT_LT(fs::file_size(path), random_bytes + (raw_bytes - random_bytes) / 10) << "raw " << raw_bytes;

  Reader r = Reader::Open(path);
  EXPECT_EQ(r.ReadVector("/smooth"), smooth);
  EXPECT_EQ(r.ReadInts("/ticks"), ticks);
  EXPECT_EQ(r.ReadBytes("/mask"), mask);
  Matrix m = r.ReadMatrix("/random", cols);
  EXPECT_EQ(m.rows, rows);
  EXPECT_EQ(m.data, random);
}

TEST_F(Hdf5Test, ReaderAcceptsFloat32Int32AndFixedLengthStringsWrittenByOtherTools) {
  // Written with the HDF5 C API the way h5py/numpy would: float32, int32, uint64, int16 masks, fixed strings.
  std::string path = PathOf("foreign.h5");
  {
    hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(file, 0);
    auto write = [&](const char* name, hid_t file_type, hid_t mem_type, std::vector<hsize_t> dims,
                     const void* data) {
      hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
      hid_t dset = H5Dcreate2(file, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      ASSERT_GE(dset, 0) << name;
      ASSERT_GE(H5Dwrite(dset, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), 0) << name;
      ASSERT_GE(H5Dclose(dset), 0);
      ASSERT_GE(H5Sclose(space), 0);
    };
    const float f32[6] = {0.5f, -1.25f, 3.0f, 4.0f, 5.5f, 6.0f};
    const std::int32_t i32[3] = {-7, 0, 2147483647};
    const std::uint64_t u64[2] = {1, std::uint64_t{1} << 62};
    const std::uint64_t u64_big[1] = {std::numeric_limits<std::uint64_t>::max()};
    const std::int16_t i16[3] = {0, 1, 255};
    write("/f32", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {2, 3}, f32);
    write("/f32_vec", H5T_IEEE_F32BE, H5T_NATIVE_FLOAT, {6}, f32);
    write("/i32", H5T_STD_I32BE, H5T_NATIVE_INT32, {3}, i32);
    write("/u64", H5T_STD_U64LE, H5T_NATIVE_UINT64, {2}, u64);
    write("/u64_big", H5T_STD_U64LE, H5T_NATIVE_UINT64, {1}, u64_big);
    write("/i16_mask", H5T_STD_I16LE, H5T_NATIVE_INT16, {3}, i16);
    hid_t str_type = H5Tcopy(H5T_C_S1);
    ASSERT_GE(H5Tset_size(str_type, 8), 0);
    const char names[2][8] = {"q1", "tau_ref"};
    write("/fixed_names", str_type, str_type, {2}, names);
    hid_t scalar = H5Screate(H5S_SCALAR);
    hid_t attr = H5Acreate2(file, "tempo_kind", str_type, scalar, H5P_DEFAULT, H5P_DEFAULT);
    const char kind[8] = "model";
    ASSERT_GE(H5Awrite(attr, str_type, kind), 0);
    ASSERT_GE(H5Aclose(attr), 0);
    attr = H5Acreate2(file, "rate", H5T_IEEE_F32LE, scalar, H5P_DEFAULT, H5P_DEFAULT);
    const float rate = 50.0f;
    ASSERT_GE(H5Awrite(attr, H5T_NATIVE_FLOAT, &rate), 0);
    ASSERT_GE(H5Aclose(attr), 0);
    ASSERT_GE(H5Sclose(scalar), 0);
    ASSERT_GE(H5Tclose(str_type), 0);
    ASSERT_GE(H5Fclose(file), 0);
  }
  Reader r = Reader::Open(path);
  Matrix m = r.ReadMatrix("/f32", 3);
  EXPECT_EQ(m.data, (std::vector<double>{0.5, -1.25, 3.0, 4.0, 5.5, 6.0}));
  EXPECT_EQ(r.ReadVector("/f32_vec"), (std::vector<double>{0.5, -1.25, 3.0, 4.0, 5.5, 6.0}));
  EXPECT_EQ(r.ReadInts("/i32"), (std::vector<std::int64_t>{-7, 0, 2147483647}));
  EXPECT_EQ(r.ReadInts("/u64"), (std::vector<std::int64_t>{1, std::int64_t{1} << 62}));
  EXPECT_TRUE(HasSubstr(DataErrorOf([&] { r.ReadInts("/u64_big"); }), "does not fit int64"));
  EXPECT_EQ(r.ReadBytes("/i16_mask"), (std::vector<std::uint8_t>{0, 1, 255}));
  EXPECT_EQ(r.ReadStrings("/fixed_names"), (std::vector<std::string>{"q1", "tau_ref"}));
  EXPECT_EQ(r.AttrString("/", "tempo_kind"), "model");
  EXPECT_EQ(r.AttrDouble("/", "rate"), 50.0);
}

// The same content written twice, a few seconds apart, gives the same bytes (HDF5 would record each object's
// modification time): a rerun with the same config writes a file with the same sha256, so that a resumed
// evaluation or a make rule sees the same inputs.
TEST_F(Hdf5Test, TheSameContentWrittenLaterGivesTheSameBytes) {
  const std::string first = WriteSmallRecording("same_a.h5");
  ::sleep(2);  // HDF5 times have a resolution of one second
  const std::string second = WriteSmallRecording("same_b.h5");
  EXPECT_EQ(ReadAll(first), ReadAll(second));
}

// A chunked dataset that declares [1e10, 3] and holds no chunk is a few kB on disk: the reader refuses the
// shape as bad data before allocating 240 GB (which would end as out of memory, exit 1, or the OOM killer).
TEST_F(Hdf5Test, AHugeDeclaredShapeIsBadDataNotAnAllocation) {
  std::string path = PathOf("huge.h5");
  {
    hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(file, 0);
    const hsize_t dims[2] = {10000000000ULL, 3}, chunk[2] = {1024, 3};
    hid_t space = H5Screate_simple(2, dims, nullptr);
    hid_t plist = H5Pcreate(H5P_DATASET_CREATE);
    ASSERT_GE(H5Pset_chunk(plist, 2, chunk), 0);
    hid_t dset = H5Dcreate2(file, "/q_rad", H5T_IEEE_F64LE, space, H5P_DEFAULT, plist, H5P_DEFAULT);
    ASSERT_GE(dset, 0);
    ASSERT_GE(H5Dclose(dset), 0);
    ASSERT_GE(H5Pclose(plist), 0);
    ASSERT_GE(H5Sclose(space), 0);
    ASSERT_GE(H5Fclose(file), 0);
  }
  Reader r = Reader::Open(path);
  const std::string e = DataErrorOf([&] { r.ReadMatrix("/q_rad", 3); });
  EXPECT_TRUE(
      HasSubstr(e, "huge.h5: /q_rad: the dataset declares [10000000000, 3], more than the 2^30 values"))
      << e;
}

// --- groups and listing
// --------------------------------------------------------------------------------------

TEST_F(Hdf5Test, NaturalLessOrdersNumbersByValue) {
  EXPECT_TRUE(NaturalLess("demo_2", "demo_10"));
  EXPECT_FALSE(NaturalLess("demo_10", "demo_2"));
  EXPECT_TRUE(NaturalLess("demo_9", "demo_10a"));
  EXPECT_TRUE(NaturalLess("a", "b"));
  EXPECT_TRUE(NaturalLess("demo", "demo_1"));
  EXPECT_TRUE(NaturalLess("demo_01", "demo_1"));  // equal numbers: byte order decides, so the order is total
  EXPECT_FALSE(NaturalLess("demo_1", "demo_01"));
  EXPECT_FALSE(NaturalLess("demo_3", "demo_3"));
  EXPECT_TRUE(NaturalLess("demo_1", "demo_01a"));  // a name that ends where the other goes on comes first
  EXPECT_TRUE(NaturalLess("x99999999999999999999", "x100000000000000000000"));  // beyond 64 bits
}

TEST_F(Hdf5Test, ListReturnsTheChildrenOfAGroupInNaturalOrder) {
  std::string path = PathOf("list.h5");
  Writer w = Writer::Create(path);
  for (int i : {10, 2, 1, 11, 3}) w.Group("/data/demo_" + std::to_string(i));
  w.WriteVector("/data/mask", {1.0});
  w.Commit();

  Reader r = Reader::Open(path);
  EXPECT_EQ(r.List("/data"),
            (std::vector<std::string>{"demo_1", "demo_2", "demo_3", "demo_10", "demo_11", "mask"}));
  EXPECT_EQ(r.List("/"), (std::vector<std::string>{"data"}));
  EXPECT_TRUE(r.List("/data/demo_1").empty());
  EXPECT_TRUE(HasSubstr(DataErrorOf([&] { r.List("/data/mask"); }), "expected a group, found a dataset"));
  EXPECT_TRUE(HasSubstr(DataErrorOf([&] { r.List("/nothing"); }), "no such group"));
}

TEST_F(Hdf5Test, GroupCreatesIntermediateGroupsAndAcceptsAnExistingOne) {
  std::string path = PathOf("groups.h5");
  Writer w = Writer::Create(path);
  w.Group("/a/b/c");
  w.Group("/a/b");                 // exists: nothing to do
  w.WriteVector("/x/y/z", {1.0});  // datasets create their parents too
  EXPECT_TRUE(HasSubstr(IoErrorOf([&] { w.Group("/x/y/z"); }), "the path is a dataset"));
  w.Commit();

  Reader r = Reader::Open(path);
  EXPECT_TRUE(r.Exists("/a/b/c"));
  EXPECT_TRUE(r.IsGroup("/a/b"));
  EXPECT_TRUE(r.IsGroup("/"));
  EXPECT_TRUE(r.Exists("x/y/z"));
  EXPECT_FALSE(r.IsGroup("/x/y/z"));
  EXPECT_FALSE(r.Exists("/a/b/d"));
  EXPECT_FALSE(r.Exists("/x/y/z/w"));  // below a dataset
  EXPECT_FALSE(r.Exists("/nothing/at/all"));
}

TEST_F(Hdf5Test, MovedWritersAndReadersKeepWorking) {
  std::string path = PathOf("moved.h5");
  Writer a = Writer::Create(path);
  Writer b = std::move(a);
  b.WriteInts("/i", {1, 2});
  b.Commit();
  Reader r1 = Reader::Open(path);
  Reader r2 = std::move(r1);
  EXPECT_EQ(r2.ReadInts("/i"), (std::vector<std::int64_t>{1, 2}));
}

// --- atomic writing
// ------------------------------------------------------------------------------------------

TEST_F(Hdf5Test, AWriterDestroyedWithoutCommitLeavesNoFile) {
  std::string path = PathOf("never.h5");
  {
    Writer w = Writer::Create(path);
    w.WriteVector("/v", {1.0, 2.0});
    EXPECT_FALSE(fs::exists(path));
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_TRUE(DirEntries().empty()) << "leftover: " << DirEntries().front();
}

TEST_F(Hdf5Test, AWriterDestroyedWithoutCommitKeepsTheExistingTargetUnchanged) {
  std::string path = PathOf("kept.h5");
  WriteText(path, "the previous file");
  {
    Writer w = Writer::Create(path);
    w.WriteVector("/v", {1.0, 2.0});
    EXPECT_EQ(ReadAll(path), "the previous file");
  }
  EXPECT_EQ(ReadAll(path), "the previous file");
  EXPECT_EQ(DirEntries(), (std::vector<std::string>{"kept.h5"}));
}

TEST_F(Hdf5Test, CommitReplacesTheExistingTarget) {
  std::string path = PathOf("replaced.h5");
  WriteText(path, "the previous file");
  Writer w = Writer::Create(path);
  w.WriteVector("/v", {1.0, 2.0});
  EXPECT_EQ(ReadAll(path), "the previous file");
  w.Commit();
  EXPECT_EQ(Reader::Open(path).ReadVector("/v"), (std::vector<double>{1.0, 2.0}));
  EXPECT_EQ(DirEntries(), (std::vector<std::string>{"replaced.h5"}));
}

TEST_F(Hdf5Test, WriteFailuresAreIoErrors) {
  EXPECT_TRUE(HasSubstr(IoErrorOf([&] { Writer::Create(PathOf("no/such/dir/x.h5")); }), "cannot create"));
  std::string path = PathOf("w.h5");
  Writer w = Writer::Create(path);
  w.WriteVector("/v", {1.0});
  std::string twice = IoErrorOf([&] { w.WriteVector("/v", {2.0}); });
  EXPECT_TRUE(HasSubstr(twice, path));
  EXPECT_TRUE(HasSubstr(twice, "/v: cannot create a dataset: the path is already a dataset"));
  EXPECT_TRUE(
      HasSubstr(IoErrorOf([&] { w.SetAttr("/missing", "unit", std::string("s")); }), "no object /missing"));
  EXPECT_TRUE(HasSubstr(IoErrorOf([&] { w.WriteVector("/v/below", {1.0}); }),
                        "/v/below: cannot create a dataset: /v is a dataset"));
  EXPECT_TRUE(HasSubstr(IoErrorOf([&] { w.Group("/v/below/group"); }),
                        "/v/below/group: cannot create a group: /v is a dataset"));
  w.Commit();  // the failures above left the file usable
  EXPECT_EQ(Reader::Open(path).ReadVector("/v"), (std::vector<double>{1.0}));
}

// --- bad input files
// -----------------------------------------------------------------------------------------

TEST_F(Hdf5Test, OpeningAMissingFileSaysNoSuchFile) {
  std::string path = PathOf("missing.h5");
  std::string msg = DataErrorOf([&] { Reader::Open(path); });
  EXPECT_TRUE(HasSubstr(msg, path));
  EXPECT_TRUE(HasSubstr(msg, "no such file"));
}

TEST_F(Hdf5Test, OpeningADirectorySaysItIsADirectory) {
  EXPECT_TRUE(HasSubstr(DataErrorOf([&] { Reader::Open(dir_.string()); }), "is a directory"));
}

TEST_F(Hdf5Test, OpeningAnEmptyFileSaysItIsEmpty) {
  std::string path = PathOf("empty.h5");
  WriteText(path, "");
  EXPECT_TRUE(HasSubstr(DataErrorOf([&] { Reader::Open(path); }), "empty file"));
}

TEST_F(Hdf5Test, OpeningATextFileSaysItIsNotHdf5) {
  std::string path = PathOf("notes.h5");
  WriteText(path, "time,q\n0,1\n");
  std::string msg = DataErrorOf([&] { Reader::Open(path); });
  EXPECT_TRUE(HasSubstr(msg, path));
  EXPECT_TRUE(HasSubstr(msg, "not an HDF5 file"));
}

TEST_F(Hdf5Test, OpeningATruncatedHdf5FileSaysItCannotBeOpened) {
  std::string path = PathOf("truncated.h5");
  {
    Writer w = Writer::Create(path);
    std::vector<double> v(5000, 1.0);
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = std::sqrt(static_cast<double>(i));
    w.WriteVector("/v", v);
    w.Commit();
  }
  ASSERT_NO_THROW(Reader::Open(path));
  fs::resize_file(path, fs::file_size(path) / 2);
  std::string msg = DataErrorOf([&] { Reader::Open(path); });
  EXPECT_TRUE(HasSubstr(msg, path));
  EXPECT_TRUE(HasSubstr(msg, "cannot open as HDF5 (truncated or corrupt?)"));
}

TEST_F(Hdf5Test, AMissingDatasetNamesTheFileThePathAndWhatIsThere) {
  std::string path = WriteSmallRecording("rec.h5");
  Reader r = Reader::Open(path);
  std::string msg = DataErrorOf([&] { r.ReadVector("/data/demo_3/replica/q"); });
  EXPECT_TRUE(HasSubstr(msg, path + ": /data/demo_3/replica/q: no such dataset"));
  EXPECT_TRUE(HasSubstr(msg, "dq, tau"));
  std::string deeper = DataErrorOf([&] { r.ReadMatrix("/data/demo_9/replica/q"); });
  EXPECT_TRUE(HasSubstr(deeper, "/data/demo_9 does not exist"));
  EXPECT_TRUE(
      HasSubstr(DataErrorOf([&] { r.ReadVector("/data/demo_3"); }), "expected a dataset, found a group"));
  EXPECT_TRUE(HasSubstr(DataErrorOf([&] { r.Shape("/nope"); }), "no such dataset"));
}

TEST_F(Hdf5Test, AWrongShapeNamesTheExpectedAndTheFoundShapes) {
  std::string path = PathOf("shape.h5");
  std::vector<double> values(400, 0.5);
  Writer w = Writer::Create(path);
  w.WriteMatrix("/data/demo_3/replica/x", values.data(), 100, 4);
  w.WriteVector("/t", std::vector<double>(100, 0.0));
  w.SetAttr("/", "pair", std::vector<double>{1.0, 2.0});
  w.Commit();

  Reader r = Reader::Open(path);
  std::string cols = DataErrorOf([&] { r.ReadMatrix("/data/demo_3/replica/x", 3); });
  EXPECT_TRUE(HasSubstr(cols, path + ": /data/demo_3/replica/x: expected shape [N, 3], got [100, 4]"));
  EXPECT_TRUE(HasSubstr(DataErrorOf([&] { r.ReadMatrix("/t"); }), "expected shape [N, M], got [100]"));
  EXPECT_TRUE(HasSubstr(DataErrorOf([&] { r.ReadVector("/data/demo_3/replica/x"); }),
                        "expected shape [N], got [100, 4]"));
  EXPECT_TRUE(HasSubstr(DataErrorOf([&] { r.ReadVector("/t", 50); }), "expected shape [50], got [100]"));
  EXPECT_TRUE(HasSubstr(DataErrorOf([&] { r.ReadInts("/data/demo_3/replica/x"); }), "expected shape [N]"));
  EXPECT_TRUE(
      HasSubstr(DataErrorOf([&] { r.AttrDouble("/", "pair"); }), "/pair: expected a single value, got [2]"));
}

TEST_F(Hdf5Test, AWrongTypeNamesTheExpectedAndTheFoundTypes) {
  std::string path = PathOf("types.h5");
  Writer w = Writer::Create(path);
  w.WriteVector("/v", {1.0});
  w.WriteStrings("/s", {"a"});
  w.WriteInts("/i", {1, 300});
  w.SetAttr("/", "n", std::int64_t{3});
  w.SetAttr("/", "x", 0.5);
  w.Commit();

  Reader r = Reader::Open(path);
  EXPECT_TRUE(
      HasSubstr(DataErrorOf([&] { r.ReadInts("/v"); }), "/v: expected an integer dataset, got float64"));
  EXPECT_TRUE(HasSubstr(DataErrorOf([&] { r.ReadVector("/s"); }),
                        "/s: expected a floating-point dataset, got a variable-length string"));
  EXPECT_TRUE(
      HasSubstr(DataErrorOf([&] { r.ReadVector("/i"); }), "expected a floating-point dataset, got int64"));
  EXPECT_TRUE(HasSubstr(DataErrorOf([&] { r.ReadStrings("/v"); }), "expected a string dataset, got float64"));
  EXPECT_TRUE(
      HasSubstr(DataErrorOf([&] { r.ReadBytes("/i"); }), "expected bytes in [0, 255], got 300 at index 1"));
  EXPECT_TRUE(
      HasSubstr(DataErrorOf([&] { r.AttrString("/", "n"); }), "/n: expected a string attribute, got int64"));
  EXPECT_TRUE(
      HasSubstr(DataErrorOf([&] { r.AttrInt("/", "x"); }), "/x: expected an integer attribute, got float64"));
}

TEST_F(Hdf5Test, AMissingAttributeNamesTheObjectAndTheAttributesItHas) {
  std::string path = WriteSmallRecording("rec.h5");
  Reader r = Reader::Open(path);
  std::string msg = DataErrorOf([&] { r.AttrInt("/data/demo_3", "seed"); });
  EXPECT_TRUE(HasSubstr(msg, path + ": /data/demo_3/seed: no such attribute"));
  EXPECT_TRUE(HasSubstr(msg, "task, trial"));
  EXPECT_TRUE(HasSubstr(DataErrorOf([&] { r.AttrString("/", "tempo_kind"); }), "/ has no attributes"));
  EXPECT_TRUE(
      HasSubstr(DataErrorOf([&] { r.AttrDouble("/data/demo_4", "seed"); }), "/data/demo_4: no such object"));
}

// --- headers
// -------------------------------------------------------------------------------------------------

TEST_F(Hdf5Test, AHeaderWrittenByWriteHeaderPassesCheckHeader) {
  std::string path = PathOf("header.h5");
  Writer w = Writer::Create(path);
  WriteHeader(w, "recording", 1);
  w.Commit();
  Reader r = Reader::Open(path);
  EXPECT_NO_THROW(CheckHeader(r, "recording", 1));
  EXPECT_EQ(r.AttrString("/", "tempo_kind"), "recording");
  EXPECT_EQ(r.AttrInt("/", "tempo_schema_version"), 1);
  EXPECT_EQ(r.AttrString("/", "tempo_version"), ToolVersion());
}

TEST_F(Hdf5Test, CheckHeaderRejectsAFileOfAnotherKind) {
  std::string path = PathOf("dataset.h5");
  Writer w = Writer::Create(path);
  WriteHeader(w, "dataset", 1);
  w.Commit();
  std::string msg = DataErrorOf([&] { CheckHeader(Reader::Open(path), "recording", 1); });
  EXPECT_TRUE(HasSubstr(msg, path + ": /tempo_kind: expected a tempo recording file, got 'dataset'"));
}

TEST_F(Hdf5Test, CheckHeaderRejectsAnotherSchemaVersion) {
  std::string path = PathOf("v2.h5");
  Writer w = Writer::Create(path);
  WriteHeader(w, "recording", 2);
  w.Commit();
  std::string msg = DataErrorOf([&] { CheckHeader(Reader::Open(path), "recording", 1); });
  EXPECT_TRUE(HasSubstr(msg, path + ": /tempo_schema_version: schema version 2"));
  EXPECT_TRUE(HasSubstr(msg, "this tempo reads 1"));
  EXPECT_TRUE(HasSubstr(msg, ToolVersion()));
}

TEST_F(Hdf5Test, CheckHeaderRejectsAFileWithoutAHeader) {
  std::string path = WriteSmallRecording("plain.h5");
  std::string msg = DataErrorOf([&] { CheckHeader(Reader::Open(path), "recording", 1); });
  EXPECT_TRUE(HasSubstr(msg, "not a tempo file (no tempo_kind attribute)"));
}

}  // namespace
}  // namespace tempo::h5
