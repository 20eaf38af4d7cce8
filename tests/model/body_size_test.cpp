// Body-size normalisation (model/body_size.h): the size measured on hand-made frames, its
// scaling with the body, the points it needs, and bad input.
#include "model/body_size.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "engine/body/smpl_skeleton.h"

namespace mojo::model {
namespace {

// Five named points and one unrelated: LKNE, LANK, RKNE, RANK, LFWT, RFWT, C7, LBWT, RBWT, X.
const std::vector<std::string> kNames = {"LKNE", "LANK", "RKNE", "RANK", "LFWT",
                                         "RFWT", "C7",   "LBWT", "RBWT", "X"};

// One frame [10 points x 3]: shanks 0.4 (vertical), thighs 0.5 (3-4-5 in x and z: 0.3, 0.4),
// trunk 0.6 from C7 to the middle of the back waist.
std::vector<float> frame() {
  return {
      0.1f,  0, 0.5f,  // LKNE
      0.1f,  0, 0.1f,  // LANK: 0.4 below
      -0.1f, 0, 0.5f,  // RKNE
      -0.1f, 0, 0.1f,  // RANK
      0.4f,  0, 0.9f,  // LFWT: (0.3, 0, 0.4) from LKNE
      -0.4f, 0, 0.9f,  // RFWT
      0,     0, 1.5f,  // C7
      0.1f,  0, 0.9f,  // LBWT
      -0.1f, 0, 0.9f,  // RBWT: the middle (0, 0, 0.9) is 0.6 below C7
      5,     5, 5,     // X: not measured
  };
}

TEST(BodySize, MeasuresShanksThighsAndTrunk) {
  auto m = bodySizeMeasure(kNames);
  ASSERT_TRUE(m.ok()) << m.error().message();
  EXPECT_EQ(m->points, 10);
  auto s = m->measure(frame());
  ASSERT_TRUE(s.ok()) << s.error().message();
  EXPECT_NEAR(*s, 0.4 + 0.4 + 0.5 + 0.5 + 0.6, 1e-6);
  // The mean over frames: a second frame at twice the size gives 1.5 times the first's.
  std::vector<float> two = frame();
  for (float v : frame()) two.push_back(2 * v);
  auto s2 = m->measure(two);
  ASSERT_TRUE(s2.ok());
  EXPECT_NEAR(*s2, 1.5 * 2.4, 1e-6);
}

TEST(BodySize, ScalesWithTheBodyAndNotWithItsPlace) {
  auto m = bodySizeMeasure(kNames);
  ASSERT_TRUE(m.ok());
  std::vector<float> big = frame(), moved = frame();
  for (float& v : big) v *= 1.25f;
  for (std::size_t i = 0; i < moved.size(); ++i) moved[i] += i % 3 == 0 ? 3.0f : -1.0f;
  auto a = m->measure(frame()), b = m->measure(big), c = m->measure(moved);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_NEAR(*b, 1.25 * *a, 1e-5);
  EXPECT_NEAR(*c, *a, 1e-5);
}

TEST(BodySize, ScaleIsTheReferenceOverTheSizeClamped) {
  EXPECT_DOUBLE_EQ(sizeScale(2.0, 2.5), 0.8);
  EXPECT_DOUBLE_EQ(sizeScale(2.0, 0.5), kMaxSizeScale);
  EXPECT_DOUBLE_EQ(sizeScale(2.0, 100.0), kMinSizeScale);
  EXPECT_DOUBLE_EQ(sizeScale(0.0, 2.0), 1.0);  // no reference: no scaling
}

TEST(BodySize, MedianOverWindowHistories) {
  auto m = bodySizeMeasure(kNames);
  ASSERT_TRUE(m.ok());
  // Three windows of 3 frames, the history their first 2: sizes 2.4 x 1, x 3, x 2 (the third
  // frame of each, x 10, is not history).
  std::vector<float> windows;
  for (float s : {1.0f, 3.0f, 2.0f})
    for (float f : {s, s, 10.0f})
      for (float v : frame()) windows.push_back(f * v);
  auto med = medianHistorySize(*m, windows, 3, 3, 2);
  ASSERT_TRUE(med.ok()) << med.error().message();
  EXPECT_NEAR(*med, 2.0 * 2.4, 1e-5);
  // An even count: the mean of the middle two (sizes x 1, 2, 3, 4 -> x 2.5).
  std::vector<float> four = windows;
  for (float f : {4.0f, 4.0f, 10.0f})
    for (float v : frame()) four.push_back(f * v);
  auto even = medianHistorySize(*m, four, 4, 3, 2);
  ASSERT_TRUE(even.ok());
  EXPECT_NEAR(*even, 2.5 * 2.4, 1e-5);
  EXPECT_FALSE(medianHistorySize(*m, windows, 4, 3, 2).ok());  // not 4 windows
  EXPECT_FALSE(medianHistorySize(*m, windows, 3, 3, 4).ok());  // history longer than a window
}

TEST(BodySize, SmplJointsWhenThereAreNoMarkers) {
  auto m = bodySizeMeasure(engine::smplBodyJointNames());
  ASSERT_TRUE(m.ok()) << m.error().message();
  EXPECT_EQ(m->points, 22);
  EXPECT_EQ(m->segments.size(), 5u);
}

TEST(BodySize, RefusesMissingPointsAndBadFrames) {
  std::vector<std::string> no_c7 = kNames;
  no_c7[6] = "CLAV";
  auto m = bodySizeMeasure(no_c7);
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.error().message().find("'C7'"), std::string::npos) << m.error().message();
  auto ok = bodySizeMeasure(kNames);
  ASSERT_TRUE(ok.ok());
  std::vector<float> f = frame();
  f.pop_back();
  EXPECT_FALSE(ok->measure(f).ok());   // not whole frames
  EXPECT_FALSE(ok->measure({}).ok());  // no frames
  f = frame();
  f[0] = std::numeric_limits<float>::quiet_NaN();
  auto nan = ok->measure(f);
  ASSERT_FALSE(nan.ok());
  EXPECT_NE(nan.error().message().find("non-finite"), std::string::npos);
  EXPECT_FALSE(ok->measure(std::vector<float>(30, 0.5f)).ok());  // every point in one place
}

// Training on normalised windows: each window, history and future, is scaled by its own r; a
// window whose history cannot be measured is kept as it is.
TEST(BodySize, NormalisesEachWindowByItsHistory) {
  auto m = bodySizeMeasure(kNames);
  ASSERT_TRUE(m.ok());
  const std::vector<float> f = frame();  // size 2.4 m
  auto scaled = [&](double s) {
    std::vector<float> v = f;
    for (float& x : v) x = static_cast<float>(x * s);
    return v;
  };
  // 3 windows of 2 frames (history 1 + future 1): sizes 2.4, 4.8 and a NaN history.
  std::vector<float> w;
  for (const auto& fr : {f, scaled(3.0), scaled(2.0), scaled(2.0), f, f})
    w.insert(w.end(), fr.begin(), fr.end());
  const std::size_t per_window = 2 * f.size();
  w[2 * per_window] = std::numeric_limits<float>::quiet_NaN();
  const std::vector<float> before = w;
  auto r = normalizeWindowSizes(*m, 3.6, w.data(), w.size(), 3, 2, 1);
  ASSERT_TRUE(r.ok()) << r.error().message();
  ASSERT_EQ(r->size(), 3u);
  EXPECT_NEAR((*r)[0], 1.5, 1e-6);
  EXPECT_NEAR((*r)[1], 0.75, 1e-6);
  EXPECT_EQ((*r)[2], 1.0);
  for (std::size_t i = 0; i < per_window; ++i) {
    EXPECT_NEAR(w[i], before[i] * 1.5, 1e-5) << i;  // the future frame (x 3) too
    EXPECT_NEAR(w[per_window + i], before[per_window + i] * 0.75, 1e-5) << i;
  }
  for (std::size_t i = 1; i < per_window; ++i)
    EXPECT_EQ(w[2 * per_window + i], before[2 * per_window + i]);
  // The scale is clamped (12 / 2.4 = 5 -> 2).
  std::vector<float> one(f.begin(), f.end());
  auto clamped = normalizeWindowSizes(*m, 12.0, one.data(), one.size(), 1, 1, 1);
  ASSERT_TRUE(clamped.ok());
  EXPECT_EQ((*clamped)[0], kMaxSizeScale);
  // Bad arguments name what was expected.
  auto short_buffer = normalizeWindowSizes(*m, 3.6, w.data(), w.size() - 1, 3, 2, 1);
  ASSERT_FALSE(short_buffer.ok());
  EXPECT_NE(short_buffer.error().message().find("values"), std::string::npos);
  EXPECT_FALSE(normalizeWindowSizes(*m, 0.0, w.data(), w.size(), 3, 2, 1).ok());
  EXPECT_FALSE(normalizeWindowSizes(*m, 3.6, w.data(), w.size(), 3, 2, 3).ok());  // P > T
}

}  // namespace
}  // namespace mojo::model
