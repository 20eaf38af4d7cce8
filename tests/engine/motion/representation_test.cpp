#include "engine/motion/representation.h"

#include <gtest/gtest.h>

namespace mojo::engine {
namespace {

TEST(Representation, ParsesMarkersJointsAndBoth) {
  auto markers = Representation::parse("CMU41");
  ASSERT_TRUE(markers.ok());
  EXPECT_TRUE(markers->markersOnly());
  EXPECT_EQ(markers->layout, "CMU41");
  auto joints = Representation::parse("joints");
  ASSERT_TRUE(joints.ok());
  EXPECT_TRUE(joints->jointsOnly());
  EXPECT_EQ(joints->name(), "joints");
  auto both = Representation::parse("joints+SSM2_67");
  ASSERT_TRUE(both.ok());
  EXPECT_TRUE(both->joints);
  EXPECT_EQ(both->layout, "SSM2_67");
  EXPECT_FALSE(both->jointsOnly() || both->markersOnly());
  EXPECT_EQ(both->name(), "joints+SSM2_67");
  EXPECT_FALSE(Representation::parse("").ok());
  EXPECT_FALSE(Representation::parse("joints+").ok());
  EXPECT_EQ(Representation::named("").layout, "");
}

TEST(Representation, DimsFromTheDatasetLayouts) {
  MotionDataset d;
  d.layouts.push_back({"CMU41", std::vector<std::string>(41, "m")});
  d.layouts.push_back({"SSM2_67", std::vector<std::string>(67, "m")});
  EXPECT_EQ(*Representation::parse("CMU41")->dims(d), 123);
  EXPECT_EQ(*Representation::parse("joints")->dims(d), 66);
  EXPECT_EQ(*Representation::parse("joints+SSM2_67")->dims(d), 66 + 201);
  EXPECT_EQ(*Representation::parse("SSM2_67")->layoutIn(d), 1);
  auto missing = Representation::parse("CMU99")->dims(d);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message().find("CMU41, SSM2_67"), std::string::npos)
      << missing.error().message();
}

}  // namespace
}  // namespace mojo::engine
