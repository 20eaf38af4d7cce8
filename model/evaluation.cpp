#include "model/evaluation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <set>

#include "engine/body/body_model_file.h"
#include "engine/body/marker_layout.h"
#include "engine/body/smpl_skeleton.h"
#include "engine/fit/pose_prior.h"
#include "engine/io/file_io.h"
#include "engine/metrics/baselines.h"
#include "engine/metrics/body_deformation.h"
#include "engine/metrics/body_penetration.h"
#include "engine/metrics/motion_category.h"
#include "engine/metrics/motion_metrics.h"
#include "engine/metrics/motion_realism.h"
#include "engine/metrics/prediction_metrics.h"
#include "engine/motion/representation.h"
#include "engine/util/assets.h"
#include "model/evaluation_impl.h"
#include "model/predictor.h"

namespace mojo::model {

using namespace eval_detail;  // NOLINT: this file's own helpers

engine::Status EvalOptions::validate() const {
  if (samples < 1 || samples > 1000 || threads < 0 || windows < 0)
    return engine::Error("samples 1-1000, threads >= 0, windows >= 0 expected");
  if (penetration_frame_stride < 1) return engine::Error("penetration_frame_stride must be >= 1");
  if (seeds < 1 || seeds > 100) return engine::Error("seeds must be 1 to 100");
  if (dataset.empty() || runs.empty())
    return engine::Error("'dataset' and a non-empty 'runs' array are required");
  std::set<std::string> names;
  for (const auto& run : runs) {
    if (run.isBaseline()) {
      if (auto b =
              engine::predictBaseline(run.baseline, std::vector<float>(6 * 3, 0.f), 6, 3, 1, 15);
          !b.ok())
        return b.error();
    } else if (run.model.empty()) {
      return engine::Error("every run needs a \"model\" path (or a \"baseline\")");
    }
    if (run.bands < -1) return engine::Error(run.name + ": bands must be >= -1");
    if (!names.insert(run.name).second)
      return engine::Error("two runs are named \"" + run.name + "\"");
  }
  return engine::Status::Ok();
}

engine::Status Evaluation::Impl::loadInfos() {
  for (const auto& run : o.runs) {
    if (run.isBaseline()) {
      infos.emplace_back();
      continue;
    }
    auto probe_model = Sampler::load(run.model);
    if (!probe_model.ok()) return probe_model.error();
    infos.push_back((*probe_model)->info());
    if (first_layout.empty()) first_layout = infos.back().layout;
  }
  return engine::Status::Ok();
}

engine::Status Evaluation::Impl::loadDataset() {
  auto read = engine::readMotionDataset(o.dataset);
  if (!read.ok()) return read.error();
  d = std::move(*read);
  split = d.splitIndex(o.split);
  if (split >= 0)
    for (int w = 0; w < d.numWindows(); ++w)
      if (d.window_split[w] == split && !d.window_mirrored[w]) ws.push_back(w);
  if (o.windows > 0 && static_cast<int>(ws.size()) > o.windows) ws.resize(o.windows);
  // A baseline predicts the measured points themselves: the 22 joints, or a layout's markers
  // (its "layout", else the first model run's, else the dataset's first).
  for (std::size_t ri = 0; ri < o.runs.size(); ++ri) {
    if (!o.runs[ri].isBaseline()) continue;
    ModelInfo& info = infos[ri];
    info.kind = "baseline";
    info.fps = d.fps, info.past_frames = d.past_frames, info.future_frames = d.future_frames;
    if (o.measure_joints) {
      info.representation = "joints", info.dims = engine::kBodyJointValues;
      continue;
    }
    std::string layout = o.runs[ri].layout.empty() ? first_layout : o.runs[ri].layout;
    if (layout.empty()) layout = d.layouts.empty() ? "" : d.layouts[0].name;
    info.representation = info.layout = layout;
    const int li = d.layoutIndex(layout);
    info.dims = li < 0 ? 0 : 3 * static_cast<int>(d.layouts[li].markers.size());
  }
  return engine::Status::Ok();
}

// Every model run against the dataset: window lengths, frame rate and the layout's markers (a
// smaller layout would be read past its end).
engine::Status Evaluation::Impl::checkAgainstDataset() const {
  for (const ModelInfo& info : infos) {
    if (info.kind == "baseline") continue;
    const std::string& ds = o.dataset;
    if (info.past_frames != d.past_frames || info.future_frames != d.future_frames)
      return engine::Error(ds + ": windows of " + std::to_string(d.past_frames) + " + " +
                           std::to_string(d.future_frames) + " frames; " + info.path + " needs " +
                           std::to_string(info.past_frames) + " + " +
                           std::to_string(info.future_frames));
    if (std::abs(info.fps - d.fps) > 1e-6)
      return engine::Error(ds + ": " + std::to_string(d.fps) + " fps; " + info.path +
                           " was trained at " + std::to_string(info.fps));
    if (engine::Representation::named(info.representation).joints) continue;
    const int li = d.layoutIndex(info.layout);
    if (li >= 0 && 3 * static_cast<int>(d.layouts[li].markers.size()) != info.dims)
      return engine::Error(ds + ": its " + info.layout + " layout has " +
                           std::to_string(d.layouts[li].markers.size()) + " markers; " + info.path +
                           " reads " + std::to_string(info.dims / 3));
  }
  return engine::Status::Ok();
}

// What the config asks of a run that it cannot do (a usage error, before anything runs).
engine::Status Evaluation::Impl::checkRun(std::size_t ri) const {
  const EvalRun& run = o.runs[ri];
  const ModelInfo& info = infos[ri];
  if (run.isBaseline() && !o.measure_joints && d.layoutIndex(info.layout) < 0)
    return engine::Error("baseline run: the dataset has no '" + info.layout + "' markers");
  const bool joints_model = engine::Representation::named(info.representation).jointsOnly();
  if (!joints_model && info.representation != info.layout)
    return engine::Error(run.name + ": representation '" + info.representation +
                         "': mojo eval measures marker models and joints models");
  if (joints_model && !o.measure_joints)
    return engine::Error(run.name +
                         ": a joints model predicts no markers; measure it on joints (\"measure\": "
                         "\"joints\")");
  if (!joints_model && d.layoutIndex(info.layout) < 0)
    return engine::Error(run.name + ": the dataset has no " + info.layout + " markers");
  if (run.isBaseline()) return engine::Status::Ok();
  PredictOptions p;
  p.samples = o.samples, p.projection = run.projection, p.dlow = run.dlow, p.bands = run.bands;
  p.fit_unprojected = o.measure_joints && !joints_model && !p.projection;
  if (auto st = p.validate(info); !st.ok()) return st.error().withContext(run.name);
  return engine::Status::Ok();
}

// The dataset's body (its recorded hash among the shipped bodies), its prior, the penetration
// probe, and the ground truth's bone deformation and penetration.
engine::Status Evaluation::Impl::loadBody() {
  if (body_loaded) return engine::Status::Ok();
  auto found = engine::bodyFor("", d.body_model_hash);
  if (!found.ok()) return found.error().withContext(o.dataset);
  body_path = *found;
  auto loaded = engine::loadBodyModel(body_path);
  if (!loaded.ok()) return loaded.error();
  body.emplace(std::move(*loaded));
  auto bytes = engine::readFile(body_path);
  if (!bytes.ok()) return bytes.error();
  hash = engine::fnv1a64Hex(*bytes);
  if (auto p = engine::loadPosePrior(engine::posePriorPath(body_path)); p.ok())
    prior.emplace(std::move(*p));
  if (auto p = engine::PenetrationProbe::make(*body, penetration); p.ok())
    probe.emplace(std::move(*p));
  const int T = d.windowFrames(), P = d.past_frames, F = d.future_frames;
  double bdf = 0;
  for (int w : ws) {
    const float* j =
        d.joints.data() + (static_cast<std::size_t>(w) * T + P) * engine::kBodyJointValues;
    bdf += engine::boneDeformation(framesOf(j, F, engine::kBodyJoints));
  }
  gt["bdf"] = bdf / std::max<std::size_t>(1, ws.size());
  measureGroundTruthBodies();
  body_loaded = true;
  return engine::Status::Ok();
}

// Penetration of the dataset's fitted bodies over the same future frames as the runs'.
void Evaluation::Impl::measureGroundTruthBodies() {
  const int T = d.windowFrames(), P = d.past_frames, J = d.num_joints, S = d.num_shapes;
  if (!probe || J != body->numJoints() || d.poses.size() != std::size_t(d.numWindows()) * T * 3 * J)
    return;
  PenetrationSums sums;
  for (int w : ws) {
    const std::vector<double> betas(d.betas.begin() + std::size_t(w) * S,
                                    d.betas.begin() + std::size_t(w + 1) * S);
    const double floor_y = d.clips[d.window_clip[w]].ground;
    for (int t = P + o.penetration_frame_stride - 1; t < T; t += o.penetration_frame_stride) {
      const std::size_t f = std::size_t(w) * T + t;
      auto out = body->evaluateSubset(
          poseOf(d.poses.data() + f * 3 * J, J, d.trans.data() + f * 3, betas), probe->vertexIds());
      if (out.ok()) sums.add(probe->measure(out->vertices, floor_y), penetration.ground_depth);
    }
  }
  sums.into(&gt);
}

// The ground truth's marker deformation and foot skating on one layout's markers.
void Evaluation::Impl::measureGroundTruthMarkers(const std::vector<float>& markers, int M,
                                                 const engine::MarkerLayout& layout) {
  const int T = d.windowFrames(), P = d.past_frames, F = d.future_frames, D = 3 * M;
  auto groups = engine::deformationGroups(layout.names);
  const int lhee = layout.find("LHEE"), rhee = layout.find("RHEE");
  std::map<std::string, double> sum;
  for (int w : ws) {
    const float* v = markers.data() + static_cast<std::size_t>(w) * T * D;
    const Frames frames = framesOf(v + (P - 1) * D, F + 1, M);  // last observed + future
    if (groups.ok()) {
      auto g = engine::bodyDeformation(Frames(frames.begin() + 1, frames.end()), *groups);
      sum["def_head"] += g.head, sum["def_upper"] += g.upper_torso,
          sum["def_lower"] += g.lower_torso;
    }
    if (lhee >= 0 && rhee >= 0) sum["skating"] += engine::footSkatingRatio(frames, lhee, rhee);
  }
  if (!groups.ok()) return;  // as before: the ground truth's markers come with deformation
  for (const auto& [k, v] : sum) gt[k] = v / static_cast<double>(ws.size());
  gt_markers = true;
}

Evaluation::Evaluation() : impl_(std::make_unique<Impl>()) {}
Evaluation::~Evaluation() = default;
const EvalOptions& Evaluation::options() const { return impl_->o; }
const engine::MotionDataset& Evaluation::dataset() const { return impl_->d; }
const std::vector<int>& Evaluation::windows() const { return impl_->ws; }

engine::Expected<std::unique_ptr<Evaluation>> Evaluation::load(const EvalOptions& options) {
  if (auto st = options.validate(); !st.ok()) return st.error();
  std::unique_ptr<Evaluation> e(new Evaluation());
  e->impl_->o = options;
  if (auto st = e->impl_->loadInfos(); !st.ok()) return st.error();
  if (auto st = e->impl_->loadDataset(); !st.ok()) return st.error();
  if (auto st = e->impl_->checkAgainstDataset(); !st.ok()) return st.error();
  return e;
}

engine::Status Evaluation::checkRuns() const {
  if (impl_->split < 0) return engine::Error("the dataset has no split '" + impl_->o.split + "'");
  for (std::size_t ri = 0; ri < impl_->o.runs.size(); ++ri)
    if (auto st = impl_->checkRun(ri); !st.ok()) return st;
  return engine::Status::Ok();
}

EvalGroundTruth Evaluation::groundTruth() const {
  EvalGroundTruth g;
  g.metrics = impl_->gt;
  g.has_markers = impl_->gt_markers;
  return g;
}

}  // namespace mojo::model
