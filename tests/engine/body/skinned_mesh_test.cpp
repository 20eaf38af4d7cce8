#include "engine/body/skinned_mesh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tests/engine/body/synthetic_body.h"

namespace mojo::engine {
namespace {

TEST(SkinnedMesh, GpuStyleSkinningReproducesTheModel) {
  // The synthetic body blends five joints per vertex; keep the largest four so skinning is exact.
  auto arrays = test::syntheticBodyArrays(4, /*correctives=*/false);
  const int J = arrays.num_joints;
  for (int v = 0; v < arrays.num_vertices; ++v) {
    double* w = arrays.weights.data() + static_cast<std::size_t>(v) * J;
    int smallest = 0;
    for (int j = 1; j < J; ++j) smallest = w[j] < w[smallest] ? j : smallest;
    w[smallest] = 0;
    double sum = 0;
    for (int j = 0; j < J; ++j) sum += w[j];
    for (int j = 0; j < J; ++j) w[j] /= sum;
  }
  auto model = BodyModel::fromArrays(arrays);
  ASSERT_TRUE(model.ok());
  BodyPose pose = model->restPose();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  for (double& a : pose.axis_angles) a = u(rng);
  pose.betas = {0.5, -1.0, 0.3, 0.8};
  pose.translation = {0.2, -0.1, 0.4};
  const SkinnedMesh mesh = makeSkinnedMesh(*model, pose.betas);
  const auto bones = skinningTransforms(*model, pose);
  auto out = model->evaluate(pose);
  ASSERT_TRUE(out.ok());
  int compared = 0;
  for (int v = 0; v < mesh.num_vertices; ++v) {
    float sum = 0;
    for (int i = 0; i < 4; ++i) sum += mesh.weights[4 * v + i];
    EXPECT_NEAR(sum, 1.0f, 1e-5f);
    if (model->vertexWeights(v).size() > 4) continue;  // truncated to four: not exact
    double p[3] = {0, 0, 0};
    for (int i = 0; i < 4; ++i) {
      const int j = mesh.joints[4 * v + i];
      const float w = mesh.weights[4 * v + i];
      for (int r = 0; r < 3; ++r) {
        const float* row = &bones[12 * j + 4 * r];
        p[r] += w * (row[0] * mesh.positions[3 * v] + row[1] * mesh.positions[3 * v + 1] +
                     row[2] * mesh.positions[3 * v + 2] + row[3]);
      }
    }
    for (int r = 0; r < 3; ++r) EXPECT_NEAR(p[r], out->vertices[v][r], 1e-5) << "vertex " << v;
    ++compared;
  }
  EXPECT_GT(compared, 0);
  // World transforms put the joints where the model does.
  const auto g = jointWorldTransforms(*model, pose);
  for (int j = 0; j < model->numJoints(); ++j)
    EXPECT_NEAR((g[j].translation() - out->joints[j]).norm(), 0.0, 1e-9);
}

TEST(SkinnedMesh, NormalsAreUnitAndFacesCopied) {
  auto model = BodyModel::fromArrays(test::syntheticBodyArrays(2, false));
  ASSERT_TRUE(model.ok());
  const SkinnedMesh mesh = makeSkinnedMesh(*model, {});
  EXPECT_EQ(mesh.indices.size(), model->arrays().faces.size());
  for (int v = 0; v < mesh.num_vertices; ++v) {
    const float* n = &mesh.normals[3 * v];
    EXPECT_NEAR(std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]), 1.0f, 1e-5f);
  }
}

}  // namespace
}  // namespace mojo::engine
