// One run of an evaluation (model/evaluation.h): predict every window, accumulate its metrics,
// and turn the sums into means. Each step of a window is its own method of RunEvaluator.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>

#include "engine/body/smpl_skeleton.h"
#include "engine/metrics/baselines.h"
#include "engine/metrics/body_deformation.h"
#include "engine/metrics/motion_category.h"
#include "engine/metrics/motion_metrics.h"
#include "engine/metrics/motion_realism.h"
#include "engine/metrics/prediction_metrics.h"
#include "engine/motion/representation.h"
#include "engine/util/assets.h"
#include "model/evaluation.h"
#include "model/evaluation_impl.h"
#include "model/predictor.h"

namespace mojo::model {
namespace {

using namespace eval_detail;  // NOLINT: the evaluation's own helpers

// The futures of one window: K samples of F frames of the run's points, and what else the
// prediction gave (fitted joints and bodies).
struct WindowFutures {
  std::vector<float> points;      // [K * F * D] the run's output (markers or joints)
  const float* joints = nullptr;  // [K * F * 66] joints to measure bone deformation on
  int samples = 0;
  std::shared_ptr<const PredictionResult> result;  // null for a baseline
};

class RunEvaluator {
 public:
  RunEvaluator(Evaluation::Impl& e, std::size_t ri, unsigned long seed)
      : e_(e), run_(e.o.runs[ri]), info_(e.infos[ri]), seed_(seed) {}

  engine::Status setUp();
  engine::Expected<EvalRunResult> evaluateAll(const std::function<void(int, int)>& progress);

 private:
  engine::Expected<WindowFutures> predict(int w) const;
  void addErrors(std::size_t i, const float* pred, int K, const float* gt);
  void addTravelAndZeroVelocity(std::size_t i, const float* pred, int K, const float* gt);
  void addMarkerStats(int w, const WindowFutures& f);
  void addPenetration(const PredictionResult& r);
  void finishTravel(EvalRunResult* out) const;
  void finishCategories(EvalRunResult* out) const;

  Evaluation::Impl& e_;
  const EvalRun& run_;
  const ModelInfo& info_;
  unsigned long seed_ = 0;  // the sampling seed
  bool joints_model_ = false;
  int M_ = 0, D_ = 0, Dm_ = 0;  // the run's points, values a frame, measured values a frame
  const std::vector<float>* input_ = nullptr;     // the dataset's windows in the run's points
  const std::vector<float>* measured_ = nullptr;  // ... in the measured points
  std::optional<engine::MarkerLayout> layout_;
  std::optional<std::array<std::array<int, 4>, 3>> groups_;
  int lhee_ = -1, rhee_ = -1;
  std::unique_ptr<Predictor> predictor_;
  PredictOptions po_;
  std::vector<std::vector<int>> mm_;  // multimodal groups (indices into e_.ws)
  std::map<std::string, double> sum_;
  double apd_windows_ = 0;
  std::vector<EvalWindowTravel> travel_;
  std::map<std::string, CategorySums> categories_;
  PenetrationSums penetration_;
  bool has_bdf_ = false;
};

engine::Status RunEvaluator::setUp() {
  joints_model_ = engine::Representation::named(info_.representation).jointsOnly();
  const auto& d = e_.d;
  if (!joints_model_) {
    const int li = d.layoutIndex(info_.layout);
    auto layout = engine::loadMarkerLayout(engine::markerLayoutPath(e_.body_path, info_.layout));
    if (!layout.ok()) return layout.error();
    layout_.emplace(std::move(*layout));
    if (auto g = engine::deformationGroups(layout_->names); g.ok()) groups_ = *g;
    lhee_ = layout_->find("LHEE"), rhee_ = layout_->find("RHEE");
    input_ = &d.markers[li];
  } else {
    input_ = &d.joints;
  }
  M_ = info_.dims / 3, D_ = info_.dims;
  measured_ = e_.o.measure_joints ? &d.joints : input_;
  Dm_ = e_.o.measure_joints ? engine::kBodyJointValues : D_;
  if (!run_.isBaseline()) {
    auto loaded =
        Predictor::load(run_.model, *e_.body, e_.hash, layout_ ? *layout_ : engine::MarkerLayout{});
    if (!loaded.ok()) return loaded.error();
    predictor_ = std::move(*loaded);
    po_.samples = e_.o.samples, po_.seed = seed_, po_.threads = e_.o.threads;
    po_.projection = run_.projection;
    po_.contacts = run_.contacts;
    po_.normalize_size = run_.normalize_size;
    if (!run_.normalize_size && info_.size_trained_normalized)
      std::fprintf(stderr,
                   "mojo eval: warning: run '%s': %s was trained on bodies of one size (%.3f m) "
                   "and runs here without normalisation\n",
                   run_.name.c_str(), run_.model.c_str(), info_.size_reference);
    // Joints of marker models are the fitted bodies' (fitted without feeding back when off).
    po_.fit_unprojected = e_.o.measure_joints && !joints_model_ && !po_.projection;
    po_.dlow = run_.dlow, po_.bands = run_.bands;
    if (e_.prior && run_.prior) {
      po_.fit.pose_prior = &*e_.prior;
      po_.fit.learned_prior_weight = run_.prior_weight;
    }
  }
  // Multimodal ground truth from the last observed frames.
  const int T = d.windowFrames(), P = d.past_frames;
  std::vector<float> last;
  for (int w : e_.ws) {
    const float* v = measured_->data() + (static_cast<std::size_t>(w) * T + P - 1) * Dm_;
    last.insert(last.end(), v, v + Dm_);
  }
  mm_ = engine::multimodalGroups(last, static_cast<int>(e_.ws.size()), Dm_, 0.5);
  return engine::Status::Ok();
}

engine::Expected<WindowFutures> RunEvaluator::predict(int w) const {
  const auto& d = e_.d;
  const int T = d.windowFrames(), P = d.past_frames, F = d.future_frames;
  const float* v = input_->data() + static_cast<std::size_t>(w) * T * D_;
  const std::vector<float> history(v, v + P * D_);
  WindowFutures f;
  if (run_.isBaseline()) {
    MOJO_ASSIGN_OR_RETURN(auto b, engine::predictBaseline(run_.baseline, history, P, D_, F, d.fps));
    f.points = std::move(b.futures);
    f.samples = b.samples;
    if (e_.o.measure_joints) f.joints = f.points.data();
    return f;
  }
  MOJO_ASSIGN_OR_RETURN(f.result, predictor_->predict(history, po_));
  f.points = f.result->marker_positions;
  f.samples = e_.o.samples;
  // A joints model's output, or the fitted bodies' joints.
  f.joints = joints_model_
                 ? f.points.data()
                 : (f.result->joint_positions.empty() ? nullptr : f.result->joint_positions.data());
  return f;
}

// Diversity, ADE, FDE, their multimodal variants, FSE, APD against the multimodal truth and the
// per-category errors and motion.
void RunEvaluator::addErrors(std::size_t i, const float* pred, int K, const float* gt) {
  const auto& d = e_.d;
  const int T = d.windowFrames(), P = d.past_frames, F = d.future_frames;
  auto m = engine::sampleSetMetrics(pred, gt, K, F, Dm_);
  sum_["diversity"] += m.diversity, sum_["ade"] += m.ade, sum_["fde"] += m.fde;
  std::vector<const float*> futures;
  for (int j : mm_[i])
    futures.push_back(measured_->data() + (static_cast<std::size_t>(e_.ws[j]) * T + P) * Dm_);
  double mmade = 0, mmfde = 0;
  engine::multimodalErrors(pred, K, F, Dm_, futures, &mmade, &mmfde);
  sum_["mmade"] += mmade, sum_["mmfde"] += mmfde;
  sum_["fse"] += engine::frequencySpectraEntropy(pred, K, gt, F, Dm_);
  if (futures.size() >= 2) {
    const double truth = engine::averagePairwiseDistance(futures, F, Dm_);
    sum_["apd_truth"] += truth, sum_["apde"] += std::abs(m.diversity - truth);
    apd_windows_ += 1;
  }
  CategorySums& c = categories_[engine::motionCategory(d.clips[d.window_clip[e_.ws[i]]].path)];
  ++c.windows, c.ade += m.ade, c.fde += m.fde;
  addCurve(&c.motion, engine::meanMotionPerFrame(pred, K, F, Dm_));
  addCurve(&c.motion_truth, engine::meanMotionPerFrame(gt, 1, F, Dm_));
}

// Errors of zero velocity (the last observed frame held) and the travel of the futures.
void RunEvaluator::addTravelAndZeroVelocity(std::size_t i, const float* pred, int K,
                                            const float* gt) {
  const auto& d = e_.d;
  const int F = d.future_frames;
  const float* last_obs = gt - Dm_;
  std::vector<float> held(static_cast<std::size_t>(F) * Dm_);
  for (int t = 0; t < F; ++t) std::copy(last_obs, last_obs + Dm_, held.begin() + t * Dm_);
  auto z = engine::sampleSetMetrics(held.data(), gt, 1, F, Dm_);
  sum_["zero_velocity_ade"] += z.ade, sum_["zero_velocity_fde"] += z.fde;
  const auto tr = engine::futureTravel(last_obs, gt, pred, K, F, Dm_);
  const std::string& clip = d.clips[d.window_clip[e_.ws[i]]].path;
  travel_.push_back(
      {e_.ws[i], clip, engine::motionCategory(clip), tr.recorded, tr.median, tr.p25, tr.p75});
  CategorySums& c = categories_[travel_.back().category];
  c.recorded += tr.recorded, c.median += tr.median;
}

// Deformation and skating of the run's own points (markers), bone deformation of its joints.
void RunEvaluator::addMarkerStats(int w, const WindowFutures& f) {
  const auto& d = e_.d;
  const int T = d.windowFrames(), P = d.past_frames, F = d.future_frames, K = f.samples;
  const float* v = input_->data() + static_cast<std::size_t>(w) * T * D_;
  const Frames gt_frames = framesOf(v + (P - 1) * D_, F + 1, M_);  // last observed + future
  const bool deformation = !joints_model_ && groups_;
  for (int k = 0; k < K; ++k) {
    auto frames = framesOf(f.points.data() + static_cast<std::size_t>(k) * F * D_, F, M_);
    if (deformation) {
      auto b = engine::bodyDeformation(frames, *groups_);
      sum_["def_head"] += b.head / K, sum_["def_upper"] += b.upper_torso / K,
          sum_["def_lower"] += b.lower_torso / K;
    }
    if (lhee_ >= 0 && rhee_ >= 0) {
      frames.insert(frames.begin(), gt_frames[0]);
      sum_["skating"] += engine::footSkatingRatio(frames, lhee_, rhee_) / K;
    }
    if (f.joints) {
      has_bdf_ = true;
      sum_["bdf"] += engine::boneDeformation(framesOf(
                         f.joints + static_cast<std::size_t>(k) * F * engine::kBodyJointValues, F,
                         engine::kBodyJoints)) /
                     K;
    }
  }
}

// Self- and ground penetration of the fitted bodies (canonical frame: the floor at y = 0).
void RunEvaluator::addPenetration(const PredictionResult& r) {
  if (!e_.probe || !r.hasBodies() || r.body_joints != e_.body->numJoints()) return;
  const int F = r.frames, J = r.body_joints, stride = e_.o.penetration_frame_stride;
  for (int k = 0; k < r.samples; ++k) {
    for (int t = stride - 1; t < F; t += stride) {
      const std::size_t f = static_cast<std::size_t>(k) * F + t;
      auto out = e_.body->evaluateSubset(
          poseOf(r.poses.data() + f * 3 * J, J, r.translations.data() + f * 3, r.betas),
          e_.probe->vertexIds());
      if (out.ok())
        penetration_.add(e_.probe->measure(out->vertices, 0.0), e_.penetration.ground_depth);
    }
  }
}

engine::Expected<EvalRunResult> RunEvaluator::evaluateAll(
    const std::function<void(int, int)>& progress) {
  const auto& d = e_.d;
  const int T = d.windowFrames(), P = d.past_frames;
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < e_.ws.size(); ++i) {
    auto f = predict(e_.ws[i]);
    if (!f.ok()) return f.error().withContext(run_.name + ", window " + std::to_string(e_.ws[i]));
    const float* pred = e_.o.measure_joints ? f->joints : f->points.data();
    const float* gt = measured_->data() + (static_cast<std::size_t>(e_.ws[i]) * T + P) * Dm_;
    addErrors(i, pred, f->samples, gt);
    addTravelAndZeroVelocity(i, pred, f->samples, gt);
    addMarkerStats(e_.ws[i], *f);
    if (f->result) addPenetration(*f->result);
    if (progress) progress(static_cast<int>(i) + 1, static_cast<int>(e_.ws.size()));
  }
  EvalRunResult out;
  out.run = run_, out.info = info_;
  out.projection = predictor_ && po_.projection, out.dlow = predictor_ && po_.dlow;
  out.contacts = predictor_ && po_.contacts && (po_.projection || po_.fit_unprojected);
  out.normalize_size = predictor_ && po_.normalize_size && info_.size_reference > 0;
  out.bands = po_.bands;
  const double n = static_cast<double>(e_.ws.size());
  out.seconds_per_window =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / n;
  for (const auto& [k, v] : sum_) out.metrics[k] = v / n;
  if (apd_windows_ > 0) {
    out.metrics["apd_truth"] = sum_["apd_truth"] / apd_windows_;
    out.metrics["apde"] = sum_["apde"] / apd_windows_;
  }
  out.metrics["apd_windows"] = apd_windows_;
  out.metrics["ade_vs_zero_velocity"] = sum_["ade"] / std::max(1e-12, sum_["zero_velocity_ade"]);
  out.metrics["fde_vs_zero_velocity"] = sum_["fde"] / std::max(1e-12, sum_["zero_velocity_fde"]);
  penetration_.into(&out.metrics);
  out.has_deformation = !joints_model_ && groups_.has_value();
  out.has_skating = lhee_ >= 0 && rhee_ >= 0;
  out.has_bdf = has_bdf_;
  out.has_penetration = penetration_.frames > 0;
  finishTravel(&out);
  finishCategories(&out);
  return out;
}

// Pearson's correlation of y with x over the windows `travel` selects (0 with fewer than 3 or
// without variation in either).
double travelCorrelation(const std::vector<EvalWindowTravel>& travel,
                         const std::function<bool(const EvalWindowTravel&)>& keep,
                         const std::function<double(const EvalWindowTravel&)>& x,
                         const std::function<double(const EvalWindowTravel&)>& y) {
  double n = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  for (const auto& t : travel) {
    if (!keep(t)) continue;
    const double a = x(t), b = y(t);
    n += 1, sx += a, sy += b, sxx += a * a, syy += b * b, sxy += a * b;
  }
  if (n < 3) return 0;
  const double cov = sxy / n - sx * sy / (n * n), va = sxx / n - sx * sx / (n * n),
               vb = syy / n - sy * sy / (n * n);
  return va > 1e-12 && vb > 1e-12 ? cov / std::sqrt(va * vb) : 0.0;
}

double recordedTravel(const EvalWindowTravel& t) { return t.recorded; }
double medianTravel(const EvalWindowTravel& t) { return t.median; }
double travelSpread(const EvalWindowTravel& t) { return t.p75 - t.p25; }

// Travel over the future (3 s): all windows, and the moving ones (recorded >= 1 m).
void RunEvaluator::finishTravel(EvalRunResult* out) const {
  const double n = static_cast<double>(travel_.size());
  double rec = 0, med = 0, spread = 0, mrec = 0, mmed = 0;
  int moving = 0;
  for (const auto& t : travel_) {
    const double a = t.recorded, b = t.median;
    rec += a, med += b, spread += travelSpread(t);
    if (a >= 1.0) ++moving, mrec += a, mmed += b;
  }
  auto all = [](const EvalWindowTravel&) { return true; };
  auto& m = out->metrics;
  m["travel_recorded"] = rec / n;
  m["travel_median"] = med / n;
  m["travel_spread"] = spread / n;
  m["travel_correlation"] = travelCorrelation(travel_, all, recordedTravel, medianTravel);
  m["travel_spread_correlation"] = travelCorrelation(travel_, all, recordedTravel, travelSpread);
  m["moving_windows"] = moving;
  if (moving > 0) {
    m["moving_travel_recorded"] = mrec / moving;
    m["moving_travel_median"] = mmed / moving;
    m["moving_travel_ratio"] = mmed / mrec;
  }
  out->travel = travel_;
}

// Per category: means, and CMD against the category's ground truth; the run's CMD is the
// categories' weighted by their share of the windows (BeLFusion).
void RunEvaluator::finishCategories(EvalRunResult* out) const {
  double cmd = 0;
  const double n = static_cast<double>(e_.ws.size());
  for (const auto& [name, c] : categories_) {
    EvalCategory r;
    r.windows = c.windows;
    const double w = c.windows;
    r.ade = c.ade / w, r.fde = c.fde / w;
    r.travel_recorded = c.recorded / w, r.travel_median = c.median / w;
    auto in_category = [&](const EvalWindowTravel& t) { return t.category == name; };
    for (const auto& t : travel_) r.travel_spread += in_category(t) ? travelSpread(t) / w : 0.0;
    r.travel_correlation = travelCorrelation(travel_, in_category, recordedTravel, medianTravel);
    std::vector<double> motion = c.motion, truth = c.motion_truth;
    for (double& x : motion) x /= w;
    for (double& x : truth) x /= w;
    r.motion = engine::meanOf(motion), r.motion_truth = engine::meanOf(truth);
    r.cmd = engine::cumulativeMotionDistance(motion, r.motion_truth);
    cmd += r.cmd * w / n;
    out->categories[name] = r;
  }
  out->metrics["cmd"] = cmd;
}

}  // namespace

engine::Expected<EvalRunResult> Evaluation::evaluate(std::size_t run,
                                                     const std::function<void(int, int)>& progress,
                                                     unsigned long seed_offset) {
  if (run >= impl_->o.runs.size()) return engine::Error("evaluate: no run " + std::to_string(run));
  if (auto st = impl_->checkRun(run); !st.ok()) return st.error();
  if (auto st = impl_->loadBody(); !st.ok()) return st.error();
  RunEvaluator r(*impl_, run, impl_->o.seed + seed_offset);
  if (auto st = r.setUp(); !st.ok()) return st.error();
  auto out = r.evaluateAll(progress);
  if (out.ok() && !impl_->gt_markers && out->has_deformation) {
    const ModelInfo& info = impl_->infos[run];
    auto layout = engine::loadMarkerLayout(engine::markerLayoutPath(impl_->body_path, info.layout));
    if (layout.ok())
      impl_->measureGroundTruthMarkers(impl_->d.markers[impl_->d.layoutIndex(info.layout)],
                                       info.dims / 3, *layout);
  }
  return out;
}

}  // namespace mojo::model
