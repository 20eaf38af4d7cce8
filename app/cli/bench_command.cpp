// `mojo bench`: the speed figures of the method on this machine: the projection fit (ms per
// frame per sample), full K-sample 45-frame predictions with and without recursive projection,
// the Studio's first partial future, sampling only, and one training step at batch 64, each
// beside the Python reference's (scripts/python_reference.py, python3-torch) where it can be
// measured here. Medians of --repeats runs. With --model a trained marker model is timed;
// otherwise a freshly initialised MOJO CVAE of the paper's size (the speed does not depend on
// the weights).
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <random>

#include "app/cli/command_line.h"
#include "app/cli/commands.h"
#include "engine/body/body_model_file.h"
#include "engine/body/smpl_skeleton.h"
#include "engine/fit/marker_fit.h"
#include "engine/io/file_io.h"
#include "engine/motion/canonical_frame.h"
#include "engine/motion/motion_dataset.h"
#include "engine/util/assets.h"
#include "model/decoder_kernel.h"
#include "model/predictor.h"
#include "model/speed_probe.h"
#include "model/training.h"

#ifndef MOJO_SOURCE_DIR
#define MOJO_SOURCE_DIR "."
#endif

namespace mojo::app {
namespace {

const CommandFailure fail{"bench"};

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

// The Python reference's "name: milliseconds" lines (scripts/python_reference.py), or the
// reason it could not be measured.
engine::Expected<std::map<std::string, double>> pythonReference(const std::string& python,
                                                                int repeats) {
  const std::string script = std::string(MOJO_SOURCE_DIR) + "/scripts/python_reference.py";
  if (!std::filesystem::exists(python)) return engine::Error(python + " not found");
  if (!std::filesystem::exists(script)) return engine::Error(script + " not found");
  const std::string cmd = "'" + python + "' '" + script + "' " + std::to_string(repeats) + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return engine::Error("cannot run " + python);
  std::map<std::string, double> out;
  std::string text;
  char line[512];
  while (std::fgets(line, sizeof line, pipe)) {
    text += line;
    char name[128];
    double ms = 0;
    if (std::sscanf(line, "%127[a-z0-9_]: %lf", name, &ms) == 2) out[name] = ms;
  }
  const int status = pclose(pipe);
  if (status != 0 || out.empty()) {
    const auto cut = text.find_last_of('\n', text.size() >= 2 ? text.size() - 2 : 0);
    std::string last = cut == std::string::npos ? text : text.substr(cut + 1);
    while (!last.empty() && last.back() == '\n') last.pop_back();
    if (last.empty())
      last = "it exited with status " +
             std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : status) +
             " and printed nothing";
    return engine::Error("the Python reference failed (is python3-torch installed?): " + last);
  }
  return out;
}

// "12.3 ms" beside the reference's "(reference 45.6 ms, 3.7x)" when it has the figure.
std::string beside(double ours_ms, const std::map<std::string, double>& ref,
                   const std::string& name) {
  char b[160];
  const auto it = ref.find(name);
  if (it == ref.end()) {
    std::snprintf(b, sizeof b, "%.1f ms", ours_ms);
  } else {
    std::snprintf(b, sizeof b, "%.1f ms (Python reference %.1f ms: %.1fx)", ours_ms, it->second,
                  it->second / ours_ms);
  }
  return b;
}

// What is timed (the command line's numbers): `mojo predict`'s defaults.
struct BenchOptions {
  int samples = model::PredictOptions().samples;  // K
  int threads = model::PredictOptions().threads;  // fitting threads (0 = all cores)
  int repeats = 3;                                // runs per figure
};

const engine::OptionTable<BenchOptions>& benchOptionTable() {
  static const engine::OptionTable<BenchOptions> table = [] {
    engine::OptionTable<BenchOptions> t;
    t.integer("samples", &BenchOptions::samples, 1, 1000, "K", "samples per prediction");
    t.integer("threads", &BenchOptions::threads, 0, 1024, "N", "fitting threads (0 = all cores)");
    t.integer("repeats", &BenchOptions::repeats, 1, 100, "N",
              "runs per figure (the median is printed)");
    return t;
  }();
  return table;
}

CommandLine benchCommandLine() {
  return CommandLine(
      "mojo bench [options]",
      "Times the projection fit, full predictions with and without recursive projection,\n"
      "sampling only, and a training step; prints medians (seconds, milliseconds).",
      joinSpecs(
          {{{"model", "MODEL.pt", "a trained CMU-41 marker model (default: a fresh MOJO CVAE)", ""},
            {"body", "BODY.npz", "the body model (its CMU-41 layout beside it)",
             engine::defaultBodyPath()}},
           optionSpecs(benchOptionTable()),
           {{"reference", "PYTHON",
             "the Python with python3-torch that runs scripts/python_reference.py ('none': skip)",
             "/usr/bin/python3"}}}));
}

engine::Expected<BenchOptions> readBenchOptions(const CommandLine& cl) {
  BenchOptions o;
  MOJO_RETURN_IF_ERROR(applyOptions(cl, benchOptionTable(), &o));
  MOJO_RETURN_IF_ERROR(benchOptionTable().checkRanges(o));
  return o;
}

// The body, its CMU-41 layout and the history every figure is timed on. The Predictor points
// at `body`: a BenchInputs stays where it was made.
struct BenchInputs {
  BenchInputs() = default;
  BenchInputs(const BenchInputs&) = delete;
  BenchInputs& operator=(const BenchInputs&) = delete;

  std::string body_path, hash;  // hash: FNV-1a of the body file's bytes
  std::optional<engine::BodyModel> body;
  engine::MarkerLayout layout;
  std::vector<float> history;                        // [15, M, 3] canonical frame, metres
  std::vector<std::vector<Eigen::Vector3d>> frames;  // [15][M] the same markers, body frame
};

// The body walking in place (a slow turn and arm swing) for 15 frames: its markers in the body
// frame (`frames`) and in the canonical frame, Z up (`history`).
void walkInPlace(BenchInputs& in) {
  const Eigen::Matrix3d to_canonical =
      Eigen::Matrix3d((Eigen::Matrix3d() << 1, 0, 0, 0, 0, -1, 0, 1, 0).finished());
  for (int f = 0; f < 15; ++f) {
    engine::BodyPose p = in.body->restPose();
    p.axis_angles[1] = 0.02 * f;
    p.axis_angles[3 * 1] = 0.3 * std::sin(0.4 * f), p.axis_angles[3 * 2] = -0.3 * std::sin(0.4 * f);
    p.axis_angles[3 * 16 + 2] = -1.2, p.axis_angles[3 * 17 + 2] = 1.2;
    auto out = in.body->evaluateSubset(p, in.layout.vertex_ids);
    in.frames.push_back(out->vertices);
    for (const auto& v : out->vertices) {
      const Eigen::Vector3d c = to_canonical * v;
      in.history.insert(in.history.end(), {float(c.x()), float(c.y()), float(c.z())});
    }
  }
}

int loadBenchInputs(const CommandLine& cl, BenchInputs& in) {
  in.body_path = cl.get("body");
  auto body = engine::loadBodyModel(in.body_path);
  if (!body.ok()) return fail(body.error().message(), 1);
  in.body.emplace(std::move(*body));
  auto layout = engine::loadMarkerLayout(engine::markerLayoutPath(in.body_path, "CMU41"));
  if (!layout.ok()) return fail(layout.error().message(), 1);
  in.layout = std::move(*layout);
  in.hash = engine::fnv1a64Hex(*engine::readFile(in.body_path));
  walkInPlace(in);
  return 0;
}

// A tiny training set: 64 windows of 60 frames repeating the history (CMU-41: 123 values a
// frame), zero joints, poses and translations, identity canonical frames.
engine::MotionDataset benchDataset(const BenchInputs& in) {
  const engine::BodyModel& body = *in.body;
  engine::MotionDataset d;
  d.body_model = in.body_path, d.body_model_hash = in.hash;
  d.num_joints = body.numJoints(), d.num_shapes = body.numShapes();
  d.layouts = {{in.layout.name, in.layout.names}};
  for (int j = 0; j < engine::kBodyJoints; ++j)
    d.joint_names.push_back(body.arrays().joint_names[j]);
  d.clips.resize(1);
  d.clips[0].path = "bench", d.clips[0].split = "train";
  const int N = 64, T = 60;
  d.markers.resize(1);
  for (int w = 0; w < N; ++w) {
    for (int t = 0; t < T; ++t) {
      const float* h = in.history.data() + (t % 15) * 123;
      d.markers[0].insert(d.markers[0].end(), h, h + 123);
      d.joints.insert(d.joints.end(), engine::kBodyJointValues, 0.f);
      d.trans.insert(d.trans.end(), 3, 0.f);
      d.poses.insert(d.poses.end(), 3 * body.numJoints(), 0.f);
    }
    d.canonical_rotation.insert(d.canonical_rotation.end(), {1, 0, 0, 0, 1, 0, 0, 0, 1});
    d.canonical_origin.insert(d.canonical_origin.end(), {0, 0, 0});
    d.betas.insert(d.betas.end(), body.numShapes(), 0.f);
    d.window_clip.push_back(0), d.window_start.push_back(0), d.window_split.push_back(0);
    d.window_source_frames.insert(d.window_source_frames.end(), {0, 0});
    d.window_mirrored.push_back(0), d.window_max_jump.push_back(0), d.window_max_accel.push_back(0);
  }
  return d;
}

// The model timed: --model, or a fresh MOJO CVAE trained for one step on benchDataset in a
// temporary folder, which `cleanup` removes when the last copy of it goes.
struct BenchModel {
  std::string path;
  std::shared_ptr<void> cleanup;
};

int freshModel(const BenchInputs& in, BenchModel* m) {
  const std::string temp_dir = std::filesystem::temp_directory_path() /
                               ("mojo_bench_" + std::to_string(std::random_device{}()));
  std::filesystem::create_directories(temp_dir);
  m->cleanup = std::shared_ptr<void>(nullptr, [temp_dir](void*) {
    std::error_code ec;
    std::filesystem::remove_all(temp_dir, ec);
  });
  if (auto st = engine::writeMotionDataset(benchDataset(in), temp_dir + "/bench.npz"); !st.ok())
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
  m->path = c.out + "/model.pt";
  return 0;
}

// Projection fit of one frame, warm-started from the previous frame's fit.
int timeProjectionFit(const BenchInputs& in, int R) {
  const auto& frames = in.frames;
  std::vector<engine::BodyPose> inits(frames.size());
  engine::BodyPose p = in.body->restPose();
  for (std::size_t f = 0; f < frames.size(); ++f) {
    auto fit = engine::fitMarkers(*in.body, in.layout, frames[f], p);
    if (!fit.ok()) return fail(fit.error().message(), 1);
    inits[f] = p;
    p = fit->pose;
  }
  const double s = medianSeconds(R, [&] {
    for (std::size_t f = 1; f < frames.size(); ++f) {
      if (!engine::fitMarkers(*in.body, in.layout, frames[f], inits[f]).ok()) return false;
    }
    return true;
  });
  std::printf("projection fit, warm start from the previous frame: %.3f ms per frame per sample\n",
              1e3 * s / (frames.size() - 1));
  return 0;
}

// Seconds of one whole prediction (median), -1 when it failed; `fit_s`: its fitting seconds.
double timePrediction(const model::Predictor& predictor, const std::vector<float>& history,
                      const model::PredictOptions& po, int R, double* fit_s) {
  return medianSeconds(R, [&] {
    auto r = predictor.predict(history, po);
    if (r.ok() && fit_s) *fit_s = (*r)->seconds_fitting;
    return r.ok();
  });
}

// K futures with projection off, on without contacts and on with the options' contacts (the
// default: on), then the Studio's defaults (K = 10 with projection, a partial result every 5
// frames) when K differs; `studio` is set to those.
int timePredictions(const model::Predictor& predictor, const std::vector<float>& history,
                    model::PredictOptions o, int R, model::PredictOptions* studio) {
  const bool contacts = o.contacts;
  for (int mode = 0; mode < (contacts ? 3 : 2); ++mode) {
    o.projection = mode > 0, o.contacts = mode == 2;
    double fit_s = 0;
    const double s = timePrediction(predictor, history, o, R, &fit_s);
    if (s < 0) return fail("prediction failed", 1);
    const char* what[] = {"off", "on ", "on , contacts"};
    std::printf(
        "prediction K = %d x 45 frames, projection %s: %.3f s%s\n", o.samples, what[mode], s,
        mode > 0 ? (" (fitting " + std::to_string(fit_s).substr(0, 5) + " s)").c_str() : "");
  }
  *studio = o;
  studio->samples =
      std::min(10, predictor.info().dlow_bands > 0 ? predictor.info().dlow_samples : 10);
  studio->projection = true;
  if (o.samples != studio->samples) {
    const double s = timePrediction(predictor, history, *studio, R, nullptr);
    if (s < 0) return fail("prediction failed", 1);
    std::printf("prediction K = %d x 45 frames, projection on : %.3f s\n", studio->samples, s);
  }
  return 0;
}

// Seconds until the first partial result of the Studio's prediction (median of R).
int timeFirstPartial(const model::Predictor& predictor, const std::vector<float>& history,
                     const model::PredictOptions& studio, int R) {
  std::vector<double> first;
  for (int r = 0; r < R; ++r) {
    const auto a = std::chrono::steady_clock::now();
    double t = -1;
    auto res = predictor.predict(
        history, studio, nullptr, nullptr, [&](std::shared_ptr<const model::PredictionResult>) {
          if (t < 0)
            t = std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
        });
    if (!res.ok() || t < 0) return fail("prediction failed or gave no partial result", 1);
    first.push_back(t);
  }
  std::sort(first.begin(), first.end());
  std::printf(
      "first partial future (the Studio's: K = %d, projection on, %d of 45 frames): %.3f s\n",
      studio.samples, studio.partial_every, first[first.size() / 2]);
  return 0;
}

// The Python reference's figures, or none (with the reason printed) when it cannot run.
std::map<std::string, double> referenceFigures(const CommandLine& cl, int R) {
  if (cl.get("reference") == "none") return {};
  auto r = pythonReference(cl.get("reference"), std::max(3, R));
  if (r.ok()) return *r;
  std::printf("(no Python reference: %s)\n", r.error().message().c_str());
  return {};
}

// Sampling only (no projection) with the decoder kernel, and one training step at batch 64,
// each beside the reference's figure.
void timeSamplingAndTraining(const std::string& model_path, const std::vector<float>& history,
                             int samples, int R, const std::map<std::string, double>& ref) {
  auto sampler = model::Sampler::load(model_path);
  if (sampler.ok()) {
    model::SampleOptions so;
    so.samples = std::min(
        samples, (*sampler)->info().dlow_bands > 0 ? (*sampler)->info().dlow_samples : samples);
    const double s = medianSeconds(R, [&] { return (*sampler)->sample(history, so).ok(); });
    std::printf("sampling only, K = %d (decoder kernel: %s): %s\n", so.samples,
                model::DecoderKernel::instructionSet(),
                so.samples == 50 ? beside(1e3 * s, ref, "sampling_k50_ms").c_str()
                                 : beside(1e3 * s, {}, "").c_str());
  }
  std::printf(
      "training: one Adam step of MOJO (CMU-41, batch 64, 1 thread): %s\n",
      beside(1e3 * model::medianTrainStepSeconds(64, std::max(1, R)), ref, "train_step_b64_ms")
          .c_str());
}

}  // namespace

int runBenchCommand(const std::vector<std::string>& args) {
  CommandLine cl = benchCommandLine();
  if (auto st = cl.parse(args); !st.ok()) return fail(st.error().message(), 2);
  if (cl.helpRequested()) return std::printf("%s", cl.helpText().c_str()), 0;
  auto opt = readBenchOptions(cl);
  if (!opt.ok()) return fail(opt.error().message(), 2);
  BenchInputs in;
  if (int rc = loadBenchInputs(cl, in)) return rc;
  BenchModel bench_model{cl.get("model"), nullptr};
  if (bench_model.path.empty()) {
    if (int rc = freshModel(in, &bench_model)) return rc;
  }
  auto predictor = model::Predictor::load(bench_model.path, *in.body, in.hash, in.layout);
  if (!predictor.ok()) return fail(predictor.error().message(), 1);
  const int R = opt->repeats;
  if (int rc = timeProjectionFit(in, R)) return rc;
  model::PredictOptions o;
  o.samples = opt->samples;
  o.threads = opt->threads;
  if (auto st = o.validate((*predictor)->info()); !st.ok()) return fail(st.error().message(), 2);
  model::PredictOptions studio;
  if (int rc = timePredictions(**predictor, in.history, o, R, &studio)) return rc;
  if (int rc = timeFirstPartial(**predictor, in.history, studio, R)) return rc;
  const std::map<std::string, double> ref = referenceFigures(cl, R);
  timeSamplingAndTraining(bench_model.path, in.history, o.samples, R, ref);
  std::printf(
      "(threads for fitting: %s; body %s; model %s)\n",
      opt->threads == 0 ? "all cores" : std::to_string(opt->threads).c_str(), in.body_path.c_str(),
      cl.get("model").empty() ? "fresh MOJO CVAE, 1,658,031 parameters" : bench_model.path.c_str());
  return 0;
}

}  // namespace mojo::app
