#include "engine/metrics/body_penetration.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>

namespace mojo::engine {
namespace {

int jointIndex(const BodyModel& body, const std::string& name) {
  const auto& names = body.arrays().joint_names;
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

// The joint with the largest skinning weight of every vertex.
std::vector<int> dominantJoints(const BodyModel& body) {
  std::vector<int> dominant(body.numVertices(), -1);
  for (int v = 0; v < body.numVertices(); ++v) {
    double best = -1;
    for (const auto& [j, w] : body.vertexWeights(v))
      if (w > best) best = w, dominant[v] = j;
  }
  return dominant;
}

// A uniform grid over points (cells of `cell` metres), for nearest-neighbour queries within one
// cell's distance: each point is in one cell; a query looks at the 27 cells around it.
class PointGrid {
 public:
  PointGrid(const std::vector<Eigen::Vector3d>& points, double cell)
      : points_(points), cell_(cell) {
    lo_ = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
    Eigen::Vector3d hi = -lo_;
    for (const auto& p : points) lo_ = lo_.cwiseMin(p), hi = hi.cwiseMax(p);
    for (int a = 0; a < 3; ++a)
      dims_[a] = std::clamp(static_cast<int>((hi[a] - lo_[a]) / cell) + 1, 1, 64);
    start_.assign(static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2] + 1, 0);
    std::vector<int> cell_of(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) ++start_[cell_of[i] = cellIndex(points[i]) + 1];
    for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    order_.resize(points.size());
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < points.size(); ++i) order_[fill[cell_of[i] - 1]++] = int(i);
  }

  // The nearest point within `cell` of p (-1 if none) and its squared distance.
  int nearest(const Eigen::Vector3d& p, double* distance2) const {
    int c[3];
    for (int a = 0; a < 3; ++a) {
      const double x = (p[a] - lo_[a]) / cell_;
      if (x < -1 || x > dims_[a]) return -1;  // farther than one cell from every point
      c[a] = static_cast<int>(std::floor(x));
    }
    int best = -1;
    double best2 = cell_ * cell_;
    for (int x = c[0] - 1; x <= c[0] + 1; ++x)
      for (int y = c[1] - 1; y <= c[1] + 1; ++y)
        for (int z = c[2] - 1; z <= c[2] + 1; ++z) {
          if (x < 0 || y < 0 || z < 0 || x >= dims_[0] || y >= dims_[1] || z >= dims_[2]) continue;
          const int cell = (x * dims_[1] + y) * dims_[2] + z;
          for (int k = start_[cell]; k < start_[cell + 1]; ++k) {
            const double d2 = (points_[order_[k]] - p).squaredNorm();
            if (d2 < best2) best2 = d2, best = order_[k];
          }
        }
    *distance2 = best2;
    return best;
  }

 private:
  int cellIndex(const Eigen::Vector3d& p) const {
    int c[3];
    for (int a = 0; a < 3; ++a)
      c[a] = std::clamp(static_cast<int>((p[a] - lo_[a]) / cell_), 0, dims_[a] - 1);
    return (c[0] * dims_[1] + c[1]) * dims_[2] + c[2];
  }

  const std::vector<Eigen::Vector3d>& points_;
  double cell_;
  Eigen::Vector3d lo_;
  int dims_[3] = {1, 1, 1};
  std::vector<int> start_, order_;
};

// A bound on how far each posed vertex is from its posed dominant joint d, per joint: a vertex's
// linear blend sum_j w_j T_j v is within |v - c_d| + sum_j w_j |T_j c_d - T_d c_d| of T_d c_d,
// and |T_j c_d - T_d c_d| <= 2 |c_j - c_d| (rigid motions that agree at joint j's centre c_j
// up to a rotation). Rest body, mean shape; 25 % + 3 cm of slack for other shapes.
std::vector<double> jointReach(const BodyModel& body, const std::vector<int>& dominant) {
  const auto& rest = body.arrays().v_template;
  const auto joints = body.restJoints({});
  std::vector<double> reach(body.numJoints(), 0.0);
  for (int v = 0; v < body.numVertices(); ++v) {
    const int d = dominant[v];
    if (d < 0) continue;
    const Eigen::Vector3d p(rest[3 * v], rest[3 * v + 1], rest[3 * v + 2]);
    double bound = (p - joints[d]).norm();
    for (const auto& [j, w] : body.vertexWeights(v))
      bound += w * 2 * (joints[j] - joints[d]).norm();
    reach[d] = std::max(reach[d], bound);
  }
  for (double& r : reach) r = 1.25 * r + 0.03;
  return reach;
}

// The deepest contacts first, at most `max` of them and `per_joint` of one dominant joint.
void keepDeepest(std::vector<PenetrationContact>* v, int max, int per_joint) {
  std::sort(v->begin(), v->end(), [](const auto& a, const auto& b) { return a.depth > b.depth; });
  std::vector<PenetrationContact> kept;
  std::map<int, int> of_joint;
  for (const auto& c : *v) {
    if (static_cast<int>(kept.size()) >= max) break;
    if (of_joint[c.joint]++ < per_joint) kept.push_back(c);
  }
  *v = std::move(kept);
}

}  // namespace

Status PenetrationOptions::validate() const {
  if (!(inside_depth >= 0 && inside_depth < 0.2))
    return Error("penetration: inside_depth must be in [0, 0.2) m");
  if (!(search_radius > inside_depth && search_radius <= 0.5))
    return Error("penetration: search_radius must be in (inside_depth, 0.5] m");
  if (!(ground_depth >= 0 && ground_depth < 1))
    return Error("penetration: ground_depth must be in [0, 1) m");
  if (ground_stride < 1) return Error("penetration: ground_stride must be >= 1");
  if (limb_stride < 1) return Error("penetration: limb_stride must be >= 1");
  return Status::Ok();
}

Expected<PenetrationProbe> PenetrationProbe::make(const BodyModel& body,
                                                  const PenetrationOptions& options) {
  MOJO_RETURN_IF_ERROR(options.validate());
  std::vector<bool> torso_joint(body.numJoints(), false), limb_joint(body.numJoints(), false);
  for (const char* name : {"spine1", "spine2", "spine3"}) {
    const int j = jointIndex(body, name);
    if (j < 0) return Error(std::string("penetration: the body has no joint '") + name + "'");
    torso_joint[j] = true;
  }
  for (const char* name : {"left_elbow", "right_elbow", "left_wrist", "right_wrist"}) {
    const int j = jointIndex(body, name);
    if (j < 0) return Error(std::string("penetration: the body has no joint '") + name + "'");
    limb_joint[j] = true;
  }
  // Finger joints: every descendant of a wrist.
  const auto& parents = body.arrays().parents;
  for (int j = 0; j < body.numJoints(); ++j)
    if (parents[j] >= 0 && limb_joint[parents[j]] && j > parents[j]) limb_joint[j] = true;
  const std::vector<int> dominant = dominantJoints(body);
  PenetrationProbe probe;
  probe.options_ = options;
  std::vector<int> slot(body.numVertices(), -1);
  std::vector<bool> limb(body.numVertices(), false);
  int limb_count = 0;
  for (int v = 0; v < body.numVertices(); ++v) {
    const int j = dominant[v];
    const bool torso = j >= 0 && torso_joint[j];
    limb[v] = j >= 0 && limb_joint[j] && limb_count++ % options.limb_stride == 0;
    if (torso || limb[v] || v % options.ground_stride == 0)
      slot[v] = static_cast<int>(probe.ids_.size()), probe.ids_.push_back(v);
  }
  std::vector<int> torso_slot(body.numVertices(), -1);
  for (int v : probe.ids_) {
    const int j = dominant[v];
    probe.dominant_.push_back(j);
    if (j >= 0 && torso_joint[j])
      torso_slot[v] = static_cast<int>(probe.torso_.size()), probe.torso_.push_back(slot[v]);
    if (limb[v]) probe.limbs_.push_back(slot[v]);
    if (v % options.ground_stride == 0) probe.ground_.push_back(slot[v]);
  }
  const auto& faces = body.arrays().faces;
  for (std::size_t f = 0; f + 2 < faces.size(); f += 3) {
    const int a = torso_slot[faces[f]], b = torso_slot[faces[f + 1]], c = torso_slot[faces[f + 2]];
    if (a >= 0 && b >= 0 && c >= 0) probe.torso_faces_.insert(probe.torso_faces_.end(), {a, b, c});
  }
  if (probe.torso_.empty() || probe.limbs_.empty() || probe.torso_faces_.empty())
    return Error("penetration: the body's skinning gives no torso or no hand vertices");
  probe.reach_ = jointReach(body, dominant);
  probe.torso_joint_ = std::move(torso_joint), probe.limb_joint_ = std::move(limb_joint);
  return probe;
}

template <typename F>
void PenetrationProbe::forEachNearTorso(const std::vector<Eigen::Vector3d>& points,
                                        const std::vector<int>& torso_ids,
                                        const std::vector<int>& faces,
                                        const std::vector<int>& limbs, F inside) const {
  // The torso's posed vertices and their area-weighted normals (outward: faces are
  // counter-clockwise seen from outside).
  std::vector<Eigen::Vector3d> torso(torso_ids.size()),
      normals(torso_ids.size(), Eigen::Vector3d::Zero());
  for (std::size_t i = 0; i < torso_ids.size(); ++i) torso[i] = points[torso_ids[i]];
  for (std::size_t f = 0; f + 2 < faces.size(); f += 3) {
    const int a = faces[f], b = faces[f + 1], c = faces[f + 2];
    const Eigen::Vector3d n = (torso[b] - torso[a]).cross(torso[c] - torso[a]);
    normals[a] += n, normals[b] += n, normals[c] += n;
  }
  const PointGrid grid(torso, options_.search_radius);
  for (int l : limbs) {
    double d2 = 0;
    const int q = grid.nearest(points[l], &d2);
    if (q < 0 || normals[q].squaredNorm() == 0) continue;
    const Eigen::Vector3d n = normals[q].normalized();
    inside(l, torso[q], n, -(points[l] - torso[q]).dot(n));
  }
}

FramePenetration PenetrationProbe::measure(const std::vector<Eigen::Vector3d>& points,
                                           double floor_y) const {
  FramePenetration out;
  forEachNearTorso(points, torso_, torso_faces_, limbs_,
                   [&](int, const Eigen::Vector3d&, const Eigen::Vector3d&, double depth) {
                     if (depth > options_.inside_depth) {
                       ++out.limb_vertices_inside;
                       out.deepest_inside = std::max(out.deepest_inside, depth);
                     }
                   });
  double lowest = std::numeric_limits<double>::max();
  for (int g : ground_) lowest = std::min(lowest, points[g].y());
  out.below_floor = std::max(0.0, floor_y - lowest);
  return out;
}

Expected<std::vector<PenetrationContact>> PenetrationProbe::contacts(const BodyModel& body,
                                                                     const BodyPose& pose,
                                                                     double floor_y, double margin,
                                                                     int max_per_kind,
                                                                     int max_per_joint) const {
  MOJO_ASSIGN_OR_RETURN(auto posed, body.evaluateSubset(pose, {}));
  const auto& joints = posed.joints;
  if (joints.size() != reach_.size())
    return Error("penetration: the body has " + std::to_string(joints.size()) +
                 " joints, the probe was made for " + std::to_string(reach_.size()));
  // What can touch: a limb joint whose reach meets a torso joint's (plus the search radius), a
  // joint whose reach goes below the floor.
  const int J = static_cast<int>(joints.size());
  std::vector<bool> near_torso(J, false), near_floor(J, false);
  bool any_limb = false;
  for (int j = 0; j < J; ++j) {
    near_floor[j] = joints[j].y() - reach_[j] < floor_y;
    if (!limb_joint_[j]) continue;
    for (int t = 0; t < J && !near_torso[j]; ++t)
      near_torso[j] = torso_joint_[t] && (joints[j] - joints[t]).norm() <
                                             reach_[j] + reach_[t] + options_.search_radius;
    any_limb = any_limb || near_torso[j];
  }
  // The probe slots to pose, and where each lands in `ids`.
  std::vector<int> ids, torso, limbs, ground;
  std::vector<int> where(ids_.size(), -1);
  auto take = [&](int slot) {
    if (where[slot] < 0) where[slot] = static_cast<int>(ids.size()), ids.push_back(ids_[slot]);
    return where[slot];
  };
  if (any_limb) {
    for (int t : torso_) torso.push_back(take(t));
    for (int l : limbs_)
      if (near_torso[dominant_[l]]) limbs.push_back(take(l));
  }
  for (int g : ground_)
    if (dominant_[g] >= 0 && near_floor[dominant_[g]]) ground.push_back(take(g));
  std::vector<PenetrationContact> self, below;
  if (ids.empty()) return self;
  MOJO_ASSIGN_OR_RETURN(auto points, body.evaluateSubset(pose, ids));
  const auto& p = points.vertices;
  std::vector<int> joint_of(ids.size(), -1);
  for (std::size_t s = 0; s < ids_.size(); ++s)
    if (where[s] >= 0) joint_of[where[s]] = dominant_[s];
  if (!limbs.empty()) {
    forEachNearTorso(p, torso, torso_faces_, limbs,
                     [&](int l, const Eigen::Vector3d&, const Eigen::Vector3d& n, double depth) {
                       if (depth <= 0) return;
                       PenetrationContact c;
                       c.kind = PenetrationContact::kSelf;
                       c.vertex = ids[l], c.joint = joint_of[l], c.depth = depth;
                       c.target = p[l] + (depth + margin) * n;
                       self.push_back(c);
                     });
  }
  for (int g : ground) {
    if (p[g].y() >= floor_y) continue;
    PenetrationContact c;
    c.kind = PenetrationContact::kGround;
    c.vertex = ids[g], c.joint = joint_of[g], c.depth = floor_y - p[g].y();
    c.target = Eigen::Vector3d(p[g].x(), floor_y + margin, p[g].z());
    below.push_back(c);
  }
  keepDeepest(&self, max_per_kind, max_per_joint);
  keepDeepest(&below, max_per_kind, max_per_joint);
  self.insert(self.end(), below.begin(), below.end());
  return self;
}

}  // namespace mojo::engine
