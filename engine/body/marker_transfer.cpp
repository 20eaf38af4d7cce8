#include "engine/body/marker_transfer.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace mojo::engine {
namespace {

using Eigen::Vector3d;

// The main direction of a point set (PCA), oriented along `hint`.
Vector3d lineDirection(const std::vector<Vector3d>& pts, const Vector3d& hint) {
  Vector3d mean = Vector3d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Vector3d d = eig.eigenvectors().col(2);
  return d.dot(hint) < 0 ? Vector3d(-d) : d;
}

Eigen::Matrix3d rotationBetween(const Vector3d& from, const Vector3d& to) {
  return Eigen::Quaterniond::FromTwoVectors(from, to).toRotationMatrix();
}

int jointIndex(const BodyModel& m, const std::string& name) {
  const auto& n = m.arrays().joint_names;
  auto it = std::find(n.begin(), n.end(), name);
  return it == n.end() ? -1 : static_cast<int>(it - n.begin());
}

int nearest(const std::vector<Vector3d>& pts, const Vector3d& q, double* dist) {
  int best = 0;
  double bd = 1e300;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const double d = (pts[i] - q).squaredNorm();
    if (d < bd) bd = d, best = static_cast<int>(i);
  }
  *dist = std::sqrt(bd);
  return best;
}

struct Similarity {
  double s = 1;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Vector3d t = Vector3d::Zero();
  Vector3d apply(const Vector3d& p) const { return s * (R * p) + t; }
};

// The source centred on its vertical axis (the mean of x and z), so sides are signs of x; the
// layout's vertices and the target's limb joints checked.
Expected<std::vector<Vector3d>> centredSource(const std::vector<Vector3d>& source_vertices,
                                              const MarkerLayout& source, const BodyModel& target) {
  if (source_vertices.size() < 100)
    return Error("marker transfer: the source mesh has too few vertices");
  Vector3d centre = Vector3d::Zero();
  for (const auto& p : source_vertices) {
    if (!p.allFinite()) return Error("marker transfer: the source mesh has a non-finite vertex");
    centre += p;
  }
  centre /= static_cast<double>(source_vertices.size());
  centre.y() = 0;
  std::vector<Vector3d> src;
  for (const auto& p : source_vertices) src.push_back(p - centre);
  for (int id : source.vertex_ids) {
    if (id < 0 || id >= static_cast<int>(src.size()))
      return Error("marker transfer: the source layout names vertex " + std::to_string(id) +
                   ", the source mesh has " + std::to_string(src.size()));
  }
  for (const char* j :
       {"left_shoulder", "left_elbow", "left_wrist", "left_hip", "left_knee", "left_ankle",
        "right_shoulder", "right_elbow", "right_wrist", "right_hip", "right_knee", "right_ankle"}) {
    if (jointIndex(target, j) < 0)
      return Error(std::string("marker transfer: the target has no joint ") + j);
  }
  return src;
}

// The source's vertical extent (metres) and its largest |x|.
struct SourceExtent {
  double lo = 1e9, hi = -1e9, max_x = 0;
  double stature() const { return hi - lo; }
};

SourceExtent sourceExtent(const std::vector<Vector3d>& src) {
  SourceExtent e;
  for (const auto& p : src)
    e.lo = std::min(e.lo, p.y()), e.hi = std::max(e.hi, p.y()),
    e.max_x = std::max(e.max_x, std::abs(p.x()));
  return e;
}

// The direction of the source's arm (between 35 % and 75 % of the half span) or leg (10 % to
// 40 % of the stature) on one side (+1 left, -1 right).
Vector3d sideLine(const std::vector<Vector3d>& src, const SourceExtent& e, double side, bool arm) {
  const double stature_src = e.stature();
  std::vector<Vector3d> pts;
  for (const auto& p : src) {
    const double x = side * p.x(), h = (p.y() - e.lo) / stature_src;
    if (arm && x > 0.35 * e.max_x && x < 0.75 * e.max_x) pts.push_back(p);
    if (!arm && x > 0.02 && h > 0.1 && h < 0.4) pts.push_back(p);
  }
  return pts.size() < 10 ? Vector3d(arm ? Vector3d(side, 0, 0) : Vector3d(0, -1, 0))
                         : lineDirection(pts, arm ? Vector3d(side, 0, 0) : Vector3d(0, -1, 0));
}

// Turns a chain of the target's joints so that each bone (joint -> its end joint) points along
// dir.
void alignChain(const BodyModel& target, const std::vector<Vector3d>& rest,
                const std::vector<std::string>& joints, const std::vector<int>& ends,
                const Vector3d& dir, BodyPose* pose) {
  Eigen::Matrix3d world = Eigen::Matrix3d::Identity();
  for (std::size_t k = 0; k < joints.size(); ++k) {
    const int j = jointIndex(target, joints[k]);
    const Vector3d bone = world * (rest[ends[k]] - rest[j]);
    const Eigen::Matrix3d turned = rotationBetween(bone, dir) * world;
    setJointRotation(pose, j, world.transpose() * turned);
    world = turned;
  }
}

// 1. The target's pose with its arms and legs along the source's.
BodyPose poseLikeSource(const BodyModel& target, const std::vector<Vector3d>& src,
                        const SourceExtent& e) {
  BodyPose pose = target.restPose();
  const auto rest = target.restJoints({});
  for (double side : {1.0, -1.0}) {
    const std::string s = side > 0 ? "left_" : "right_";
    const int middle = jointIndex(target, s + "middle1");
    std::vector<std::string> arm = {s + "shoulder", s + "elbow"};
    std::vector<int> arm_ends = {jointIndex(target, s + "elbow"), jointIndex(target, s + "wrist")};
    if (middle >= 0) arm.push_back(s + "wrist"), arm_ends.push_back(middle);
    alignChain(target, rest, arm, arm_ends, sideLine(src, e, side, true), &pose);
    alignChain(target, rest, {s + "hip", s + "knee"},
               {jointIndex(target, s + "knee"), jointIndex(target, s + "ankle")},
               sideLine(src, e, side, false), &pose);
  }
  return pose;
}

// The mean of the torso points (45 % to 70 % of height h above lo_y, |x| < 0.2 h), after t.
Vector3d torsoCentre(const std::vector<Vector3d>& pts, double lo_y, double h, const Similarity* t) {
  Vector3d c = Vector3d::Zero();
  int n = 0;
  for (const auto& p0 : pts) {
    const Vector3d p = t ? t->apply(p0) : p0;
    const double f = (p.y() - lo_y) / h;
    if (f > 0.45 && f < 0.7 && std::abs(p.x()) < 0.2 * h) c += p, ++n;
  }
  return n ? Vector3d(c / n) : c;
}

// 2a. The similarity matching stature, soles and torso centre.
Similarity initialSimilarity(const std::vector<Vector3d>& src, const SourceExtent& e,
                             const std::vector<Vector3d>& tgt) {
  double tlo = 1e9, thi = -1e9;
  for (const auto& p : tgt) tlo = std::min(tlo, p.y()), thi = std::max(thi, p.y());
  Similarity T;
  T.s = (thi - tlo) / e.stature();
  T.t = Vector3d(0, tlo - T.s * e.lo, 0);
  const Vector3d cs = torsoCentre(src, tlo, thi - tlo, &T),
                 ct = torsoCentre(tgt, tlo, thi - tlo, nullptr);
  T.t.x() += ct.x() - cs.x(), T.t.z() += ct.z() - cs.z();
  return T;
}

// 2b. Trimmed ICP (a similarity) of every third source vertex onto the target; *rms: metres, of
// the kept matches in the last iteration.
void trimmedIcp(const std::vector<Vector3d>& src, const std::vector<Vector3d>& tgt,
                const MarkerTransferOptions& options, Similarity* T, double* rms) {
  std::vector<int> sample;
  for (int i = 0; i < static_cast<int>(src.size()); i += 3) sample.push_back(i);
  for (int it = 0; it < options.icp_iterations; ++it) {
    std::vector<std::pair<double, int>> d;  // distance, sample index
    std::vector<int> match(sample.size());
    for (std::size_t k = 0; k < sample.size(); ++k) {
      double dist = 0;
      match[k] = nearest(tgt, T->apply(src[sample[k]]), &dist);
      d.emplace_back(dist, static_cast<int>(k));
    }
    std::sort(d.begin(), d.end());
    const std::size_t keep = static_cast<std::size_t>((1 - options.icp_trim) * d.size());
    Eigen::Matrix3Xd A(3, keep), B(3, keep);
    double sq = 0;
    for (std::size_t k = 0; k < keep; ++k) {
      A.col(k) = src[sample[d[k].second]];
      B.col(k) = tgt[match[d[k].second]];
      sq += d[k].first * d[k].first;
    }
    *rms = std::sqrt(sq / keep);
    const Eigen::Matrix4d U = Eigen::umeyama(A, B, true);
    const Eigen::Matrix3d sR = U.topLeftCorner<3, 3>();
    T->s = std::cbrt(sR.determinant());
    T->R = sR / T->s;
    T->t = U.topRightCorner<3, 1>();
  }
}

// 3. One marker: a local rigid ICP of the source patch around it (limb lengths and proportions
// differ between the bodies), then the nearest target vertex; *dist: metres to it.
int transferMarker(const std::vector<Vector3d>& src, const std::vector<Vector3d>& tgt,
                   const Similarity& T, const Vector3d& centre,
                   const MarkerTransferOptions& options, double* dist) {
  std::vector<Vector3d> patch, near_target;
  for (const auto& p : src) {
    const Vector3d q = T.apply(p);
    if ((q - centre).norm() < options.patch_radius) patch.push_back(q);
  }
  for (const auto& p : tgt) {
    if ((p - centre).norm() < 3 * options.patch_radius) near_target.push_back(p);
  }
  Similarity L;  // local rigid correction, applied after T
  if (patch.size() >= 10 && near_target.size() >= 10) {
    for (int it = 0; it < options.patch_iterations; ++it) {
      Eigen::Matrix3Xd A(3, patch.size()), B(3, patch.size());
      for (std::size_t k = 0; k < patch.size(); ++k) {
        double d = 0;
        A.col(k) = patch[k];
        B.col(k) = near_target[nearest(near_target, L.apply(patch[k]), &d)];
      }
      const Eigen::Matrix4d U = Eigen::umeyama(A, B, false);
      L.R = U.topLeftCorner<3, 3>();
      L.t = U.topRightCorner<3, 1>();
    }
  }
  return nearest(tgt, L.apply(centre), dist);
}

}  // namespace

Status MarkerTransferOptions::validate() const {
  if (icp_iterations < 0 || icp_iterations > 1000)
    return Error("marker transfer: icp_iterations must be 0 to 1000");
  if (!(icp_trim >= 0 && icp_trim < 0.9))
    return Error("marker transfer: icp_trim must be in [0, 0.9)");
  if (!(max_residual > 0)) return Error("marker transfer: max_residual must be positive");
  if (!(patch_radius > 0 && patch_radius < 1))
    return Error("marker transfer: patch_radius must be in (0, 1) m");
  if (patch_iterations < 0 || patch_iterations > 1000)
    return Error("marker transfer: patch_iterations must be 0 to 1000");
  return Status::Ok();
}

Expected<MarkerTransferResult> transferMarkers(const std::vector<Vector3d>& source_vertices,
                                               const MarkerLayout& source, const BodyModel& target,
                                               const MarkerTransferOptions& options) {
  MOJO_RETURN_IF_ERROR(options.validate());
  MOJO_ASSIGN_OR_RETURN(const std::vector<Vector3d> src,
                        centredSource(source_vertices, source, target));
  const SourceExtent extent = sourceExtent(src);

  // 1. The target in the source's pose.
  MarkerTransferResult out;
  out.pose = poseLikeSource(target, src, extent);
  MOJO_ASSIGN_OR_RETURN(BodyModel::Output posed, target.evaluate(out.pose));
  const std::vector<Vector3d>& tgt = posed.vertices;

  // 2. Similarity: stature, soles, torso centre; then trimmed ICP.
  Similarity T = initialSimilarity(src, extent, tgt);
  trimmedIcp(src, tgt, options, &T, &out.icp_rms);

  // 3. Per marker, the nearest target vertex after a local ICP.
  out.layout = source;
  out.layout.surface_model_type = bodyKindName(target.kind());
  for (int m = 0; m < source.size(); ++m) {
    double dist = 0;
    out.layout.vertex_ids[m] =
        transferMarker(src, tgt, T, T.apply(src[source.vertex_ids[m]]), options, &dist);
    out.residuals.push_back(dist);
    if (dist > options.max_residual) {
      return Error("marker transfer: marker '" + source.names[m] + "' lands " +
                   std::to_string(static_cast<int>(std::lround(dist * 1000))) +
                   " mm from the target's surface (at most " +
                   std::to_string(static_cast<int>(std::lround(options.max_residual * 1000))) +
                   " mm): the meshes do not align");
    }
  }
  return out;
}

}  // namespace mojo::engine
