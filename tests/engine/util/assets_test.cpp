// Asset naming: a body's stem names its layouts and prior; a recorded hash finds the shipped
// body it belongs to, and an unknown hash is refused with the bodies looked at.
#include "engine/util/assets.h"

#include <gtest/gtest.h>

#include "engine/io/file_io.h"
#include "engine/motion/motion_dataset.h"

namespace mojo::engine {
namespace {

TEST(Assets, CompanionFilesFollowTheBodysStem) {
  EXPECT_EQ(bodyStem("/x/assets/body/mojo_makehuman.npz"), "mojo_makehuman");
  EXPECT_EQ(bodyStem("mine"), "mine");
  EXPECT_EQ(markerLayoutPath("/x/mojo_body.npz", "CMU41"),
            assetsDir() + "/markers/mojo_body_CMU41.json");
  EXPECT_EQ(markerLayoutPath("/x/mojo_body.npz", "my/layout.json"), "my/layout.json");
  EXPECT_EQ(markerLayoutPath("/x/mojo_body.npz", "layout.json"), "layout.json");
  EXPECT_EQ(posePriorPath("a/b/mojo_makehuman.npz"),
            assetsDir() + "/prior/mojo_makehuman_pose_prior.json");
  EXPECT_EQ(defaultBodyPath(), assetsDir() + "/body/mojo_makehuman.npz");
}

TEST(Assets, RecordedHashesFindTheirShippedBody) {
  const auto bodies = shippedBodies();
  ASSERT_GE(bodies.size(), 2u);
  for (const std::string& path : bodies) {
    const std::string hash = fnv1a64Hex(*readFile(path));
    auto found = bodyFor("", hash);
    ASSERT_TRUE(found.ok()) << found.error().message();
    EXPECT_EQ(*found, path);
    // Every shipped body has its two layouts.
    for (const char* layout : {"CMU41", "SSM2_67"})
      EXPECT_TRUE(readFile(markerLayoutPath(path, layout)).ok()) << path << " " << layout;
  }
  EXPECT_EQ(*bodyFor("mine.npz", "0123"), "mine.npz");  // an explicit body wins
  EXPECT_EQ(*bodyFor("", ""), defaultBodyPath());       // nothing recorded: the default
  auto unknown = bodyFor("", "00000000deadbeef");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message().find("00000000deadbeef"), std::string::npos);
  EXPECT_NE(unknown.error().message().find("mojo_makehuman"), std::string::npos);
}

}  // namespace
}  // namespace mojo::engine
