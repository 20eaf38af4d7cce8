// Projection-fit speed (Google Benchmark): one frame of markers -> the built-in body, warm
// started 0.05 rad from the truth, the three stages, on one core. Target of the fitting issue:
// median <= 1 ms per frame per sample (CMU-41).
// Run: build/benchmarks/fit_bench   Results: benchmarks/RESULTS.md
#include <benchmark/benchmark.h>

#include <algorithm>
#include <random>

#include "benchmarks/synthetic_smplx.h"
#include "engine/body/body_model_file.h"
#include "engine/body/builtin_body.h"
#include "engine/fit/marker_fit.h"
#include "engine/metrics/body_penetration.h"
#include "engine/util/thread_pool.h"

#ifndef MOJO_ASSETS_DIR
#define MOJO_ASSETS_DIR "assets"
#endif

namespace {

using namespace mojo::engine;

const BuiltinBody& builtin() {
  static const BuiltinBody b = std::move(buildBuiltinBody()).value();
  return b;
}
const BodyModel& model() {
  static const BodyModel m = std::move(BodyModel::fromArrays(builtin().arrays)).value();
  return m;
}

// One frame of `layout` markers of a random pose (0.25 rad per axis of the first `posed` / 3
// joints after the root) fitted from a warm start 0.05 rad per body-joint axis away.
void runWarmStart(benchmark::State& state, const BodyModel& m, const MarkerLayout& layout,
                  int posed) {
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0.0, 1.0);
  BodyPose truth = m.restPose();
  for (int k = 3; k < posed; ++k) truth.axis_angles[k] = 0.25 * n(rng);
  auto markers = m.evaluateSubset(truth, layout.vertex_ids)->vertices;
  BodyPose init = truth;
  for (int k = 0; k < 66; ++k) init.axis_angles[k] += 0.05 * n(rng);
  int iterations = 0;
  for (auto _ : state) {
    auto fit = fitMarkers(m, layout, markers, init);
    iterations = fit->iterations;
    benchmark::DoNotOptimize(fit->pose.axis_angles.data());
  }
  auto fit = fitMarkers(m, layout, markers, init);
  state.counters["rmse_mm"] = benchmark::Counter(fit->rmse * 1e3);
  state.counters["iterations"] = benchmark::Counter(iterations);
}

void BM_ProjectionFitWarmStart(benchmark::State& state) {
  runWarmStart(state, model(), state.range(0) == 41 ? builtin().cmu41 : builtin().ssm2_67,
               3 * model().numJoints());  // every joint, hands included
}
BENCHMARK(BM_ProjectionFitWarmStart)
    ->Arg(41)
    ->Arg(67)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

// The same on the MakeHuman body (assets/body/mojo_makehuman.npz, the default body: 13,380
// vertices, 52 joints; fingers are not fitted by CMU-41). Target of the body issue: <= 1 ms.
struct Shipped {
  BodyModel model;
  MarkerLayout cmu41, ssm2_67;
};
const Shipped& makehuman() {
  static const Shipped s = [] {
    const std::string a = MOJO_ASSETS_DIR;
    return Shipped{std::move(loadBodyModel(a + "/body/mojo_makehuman.npz")).value(),
                   std::move(loadMarkerLayout(a + "/markers/mojo_makehuman_CMU41.json")).value(),
                   std::move(loadMarkerLayout(a + "/markers/mojo_makehuman_SSM2_67.json")).value()};
  }();
  return s;
}

void BM_ProjectionFitMakeHuman(benchmark::State& state) {
  const Shipped& b = makehuman();
  runWarmStart(state, b.model, state.range(0) == 41 ? b.cmu41 : b.ssm2_67, 66);  // body joints
}
BENCHMARK(BM_ProjectionFitMakeHuman)
    ->Arg(41)
    ->Arg(67)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

// The projection with contacts (MarkerFitOptions::contacts, the probe mojo predict builds) on
// the MakeHuman body, CMU-41. state.range(0): 0 = nothing penetrates (the cost of the test alone);
// 1 = the floor 3 cm above the feet; 2 = a pose whose forearms are inside the torso (the first
// of seeded random poses with at least 20 limb vertices inside). Counters: contact points added,
// and what still penetrates after the fit.
void BM_ProjectionFitMakeHumanContacts(benchmark::State& state) {
  const Shipped& b = makehuman();
  const BodyModel& m = b.model;
  PenetrationOptions po;
  po.ground_stride = 8;
  po.limb_stride = 4;
  static const PenetrationProbe probe = std::move(PenetrationProbe::make(m, po)).value();
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0.0, 1.0);
  BodyPose truth = m.restPose();
  double floor = -1e3;  // far below: nothing touches it
  auto inside = [&](const BodyPose& p) {
    auto v = m.evaluateSubset(p, probe.vertexIds())->vertices;
    return probe.measure(v, floor).limb_vertices_inside;
  };
  if (state.range(0) == 2) {
    for (int seed = 0; seed < 10000; ++seed) {
      rng.seed(seed);
      for (int k = 3; k < 66; ++k) truth.axis_angles[k] = 0.6 * n(rng);
      if (inside(truth) >= 20) break;
    }
  } else {
    for (int k = 3; k < 66; ++k) truth.axis_angles[k] = 0.25 * n(rng);
  }
  if (state.range(0) == 1) {
    auto v = m.evaluateSubset(truth, probe.vertexIds())->vertices;
    floor = 1e9;
    for (const auto& p : v) floor = std::min(floor, p.y());
    floor += 0.03;
  }
  auto markers = m.evaluateSubset(truth, b.cmu41.vertex_ids)->vertices;
  BodyPose init = truth;
  for (int k = 0; k < 66; ++k) init.axis_angles[k] += 0.05 * n(rng);
  MarkerFitOptions options;
  options.contacts = &probe;
  options.floor_height = floor;
  int contacts = 0;
  for (auto _ : state) {
    auto fit = fitMarkers(m, b.cmu41, markers, init, options);
    contacts = fit->contacts;
    benchmark::DoNotOptimize(fit->pose.axis_angles.data());
  }
  auto fit = fitMarkers(m, b.cmu41, markers, init, options);
  auto after = probe.measure(m.evaluateSubset(fit->pose, probe.vertexIds())->vertices, floor);
  state.counters["contacts"] = benchmark::Counter(contacts);
  state.counters["inside_after"] = benchmark::Counter(after.limb_vertices_inside);
  state.counters["below_mm"] = benchmark::Counter(after.below_floor * 1e3);
  state.counters["rmse_mm"] = benchmark::Counter(fit->rmse * 1e3);
  state.counters["probe"] = benchmark::Counter(static_cast<double>(probe.vertexIds().size()));
}
BENCHMARK(BM_ProjectionFitMakeHumanContacts)
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);

// K samples at once, as the recursive projection runs them (one frame of every sample), on a pool
// of state.range(1) threads. Reported per sample.
void BM_ProjectionFitBatch(benchmark::State& state) {
  const MarkerLayout& layout = builtin().cmu41;
  const int K = static_cast<int>(state.range(0));
  ThreadPool pool(static_cast<int>(state.range(1)));
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<std::vector<Eigen::Vector3d>> targets;
  std::vector<BodyPose> inits;
  for (int k = 0; k < K; ++k) {
    BodyPose truth = model().restPose();
    for (int i = 3; i < 3 * model().numJoints(); ++i) truth.axis_angles[i] = 0.25 * n(rng);
    targets.push_back(model().evaluateSubset(truth, layout.vertex_ids)->vertices);
    for (int i = 0; i < 66; ++i) truth.axis_angles[i] += 0.05 * n(rng);
    inits.push_back(truth);
  }
  for (auto _ : state) {
    auto fits = fitMarkersBatch(model(), layout, targets, inits, {}, &pool);
    benchmark::DoNotOptimize(fits.data());
  }
  state.SetItemsProcessed(state.iterations() * K);
}
BENCHMARK(BM_ProjectionFitBatch)
    ->Args({50, 1})
    ->Args({50, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The same fit on a 10,475-vertex, 55-joint model of SMPL-X's size, without and with its 486
// pose-corrective directions: Args({correctives, ceres}): the analytic path (ceres = 0) or Ceres
// with automatic differentiation (ceres = 1, the SMPL-X path before issue 17).
void BM_ProjectionFitSmplxSized(benchmark::State& state) {
  const bool correctives = state.range(0) != 0;
  static const BodyModel with =
      std::move(BodyModel::fromArrays(mojo::bench::smplxSizedArrays(builtin(), true))).value();
  static const BodyModel without =
      std::move(BodyModel::fromArrays(mojo::bench::smplxSizedArrays(builtin(), false))).value();
  const BodyModel& m = correctives ? with : without;
  MarkerLayout layout = builtin().cmu41;
  for (int i = 0; i < layout.size(); ++i) layout.vertex_ids[i] = i;  // markers are vertices 0..40
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0.0, 1.0);
  BodyPose truth = m.restPose();
  for (int k = 3; k < 66; ++k) truth.axis_angles[k] = 0.25 * n(rng);
  auto markers = m.evaluateSubset(truth, layout.vertex_ids)->vertices;
  BodyPose init = truth;
  for (int k = 0; k < 66; ++k) init.axis_angles[k] += 0.05 * n(rng);
  double rmse = 0;
  int iterations = 0;
  MarkerFitOptions options;
  options.analytic_jacobian = state.range(1) == 0;
  for (auto _ : state) {
    auto fit = fitMarkers(m, layout, markers, init, options);
    rmse = fit->rmse, iterations = fit->iterations;
    benchmark::DoNotOptimize(fit->pose.axis_angles.data());
  }
  state.counters["rmse_mm"] = benchmark::Counter(rmse * 1e3);
  state.counters["iterations"] = benchmark::Counter(iterations);
}
BENCHMARK(BM_ProjectionFitSmplxSized)
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({1, 1})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
