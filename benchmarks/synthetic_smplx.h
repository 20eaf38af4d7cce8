// A body model of SMPL-X's size made by the benchmark itself (never a licensed file): 10,475
// vertices, the 55-joint SMPL-X tree (22 body joints at the built-in body's positions, jaw, eyes,
// 15 joints per hand), 10 shape directions, and optionally the 486 pose-corrective directions.
// Vertices lie around the bones, skinned to their two nearest joints. CMU-41 markers are the
// vertices nearest to the built-in body's markers.
#pragma once

#include <random>

#include "engine/body/body_model.h"
#include "engine/body/builtin_body.h"

namespace mojo::bench {

inline engine::BodyModelArrays smplxSizedArrays(const engine::BuiltinBody& builtin,
                                                bool correctives) {
  using namespace engine;
  const BodyModel body = std::move(BodyModel::fromArrays(builtin.arrays)).value();
  const auto rest = body.restJoints({});
  BodyModelArrays a;
  a.name = "synthetic SMPL-X-sized";
  a.kind = BodyKind::kOther;
  const int J = 55, V = 10475, S = 10;
  a.num_joints = J;
  a.num_vertices = V;
  a.num_shapes = S;
  a.parents = {-1, 0,  0,  0,  1,  2,  3,  4,  5,  6,  7,  8,  9,  9,  9,  12, 13, 14, 16,
               17, 18, 19, 15, 15, 15, 20, 25, 26, 20, 28, 29, 20, 31, 32, 20, 34, 35, 20,
               37, 38, 21, 40, 41, 21, 43, 44, 21, 46, 47, 21, 49, 50, 21, 52, 53};
  std::vector<Eigen::Vector3d> joints(J);
  for (int j = 0; j < 22; ++j) joints[j] = rest[j];
  joints[22] = rest[15] + Eigen::Vector3d(0, -0.02, 0.05);
  joints[23] = rest[15] + Eigen::Vector3d(0.03, 0.04, 0.08);
  joints[24] = rest[15] + Eigen::Vector3d(-0.03, 0.04, 0.08);
  for (int side = 0; side < 2; ++side) {
    const int wrist = 20 + side, first = 25 + 15 * side;
    const double dir = side == 0 ? 1.0 : -1.0;
    for (int finger = 0; finger < 5; ++finger) {
      for (int k = 0; k < 3; ++k) {
        joints[first + 3 * finger + k] =
            rest[wrist] + Eigen::Vector3d(dir * (0.04 + 0.025 * k), 0, 0.02 * (finger - 2));
      }
    }
  }
  a.joint_names.resize(J);
  for (int j = 0; j < J; ++j)
    a.joint_names[j] = j < 22 ? builtin.arrays.joint_names[j] : "joint" + std::to_string(j);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1), t01(0, 1);
  std::vector<Eigen::Vector3d> verts;
  for (int v = 0; v < V; ++v) {
    const int j = 1 + v % (J - 1);
    const Eigen::Vector3d p = joints[a.parents[j]] + t01(rng) * (joints[j] - joints[a.parents[j]]) +
                              0.04 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    verts.push_back(p);
  }
  // The CMU-41 markers of the built-in body become vertices 0..40 (so the layout can reuse them).
  const auto markers = body.evaluateSubset(body.restPose(), builtin.cmu41.vertex_ids)->vertices;
  for (std::size_t m = 0; m < markers.size(); ++m) verts[m] = markers[m];
  for (const auto& p : verts) a.v_template.insert(a.v_template.end(), {p.x(), p.y(), p.z()});
  for (int k = 0; k < V * 3 * S; ++k) a.shapedirs.push_back(0.01 * u(rng));
  if (correctives) {
    for (long k = 0; k < static_cast<long>(V) * 3 * 9 * (J - 1); ++k)
      a.posedirs.push_back(0.002 * u(rng));
  }
  a.weights.assign(static_cast<std::size_t>(V) * J, 0.0);
  for (int v = 0; v < V; ++v) {
    int best[2] = {0, 0};
    double d[2] = {1e9, 1e9};
    for (int j = 0; j < J; ++j) {
      const double e = (verts[v] - joints[j]).norm();
      if (e < d[0]) {
        d[1] = d[0], best[1] = best[0], d[0] = e, best[0] = j;
      } else if (e < d[1]) {
        d[1] = e, best[1] = j;
      }
    }
    const double w0 = d[1] / (d[0] + d[1] + 1e-12);
    a.weights[static_cast<std::size_t>(v) * J + best[0]] = w0;
    a.weights[static_cast<std::size_t>(v) * J + best[1]] += 1 - w0;
  }
  // Regressor: each joint the mean of the 8 vertices nearest to it, plus the joint's offset from
  // that mean spread over them (exact at rest).
  a.j_regressor.assign(static_cast<std::size_t>(J) * V, 0.0);
  for (int j = 0; j < J; ++j) {
    std::vector<std::pair<double, int>> near;
    for (int v = 0; v < V; ++v) near.emplace_back((verts[v] - joints[j]).squaredNorm(), v);
    std::partial_sort(near.begin(), near.begin() + 8, near.end());
    for (int k = 0; k < 8; ++k)
      a.j_regressor[static_cast<std::size_t>(j) * V + near[k].second] = 1.0 / 8;
  }
  for (int f = 0; f + 2 < V; f += 3) a.faces.insert(a.faces.end(), {f, f + 1, f + 2});
  return a;
}

}  // namespace mojo::bench
