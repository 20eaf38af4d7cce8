#include "model/predictor.h"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>

#include "engine/body/smpl_skeleton.h"
#include "engine/fit/joint_fit.h"
#include "engine/fit/marker_shape_fit.h"
#include "engine/fit/rigid_alignment.h"
#include "engine/metrics/body_penetration.h"
#include "engine/motion/canonical_frame.h"
#include "engine/motion/representation.h"
#include "engine/util/point_frames.h"
#include "engine/util/thread_pool.h"
#include "model/checkpoint.h"
#include "model/loaded_model.h"

namespace mojo::model {

using engine::Error;

struct Predictor::Impl {
  LoadedModel model;
  const engine::BodyModel* body = nullptr;
  engine::MarkerLayout layout;
  // A joints model (representation "joints"): the projection fits the body to the 22 predicted
  // joints (identity correspondence to the body's joints 0..21) instead of markers.
  bool joints = false;
  std::vector<engine::JointCorrespondence> pairs;
  // The vertices the projection's contacts test (marker models; empty when the body lacks the
  // torso or hand joints). Every 8th vertex joins the floor test.
  std::optional<engine::PenetrationProbe> contact_probe;
};

namespace {

// One frame's projection: the fitted pose, the fitted body's points in the model's
// representation (markers, or the 22 joints), its 22 joints, and the RMSE to the targets.
struct FrameFit {
  engine::BodyPose pose;
  std::vector<Eigen::Vector3d> points, joints;  // model frame (Y up), metres
  double rmse = 0;
};

double rmseOf(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]).squaredNorm();
  return a.empty() ? 0.0 : std::sqrt(s / a.size());
}

}  // namespace

Predictor::Predictor() : impl_(std::make_unique<Impl>()) {}
Predictor::~Predictor() = default;
const ModelInfo& Predictor::info() const { return impl_->model.info; }

engine::Expected<std::string> modelLayoutName(const std::string& model_path) {
  MOJO_ASSIGN_OR_RETURN(auto text, readModelMeta(model_path));
  auto j = nlohmann::json::parse(text, nullptr, false);
  if (!j.is_discarded() && j.value("representation", std::string()) == "joints")
    return Error(model_path +
                 ": a joints model (representation 'joints', for the Table 5 comparison); this "
                 "needs a marker model (joints models are measured by mojo eval with "
                 "\"measure\": \"joints\")");
  if (j.is_discarded() || !j.contains("layout") || !j["layout"].is_string() ||
      j["layout"].get<std::string>().empty())
    return Error(model_path + ": the model's metadata names no marker layout");
  return j["layout"].get<std::string>();
}

engine::Status PredictOptions::validate(const ModelInfo& info) const {
  SampleOptions s;
  s.samples = samples, s.bands = bands, s.dlow = dlow;
  MOJO_RETURN_IF_ERROR(s.validate(info));
  if (threads < 0 || threads > 1024) return Error("predict: threads must be 0 to 1024");
  if (fit_thread_nice < 0 || fit_thread_nice > 19)
    return Error("predict: fit_thread_nice must be 0 to 19");
  if (shape_frames < 1 || shape_frames > info.past_frames)
    return Error("predict: shape_frames must be 1 to " + std::to_string(info.past_frames));
  if (partial_every < 0) return Error("predict: partial_every must be >= 0 (0: never)");
  return fit.validate();
}

engine::Expected<std::unique_ptr<Predictor>> Predictor::load(const std::string& path,
                                                             const engine::BodyModel& body,
                                                             const std::string& body_hash,
                                                             const engine::MarkerLayout& layout) {
  MOJO_ASSIGN_OR_RETURN(LoadedModel lm, loadTrainedModel(path));
  const ModelInfo& info = lm.info;
  const auto representation = engine::Representation::named(info.representation);
  const bool joints = representation.jointsOnly();
  if (!joints && (info.layout.empty() || !representation.markersOnly() ||
                  representation.layout != info.layout))
    return Error(path +
                 ": recursive projection needs a marker or a joints model; this one "
                 "predicts '" +
                 info.representation + "'");
  if (!body_hash.empty() && !info.body_model_hash.empty() && body_hash != info.body_model_hash)
    return Error(path + ": trained on another body model (hash " + info.body_model_hash +
                 ", the given one is " + body_hash + ")");
  if (joints && info.dims != engine::kBodyJointValues)
    return Error(path + ": a joints model must predict 22 joints x 3, this one has " +
                 std::to_string(info.dims) + " values per frame");
  if (joints && body.numJoints() < engine::kBodyJoints)
    return Error(path + ": a joints model needs a body model with the 22 SMPL body joints");
  if (!joints) {
    if (layout.names != info.marker_names)
      return Error(path + ": trained on the '" + info.layout + "' layout; the given layout '" +
                   layout.name + "' has other markers");
    MOJO_RETURN_IF_ERROR(layout.validateFor(body));
  }
  std::unique_ptr<Predictor> p(new Predictor());
  p->impl_->joints = joints;
  if (joints)
    for (int j = 0; j < engine::kBodyJoints; ++j)
      p->impl_->pairs.push_back(engine::JointCorrespondence::joint(j, j));
  p->impl_->model = std::move(lm);
  p->impl_->body = &body;
  p->impl_->layout = layout;
  if (!joints) {
    engine::PenetrationOptions probe;
    probe.ground_stride = 8;
    probe.limb_stride = 4;
    auto made = engine::PenetrationProbe::make(body, probe);
    if (made.ok()) p->impl_->contact_probe = std::move(*made);
  }
  return p;
}

namespace {

// One predict() call (docs/method.md section 6), as its steps: the shape from the history, every
// history frame fitted with it, then the decoder step by step with every sample projected onto
// the body between steps. Canonical frame (Z up) outside, the body model frame (Y up) inside.
class PredictionRun {
 public:
  PredictionRun(Predictor::Impl& impl, const std::vector<float>& history, const PredictOptions& o,
                const ObservedBodies* observed)
      : observed_(observed),
        impl_(impl),
        body_(*impl.body),
        layout_(impl.layout),
        history_(history),
        o_(o),
        info_(impl.model.info),
        P_(info_.past_frames),
        F_(info_.future_frames),
        D_(info_.dims),
        M_(D_ / 3),
        K_(o.samples),
        fitting_on_(o.projection || o.fit_unprojected) {
    joint_fit_.fit_shape = false;
    fit_ = o.fit;
    if (o.contacts && impl.contact_probe) fit_.contacts = &*impl.contact_probe;
  }

  engine::Status checkHistory() const;
  engine::Expected<std::shared_ptr<const PredictionResult>> run(
      const std::function<void(int, int)>& progress, const std::atomic<bool>* cancel,
      const Predictor::PartialCallback& partial);

 private:
  std::vector<Eigen::Vector3d> historyFrame(int f) const;  // model frame
  engine::Expected<FrameFit> fitFrame(const std::vector<Eigen::Vector3d>& targets,
                                      const engine::BodyPose& init) const;
  engine::Status fitShapeOfJoints(const std::vector<std::vector<Eigen::Vector3d>>& observed);
  engine::Status fitShapeOfMarkers(const std::vector<std::vector<Eigen::Vector3d>>& observed);
  engine::Status fitHistory();
  void takeObservedBodies();
  void allocateOutputs();
  void projectSample(int k, int i, const float* y, float* fed);
  float* frameOf(std::vector<float>& v, int k, int i) const {
    return v.data() + (static_cast<std::size_t>(k) * F_ + i) * 3 * M_;
  }

  const ObservedBodies* observed_;  // null: the shape and history poses are fitted
  Predictor::Impl& impl_;           // not const: LibTorch modules run through non-const calls
  const engine::BodyModel& body_;
  const engine::MarkerLayout& layout_;
  const std::vector<float>& history_;  // [P * D] canonical frame
  const PredictOptions& o_;
  const ModelInfo& info_;
  const int P_, F_, D_, M_, K_;
  const bool fitting_on_;
  // Canonical (Z up) -> body model frame (Y up).
  const Eigen::Matrix3d to_model_ = engine::yUpToZUp().transpose();
  engine::JointFitOptions joint_fit_;  // joints models: per-frame fits with the shape fixed
  engine::MarkerFitOptions fit_;       // marker models: o_.fit with the contacts asked for
  std::shared_ptr<PredictionResult> result_ = std::make_shared<PredictionResult>();
  engine::BodyPose first_pose_, last_pose_;  // of the observed frames, with the fitted shape
  std::vector<engine::BodyPose> poses_;      // [K] each sample's last fit (its warm start)
  std::vector<bool> projecting_;             // [K] false once a sample's fit failed
};

engine::Status PredictionRun::checkHistory() const {
  MOJO_RETURN_IF_ERROR(o_.validate(info_));
  if (static_cast<int>(history_.size()) != P_ * D_)
    return Error("predict: the history holds " + std::to_string(history_.size()) +
                 " values, expected " + std::to_string(P_) + " frames x " + std::to_string(M_) +
                 " markers x 3 (a history shorter than " + std::to_string(P_) + " frames?)");
  for (float v : history_) {
    if (!std::isfinite(v)) return Error("predict: the history holds a non-finite marker position");
  }
  if (observed_) {
    const int J3 = 3 * body_.numJoints();
    if (static_cast<int>(observed_->betas.size()) > body_.numShapes() ||
        static_cast<int>(observed_->poses.size()) != P_)
      return Error("predict: the observed bodies need at most " +
                   std::to_string(body_.numShapes()) + " betas and " + std::to_string(P_) +
                   " poses, got " + std::to_string(observed_->betas.size()) + " and " +
                   std::to_string(observed_->poses.size()));
    for (const auto& p : observed_->poses) {
      if (static_cast<int>(p.axis_angles.size()) != J3)
        return Error("predict: an observed pose has " + std::to_string(p.axis_angles.size()) +
                     " axis-angle values, expected " + std::to_string(J3));
      for (double v : p.axis_angles)
        if (!std::isfinite(v)) return Error("predict: an observed pose is not finite");
      if (!p.translation.allFinite()) return Error("predict: an observed pose is not finite");
    }
    for (double v : observed_->betas)
      if (!std::isfinite(v)) return Error("predict: the observed shape is not finite");
  }
  return engine::Status::Ok();
}

// The caller's bodies of the observed frames: their shape, and the last one starts every
// sample's projection (the history fit's RMSE is measured against the history's markers).
void PredictionRun::takeObservedBodies() {
  const int J = body_.numJoints();
  result_->betas = observed_->betas;
  result_->history_poses.assign(static_cast<std::size_t>(P_) * 3 * J, 0.f);
  result_->history_translations.assign(static_cast<std::size_t>(P_) * 3, 0.f);
  double sq = 0;
  int n = 0;
  for (int f = 0; f < P_; ++f) {
    engine::BodyPose pose = observed_->poses[f];
    pose.betas = result_->betas;
    for (int q = 0; q < 3 * J; ++q)
      result_->history_poses[f * 3 * J + q] = float(pose.axis_angles[q]);
    for (int a = 0; a < 3; ++a)
      result_->history_translations[f * 3 + a] = float(pose.translation[a]);
    if (!impl_.joints) {
      auto out = body_.evaluateSubset(pose, layout_.vertex_ids);
      if (out.ok()) {
        const double e = rmseOf(out->vertices, historyFrame(f));
        sq += e * e, ++n;
      }
    }
    if (f == 0) first_pose_ = pose;
    if (f == P_ - 1) last_pose_ = pose;
  }
  result_->history_fit_rmse = n > 0 ? std::sqrt(sq / n) : 0.0;
}

std::vector<Eigen::Vector3d> PredictionRun::historyFrame(int f) const {
  return engine::pointFrame(history_.data() + static_cast<std::size_t>(f) * M_ * 3, M_, to_model_);
}

// One frame's fit to `targets` (model frame) from `init` (which carries the shape).
engine::Expected<FrameFit> PredictionRun::fitFrame(const std::vector<Eigen::Vector3d>& targets,
                                                   const engine::BodyPose& init) const {
  FrameFit ff;
  if (impl_.joints) {
    MOJO_ASSIGN_OR_RETURN(auto fit,
                          engine::fitJointsFrame(body_, impl_.pairs, targets, init, joint_fit_));
    ff.pose = std::move(fit.poses.front());
  } else {
    MOJO_ASSIGN_OR_RETURN(auto fit, engine::fitMarkers(body_, layout_, targets, init, fit_));
    ff.pose = std::move(fit.pose);
  }
  MOJO_ASSIGN_OR_RETURN(auto out, body_.evaluateSubset(ff.pose, impl_.joints ? std::vector<int>{}
                                                                             : layout_.vertex_ids));
  ff.joints.assign(out.joints.begin(), out.joints.begin() + engine::kBodyJoints);
  ff.points = impl_.joints ? ff.joints : std::move(out.vertices);
  ff.rmse = rmseOf(ff.points, targets);
  if (!std::isfinite(ff.rmse)) return Error("the fitted body is not finite");
  return ff;
}

// Joints models: per-frame fits with the mean shape (the first from a rigid alignment of the rest
// body's joints), then the shape and the poses of the observed frames together.
engine::Status PredictionRun::fitShapeOfJoints(
    const std::vector<std::vector<Eigen::Vector3d>>& observed) {
  engine::BodyPose warm = body_.restPose();
  MOJO_ASSIGN_OR_RETURN(auto rest, body_.evaluateSubset(warm, {}));
  engine::alignRigidly(
      std::vector<Eigen::Vector3d>(rest.joints.begin(), rest.joints.begin() + engine::kBodyJoints),
      observed[0], rest.joints[0], &warm);
  std::vector<engine::BodyPose> inits;
  for (const auto& frame : observed) {
    MOJO_ASSIGN_OR_RETURN(auto fit,
                          engine::fitJointsFrame(body_, impl_.pairs, frame, warm, joint_fit_));
    warm = fit.poses.front();
    inits.push_back(warm);
  }
  engine::JointFitOptions window;
  window.fit_shape = true;
  MOJO_ASSIGN_OR_RETURN(auto shape,
                        engine::fitJointsWindow(body_, impl_.pairs, observed, inits, window));
  result_->betas = shape.betas;
  double sq = 0;
  for (double e : shape.joint_errors) sq += e * e;
  result_->history_fit_rmse = std::sqrt(sq / std::max<std::size_t>(1, shape.joint_errors.size()));
  first_pose_ = shape.poses.front(), last_pose_ = shape.poses.back();
  return engine::Status::Ok();
}

engine::Status PredictionRun::fitShapeOfMarkers(
    const std::vector<std::vector<Eigen::Vector3d>>& observed) {
  engine::MarkerShapeFitOptions so;
  so.pose = o_.fit;  // the same prior as the projection: one body space for history and future
  MOJO_ASSIGN_OR_RETURN(auto shape, engine::fitMarkerShape(body_, layout_, observed, so));
  result_->betas = shape.betas;
  result_->history_fit_rmse = shape.rmse;
  first_pose_ = shape.poses.front(), last_pose_ = shape.poses.back();
  return engine::Status::Ok();
}

// The shape (and the last observed pose) from shape_frames observed frames spread over the
// history (the last included), then every history frame with that shape, warm-started frame to
// frame (for display and export).
engine::Status PredictionRun::fitHistory() {
  const int n = o_.shape_frames;
  std::vector<std::vector<Eigen::Vector3d>> observed;
  for (int k = 0; k < n; ++k)
    observed.push_back(historyFrame(n == 1 ? P_ - 1 : (P_ - 1) - (n - 1 - k) * (P_ - 1) / (n - 1)));
  MOJO_RETURN_IF_ERROR(impl_.joints ? fitShapeOfJoints(observed) : fitShapeOfMarkers(observed));
  first_pose_.betas = last_pose_.betas = result_->betas;
  const int J = body_.numJoints();
  result_->history_poses.assign(static_cast<std::size_t>(P_) * 3 * J, 0.f);
  result_->history_translations.assign(static_cast<std::size_t>(P_) * 3, 0.f);
  engine::BodyPose warm = first_pose_;
  for (int f = 0; f < P_; ++f) {
    auto fit = fitFrame(historyFrame(f), warm);
    if (fit.ok()) warm = fit->pose;
    for (int q = 0; q < 3 * J; ++q)
      result_->history_poses[f * 3 * J + q] = float(warm.axis_angles[q]);
    for (int a = 0; a < 3; ++a)
      result_->history_translations[f * 3 + a] = float(warm.translation[a]);
  }
  return engine::Status::Ok();
}

void PredictionRun::allocateOutputs() {
  result_->marker_positions.assign(static_cast<std::size_t>(K_) * F_ * M_ * 3, 0.f);
  result_->sample_errors.assign(K_, "");
  if (fitting_on_) {
    result_->raw_markers.assign(result_->marker_positions.size(), 0.f);
    result_->joint_positions.assign(static_cast<std::size_t>(K_) * F_ * engine::kBodyJoints * 3,
                                    0.f);
    result_->poses.assign(static_cast<std::size_t>(K_) * F_ * 3 * body_.numJoints(), 0.f);
    result_->translations.assign(static_cast<std::size_t>(K_) * F_ * 3, 0.f);
    result_->residuals.assign(static_cast<std::size_t>(K_) * F_, 0.f);
  }
  poses_.assign(K_, last_pose_);
  for (auto& p : poses_) p.betas = result_->betas;
  projecting_.assign(K_, fitting_on_);
}

// Sample k at future frame i: the network's output y [K * D] fitted (warm-started from the
// sample's previous fit); with projection on, the fitted body's points replace the sample's in
// `fed` (the next step's input) and in the output.
void PredictionRun::projectSample(int k, int i, const float* yv, float* fv) {
  const int D = D_, M = M_, F = F_, J = body_.numJoints();
  std::copy(yv + k * D, yv + (k + 1) * D, frameOf(result_->raw_markers, k, i));
  if (!projecting_[k]) {
    std::copy(yv + k * D, yv + (k + 1) * D, frameOf(result_->marker_positions, k, i));
    return;
  }
  const std::vector<Eigen::Vector3d> targets = engine::pointFrame(yv + k * D, M, to_model_);
  auto fit = fitFrame(targets, poses_[k]);
  if (!fit.ok()) {
    projecting_[k] = false;  // reported; the sample goes on unprojected
    result_->sample_errors[k] = "frame " + std::to_string(i) + ": " + fit.error().message();
    std::copy(yv + k * D, yv + (k + 1) * D, frameOf(result_->marker_positions, k, i));
    return;
  }
  poses_[k] = fit->pose;
  const Eigen::Matrix3d to_canonical = to_model_.transpose();
  float* dst = frameOf(result_->marker_positions, k, i);
  if (o_.projection) {
    for (int m = 0; m < M; ++m) {
      const Eigen::Vector3d c = to_canonical * fit->points[m];
      for (int a = 0; a < 3; ++a) dst[3 * m + a] = fv[k * D + 3 * m + a] = float(c[a]);
    }
  } else {
    std::copy(yv + k * D, yv + (k + 1) * D, dst);  // fitted for display, not fed back
  }
  const std::size_t kf = static_cast<std::size_t>(k) * F + i;
  float* jd = result_->joint_positions.data() + kf * engine::kBodyJointValues;
  for (int j = 0; j < engine::kBodyJoints; ++j) {
    const Eigen::Vector3d c = to_canonical * fit->joints[j];
    for (int a = 0; a < 3; ++a) jd[3 * j + a] = float(c[a]);
  }
  float* pd = result_->poses.data() + kf * 3 * J;
  for (int q = 0; q < 3 * J; ++q) pd[q] = float(fit->pose.axis_angles[q]);
  float* td = result_->translations.data() + kf * 3;
  for (int a = 0; a < 3; ++a) td[a] = float(fit->pose.translation[a]);
  result_->residuals[kf] = float(fit->rmse);
}

engine::Expected<std::shared_ptr<const PredictionResult>> PredictionRun::run(
    const std::function<void(int, int)>& progress, const std::atomic<bool>* cancel,
    const Predictor::PartialCallback& partial) {
  using clock = std::chrono::steady_clock;
  result_->options = o_;
  result_->samples = K_, result_->frames = F_, result_->markers = M_;
  result_->body_joints = body_.numJoints(), result_->shapes = body_.numShapes();
  const auto t0 = clock::now();
  if (fitting_on_ && observed_)
    takeObservedBodies();
  else if (fitting_on_)
    MOJO_RETURN_IF_ERROR(fitHistory());
  result_->seconds_shape = std::chrono::duration<double>(clock::now() - t0).count();
  // The network, step by step (the Eigen recurrence), with the projection in between.
  // The network runs at its training body size (body_size.h): its inputs are scaled by r, its
  // outputs by 1 / r before the projection, which fits the body in the history's size.
  MOJO_ASSIGN_OR_RETURN(const double r, historySizeScale(impl_.model, history_, o_.normalize_size));
  const float rf = static_cast<float>(r);
  result_->size_scale = r;
  torch::NoGradGuard no_grad;
  auto gen = at::detail::createCPUGenerator(o_.seed);
  auto x1 =
      torch::from_blob(const_cast<float*>(history_.data()), {P_, 1, D_}, torch::kFloat32).clone();
  if (r != 1.0) x1.mul_(rf);
  auto& cvae = impl_.model.cvae;
  SampleOptions so;
  so.samples = K_, so.bands = o_.bands, so.dlow = o_.dlow, so.normalize_size = o_.normalize_size;
  const auto z = drawLatents(impl_.model, x1, so, gen);
  const auto h = cvae->encodePast(x1).expand({K_, -1}).contiguous();
  const auto before = x1[P_ > 1 ? P_ - 2 : P_ - 1].expand({K_, D_}).contiguous();
  auto decoder = cvae->startKernel(*impl_.model.kernel, h, z, before);
  // [K, D] each, in the history's size; y_in is y_prev at the network's size.
  std::vector<float> y_prev(static_cast<std::size_t>(K_) * D_), y(y_prev.size()), y_in(y.size());
  for (int k = 0; k < K_; ++k)
    std::copy_n(history_.data() + (P_ - 1) * D_, D_, y_prev.data() + k * D_);
  allocateOutputs();
  engine::ThreadPool pool(o_.threads, o_.fit_thread_nice);
  double network = 0, fitting = 0;
  for (int i = 0; i < F_; ++i) {
    if (cancel && cancel->load()) return Error("predict: cancelled");
    const auto s0 = clock::now();
    if (r == 1.0) {
      decoder.step(i, y_prev.data(), y.data());
    } else {
      for (std::size_t v = 0; v < y_prev.size(); ++v) y_in[v] = y_prev[v] * rf;
      decoder.step(i, y_in.data(), y.data());
      for (float& v : y) v /= rf;
    }
    const auto s1 = clock::now();
    network += std::chrono::duration<double>(s1 - s0).count();
    if (!fitting_on_) {
      for (int k = 0; k < K_; ++k)
        std::copy(y.data() + k * D_, y.data() + (k + 1) * D_,
                  frameOf(result_->marker_positions, k, i));
      y_prev = y;
    } else {
      std::vector<float> fed = y;  // what the next step sees: the fitted body's markers
      pool.parallelFor(
          K_, [&](std::size_t k) { projectSample(static_cast<int>(k), i, y.data(), fed.data()); });
      y_prev = fed;
      fitting += std::chrono::duration<double>(clock::now() - s1).count();
    }
    result_->frames_ready = i + 1;
    if (progress) progress(i + 1, F_);
    if (partial && i + 1 < F_ && o_.partial_every > 0 && (i + 1) % o_.partial_every == 0) {
      result_->seconds_network = network, result_->seconds_fitting = fitting;
      partial(std::make_shared<const PredictionResult>(*result_));
    }
  }
  result_->seconds_network = network;
  result_->seconds_fitting = fitting;
  return std::shared_ptr<const PredictionResult>(std::move(result_));
}

}  // namespace

engine::Expected<std::shared_ptr<const PredictionResult>> Predictor::predict(
    const std::vector<float>& history, const PredictOptions& o,
    const std::function<void(int, int)>& progress, const std::atomic<bool>* cancel,
    const PartialCallback& partial, const ObservedBodies* observed) const {
  PredictionRun run(*impl_, history, o, observed);
  MOJO_RETURN_IF_ERROR(run.checkHistory());
  return run.run(progress, cancel, partial);
}

}  // namespace mojo::model
