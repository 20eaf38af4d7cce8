// The Predictor on a small MOJO model trained on the demo clip's dataset (a few epochs): shapes,
// projection producing valid bodies, determinism, per-sample reporting and bad input.
#include "model/predictor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "engine/fit/dataset_builder.h"
#include "engine/io/file_io.h"
#include "engine/metrics/body_deformation.h"
#include "engine/metrics/motion_metrics.h"
#include "model/checkpoint.h"
#include "model/loaded_model.h"
#include "model/sampler.h"
#include "model/take_builder.h"
#include "model/training.h"
#include "tests/test_assets.h"
#include "tests/test_util.h"

namespace mojo::model {
namespace {

struct Trained {
  test::TempDir dir;
  const engine::BodyModel& body = test::builtinBody();
  const engine::MarkerLayout& layout = test::builtinLayout("CMU41");
  std::string hash, model, joints_model;
  engine::MotionDataset data;
};

const Trained& trained() {
  static Trained* t = [] {
    auto* t = new Trained;
    t->hash =
        engine::fnv1a64Hex(std::move(engine::readFile(test::bodyPath(test::kBuiltinBody))).value());
    engine::PrepareInputs in;
    in.model = &t->body;
    in.model_hash = t->hash;
    in.layouts = {&t->layout};
    in.clips = std::move(engine::discoverClips({test::demoClipPath()})).value();
    engine::PrepareOptions po;
    po.stride = 15;
    po.retarget.shape_frames = 8;
    t->data = std::move(engine::prepareDataset(in, po)).value();
    EXPECT_TRUE(engine::writeMotionDataset(t->data, t->dir.file("demo.npz")).ok());
    TrainConfig c;
    c.dataset = t->dir.file("demo.npz");
    c.cvae_overrides = R"({"hidden": 32, "encoder_mlp": [32], "decoder_mlp": [32]})";
    c.epochs = 3;
    c.lr_fixed_epochs = 2;
    c.batch = 4;
    c.threads = 1;
    c.metrics_every = 0;
    c.out = t->dir.file("run");
    auto run = runTraining(c);
    EXPECT_TRUE(run.ok()) << run.error().message();
    t->model = c.out + "/model.pt";
    c.representation = "joints";
    c.out = t->dir.file("run_joints");
    auto joints_run = runTraining(c);
    EXPECT_TRUE(joints_run.ok()) << joints_run.error().message();
    t->joints_model = c.out + "/model.pt";
    return t;
  }();
  return *t;
}

std::vector<float> history(const Trained& t, int w) {
  const int T = t.data.windowFrames(), M = t.layout.size();
  const float* v = t.data.markers[0].data() + static_cast<std::size_t>(w) * T * M * 3;
  return std::vector<float>(v, v + 15 * M * 3);
}

TEST(Predictor, ProjectedFuturesAreValidBodies) {
  const Trained& t = trained();
  auto p = Predictor::load(t.model, t.body, t.hash, t.layout);
  ASSERT_TRUE(p.ok()) << p.error().message();
  PredictOptions o;
  o.samples = 3;
  o.threads = 2;
  int steps = 0;
  auto r = (*p)->predict(history(t, 0), o, [&](int i, int n) {
    steps = i;
    EXPECT_EQ(n, 45);
  });
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(steps, 45);
  const auto& res = **r;
  EXPECT_EQ(res.marker_positions.size(), 3u * 45 * 41 * 3);
  EXPECT_EQ(res.joint_positions.size(), 3u * 45 * 22 * 3);
  EXPECT_EQ(res.betas.size(), static_cast<std::size_t>(t.body.numShapes()));
  EXPECT_LT(res.history_fit_rmse, 0.02);
  for (const auto& e : res.sample_errors) EXPECT_EQ(e, "");
  // The outputs are markers of a body: the head group is rigid.
  auto groups = engine::deformationGroups(t.layout.names);
  ASSERT_TRUE(groups.ok());
  std::vector<std::vector<Eigen::Vector3d>> frames(45);
  for (int f = 0; f < 45; ++f)
    for (int m = 0; m < 41; ++m) {
      const float* v = res.marker_positions.data() + (static_cast<std::size_t>(f) * 41 + m) * 3;
      frames[f].emplace_back(v[0], v[1], v[2]);
    }
  EXPECT_LT(engine::bodyDeformation(frames, *groups).head, 0.005);
  // Deterministic for a seed, whatever the thread count.
  o.threads = 1;
  auto again = (*p)->predict(history(t, 0), o);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ((*again)->marker_positions, res.marker_positions);
  o.projection = false;
  auto raw = (*p)->predict(history(t, 0), o);
  ASSERT_TRUE(raw.ok());
  EXPECT_TRUE((*raw)->joint_positions.empty());
}

std::vector<std::vector<Eigen::Vector3d>> framesOf(const std::vector<float>& v, int k, int F) {
  std::vector<std::vector<Eigen::Vector3d>> frames(F);
  for (int f = 0; f < F; ++f)
    for (int j = 0; j < 22; ++j) {
      const float* p = v.data() + ((static_cast<std::size_t>(k) * F + f) * 22 + j) * 3;
      frames[f].emplace_back(p[0], p[1], p[2]);
    }
  return frames;
}

TEST(Predictor, JointsModelIsProjectedOntoBodies) {
  const Trained& t = trained();
  auto p = Predictor::load(t.joints_model, t.body, t.hash, engine::MarkerLayout{});
  ASSERT_TRUE(p.ok()) << p.error().message();
  std::vector<float> h(t.data.joints.begin(), t.data.joints.begin() + 15 * 66);
  PredictOptions o;
  o.samples = 3;
  o.threads = 2;
  auto r = (*p)->predict(h, o);
  ASSERT_TRUE(r.ok()) << r.error().message();
  const auto& res = **r;
  EXPECT_EQ(res.markers, 22);
  ASSERT_EQ(res.marker_positions.size(), 3u * 45 * 22 * 3);
  EXPECT_EQ(res.joint_positions, res.marker_positions);  // the output is the fitted body's joints
  EXPECT_LT(res.history_fit_rmse, 0.03);
  for (const auto& e : res.sample_errors) EXPECT_EQ(e, "");
  // Without projection the network's joints change bone lengths; the fitted bodies' do not.
  o.projection = false;
  auto raw = (*p)->predict(h, o);
  ASSERT_TRUE(raw.ok());
  for (int k = 0; k < 3; ++k) {
    const double fitted = engine::boneDeformation(framesOf(res.joint_positions, k, 45));
    EXPECT_LT(fitted, 1e-5) << k;
    EXPECT_GT(engine::boneDeformation(framesOf((*raw)->marker_positions, k, 45)), 10 * fitted);
  }
}

TEST(Predictor, BadInputIsRefused) {
  const Trained& t = trained();
  auto p = Predictor::load(t.model, t.body, t.hash, t.layout);
  ASSERT_TRUE(p.ok());
  PredictOptions o;
  o.samples = 2;
  auto h = history(t, 0);
  auto short_history = std::vector<float>(h.begin(), h.begin() + 10 * 41 * 3);
  auto e = (*p)->predict(short_history, o);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message().find("shorter than 15"), std::string::npos);
  h[7] = NAN;
  EXPECT_FALSE((*p)->predict(h, o).ok());
  o.samples = 0;
  EXPECT_FALSE((*p)->predict(history(t, 0), o).ok());
  o.samples = 2;
  std::atomic<bool> cancel{true};
  auto c = (*p)->predict(history(t, 0), o, {}, &cancel);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message().find("cancelled"), std::string::npos);
  EXPECT_FALSE(Predictor::load(t.model, t.body, "0123456789abcdef", t.layout).ok());
  const engine::MarkerLayout& ssm = test::builtinLayout("SSM2_67");
  EXPECT_FALSE(Predictor::load(t.model, t.body, t.hash, ssm).ok());
}

// The largest |a - s b| over the values, relative to the largest |a|.
double relativeGap(const std::vector<float>& a, const std::vector<float>& b, double s) {
  double gap = 0, top = 1e-12;
  for (std::size_t i = 0; i < a.size(); ++i) {
    gap = std::max(gap, std::abs(double(a[i]) - s * double(b[i])));
    top = std::max(top, std::abs(double(a[i])));
  }
  return gap / top;
}

// With normalisation the network sees every body at the training bodies' size, so a body 1.2
// times as large gets futures 1.2 times as large (the same futures, scaled); without it, it
// does not, which is what the taller test performers suffered from.
TEST(Predictor, SizeNormalisationScalesTheFuturesWithTheBody) {
  const Trained& t = trained();
  auto p = Predictor::load(t.model, t.body, t.hash, t.layout);
  ASSERT_TRUE(p.ok());
  EXPECT_GT((*p)->info().size_reference, 1.0);  // mojo train records the training bodies' size
  PredictOptions o;
  o.samples = 3, o.threads = 1, o.projection = false;
  const auto h = history(t, 0);
  auto big = h;
  for (float& v : big) v *= 1.2f;
  auto r = (*p)->predict(h, o), rb = (*p)->predict(big, o);
  ASSERT_TRUE(r.ok() && rb.ok());
  EXPECT_LT(relativeGap((*rb)->marker_positions, (*r)->marker_positions, 1.2), 1e-4);
  EXPECT_NEAR((*r)->size_scale / (*rb)->size_scale, 1.2, 1e-6);
  o.normalize_size = false;
  auto off = (*p)->predict(h, o), off_big = (*p)->predict(big, o);
  ASSERT_TRUE(off.ok() && off_big.ok());
  EXPECT_EQ((*off)->size_scale, 1.0);
  EXPECT_GT(relativeGap((*off_big)->marker_positions, (*off)->marker_positions, 1.2), 1e-3);
  // The Sampler (mojo sample) does the same.
  auto sampler = Sampler::load(t.model);
  ASSERT_TRUE(sampler.ok());
  SampleOptions so;
  so.samples = 3;
  auto s = (*sampler)->sample(h, so), sb = (*sampler)->sample(big, so);
  ASSERT_TRUE(s.ok() && sb.ok());
  EXPECT_LT(relativeGap(sb->futures, s->futures, 1.2), 1e-4);
  // The Predictor without projection and the Sampler give the same futures.
  EXPECT_LT(relativeGap(s->futures, (*r)->marker_positions, 1.0), 1e-5);
  // With projection the body is fitted, in the history's size, to the futures scaled back:
  // every sample is projected and fitted about as closely as without normalisation (this
  // 3-epoch network's futures are far from bodies either way).
  o.projection = true;
  double mean_residual[2] = {0, 0};
  for (bool normalize : {true, false}) {
    o.normalize_size = normalize;
    auto proj = (*p)->predict(big, o);
    ASSERT_TRUE(proj.ok()) << proj.error().message();
    for (const auto& e : (*proj)->sample_errors) EXPECT_EQ(e, "");
    for (float v : (*proj)->marker_positions) ASSERT_TRUE(std::isfinite(v));
    for (float e : (*proj)->residuals)
      mean_residual[normalize] += e / double((*proj)->residuals.size());
  }
  EXPECT_LT(mean_residual[1], 1.5 * mean_residual[0] + 0.01);
}

// A model file without a size reference (trained before it was recorded) predicts as before,
// and rewriteModelMeta (mojo calibrate-size) keeps the weights and refuses other networks.
TEST(Predictor, ModelsWithoutSizeReferenceAreNotScaled) {
  const Trained& t = trained();
  auto text = readModelMeta(t.model);
  ASSERT_TRUE(text.ok());
  auto meta = nlohmann::json::parse(*text);
  ASSERT_TRUE(meta.contains("size_reference"));
  meta.erase("size_reference");
  test::TempDir dir;
  const std::string plain = dir.file("plain.pt");
  ASSERT_TRUE(rewriteModelMeta(t.model, plain, meta.dump()).ok());
  auto sampler = Sampler::load(plain);
  ASSERT_TRUE(sampler.ok()) << sampler.error().message();
  EXPECT_EQ((*sampler)->info().size_reference, 0.0);
  SampleOptions on, off;
  on.samples = off.samples = 2;
  off.normalize_size = false;
  const auto h = history(t, 1);
  auto a = (*sampler)->sample(h, on), b = (*sampler)->sample(h, off);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->futures, b->futures);
  EXPECT_EQ(a->size_scale, 1.0);
  // The same weights as the original, with normalisation off there.
  auto orig = Sampler::load(t.model);
  ASSERT_TRUE(orig.ok());
  auto c = (*orig)->sample(h, off);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->futures, b->futures);
  // Other networks, or a broken reference, are refused.
  auto other = meta;
  other["cvae"]["hidden"] = 64;
  EXPECT_FALSE(rewriteModelMeta(t.model, dir.file("other.pt"), other.dump()).ok());
  for (const char* bad_ref :
       {R"({"size_m": -1})", R"({"size_m": 0.01})", R"({"size_m": "big"})", R"(2.0)", R"({})",
        R"({"size_m": 2.0, "trained_normalized": "yes"})"}) {
    auto bad = nlohmann::json::parse(*text);
    bad["size_reference"] = nlohmann::json::parse(bad_ref);
    auto st = rewriteModelMeta(t.model, dir.file("bad.pt"), bad.dump());
    ASSERT_FALSE(st.ok()) << bad_ref;
    EXPECT_NE(st.error().message().find("size_reference"), std::string::npos)
        << st.error().message();
  }
  auto other_markers = meta;
  other_markers["marker_names"][0] = "XYZ";
  EXPECT_FALSE(rewriteModelMeta(t.model, dir.file("other2.pt"), other_markers.dump()).ok());
}

// A take continued by the tiny model: every kept frame is a body of the take's one shape (its
// evaluation gives the take's markers), the seams are where the steps began, the same seed makes
// the same take, and a prediction given the observed bodies keeps their shape.
TEST(Predictor, ContinuedTakesChainFittedBodies) {
  const Trained& t = trained();
  auto p = Predictor::load(t.model, t.body, t.hash, t.layout);
  ASSERT_TRUE(p.ok()) << p.error().message();
  auto start = takeFromClip(t.data, t.body, 0, 40);
  ASSERT_TRUE(start.ok()) << start.error().message();
  PredictOptions o;
  o.samples = 3;
  o.threads = 1;
  o.seed = 5;
  ContinueOptions c;
  c.seconds = 2.0;  // 30 frames
  c.keep_frames = 12;
  engine::Take take = *start;
  auto steps = continueTake(**p, t.body, o, c, &take);
  ASSERT_TRUE(steps.ok()) << steps.error().message();
  ASSERT_EQ(steps->size(), 3u);  // 12 + 12 + 6
  EXPECT_EQ(take.frames(), 70);
  EXPECT_EQ(take.seams, (std::vector<int>{40, 52, 64}));
  EXPECT_EQ((*steps)[2].seed, 7u);
  EXPECT_TRUE(take.validate().ok());
  for (int f : {40, 51, 52, 69}) {
    auto out = t.body.evaluateSubset(take.bodyAt(f), t.layout.vertex_ids);
    ASSERT_TRUE(out.ok());
    double worst = 0;
    for (int m = 0; m < take.numMarkers(); ++m) {
      const float* q = take.markersAt(f) + 3 * m;
      worst = std::max(worst, (out->vertices[m] - Eigen::Vector3d(q[0], q[1], q[2])).norm());
    }
    EXPECT_LT(worst, 2e-4) << "frame " << f;
  }
  engine::Take again = *start;
  ASSERT_TRUE(continueTake(**p, t.body, o, c, &again).ok());
  EXPECT_EQ(again.markers, take.markers);
  // With the observed bodies the prediction keeps their shape and starts from the last of them.
  auto h = takeHistory(take, t.body, 15);
  ASSERT_TRUE(h.ok());
  auto r = (*p)->predict(h->markers, o, {}, nullptr, {}, &h->bodies);
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ((*r)->betas, take.betas);
  EXPECT_LT((*r)->history_fit_rmse, 1e-3);  // the history is those bodies' own markers
  ObservedBodies wrong = h->bodies;
  wrong.poses.pop_back();
  EXPECT_FALSE((*p)->predict(h->markers, o, {}, nullptr, {}, &wrong).ok());
  // Without projection there are no bodies to keep.
  o.projection = false;
  engine::Take none = *start;
  EXPECT_FALSE(continueTake(**p, t.body, o, c, &none).ok());
}

}  // namespace
}  // namespace mojo::model
