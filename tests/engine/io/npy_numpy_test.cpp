// Reads files written by numpy itself (Debian python3-numpy) in every variant.
#include <gtest/gtest.h>

#include <cstdlib>

#include "engine/io/file_io.h"
#include "engine/io/npy.h"
#include "engine/io/npz.h"
#include "tests/test_util.h"

namespace mojo::engine {
namespace {

class NumpyFiles : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir();
    std::string python = MOJO_PYTHON3;
    if (python.empty()) return;
    std::string cmd = python + " -c 'import numpy' 2>/dev/null";
    if (std::system(cmd.c_str()) != 0) return;
    cmd = python + " " + std::string(MOJO_SOURCE_DIR) + "/tests/engine/io/make_npy_fixtures.py " +
          dir_->path().string() + " > /dev/null";
    available_ = std::system(cmd.c_str()) == 0;
  }
  static void TearDownTestSuite() { delete dir_; }
  void SetUp() override {
    if (!available_) GTEST_SKIP() << "python3 with numpy (Debian python3-numpy) is not installed";
  }
  static NpyArray load(const std::string& name) {
    auto bytes = readFile(dir_->file(name));
    EXPECT_TRUE(bytes.ok());
    auto a = parseNpy(*bytes, name);
    EXPECT_TRUE(a.ok()) << (a.ok() ? "" : a.error().message());
    return a.ok() ? *a : NpyArray{};
  }
  static test::TempDir* dir_;
  static bool available_;
};
test::TempDir* NumpyFiles::dir_ = nullptr;
bool NumpyFiles::available_ = false;

TEST_F(NumpyFiles, EveryNumericDtype) {
  for (const char* name : {"le_f8", "le_f4", "le_f2", "le_i8", "le_i4", "le_i2", "na_i1", "le_u8",
                           "le_u4", "le_u2", "na_u1", "be_f8", "be_i4", "be_u2"}) {
    NpyArray a = load(std::string("arange_") + name + ".npy");
    ASSERT_EQ(a.shape, (std::vector<std::int64_t>{3, 4})) << name;
    auto v = a.toDoubles();
    for (int i = 0; i < 12; ++i) EXPECT_EQ(v[i], i) << name;
  }
  EXPECT_EQ(load("bool.npy").toDoubles(), (std::vector<double>{1, 0, 1}));
}

TEST_F(NumpyFiles, FortranOrderAndVersions) {
  auto f = load("fortran.npy").toDoubles();
  ASSERT_EQ(f.size(), 24u);
  for (int i = 0; i < 24; ++i) EXPECT_EQ(f[i], i);
  EXPECT_EQ(load("fortran_i4.npy").toInt64(), (std::vector<std::int64_t>{0, 1, 2, 3, 4, 5}));
  for (const char* v : {"v2.npy", "v3.npy"}) {
    auto a = load(v).toDoubles();
    ASSERT_EQ(a.size(), 12u) << v;
    EXPECT_EQ(a[11], 11);
  }
}

TEST_F(NumpyFiles, StringsScalarsAndEmpty) {
  EXPECT_EQ(load("unicode.npy").toStrings(),
            (std::vector<std::string>{"ab", "xyz", "\xc3\xa9t\xc3\xa9"}));
  EXPECT_EQ(load("bytes.npy").toStrings(), (std::vector<std::string>{"abc", "defghij"}));
  EXPECT_EQ(load("scalar_string.npy").toStrings(), (std::vector<std::string>{"female"}));
  EXPECT_EQ(load("scalar_bytes.npy").toStrings(), (std::vector<std::string>{"male"}));
  NpyArray s = load("scalar_float.npy");
  EXPECT_TRUE(s.shape.empty());
  EXPECT_EQ(s.toDoubles(), (std::vector<double>{3.5}));
  NpyArray e = load("empty.npy");
  EXPECT_EQ(e.shape, (std::vector<std::int64_t>{0, 3}));
  EXPECT_TRUE(e.toDoubles().empty());
}

TEST_F(NumpyFiles, ObjectArrayIsAnErrorAlone) {
  auto bytes = readFile(dir_->file("object.npy"));
  auto a = parseNpy(*bytes, "object.npy");
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.error().message().find("object"), std::string::npos);
}

TEST_F(NumpyFiles, StoredAndCompressedNpzSkipObjects) {
  for (const char* name : {"stored.npz", "compressed.npz"}) {
    auto npz = NpzFile::read(dir_->file(name));
    ASSERT_TRUE(npz.ok()) << npz.error().message();
    EXPECT_EQ(npz->keys(), (std::vector<std::string>{"betas", "dmpls", "gender", "mocap_framerate",
                                                     "poses", "trans"}))
        << name;
    ASSERT_EQ(npz->skipped().size(), 1u);
    EXPECT_NE(npz->skipped()[0].find("obj"), std::string::npos);
    EXPECT_FALSE(npz->get("obj").ok());
    auto poses = npz->get("poses")->toDoubles();
    ASSERT_EQ(poses.size(), 312u);
    EXPECT_DOUBLE_EQ(poses[311], 0.311);
    EXPECT_EQ(npz->get("gender")->toStrings()[0], "male");
    EXPECT_EQ(npz->get("mocap_framerate")->toDoubles()[0], 120.0);
  }
}

TEST_F(NumpyFiles, GzippedNpzReadsTransparently) {
  auto bytes = readFile(dir_->file("compressed.npz"));
  test::writeFile(dir_->file("again.npz.gz"), test::gzipBytes(*bytes));
  auto npz = NpzFile::read(dir_->file("again.npz.gz"));
  ASSERT_TRUE(npz.ok()) << npz.error().message();
  EXPECT_TRUE(npz->has("poses"));
}

}  // namespace
}  // namespace mojo::engine
