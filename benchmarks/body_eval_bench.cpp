// Body-model evaluation speed (Google Benchmark): markers of a pose, with and without exact
// derivatives (Ceres Jet automatic differentiation), on a synthetic model of SMPL-X size
// (10,475 vertices, 55 joints, 10 shapes, dense pose correctives) and on the full mesh.
// Run: build/benchmarks/body_eval_bench   Results: benchmarks/RESULTS.md
#include <benchmark/benchmark.h>
#include <ceres/jet.h>

#include <random>

#include "engine/body/body_model.h"
#include "engine/body/body_model_eval.h"
#include "engine/body/builtin_body.h"

namespace {

using mojo::engine::BodyModel;
using mojo::engine::BodyModelArrays;

// SMPL-X-sized random model: a kinematic chain-tree of 55 joints, each vertex skinned to at most
// four joints (as in SMPL-X), dense shape and pose-corrective directions.
const BodyModel& smplxSizedModel() {
  static const BodyModel model = [] {
    const int V = 10475, J = 55, S = 10;
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(-1, 1);
    BodyModelArrays a;
    a.name = "synthetic-smplx-size";
    a.num_vertices = V, a.num_joints = J, a.num_shapes = S;
    a.parents.resize(J);
    a.parents[0] = -1;
    for (int j = 1; j < J; ++j) a.parents[j] = std::max(0, j - 1 - (j % 3 == 0 ? 2 : 0));
    for (int i = 0; i < 3 * V; ++i) a.v_template.push_back(u(rng));
    for (int f = 0; f + 2 < V; f += 3) a.faces.insert(a.faces.end(), {f, f + 1, f + 2});
    for (int i = 0; i < 3 * V * S; ++i) a.shapedirs.push_back(0.01 * u(rng));
    a.posedirs.resize(static_cast<std::size_t>(3) * V * 9 * (J - 1));
    for (double& p : a.posedirs) p = 0.001 * u(rng);
    a.j_regressor.assign(static_cast<std::size_t>(J) * V, 0.0);
    for (int j = 0; j < J; ++j) {
      for (int k = 0; k < 20; ++k)
        a.j_regressor[static_cast<std::size_t>(j) * V + (j * 97 + k * 13) % V] = 0.05;
    }
    a.weights.assign(static_cast<std::size_t>(V) * J, 0.0);
    for (int v = 0; v < V; ++v) {
      int j0 = v % J;
      const int js[4] = {j0, std::max(0, a.parents[j0]), (j0 + 1) % J, (j0 + 7) % J};
      double w[4] = {0.55, 0.25, 0.15, 0.05};
      for (int k = 0; k < 4; ++k) a.weights[static_cast<std::size_t>(v) * J + js[k]] += w[k];
    }
    auto m = BodyModel::fromArrays(std::move(a));
    if (!m.ok()) std::abort();
    return std::move(m).value();
  }();
  return model;
}

// The built-in body (30 joints, no pose correctives) with its real CMU-41 / SSM2-67 markers.
const mojo::engine::BuiltinBody& builtin() {
  static const mojo::engine::BuiltinBody b = std::move(mojo::engine::buildBuiltinBody()).value();
  return b;
}
const BodyModel& builtinModel() {
  static const BodyModel m = std::move(BodyModel::fromArrays(builtin().arrays)).value();
  return m;
}

std::vector<int> markerIds(int n) {
  std::vector<int> ids;
  for (int i = 0; i < n; ++i) ids.push_back((i * 2551) % 10475);
  return ids;
}

// Markers `ids` of model m at one pose (translation 0.1 m, every axis-angle 0.05 rad, every shape
// coefficient 0.3), in double.
void runMarkersDouble(benchmark::State& state, const BodyModel& m, const std::vector<int>& ids) {
  std::vector<double> t(3, 0.1), pose(3 * m.numJoints(), 0.05), betas(m.numShapes(), 0.3),
      out(3 * ids.size());
  for (auto _ : state) {
    mojo::engine::evaluateBodyPoints<double>(m, t.data(), pose.data(), betas.data(), m.numShapes(),
                                             ids.data(), static_cast<int>(ids.size()), out.data(),
                                             nullptr);
    benchmark::DoNotOptimize(out.data());
  }
}

// The same markers and their derivatives with respect to translation, global orientation and the
// 21 body joints (3 + 66 = 69 parameters: the projection fit's second stage), shape held fixed.
void runMarkersWithBodyJacobian(benchmark::State& state, const BodyModel& m,
                                const std::vector<int>& ids) {
  using Jet = ceres::Jet<double, 69>;
  std::vector<Jet> t(3), pose(3 * m.numJoints()), betas(m.numShapes()), out(3 * ids.size());
  for (int i = 0; i < 3; ++i) t[i] = Jet(0.1, i);
  for (int i = 0; i < 3 * m.numJoints(); ++i) pose[i] = i < 66 ? Jet(0.05, 3 + i) : Jet(0.05);
  for (auto& b : betas) b = Jet(0.3);
  for (auto _ : state) {
    mojo::engine::evaluateBodyPoints<Jet>(m, t.data(), pose.data(), betas.data(), m.numShapes(),
                                          ids.data(), static_cast<int>(ids.size()), out.data(),
                                          nullptr);
    benchmark::DoNotOptimize(out.data());
  }
}

// The built-in body's real CMU-41 (range 41) or SSM2-67 (range 67) marker vertices.
const std::vector<int>& builtinMarkerIds(const benchmark::State& state) {
  return state.range(0) == 41 ? builtin().cmu41.vertex_ids : builtin().ssm2_67.vertex_ids;
}

void BM_MarkersDouble(benchmark::State& state) {
  runMarkersDouble(state, smplxSizedModel(), markerIds(static_cast<int>(state.range(0))));
}
BENCHMARK(BM_MarkersDouble)->Arg(41)->Arg(67)->Unit(benchmark::kMicrosecond);

void BM_MarkersWithBodyJacobian(benchmark::State& state) {
  runMarkersWithBodyJacobian(state, smplxSizedModel(), markerIds(static_cast<int>(state.range(0))));
}
BENCHMARK(BM_MarkersWithBodyJacobian)->Arg(41)->Arg(67)->Unit(benchmark::kMicrosecond);

void BM_BuiltinMarkersDouble(benchmark::State& state) {
  runMarkersDouble(state, builtinModel(), builtinMarkerIds(state));
}
BENCHMARK(BM_BuiltinMarkersDouble)->Arg(41)->Arg(67)->Unit(benchmark::kMicrosecond);

void BM_BuiltinMarkersWithBodyJacobian(benchmark::State& state) {
  runMarkersWithBodyJacobian(state, builtinModel(), builtinMarkerIds(state));
}
BENCHMARK(BM_BuiltinMarkersWithBodyJacobian)->Arg(41)->Arg(67)->Unit(benchmark::kMicrosecond);

void BM_FullMesh(benchmark::State& state) {
  const BodyModel& m = smplxSizedModel();
  mojo::engine::BodyPose pose = m.restPose();
  for (double& v : pose.axis_angles) v = 0.05;
  for (auto _ : state) {
    auto out = m.evaluate(pose);
    benchmark::DoNotOptimize(out.ok());
  }
}
BENCHMARK(BM_FullMesh)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
