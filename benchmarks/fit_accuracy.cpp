// Accuracy of the projection fit on synthetic truth (fitting issue): random plausible poses and
// shapes of the built-in body (0.25 rad per joint axis, any heading, betas ~ N(0, 1)), their
// markers with 0 and 5 mm RMS noise, fitted from a warm start 0.05 rad per axis away (the
// previous frame) with the default options. Prints the distribution of the marker RMSE (against
// the noisy targets and against the true markers) and of the mean joint position error.
// Run: build/benchmarks/fit_accuracy [samples]   Results: benchmarks/RESULTS.md
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "engine/body/body_model_file.h"
#include "engine/fit/marker_fit.h"
#include "engine/util/assets.h"

#ifndef MOJO_ASSETS_DIR
#define MOJO_ASSETS_DIR "assets"
#endif

using namespace mojo::engine;

namespace {

double pct(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * (v.size() - 1))];
}

}  // namespace

int main(int argc, char** argv) {
  const int samples = argc > 1 ? std::atoi(argv[1]) : 300;
  if (samples < 10)
    return std::fprintf(stderr, "usage: fit_accuracy [samples >= 10] [BODY.npz]\n"), 2;
  const std::string body_path =
      argc > 2 ? argv[2] : std::string(MOJO_ASSETS_DIR) + "/body/mojo_body.npz";
  auto model = loadBodyModel(body_path);
  if (!model.ok()) return std::fprintf(stderr, "%s\n", model.error().message().c_str()), 1;
  std::printf(
      "| layout | noise (RMS) | marker RMSE to targets p50 / p95 / max | to true markers p50 / p95 "
      "/ max | mean joint error p50 / p95 / max |\n|---|---|---|---|---|\n");
  for (const char* name : {"CMU41", "SSM2_67"}) {
    auto layout = loadMarkerLayout(markerLayoutPath(body_path, name));
    if (!layout.ok()) return std::fprintf(stderr, "%s\n", layout.error().message().c_str()), 1;
    for (double noise_mm : {0.0, 5.0}) {
      std::mt19937 rng(42);
      std::normal_distribution<double> n(0.0, 1.0);
      std::vector<double> rmse, true_rmse, joint;
      for (int s = 0; s < samples; ++s) {
        BodyPose truth = model->restPose();
        for (int j = 1; j < model->numJoints(); ++j)
          for (int k = 0; k < 3; ++k) truth.axis_angles[3 * j + k] = 0.25 * n(rng);
        truth.axis_angles[1] = 3.0 * n(rng);
        for (double& b : truth.betas) b = n(rng);
        truth.translation = Eigen::Vector3d(n(rng), 0.1 * n(rng), n(rng));
        auto out = model->evaluateSubset(truth, layout->vertex_ids);
        std::vector<Eigen::Vector3d> targets = out->vertices;
        const double sigma = noise_mm / 1e3 / std::sqrt(3.0);  // per axis
        for (auto& t : targets) t += sigma * Eigen::Vector3d(n(rng), n(rng), n(rng));
        BodyPose init = truth;
        for (int k = 0; k < 66; ++k) init.axis_angles[k] += 0.05 * n(rng);
        auto fit = fitMarkers(*model, *layout, targets, init);
        if (!fit.ok()) return std::fprintf(stderr, "%s\n", fit.error().message().c_str()), 1;
        auto fitted = model->evaluateSubset(fit->pose, layout->vertex_ids);
        double st = 0, sj = 0;
        for (int m = 0; m < layout->size(); ++m)
          st += (fitted->vertices[m] - out->vertices[m]).squaredNorm();
        for (int j = 0; j < 22; ++j) sj += (fitted->joints[j] - out->joints[j]).norm();
        rmse.push_back(fit->rmse * 1e3);
        true_rmse.push_back(std::sqrt(st / layout->size()) * 1e3);
        joint.push_back(sj / 22 * 1e3);
      }
      std::printf(
          "| %s | %.0f mm | %.2f / %.2f / %.2f mm | %.2f / %.2f / %.2f mm | %.2f / %.2f / %.2f mm "
          "|\n",
          name, noise_mm, pct(rmse, 0.5), pct(rmse, 0.95), pct(rmse, 1.0), pct(true_rmse, 0.5),
          pct(true_rmse, 0.95), pct(true_rmse, 1.0), pct(joint, 0.5), pct(joint, 0.95),
          pct(joint, 1.0));
    }
  }
  std::printf("(%d samples per row)\n", samples);
  return 0;
}
