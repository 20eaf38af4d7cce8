#include "app/studio/clip_document.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/fit/clip_windows.h"
#include "engine/io/npz.h"
#include "engine/motion/canonical_frame.h"
#include "engine/motion/clip_loader.h"
#include "model/take_builder.h"

namespace mojo::app {

int ClipDocument::markers() const {
  return static_cast<int>(data.layouts[layout_index].markers.size());
}

int ClipDocument::windowForStart(int start) const {
  if (numWindows() == 0) return -1;
  if (from_dataset) return std::clamp(start, 0, numWindows() - 1);
  if (start == -2) return numWindows() - 1;
  if (start < 0) return numWindows() / 2;
  int best = 0;
  for (int w = 0; w < numWindows(); ++w) {
    if (std::abs(predictionStart(w) - start) < std::abs(predictionStart(best) - start)) best = w;
  }
  return best;
}

const float* ClipDocument::markersAt(int window, int frame) const {
  const std::size_t M = markers(), T = windowFrames();
  return data.markers[layout_index].data() + (static_cast<std::size_t>(window) * T + frame) * M * 3;
}

std::vector<float> ClipDocument::history(int window) const {
  const float* a = markersAt(window, 0);
  return std::vector<float>(a, a + static_cast<std::size_t>(pastFrames()) * markers() * 3);
}

std::vector<float> ClipDocument::truth(int window) const {
  const float* a = markersAt(window, pastFrames());
  return std::vector<float>(
      a, a + static_cast<std::size_t>(recordedFutureFrames(window)) * markers() * 3);
}

int ClipDocument::recordedFutureFrames(int window) const {
  return from_dataset ? data.future_frames : engine::recordedFutureFrames(data, window);
}

engine::BodyPose ClipDocument::bodyAt(int window, int frame) const {
  engine::BodyPose p;
  const int S = data.num_shapes, J3 = 3 * data.num_joints, T = windowFrames();
  p.betas.assign(data.betas.begin() + static_cast<std::size_t>(window) * S,
                 data.betas.begin() + static_cast<std::size_t>(window + 1) * S);
  const std::size_t wf = static_cast<std::size_t>(window) * T + frame;
  p.axis_angles.assign(data.poses.begin() + wf * J3, data.poses.begin() + (wf + 1) * J3);
  for (int a = 0; a < 3; ++a) {
    p.translation[a] = canonical_trans[wf * 3 + a];
    p.axis_angles[a] = canonical_root[wf * 3 + a];
  }
  return p;
}

namespace {

// A .npz is a prepared dataset when it reads as one (read once); otherwise an AMASS clip. False
// with the reason in *why when it is not a dataset.
bool readAsDataset(const std::string& path, ClipDocument* doc, std::string* why) {
  if (path.size() <= 4 || path.substr(path.size() - 4) != ".npz") return false;
  auto read = engine::readMotionDataset(path);
  if (!read.ok()) {
    *why = read.error().message();
    return false;
  }
  doc->data = std::move(*read);
  return true;
}

// A dataset's summary line; refused when it was made with another body model.
engine::Expected<std::string> datasetSummary(const std::string& path, const ClipDocument& doc,
                                             const StudioModel& model) {
  if (!doc.data.body_model_hash.empty() && doc.data.body_model_hash != model.body_hash)
    return engine::Error(path + ": the dataset was made with another body model (" +
                         doc.data.body_model_hash + ")");
  char line[512];
  std::snprintf(line, sizeof line, "%s: dataset, %d windows of %d frames at %g fps", path.c_str(),
                doc.numWindows(), doc.windowFrames(), doc.data.fps);
  return std::string(line);
}

// A mocap clip read, retargeted and cut into the model's windows (every start frame); returns
// its summary line. dataset_error: why a .npz did not read as a dataset ("" otherwise).
engine::Expected<std::string> loadClipWindows(
    const std::string& path, const StudioModel& model, const engine::PrepareOptions& options,
    const std::function<void(const engine::PrepareProgress&)>& progress,
    const std::atomic<bool>* cancel, const std::string& dataset_error, ClipDocument* doc) {
  const auto& info = model.info();
  engine::ClipWindowsInputs in;
  in.model = &model.body;
  in.model_path = model.body_path;
  in.model_hash = model.body_hash;
  in.layouts = {&model.layout};
  engine::PrepareOptions o = options;
  o.fps = info.fps, o.past_frames = info.past_frames, o.future_frames = info.future_frames;
  auto windows = engine::prepareClipWindows(path, in, o, progress, cancel);
  if (!windows.ok() && !dataset_error.empty())
    return engine::Error(windows.error().message() + " (as a dataset: " + dataset_error + ")");
  if (!windows.ok()) return windows.error();
  doc->data = std::move(*windows);
  const auto& c = doc->data.clips[0];
  // The source's skeleton and units (skeleton formats; AMASS clips have a body instead).
  std::string source = std::to_string(c.source_frames) + " source frames at " +
                       std::to_string(c.source_fps).substr(0, 5) + " fps";
  if (auto loaded = engine::loadClip(path); loaded.ok()) {
    source += ", " + std::to_string(loaded->clip.skeleton.numArticulated()) + " joints, " +
              loaded->clip.source.units;
  }
  char line[512];
  std::snprintf(line, sizeof line,
                "%s: %d frames at %g fps (%s), retargeted with %.1f mm mean joint error, %d "
                "prediction start frames (%d to %d)",
                path.c_str(), c.frames, doc->data.fps, source.c_str(), 1e3 * c.mean_error,
                doc->numWindows(), doc->predictionStart(0),
                doc->predictionStart(doc->numWindows() - 1));
  return std::string(line);
}

// The windows fit the model: its past + future frames, its marker layout, at least one.
engine::Status checkWindows(const std::string& path, const model::ModelInfo& info,
                            ClipDocument* doc) {
  if (doc->data.past_frames != info.past_frames || doc->data.future_frames != info.future_frames)
    return engine::Error(path + ": windows of " + std::to_string(doc->data.past_frames) + " + " +
                         std::to_string(doc->data.future_frames) + " frames; the model needs " +
                         std::to_string(info.past_frames) + " + " +
                         std::to_string(info.future_frames));
  doc->layout_index = doc->data.layoutIndex(info.layout);
  if (doc->layout_index < 0) return engine::Error(path + ": no " + info.layout + " markers");
  if (doc->numWindows() == 0) return engine::Error(path + ": no windows");
  return engine::Status();
}

// World (model frame, Y up) -> the window's canonical frame turned Y up: with Y = yUpToZUp and
// canonical = R (world_z_up - origin), a point moves by A = Y^T R Y, b = -Y^T R origin. The
// body's root turns about its pelvis J0: root' = A root, t' = A (J0 + t) + b - J0. Fills
// canonical_trans and canonical_root, [N, T, 3] each (metres, axis-angle radians).
void computeCanonicalBodies(const engine::BodyModel& body, ClipDocument* doc) {
  const auto& d = doc->data;
  const int T = d.windowFrames(), J3 = 3 * d.num_joints, S = d.num_shapes;
  const Eigen::Matrix3d Y = engine::yUpToZUp();
  doc->canonical_trans.resize(static_cast<std::size_t>(d.numWindows()) * T * 3);
  doc->canonical_root.resize(doc->canonical_trans.size());
  for (int w = 0; w < d.numWindows(); ++w) {
    Eigen::Matrix3d R;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R(r, c) = d.canonical_rotation[9 * w + 3 * r + c];
    const Eigen::Vector3d o(d.canonical_origin[3 * w], d.canonical_origin[3 * w + 1],
                            d.canonical_origin[3 * w + 2]);
    const Eigen::Matrix3d A = Y.transpose() * R * Y;
    const Eigen::Vector3d b = -(Y.transpose() * R * o);
    std::vector<double> betas(d.betas.begin() + static_cast<std::size_t>(w) * S,
                              d.betas.begin() + static_cast<std::size_t>(w + 1) * S);
    const Eigen::Vector3d j0 = body.restJoints(betas)[0];
    for (int f = 0; f < T; ++f) {
      const std::size_t wf = static_cast<std::size_t>(w) * T + f;
      const Eigen::Vector3d t(d.trans[wf * 3], d.trans[wf * 3 + 1], d.trans[wf * 3 + 2]);
      const Eigen::Vector3d aa(d.poses[wf * J3], d.poses[wf * J3 + 1], d.poses[wf * J3 + 2]);
      const double angle = aa.norm();
      const Eigen::Matrix3d root = angle > 1e-12
                                       ? Eigen::AngleAxisd(angle, aa / angle).toRotationMatrix()
                                       : Eigen::Matrix3d::Identity();
      const Eigen::AngleAxisd turned(A * root);
      const Eigen::Vector3d ta = A * (j0 + t) + b - j0;
      const Eigen::Vector3d ra = turned.angle() * turned.axis();
      for (int a = 0; a < 3; ++a) {
        doc->canonical_trans[wf * 3 + a] = float(ta[a]);
        doc->canonical_root[wf * 3 + a] = float(ra[a]);
      }
    }
  }
}

}  // namespace

model::ObservedBodies ClipDocument::observedBodies(
    int window, const std::function<engine::BodyPose(const engine::BodyPose&)>& edit) const {
  model::ObservedBodies o;
  for (int f = 0; f < pastFrames(); ++f) {
    engine::BodyPose p = bodyAt(window, f);
    if (f == 0) o.betas = p.betas;
    o.poses.push_back(edit ? edit(p) : p);
  }
  return o;
}

engine::Expected<engine::Take> ClipDocument::takeUpTo(int start,
                                                      const engine::BodyModel& body) const {
  if (from_dataset) return engine::Error("a dataset window cannot start a take: open a clip");
  if (take) {
    engine::Take t = *take;
    if (start < 1 || start > t.frames())
      return engine::Error("take: no frame " + std::to_string(start));
    t.truncate(start);
    return t;
  }
  return model::takeFromClip(data, body, layout_index, start);
}

engine::Expected<std::shared_ptr<const ClipDocument>> ClipDocument::fromTake(
    std::shared_ptr<const engine::Take> take, const std::string& path, const StudioModel& model) {
  if (!take->body_model_hash.empty() && take->body_model_hash != model.body_hash)
    return engine::Error((path.empty() ? std::string("take") : path) +
                         ": a take of another body model (" + take->body_model_hash +
                         "); the model predicts bodies of " + model.body_hash);
  if (take->layout != model.layout.name || take->marker_names != model.layout.names)
    return engine::Error((path.empty() ? std::string("take") : path) + ": a take of the " +
                         take->layout + " markers; the model predicts " + model.layout.name);
  auto doc = std::make_shared<ClipDocument>();
  doc->path = path;
  doc->take = take;
  engine::ClipWindowsInputs in;
  in.model = &model.body, in.model_path = model.body_path, in.model_hash = model.body_hash;
  in.layouts = {&model.layout};
  engine::PrepareOptions o;
  const auto& info = model.info();
  o.fps = info.fps, o.past_frames = info.past_frames, o.future_frames = info.future_frames;
  MOJO_ASSIGN_OR_RETURN(doc->data, engine::takeWindows(*take, in, o));
  MOJO_RETURN_IF_ERROR(checkWindows(path, info, doc.get()));
  computeCanonicalBodies(model.body, doc.get());
  char line[512];
  std::snprintf(line, sizeof line,
                "%s: a take of %d frames (%.1f s at %g fps): %d of the clip, %zu kept futures",
                path.empty() ? "take" : path.c_str(), take->frames(), take->frames() / take->fps,
                take->fps, take->source_frames, take->seams.size());
  doc->summary = line;
  return std::shared_ptr<const ClipDocument>(std::move(doc));
}

engine::Expected<std::shared_ptr<const ClipDocument>> ClipDocument::load(
    const std::string& path, const StudioModel& model, const engine::PrepareOptions& options,
    const std::function<void(const engine::PrepareProgress&)>& progress,
    const std::atomic<bool>* cancel) {
  const bool npz = path.size() > 4 && path.substr(path.size() - 4) == ".npz";
  if (npz && engine::isTakeFile(path)) {  // a clip (BVH, AMC) is never read twice for it
    MOJO_ASSIGN_OR_RETURN(auto take, engine::readTake(path));
    return fromTake(std::make_shared<const engine::Take>(std::move(take)), path, model);
  }
  auto doc = std::make_shared<ClipDocument>();
  doc->path = path;
  std::string dataset_error;
  if (readAsDataset(path, doc.get(), &dataset_error)) {
    doc->from_dataset = true;
    MOJO_ASSIGN_OR_RETURN(doc->summary, datasetSummary(path, *doc, model));
  } else {
    MOJO_ASSIGN_OR_RETURN(doc->summary, loadClipWindows(path, model, options, progress, cancel,
                                                        dataset_error, doc.get()));
  }
  MOJO_RETURN_IF_ERROR(checkWindows(path, model.info(), doc.get()));
  computeCanonicalBodies(model.body, doc.get());
  return std::shared_ptr<const ClipDocument>(std::move(doc));
}

}  // namespace mojo::app
