#include <gtest/gtest.h>

#include "engine/motion/asf_amc_reader.h"
#include "engine/motion/bvh_reader.h"
#include "engine/motion/bvh_writer.h"
#include "engine/motion/forward_kinematics.h"
#include "engine/motion/rotation.h"
#include "tests/test_util.h"

namespace mojo::engine {
namespace {

const char kAsf[] = R"(# test skeleton
:version 1.10
:name TEST
:units
  mass 1.0
  length 0.45
  angle deg
:documentation
   free text with :colons inside is fine
:root
   order TX TY TZ RX RY RZ
   axis XYZ
   position 0 0 0
   orientation 0 0 0
:bonedata
  begin
     id 1
     name lfemur
     direction 0 -1 0
     length 10
     axis 0 0 20  XYZ
    dof rx ry rz
    limits (-160.0 20.0)
           (-70.0 70.0)
           (-60.0 70.0)
  end
  begin
     id 2
     name ltibia
     direction 0 -1 0
     length 8
     axis 10 0 20  XYZ
    dof rx
    limits (-10.0 170.0)
  end
:hierarchy
  begin
    root lfemur
    lfemur ltibia
  end
)";

const char kAmc[] = R"(#!OML:ASF test.asf
:FULLY-SPECIFIED
:DEGREES
1
root 1 17 2 10 20 30
lfemur 30 -10 5
ltibia 45
2
root 1.5 17 2 0 0 0
lfemur 0 0 0
ltibia 90
)";

Eigen::Matrix3d rx(double d) {
  return Eigen::AngleAxisd(d * kDegToRad, Eigen::Vector3d::UnitX()).toRotationMatrix();
}
Eigen::Matrix3d ry(double d) {
  return Eigen::AngleAxisd(d * kDegToRad, Eigen::Vector3d::UnitY()).toRotationMatrix();
}
Eigen::Matrix3d rz(double d) {
  return Eigen::AngleAxisd(d * kDegToRad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

TEST(AsfAmc, MatchesTheAcclaimFormula) {
  auto asf = parseAsf(kAsf, "test.asf");
  ASSERT_TRUE(asf.ok()) << asf.error().message();
  ASSERT_EQ(asf->bones.size(), 2u);
  EXPECT_NEAR(asf->metres_per_unit, 0.0254 / 0.45, 1e-15);
  auto clip = parseAmc(kAmc, "test.amc", *asf);
  ASSERT_TRUE(clip.ok()) << clip.error().message();
  ASSERT_EQ(clip->numFrames(), 2);
  const double u = asf->metres_per_unit;
  // Independent evaluation of G_b = G_parent C M C^-1, tip = start + G_b * dir * length.
  Eigen::Matrix3d c1 = rz(20) * ry(0) * rx(0), c2 = rz(20) * ry(0) * rx(10);
  Eigen::Matrix3d g_root = rz(30) * ry(20) * rx(10);
  Eigen::Matrix3d g1 = g_root * c1 * (rz(5) * ry(-10) * rx(30)) * c1.transpose();
  Eigen::Matrix3d g2 = g1 * c2 * rx(45) * c2.transpose();
  Eigen::Vector3d root(1 * u, 17 * u, 2 * u);
  Eigen::Vector3d knee = root + g1 * Eigen::Vector3d(0, -10 * u, 0);
  Eigen::Vector3d ankle = knee + g2 * Eigen::Vector3d(0, -8 * u, 0);
  auto pose = forwardKinematics(*clip, 0);
  const Skeleton& s = clip->skeleton;
  EXPECT_LT((pose[s.find("lfemur")].position - root).norm(), 1e-12);
  EXPECT_LT((pose[s.find("ltibia")].position - knee).norm(), 1e-12);
  EXPECT_LT((pose[s.find("ltibia_end")].position - ankle).norm(), 1e-12);
}

TEST(AsfAmc, RoundTripsThroughBvh) {
  auto asf = parseAsf(kAsf, "test.asf");
  auto clip = parseAmc(kAmc, "test.amc", *asf);
  ASSERT_TRUE(clip.ok());
  BvhWriteOptions options;
  options.precision = 17;
  MotionReadOptions cmu;
  cmu.units = "cmu";
  auto bvh = parseBvh(formatBvh(*clip, options), "converted.bvh", cmu);
  ASSERT_TRUE(bvh.ok()) << bvh.error().message();
  auto a = worldPositions(*clip), b = worldPositions(*bvh);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_LT((a[i] - b[i]).norm(), 1e-9);
}

TEST(AsfAmc, BadInput) {
  auto asf = parseAsf(kAsf, "test.asf");
  ASSERT_TRUE(asf.ok());
  auto expectAmcError = [&](const std::string& text, const std::string& fragment) {
    auto clip = parseAmc(text, "bad.amc", *asf);
    ASSERT_FALSE(clip.ok()) << fragment;
    EXPECT_NE(clip.error().message().find(fragment), std::string::npos) << clip.error().message();
  };
  expectAmcError("1\nroot 1 2 3 4 5 6\nlfemur 1 2\nltibia 3\n",
                 "bad.amc:3: bone 'lfemur' has 2 values");
  expectAmcError("1\nroot 1 2 3 4 5 6\nlfemur 1 2 3\nltibia x\n", "not a finite number");
  expectAmcError("1\nroot 1 2 3 4 5 6\nlfemur 1 2 3\nhead 1\n", "unknown bone 'head'");
  expectAmcError("1\nroot 1 2 3 4 5 6\nlfemur 1 2 3\n2\n", "lacks bone 'ltibia'");
  expectAmcError("1\nroot 1 2 3 4 5 6\nlfemur 1 2 3\nltibia 3\n5\n", "frame number 5 follows 1");
  expectAmcError(":FULLY-SPECIFIED\n", "no frames");
  expectAmcError("lfemur 1 2 3\n", "expected a frame number");

  auto expectAsfError = [&](const std::string& text, const std::string& fragment) {
    auto a = parseAsf(text, "bad.asf");
    ASSERT_FALSE(a.ok()) << fragment;
    EXPECT_NE(a.error().message().find(fragment), std::string::npos) << a.error().message();
  };
  std::string s = kAsf;
  expectAsfError(std::string(s).replace(s.find("length 10"), 9, "length -3"), "non-negative");
  expectAsfError(std::string(s).replace(s.find("lfemur ltibia"), 13, "lfemur lknee"),
                 "unknown bone 'lknee'");
  expectAsfError(std::string(s).replace(s.find("dof rx ry rz"), 12, "dof rx ry qq"), "unknown dof");
  expectAsfError(s.substr(0, s.find(":hierarchy")), "missing from :hierarchy");
  expectAsfError("hello\n", "not an ASF");
  expectAsfError(":bonedata\nhello\n", "expected 'begin'");
  expectAsfError("", "not an ASF");
}

TEST(AsfAmc, FindsTheSkeletonBesideTheMotion) {
  test::TempDir dir;
  test::writeFile(dir.file("HDM_xx.asf"), kAsf);
  test::writeFile(dir.file("HDM_xx_kick_001_120.amc"), kAmc);
  auto asf = findAsfFor(dir.file("HDM_xx_kick_001_120.amc"));
  ASSERT_TRUE(asf.ok()) << asf.error().message();
  EXPECT_EQ(*asf, dir.file("HDM_xx.asf"));
  auto clip = readAmc(dir.file("HDM_xx_kick_001_120.amc"));
  ASSERT_TRUE(clip.ok()) << clip.error().message();
  EXPECT_EQ(clip->numFrames(), 2);
  test::writeFile(dir.file("lonely.amc"), kAmc);
  std::filesystem::remove(dir.file("HDM_xx.asf"));
  auto missing = readAmc(dir.file("lonely.amc"));
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message().find("--asf"), std::string::npos);
}

}  // namespace
}  // namespace mojo::engine
