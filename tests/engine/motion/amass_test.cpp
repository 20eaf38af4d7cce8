#include <gtest/gtest.h>

#include "engine/motion/amass_reader.h"
#include "engine/motion/forward_kinematics.h"
#include "engine/motion/rotation.h"

namespace mojo::engine {
namespace {

NpzFile smplhMotion(int frames) {
  NpzFile npz;
  std::vector<double> poses(frames * 156, 0.0), trans(frames * 3, 0.0);
  for (int f = 0; f < frames; ++f) {
    poses[f * 156 + 0] = 0.1 * f;      // global orientation about x
    poses[f * 156 + 3 * 4 + 0] = 0.5;  // left knee
    trans[f * 3 + 0] = 0.01 * f;
  }
  npz.set("poses", makeNpyArray(poses, {frames, 156}));
  npz.set("trans", makeNpyArray(trans, {frames, 3}));
  npz.set("betas", makeNpyArray(std::vector<double>(16, 0.0), {16}));
  npz.set("gender", makeNpyString("female"));
  npz.set("mocap_framerate", makeNpyArray(std::vector<double>{120.0}, {}));
  return npz;
}

TEST(Amass, ReadsSmplhRelease) {
  auto npz = NpzFile::parse(smplhMotion(5).serialize(), "m.npz");
  ASSERT_TRUE(npz.ok());
  auto m = parseAmass(*npz);
  ASSERT_TRUE(m.ok()) << m.error().message();
  EXPECT_EQ(m->model_type, "smplh");
  EXPECT_EQ(m->num_frames, 5);
  EXPECT_EQ(m->fps, 120.0);
  EXPECT_EQ(m->gender, "female");
  EXPECT_EQ(m->betas.size(), 16u);
  EXPECT_DOUBLE_EQ(m->jointAxisAngle(3, 0).x(), 0.3);
}

TEST(Amass, ReadsSmplxReleaseWithUnderscoreRate) {
  NpzFile npz;
  npz.set("poses", makeNpyArray(std::vector<double>(2 * 165, 0.0), {2, 165}));
  npz.set("trans", makeNpyArray(std::vector<double>(6, 0.0), {2, 3}));
  npz.set("mocap_frame_rate", makeNpyArray(std::vector<double>{60.0}, {}));
  npz.set("surface_model_type", makeNpyString("smplx"));
  auto parsed = NpzFile::parse(npz.serialize(), "x.npz");
  auto m = parseAmass(*parsed);
  ASSERT_TRUE(m.ok()) << m.error().message();
  EXPECT_EQ(m->model_type, "smplx");
  EXPECT_EQ(m->fps, 60.0);
}

TEST(Amass, ShapeOnlyAndBadFiles) {
  NpzFile shape;
  shape.set("betas", makeNpyArray(std::vector<double>(16, 0.0), {16}));
  shape.set("gender", makeNpyString("male"));
  auto m = parseAmass(*NpzFile::parse(shape.serialize(), "shape.npz"));
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.error().message().find(kAmassShapeOnly), std::string::npos);

  NpzFile wrong = smplhMotion(3);
  wrong.set("trans", makeNpyArray(std::vector<double>(4, 0.0), {2, 2}));
  auto w = parseAmass(*NpzFile::parse(wrong.serialize(), "w.npz"));
  ASSERT_FALSE(w.ok());
  EXPECT_NE(w.error().message().find("'trans' must be (3, 3)"), std::string::npos);

  NpzFile nan = smplhMotion(3);
  std::vector<double> poses(3 * 156, 0.0);
  poses[156 + 7] = std::nan("");
  nan.set("poses", makeNpyArray(poses, {3, 156}));
  auto n = parseAmass(*NpzFile::parse(nan.serialize(), "n.npz"));
  ASSERT_FALSE(n.ok());
  EXPECT_NE(n.error().message().find("frame 1, column 7"), std::string::npos);

  NpzFile no_rate = smplhMotion(2);
  NpzFile copy;
  for (const auto& k : no_rate.keys()) {
    if (k != "mocap_framerate") copy.set(k, *no_rate.get(k));
  }
  EXPECT_FALSE(parseAmass(*NpzFile::parse(copy.serialize(), "r.npz")).ok());
}

TEST(Amass, ClipRotatesAboutThePelvis) {
  auto m = parseAmass(*NpzFile::parse(smplhMotion(4).serialize(), "m.npz"));
  ASSERT_TRUE(m.ok());
  std::vector<Eigen::Vector3d> rest(22, Eigen::Vector3d::Zero());
  rest[0] = Eigen::Vector3d(0.0, 0.9, 0.0);
  for (int j = 1; j < 22; ++j)
    rest[j] = rest[smplBodyParents()[j]] + Eigen::Vector3d(0.01 * j, 0.1, 0.02);
  auto clip = amassToClip(*m, rest);
  ASSERT_TRUE(clip.ok()) << clip.error().message();
  EXPECT_EQ(clip->up, UpAxis::kZ);
  auto pose = forwardKinematics(*clip, 2);
  // SMPL: J_world = R (J - J0) + J0 + trans for the root chain; pelvis = J0 + trans.
  Eigen::Matrix3d r = axisAngleToQuaternion(Eigen::Vector3d(0.2, 0, 0)).toRotationMatrix();
  Eigen::Vector3d trans(0.02, 0, 0);
  EXPECT_LT((pose[0].position - (rest[0] + trans)).norm(), 1e-12);
  EXPECT_LT((pose[3].position - (r * (rest[3] - rest[0]) + rest[0] + trans)).norm(), 1e-12);
}

}  // namespace
}  // namespace mojo::engine
