// A take's frames turned between the world and a history's canonical frame, checked against
// the body model itself: the take's bodies, evaluated, must give the take's markers and joints
// (a second way to the same positions), before and after a kept future; and the pick rules on a
// hand-made prediction.
#include "model/take_builder.h"

#include <gtest/gtest.h>

#include <cmath>

#include "engine/fit/clip_windows.h"
#include "engine/motion/bvh_writer.h"
#include "tests/engine/fit/walking_clip.h"
#include "tests/test_assets.h"
#include "tests/test_util.h"

namespace mojo::model {
namespace {

using engine::BodyPose;
using engine::kBodyJoints;

const Eigen::Matrix3d kYtoZ = engine::yUpToZUp();

struct ClipFixture {
  test::TempDir dir;
  const engine::BodyModel& body = test::builtinBody();
  const engine::MarkerLayout& layout = test::builtinLayout("CMU41");
  engine::MotionDataset d;
};

const ClipFixture& clip() {
  static ClipFixture* c = [] {
    auto* c = new ClipFixture;
    const std::string path = c->dir.file("walk.bvh");
    EXPECT_TRUE(engine::writeBvh(test::walkingClip(c->body, 3.0, 30), path).ok());
    engine::ClipWindowsInputs in;
    in.model = &c->body, in.model_hash = "0", in.layouts = {&c->layout};
    engine::PrepareOptions o;
    o.units = "m", o.threads = 1, o.retarget.shape_frames = 8;
    c->d = std::move(engine::prepareClipWindows(path, in, o)).value();
    return c;
  }();
  return *c;
}

// The largest distance between the body of take frame f, evaluated, and the take's markers and
// joints of that frame (metres).
double bodyMismatch(const engine::Take& t, const engine::BodyModel& body,
                    const engine::MarkerLayout& layout, int f) {
  auto out = body.evaluateSubset(t.bodyAt(f), layout.vertex_ids);
  EXPECT_TRUE(out.ok());
  double worst = 0;
  for (int m = 0; m < t.numMarkers(); ++m) {
    const float* p = t.markersAt(f) + 3 * m;
    worst = std::max(worst, (out->vertices[m] - Eigen::Vector3d(p[0], p[1], p[2])).norm());
  }
  for (int j = 0; j < kBodyJoints; ++j) {
    const float* p = t.jointsAt(f) + 3 * j;
    worst = std::max(worst, (out->joints[j] - Eigen::Vector3d(p[0], p[1], p[2])).norm());
  }
  return worst;
}

TEST(TakeBuilder, AClipsTakeHoldsItsBodiesInTheWorld) {
  const ClipFixture& c = clip();
  auto t = takeFromClip(c.d, c.body, 0, 40);
  ASSERT_TRUE(t.ok()) << t.error().message();
  EXPECT_EQ(t->frames(), 40);
  EXPECT_EQ(t->source_frames, 40);
  EXPECT_TRUE(t->seams.empty());
  EXPECT_EQ(t->layout, "CMU41");
  for (int f : {0, 17, 39}) EXPECT_LT(bodyMismatch(*t, c.body, c.layout, f), 1e-4) << f;
  // The soles on the floor (y = 0): the lowest marker over the frames is near it.
  double lowest = 1e9;
  for (int f = 0; f < t->frames(); ++f)
    for (int m = 0; m < t->numMarkers(); ++m)
      lowest = std::min<double>(lowest, t->markersAt(f)[3 * m + 1]);
  EXPECT_NEAR(lowest, 0.0, 0.01);
  EXPECT_FALSE(takeFromClip(c.d, c.body, 0, 0).ok());
  EXPECT_FALSE(takeFromClip(c.d, c.body, 0, c.d.clips[0].frames + 1).ok());
  EXPECT_FALSE(takeFromClip(c.d, c.body, 3, 20).ok());
}

// The history of a take that ends at frame 40 is the clip's window whose prediction starts at
// 40, and its bodies are the window's bodies in the canonical frame.
TEST(TakeBuilder, TheHistoryIsTheWindowAtTheTakesEnd) {
  const ClipFixture& c = clip();
  auto t = takeFromClip(c.d, c.body, 0, 40);
  ASSERT_TRUE(t.ok());
  auto h = takeHistory(*t, c.body, 15);
  ASSERT_TRUE(h.ok()) << h.error().message();
  const int w = engine::windowStartingPredictionAt(c.d, 40);
  ASSERT_GE(w, 0);
  const int T = c.d.windowFrames(), M = c.layout.size();
  ASSERT_EQ(h->markers.size(), 15u * M * 3);
  const float* want = c.d.markers[0].data() + static_cast<std::size_t>(w) * T * M * 3;
  double worst = 0;
  for (std::size_t i = 0; i < h->markers.size(); ++i)
    worst = std::max(worst, double(std::abs(h->markers[i] - want[i])));
  EXPECT_LT(worst, 1e-4);
  ASSERT_EQ(h->bodies.poses.size(), 15u);
  for (int f : {0, 14}) {
    BodyPose p = h->bodies.poses[f];
    p.betas = h->bodies.betas;
    auto out = c.body.evaluateSubset(p, c.layout.vertex_ids);
    ASSERT_TRUE(out.ok());
    for (int m = 0; m < M; m += 5) {
      const Eigen::Vector3d canonical = kYtoZ * out->vertices[m];
      const float* q = h->markers.data() + (static_cast<std::size_t>(f) * M + m) * 3;
      EXPECT_LT((canonical - Eigen::Vector3d(q[0], q[1], q[2])).norm(), 1e-4) << f << " " << m;
    }
  }
  EXPECT_FALSE(takeHistory(*t, c.body, 41).ok());
}

// A hand-made prediction from that history: sample 1 walks the last observed body forward 3 cm a
// frame and turns it (canonical frame); its markers and joints are the body's. Kept, the take's
// new frames are bodies whose evaluation gives the take's new markers and joints.
TEST(TakeBuilder, AKeptFutureContinuesTheBodyInTheWorld) {
  const ClipFixture& c = clip();
  auto t = takeFromClip(c.d, c.body, 0, 40);
  ASSERT_TRUE(t.ok());
  auto h = takeHistory(*t, c.body, 15);
  ASSERT_TRUE(h.ok());
  const int K = 2, F = 6, M = c.layout.size(), J = c.body.numJoints();
  PredictionResult r;
  r.samples = K, r.frames = F, r.markers = M, r.body_joints = J, r.frames_ready = F;
  r.betas = h->bodies.betas;
  r.sample_errors.assign(K, "");
  for (int k = 0; k < K; ++k)
    for (int i = 0; i < F; ++i) {
      BodyPose p = h->bodies.poses.back();
      p.betas = r.betas;
      p.translation.z() += 0.03 * (i + 1) * k;  // 3 cm a frame along the body frame's z
      engine::setJointRotation(
          &p, 0,
          Eigen::AngleAxisd(0.05 * i * k, Eigen::Vector3d::UnitY()) * engine::jointRotation(p, 0));
      auto out = c.body.evaluateSubset(p, c.layout.vertex_ids);
      ASSERT_TRUE(out.ok());
      for (const auto& v : out->vertices)
        for (int a = 0; a < 3; ++a) r.marker_positions.push_back(float((kYtoZ * v)[a]));
      for (int j = 0; j < kBodyJoints; ++j)
        for (int a = 0; a < 3; ++a) r.joint_positions.push_back(float((kYtoZ * out->joints[j])[a]));
      r.poses.insert(r.poses.end(), p.axis_angles.begin(), p.axis_angles.end());
      for (int a = 0; a < 3; ++a) r.translations.push_back(float(p.translation[a]));
    }
  engine::Take take = *t;
  ASSERT_TRUE(appendFuture(&take, *h, c.body, r, 1, 4).ok());
  EXPECT_EQ(take.frames(), 44);
  EXPECT_EQ(take.seams, (std::vector<int>{40}));
  EXPECT_TRUE(take.validate().ok());
  for (int f = 40; f < 44; ++f) EXPECT_LT(bodyMismatch(take, c.body, c.layout, f), 2e-4) << f;
  // Sample 1's first frame moved 3 cm from the last kept body: the pelvis steps 3 cm.
  const float* a = take.jointsAt(39);
  const float* b = take.jointsAt(40);
  EXPECT_NEAR(
      std::sqrt(std::pow(b[0] - a[0], 2) + std::pow(b[1] - a[1], 2) + std::pow(b[2] - a[2], 2)),
      0.03, 2e-3);
  EXPECT_FALSE(appendFuture(&take, *h, c.body, r, 2, 4).ok());  // no sample 3
  EXPECT_FALSE(appendFuture(&take, *h, c.body, r, 0, 7).ok());  // 7 frames of 6

  // The pick rules: sample 0 stands (its pelvis stays), sample 1 walks away.
  ContinueOptions o;
  o.has_goal = true;
  const Eigen::Vector3d end = h->frame.toWorld(Eigen::Vector3d(
      r.joint_positions[(static_cast<std::size_t>(1) * F + 3) * kBodyJoints * 3],
      r.joint_positions[(static_cast<std::size_t>(1) * F + 3) * kBodyJoints * 3 + 1],
      r.joint_positions[(static_cast<std::size_t>(1) * F + 3) * kBodyJoints * 3 + 2]));
  o.goal_x = end.x(), o.goal_z = -end.y();  // Y up: Z = -y of the Z-up world
  double score = -1;
  EXPECT_EQ(pickSample(r, *h, o, PickRule::kGoal, 4, 0, &score), 1);
  EXPECT_NEAR(score, 0.0, 1e-4);
  EXPECT_EQ(pickSample(r, *h, o, PickRule::kFirst, 4, 0, &score), 0);
  const int random = pickSample(r, *h, o, PickRule::kRandom, 4, 7, &score);
  EXPECT_EQ(pickSample(r, *h, o, PickRule::kRandom, 4, 7, &score), random);
  // A sample whose projection failed is passed over.
  r.sample_errors[1] = "frame 2: failed";
  EXPECT_EQ(pickSample(r, *h, o, PickRule::kGoal, 4, 0, &score), 0);
  // Steady keeps a pace of 0.45 m/s (3 cm a frame at 15 fps): the walking sample.
  r.sample_errors[1] = "";
  o.pace = 0.45;
  EXPECT_EQ(pickSample(r, *h, o, PickRule::kSteady, 4, 0, &score), 1);
  o.pace = 0.0;
  EXPECT_EQ(pickSample(r, *h, o, PickRule::kSteady, 4, 0, &score), 0);
}

TEST(TakeBuilder, OptionsAreChecked) {
  ContinueOptions o;
  EXPECT_TRUE(o.validate(45).ok());
  EXPECT_EQ(o.rule(), PickRule::kSteady);
  o.has_goal = true;
  EXPECT_EQ(o.rule(), PickRule::kGoal);
  o.seconds = 0;
  EXPECT_FALSE(o.validate(45).ok());
  o.seconds = 5;
  o.keep_frames = 46;
  EXPECT_FALSE(o.validate(45).ok());
  o.keep_frames = 0;
  o.pick = "nearest";
  EXPECT_FALSE(o.validate(45).ok());
  o.pick = "goal";
  o.has_goal = false;
  EXPECT_FALSE(o.validate(45).ok());
  o.has_goal = true;
  o.goal_x = std::nan("");
  EXPECT_FALSE(o.validate(45).ok());
}

}  // namespace
}  // namespace mojo::model
