// The coarse display mesh: on a closed sphere made here (two joints, weights blended across the
// equator) the plan reaches its target, keeps the surface closed and near the original, keeps
// every kept vertex's own data, and refuses bad input.
#include "engine/body/skinned_mesh_lod.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

namespace mojo::engine {
namespace {

// A UV sphere of radius 0.1 m: `rings` x `segments` quads between two poles, counter-clockwise
// seen from outside; joint 0 below the equator, joint 1 above, blended over +-2 cm.
SkinnedMesh sphere(int rings, int segments) {
  SkinnedMesh m;
  m.num_joints = 2;
  m.parents = {-1, 0};
  m.rest_joints = {Eigen::Vector3d(0, -0.05, 0), Eigen::Vector3d(0, 0.05, 0)};
  auto add = [&](double x, double y, double z) {
    m.positions.insert(m.positions.end(), {float(0.1 * x), float(0.1 * y), float(0.1 * z)});
    m.normals.insert(m.normals.end(), {float(x), float(y), float(z)});
    const double w1 = std::clamp(0.5 + 0.1 * y / 0.04, 0.0, 1.0);
    m.joints.insert(m.joints.end(), {0, 1, 0, 0});
    m.weights.insert(m.weights.end(), {float(1 - w1), float(w1), 0.f, 0.f});
    return static_cast<std::uint32_t>(m.num_vertices++);
  };
  const std::uint32_t south = add(0, -1, 0);
  for (int r = 1; r < rings; ++r) {
    const double phi = M_PI * r / rings - M_PI / 2;
    for (int s = 0; s < segments; ++s) {
      const double th = 2 * M_PI * s / segments;
      add(std::cos(phi) * std::cos(th), std::sin(phi), -std::cos(phi) * std::sin(th));
    }
  }
  const std::uint32_t north = add(0, 1, 0);
  auto at = [&](int r, int s) {
    return static_cast<std::uint32_t>(1 + (r - 1) * segments + (s % segments));
  };
  for (int s = 0; s < segments; ++s) {
    m.indices.insert(m.indices.end(), {south, at(1, s + 1), at(1, s)});
    m.indices.insert(m.indices.end(), {north, at(rings - 1, s), at(rings - 1, s + 1)});
  }
  for (int r = 1; r + 1 < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      m.indices.insert(m.indices.end(), {at(r, s), at(r, s + 1), at(r + 1, s + 1)});
      m.indices.insert(m.indices.end(), {at(r, s), at(r + 1, s + 1), at(r + 1, s)});
    }
  }
  return m;
}

Eigen::Vector3d point(const SkinnedMesh& m, std::uint32_t i) {
  return Eigen::Vector3d(m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]);
}

TEST(SkinnedMeshLod, ReachesItsTargetAndKeepsAClosedSurfaceNearTheOriginal) {
  const SkinnedMesh full = sphere(40, 60);  // 2,342 vertices
  ASSERT_EQ(full.num_vertices, 2 + 39 * 60);
  MeshLodOptions o;
  o.target_vertices = 300;
  auto plan = planMeshLod(full, o);
  ASSERT_TRUE(plan.ok()) << plan.error().message();
  EXPECT_EQ(static_cast<int>(plan->vertices.size()), 300);
  auto coarse = applyMeshLod(full, *plan);
  ASSERT_TRUE(coarse.ok());
  ASSERT_EQ(coarse->num_vertices, 300);
  // Closed: every edge in exactly two triangles, in opposite directions (consistent winding).
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (std::size_t t = 0; t < coarse->indices.size(); t += 3) {
    for (int k = 0; k < 3; ++k)
      ++directed[{coarse->indices[t + k], coarse->indices[t + (k + 1) % 3]}];
  }
  for (const auto& [e, n] : directed) {
    EXPECT_EQ(n, 1);
    EXPECT_EQ(directed.count({e.second, e.first}), 1u);
  }
  // Euler characteristic of a sphere: V - E + F = 2.
  const long F = static_cast<long>(coarse->indices.size() / 3),
             E = static_cast<long>(directed.size() / 2);
  EXPECT_EQ(coarse->num_vertices - E + F, 2);
  // Every triangle faces outwards, and the kept vertices keep their own data.
  for (std::size_t t = 0; t < coarse->indices.size(); t += 3) {
    const Eigen::Vector3d a = point(*coarse, coarse->indices[t]),
                          b = point(*coarse, coarse->indices[t + 1]),
                          c = point(*coarse, coarse->indices[t + 2]);
    EXPECT_GT((b - a).cross(c - a).dot(a + b + c), 0.0) << t;
  }
  for (std::size_t i = 0; i < plan->vertices.size(); ++i) {
    const int v = plan->vertices[i];
    EXPECT_EQ(point(*coarse, i), point(full, v));
    for (int k = 0; k < 4; ++k) EXPECT_EQ(coarse->weights[4 * i + k], full.weights[4 * v + k]);
  }
  // Near the original: every coarse triangle's centroid within 5 mm of the 0.1 m sphere.
  for (std::size_t t = 0; t < coarse->indices.size(); t += 3) {
    const Eigen::Vector3d g =
        (point(*coarse, coarse->indices[t]) + point(*coarse, coarse->indices[t + 1]) +
         point(*coarse, coarse->indices[t + 2])) /
        3.0;
    EXPECT_NEAR(g.norm(), 0.1, 0.005) << t;
  }
}

TEST(SkinnedMeshLod, OnePlanServesAnotherShapeOfTheSameMesh) {
  const SkinnedMesh full = sphere(20, 30);
  auto plan = planMeshLod(full, MeshLodOptions{200, 1e-4});
  ASSERT_TRUE(plan.ok());
  SkinnedMesh taller = full;
  for (std::size_t i = 1; i < taller.positions.size(); i += 3) taller.positions[i] *= 2.0f;
  auto coarse = applyMeshLod(taller, *plan);
  ASSERT_TRUE(coarse.ok());
  for (std::size_t i = 0; i < plan->vertices.size(); ++i)
    EXPECT_EQ(point(*coarse, i), point(taller, plan->vertices[i]));
}

TEST(SkinnedMeshLod, RefusesBadInput) {
  const SkinnedMesh full = sphere(10, 12);
  EXPECT_FALSE(planMeshLod(full, MeshLodOptions{2, 1e-4}).ok());
  EXPECT_FALSE(planMeshLod(full, MeshLodOptions{100, -1}).ok());
  SkinnedMesh broken = full;
  broken.weights.pop_back();
  EXPECT_FALSE(planMeshLod(broken).ok());
  broken = full;
  broken.indices.back() = 100000;
  auto e = planMeshLod(broken);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message().find("100000"), std::string::npos);
  MeshLod plan;
  plan.vertices = {0, 1, 5000};
  EXPECT_FALSE(applyMeshLod(full, plan).ok());
  plan.vertices = {0, 1, 2};
  plan.indices = {0, 1, 3};
  EXPECT_FALSE(applyMeshLod(full, plan).ok());
}

}  // namespace
}  // namespace mojo::engine
