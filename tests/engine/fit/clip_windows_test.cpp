#include "engine/fit/clip_windows.h"

#include <gtest/gtest.h>

#include "engine/motion/bvh_writer.h"
#include "engine/motion/canonical_frame.h"
#include "tests/engine/fit/walking_clip.h"
#include "tests/test_assets.h"
#include "tests/test_util.h"

namespace mojo::engine {
namespace {

class ClipWindows : public ::testing::Test {
 protected:
  void SetUp() override {
    in_.model = &test::builtinBody();
    in_.model_path = "mojo_body.npz";
    in_.model_hash = "0";
    in_.layouts = {&test::builtinLayout("CMU41")};
    options_.units = "m";
    options_.threads = 1;
    options_.retarget.shape_frames = 8;
  }
  std::string clip(double seconds) {
    const std::string path = dir_.file("walk_" + std::to_string(seconds) + ".bvh");
    EXPECT_TRUE(writeBvh(test::walkingClip(test::builtinBody(), seconds, 30), path).ok());
    return path;
  }
  test::TempDir dir_;
  ClipWindowsInputs in_;
  PrepareOptions options_;
};

// A 2 s clip (31 frames at 15 fps) is shorter than a window (60) but holds a history: every
// start frame up to the one whose history ends on the clip's last frame predicts, and the
// frames past the clip's end are counted out.
TEST_F(ClipWindows, PredictionsStartAtEveryFrameUpToTheClipsEnd) {
  auto d = prepareClipWindows(clip(2.0), in_, options_);
  ASSERT_TRUE(d.ok()) << d.error().message();
  const int frames = d->clips[0].frames, P = d->past_frames, F = d->future_frames;
  ASSERT_EQ(frames, 31);
  ASSERT_EQ(d->numWindows(), frames - P + 1);  // starts 0 .. 16: predictions from 15 to 31
  EXPECT_EQ(windowStartingPredictionAt(*d, P), 0);
  EXPECT_EQ(windowStartingPredictionAt(*d, frames), d->numWindows() - 1);
  EXPECT_EQ(windowStartingPredictionAt(*d, frames + 1), -1);
  for (int w = 0; w < d->numWindows(); ++w)
    EXPECT_EQ(recordedFutureFrames(*d, w), std::min(F, frames - d->window_start[w] - P)) << w;
  EXPECT_EQ(recordedFutureFrames(*d, d->numWindows() - 1), 0);
  EXPECT_EQ(recordedFutureFrames(*d, 0), 16);
  // The last window's history is the clip's last 15 frames: its canonical markers are the
  // sequence's (world minus the ground) in that window's frame; its future holds the last one.
  const int w = d->numWindows() - 1, T = d->windowFrames(), M = in_.layouts[0]->size();
  Eigen::Matrix3d R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = d->canonical_rotation[9 * w + 3 * r + c];
  const Eigen::Vector3d o(d->canonical_origin[3 * w], d->canonical_origin[3 * w + 1],
                          d->canonical_origin[3 * w + 2] - d->clips[0].ground);
  for (int t : {0, P - 1, P, T - 1}) {
    const int f = std::min(d->window_start[w] + t, frames - 1);
    for (int m = 0; m < M; m += 7) {
      const float* seq = d->sequence_markers[0].data() + (static_cast<std::size_t>(f) * M + m) * 3;
      const Eigen::Vector3d want = R * (Eigen::Vector3d(seq[0], seq[1], seq[2]) - o);
      const float* got = d->markers[0].data() + ((static_cast<std::size_t>(w) * T + t) * M + m) * 3;
      for (int a = 0; a < 3; ++a) EXPECT_NEAR(got[a], want[a], 1e-4) << "frame " << t;
    }
  }
}

TEST_F(ClipWindows, AClipShorterThanAHistoryIsRefused) {
  auto d = prepareClipWindows(clip(0.8), in_, options_);  // 13 frames at 15 fps
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().message().find("too short"), std::string::npos) << d.error().message();
  EXPECT_NE(d.error().message().find("a history needs 15"), std::string::npos)
      << d.error().message();
}

// `mojo prepare` keeps whole windows only: no window runs past a clip's end.
TEST_F(ClipWindows, DatasetsKeepWholeWindowsOnly) {
  PrepareInputs in;
  in.model = in_.model, in.model_path = in_.model_path, in.model_hash = in_.model_hash;
  in.layouts = in_.layouts;
  auto clips = discoverClips({clip(5.0)});
  ASSERT_TRUE(clips.ok());
  in.clips = *clips;
  options_.stride = 1;
  auto d = prepareDataset(in, options_);
  ASSERT_TRUE(d.ok()) << d.error().message();
  ASSERT_EQ(d->clips[0].frames, 76);
  EXPECT_EQ(d->numWindows(), 76 - 60 + 1);
  for (int w = 0; w < d->numWindows(); ++w) EXPECT_EQ(recordedFutureFrames(*d, w), 45);
}

}  // namespace
}  // namespace mojo::engine
