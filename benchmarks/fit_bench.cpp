// Projection-fit speed (Google Benchmark): one frame of markers -> the built-in body, warm
// started 0.05 rad from the truth, the three stages, on one core. Target of the fitting issue:
// median <= 1 ms per frame per sample (CMU-41).
// Run: build/benchmarks/fit_bench   Results: benchmarks/RESULTS.md
#include <benchmark/benchmark.h>

#include <random>

#include "engine/body/builtin_body.h"
#include "engine/fit/marker_fit.h"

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

void BM_ProjectionFitWarmStart(benchmark::State& state) {
  const MarkerLayout& layout = state.range(0) == 41 ? builtin().cmu41 : builtin().ssm2_67;
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0.0, 1.0);
  BodyPose truth = model().restPose();
  for (int k = 3; k < 3 * model().numJoints(); ++k) truth.axis_angles[k] = 0.25 * n(rng);
  auto markers = model().evaluateSubset(truth, layout.vertex_ids)->vertices;
  BodyPose init = truth;
  for (int k = 0; k < 66; ++k) init.axis_angles[k] += 0.05 * n(rng);
  int iterations = 0;
  for (auto _ : state) {
    auto fit = fitMarkers(model(), layout, markers, init);
    iterations = fit->iterations;
    benchmark::DoNotOptimize(fit->pose.axis_angles.data());
  }
  auto fit = fitMarkers(model(), layout, markers, init);
  state.counters["rmse_mm"] = benchmark::Counter(fit->rmse * 1e3);
  state.counters["iterations"] = benchmark::Counter(iterations);
}
BENCHMARK(BM_ProjectionFitWarmStart)->Arg(41)->Arg(67)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
