#include <gtest/gtest.h>

#include "engine/motion/bvh_reader.h"
#include "engine/motion/bvh_writer.h"
#include "engine/motion/forward_kinematics.h"
#include "engine/motion/rotation.h"
#include "tests/engine/motion/test_clips.h"
#include "tests/test_util.h"

namespace mojo::engine {
namespace {

TEST(BvhReader, ParsesHierarchyChannelsAndUnits) {
  auto clip = parseBvh(test::smallBvh(), "small.bvh");
  ASSERT_TRUE(clip.ok()) << clip.error().message();
  const Skeleton& s = clip->skeleton;
  ASSERT_EQ(s.numJoints(), 6);  // 4 joints + 2 end sites
  EXPECT_EQ(s.numArticulated(), 4);
  EXPECT_EQ(s.numChannels(), 15);
  EXPECT_EQ(s.joint(s.find("Head")).parent, s.find("Spine"));
  EXPECT_TRUE(s.joint(3).end_site);
  EXPECT_EQ(clip->numFrames(), 4);
  EXPECT_EQ(clip->fps, 120.0);  // 1 / 0.0083333 snapped
  // Rest extent 220 units -> centimetres.
  EXPECT_NEAR(clip->source.unit_scale, 0.01, 1e-12);
  EXPECT_NEAR(s.joint(s.find("Spine")).offset.y(), 0.5, 1e-12);
  EXPECT_NEAR(clip->translation(1, 0).x(), 0.01, 1e-12);
  // Spine channels are Z X Y: frame 1 has (5, -5, 10) degrees.
  double a[3] = {5 * kDegToRad, -5 * kDegToRad, 10 * kDegToRad};
  EXPECT_LT(rotationAngle(clip->rotation(1, 1).inverse() * eulerToQuaternion({2, 0, 1}, a)), 1e-12);
}

TEST(BvhReader, CrlfTabsAndGivenUnits) {
  MotionReadOptions options;
  options.units = "m";
  auto clip = parseBvh(test::smallBvh("\r\n"), "crlf.bvh", options);
  ASSERT_TRUE(clip.ok()) << clip.error().message();
  EXPECT_EQ(clip->source.unit_scale, 1.0);
  EXPECT_EQ(clip->numFrames(), 4);
}

TEST(BvhReader, ForwardKinematicsOfKnownPose) {
  auto clip = parseBvh(test::smallBvh(), "small.bvh");
  ASSERT_TRUE(clip.ok());
  auto pose = forwardKinematics(*clip, 0);
  EXPECT_LT((pose[2].position - Eigen::Vector3d(0, 0.95 + 0.5 + 0.6, 0.05)).norm(), 1e-12);
  EXPECT_LT((pose[3].position - Eigen::Vector3d(0, 0.95 + 0.5 + 0.6 + 0.2, 0.05)).norm(), 1e-12);
  // Frame 3: the leg is rotated -90 degrees about X (channels Z Y X = 10, 0 -> R = Rz(-90)...).
  auto p3 = forwardKinematics(*clip, 3);
  for (const auto& jp : p3) EXPECT_TRUE(jp.position.allFinite());
  // Rest: head end site at 0.5 + 0.6 + 0.2 = 1.3 m, leg end site at -0.05 - 0.9 = -0.95 m.
  EXPECT_NEAR(restHeight(*clip), 2.25, 1e-12);
}

TEST(BvhWriter, RoundTripIsExact) {
  auto clip = parseBvh(test::smallBvh(), "small.bvh");
  ASSERT_TRUE(clip.ok());
  BvhWriteOptions options;
  options.precision = 17;
  std::string text = formatBvh(*clip, options);
  auto again = parseBvh(text, "again.bvh");
  ASSERT_TRUE(again.ok()) << again.error().message();
  ASSERT_EQ(again->numFrames(), clip->numFrames());
  ASSERT_EQ(again->numJoints(), clip->numJoints());
  EXPECT_EQ(again->source.unit_scale, clip->source.unit_scale);
  for (int f = 0; f < clip->numFrames(); ++f) {
    for (int j = 0; j < clip->numJoints(); ++j) {
      EXPECT_LT(rotationAngle(clip->rotation(f, j).inverse() * again->rotation(f, j)), 1e-9);
      EXPECT_LT((clip->translation(f, j) - again->translation(f, j)).norm(), 1e-12);
    }
  }
  // At the default precision, writing the re-read clip gives the same text: a fixed point.
  std::string once = formatBvh(*clip);
  auto reread = parseBvh(once, "once.bvh");
  ASSERT_TRUE(reread.ok());
  EXPECT_EQ(formatBvh(*reread), once);
  test::TempDir dir;
  ASSERT_TRUE(writeBvh(*clip, dir.file("x.bvh")).ok());
  auto from_file = readBvh(dir.file("x.bvh"));
  ASSERT_TRUE(from_file.ok()) << from_file.error().message();
}

struct BadCase {
  const char* what;
  std::string text;
  const char* fragment;
};

TEST(BvhReader, BadInputGivesLineNumbers) {
  std::string good = test::smallBvh();
  auto replace = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  std::vector<BadCase> cases = {
      {"empty", "", "empty file"},
      {"no hierarchy", "HELLO\n", "expected HIERARCHY"},
      {"bad offset", replace("OFFSET 0 50 0", "OFFSET 0 abc 0"), "small.bvh:8:"},
      {"nan offset", replace("OFFSET 0 50 0", "OFFSET 0 nan 0"), "finite number"},
      {"bad channel", replace("Zrotation Xrotation Yrotation", "Zrotation Xrotation Wrotation"),
       "unknown channel"},
      {"channel twice", replace("Zrotation Xrotation Yrotation", "Zrotation Zrotation Yrotation"),
       "twice"},
      {"too many channels",
       replace("CHANNELS 3 Zrotation Xrotation", "CHANNELS 7 Zrotation Xrotation"),
       "channel count"},
      {"short row", replace("1 95 0 10 20 30 5 -5 10 1 2 3 -30 0 0", "1 95 0 10"),
       "small.bvh:34: frame 1 has 4 values"},
      {"long row", replace("1 95 0 10 20 30", "1 95 0 10 20 30 4"), "16 values"},
      {"nan value", replace("2 96 1 20", "2 96 nan 20"), "not a finite number"},
      {"inf value", replace("2 96 1 20", "2 96 inf 20"), "not a finite number"},
      {"truncated", good.substr(0, good.rfind("3 97")), "truncated"},
      {"extra frames", good + "3 97 2 30 60 89 15 -15 30 3 6 9 -90 10 0\n", "more frame lines"},
      {"zero frame time", replace("Frame Time: 0.0083333", "Frame Time: 0"), "frame time"},
      {"absurd frames", replace("Frames: 4", "Frames: 1e15"), "absurd frame count"},
      {"missing brace", good.substr(0, good.find("}\nMOTION")), "missing '}'"},
      {"no motion", good.substr(0, good.find("MOTION")) + "\n}\n", "expected MOTION"},
  };
  for (const BadCase& c : cases) {
    auto clip = parseBvh(c.text, "small.bvh");
    ASSERT_FALSE(clip.ok()) << c.what;
    EXPECT_NE(clip.error().message().find(c.fragment), std::string::npos)
        << c.what << ": " << clip.error().message();
  }
}

// A "Reference" root at the origin whose child's OFFSET holds the take's start position (300 cm
// away): units from the body's joints (not the 400-unit span with the reference), height 1.88 m.
// A rest pose lying along +Z: its height is the longest extent, reported as not upright.
TEST(BvhReader, UnitsAndHeightFromTheBodyNotTheReferenceRoot) {
  const std::string reference = R"(HIERARCHY
ROOT Reference
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Hips
  {
    OFFSET 300 95 250
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT Spine
      {
        OFFSET 0 20 0
        CHANNELS 3 Zrotation Xrotation Yrotation
        JOINT Head
        {
          OFFSET 0 45 0
          CHANNELS 3 Zrotation Xrotation Yrotation
          End Site
          {
            OFFSET 0 25 0
          }
        }
      }
      JOINT LeftLeg
      {
        OFFSET 10 0 0
        CHANNELS 3 Zrotation Xrotation Yrotation
        JOINT LeftFoot
        {
          OFFSET 0 -90 0
          CHANNELS 3 Zrotation Xrotation Yrotation
          End Site
          {
            OFFSET 0 -8 0
          }
        }
      }
  }
}
MOTION
Frames: 2
Frame Time: 0.0333333
0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0
1 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0
)";
  auto clip = parseBvh(reference, "reference.bvh");
  ASSERT_TRUE(clip.ok()) << clip.error().message();
  EXPECT_NEAR(clip->source.unit_scale, 0.01, 1e-12) << clip->source.units;
  bool upright = false;
  EXPECT_NEAR(restHeight(*clip, &upright), 1.88, 1e-9);
  EXPECT_TRUE(upright);
  const std::string lying = R"(HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
    JOINT Spine
    {
      OFFSET 0 0 20
      CHANNELS 3 Zrotation Xrotation Yrotation
      JOINT Head
      {
        OFFSET 0 0 45
        CHANNELS 3 Zrotation Xrotation Yrotation
        End Site
        {
          OFFSET 0 0 25
        }
      }
    }
    JOINT LeftLeg
    {
      OFFSET 10 0 0
      CHANNELS 3 Zrotation Xrotation Yrotation
      JOINT LeftFoot
      {
        OFFSET 0 0 -90
        CHANNELS 3 Zrotation Xrotation Yrotation
        End Site
        {
          OFFSET 0 0 -8
        }
      }
    }
}
MOTION
Frames: 1
Frame Time: 0.0333333
0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0
)";
  clip = parseBvh(lying, "lying.bvh");
  ASSERT_TRUE(clip.ok()) << clip.error().message();
  EXPECT_NEAR(restHeight(*clip, &upright), 1.88, 1e-9);
  EXPECT_FALSE(upright);
}

// Values no human take holds are refused with the line: 1e308 degrees, offsets of 1e9 units.
TEST(BvhReader, AbsurdValuesAreRefusedWithTheLine) {
  std::string text = test::smallBvh();
  const auto motion = text.find("MOTION");
  const auto first_row = text.find('\n', text.find("Frame Time", motion)) + 1;
  std::string huge = text;
  huge.replace(first_row, 1, "1e308");
  auto clip = parseBvh(huge, "huge.bvh");
  ASSERT_FALSE(clip.ok());
  EXPECT_NE(clip.error().message().find("at most 1e6"), std::string::npos)
      << clip.error().message();
  EXPECT_NE(clip.error().message().find("huge.bvh:"), std::string::npos);
  std::string far = text;
  far.replace(far.find("OFFSET ") + 7, 1, "1e9 ");
  clip = parseBvh(far, "far.bvh");
  ASSERT_FALSE(clip.ok());
  EXPECT_NE(clip.error().message().find("at most 1e6"), std::string::npos)
      << clip.error().message();
}

TEST(BvhReader, UndetectableUnitsAskForTheOption) {
  std::string tiny =
      "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n"
      "End Site\n{\nOFFSET 0 5 0\n}\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0\n";
  auto clip = parseBvh(tiny, "tiny.bvh");
  ASSERT_FALSE(clip.ok());
  EXPECT_NE(clip.error().message().find("--units"), std::string::npos);
  MotionReadOptions options;
  options.units = "m";
  EXPECT_TRUE(parseBvh(tiny, "tiny.bvh", options).ok());
  options.units = "furlongs";
  EXPECT_FALSE(parseBvh(tiny, "tiny.bvh", options).ok());
}

TEST(BvhReader, DeepNestingIsRefusedNotACrash) {
  std::string s = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\n";
  for (int i = 0; i < 5000; ++i)
    s += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 1 0\nCHANNELS 0\n";
  auto clip = parseBvh(s, "deep.bvh");
  ASSERT_FALSE(clip.ok());
  EXPECT_NE(clip.error().message().find("nested"), std::string::npos);
}

}  // namespace
}  // namespace mojo::engine
