// Frame time of the Studio's viewport: scene building (skinning transforms of every body) and
// drawing K predicted bodies of the demo clip (overlay, see-through, ground truth and floor) at
// 1280x720 in the OSMesa context (llvmpipe on this machine), glFinish included. One frame =
// what the window draws per refresh.
#include <benchmark/benchmark.h>

#include <map>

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
        mojo::engine::makeSkinnedMesh(r.model->body, r.doc->bodyAt(31, 0).betas));
    r.pred = *r.renderer->addBodyMesh(
        mojo::engine::makeSkinnedMesh(r.model->body, r.predictions[10]->betas));
    return r;
  }();
  return s;
}

void BM_StudioFrame(benchmark::State& state) {
  Setup& s = setup();
  const int K = static_cast<int>(state.range(0));
  const bool opaque = state.range(1) != 0;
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
  st.camera = autoFrameCamera(in);
  GLuint fbo = 0, rb[2] = {0, 0};
  const auto& gl = s.renderer->gl();
  gl.GenFramebuffers(1, &fbo);
  gl.GenRenderbuffers(2, rb);
  gl.BindRenderbuffer(GL_RENDERBUFFER, rb[0]);
  gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, 0, GL_RGBA8, 1280, 720);
  gl.BindRenderbuffer(GL_RENDERBUFFER, rb[1]);
  gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, 0, GL_DEPTH_COMPONENT24, 1280, 720);
  gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb[0]);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rb[1]);
  int frame = 0;
  for (auto _ : state) {
    in.frame = 15 + (frame++ % 44) + 0.5;  // playing: interpolated frames
    const Scene scene = buildScene(in);
    s.renderer->render(scene, 1280, 720);
    gl.Finish();
  }
  gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
  gl.DeleteFramebuffers(1, &fbo);
  gl.DeleteRenderbuffers(2, rb);
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_StudioFrame)
    ->Args({10, 0})
    ->Args({50, 0})
    ->Args({10, 1})
    ->Args({50, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
