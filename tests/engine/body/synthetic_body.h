// A small random body model in the SMPL layout, made by the tests themselves (never a licensed
// file): 5 joints, 60 vertices scattered around the bones, smooth normalised weights, a joint
// regressor averaging nearby vertices, random shape and pose-corrective directions.
#pragma once

#include <random>

#include "engine/body/body_model.h"

namespace mojo::test {

inline engine::BodyModelArrays syntheticBodyArrays(int num_shapes = 4, bool correctives = true,
                                                   unsigned seed = 3) {
  engine::BodyModelArrays a;
  a.name = "synthetic";
  a.num_joints = 5;
  a.parents = {-1, 0, 1, 0, 3};
  const double joints[5][3] = {
      {0, 1.0, 0}, {0.1, 0.6, 0}, {0.1, 0.2, 0}, {0, 1.3, 0}, {0, 1.6, 0.05}};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const int V = 60;
  a.num_vertices = V;
  a.num_shapes = num_shapes;
  for (int v = 0; v < V; ++v) {
    int j = v % 5;
    int k = a.parents[j] < 0 ? 3 : a.parents[j];
    double t = 0.5 + 0.5 * u(rng);
    for (int c = 0; c < 3; ++c) {
      a.v_template.push_back(joints[j][c] * t + joints[k][c] * (1 - t) + 0.05 * u(rng));
    }
  }
  for (int v = 0; v + 2 < V; v += 3) a.faces.insert(a.faces.end(), {v, v + 1, v + 2});
  for (int v = 0; v < V * 3 * num_shapes; ++v) a.shapedirs.push_back(0.02 * u(rng));
  if (correctives) {
    for (int v = 0; v < V * 3 * 9 * 4; ++v) a.posedirs.push_back(0.01 * u(rng));
  }
  a.j_regressor.assign(5 * V, 0.0);
  for (int j = 0; j < 5; ++j) {
    for (int v = j; v < V; v += 5) a.j_regressor[j * V + v] = 1.0 / 12.0;
  }
  a.weights.assign(V * 5, 0.0);
  for (int v = 0; v < V; ++v) {
    double sum = 0;
    for (int j = 0; j < 5; ++j) {
      double d2 = 0;
      for (int c = 0; c < 3; ++c) d2 += std::pow(a.v_template[3 * v + c] - joints[j][c], 2);
      double w = std::exp(-d2 / 0.02);
      a.weights[v * 5 + j] = w;
      sum += w;
    }
    for (int j = 0; j < 5; ++j) a.weights[v * 5 + j] /= sum;
  }
  a.joint_names = {"pelvis", "hip", "knee", "spine", "head"};
  return a;
}

inline engine::BodyPose randomPose(const engine::BodyModel& m, unsigned seed, double scale = 0.6) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  engine::BodyPose p = m.restPose();
  for (double& v : p.axis_angles) v = scale * u(rng);
  for (double& b : p.betas) b = 2 * u(rng);
  p.translation = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return p;
}

}  // namespace mojo::test
