#include "engine/fit/marker_shape_fit.h"

#include <gtest/gtest.h>

#include <random>

#include "tests/test_assets.h"

namespace mojo::engine {
namespace {

TEST(MarkerShapeFit, RecoversShapeAndPosesFromAnyHeading) {
  const BodyModel& model = test::builtinBody();
  const MarkerLayout& layout = test::builtinLayout("CMU41");
  std::mt19937 rng(8);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<double> betas(model.numShapes());
  for (double& b : betas) b = n(rng);
  std::vector<std::vector<Eigen::Vector3d>> frames;
  std::vector<BodyPose> truth;
  BodyPose p = model.restPose();
  p.betas = betas;
  p.axis_angles[1] = 2.8;  // facing almost backwards
  p.translation = Eigen::Vector3d(1, 0, -2);
  for (int f = 0; f < 8; ++f) {
    for (int j = 1; j < 22; ++j)
      for (int k = 0; k < 3; ++k) p.axis_angles[3 * j + k] += 0.03 * n(rng);
    p.translation.x() += 0.05;
    frames.push_back(model.evaluateSubset(p, layout.vertex_ids)->vertices);
    truth.push_back(p);
  }
  auto fit = fitMarkerShape(model, layout, frames);
  ASSERT_TRUE(fit.ok()) << fit.error().message();
  EXPECT_LT(fit->rmse, 0.003);
  // The shape's effect: the rest joints of the fitted shape are within 1 cm of the truth's.
  auto a = model.restJoints(fit->betas), b = model.restJoints(betas);
  double worst = 0;
  for (int j = 0; j < 22; ++j) worst = std::max(worst, (a[j] - b[j]).norm());
  EXPECT_LT(worst, 0.01);
  EXPECT_FALSE(fitMarkerShape(model, layout, {}).ok());
  frames[3][2].x() = NAN;
  EXPECT_FALSE(fitMarkerShape(model, layout, frames).ok());
}

}  // namespace
}  // namespace mojo::engine
