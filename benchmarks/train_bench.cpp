// Training and sampling speed of the MOJO CVAE (Google Benchmark): one Adam step of MOJO with
// CMU-41 markers (D = 123) at batch 64 on random windows (forward, loss, backward, update), and
// sampling K = 50 futures of 45 frames for one history without projection. Threads: the
// benchmark argument (LibTorch intra-op threads).
// Run: build/benchmarks/train_bench   Results: benchmarks/RESULTS.md
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include "model/cvae.h"
#include "model/dlow.h"

namespace {

using namespace mojo::model;

void BM_TrainStep(benchmark::State& state) {
  torch::set_num_threads(static_cast<int>(state.range(0)));
  torch::manual_seed(0);
  Cvae m(*CvaeOptions::preset("mojo", 123));
  torch::optim::Adam opt(m->parameters(), torch::optim::AdamOptions(1e-3));
  auto x = 0.3 * torch::randn({15, 64, 123}), y = 0.3 * torch::randn({45, 64, 123});
  for (auto _ : state) {
    opt.zero_grad();
    auto out = m->forward(x, y);
    auto t = m->loss(x, y, out);
    t.total.backward();
    opt.step();
  }
  state.SetItemsProcessed(state.iterations() * 64);  // windows
}
BENCHMARK(BM_TrainStep)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// K = 50 futures of one history as model/sampler.cpp computes them: the history encoded once,
// the latents' input terms precomputed, the recurrence on the Eigen kernel (decoder_kernel.h).
void BM_Sample50(benchmark::State& state) {
  torch::set_num_threads(static_cast<int>(state.range(0)));
  torch::manual_seed(0);
  Cvae m(*CvaeOptions::preset("mojo", 123));
  m->eval();
  torch::NoGradGuard g;
  const DecoderKernel kernel(m->kernelWeights());  // built once, when a model is loaded
  auto x1 = 0.3 * torch::randn({15, 1, 123});
  std::vector<float> y(45 * 50 * 123);
  for (auto _ : state) {
    auto h = m->encodePast(x1).expand({50, -1}).contiguous();
    auto z = torch::randn({45, 50, 16});
    auto batch = m->startKernel(kernel, h, z);
    auto y0 = x1[14].expand({50, 123}).contiguous();
    batch.run(y0.data_ptr<float>(), y.data());
    benchmark::DoNotOptimize(y.data());
  }
  state.SetLabel(DecoderKernel::instructionSet());
}
BENCHMARK(BM_Sample50)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same on LibTorch alone (CvaeImpl::decodeFast; what sampling used before the kernel).
void BM_Sample50LibTorch(benchmark::State& state) {
  torch::set_num_threads(static_cast<int>(state.range(0)));
  torch::manual_seed(0);
  Cvae m(*CvaeOptions::preset("mojo", 123));
  m->eval();
  torch::NoGradGuard g;
  auto x1 = 0.3 * torch::randn({15, 1, 123});
  for (auto _ : state) {
    auto h = m->encodePast(x1).expand({50, -1}).contiguous();
    auto x = x1.expand({15, 50, 123}).contiguous();
    auto z = torch::randn({45, 50, 16});
    auto y = m->decodeFast(x, h, z);
    benchmark::DoNotOptimize(y.data_ptr<float>());
  }
}
BENCHMARK(BM_Sample50LibTorch)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// One DLow step (the CVAE frozen): batch state.range(0) histories, K = 50 samples each, L = 9.
void BM_DlowStep(benchmark::State& state) {
  torch::set_num_threads(1);
  torch::manual_seed(0);
  const int B = static_cast<int>(state.range(0));
  Cvae m(*CvaeOptions::preset("mojo", 123));
  for (auto& p : m->parameters()) p.set_requires_grad(false);
  DlowOptions o;
  Dlow q(o, m->options());
  torch::optim::Adam opt(q->parameters(), torch::optim::AdamOptions(1e-4));
  auto x = 0.3 * torch::randn({15, B, 123}), y = 0.3 * torch::randn({45, B, 123});
  for (auto _ : state) {
    opt.zero_grad();
    auto t = q->loss(m, x, y);
    t.total.backward();
    opt.step();
  }
  state.SetItemsProcessed(state.iterations() * B);
}
BENCHMARK(BM_DlowStep)->Arg(8)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
