// `mojo bench`: the speed figures of the method on this machine: the projection fit (ms per
// frame per sample), a full K-sample 45-frame prediction with and without recursive projection,
// sampling only, and one training step at batch 64. Medians of --repeats runs. With --model a
// trained marker model is timed; otherwise a freshly initialised MOJO CVAE of the paper's size
// (the speed does not depend on the weights).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <random>

#include "app/cli/command_line.h"
#include "app/cli/commands.h"
#include "engine/body/body_model_file.h"
#include "engine/fit/marker_fit.h"
#include "engine/io/file_io.h"
#include "engine/motion/canonical_frame.h"
#include "engine/motion/motion_dataset.h"
#include "model/predictor.h"
#include "model/training.h"

#ifndef MOJO_ASSETS_DIR
#define MOJO_ASSETS_DIR "assets"
#endif

namespace mojo::app {
namespace {

double medianSeconds(int repeats, const std::function<bool()>& fn) {
  std::vector<double> t;
  for (int r = 0; r < repeats; ++r) {
    const auto a = std::chrono::steady_clock::now();
    if (!fn()) return -1;
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

}  // namespace

int runBenchCommand(const std::vector<std::string>& args) {
  auto fail = [](const std::string& m, int code) {
    std::fprintf(stderr, "mojo bench: %s\n", m.c_str());
    return code;
  };
  CommandLine cl(
      "mojo bench [options]",
      "Times the projection fit, full predictions with and without recursive projection,\n"
      "sampling only, and a training step; prints medians (seconds, milliseconds).",
      {{"model", "MODEL.pt", "a trained CMU-41 marker model (default: a fresh MOJO CVAE)", ""},
       {"samples", "K", "samples per prediction", "50"},
       {"threads", "N", "fitting threads (0 = all cores)", "0"},
       {"repeats", "N", "runs per figure (the median is printed)", "3"}});
  if (auto st = cl.parse(args); !st.ok()) return fail(st.error().message(), 2);
  if (cl.helpRequested()) return std::printf("%s", cl.helpText().c_str()), 0;
  auto k = cl.getInt("samples"), threads = cl.getInt("threads"), repeats = cl.getInt("repeats");
  if (!k.ok() || *k < 1 || *k > 1000 || !threads.ok() || *threads < 0 || !repeats.ok() ||
      *repeats < 1 || *repeats > 100)
    return fail("--samples 1-1000, --threads >= 0 and --repeats 1-100 expected", 2);
  const std::string body_path = std::string(MOJO_ASSETS_DIR) + "/body/mojo_body.npz";
  auto body = engine::loadBodyModel(body_path);
  auto layout =
      engine::loadMarkerLayout(std::string(MOJO_ASSETS_DIR) + "/markers/mojo_body_CMU41.json");
  if (!body.ok() || !layout.ok())
    return fail("cannot load the built-in body or its CMU-41 layout", 1);
  const std::string hash = engine::fnv1a64Hex(*engine::readFile(body_path));

  // A history: the built-in body walking in place (a slow turn and arm swing), canonical frame.
  const Eigen::Matrix3d to_canonical =
      Eigen::Matrix3d((Eigen::Matrix3d() << 1, 0, 0, 0, 0, -1, 0, 1, 0).finished());
  std::vector<float> history;
  std::vector<std::vector<Eigen::Vector3d>> frames;
  for (int f = 0; f < 15; ++f) {
    engine::BodyPose p = body->restPose();
    p.axis_angles[1] = 0.02 * f;
    p.axis_angles[3 * 1] = 0.3 * std::sin(0.4 * f), p.axis_angles[3 * 2] = -0.3 * std::sin(0.4 * f);
    p.axis_angles[3 * 16 + 2] = -1.2, p.axis_angles[3 * 17 + 2] = 1.2;
    auto out = body->evaluateSubset(p, layout->vertex_ids);
    frames.push_back(out->vertices);
    for (const auto& v : out->vertices) {
      const Eigen::Vector3d c = to_canonical * v;
      history.insert(history.end(), {float(c.x()), float(c.y()), float(c.z())});
    }
  }
  // The model: given, or a fresh MOJO CVAE trained for one step on a tiny dataset in a temp dir.
  std::string model_path = cl.get("model");
  std::string temp_dir;
  if (model_path.empty()) {
    temp_dir = std::filesystem::temp_directory_path() /
               ("mojo_bench_" + std::to_string(std::random_device{}()));
    std::filesystem::create_directories(temp_dir);
    engine::MotionDataset d;
    d.body_model = body_path, d.body_model_hash = hash;
    d.num_joints = body->numJoints(), d.num_shapes = body->numShapes();
    d.layouts = {{layout->name, layout->names}};
    for (int j = 0; j < 22; ++j) d.joint_names.push_back(body->arrays().joint_names[j]);
    d.clips.resize(1);
    d.clips[0].path = "bench", d.clips[0].split = "train";
    const int N = 64, T = 60;
    d.markers.resize(1);
    for (int w = 0; w < N; ++w) {
      for (int t = 0; t < T; ++t) {
        const float* h = history.data() + (t % 15) * 123;
        d.markers[0].insert(d.markers[0].end(), h, h + 123);
        d.joints.insert(d.joints.end(), 66, 0.f);
        d.trans.insert(d.trans.end(), 3, 0.f);
        d.poses.insert(d.poses.end(), 3 * body->numJoints(), 0.f);
      }
      d.canonical_rotation.insert(d.canonical_rotation.end(), {1, 0, 0, 0, 1, 0, 0, 0, 1});
      d.canonical_origin.insert(d.canonical_origin.end(), {0, 0, 0});
      d.betas.insert(d.betas.end(), body->numShapes(), 0.f);
      d.window_clip.push_back(0), d.window_start.push_back(0), d.window_split.push_back(0);
      d.window_source_frames.insert(d.window_source_frames.end(), {0, 0});
      d.window_mirrored.push_back(0), d.window_max_jump.push_back(0),
          d.window_max_accel.push_back(0);
    }
    if (auto st = engine::writeMotionDataset(d, temp_dir + "/bench.npz"); !st.ok())
      return fail(st.error().message(), 1);
    model::TrainConfig c;
    c.dataset = temp_dir + "/bench.npz";
    c.epochs = 1, c.lr_fixed_epochs = 1, c.threads = 1, c.metrics_every = 0;
    c.out = temp_dir + "/run";
    const auto a = std::chrono::steady_clock::now();
    auto s = model::runTraining(c);
    if (!s.ok()) return fail(s.error().message(), 1);
    std::printf(
        "training: one Adam step of MOJO (CMU-41, batch 64, 1 thread), set-up included: %.0f ms\n",
        1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
    model_path = c.out + "/model.pt";
  }
  auto predictor = model::Predictor::load(model_path, *body, hash, *layout);
  if (!predictor.ok()) return fail(predictor.error().message(), 1);
  const int R = static_cast<int>(*repeats);
  // Projection fit of one frame, warm-started from the previous frame.
  {
    std::vector<engine::BodyPose> inits(frames.size());
    engine::BodyPose p = body->restPose();
    for (std::size_t f = 0; f < frames.size(); ++f) {
      auto fit = engine::fitMarkers(*body, *layout, frames[f], p);
      if (!fit.ok()) return fail(fit.error().message(), 1);
      inits[f] = p;
      p = fit->pose;
    }
    const double s = medianSeconds(R, [&] {
      for (std::size_t f = 1; f < frames.size(); ++f) {
        if (!engine::fitMarkers(*body, *layout, frames[f], inits[f]).ok()) return false;
      }
      return true;
    });
    std::printf(
        "projection fit, warm start from the previous frame: %.3f ms per frame per sample\n",
        1e3 * s / (frames.size() - 1));
  }
  model::PredictOptions o;
  o.samples = static_cast<int>(*k);
  o.threads = static_cast<int>(*threads);
  if (auto st = o.validate((*predictor)->info()); !st.ok()) return fail(st.error().message(), 2);
  for (bool projection : {false, true}) {
    o.projection = projection;
    double fit_s = 0;
    const double s = medianSeconds(R, [&] {
      auto r = (*predictor)->predict(history, o);
      if (r.ok()) fit_s = (*r)->seconds_fitting;
      return r.ok();
    });
    if (s < 0) return fail("prediction failed", 1);
    std::printf(
        "prediction K = %d x 45 frames, projection %s: %.3f s%s\n", o.samples,
        projection ? "on " : "off", s,
        projection ? (" (fitting " + std::to_string(fit_s).substr(0, 5) + " s)").c_str() : "");
  }
  auto sampler = model::Sampler::load(model_path);
  if (sampler.ok()) {
    model::SampleOptions so;
    so.samples = std::min(
        o.samples, (*sampler)->info().dlow_bands > 0 ? (*sampler)->info().dlow_samples : o.samples);
    const double s = medianSeconds(R, [&] { return (*sampler)->sample(history, so).ok(); });
    std::printf("sampling only, K = %d: %.1f ms\n", so.samples, 1e3 * s);
  }
  std::printf(
      "(threads for fitting: %s; model %s)\n",
      *threads == 0 ? "all cores" : std::to_string(*threads).c_str(),
      cl.get("model").empty() ? "fresh MOJO CVAE, 1,658,031 parameters" : model_path.c_str());
  if (!temp_dir.empty()) std::filesystem::remove_all(temp_dir);
  return 0;
}

}  // namespace mojo::app
