// Body-size normalisation of a history (our addition to the method; docs/method.md, "Body
// size"). The networks see the bodies of their training performers: a taller body's futures
// sink towards the training bodies' size (knees bent, markers too low; docs/training.md, "Body
// size"). With normalisation the canonical history is scaled by r = reference / size about the
// canonical origin (the pelvis at the first frame, on the floor), the network runs on it and its
// futures are scaled back by 1 / r: the floor stays at z = 0 and the network sees a body of its
// training data's size.
//
// The size of a body is the mean over the history's frames of five lengths that do not change
// with pose: both shanks (knee to ankle), both thighs (front waist or hip to knee) and the trunk
// (C7 or neck to the middle of the back waist or the pelvis), in metres. Torch-free.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "engine/io/error.h"

namespace mojo::model {

// The scale r is clamped to this range (a size measured on a broken history must not blow the
// prediction up).
inline constexpr double kMinSizeScale = 0.5, kMaxSizeScale = 2.0;

// Which points the size is measured on: pairs of point indices (a, b) and, for the trunk, the
// midpoint of two points (b, c) (c = b for a single point).
struct BodySizeMeasure {
  struct Segment {
    int a = 0, b = 0, c = 0;
  };
  std::vector<Segment> segments;
  int points = 0;  // the points of a frame (dims = 3 points)

  // The size [m] of frames [frames, points, 3]; an error for no frames, a wrong length, non-
  // finite values or a size of zero.
  engine::Expected<double> measure(const std::vector<float>& frames) const;
};

// The measure for the points named `names` (a frame's points in order): the markers LKNE, LANK,
// LFWT, C7, LBWT (and right sides) of CMU-41 and SSM2-67 when they are there, else the SMPL
// joints left_knee, left_ankle, left_hip, neck, pelvis (and right sides). An error names the
// point that is missing.
engine::Expected<BodySizeMeasure> bodySizeMeasure(const std::vector<std::string>& names);

// The median size [m] of n windows [n, T, 3 points] over their first P frames (the history), the
// size reference of a model trained on them.
engine::Expected<double> medianHistorySize(const BodySizeMeasure& measure,
                                           const std::vector<float>& windows, int n, int T, int P);

// The scale r = reference / size, clamped to [kMinSizeScale, kMaxSizeScale].
double sizeScale(double reference, double size);

// Training on normalised histories (TrainConfig::normalize_size): scales each of n windows
// [n, T, 3 points] in place, history and future alike, by r_i = sizeScale(reference, the size of
// its first P frames) about the canonical origin, and returns the r_i. A window whose history
// cannot be measured (non-finite values, coinciding points) keeps r_i = 1. An error for a
// wrong length (`values` = the floats at `windows`) or reference <= 0.
engine::Expected<std::vector<double>> normalizeWindowSizes(const BodySizeMeasure& measure,
                                                           double reference, float* windows,
                                                           std::size_t values, int n, int T, int P);

}  // namespace mojo::model
