#include "engine/metrics/body_penetration.h"

#include <gtest/gtest.h>

#include <cmath>

namespace mojo::engine {
namespace {

// A body made by the test: a torso sphere (radius 0.15 m at (0, 1, 0), skinned to spine2) and a
// forearm of 5 vertices along +x from the left elbow at (0.3, 1, 0) to (0.5, 1, 0) (skinned to
// left_elbow). Joints: pelvis, spine1, spine2, spine3, left/right elbow, left/right wrist, head;
// each joint is regressed from one helper vertex at its position (skinned to the head, in no
// face).
BodyModel sphereBody() {
  BodyModelArrays a;
  a.name = "sphere-body";
  a.joint_names = {"pelvis",      "spine1",     "spine2",      "spine3", "left_elbow",
                   "right_elbow", "left_wrist", "right_wrist", "head"};
  a.parents = {-1, 0, 1, 2, 3, 3, 4, 5, 3};
  const int J = 9;
  const double joints[J][3] = {{0, 0.9, 0},  {0, 1, 0},    {0, 1.05, 0},  {0, 1.1, 0}, {0.3, 1, 0},
                               {-0.3, 1, 0}, {0.55, 1, 0}, {-0.55, 1, 0}, {0, 1.2, 0}};
  const Eigen::Vector3d centre(0, 1, 0);
  const int rings = 12, segments = 16;
  std::vector<Eigen::Vector3d> v;
  v.push_back(centre + Eigen::Vector3d(0, 0.15, 0));
  for (int r = 1; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const double th = M_PI * r / rings, ph = 2 * M_PI * s / segments;
      v.push_back(centre + 0.15 * Eigen::Vector3d(std::sin(th) * std::cos(ph), std::cos(th),
                                                  std::sin(th) * std::sin(ph)));
    }
  v.push_back(centre - Eigen::Vector3d(0, 0.15, 0));
  const int sphere = static_cast<int>(v.size());
  auto ring = [&](int r, int s) { return 1 + (r - 1) * segments + (s % segments); };
  std::vector<std::array<int, 3>> faces;
  for (int s = 0; s < segments; ++s) {
    faces.push_back({0, ring(1, s), ring(1, s + 1)});
    faces.push_back({sphere - 1, ring(rings - 1, s), ring(rings - 1, s + 1)});
    for (int r = 1; r + 1 < rings; ++r) {
      faces.push_back({ring(r, s), ring(r + 1, s), ring(r + 1, s + 1)});
      faces.push_back({ring(r, s), ring(r + 1, s + 1), ring(r, s + 1)});
    }
  }
  for (auto& f : faces) {  // outward (counter-clockwise seen from outside)
    const Eigen::Vector3d n = (v[f[1]] - v[f[0]]).cross(v[f[2]] - v[f[0]]);
    if (n.dot(v[f[0]] - centre) < 0) std::swap(f[1], f[2]);
    a.faces.insert(a.faces.end(), f.begin(), f.end());
  }
  for (int k = 0; k < 5; ++k) v.emplace_back(0.3 + 0.05 * k, 1, 0);
  const int helpers = static_cast<int>(v.size());
  for (const auto& j : joints) v.emplace_back(j[0], j[1], j[2]);
  a.num_vertices = static_cast<int>(v.size());
  a.num_joints = J;
  for (const auto& p : v) a.v_template.insert(a.v_template.end(), {p.x(), p.y(), p.z()});
  a.weights.assign(static_cast<std::size_t>(a.num_vertices) * J, 0.0);
  for (int i = 0; i < a.num_vertices; ++i)
    a.weights[i * J + (i < sphere ? 2 : i < helpers ? 4 : 8)] = 1.0;
  a.j_regressor.assign(static_cast<std::size_t>(J) * a.num_vertices, 0.0);
  for (int j = 0; j < J; ++j) a.j_regressor[j * a.num_vertices + helpers + j] = 1.0;
  auto m = BodyModel::fromArrays(a);
  EXPECT_TRUE(m.ok()) << (m.ok() ? "" : m.error().message());
  return std::move(*m);
}

// One triangle skinned to one joint "root": a body without the torso and hand joints.
Expected<BodyModel> triangleBody() {
  BodyModelArrays a;
  a.name = "triangle";
  a.num_vertices = 3, a.num_joints = 1;
  a.v_template = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  a.faces = {0, 1, 2};
  a.weights = {1, 1, 1};
  a.j_regressor = {1, 0, 0};
  a.parents = {-1};
  a.joint_names = {"root"};
  return BodyModel::fromArrays(a);
}

std::vector<Eigen::Vector3d> posed(const BodyModel& body, const PenetrationProbe& probe,
                                   double elbow_angle_about_y, double lift = 0) {
  BodyPose pose = body.restPose();
  pose.axis_angles[3 * 4 + 1] = elbow_angle_about_y;  // left_elbow about +y
  pose.translation.y() = lift;
  auto out = body.evaluateSubset(pose, probe.vertexIds());
  EXPECT_TRUE(out.ok());
  return out->vertices;
}

TEST(BodyPenetration, ForearmSwungIntoTheTorsoIsInside) {
  const BodyModel body = sphereBody();
  PenetrationOptions o;
  o.ground_stride = 1;
  auto probe = PenetrationProbe::make(body, o);
  ASSERT_TRUE(probe.ok()) << probe.error().message();
  EXPECT_EQ(probe->limbVertices(), 5);
  EXPECT_EQ(probe->torsoVertices(), 12 * 16 - 16 + 2);
  // Rest: the forearm (x 0.3-0.5) is outside the sphere (radius 0.15).
  EXPECT_EQ(probe->measure(posed(body, *probe, 0), 0.0).limb_vertices_inside, 0);
  // Swung half a turn about the elbow: the vertices go to x = 0.3 - 0.05 k, k = 0..4; those at
  // x = 0.1 and 0.15 are within the search radius of the surface and 5 cm / 0 cm deep: only
  // x = 0.1 is inside by more than 1 cm (x = 0.15 is on the surface; x = 0.2 ... outside).
  const auto swung = probe->measure(posed(body, *probe, M_PI), 0.0);
  EXPECT_EQ(swung.limb_vertices_inside, 1);
  EXPECT_NEAR(swung.deepest_inside, 0.05, 0.005);  // the polygon's facets sit inside the sphere
  EXPECT_TRUE(swung.selfPenetrating());
  // A quarter turn: the forearm points along -z or +z from the elbow, 0.3 m from the centre.
  EXPECT_EQ(probe->measure(posed(body, *probe, M_PI / 2), 0.0).limb_vertices_inside, 0);
}

TEST(BodyPenetration, DepthBelowTheFloor) {
  const BodyModel body = sphereBody();
  PenetrationOptions o;
  o.ground_stride = 1;
  auto probe = PenetrationProbe::make(body, o);
  ASSERT_TRUE(probe.ok());
  // The lowest vertex is the sphere's bottom pole at y = 0.85.
  EXPECT_NEAR(probe->measure(posed(body, *probe, 0), 0.9).below_floor, 0.05, 1e-9);
  EXPECT_EQ(probe->measure(posed(body, *probe, 0), 0.8).below_floor, 0.0);
  EXPECT_NEAR(probe->measure(posed(body, *probe, 0, -0.1), 0.8).below_floor, 0.05, 1e-9);
}

BodyPose elbowPose(const BodyModel& body, double elbow_angle_about_y) {
  BodyPose pose = body.restPose();
  pose.axis_angles[3 * 4 + 1] = elbow_angle_about_y;
  return pose;
}

TEST(BodyPenetration, ContactsPushForearmVerticesOutOfTheTorso) {
  const BodyModel body = sphereBody();
  PenetrationOptions o;
  o.ground_stride = 1;
  auto probe = PenetrationProbe::make(body, o);
  ASSERT_TRUE(probe.ok());
  // Rest: nothing inside, the floor far below.
  auto none = probe->contacts(body, elbowPose(body, 0), -10, 0.005, 16);
  ASSERT_TRUE(none.ok()) << none.error().message();
  EXPECT_TRUE(none->empty());
  // Half a turn: the vertex at x = 0.1 is 5 cm inside (x = 0.15 lies on the polygon's surface:
  // a few millimetres inside at most). Its target is 5 mm outside along the surface normal
  // at its nearest torso vertex, the sphere's equator at (0.15, 1, 0): x = 0.1 + 0.05 + 0.005.
  auto swung = probe->contacts(body, elbowPose(body, M_PI), -10, 0.005, 16);
  ASSERT_TRUE(swung.ok());
  ASSERT_GE(swung->size(), 1u);
  const PenetrationContact& deepest = swung->front();
  EXPECT_EQ(deepest.kind, PenetrationContact::kSelf);
  EXPECT_EQ(deepest.joint, 4);  // left_elbow
  EXPECT_NEAR(deepest.depth, 0.05, 0.005);
  EXPECT_NEAR(deepest.target.x(), 0.155, 0.006);
  EXPECT_NEAR(deepest.target.y(), 1.0, 1e-6);
  EXPECT_NEAR(deepest.target.z(), 0.0, 1e-6);
  for (const auto& c : *swung) EXPECT_LE(c.depth, deepest.depth);
  // At most one per joint, at most max_per_kind of a kind.
  auto capped = probe->contacts(body, elbowPose(body, M_PI), -10, 0.005, 16, 1);
  ASSERT_TRUE(capped.ok());
  EXPECT_EQ(capped->size(), 1u);
}

TEST(BodyPenetration, ContactsLiftVerticesBelowTheFloor) {
  const BodyModel body = sphereBody();
  PenetrationOptions o;
  o.ground_stride = 1;
  auto probe = PenetrationProbe::make(body, o);
  ASSERT_TRUE(probe.ok());
  // The floor at y = 0.9 cuts the sphere's bottom cap (pole at 0.85): its vertices below 0.9
  // are lifted straight up to 0.9 + margin, deepest (the pole) first, at most 3.
  auto below = probe->contacts(body, elbowPose(body, 0), 0.9, 0.01, 3, 100);
  ASSERT_TRUE(below.ok());
  ASSERT_EQ(below->size(), 3u);
  EXPECT_EQ(below->front().kind, PenetrationContact::kGround);
  EXPECT_NEAR(below->front().depth, 0.05, 1e-9);
  for (const auto& c : *below) {
    EXPECT_NEAR(c.target.y(), 0.91, 1e-12);
    const Eigen::Vector3d rest(body.arrays().v_template[3 * c.vertex],
                               body.arrays().v_template[3 * c.vertex + 1],
                               body.arrays().v_template[3 * c.vertex + 2]);
    EXPECT_NEAR(c.target.x(), rest.x(), 1e-12);
    EXPECT_NEAR(c.target.z(), rest.z(), 1e-12);
    EXPECT_LT(rest.y(), 0.9);
  }
  // A wrong body is an error, not a crash.
  auto other = triangleBody();
  ASSERT_TRUE(other.ok());
  EXPECT_FALSE(probe->contacts(*other, other->restPose(), 0, 0.01, 3).ok());
}

TEST(BodyPenetration, RefusesBodiesWithoutTheJointsAndBadOptions) {
  PenetrationOptions bad;
  bad.search_radius = 0.005;  // below inside_depth
  EXPECT_FALSE(bad.validate().ok());
  bad = PenetrationOptions();
  bad.ground_stride = 0;
  EXPECT_FALSE(bad.validate().ok());
  bad = PenetrationOptions();
  bad.limb_stride = 0;
  EXPECT_FALSE(bad.validate().ok());
  auto m = triangleBody();
  ASSERT_TRUE(m.ok()) << m.error().message();
  auto p = PenetrationProbe::make(*m, PenetrationOptions());
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().message().find("spine1"), std::string::npos) << p.error().message();
}

}  // namespace
}  // namespace mojo::engine
