// Frame time of the Studio's viewport: scene building (skinning transforms of every body) and
// drawing K predicted bodies of the demo clip (overlay, see-through, ground truth and floor) at
// 1280x720 in the OSMesa context (llvmpipe on this machine), glFinish included. One frame =
// what the window draws per refresh.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <thread>

#include "app/render/headless_context.h"
#include "app/render/renderer.h"
#include "app/studio/render_job.h"
#include "app/studio/scene_builder.h"
#include "engine/body/skinned_mesh.h"

namespace {

using namespace mojo::app;

struct Setup {
  std::unique_ptr<HeadlessContext> ctx;
  std::unique_ptr<Renderer> renderer;
  std::shared_ptr<const StudioModel> model;
  std::shared_ptr<const ClipDocument> doc;
  std::map<int, std::shared_ptr<const mojo::model::PredictionResult>> predictions;
  int truth = -1, pred = -1;
};

Setup& setup() {
  static Setup s = [] {
    Setup r;
    auto ctx = HeadlessContext::create();
    r.ctx = std::move(*ctx);
    auto renderer = Renderer::create(r.ctx->gl());
    r.renderer = std::move(*renderer);
    r.model = *StudioModel::load({});
    r.doc = *ClipDocument::load(std::string(MOJO_ASSETS_DIR) + "/demo/demo_walk.bvh", *r.model);
    for (int k : {10, 50}) {
      StudioSettings st;
      st.samples = k;
      r.predictions[k] =
          *r.model->predictor->predict(r.doc->history(31), predictOptionsFor(st, *r.model));
    }
    r.truth = *r.renderer->addBodyMesh(
        mojo::engine::makeSkinnedMesh(r.model->body, r.doc->bodyAt(31, 0).betas),
        &r.model->display_lod);
    r.pred = *r.renderer->addBodyMesh(
        mojo::engine::makeSkinnedMesh(r.model->body, r.predictions[10]->betas),
        &r.model->display_lod);
    return r;
  }();
  return s;
}

// A 1280x720 colour and depth framebuffer without multisampling, bound while it lives.
struct Target {
  const GlFunctions& gl;
  GLuint fbo = 0, rb[2] = {0, 0};
  explicit Target(const GlFunctions& g) : gl(g) {
    gl.GenFramebuffers(1, &fbo);
    gl.GenRenderbuffers(2, rb);
    gl.BindRenderbuffer(GL_RENDERBUFFER, rb[0]);
    gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, 0, GL_RGBA8, 1280, 720);
    gl.BindRenderbuffer(GL_RENDERBUFFER, rb[1]);
    gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, 0, GL_DEPTH_COMPONENT24, 1280, 720);
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb[0]);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rb[1]);
  }
  ~Target() {
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    gl.DeleteFramebuffers(1, &fbo);
    gl.DeleteRenderbuffers(2, rb);
  }
};

void BM_StudioFrame(benchmark::State& state) {
  Setup& s = setup();
  const int K = static_cast<int>(state.range(0));
  const bool opaque = state.range(1) != 0;
  const bool coarse = state.range(2) != 0;
  StudioSettings st;
  st.samples = K;
  if (opaque) st.layout = SampleLayout::kLineUp;
  SceneInputs in;
  in.settings = &st;
  in.body = &s.model->body;
  in.document = s.doc.get();
  in.window = 31;
  in.prediction = s.predictions[K];
  in.truth_mesh = s.truth, in.prediction_mesh = s.pred;
  in.frame = 40;
  in.coarse_samples = coarse;
  st.camera = autoFrameCamera(in);
  const Target target(s.renderer->gl());
  int frame = 0;
  for (auto _ : state) {
    in.frame = 15 + (frame++ % 44) + 0.5;  // playing: interpolated frames
    const Scene scene = buildScene(in);
    s.renderer->render(scene, 1280, 720);
    s.renderer->gl().Finish();
  }
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
// Args({K, line-up instead of overlay, coarse sample meshes as the Studio's viewport draws them}).
BENCHMARK(BM_StudioFrame)
    ->Args({10, 0, 1})
    ->Args({50, 0, 1})
    ->Args({10, 1, 1})
    ->Args({50, 1, 1})
    ->Args({10, 0, 0})
    ->Args({50, 0, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// K = 10 overlaid, as the Studio's viewport draws them, while predictions run one after another
// on another thread as the prediction worker runs them (the Studio's settings: K = 10 with
// projection, fitting on all cores, the extra fitting threads at nice +10), the frames paced at the
// Studio's 24 per second while it predicts (StudioApp::run). Counters: fps, and the median time
// from a prediction's start to its first partial future (what a slider change waits for).
void BM_StudioFramePredicting(benchmark::State& state) {
  Setup& s = setup();
  StudioSettings st;
  st.samples = 10;
  SceneInputs in;
  in.settings = &st;
  in.body = &s.model->body;
  in.document = s.doc.get();
  in.window = 31;
  in.prediction = s.predictions[10];
  in.truth_mesh = s.truth, in.prediction_mesh = s.pred;
  in.frame = 40;
  in.coarse_samples = true;
  st.camera = autoFrameCamera(in);
  std::atomic<bool> stop{false};
  std::mutex mutex;
  std::vector<double> first_partial;
  std::thread worker([&] {
    while (!stop) {
      const auto t0 = std::chrono::steady_clock::now();
      double first = -1;
      auto options = predictOptionsFor(st, *s.model);
      options.fit_thread_nice = 10;  // as StudioApp asks
      auto r = s.model->predictor->predict(
          s.doc->history(31), options, nullptr, nullptr,
          [&](std::shared_ptr<const mojo::model::PredictionResult>) {
            if (first < 0)
              first = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          });
      if (r.ok() && first >= 0) {
        std::lock_guard<std::mutex> lock(mutex);
        first_partial.push_back(first);
      }
    }
  });
  const Target target(s.renderer->gl());
  int frame = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    in.frame = 15 + (frame++ % 44) + 0.5;
    const Scene scene = buildScene(in);
    s.renderer->render(scene, 1280, 720);
    s.renderer->gl().Finish();
    std::this_thread::sleep_until(start + std::chrono::microseconds(1000000 / 24));
  }
  stop = true;
  worker.join();
  std::sort(first_partial.begin(), first_partial.end());
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["predictions"] = static_cast<double>(first_partial.size());
  state.counters["first_partial_s"] =
      first_partial.empty() ? -1.0 : first_partial[first_partial.size() / 2];
}
BENCHMARK(BM_StudioFramePredicting)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(8);

}  // namespace

BENCHMARK_MAIN();
