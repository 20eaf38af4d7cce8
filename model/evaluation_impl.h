// Internals of model/evaluation.cpp and model/evaluation_run.cpp: the evaluation's state and
// the small helpers both use. Not part of the interface.
#pragma once

#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "engine/body/body_model.h"
#include "engine/body/marker_layout.h"
#include "engine/fit/pose_prior.h"
#include "engine/metrics/body_penetration.h"
#include "engine/util/point_frames.h"
#include "model/evaluation.h"

namespace mojo::model::eval_detail {

using Frames = std::vector<std::vector<Eigen::Vector3d>>;

// [T][M] points of T frames of M points ([T * M * 3] floats).
inline Frames framesOf(const float* v, int T, int M) { return engine::pointFrames(v, T, M); }

// A body pose from float arrays: axis-angles [3 J], translation [3], betas.
inline engine::BodyPose poseOf(const float* axis_angles, int joints, const float* translation,
                               const std::vector<double>& betas) {
  engine::BodyPose pose;
  pose.axis_angles.assign(axis_angles, axis_angles + 3 * joints);
  pose.translation = Eigen::Vector3d(translation[0], translation[1], translation[2]);
  pose.betas = betas;
  return pose;
}

// Penetration sums over frames (engine/metrics/body_penetration.h).
struct PenetrationSums {
  double frames = 0, self = 0, ground = 0, depth = 0;
  void add(const engine::FramePenetration& p, double ground_depth) {
    frames += 1, self += p.selfPenetrating() ? 1 : 0, depth += p.below_floor;
    ground += p.below_floor > ground_depth ? 1 : 0;
  }
  void into(std::map<std::string, double>* m) const {
    if (frames == 0) return;
    (*m)["self_penetration"] = self / frames;
    (*m)["ground_penetration"] = ground / frames;
    (*m)["ground_depth"] = depth / frames;
  }
};

// Per-category sums of a run.
struct CategorySums {
  int windows = 0;
  double ade = 0, fde = 0, recorded = 0, median = 0;
  std::vector<double> motion, motion_truth;  // [F - 1] sums over windows
};

inline void addCurve(std::vector<double>* sum, const std::vector<double>& curve) {
  if (sum->empty()) sum->assign(curve.size(), 0.0);
  for (std::size_t t = 0; t < curve.size() && t < sum->size(); ++t) (*sum)[t] += curve[t];
}

}  // namespace mojo::model::eval_detail

namespace mojo::model {

struct Evaluation::Impl {
  EvalOptions o;
  engine::MotionDataset d;
  int split = -1;
  std::vector<int> ws;
  std::vector<ModelInfo> infos;  // per run ("baseline" kind for baselines)
  std::string first_layout;      // of the first model run
  // Loaded at the first evaluate().
  bool body_loaded = false;
  std::string body_path, hash;
  std::optional<engine::BodyModel> body;
  std::optional<engine::PosePrior> prior;
  std::optional<engine::PenetrationProbe> probe;
  engine::PenetrationOptions penetration;
  // The ground truth, measured once.
  std::map<std::string, double> gt;
  bool gt_markers = false;

  engine::Status loadInfos();
  engine::Status loadDataset();
  engine::Status checkAgainstDataset() const;
  engine::Status checkRun(std::size_t ri) const;
  engine::Status loadBody();
  void measureGroundTruthBodies();
  void measureGroundTruthMarkers(const std::vector<float>& markers, int M,
                                 const engine::MarkerLayout& layout);
};

}  // namespace mojo::model
