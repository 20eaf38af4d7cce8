#include "engine/body/skinned_mesh.h"

#include <algorithm>
#include <cmath>

namespace mojo::engine {

SkinnedMesh makeSkinnedMesh(const BodyModel& model, const std::vector<double>& betas) {
  const BodyModelArrays& a = model.arrays();
  const int V = a.num_vertices, J = a.num_joints, S = a.num_shapes;
  const int nb = std::min<int>(S, static_cast<int>(betas.size()));
  SkinnedMesh m;
  m.num_vertices = V, m.num_joints = J;
  m.positions.resize(3 * static_cast<std::size_t>(V));
  for (std::size_t row = 0; row < m.positions.size(); ++row) {
    double v = a.v_template[row];
    const double* sd = a.shapedirs.data() + row * S;
    for (int s = 0; s < nb; ++s) v += sd[s] * betas[s];
    m.positions[row] = static_cast<float>(v);
  }
  m.indices.assign(a.faces.begin(), a.faces.end());
  m.normals.assign(m.positions.size(), 0.0f);
  for (std::size_t f = 0; f + 2 < m.indices.size(); f += 3) {
    const float* p0 = &m.positions[3 * m.indices[f]];
    const float* p1 = &m.positions[3 * m.indices[f + 1]];
    const float* p2 = &m.positions[3 * m.indices[f + 2]];
    const float e1[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
    const float e2[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
    const float n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                        e1[0] * e2[1] - e1[1] * e2[0]};  // |n| = 2 area: area-weighted
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k) m.normals[3 * m.indices[f + c] + k] += n[k];
  }
  for (int v = 0; v < V; ++v) {
    float* n = &m.normals[3 * v];
    const float len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (len > 0) {
      n[0] /= len, n[1] /= len, n[2] /= len;
    } else {
      n[0] = 0, n[1] = 1, n[2] = 0;
    }
  }
  m.joints.assign(4 * static_cast<std::size_t>(V), 0);
  m.weights.assign(4 * static_cast<std::size_t>(V), 0.0f);
  for (int v = 0; v < V; ++v) {
    auto w = model.vertexWeights(v);
    std::partial_sort(w.begin(), w.begin() + std::min<std::size_t>(4, w.size()), w.end(),
                      [](const auto& x, const auto& y) { return x.second > y.second; });
    double sum = 0;
    const int n = std::min<int>(4, static_cast<int>(w.size()));
    for (int i = 0; i < n; ++i) sum += w[i].second;
    for (int i = 0; i < n; ++i) {
      m.joints[4 * v + i] = static_cast<std::uint16_t>(w[i].first);
      m.weights[4 * v + i] = static_cast<float>(sum > 0 ? w[i].second / sum : (i == 0 ? 1 : 0));
    }
    if (n == 0) m.weights[4 * v] = 1.0f;  // unskinned vertex: follows the root
  }
  std::size_t most = 0;
  for (int v = 0; v < V; ++v) most = std::max(most, model.vertexWeights(v).size());
  if (most > 4) {
    m.joints8.assign(8 * static_cast<std::size_t>(V), 0);
    m.weights8.assign(8 * static_cast<std::size_t>(V), 0.0f);
    for (int v = 0; v < V; ++v) {
      auto w = model.vertexWeights(v);
      std::sort(w.begin(), w.end(),
                [](const auto& x, const auto& y) { return x.second > y.second; });
      const int n = std::min<int>(8, static_cast<int>(w.size()));
      double sum = 0;
      for (int i = 0; i < n; ++i) sum += w[i].second;
      for (int i = 0; i < n; ++i) {
        m.joints8[8 * v + i] = static_cast<std::uint16_t>(w[i].first);
        m.weights8[8 * v + i] = static_cast<float>(sum > 0 ? w[i].second / sum : 0.0);
      }
      if (n == 0) m.weights8[8 * v] = 1.0f;
    }
  }
  m.rest_joints = model.restJoints(betas);
  m.parents = a.parents;
  return m;
}

std::vector<Eigen::Affine3d> jointWorldTransforms(const BodyModel& model, const BodyPose& pose) {
  const int J = model.numJoints();
  const auto rest = model.restJoints(pose.betas);
  std::vector<Eigen::Affine3d> g(J);
  for (int j = 0; j < J; ++j) {
    const int p = model.arrays().parents[j];
    Eigen::Affine3d local = Eigen::Affine3d::Identity();
    local.linear() = jointRotation(pose, j);
    local.translation() =
        p < 0 ? Eigen::Vector3d(rest[j] + pose.translation) : Eigen::Vector3d(rest[j] - rest[p]);
    g[j] = p < 0 ? local : g[p] * local;
  }
  return g;
}

std::vector<float> skinningTransforms(const std::vector<Eigen::Affine3d>& g,
                                      const std::vector<Eigen::Vector3d>& rest) {
  std::vector<float> out(12 * g.size());
  for (std::size_t j = 0; j < g.size(); ++j) {
    const Eigen::Matrix3d r = g[j].linear();
    const Eigen::Vector3d t = g[j].translation() - r * rest[j];
    for (int row = 0; row < 3; ++row) {
      for (int c = 0; c < 3; ++c) out[12 * j + 4 * row + c] = static_cast<float>(r(row, c));
      out[12 * j + 4 * row + 3] = static_cast<float>(t[row]);
    }
  }
  return out;
}

std::vector<float> skinningTransforms(const BodyModel& model, const BodyPose& pose) {
  return skinningTransforms(jointWorldTransforms(model, pose), model.restJoints(pose.betas));
}

}  // namespace mojo::engine
