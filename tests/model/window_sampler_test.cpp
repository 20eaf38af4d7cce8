// Windows drawn at random start frames from a dataset's sequences: each one equals the
// sequence's frames at some start, put in the canonical frame by engine/motion/canonical_frame
// (the function `mojo prepare` uses for its fixed windows); time scales take every s-th frame;
// glitch frames are never covered; draws are a function of the seed.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "engine/motion/canonical_frame.h"
#include "engine/motion/motion_dataset.h"
#include "model/window_data.h"

namespace mojo::model {
namespace {

constexpr int kFrames = 200;

// One training sequence of 22 joints (pelvis, hips turning and walking) and a 2-marker layout,
// plus its mirrored copy and a validation sequence. A glitch at frame 120 of the first.
engine::MotionDataset sequenceDataset() {
  engine::MotionDataset d;
  d.past_frames = 3, d.future_frames = 5;
  d.layouts = {{"L", {"A", "B"}}};
  for (int j = 0; j < 22; ++j) d.joint_names.push_back("j" + std::to_string(j));
  d.clips.resize(2);
  d.clips[0].split = "train", d.clips[1].split = "validation";
  d.markers.resize(1);  // no fixed windows
  d.sequence_markers.resize(1);
  auto add = [&](int clip, int split, bool mirrored, double turn) {
    engine::MotionDataset::Sequence q;
    q.first = d.sequenceFrames(), q.frames = kFrames, q.clip = clip, q.split = split;
    q.mirrored = mirrored;
    for (int f = 0; f < kFrames; ++f) {
      const double a = turn * f, px = 0.03 * f, py = 0.5 + 0.02 * f;
      const double hx = 0.1 * std::cos(a), hy = 0.1 * std::sin(a);
      for (int j = 0; j < 22; ++j) {
        double x = px + 0.01 * j, y = py, z = 0.9 + 0.01 * j;
        if (j == 0) x = px, y = py;
        if (j == 1) x = px - hx, y = py - hy;  // left hip
        if (j == 2) x = px + hx, y = py + hy;  // right hip
        d.sequence_joints.insert(d.sequence_joints.end(), {float(x), float(y), float(z)});
      }
      d.sequence_markers[0].insert(d.sequence_markers[0].end(),
                                   {float(px + hx), float(py + hy), 1.5f, float(px),
                                    float(py - 0.2), float(0.1 + 0.001 * f)});
      d.sequence_glitch.push_back(clip == 0 && !mirrored && f == 120 ? 1 : 0);
    }
    d.sequences.push_back(q);
  };
  add(0, 0, false, 0.01);
  add(0, 0, true, -0.02);
  add(1, 1, false, 0.0);
  EXPECT_TRUE(d.validate().ok()) << d.validate().error().message();
  return d;
}

// The sequence's frames from `start` every `step` frames in the canonical frame of the first.
std::vector<float> expectedWindow(const engine::MotionDataset& d, int q, double start, double step,
                                  int T) {
  const auto& s = d.sequences[q];
  auto joint = [&](int f, int j) {
    const float* p =
        d.sequence_joints.data() + (static_cast<std::size_t>(s.first + f) * 22 + j) * 3;
    return Eigen::Vector3d(p[0], p[1], p[2]);
  };
  const int f0 = static_cast<int>(start);
  auto frame = *engine::canonicalFrameFromHips(joint(f0, 0), joint(f0, 1), joint(f0, 2), 0.0);
  std::vector<float> out;
  for (int t = 0; t < T; ++t) {
    const int f = static_cast<int>(std::lround(start + step * t));
    for (int m = 0; m < 2; ++m) {
      const float* p =
          d.sequence_markers[0].data() + (static_cast<std::size_t>(s.first + f) * 2 + m) * 3;
      const Eigen::Vector3d c = frame.toCanonical(Eigen::Vector3d(p[0], p[1], p[2]));
      out.insert(out.end(), {float(c.x()), float(c.y()), float(c.z())});
    }
  }
  return out;
}

// The (sequence, start) whose expected window matches w best, and the max difference; over the
// first `sequences` sequences of d.
double bestMatch(const engine::MotionDataset& d, const float* w, int T, double step, int* q_out,
                 int* start_out, int sequences = 2) {
  double best = 1e9;
  for (int q = 0; q < sequences; ++q)
    for (int s = 0; s + step * (T - 1) < kFrames; ++s) {
      auto e = expectedWindow(d, q, s, step, T);
      double worst = 0;
      for (std::size_t k = 0; k < e.size(); ++k)
        worst = std::max(worst, double(std::abs(e[k] - w[k])));
      if (worst < best) best = worst, *q_out = q, *start_out = s;
    }
  return best;
}

TEST(WindowSampler, WindowsAreCanonicalSequenceFrames) {
  const auto d = sequenceDataset();
  auto s = WindowSampler::create(d, "L", "train", true);
  ASSERT_TRUE(s.ok()) << s.error().message();
  EXPECT_EQ(s->sequences(), 2);
  EXPECT_EQ(s->dims(), 6);
  const int T = 8;
  // Every start of both sequences fits except those whose window covers frame 120 of the first.
  EXPECT_EQ(s->validStarts(1.0), 2L * (kFrames - T + 1) - (T - 1));
  WindowDrawOptions o;
  o.count = 40;
  auto w = s->draw(o, 7);
  ASSERT_TRUE(w.ok()) << w.error().message();
  ASSERT_EQ(w->sizes(), (std::vector<int64_t>{40, T, 6}));
  std::set<int> sequences_seen;
  for (int i = 0; i < 40; ++i) {
    int q = -1, start = -1;
    const double err = bestMatch(d, w->data_ptr<float>() + i * T * 6, T, 1.0, &q, &start);
    EXPECT_LT(err, 1e-5) << "window " << i;
    sequences_seen.insert(q);
    if (q == 0) {
      EXPECT_FALSE(start < 120 && start + T - 1 >= 120) << "covers the glitch";
    }
  }
  EXPECT_EQ(sequences_seen.size(), 2u);  // the mirrored copy is drawn too
  // Deterministic in the seed.
  EXPECT_TRUE(torch::equal(*w, *s->draw(o, 7)));
  EXPECT_FALSE(torch::equal(*w, *s->draw(o, 8)));
  // Without mirrored copies only the first sequence.
  auto plain = WindowSampler::create(d, "L", "train", false);
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(plain->sequences(), 1);
}

TEST(WindowSampler, TimeScaleTakesEverySthFrame) {
  const auto d = sequenceDataset();
  auto s = WindowSampler::create(d, "L", "train", true);
  ASSERT_TRUE(s.ok());
  WindowDrawOptions o;
  o.count = 10;
  o.min_scale = o.max_scale = 2.0;
  auto w = s->draw(o, 3);
  ASSERT_TRUE(w.ok()) << w.error().message();
  for (int i = 0; i < 10; ++i) {
    int q = -1, start = -1;
    EXPECT_LT(bestMatch(d, w->data_ptr<float>() + i * 8 * 6, 8, 2.0, &q, &start), 1e-5) << i;
  }
  // A range of scales: the windows span between 0.8 and 1.25 times as many frames.
  o.min_scale = 0.8, o.max_scale = 1.25, o.count = 200;
  auto r = s->draw(o, 5);
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE((WindowDrawOptions{0, 1, 1}.validate().ok()));
  EXPECT_FALSE((WindowDrawOptions{5, 1.5, 1.2}.validate().ok()));
}

TEST(WindowSampler, JointsAndRefusals) {
  auto d = sequenceDataset();
  auto j = WindowSampler::create(d, "joints", "validation", true);
  ASSERT_TRUE(j.ok()) << j.error().message();
  EXPECT_EQ(j->dims(), 66);
  WindowDrawOptions o;
  o.count = 3;
  auto w = j->draw(o, 1);
  ASSERT_TRUE(w.ok());
  // The pelvis of the first frame sits at the origin; the right hip on +x.
  for (int i = 0; i < 3; ++i) {
    const float* p = w->data_ptr<float>() + i * 8 * 66;
    EXPECT_NEAR(p[0], 0, 1e-5);
    EXPECT_NEAR(p[1], 0, 1e-5);
    EXPECT_GT(p[6], 0.05);
    EXPECT_NEAR(p[7], 0, 1e-5);
  }
  EXPECT_FALSE(WindowSampler::create(d, "L", "test", true).ok());
  EXPECT_FALSE(WindowSampler::create(d, "SSM2_67", "train", true).ok());
  d.sequences.clear(), d.sequence_joints.clear(), d.sequence_glitch.clear();
  d.sequence_markers.clear();
  auto none = WindowSampler::create(d, "L", "train", true);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message().find("no sequences"), std::string::npos);
}

TEST(WindowSampler, ShapeCopiesAreDrawnOnlyWhenAsked) {
  auto d = sequenceDataset();
  // A shape copy of the first sequence: the same frames 5 m away and 10 % larger (another body).
  const auto& s = d.sequences[0];
  engine::MotionDataset::Sequence q = s;
  q.first = d.sequenceFrames(), q.shape = 1;
  for (int f = 0; f < s.frames; ++f) {
    const std::size_t g = static_cast<std::size_t>(s.first) + f;
    for (int k = 0; k < 22 * 3; ++k)
      d.sequence_joints.push_back(1.1f * d.sequence_joints[g * 66 + k] + (k % 3 == 0 ? 5.f : 0.f));
    for (int k = 0; k < 6; ++k)
      d.sequence_markers[0].push_back(1.1f * d.sequence_markers[0][g * 6 + k] +
                                      (k % 3 == 0 ? 5.f : 0.f));
    d.sequence_glitch.push_back(d.sequence_glitch[g]);
  }
  d.sequences.push_back(q);
  ASSERT_TRUE(d.validate().ok()) << d.validate().error().message();
  auto with = WindowSampler::create(d, "L", "train", true, true);
  auto without = WindowSampler::create(d, "L", "train", true, false);
  ASSERT_TRUE(with.ok() && without.ok());
  EXPECT_EQ(with->sequences(), 3);
  EXPECT_EQ(without->sequences(), 2);
  WindowDrawOptions o;
  o.count = 60;
  const int T = d.windowFrames();
  int from_copy[2] = {0, 0};
  for (int use = 0; use < 2; ++use) {
    auto w = (use ? with : without)->draw(o, 7);
    ASSERT_TRUE(w.ok());
    for (int i = 0; i < o.count; ++i) {
      int qq = -1, start = -1;
      // A window of the copy matches no original sequence (its body is 10 % larger).
      if (bestMatch(d, w->data_ptr<float>() + i * T * 6, T, 1.0, &qq, &start) > 1e-3)
        ++from_copy[use];
    }
  }
  EXPECT_EQ(from_copy[0], 0);
  EXPECT_GT(from_copy[1], 5);  // about a third of 60
}

// A walk along a gentle curve at 1.3 m/s with a 1 s gait cycle (15 frames at 15 fps), `frames`
// long, as one training sequence (22 joints: pelvis, left and right hip across the body, the
// rest swinging; markers A and B on joints 5 and 9), followed by a standing sequence of the same
// length that sways in the same cycle.
engine::MotionDataset walkDataset(int frames) {
  engine::MotionDataset d;
  d.fps = 15, d.past_frames = 3, d.future_frames = 12;
  d.layouts = {{"L", {"A", "B"}}};
  for (int j = 0; j < 22; ++j) d.joint_names.push_back("j" + std::to_string(j));
  d.clips.resize(2);
  d.clips[0].split = "train", d.clips[1].split = "train";
  d.clips[0].path = "walk.bvh", d.clips[1].path = "sway.bvh";
  d.markers.resize(1);
  d.sequence_markers.resize(1);
  for (int clip = 0; clip < 2; ++clip) {
    engine::MotionDataset::Sequence q;
    q.first = d.sequenceFrames(), q.frames = frames, q.clip = clip, q.split = 0;
    const double speed = clip == 0 ? 1.3 : 0.0, turn = 0.2;
    for (int f = 0; f < frames; ++f) {
      const double t = f / d.fps, heading = 0.4 + turn * t;
      const Eigen::Vector2d pelvis =
          (speed / turn) *
          Eigen::Vector2d(std::sin(heading) - std::sin(0.4), -(std::cos(heading) - std::cos(0.4)));
      const Eigen::Vector2d forward(std::cos(heading), std::sin(heading));
      const Eigen::Vector2d left(-std::sin(heading), std::cos(heading));
      std::vector<Eigen::Vector3d> joints(22);
      for (int j = 0; j < 22; ++j) {
        const double phase = 2 * M_PI * t + 0.7 * j;
        double side = 0.02 * (j % 5) - 0.04, ahead = 0.01 * j * std::sin(phase);
        if (j == 0) side = 0, ahead = 0;
        if (j == 1) side = 0.1, ahead = 0;   // left hip
        if (j == 2) side = -0.1, ahead = 0;  // right hip
        const Eigen::Vector2d xy = pelvis + ahead * forward + side * left;
        joints[j] = {xy.x(), xy.y(), 0.9 + 0.03 * j + 0.02 * std::cos(phase)};
        d.sequence_joints.insert(
            d.sequence_joints.end(),
            {float(joints[j].x()), float(joints[j].y()), float(joints[j].z())});
      }
      for (int j : {5, 9})
        d.sequence_markers[0].insert(
            d.sequence_markers[0].end(),
            {float(joints[j].x()), float(joints[j].y()), float(joints[j].z())});
      d.sequence_glitch.push_back(0);
    }
    d.sequences.push_back(q);
  }
  EXPECT_TRUE(d.validate().ok()) << d.validate().error().message();
  return d;
}

TEST(WindowSampler, LocomotionLoopsCarryAWalkOnAsItWouldHaveGoneOn) {
  // A 3 s walk carried on by 2 s of loops: every drawn window, those reaching into the loops
  // included, is a window of the same walk recorded 6 s long.
  const auto clip = walkDataset(45), truth = walkDataset(90);
  const int T = clip.windowFrames();
  auto plain = WindowSampler::create(clip, "L", "train", false);
  auto looped = WindowSampler::create(clip, "L", "train", false, true, {}, 2.0);
  ASSERT_TRUE(plain.ok() && looped.ok()) << looped.error().message();
  EXPECT_EQ(plain->loopedSequences(), 0);
  EXPECT_EQ(looped->loopedSequences(), 1);  // the walk, not the standing sway
  EXPECT_EQ(looped->loopedClips(), std::vector<std::string>{"walk.bvh"});
  // The loop ends within 0.5 s of the clip's end and adds 30 frames after it.
  EXPECT_GE(looped->loopedFrames(), 30 - 8);
  EXPECT_LE(looped->loopedFrames(), 30);
  EXPECT_EQ(looped->validStarts(1.0), plain->validStarts(1.0) + looped->loopedFrames());
  WindowDrawOptions o;
  o.count = 80;
  std::vector<int> drawn;
  auto w = looped->draw(o, 3, &drawn);
  ASSERT_TRUE(w.ok()) << w.error().message();
  int beyond_the_clip = 0;
  for (int i = 0; i < o.count; ++i) {
    if (drawn[i] != 0) continue;  // the standing sequence
    double best = 1e9;
    int best_start = -1;
    for (int start = 0; start + T <= 90; ++start) {
      auto e = expectedWindow(truth, 0, start, 1.0, T);
      double worst = 0;
      for (std::size_t k = 0; k < e.size(); ++k)
        worst = std::max(worst, double(std::abs(e[k] - w->data_ptr<float>()[i * T * 6 + k])));
      if (worst < best) best = worst, best_start = start;
    }
    EXPECT_LT(best, 1e-4) << "window " << i << " (start " << best_start << ")";
    beyond_the_clip += best_start + T > 45;
  }
  EXPECT_GT(beyond_the_clip, 10);
  EXPECT_FALSE(WindowSampler::create(clip, "L", "train", false, true, {}, -1).ok());
}

}  // namespace
}  // namespace mojo::model

namespace mojo::model {
namespace {

TEST(SourceWeights, ParseAndPrint) {
  auto w = parseSourceWeights(" */cmu_daz_dance/* = 0.25,*mb*=3");
  ASSERT_TRUE(w.ok()) << w.error().message();
  ASSERT_EQ(w->size(), 2u);
  EXPECT_EQ((*w)[0].pattern, "*/cmu_daz_dance/*");
  EXPECT_EQ((*w)[0].weight, 0.25);
  EXPECT_EQ((*w)[1].pattern, "*mb*");
  EXPECT_EQ((*w)[1].weight, 3);
  EXPECT_TRUE(parseSourceWeights("")->empty());
  EXPECT_TRUE(parseSourceWeights("  ")->empty());
  // The canonical form: no spaces, the shortest decimal that reads back, and it parses back.
  EXPECT_EQ(formatSourceWeights(*w), "*/cmu_daz_dance/*=0.25,*mb*=3");
  EXPECT_EQ(formatSourceWeights(*parseSourceWeights("*a* = 0.250, *b*=1e1,*c*=0.1")),
            "*a*=0.25,*b*=10,*c*=0.1");
  EXPECT_EQ(formatSourceWeights(*parseSourceWeights("*a*=0.30000000000000004")),
            "*a*=0.30000000000000004");
  EXPECT_EQ(formatSourceWeights({}), "");
  // Each refusal names the entry and what was expected.
  const std::vector<std::pair<const char*, const char*>> bad = {
      {"dance", "entry 1 (\"dance\"): expected PATTERN=WEIGHT"},
      {"*a*=1,=1", "entry 2 (\"=1\"): the pattern is empty"},
      {"*a*=x", "entry 1 (\"*a*=x\"): the weight must be a number from 0 to 100, not \"x\""},
      {"*a*=", "the weight must be a number from 0 to 100, not \"\""},
      {"*a*=1 x", "not \"1 x\""},
      {"*a*=0x1p-2", "not \"0x1p-2\""},
      {"*a*=nan", "not \"nan\""},
      {"*a*=1e400", "not \"1e400\""},
      {"*a*=-0.5", "the weight must be 0 to 100, not -0.5"},
      {"*a*=101", "the weight must be 0 to 100, not 101"},
      {"*a*=1,*b*=2,*a*=2", "entry 3 (\"*a*=2\"): the pattern \"*a*\" is given twice"},
      {"*a*=1,", "a trailing ','"},
  };
  for (const auto& [text, message] : bad) {
    auto e = parseSourceWeights(text);
    ASSERT_FALSE(e.ok()) << text;
    EXPECT_NE(e.error().message().find(std::string("source_weights: ")), std::string::npos);
    EXPECT_NE(e.error().message().find(message), std::string::npos)
        << text << ": " << e.error().message();
  }
}

TEST(SourceWeights, FirstMatchingPatternGivesTheWeight) {
  auto w = *parseSourceWeights("*/dance/salsa*=0,*/dance/*=0.5");
  int k = -2;
  EXPECT_EQ(sourceWeightOf(w, "/data/mocap/dance/salsa_1.bvh", &k), 0);
  EXPECT_EQ(k, 0);
  EXPECT_EQ(sourceWeightOf(w, "/data/mocap/dance/tango.bvh", &k), 0.5);  // '*' crosses '/'
  EXPECT_EQ(k, 1);
  EXPECT_EQ(sourceWeightOf(w, "/data/mocap/walk/01.bvh", &k), 1);
  EXPECT_EQ(k, -1);
  EXPECT_EQ(sourceWeightOf({}, "anything"), 1);
}

// Two training clips of equal length ("walk" with its mirror, "dance"): the drawn windows'
// sequences follow the weights. The dance is the walk's frames with its markers 0.3 m higher, so
// a window tells which sequence it came from.
engine::MotionDataset twoClipDataset() {
  auto d = sequenceDataset();
  d.clips[0].path = "/mocap/walk/a.bvh";
  d.clips[1].path = "/mocap/val/b.bvh";
  d.clips.push_back(d.clips[0]);
  d.clips[2].path = "/mocap/dance/c.bvh";
  // A copy of the walk's frames (without its glitch) as clip 2's sequence.
  const auto& s = d.sequences[0];
  engine::MotionDataset::Sequence q = s;
  q.first = d.sequenceFrames(), q.clip = 2;
  for (int f = 0; f < s.frames; ++f) {
    const std::size_t g = static_cast<std::size_t>(s.first) + f;
    for (int k = 0; k < 66; ++k) d.sequence_joints.push_back(d.sequence_joints[g * 66 + k]);
    for (int k = 0; k < 6; ++k)
      d.sequence_markers[0].push_back(d.sequence_markers[0][g * 6 + k] + (k % 3 == 2 ? 0.3f : 0.f));
    d.sequence_glitch.push_back(0);
  }
  d.sequences.push_back(q);
  EXPECT_TRUE(d.validate().ok()) << d.validate().error().message();
  return d;
}

TEST(SourceWeights, DrawsFollowTheWeights) {
  const auto d = twoClipDataset();
  WindowDrawOptions o;
  o.count = 4000;
  auto countDance = [&](const std::string& text, double* share) {
    auto s = WindowSampler::create(d, "L", "train", true, true, *parseSourceWeights(text));
    EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message());
    if (!s.ok()) return -1;
    std::vector<int> drawn;
    auto w = s->draw(o, 11, &drawn);
    EXPECT_TRUE(w.ok());
    int dance = 0;
    for (int q : drawn) {
      EXPECT_TRUE(q == 0 || q == 1 || q == 3) << q;  // training sequences only
      dance += q == 3;
    }
    if (share) *share = s->sourceShares().empty() ? -1 : s->sourceShares()[0].share;
    return dance;
  };
  // Uniform: the walk has two sequences (itself and its mirror), the dance one, 200 frames each.
  // A window of 8 frames fits at 193 starts of each, 186 of the walk's own (its glitch at frame
  // 120 rejects 7): the dance gets 193 / 572 of the windows (binomial sd 0.0075 at 4000).
  const int uniform = countDance("", nullptr);
  EXPECT_NEAR(uniform / 4000.0, 193.0 / 572, 0.03);
  // Weight 3 on the dance: 3 / (3 + 2) of the frames, 579 / 958 of the starts that fit (the
  // expected share the sampler reports).
  double share = 0;
  const int heavy = countDance("*/dance/*=3", &share);
  EXPECT_NEAR(share, 579.0 / 958, 1e-12);
  EXPECT_NEAR(heavy / 4000.0, 579.0 / 958, 0.03);
  // Weight 0: never drawn; weight 0 on everything else: only the dance.
  EXPECT_EQ(countDance("*/dance/*=0", &share), 0);
  EXPECT_EQ(share, 0);
  EXPECT_EQ(countDance("*/walk/*=0", &share), 4000);
  // Weights of 1 take the unweighted draw (so runs from before source weights resume exactly);
  // weights of 2 everywhere take the weighted arithmetic, which is exact at a power of 2: the
  // same windows.
  auto plain = WindowSampler::create(d, "L", "train", true, true);
  auto ones = WindowSampler::create(d, "L", "train", true, true, *parseSourceWeights("*=1"));
  auto twos = WindowSampler::create(d, "L", "train", true, true, *parseSourceWeights("*=2"));
  ASSERT_TRUE(plain.ok() && ones.ok() && twos.ok());
  EXPECT_TRUE(torch::equal(*plain->draw(o, 5), *ones->draw(o, 5)));
  EXPECT_TRUE(torch::equal(*plain->draw(o, 5), *twos->draw(o, 5)));
  // The unweighted draw itself is pinned: the sequences and first frames of seed 5's first
  // windows, recorded in session 16 (the unweighted arithmetic is unchanged since random windows
  // came in: earlier runs resume exactly). A change to it would break those resumes.
  {
    WindowDrawOptions few;
    few.count = 6;
    std::vector<int> drawn;
    auto p = plain->draw(few, 5, &drawn);
    ASSERT_TRUE(p.ok());
    const int T = d.windowFrames();
    std::vector<int> starts;
    for (int i = 0; i < few.count; ++i) {
      int q = -1, start = -1;
      EXPECT_LT(bestMatch(d, p->data_ptr<float>() + i * T * 6, T, 1.0, &q, &start, 4), 1e-4);
      EXPECT_EQ(q, drawn[i]);
      starts.push_back(start);
    }
    std::string got;
    for (int i = 0; i < few.count; ++i)
      got += std::to_string(drawn[i]) + ":" + std::to_string(starts[i]) + " ";
    EXPECT_EQ(got, "0:23 3:5 0:57 3:12 0:131 1:143 ");
  }
  // A weighted draw is a function of the seed, and its windows are the sequences' frames.
  auto w = WindowSampler::create(d, "L", "train", true, true, *parseSourceWeights("*/dance/*=3"));
  ASSERT_TRUE(w.ok());
  o.count = 20;
  std::vector<int> drawn;
  auto a = w->draw(o, 9, &drawn), b = w->draw(o, 9);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_TRUE(torch::equal(*a, *b));
  const int T = d.windowFrames();
  int from_dance = 0;
  for (int i = 0; i < o.count; ++i) {
    int q = -1, start = -1;
    EXPECT_LT(bestMatch(d, a->data_ptr<float>() + i * T * 6, T, 1.0, &q, &start, 4), 1e-4);
    EXPECT_EQ(q, drawn[i]) << i;  // the window is the reported sequence's
    from_dance += q == 3;
  }
  EXPECT_GT(from_dance, 5);
}

TEST(SourceWeights, RefusedWhereTheyWeighNothing) {
  const auto d = twoClipDataset();
  auto typo =
      WindowSampler::create(d, "L", "train", true, true, *parseSourceWeights("*/danse/*=2"));
  ASSERT_FALSE(typo.ok());
  EXPECT_NE(typo.error().message().find("\"*/danse/*\" matches no clip of split 'train'"),
            std::string::npos)
      << typo.error().message();
  // The validation clip is not in the training split.
  EXPECT_FALSE(
      WindowSampler::create(d, "L", "train", true, true, *parseSourceWeights("*/val/*=2")).ok());
  auto none = WindowSampler::create(d, "L", "train", true, true, *parseSourceWeights("*=0"));
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message().find("every clip of split 'train' weighs 0"), std::string::npos);
  // A pattern behind a broader one weighs nothing.
  auto shadowed = WindowSampler::create(d, "L", "train", true, true,
                                        *parseSourceWeights("*/mocap/*=0.5,*/dance/*=2"));
  ASSERT_FALSE(shadowed.ok());
  EXPECT_NE(shadowed.error().message().find(
                "\"*/dance/*\" weighs nothing: an earlier pattern matches every clip it matches"),
            std::string::npos)
      << shadowed.error().message();
  // A clip too short for a window weighs nothing either.
  auto d2 = d;
  d2.clips.push_back(d.clips[0]);
  d2.clips.back().path = "/mocap/short/d.bvh";
  engine::MotionDataset::Sequence q = d.sequences[0];
  q.first = d2.sequenceFrames(), q.frames = 5, q.clip = 3, q.mirrored = false;
  for (int f = 0; f < 5; ++f) {
    for (int k = 0; k < 66; ++k) d2.sequence_joints.push_back(d.sequence_joints[f * 66 + k]);
    for (int k = 0; k < 6; ++k) d2.sequence_markers[0].push_back(d.sequence_markers[0][f * 6 + k]);
    d2.sequence_glitch.push_back(0);
  }
  d2.sequences.push_back(q);
  ASSERT_TRUE(d2.validate().ok()) << d2.validate().error().message();
  auto short_clip =
      WindowSampler::create(d2, "L", "train", true, true, *parseSourceWeights("*/short/*=2"));
  ASSERT_FALSE(short_clip.ok());
  EXPECT_NE(short_clip.error().message().find("matches only clips in which no window of 8 frames"),
            std::string::npos)
      << short_clip.error().message();
  EXPECT_TRUE(
      WindowSampler::create(d2, "L", "train", true, true, *parseSourceWeights("*/short/*=0")).ok());
}

}  // namespace
}  // namespace mojo::model
