#include "engine/io/file_io.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include "engine/io/npz.h"
#include "tests/test_util.h"

namespace mojo::engine {
namespace {

TEST(ReadFile, PlainAndGzipAreTheSame) {
  test::TempDir dir;
  std::string text = "HIERARCHY\nROOT x\n";
  for (int i = 0; i < 2000; ++i) text += "1 2 3 4 5 6\n";
  test::writeFile(dir.file("a.bvh"), text);
  test::writeFile(dir.file("a.bvh.gz"), test::gzipBytes(text));
  auto plain = readFile(dir.file("a.bvh"));
  auto gz = readFile(dir.file("a.bvh.gz"));
  ASSERT_TRUE(plain.ok() && gz.ok());
  EXPECT_EQ(*plain, text);
  EXPECT_EQ(*gz, text);
}

TEST(ReadFile, ConcatenatedGzipMembers) {
  std::string both = test::gzipBytes("first ") + test::gzipBytes("second");
  auto out = gunzip(both, "x.gz");
  ASSERT_TRUE(out.ok()) << out.error().message();
  EXPECT_EQ(*out, "first second");
}

TEST(ReadFile, TruncatedGzipIsAnError) {
  std::string gz = test::gzipBytes(std::string(10000, 'a') + "tail");
  auto out = gunzip(gz.substr(0, gz.size() / 2), "half.gz");
  ASSERT_FALSE(out.ok());
  EXPECT_NE(out.error().message().find("half.gz"), std::string::npos);
  EXPECT_NE(out.error().message().find("truncated"), std::string::npos);
}

TEST(ReadFile, CorruptGzipIsAnError) {
  std::string gz = test::gzipBytes(std::string(5000, 'b'));
  for (std::size_t i = 12; i < gz.size() - 8; i += 7) gz[i] = static_cast<char>(gz[i] ^ 0x5a);
  auto out = gunzip(gz, "bad.gz");
  ASSERT_FALSE(out.ok());
  EXPECT_NE(out.error().message().find("bad.gz"), std::string::npos);
}

TEST(ReadFile, GzipBombIsRefused) {
  std::string gz = test::gzipBytes(std::string(1 << 20, '\0'));
  ReadOptions options;
  options.max_decompressed_bytes = 1000;
  auto out = gunzip(gz, "bomb.gz", options);
  ASSERT_FALSE(out.ok());
  EXPECT_NE(out.error().message().find("limit"), std::string::npos);
  // The default for mocap text: 136 MiB of zeros (a 140 KB file) is refused while inflating.
  test::TempDir dir;
  test::writeFile(dir.file("bomb.bvh.gz"), test::gzipBytes(std::string(136u << 20, '\0')));
  auto big = readFile(dir.file("bomb.bvh.gz"));
  ASSERT_FALSE(big.ok());
  EXPECT_NE(big.error().message().find("bomb.bvh.gz"), std::string::npos);
  EXPECT_NE(big.error().message().find("128 MiB"), std::string::npos) << big.error().message();
}

TEST(ReadFile, MissingFileNamesThePath) {
  auto out = readFile("/nonexistent/dir/clip.bvh");
  ASSERT_FALSE(out.ok());
  EXPECT_NE(out.error().message().find("/nonexistent/dir/clip.bvh"), std::string::npos);
}

TEST(WriteFileAtomic, ReplacesAndLeavesNoTemporary) {
  test::TempDir dir;
  std::string path = dir.file("out.txt");
  ASSERT_TRUE(writeFileAtomic(path, "one").ok());
  ASSERT_TRUE(writeFileAtomic(path, "two").ok());
  EXPECT_EQ(*readFile(path), "two");
  int files = 0;
  for (auto& e : std::filesystem::directory_iterator(dir.path())) (void)e, ++files;
  EXPECT_EQ(files, 1);
  EXPECT_FALSE(writeFileAtomic(dir.file("no/such/dir/x"), "y").ok());
  // A symlink planted at the old predictable temporary name is not followed.
  const std::string victim = dir.file("victim.txt");
  test::writeFile(victim, "keep");
  std::filesystem::create_symlink(victim, path + ".tmp-" + std::to_string(::getpid()));
  ASSERT_TRUE(writeFileAtomic(path, "three").ok());
  EXPECT_EQ(*readFile(victim), "keep");
  EXPECT_EQ(*readFile(path), "three");
}

TEST(FormatExtension, IgnoresGz) {
  EXPECT_EQ(formatExtension("a/b/01_01.BVH.gz"), "bvh");
  EXPECT_EQ(baseNameWithoutGz("a/b/01_01.bvh.gz"), "01_01.bvh");
  EXPECT_EQ(formatExtension("noext"), "");
}

// Beyond 64 MiB a file may inflate only 20-fold, whatever the kind's ceiling: an .npz.gz (4 GiB
// ceiling) of 80 MiB of zeros (~80 KB) is refused after inflating 64 MiB, and a deflated npz
// member of 80 MiB of zeros is refused from its directory entry before anything is allocated;
// 8 MiB of zeros (under the floor) still read.
TEST(ReadFile, ExpansionBeyondTheFloorIsBoundedByTheCompressedSize) {
  EXPECT_EQ(decompressionLimit(1000, std::uint64_t(4) << 30), std::uint64_t(64) << 20);
  EXPECT_EQ(decompressionLimit(std::uint64_t(10) << 20, std::uint64_t(4) << 30), std::uint64_t(200)
                                                                                     << 20);
  EXPECT_EQ(decompressionLimit(std::uint64_t(1) << 30, std::uint64_t(4) << 30), std::uint64_t(4)
                                                                                    << 30);
  test::TempDir dir;
  const std::string zeros(80u << 20, '\0');
  test::writeFile(dir.file("bomb.npz.gz"), test::gzipBytes(zeros));
  auto npz = NpzFile::read(dir.file("bomb.npz.gz"));
  ASSERT_FALSE(npz.ok());
  EXPECT_NE(npz.error().message().find("64 MiB"), std::string::npos) << npz.error().message();
  NpzFile big;
  big.set("zeros", makeNpyArray(std::vector<float>(20u << 20, 0.0f), {20 << 20}));
  ASSERT_TRUE(big.write(dir.file("member.npz"), /*compress=*/true).ok());
  auto member = NpzFile::read(dir.file("member.npz"));
  ASSERT_FALSE(member.ok());
  EXPECT_NE(member.error().message().find("zip bomb"), std::string::npos)
      << member.error().message();
  NpzFile small;
  small.set("zeros", makeNpyArray(std::vector<float>(2u << 20, 0.0f), {2 << 20}));
  ASSERT_TRUE(small.write(dir.file("small.npz"), true).ok());
  EXPECT_TRUE(NpzFile::read(dir.file("small.npz")).ok());
}

}  // namespace
}  // namespace mojo::engine
