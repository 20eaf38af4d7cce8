#include "engine/motion/motion_dataset.h"

#include <gtest/gtest.h>

#include <cmath>

#include "engine/io/npz.h"
#include "tests/test_util.h"

namespace mojo::engine {
namespace {

MotionDataset tinyDataset() {
  MotionDataset d;
  d.body_model = "body.npz";
  d.body_model_hash = fnv1a64Hex("abc");
  d.num_joints = 2;
  d.num_shapes = 1;
  d.past_frames = 1;
  d.future_frames = 2;
  d.layouts = {{"L", {"A", "B"}}};
  d.joint_names = {"pelvis"};
  d.clips.push_back(DatasetClip{});
  d.clips[0].path = "c.bvh";
  d.clips[0].split = "train";
  d.skipped = {{"x.bvh", "too short: 3 frames"}};
  const int n = 2, t = 3;
  d.markers = {std::vector<float>(n * t * 2 * 3, 0.5f)};
  d.joints.assign(n * t * 1 * 3, 0.25f);
  d.canonical_rotation.assign(n * 9, 0.0);
  d.canonical_origin.assign(n * 3, 1.0);
  d.betas.assign(n * 1, 0.1f);
  d.trans.assign(n * t * 3, 0.0f);
  d.poses.assign(n * t * 6, 0.0f);
  d.window_clip = {0, 0};
  d.window_start = {0, 3};
  d.window_source_frames = {0, 16, 24, 40};
  d.window_split = {0, 0};
  d.window_mirrored = {0, 1};
  d.window_max_jump = {0.1f, 0.2f};
  d.window_max_accel = {0.01f, 0.02f};
  return d;
}

TEST(MotionDataset, RoundTripAndNumpyFriendlyMembers) {
  test::TempDir dir;
  MotionDataset d = tinyDataset();
  ASSERT_TRUE(writeMotionDataset(d, dir.file("d.npz")).ok());
  auto back = readMotionDataset(dir.file("d.npz"));
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_EQ(back->window_source_frames, d.window_source_frames);
  EXPECT_EQ(back->skipped, d.skipped);
  EXPECT_EQ(back->body_model_hash, d.body_model_hash);
  auto npz = NpzFile::read(dir.file("d.npz"));
  ASSERT_TRUE(npz.ok());
  EXPECT_EQ(npz->find("markers_L")->shapeString(), "(2, 3, 2, 3)");
  EXPECT_EQ(npz->find("markers_L")->dtype, DType::kFloat32);
}

TEST(MotionDataset, InconsistentOrForeignFilesAreRefused) {
  test::TempDir dir;
  MotionDataset d = tinyDataset();
  d.joints.pop_back();
  auto st = writeMotionDataset(d, dir.file("bad.npz"));
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message().find("joints"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir.file("bad.npz")));
  d = tinyDataset();
  d.window_clip[1] = 5;
  EXPECT_FALSE(writeMotionDataset(d, dir.file("bad.npz")).ok());

  NpzFile other;
  other.set("meta", makeNpyString("{\"format\": \"mojo-dataset\", \"version\": 99}"));
  ASSERT_TRUE(other.write(dir.file("v99.npz")).ok());
  auto v99 = readMotionDataset(dir.file("v99.npz"));
  ASSERT_FALSE(v99.ok());
  EXPECT_NE(v99.error().message().find("version 99"), std::string::npos);
  // Mistyped format or version fields are refused with a message, not an exception.
  for (const char* meta :
       {"{\"format\": 3, \"version\": 1}", "{\"format\": \"mojo-dataset\", \"version\": \"1\"}",
        "{\"format\": \"mojo-dataset\", \"version\": 1.5}"}) {
    NpzFile typed;
    typed.set("meta", makeNpyString(meta));
    ASSERT_TRUE(typed.write(dir.file("typed.npz")).ok());
    auto r = readMotionDataset(dir.file("typed.npz"));
    ASSERT_FALSE(r.ok()) << meta;
    EXPECT_NE(r.error().message().find("typed.npz"), std::string::npos) << r.error().message();
  }
  NpzFile plain;
  plain.set("x", makeNpyArray(std::vector<double>{1.0}, {1}));
  ASSERT_TRUE(plain.write(dir.file("plain.npz")).ok());
  EXPECT_NE(readMotionDataset(dir.file("plain.npz")).error().message().find("meta"),
            std::string::npos);
  // A truncated file.
  ASSERT_TRUE(writeMotionDataset(tinyDataset(), dir.file("d.npz")).ok());
  std::string bytes;
  {
    std::ifstream in(dir.file("d.npz"), std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  test::writeFile(dir.file("cut.npz"), bytes.substr(0, bytes.size() / 2));
  EXPECT_FALSE(readMotionDataset(dir.file("cut.npz")).ok());
}

// An all-NaN (or absurd) dataset is refused when read, naming the member and the element, so
// nothing trains on it.
TEST(MotionDataset, NonFiniteMarkersAreRefused) {
  test::TempDir dir;
  for (float bad : {std::nanf(""), 1e30f}) {
    MotionDataset d = tinyDataset();
    for (float& v : d.markers[0]) v = bad;
    d.markers[0][0] = 0.5f;
    ASSERT_TRUE(writeMotionDataset(d, dir.file("nan.npz")).ok());
    auto back = readMotionDataset(dir.file("nan.npz"));
    ASSERT_FALSE(back.ok());
    EXPECT_NE(back.error().message().find("'markers_L' element 1"), std::string::npos)
        << back.error().message();
  }
}

}  // namespace
}  // namespace mojo::engine
