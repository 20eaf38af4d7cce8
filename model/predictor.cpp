#include "model/predictor.h"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>

#include "engine/fit/joint_fit.h"
#include "engine/fit/marker_shape_fit.h"
#include "engine/fit/rigid_alignment.h"
#include "engine/motion/canonical_frame.h"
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
  const bool joints = info.representation == "joints";
  if (!joints && (info.layout.empty() || info.representation != info.layout))
    return Error(path +
                 ": recursive projection needs a marker or a joints model; this one "
                 "predicts '" +
                 info.representation + "'");
  if (!body_hash.empty() && !info.body_model_hash.empty() && body_hash != info.body_model_hash)
    return Error(path + ": trained on another body model (hash " + info.body_model_hash +
                 ", the given one is " + body_hash + ")");
  if (joints && info.dims != 66)
    return Error(path + ": a joints model must predict 22 joints x 3, this one has " +
                 std::to_string(info.dims) + " values per frame");
  if (joints && body.numJoints() < 22)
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
    for (int j = 0; j < 22; ++j)
      p->impl_->pairs.push_back(engine::JointCorrespondence::joint(j, j));
  p->impl_->model = std::move(lm);
  p->impl_->body = &body;
  p->impl_->layout = layout;
  return p;
}

engine::Expected<std::shared_ptr<const PredictionResult>> Predictor::predict(
    const std::vector<float>& history, const PredictOptions& o,
    const std::function<void(int, int)>& progress, const std::atomic<bool>* cancel,
    const PartialCallback& partial) const {
  const ModelInfo& info = impl_->model.info;
  MOJO_RETURN_IF_ERROR(o.validate(info));
  const int P = info.past_frames, F = info.future_frames, D = info.dims, M = D / 3, K = o.samples;
  if (static_cast<int>(history.size()) != P * D)
    return Error("predict: the history holds " + std::to_string(history.size()) +
                 " values, expected " + std::to_string(P) + " frames x " + std::to_string(M) +
                 " markers x 3 (a history shorter than " + std::to_string(P) + " frames?)");
  for (float v : history) {
    if (!std::isfinite(v)) return Error("predict: the history holds a non-finite marker position");
  }
  const engine::BodyModel& body = *impl_->body;
  const engine::MarkerLayout& layout = impl_->layout;
  // Canonical (Z up) <-> body model frame (Y up).
  const Eigen::Matrix3d to_model = engine::yUpToZUp().transpose();
  auto result = std::make_shared<PredictionResult>();
  result->options = o;
  result->samples = K, result->frames = F, result->markers = M;
  result->body_joints = body.numJoints(), result->shapes = body.numShapes();
  using clock = std::chrono::steady_clock;
  auto t0 = clock::now();

  // 1. The shape (and the last observed pose) from the history.
  std::vector<std::vector<Eigen::Vector3d>> observed;
  const int n = o.shape_frames;
  std::vector<int> picks;
  for (int k = 0; k < n; ++k)
    picks.push_back(n == 1 ? P - 1 : (P - 1) - (n - 1 - k) * (P - 1) / (n - 1));
  for (int f : picks) {
    std::vector<Eigen::Vector3d> frame;
    for (int m = 0; m < M; ++m) {
      const float* v = history.data() + (static_cast<std::size_t>(f) * M + m) * 3;
      frame.push_back(to_model * Eigen::Vector3d(v[0], v[1], v[2]));
    }
    observed.push_back(frame);
  }
  const bool fitting_on = o.projection || o.fit_unprojected;
  const bool joints_model = impl_->joints;
  engine::JointFitOptions joint_fit;  // joints models: per-frame fits with the shape fixed
  joint_fit.fit_shape = false;
  // One frame's fit to `targets` (model frame) from `init` (which carries the shape).
  auto fitFrame = [&](const std::vector<Eigen::Vector3d>& targets,
                      const engine::BodyPose& init) -> engine::Expected<FrameFit> {
    FrameFit ff;
    if (joints_model) {
      MOJO_ASSIGN_OR_RETURN(auto fit,
                            engine::fitJointsFrame(body, impl_->pairs, targets, init, joint_fit));
      ff.pose = std::move(fit.poses.front());
    } else {
      MOJO_ASSIGN_OR_RETURN(auto fit, engine::fitMarkers(body, layout, targets, init, o.fit));
      ff.pose = std::move(fit.pose);
    }
    MOJO_ASSIGN_OR_RETURN(auto out, body.evaluateSubset(ff.pose, joints_model ? std::vector<int>{}
                                                                              : layout.vertex_ids));
    ff.joints.assign(out.joints.begin(), out.joints.begin() + 22);
    ff.points = joints_model ? ff.joints : std::move(out.vertices);
    ff.rmse = rmseOf(ff.points, targets);
    if (!std::isfinite(ff.rmse)) return Error("the fitted body is not finite");
    return ff;
  };
  engine::BodyPose last_pose, first_pose;
  if (fitting_on) {
    if (joints_model) {
      // Per-frame fits with the mean shape (the first from a rigid alignment of the rest body's
      // joints), then the shape and the poses of the observed frames together.
      engine::BodyPose warm = body.restPose();
      MOJO_ASSIGN_OR_RETURN(auto rest, body.evaluateSubset(warm, {}));
      engine::alignRigidly(
          std::vector<Eigen::Vector3d>(rest.joints.begin(), rest.joints.begin() + 22), observed[0],
          rest.joints[0], &warm);
      std::vector<engine::BodyPose> inits;
      for (const auto& frame : observed) {
        MOJO_ASSIGN_OR_RETURN(auto fit,
                              engine::fitJointsFrame(body, impl_->pairs, frame, warm, joint_fit));
        warm = fit.poses.front();
        inits.push_back(warm);
      }
      engine::JointFitOptions window;
      window.fit_shape = true;
      MOJO_ASSIGN_OR_RETURN(auto shape,
                            engine::fitJointsWindow(body, impl_->pairs, observed, inits, window));
      result->betas = shape.betas;
      double sq = 0;
      for (double e : shape.joint_errors) sq += e * e;
      result->history_fit_rmse =
          std::sqrt(sq / std::max<std::size_t>(1, shape.joint_errors.size()));
      first_pose = shape.poses.front(), last_pose = shape.poses.back();
    } else {
      engine::MarkerShapeFitOptions so;
      so.pose = o.fit;  // the same prior as the projection: one body space for history and future
      MOJO_ASSIGN_OR_RETURN(auto shape, engine::fitMarkerShape(body, layout, observed, so));
      result->betas = shape.betas;
      result->history_fit_rmse = shape.rmse;
      first_pose = shape.poses.front(), last_pose = shape.poses.back();
    }
    first_pose.betas = last_pose.betas = result->betas;
    // Every history frame with that shape, warm-started frame to frame (for display and export).
    const int J = body.numJoints();
    result->history_poses.assign(static_cast<std::size_t>(P) * 3 * J, 0.f);
    result->history_translations.assign(static_cast<std::size_t>(P) * 3, 0.f);
    engine::BodyPose warm = first_pose;
    for (int f = 0; f < P; ++f) {
      std::vector<Eigen::Vector3d> targets(M);
      for (int m = 0; m < M; ++m) {
        const float* v = history.data() + (static_cast<std::size_t>(f) * M + m) * 3;
        targets[m] = to_model * Eigen::Vector3d(v[0], v[1], v[2]);
      }
      auto fit = fitFrame(targets, warm);
      if (fit.ok()) warm = fit->pose;
      for (int q = 0; q < 3 * J; ++q)
        result->history_poses[f * 3 * J + q] = float(warm.axis_angles[q]);
      for (int a = 0; a < 3; ++a)
        result->history_translations[f * 3 + a] = float(warm.translation[a]);
    }
  }
  auto t1 = clock::now();
  result->seconds_shape = std::chrono::duration<double>(t1 - t0).count();

  // 2. The network, step by step, with the projection in between.
  torch::NoGradGuard no_grad;
  auto gen = at::detail::createCPUGenerator(o.seed);
  auto x1 =
      torch::from_blob(const_cast<float*>(history.data()), {P, 1, D}, torch::kFloat32).clone();
  auto& cvae = impl_->model.cvae;
  SampleOptions so;
  so.samples = K, so.bands = o.bands, so.dlow = o.dlow;
  const auto z = drawLatents(impl_->model, x1, so, gen);
  const auto h = cvae->encodePast(x1).expand({K, -1}).contiguous();
  auto decoder = cvae->startKernel(*impl_->model.kernel, h, z);  // the Eigen recurrence
  std::vector<float> y_prev(static_cast<std::size_t>(K) * D), y(y_prev.size());  // [K, D]
  for (int k = 0; k < K; ++k) std::copy_n(history.data() + (P - 1) * D, D, y_prev.data() + k * D);
  const std::size_t frame_values = static_cast<std::size_t>(M) * 3;
  result->marker_positions.assign(static_cast<std::size_t>(K) * F * frame_values, 0.f);
  result->sample_errors.assign(K, "");
  if (fitting_on) {
    result->raw_markers.assign(result->marker_positions.size(), 0.f);
    result->joint_positions.assign(static_cast<std::size_t>(K) * F * 22 * 3, 0.f);
    result->poses.assign(static_cast<std::size_t>(K) * F * 3 * body.numJoints(), 0.f);
    result->translations.assign(static_cast<std::size_t>(K) * F * 3, 0.f);
    result->residuals.assign(static_cast<std::size_t>(K) * F, 0.f);
  }
  std::vector<engine::BodyPose> poses(K, last_pose);
  for (auto& p : poses) p.betas = result->betas;
  std::vector<bool> projecting(K, fitting_on);
  engine::ThreadPool pool(o.threads, o.fit_thread_nice);
  double network = 0, fitting = 0;
  for (int i = 0; i < F; ++i) {
    if (cancel && cancel->load()) return Error("predict: cancelled");
    auto s0 = clock::now();
    decoder.step(i, y_prev.data(), y.data());
    auto s1 = clock::now();
    network += std::chrono::duration<double>(s1 - s0).count();
    const float* yv = y.data();
    auto out = [&](std::vector<float>& v, int k) {
      return v.data() + (static_cast<std::size_t>(k) * F + i) * frame_values;
    };
    if (!fitting_on) {
      for (int k = 0; k < K; ++k)
        std::copy(yv + k * D, yv + (k + 1) * D, out(result->marker_positions, k));
      y_prev = y;
    } else {
      std::vector<float> fed = y;  // what the next step sees: the fitted body's markers
      float* fv = fed.data();
      pool.parallelFor(K, [&](std::size_t kk) {
        const int k = static_cast<int>(kk);
        std::copy(yv + k * D, yv + (k + 1) * D, out(result->raw_markers, k));
        if (!projecting[k]) {
          std::copy(yv + k * D, yv + (k + 1) * D, out(result->marker_positions, k));
          return;
        }
        std::vector<Eigen::Vector3d> targets(M);
        for (int m = 0; m < M; ++m) {
          const float* v = yv + k * D + 3 * m;
          targets[m] = to_model * Eigen::Vector3d(v[0], v[1], v[2]);
        }
        auto fit = fitFrame(targets, poses[k]);
        if (!fit.ok()) {
          projecting[k] = false;  // reported; the sample goes on unprojected
          result->sample_errors[k] = "frame " + std::to_string(i) + ": " + fit.error().message();
          std::copy(yv + k * D, yv + (k + 1) * D, out(result->marker_positions, k));
          return;
        }
        poses[k] = fit->pose;
        const Eigen::Matrix3d to_canonical = to_model.transpose();
        float* dst = out(result->marker_positions, k);
        if (o.projection) {
          for (int m = 0; m < M; ++m) {
            const Eigen::Vector3d c = to_canonical * fit->points[m];
            for (int a = 0; a < 3; ++a) dst[3 * m + a] = fv[k * D + 3 * m + a] = float(c[a]);
          }
        } else {
          std::copy(yv + k * D, yv + (k + 1) * D, dst);  // fitted for display, not fed back
        }
        float* jd = result->joint_positions.data() + (static_cast<std::size_t>(k) * F + i) * 66;
        for (int j = 0; j < 22; ++j) {
          const Eigen::Vector3d c = to_canonical * fit->joints[j];
          for (int a = 0; a < 3; ++a) jd[3 * j + a] = float(c[a]);
        }
        float* pd =
            result->poses.data() + (static_cast<std::size_t>(k) * F + i) * 3 * body.numJoints();
        for (int q = 0; q < 3 * body.numJoints(); ++q) pd[q] = float(fit->pose.axis_angles[q]);
        float* td = result->translations.data() + (static_cast<std::size_t>(k) * F + i) * 3;
        for (int a = 0; a < 3; ++a) td[a] = float(fit->pose.translation[a]);
        result->residuals[static_cast<std::size_t>(k) * F + i] = float(fit->rmse);
      });
      y_prev = fed;
      fitting += std::chrono::duration<double>(clock::now() - s1).count();
    }
    result->frames_ready = i + 1;
    if (progress) progress(i + 1, F);
    if (partial && i + 1 < F && o.partial_every > 0 && (i + 1) % o.partial_every == 0) {
      result->seconds_network = network, result->seconds_fitting = fitting;
      partial(std::make_shared<const PredictionResult>(*result));
    }
  }
  result->seconds_network = network;
  result->seconds_fitting = fitting;
  return std::shared_ptr<const PredictionResult>(std::move(result));
}

}  // namespace mojo::model
