#include "engine/body/skinned_mesh_lod.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <map>
#include <queue>

namespace mojo::engine {

namespace {

using Quadric = Eigen::Matrix4d;

struct Candidate {
  double cost;
  int remove, keep;  // collapse `remove` onto `keep`
  int version_remove, version_keep;
  bool operator<(const Candidate& o) const { return cost > o.cost; }  // min-heap
};

class Decimator {
 public:
  Decimator(const SkinnedMesh& mesh, const MeshLodOptions& o) : mesh_(mesh), options_(o) {
    const int V = mesh.num_vertices;
    pos_.resize(V);
    for (int v = 0; v < V; ++v)
      pos_[v] = Eigen::Vector3d(mesh.positions[3 * v], mesh.positions[3 * v + 1],
                                mesh.positions[3 * v + 2]);
    weights_.assign(V, {});
    for (int v = 0; v < V; ++v) {
      for (int i = 0; i < 4; ++i) {
        if (mesh.weights[4 * v + i] > 0)
          weights_[v].push_back({mesh.joints[4 * v + i], mesh.weights[4 * v + i]});
      }
    }
    faces_.resize(mesh.indices.size() / 3);
    face_alive_.assign(faces_.size(), true);
    vertex_faces_.assign(V, {});
    quadric_.assign(V, Quadric::Zero());
    std::map<std::pair<int, int>, int> edge_uses;
    for (std::size_t f = 0; f < faces_.size(); ++f) {
      for (int k = 0; k < 3; ++k) faces_[f][k] = static_cast<int>(mesh.indices[3 * f + k]);
      for (int k = 0; k < 3; ++k) vertex_faces_[faces_[f][k]].push_back(static_cast<int>(f));
      const Eigen::Vector3d n = normal(faces_[f]);
      const double area = n.norm();
      if (area > 0) {
        Eigen::Vector4d plane;
        plane << n / area, -(n / area).dot(pos_[faces_[f][0]]);
        const Quadric q = area * plane * plane.transpose();
        for (int k = 0; k < 3; ++k) quadric_[faces_[f][k]] += q;
      }
      for (int k = 0; k < 3; ++k) ++edge_uses[std::minmax(faces_[f][k], faces_[f][(k + 1) % 3])];
    }
    boundary_.assign(V, false);
    for (const auto& [e, uses] : edge_uses) {
      if (uses != 2) boundary_[e.first] = boundary_[e.second] = true;
    }
    alive_.assign(V, true);
    version_.assign(V, 0);
    alive_count_ = V;
    for (const auto& [e, uses] : edge_uses) push(e.first, e.second);
  }

  void run() {
    while (alive_count_ > options_.target_vertices && !heap_.empty()) {
      const Candidate c = heap_.top();
      heap_.pop();
      if (!alive_[c.remove] || !alive_[c.keep] || version_[c.remove] != c.version_remove ||
          version_[c.keep] != c.version_keep)
        continue;
      if (!allowed(c.remove, c.keep)) continue;
      collapse(c.remove, c.keep);
    }
  }

  MeshLod result() const {
    MeshLod out;
    std::vector<int> index(pos_.size(), -1);
    for (std::size_t v = 0; v < pos_.size(); ++v) {
      if (!alive_[v]) continue;
      index[v] = static_cast<int>(out.vertices.size());
      out.vertices.push_back(static_cast<int>(v));
    }
    for (std::size_t f = 0; f < faces_.size(); ++f) {
      if (!face_alive_[f]) continue;
      for (int k = 0; k < 3; ++k)
        out.indices.push_back(static_cast<std::uint32_t>(index[faces_[f][k]]));
    }
    return out;
  }

 private:
  Eigen::Vector3d normal(const std::array<int, 3>& f) const {
    return (pos_[f[1]] - pos_[f[0]]).cross(pos_[f[2]] - pos_[f[0]]);
  }

  // Squared difference of two vertices' skinning weights (at most four joints each).
  double weightDistance(int a, int b) const {
    double s = 0;
    for (const auto& [j, w] : weights_[a]) {
      double other = 0;
      for (const auto& [k, x] : weights_[b])
        if (k == j) other = x;
      s += (w - other) * (w - other);
    }
    for (const auto& [k, x] : weights_[b]) {
      bool shared = false;
      for (const auto& [j, w] : weights_[a]) shared = shared || j == k;
      if (!shared) s += x * x;
    }
    return s;
  }

  void pushOne(int remove, int keep) {
    if (boundary_[remove]) return;  // rims stay where they are
    const Quadric q = quadric_[remove] + quadric_[keep];
    Eigen::Vector4d p;
    p << pos_[keep], 1.0;
    const double cost = p.dot(q * p) + options_.weight_penalty * weightDistance(remove, keep);
    heap_.push({cost, remove, keep, version_[remove], version_[keep]});
  }
  void push(int a, int b) { pushOne(a, b), pushOne(b, a); }

  std::vector<int> neighbours(int v) const {
    std::vector<int> n;
    for (int f : vertex_faces_[v]) {
      if (!face_alive_[f]) continue;
      for (int u : faces_[f])
        if (u != v) n.push_back(u);
    }
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
    return n;
  }

  bool allowed(int remove, int keep) const {
    // Link condition: an interior edge has exactly two common neighbours.
    const auto a = neighbours(remove), b = neighbours(keep);
    std::vector<int> common;
    std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(common));
    if (common.size() != 2) return false;
    // No triangle of `remove` that survives may turn over or degenerate.
    for (int f : vertex_faces_[remove]) {
      if (!face_alive_[f]) continue;
      const auto& t = faces_[f];
      if (t[0] == keep || t[1] == keep || t[2] == keep) continue;
      std::array<int, 3> moved = t;
      for (int& u : moved)
        if (u == remove) u = keep;
      const Eigen::Vector3d before = normal(t), after = normal(moved);
      if (after.norm() < 1e-12 || before.dot(after) < 0.2 * before.norm() * after.norm())
        return false;
    }
    return true;
  }

  void collapse(int remove, int keep) {
    for (int f : vertex_faces_[remove]) {
      if (!face_alive_[f]) continue;
      auto& t = faces_[f];
      if (t[0] == keep || t[1] == keep || t[2] == keep) {
        face_alive_[f] = false;
        continue;
      }
      for (int& u : t)
        if (u == remove) u = keep;
      vertex_faces_[keep].push_back(f);
    }
    alive_[remove] = false;
    --alive_count_;
    quadric_[keep] += quadric_[remove];
    ++version_[keep];  // only the edges at `keep` change cost (its quadric grew)
    for (int n : neighbours(keep)) push(keep, n);
  }

  const SkinnedMesh& mesh_;
  MeshLodOptions options_;
  std::vector<Eigen::Vector3d> pos_;
  std::vector<std::vector<std::pair<int, double>>> weights_;
  std::vector<std::array<int, 3>> faces_;
  std::vector<bool> face_alive_, alive_, boundary_;
  std::vector<std::vector<int>> vertex_faces_;
  std::vector<Quadric> quadric_;
  std::vector<int> version_;
  int alive_count_ = 0;
  std::priority_queue<Candidate> heap_;
};

}  // namespace

Status MeshLodOptions::validate() const {
  if (target_vertices < 4) return Error("mesh LOD: target_vertices must be at least 4");
  if (!(weight_penalty >= 0)) return Error("mesh LOD: weight_penalty must be >= 0");
  return Status::Ok();
}

Status checkMesh(const SkinnedMesh& mesh) {
  const std::size_t V = static_cast<std::size_t>(std::max(0, mesh.num_vertices));
  if (mesh.positions.size() != 3 * V || mesh.normals.size() != 3 * V ||
      mesh.joints.size() != 4 * V || mesh.weights.size() != 4 * V || mesh.indices.size() % 3)
    return Error("mesh LOD: the mesh's arrays do not match its " + std::to_string(V) + " vertices");
  for (std::uint32_t i : mesh.indices) {
    if (i >= V) return Error("mesh LOD: a triangle names vertex " + std::to_string(i));
  }
  return Status::Ok();
}

Expected<MeshLod> planMeshLod(const SkinnedMesh& mesh, const MeshLodOptions& options) {
  MOJO_RETURN_IF_ERROR(options.validate());
  MOJO_RETURN_IF_ERROR(checkMesh(mesh));
  Decimator d(mesh, options);
  d.run();
  return d.result();
}

Expected<SkinnedMesh> applyMeshLod(const SkinnedMesh& mesh, const MeshLod& lod) {
  MOJO_RETURN_IF_ERROR(checkMesh(mesh));
  SkinnedMesh out;
  out.num_joints = mesh.num_joints;
  out.rest_joints = mesh.rest_joints;
  out.parents = mesh.parents;
  out.num_vertices = static_cast<int>(lod.vertices.size());
  for (int v : lod.vertices) {
    if (v < 0 || v >= mesh.num_vertices)
      return Error("mesh LOD: the plan names vertex " + std::to_string(v) + "; the mesh has " +
                   std::to_string(mesh.num_vertices));
    for (int a = 0; a < 3; ++a) {
      out.positions.push_back(mesh.positions[3 * v + a]);
      out.normals.push_back(mesh.normals[3 * v + a]);
    }
    for (int i = 0; i < 4; ++i) {
      out.joints.push_back(mesh.joints[4 * v + i]);
      out.weights.push_back(mesh.weights[4 * v + i]);
    }
  }
  for (std::uint32_t i : lod.indices) {
    if (i >= lod.vertices.size()) return Error("mesh LOD: a triangle of the plan names no vertex");
  }
  out.indices = lod.indices;
  return out;
}

}  // namespace mojo::engine
