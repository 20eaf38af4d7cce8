#include "engine/fit/dataset_builder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "engine/io/npz.h"
#include "engine/motion/bvh_writer.h"
#include "engine/motion/canonical_frame.h"
#include "tests/engine/fit/walking_clip.h"
#include "tests/test_assets.h"
#include "tests/test_util.h"

namespace mojo::engine {
namespace {

class DatasetBuilder : public ::testing::Test {
 protected:
  void SetUp() override {
    const BodyModel& body = test::builtinBody();
    std::filesystem::create_directories(dir_.file("clips"));
    ASSERT_TRUE(writeBvh(test::walkingClip(body, 8.5, 30), dir_.file("clips/walk_long.bvh")).ok());
    ASSERT_TRUE(writeBvh(test::walkingClip(body, 2.0, 30), dir_.file("clips/walk_short.bvh")).ok());
    test::writeFile(dir_.file("clips/broken.bvh"), "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0\n");
    in_.model = &body;
    in_.model_path = "mojo_body.npz";
    in_.model_hash = "0";
    in_.layouts = {&test::builtinLayout("CMU41"), &test::builtinLayout("SSM2_67")};
    auto clips = discoverClips({dir_.file("clips")});
    ASSERT_TRUE(clips.ok()) << clips.error().message();
    in_.clips = *clips;
    options_.units = "m";
    options_.threads = 2;
    options_.retarget.shape_frames = 8;  // fast enough for the sanitizer build
  }
  std::string skipReason(const MotionDataset& d, const std::string& name) {
    for (const auto& [path, reason] : d.skipped) {
      if (path.find(name) != std::string::npos) return reason;
    }
    return "";
  }
  test::TempDir dir_;
  PrepareInputs in_;
  PrepareOptions options_;
};

TEST_F(DatasetBuilder, WindowsInTheCanonicalFrameWithBadClipsSkipped) {
  auto d = prepareDataset(in_, options_);
  ASSERT_TRUE(d.ok()) << d.error().message();
  ASSERT_EQ(d->clips.size(), 1u);
  EXPECT_NE(d->clips[0].path.find("walk_long"), std::string::npos);
  // 8.5 s at 15 fps = 128 frames: windows at 0 and 60.
  ASSERT_EQ(d->numWindows(), 2);
  EXPECT_EQ(d->window_start[1], 60);
  EXPECT_EQ(d->window_source_frames[2], 120);  // source frame of 15 fps frame 60 at 30 fps
  EXPECT_NE(skipReason(*d, "walk_short").find("too short"), std::string::npos);
  EXPECT_NE(skipReason(*d, "broken"), "");
  EXPECT_LT(d->clips[0].mean_error, 0.005);  // the skeleton is the body's own
  EXPECT_EQ(d->clips[0].split, "train");     // matches no rule: --unmatched train
  const int T = d->windowFrames();
  for (int w = 0; w < d->numWindows(); ++w) {
    const float* j0 = d->joints.data() + static_cast<std::size_t>(w) * T * 22 * 3;
    // Frame 0: pelvis at the horizontal origin, hips along x (right hip at +x), z up.
    EXPECT_NEAR(j0[0], 0, 1e-5);
    EXPECT_NEAR(j0[1], 0, 1e-5);
    EXPECT_GT(j0[2], 0.7);
    EXPECT_LT(j0[3 * 1 + 0], 0);  // left hip
    EXPECT_GT(j0[3 * 2 + 0], 0);  // right hip
    EXPECT_NEAR(j0[3 * 1 + 1], j0[3 * 2 + 1], 1e-5);
    // Walking forward: the pelvis moves to +y over the window.
    const float* last = j0 + (T - 1) * 22 * 3;
    EXPECT_GT(last[1], 2.0);
    EXPECT_NEAR(last[0], 0, 0.2);
    EXPECT_LT(d->window_max_jump[w], 0.4);  // feet swing at up to ~4 m/s
    EXPECT_LT(d->window_max_accel[w], 0.2);
  }
  // The canonical transform maps the stored markers back to the world (Z up) body.
  const BodyModel& body = test::builtinBody();
  const MarkerLayout& cmu = test::builtinLayout("CMU41");
  BodyPose pose = body.restPose();
  pose.betas.assign(d->betas.begin(), d->betas.begin() + d->num_shapes);
  pose.translation = Eigen::Vector3d(d->trans[0], d->trans[1], d->trans[2]);
  for (int k = 0; k < 3 * d->num_joints; ++k) pose.axis_angles[k] = d->poses[k];
  auto out = body.evaluateSubset(pose, cmu.vertex_ids);
  ASSERT_TRUE(out.ok());
  CanonicalFrame frame;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) frame.rotation(r, c) = d->canonical_rotation[3 * r + c];
  frame.origin =
      Eigen::Vector3d(d->canonical_origin[0], d->canonical_origin[1], d->canonical_origin[2]);
  for (int m = 0; m < cmu.size(); ++m) {
    const Eigen::Vector3d c = frame.toCanonical(yUpToZUp() * out->vertices[m]);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(c[k], d->markers[0][3 * m + k], 2e-4);
  }
}

TEST_F(DatasetBuilder, SequencesHoldEveryFrameOfEveryCopy) {
  options_.mirror = true;
  auto d = prepareDataset(in_, options_);
  ASSERT_TRUE(d.ok()) << d.error().message();
  ASSERT_EQ(d->sequences.size(), 2u);  // the clip and its mirrored copy
  EXPECT_FALSE(d->sequences[0].mirrored);
  EXPECT_TRUE(d->sequences[1].mirrored);
  EXPECT_EQ(d->sequences[0].frames, d->clips[0].frames);
  EXPECT_EQ(d->sequences[1].first, d->clips[0].frames);
  EXPECT_EQ(d->sequenceFrames(), 2 * d->clips[0].frames);
  // Every fixed window is its sequence's frames in the window's canonical frame (the sequence
  // stores the world minus the clip's ground).
  const int T = d->windowFrames();
  for (int w = 0; w < d->numWindows(); ++w) {
    const auto& q = d->sequences[d->window_mirrored[w]];
    CanonicalFrame frame;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) frame.rotation(r, c) = d->canonical_rotation[9 * w + 3 * r + c];
    frame.origin = Eigen::Vector3d(d->canonical_origin[3 * w], d->canonical_origin[3 * w + 1],
                                   d->canonical_origin[3 * w + 2]);
    const int M = static_cast<int>(d->layouts[1].markers.size());
    double worst = 0;
    for (int t = 0; t < T; ++t)
      for (int m = 0; m < M; ++m) {
        const std::size_t s = (static_cast<std::size_t>(q.first + d->window_start[w] + t) * M + m);
        const float* p = d->sequence_markers[1].data() + 3 * s;
        const Eigen::Vector3d c =
            frame.toCanonical(Eigen::Vector3d(p[0], p[1], p[2] + d->clips[0].ground));
        const float* want =
            d->markers[1].data() + (static_cast<std::size_t>(w) * T + t) * M * 3 + 3 * m;
        for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(c[k] - want[k]));
      }
    EXPECT_LT(worst, 1e-5) << "window " << w;
  }
  for (int g : d->sequence_glitch) EXPECT_EQ(g, 0);  // a smooth walk
  // Written and read back unchanged; without sequences none are written.
  ASSERT_TRUE(writeMotionDataset(*d, dir_.file("seq.npz")).ok());
  auto back = readMotionDataset(dir_.file("seq.npz"));
  ASSERT_TRUE(back.ok()) << back.error().message();
  ASSERT_EQ(back->sequences.size(), 2u);
  EXPECT_EQ(back->sequences[1].first, d->sequences[1].first);
  EXPECT_EQ(back->sequence_markers[0], d->sequence_markers[0]);
  EXPECT_EQ(back->sequence_joints, d->sequence_joints);
  options_.sequences = false;
  auto plain = prepareDataset(in_, options_);
  ASSERT_TRUE(plain.ok());
  EXPECT_FALSE(plain->hasSequences());
}

TEST_F(DatasetBuilder, MirroredCopiesSwapSidesAndStrideOverlaps) {
  options_.mirror = true;
  options_.stride = 30;
  auto d = prepareDataset(in_, options_);
  ASSERT_TRUE(d.ok()) << d.error().message();
  // 128 frames, stride 30: starts 0, 30, 60 -> 3 windows, and 3 mirrored.
  ASSERT_EQ(d->numWindows(), 6);
  int mirrored = 0;
  for (int w = 0; w < 6; ++w) mirrored += d->window_mirrored[w];
  EXPECT_EQ(mirrored, 3);
  EXPECT_EQ(d->clips[0].windows, 3);
  // Window 3 mirrors window 0: its left hip follows the original right hip with x negated.
  const int T = d->windowFrames();
  ASSERT_EQ(d->window_mirrored[3], 1);
  ASSERT_EQ(d->window_start[3], 0);
  const float* a = d->joints.data();
  const float* b = d->joints.data() + 3ul * T * 22 * 3;
  double worst = 0;
  for (int t = 0; t < T; ++t) {
    for (auto [l, r] : {std::pair{1, 2}, {16, 17}, {20, 21}, {7, 8}}) {
      const float* ar = a + (t * 22 + r) * 3;
      const float* bl = b + (t * 22 + l) * 3;
      worst = std::max({worst, double(std::abs(-ar[0] - bl[0])), double(std::abs(ar[1] - bl[1])),
                        double(std::abs(ar[2] - bl[2]))});
    }
  }
  EXPECT_LT(worst, 0.01);  // metres: the built-in body is symmetric to mesh precision
}

// The horizontal distance (metres) the pelvis covers over sequence q, and its mean height.
void pelvisPath(const MotionDataset& d, int q, double* travel, double* height) {
  const auto& s = d.sequences[q];
  auto pelvis = [&](int f) {
    const float* p = d.sequence_joints.data() + static_cast<std::size_t>(s.first + f) * 22 * 3;
    return Eigen::Vector3d(p[0], p[1], p[2]);
  };
  *travel = (pelvis(s.frames - 1) - pelvis(0)).head<2>().norm();
  *height = 0;
  for (int f = 0; f < s.frames; ++f) *height += pelvis(f).z() / s.frames;
}

// The lengths (metres) of the thighs and shins at frame f of sequence q.
std::vector<double> legBones(const MotionDataset& d, int q, int f) {
  auto joint = [&](int j) {
    const float* p = d.sequence_joints.data() +
                     (static_cast<std::size_t>(d.sequences[q].first + f) * 22 + j) * 3;
    return Eigen::Vector3d(p[0], p[1], p[2]);
  };
  return {(joint(1) - joint(4)).norm(), (joint(2) - joint(5)).norm(), (joint(4) - joint(7)).norm(),
          (joint(5) - joint(8)).norm()};
}

TEST_F(DatasetBuilder, ShapeCopiesPutTrainingClipsOnOtherPerformersBodies) {
  // A second performer, taller (another skeleton: its own group and fitted shape).
  const BodyModel& body = test::builtinBody();
  std::vector<double> tall(body.numShapes(), 0.0);
  tall[0] = 3.0;
  ASSERT_TRUE(
      writeBvh(test::walkingClip(body, 8.5, 30, 0.7, tall), dir_.file("clips/walk_tall.bvh")).ok());
  in_.clips = *discoverClips({dir_.file("clips")});
  auto plain = prepareDataset(in_, options_);
  ASSERT_TRUE(plain.ok()) << plain.error().message();
  ASSERT_EQ(plain->clips.size(), 2u);
  ASSERT_EQ(plain->sequences.size(), 2u);
  options_.shape_copies = 1;
  auto d = prepareDataset(in_, options_);
  ASSERT_TRUE(d.ok()) << d.error().message();
  // Every clip and its copy on the other's body; the fixed windows are unchanged.
  ASSERT_EQ(d->sequences.size(), 4u);
  EXPECT_EQ(d->markers, plain->markers);
  EXPECT_EQ(d->joints, plain->joints);
  int q_own[2] = {-1, -1}, q_copy[2] = {-1, -1};
  for (int q = 0; q < 4; ++q)
    (d->sequences[q].shape == 0 ? q_own : q_copy)[d->sequences[q].clip] = q;
  // Asking for more copies than there are other performers gives one each.
  options_.shape_copies = 3;
  auto capped = prepareDataset(in_, options_);
  ASSERT_TRUE(capped.ok()) << capped.error().message();
  EXPECT_EQ(capped->sequences.size(), 4u);
  options_.shape_copies = 1;
  for (int c = 0; c < 2; ++c) ASSERT_TRUE(q_own[c] >= 0 && q_copy[c] >= 0) << "clip " << c;
  EXPECT_GT(d->clips[1].stature - d->clips[0].stature, 0.03) << "the second performer is taller";
  for (int c = 0; c < 2; ++c) {
    const int other = 1 - c;
    // The copy's legs are the other performer's (its own sequence says how long they are).
    const auto copy_bones = legBones(*d, q_copy[c], 10),
               donor_bones = legBones(*d, q_own[other], 10);
    for (int b = 0; b < 4; ++b) EXPECT_NEAR(copy_bones[b], donor_bones[b], 2e-3) << "bone " << b;
    // Its stride follows its legs: the path scales with the pelvis height (both grounded).
    double travel, height, copy_travel, copy_height;
    pelvisPath(*d, q_own[c], &travel, &height);
    pelvisPath(*d, q_copy[c], &copy_travel, &copy_height);
    EXPECT_GT(travel, 5.0);
    EXPECT_NEAR(copy_travel / travel, copy_height / height, 0.01);
    EXPECT_GT(std::abs(copy_height - height), 0.02);
    // Grounded on its own: the soles touch z = 0 (the lowest marker's 2nd percentile).
    const auto& s = d->sequences[q_copy[c]];
    const int M = static_cast<int>(d->layouts[0].markers.size());
    std::vector<double> lowest;
    for (int f = 0; f < s.frames; ++f) {
      double lo = 1e9;
      for (int m = 0; m < M; ++m)
        lo = std::min(
            lo,
            double(
                d->sequence_markers[0][(static_cast<std::size_t>(s.first + f) * M + m) * 3 + 2]));
      lowest.push_back(lo);
    }
    std::sort(lowest.begin(), lowest.end());
    EXPECT_NEAR(lowest[static_cast<std::size_t>(0.02 * (s.frames - 1))], 0, 1e-4);
  }
  // Written and read back with the copies marked.
  ASSERT_TRUE(writeMotionDataset(*d, dir_.file("shapes.npz")).ok());
  auto back = readMotionDataset(dir_.file("shapes.npz"));
  ASSERT_TRUE(back.ok()) << back.error().message();
  for (int q = 0; q < 4; ++q) EXPECT_EQ(back->sequences[q].shape, d->sequences[q].shape);
  // A file from before shape copies ([Q, 5] sequence_info) reads as the performers' own bodies.
  auto npz = NpzFile::read(dir_.file("shapes.npz"));
  ASSERT_TRUE(npz.ok());
  std::vector<std::int64_t> info5;
  for (const auto& q : d->sequences)
    info5.insert(info5.end(), {q.first, q.frames, q.clip, q.split, 0});
  npz->set("sequence_info", makeNpyArray(info5, {4, 5}));
  ASSERT_TRUE(npz->write(dir_.file("old.npz"), true).ok());
  auto old = readMotionDataset(dir_.file("old.npz"));
  ASSERT_TRUE(old.ok()) << old.error().message();
  for (const auto& q : old->sequences) EXPECT_EQ(q.shape, 0);

  // Mirrored: each shape copy is mirrored too (the copy's left leg is the original copy's right
  // one, reflected), and shares its copy's ground.
  options_.mirror = true;
  auto both = prepareDataset(in_, options_);
  ASSERT_TRUE(both.ok()) << both.error().message();
  ASSERT_EQ(both->sequences.size(), 8u);
  for (int c = 0; c < 2; ++c) {
    int straight = -1, mirrored = -1;
    for (int q = 0; q < 8; ++q)
      if (both->sequences[q].clip == c && both->sequences[q].shape == 1)
        (both->sequences[q].mirrored ? mirrored : straight) = q;
    ASSERT_TRUE(straight >= 0 && mirrored >= 0);
    const auto a = legBones(*both, straight, 20), b = legBones(*both, mirrored, 20);
    EXPECT_NEAR(a[0], b[1], 3e-3);  // left thigh of one = right thigh of the other
    EXPECT_NEAR(a[2], b[3], 3e-3);
    double ta, ha, tb, hb;
    pelvisPath(*both, straight, &ta, &ha);
    pelvisPath(*both, mirrored, &tb, &hb);
    EXPECT_NEAR(ta, tb, 0.01);
    EXPECT_NEAR(ha, hb, 0.005);
  }
  options_.mirror = false;

  // Validation and test performers never lend their bodies, nor get copies.
  SplitRules rules;
  rules.rules = {{"*walk_tall*", "validation", ""}};
  rules.unmatched = "train";
  in_.split = rules;
  auto split = prepareDataset(in_, options_);
  ASSERT_TRUE(split.ok()) << split.error().message();
  EXPECT_EQ(split->sequences.size(), 2u);
  for (const auto& q : split->sequences) EXPECT_EQ(q.shape, 0);
  options_.sequences = false;
  EXPECT_FALSE(prepareDataset(in_, options_).ok());
  options_.sequences = true;
  options_.shape_copies = 17;
  EXPECT_FALSE(options_.validate().ok());
}

TEST_F(DatasetBuilder, SplitRulesAndCancellation) {
  SplitRules rules;
  rules.rules = {{"*walk_long*", "validation", ""}};
  rules.unmatched = "";
  in_.split = rules;
  auto d = prepareDataset(in_, options_);
  ASSERT_TRUE(d.ok()) << d.error().message();
  EXPECT_EQ(d->clips[0].split, "validation");
  EXPECT_EQ(d->window_split[0], d->splitIndex("validation"));
  EXPECT_NE(skipReason(*d, "walk_short").find("excluded"), std::string::npos);

  std::atomic<bool> cancel{true};
  auto stopped = prepareDataset(in_, options_, {}, &cancel);
  ASSERT_FALSE(stopped.ok());
  EXPECT_NE(stopped.error().message().find("cancelled"), std::string::npos);
}

TEST_F(DatasetBuilder, RoundTripThroughTheFile) {
  auto d = prepareDataset(in_, options_);
  ASSERT_TRUE(d.ok()) << d.error().message();
  const std::string path = dir_.file("data.npz");
  ASSERT_TRUE(writeMotionDataset(*d, path).ok());
  auto back = readMotionDataset(path);
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_EQ(back->numWindows(), d->numWindows());
  EXPECT_EQ(back->layouts.size(), 2u);
  EXPECT_EQ(back->layouts[1].name, test::builtinLayout("SSM2_67").name);
  EXPECT_EQ(back->markers[1], d->markers[1]);
  EXPECT_EQ(back->joints, d->joints);
  EXPECT_EQ(back->clips[0].path, d->clips[0].path);
  EXPECT_EQ(back->skipped.size(), d->skipped.size());
  EXPECT_DOUBLE_EQ(back->canonical_origin[1], d->canonical_origin[1]);
}

TEST_F(DatasetBuilder, AmassClipsEvaluatedWithTheGivenModel) {
  // An AMASS-style file (Z up, SMPL-H pose layout) of the walk; the built-in body stands in for
  // the user's SMPL-X file it would be evaluated with.
  const int T = 130;
  std::vector<double> poses(T * 156, 0.0), trans(T * 3);
  const Eigen::Matrix3d up =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  for (int f = 0; f < T; ++f) {
    auto p = test::walkPose(f / 15.0, 0.0);
    for (int k = 3; k < 66; ++k) poses[f * 156 + k] = p[k];
    const Eigen::AngleAxisd g(up *
                              Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()).toRotationMatrix());
    for (int k = 0; k < 3; ++k) poses[f * 156 + k] = (g.angle() * g.axis())[k];
    trans[3 * f] = 0.05 * f, trans[3 * f + 1] = 0.02 * f, trans[3 * f + 2] = 0.0;
  }
  NpzFile npz;
  npz.set("poses", makeNpyArray(poses, {T, 156}));
  npz.set("trans", makeNpyArray(trans, {T, 3}));
  npz.set("betas", makeNpyArray(std::vector<double>(16, 0.0), {16}));
  npz.set("mocap_framerate", makeNpyArray(std::vector<double>{15.0}, {}));
  npz.set("gender", makeNpyString("neutral"));
  std::filesystem::create_directories(dir_.file("amass"));
  ASSERT_TRUE(npz.write(dir_.file("amass/walk_poses.npz")).ok());
  PrepareInputs in = in_;
  auto clips = discoverClips({dir_.file("amass")});
  ASSERT_TRUE(clips.ok());
  in.clips = *clips;
  auto without = prepareDataset(in, options_);
  ASSERT_TRUE(without.ok());
  EXPECT_EQ(without->numWindows(), 0);  // the clip needs --amass-model
  EXPECT_NE(skipReason(*without, "walk_poses").find("--amass-model"), std::string::npos);
  options_.amass_model = test::bodyPath(test::kBuiltinBody);
  auto d = prepareDataset(in, options_);
  ASSERT_TRUE(d.ok()) << d.error().message();
  ASSERT_EQ(d->numWindows(), 2);
  EXPECT_EQ(d->clips[0].family, "SMPL joints (AMASS)");
  EXPECT_LT(d->clips[0].mean_error, 0.005);
  const float* j0 = d->joints.data();
  EXPECT_NEAR(j0[0], 0, 1e-5);
  EXPECT_LT(j0[3], 0);    // left hip at -x
  EXPECT_GT(j0[2], 0.7);  // Z up
}

TEST_F(DatasetBuilder, InvalidInputsAreRefused) {
  PrepareOptions bad = options_;
  bad.fps = 0;
  EXPECT_FALSE(prepareDataset(in_, bad).ok());
  bad = options_;
  bad.max_marker_jump = -1;
  EXPECT_FALSE(prepareDataset(in_, bad).ok());
  PrepareInputs none = in_;
  none.layouts.clear();
  EXPECT_FALSE(prepareDataset(none, options_).ok());
  none = in_;
  none.clips.clear();
  EXPECT_FALSE(prepareDataset(none, options_).ok());
  none = in_;
  none.model = nullptr;
  EXPECT_FALSE(prepareDataset(none, options_).ok());
}

}  // namespace
}  // namespace mojo::engine
