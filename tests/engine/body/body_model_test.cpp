#include "engine/body/body_model.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "engine/body/body_model_eval.h"
#include "engine/motion/rotation.h"
#include "tests/engine/body/synthetic_body.h"

namespace mojo::engine {
namespace {

// The formats.md section 2 recipe written out with dense 4x4 matrices, independently of
// evaluateBodyPoints.
std::vector<Eigen::Vector3d> referenceLbs(const BodyModelArrays& a, const BodyPose& p) {
  const int V = a.num_vertices, J = a.num_joints, S = a.num_shapes;
  Eigen::MatrixXd shaped(V, 3);
  for (int v = 0; v < V; ++v) {
    for (int k = 0; k < 3; ++k) {
      double x = a.v_template[3 * v + k];
      for (int s = 0; s < static_cast<int>(p.betas.size()); ++s)
        x += a.shapedirs[(3 * v + k) * S + s] * p.betas[s];
      shaped(v, k) = x;
    }
  }
  Eigen::MatrixXd jreg =
      Eigen::Map<const Eigen::Matrix<double, -1, -1, Eigen::RowMajor>>(a.j_regressor.data(), J, V);
  Eigen::MatrixXd joints = jreg * shaped;
  std::vector<Eigen::Matrix3d> r(J);
  for (int j = 0; j < J; ++j) {
    r[j] = axisAngleToQuaternion(Eigen::Vector3d(p.axis_angles[3 * j], p.axis_angles[3 * j + 1],
                                                 p.axis_angles[3 * j + 2]))
               .toRotationMatrix();
  }
  Eigen::MatrixXd posed = shaped;
  if (!a.posedirs.empty()) {
    Eigen::VectorXd feature(9 * (J - 1));
    for (int j = 1; j < J; ++j) {
      Eigen::Matrix3d d = r[j] - Eigen::Matrix3d::Identity();
      for (int k = 0; k < 9; ++k) feature[9 * (j - 1) + k] = d(k / 3, k % 3);
    }
    for (int v = 0; v < V; ++v) {
      for (int k = 0; k < 3; ++k) {
        for (int q = 0; q < feature.size(); ++q)
          posed(v, k) += a.posedirs[(3 * v + k) * feature.size() + q] * feature[q];
      }
    }
  }
  std::vector<Eigen::Matrix4d> g(J), skin(J);
  for (int j = 0; j < J; ++j) {
    Eigen::Matrix4d local = Eigen::Matrix4d::Identity();
    local.topLeftCorner<3, 3>() = r[j];
    int par = a.parents[j];
    Eigen::Vector3d rel =
        joints.row(j).transpose() -
        (par < 0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(joints.row(par).transpose()));
    local.topRightCorner<3, 1>() = rel;
    g[j] = par < 0 ? local : Eigen::Matrix4d(g[par] * local);
    Eigen::Matrix4d back = Eigen::Matrix4d::Identity();
    back.topRightCorner<3, 1>() = -joints.row(j).transpose();
    skin[j] = g[j] * back;
  }
  std::vector<Eigen::Vector3d> out(V);
  for (int v = 0; v < V; ++v) {
    Eigen::Matrix4d t = Eigen::Matrix4d::Zero();
    for (int j = 0; j < J; ++j) t += a.weights[v * J + j] * skin[j];
    Eigen::Vector4d h(posed(v, 0), posed(v, 1), posed(v, 2), 1.0);
    out[v] = (t * h).head<3>() + p.translation;
  }
  return out;
}

TEST(BodyModel, MatchesTheReferenceRecipe) {
  auto model = BodyModel::fromArrays(test::syntheticBodyArrays());
  ASSERT_TRUE(model.ok()) << model.error().message();
  for (unsigned seed = 1; seed <= 5; ++seed) {
    BodyPose pose = test::randomPose(*model, seed);
    auto out = model->evaluate(pose);
    ASSERT_TRUE(out.ok());
    auto ref = referenceLbs(model->arrays(), pose);
    for (int v = 0; v < model->numVertices(); ++v)
      EXPECT_LT((out->vertices[v] - ref[v]).norm(), 1e-12);
  }
}

TEST(BodyModel, SubsetEqualsFullMesh) {
  auto model = BodyModel::fromArrays(test::syntheticBodyArrays());
  BodyPose pose = test::randomPose(*model, 9);
  auto full = model->evaluate(pose);
  std::vector<int> ids = {0, 17, 42, 59, 17};
  auto subset = model->evaluateSubset(pose, ids);
  ASSERT_TRUE(subset.ok());
  for (std::size_t i = 0; i < ids.size(); ++i)
    EXPECT_EQ(subset->vertices[i], full->vertices[ids[i]]);
  for (int j = 0; j < model->numJoints(); ++j) EXPECT_EQ(subset->joints[j], full->joints[j]);
}

TEST(BodyModel, GlobalOrientationRotatesAboutThePelvis) {
  auto model = BodyModel::fromArrays(test::syntheticBodyArrays());
  BodyPose pose = model->restPose();
  pose.axis_angles[1] = 1.2;  // global orientation about y
  pose.translation = Eigen::Vector3d(0.5, 0, -1);
  auto out = model->evaluate(pose);
  auto rest = model->restJoints({});
  EXPECT_LT((out->joints[0] - (rest[0] + pose.translation)).norm(), 1e-12);
  Eigen::Matrix3d r = axisAngleToQuaternion(Eigen::Vector3d(0, 1.2, 0)).toRotationMatrix();
  EXPECT_LT((out->joints[4] - (r * (rest[4] - rest[0]) + rest[0] + pose.translation)).norm(),
            1e-12);
}

TEST(BodyModel, JetDerivativesMatchFiniteDifferences) {
  auto model = BodyModel::fromArrays(test::syntheticBodyArrays());
  BodyPose pose = test::randomPose(*model, 4);
  const int J = model->numJoints(), S = model->numShapes();
  const int N = 3 + 3 * J + S;
  using Jet = ceres::Jet<double, 22>;
  ASSERT_EQ(N, 22);
  std::vector<Jet> t(3), q(3 * J), b(S);
  for (int i = 0; i < 3; ++i) t[i] = Jet(pose.translation[i], i);
  for (int i = 0; i < 3 * J; ++i) q[i] = Jet(pose.axis_angles[i], 3 + i);
  for (int i = 0; i < S; ++i) b[i] = Jet(pose.betas[i], 3 + 3 * J + i);
  std::vector<int> ids = {3, 11, 27, 50};
  std::vector<Jet> pts(3 * ids.size());
  evaluateBodyPoints<Jet>(*model, t.data(), q.data(), b.data(), S, ids.data(),
                          static_cast<int>(ids.size()), pts.data(), nullptr);
  auto flat = [&](const BodyPose& p) {
    auto o = model->evaluateSubset(p, ids);
    std::vector<double> v;
    for (const auto& x : o->vertices) v.insert(v.end(), {x.x(), x.y(), x.z()});
    return v;
  };
  const double h = 1e-6;
  double worst = 0;
  for (int k = 0; k < N; ++k) {
    BodyPose plus = pose, minus = pose;
    auto bump = [&](BodyPose& p, double d) {
      if (k < 3)
        p.translation[k] += d;
      else if (k < 3 + 3 * J)
        p.axis_angles[k - 3] += d;
      else
        p.betas[k - 3 - 3 * J] += d;
    };
    bump(plus, h), bump(minus, -h);
    auto fp = flat(plus), fm = flat(minus);
    for (std::size_t i = 0; i < fp.size(); ++i) {
      double fd = (fp[i] - fm[i]) / (2 * h);
      worst = std::max(worst, std::abs(fd - pts[i].v[k]));
      EXPECT_NEAR(pts[i].a, flat(pose)[i], 1e-12);
    }
  }
  EXPECT_LT(worst, 1e-6);
}

TEST(BodyModel, JetDerivativeAtTheIdentityRotation) {
  // At theta = 0, d(R p)/d theta = [theta]_x p: the small-angle branch must carry it.
  using Jet = ceres::Jet<double, 3>;
  Jet aa[3] = {Jet(0.0, 0), Jet(0.0, 1), Jet(0.0, 2)};
  Jet r[9];
  axisAngleToMatrix(aa, r);
  // dR/d(theta_z) applied to (1, 0, 0) is (0, 1, 0).
  EXPECT_DOUBLE_EQ(r[3].v[2], 1.0);
  EXPECT_DOUBLE_EQ(r[1].v[2], -1.0);
}

TEST(BodyModel, RotationMatricesAsPoseInput) {
  auto model = BodyModel::fromArrays(test::syntheticBodyArrays());
  BodyPose a = test::randomPose(*model, 12), b = a;
  for (int j = 0; j < model->numJoints(); ++j) setJointRotation(&b, j, jointRotation(a, j));
  auto va = model->evaluate(a), vb = model->evaluate(b);
  for (int v = 0; v < model->numVertices(); ++v)
    EXPECT_LT((va->vertices[v] - vb->vertices[v]).norm(), 1e-12);
  Eigen::Matrix3d r =
      Eigen::AngleAxisd(2.5, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  setJointRotation(&b, 2, r);
  EXPECT_LT((jointRotation(b, 2) - r).norm(), 1e-12);
}

TEST(BodyModel, ValidationNamesTheArray) {
  auto expectError = [](BodyModelArrays a, const std::string& fragment) {
    auto m = BodyModel::fromArrays(std::move(a));
    ASSERT_FALSE(m.ok()) << fragment;
    EXPECT_NE(m.error().message().find(fragment), std::string::npos) << m.error().message();
  };
  auto a = test::syntheticBodyArrays();
  a.v_template.pop_back();
  expectError(a, "'v_template' must have shape (60, 3)");
  a = test::syntheticBodyArrays();
  a.posedirs.resize(10);
  expectError(a, "'posedirs' must have shape (60, 3, 36)");
  a = test::syntheticBodyArrays();
  a.parents[3] = 4;
  expectError(a, "joint 3 has parent 4");
  a = test::syntheticBodyArrays();
  a.weights[7] += 0.5;
  expectError(a, "sums to");
  a = test::syntheticBodyArrays();
  a.faces[4] = 60;
  expectError(a, "vertex index 60");
  a = test::syntheticBodyArrays();
  a.shapedirs[2] = std::nan("");
  expectError(a, "non-finite");

  auto model = BodyModel::fromArrays(test::syntheticBodyArrays());
  BodyPose bad = model->restPose();
  bad.axis_angles.pop_back();
  EXPECT_FALSE(model->evaluate(bad).ok());
  bad = model->restPose();
  bad.betas.resize(9);
  EXPECT_FALSE(model->evaluate(bad).ok());
  EXPECT_FALSE(model->evaluateSubset(model->restPose(), {60}).ok());
}

}  // namespace
}  // namespace mojo::engine
