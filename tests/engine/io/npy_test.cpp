#include "engine/io/npy.h"

#include <gtest/gtest.h>

#include <cstring>

#include "engine/io/npz.h"
#include "engine/io/zip_archive.h"

namespace mojo::engine {
namespace {

std::string npyBytes(const std::string& header_dict, const std::string& payload, int version = 1) {
  std::string header = header_dict;
  std::size_t prefix = version == 1 ? 10 : 12;
  std::size_t total = prefix + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header += '\n';
  std::string out = "\x93NUMPY";
  out += static_cast<char>(version);
  out += '\0';
  std::size_t n = header.size();
  out += static_cast<char>(n & 0xff);
  out += static_cast<char>((n >> 8) & 0xff);
  if (version > 1) out += std::string(2, '\0');
  return out + header + payload;
}

std::string doubles(std::initializer_list<double> v) {
  std::string s(v.size() * 8, '\0');
  std::memcpy(s.data(), std::data(v), s.size());
  return s;
}

TEST(Npy, RoundTripThroughSerialize) {
  NpyArray a = makeNpyArray(std::vector<double>{1, 2, 3, 4, 5, 6}, {2, 3});
  auto b = parseNpy(serializeNpy(a), "x.npy");
  ASSERT_TRUE(b.ok()) << b.error().message();
  EXPECT_EQ(b->shape, (std::vector<std::int64_t>{2, 3}));
  EXPECT_EQ(b->toDoubles(), (std::vector<double>{1, 2, 3, 4, 5, 6}));
  NpyArray s = makeNpyString("neutral");
  auto t = parseNpy(serializeNpy(s), "s.npy");
  ASSERT_TRUE(t.ok());
  EXPECT_TRUE(t->shape.empty());
  EXPECT_EQ(t->toStrings(), (std::vector<std::string>{"neutral"}));
}

TEST(Npy, KeysInAnyOrderAndVersion2) {
  auto a = parseNpy(
      npyBytes("{'shape': (2,), 'fortran_order': False, 'descr': '<f8'}", doubles({1.5, -2})),
      "k.npy");
  ASSERT_TRUE(a.ok()) << a.error().message();
  EXPECT_EQ(a->toDoubles(), (std::vector<double>{1.5, -2}));
  auto b = parseNpy(
      npyBytes("{'descr': '<f8', 'fortran_order': False, 'shape': (1,), }", doubles({7}), 2),
      "v2.npy");
  ASSERT_TRUE(b.ok()) << b.error().message();
  EXPECT_EQ(b->toDoubles()[0], 7);
}

TEST(Npy, FortranOrderIsTransposed) {
  // Column-major 2x3 of [[0,1,2],[3,4,5]] is stored 0,3,1,4,2,5.
  auto a = parseNpy(npyBytes("{'descr': '<f8', 'fortran_order': True, 'shape': (2, 3), }",
                             doubles({0, 3, 1, 4, 2, 5})),
                    "f.npy");
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->toDoubles(), (std::vector<double>{0, 1, 2, 3, 4, 5}));
}

TEST(Npy, BigEndianIsSwapped) {
  std::string be = doubles({2.0});
  std::reverse(be.begin(), be.end());
  auto a =
      parseNpy(npyBytes("{'descr': '>f8', 'fortran_order': False, 'shape': (1,), }", be), "be.npy");
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->toDoubles()[0], 2.0);
}

TEST(Npy, ErrorsAreClear) {
  auto expectError = [](const std::string& bytes, const std::string& fragment) {
    auto a = parseNpy(bytes, "bad.npy");
    ASSERT_FALSE(a.ok()) << "expected an error containing " << fragment;
    EXPECT_NE(a.error().message().find(fragment), std::string::npos) << a.error().message();
    EXPECT_NE(a.error().message().find("bad.npy"), std::string::npos);
  };
  expectError("not numpy at all", "magic");
  expectError(
      npyBytes("{'descr': '<f8', 'fortran_order': False, 'shape': (4,), }", doubles({1, 2})),
      "truncated");
  expectError(
      npyBytes("{'descr': '<c16', 'fortran_order': False, 'shape': (1,), }", doubles({1, 2})),
      "unsupported dtype");
  expectError(npyBytes("{'descr': '|O', 'fortran_order': False, 'shape': (1,), }", doubles({1})),
              "object arrays");
  expectError(
      npyBytes("{'descr': [('a', '<f8')], 'fortran_order': False, 'shape': (1,), }", doubles({1})),
      "structured");
  expectError(
      npyBytes(
          "{'descr': '<f8', 'fortran_order': False, 'shape': (1099511627776, 1099511627776), }",
          ""),
      "absurd");
  expectError(npyBytes("{'descr': '<f8', 'fortran_order': Maybe, 'shape': (1,), }", doubles({1})),
              "fortran_order");
  expectError(npyBytes("{'descr': '<f8', 'shape': (1,), }", doubles({1})), "lacks");
  std::string v9 =
      npyBytes("{'descr': '<f8', 'fortran_order': False, 'shape': (1,), }", doubles({1}));
  v9[6] = 9;
  expectError(v9, "version 9");
}

TEST(Npz, StoredArchiveRoundTripAndMissingKey) {
  NpzFile npz;
  npz.set("a", makeNpyArray(std::vector<double>{1, 2}, {2}));
  npz.set("b", makeNpyArray(std::vector<std::int64_t>{5}, {}));
  auto back = NpzFile::parse(npz.serialize(), "t.npz");
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_EQ(back->keys(), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(back->get("b")->toInt64()[0], 5);
  auto missing = back->get("c");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message().find("'c'"), std::string::npos);
  EXPECT_NE(missing.error().message().find("a, b"), std::string::npos);
}

TEST(Npz, CompressedArchiveRoundTrip) {
  NpzFile npz;
  npz.set("zeros", makeNpyArray(std::vector<double>(5000, 0.0), {5000}));
  npz.set("s", makeNpyString("hello"));
  std::string packed = npz.serialize(true);
  EXPECT_LT(packed.size(), npz.serialize(false).size() / 10);
  auto back = NpzFile::parse(packed, "c.npz");
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_EQ(back->get("zeros")->toDoubles(), std::vector<double>(5000, 0.0));
  EXPECT_EQ(back->get("s")->toStrings()[0], "hello");
}

TEST(Npz, CorruptCrcAndTruncation) {
  NpzFile npz;
  npz.set("a", makeNpyArray(std::vector<double>{1, 2, 3}, {3}));
  std::string bytes = npz.serialize();
  std::string flipped = bytes;
  flipped[100] = static_cast<char>(flipped[100] ^ 1);  // inside the member data
  auto bad = NpzFile::parse(flipped, "crc.npz");
  ASSERT_FALSE(bad.ok());
  auto cut = NpzFile::parse(bytes.substr(0, bytes.size() - 30), "cut.npz");
  ASSERT_FALSE(cut.ok());
  EXPECT_NE(cut.error().message().find("cut.npz"), std::string::npos);
  EXPECT_FALSE(NpzFile::parse("", "empty.npz").ok());
}

// A ZIP64 archive written by hand: 0xFFFFFFFF sizes in the local and central headers with the
// real sizes in ZIP64 extra fields, and a ZIP64 end record with its locator.
TEST(Npz, Zip64ArchiveWithForcedExtraFields) {
  std::string member = serializeNpy(makeNpyArray(std::vector<double>{4, 5}, {2}));
  auto put = [](std::string* o, std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) *o += static_cast<char>((v >> (8 * i)) & 0xff);
  };
  std::string zip = buildStoredZip({{"x.npy", member}});
  std::uint32_t crc = static_cast<std::uint32_t>(
      static_cast<unsigned char>(zip[14]) | (static_cast<unsigned char>(zip[15]) << 8) |
      (static_cast<unsigned char>(zip[16]) << 16) |
      (static_cast<std::uint32_t>(static_cast<unsigned char>(zip[17])) << 24));
  std::string name = "x.npy", out;
  // Local header with ZIP64 extra (uncompressed, compressed).
  put(&out, 0x04034b50, 4);
  put(&out, 45, 2);
  put(&out, 0, 2);
  put(&out, 0, 2);
  put(&out, 0, 4);
  put(&out, crc, 4);
  put(&out, 0xFFFFFFFF, 4);
  put(&out, 0xFFFFFFFF, 4);
  put(&out, name.size(), 2);
  put(&out, 20, 2);
  out += name;
  put(&out, 1, 2);
  put(&out, 16, 2);
  put(&out, member.size(), 8);
  put(&out, member.size(), 8);
  out += member;
  std::uint64_t cd = out.size();
  std::string central;
  put(&central, 0x02014b50, 4);
  put(&central, 45, 2);
  put(&central, 45, 2);
  put(&central, 0, 2);
  put(&central, 0, 2);
  put(&central, 0, 4);
  put(&central, crc, 4);
  put(&central, 0xFFFFFFFF, 4);
  put(&central, 0xFFFFFFFF, 4);
  put(&central, name.size(), 2);
  put(&central, 28, 2);
  put(&central, 0, 2);
  put(&central, 0, 2);
  put(&central, 0, 2);
  put(&central, 0, 4);
  put(&central, 0xFFFFFFFF, 4);
  central += name;
  put(&central, 1, 2);
  put(&central, 24, 2);
  put(&central, member.size(), 8);
  put(&central, member.size(), 8);
  put(&central, 0, 8);
  out += central;
  std::uint64_t z64 = out.size();
  put(&out, 0x06064b50, 4);
  put(&out, 44, 8);
  put(&out, 45, 2);
  put(&out, 45, 2);
  put(&out, 0, 4);
  put(&out, 0, 4);
  put(&out, 1, 8);
  put(&out, 1, 8);
  put(&out, central.size(), 8);
  put(&out, cd, 8);
  put(&out, 0x07064b50, 4);
  put(&out, 0, 4);
  put(&out, z64, 8);
  put(&out, 1, 4);
  put(&out, 0x06054b50, 4);
  put(&out, 0, 2);
  put(&out, 0, 2);
  put(&out, 0xFFFF, 2);
  put(&out, 0xFFFF, 2);
  put(&out, 0xFFFFFFFF, 4);
  put(&out, 0xFFFFFFFF, 4);
  put(&out, 0, 2);
  auto npz = NpzFile::parse(out, "zip64.npz");
  ASSERT_TRUE(npz.ok()) << npz.error().message();
  EXPECT_EQ(npz->get("x")->toDoubles(), (std::vector<double>{4, 5}));
}

}  // namespace
}  // namespace mojo::engine
