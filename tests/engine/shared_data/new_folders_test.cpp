// The 2026-12-25 folders of ../shared (SNU woody2 with its two rigs and lower-case names, SNU
// tennis, SNU martial arts with its rest pose along +X, CMU subject 69 without a T-pose frame)
// prepared as `mojo prepare` does onto the MakeHuman body: small joint residuals, a performer's
// stature, the spine within its cone, the soles on the floor, the training split. (The boxing
// rig whose 12-clip shape fit degenerates is refused by the whole `mojo prepare`: docs/dataset.md.)
#include <gtest/gtest.h>

#include <algorithm>

#include "engine/fit/dataset_builder.h"
#include "tests/test_assets.h"
#include "tests/test_util.h"

namespace mojo::engine {
namespace {

TEST(SharedNewFolders, RetargetOntoTheMakeHumanBody) {
  MOJO_REQUIRE_SHARED(shared);
  const std::string root = shared + "/data/mocap/";
  const char* clips[] = {
      "snu_mrl_woody2/Physics2__wd2_Physics_2_Push01.bvh.gz",           // 20 joints, cm
      "snu_mrl_woody2/DartMomentumProject_MotionFile__wd2_091.bvh.gz",  // 26, inches, "hip"
      "snu_mrl_tennis/tennis_KangTennisN11.bvh.gz", "snu_mdb_martial/s_005_3_2.bvh.gz",
      "cmu_s69/69_06_1.bvh.gz"};
  PrepareInputs in;
  in.model = &test::shippedBody(test::kMakeHumanBody);
  in.model_hash = "0";
  in.layouts = {&test::shippedLayout(test::kMakeHumanBody, "CMU41")};
  for (const char* rel : clips) {
    if (!std::filesystem::exists(root + rel)) {
      ADD_FAILURE() << "missing " << root + rel;
      continue;
    }
    in.clips.push_back({root + rel, {}});
  }
  PrepareOptions o;
  o.threads = 2;
  o.retarget.shape_frames = 12;
  auto d = prepareDataset(in, o);
  ASSERT_TRUE(d.ok()) << d.error().message();
  for (const auto& [path, why] : d->skipped) ADD_FAILURE() << path << ": " << why;
  ASSERT_EQ(d->clips.size(), std::size(clips));
  const int T = d->windowFrames(), M = in.layouts[0]->size();
  for (std::size_t c = 0; c < d->clips.size(); ++c) {
    const DatasetClip& clip = d->clips[c];
    SCOPED_TRACE(clip.path);
    EXPECT_EQ(clip.split, "train");  // the default rules leave them unmatched: train
    EXPECT_EQ(clip.family, "CMU MotionBuilder / HDM05 BVH");
    EXPECT_LT(clip.mean_error, 0.005);
    EXPECT_GT(clip.stature, 1.6);
    EXPECT_LT(clip.stature, 1.85);
    for (double bend : clip.spine_bend_p95) EXPECT_LT(bend, 36.0);  // the 35-degree cone
    // The soles on the floor: the lowest marker of the clip's windows, canonical z.
    double lowest = 1e9;
    for (int w = 0; w < d->numWindows(); ++w) {
      if (d->window_clip[w] != static_cast<int>(c)) continue;
      for (int t = 0; t < T; ++t)
        for (int m = 0; m < M; ++m)
          lowest = std::min<double>(
              lowest, d->markers[0][((static_cast<std::size_t>(w) * T + t) * M + m) * 3 + 2]);
    }
    EXPECT_GT(lowest, -0.03);
    EXPECT_LT(lowest, 0.01);
  }
}

}  // namespace
}  // namespace mojo::engine
