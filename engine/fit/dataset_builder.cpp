#include "engine/fit/dataset_builder.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>

#include "engine/body/body_mirror.h"
#include "engine/body/body_model_file.h"
#include "engine/body/smpl_skeleton.h"
#include "engine/dataset/clip_reading.h"
#include "engine/dataset/clip_work.h"
#include "engine/dataset/dataset_assembly.h"
#include "engine/dataset/window_cutting.h"
#include "engine/motion/units.h"
#include "engine/util/thread_pool.h"

// prepareDataset's stages: the inputs checked, clips classified (split, duplicates), then on the
// thread pool 1. every clip read (engine/dataset/clip_reading.h), 2. one shape per skeleton,
// 3. every clip retargeted and cut into windows (engine/dataset/window_cutting.h), 4. with
// --shape-copies, the kept training clips on other training performers' bodies, and 5. the
// dataset gathered in clip order (engine/dataset/dataset_assembly.h).
namespace mojo::engine {
namespace {

using dataset::ClipWork;
using dataset::fixed;

// Stature (metres): the vertical extent of the shaped rest body (the model frame is Y up).
double stature(const BodyModel& model, const std::vector<double>& betas) {
  BodyPose rest = model.restPose();
  for (std::size_t s = 0; s < betas.size() && s < rest.betas.size(); ++s) rest.betas[s] = betas[s];
  auto body = model.evaluate(rest);
  if (!body.ok() || body->vertices.empty()) return 0;
  double lo = 1e9, hi = -1e9;
  for (const auto& v : body->vertices) lo = std::min(lo, v.y()), hi = std::max(hi, v.y());
  return hi - lo;
}

Status checkInputs(const PrepareInputs& in, const PrepareOptions& options) {
  MOJO_RETURN_IF_ERROR(options.validate());
  MOJO_RETURN_IF_ERROR(in.split.validate());
  if (!in.model) return Error("prepare: no body model");
  if (in.model->numJoints() < kBodyJoints)
    return Error("prepare: the body model needs the 22 body joints");
  if (in.layouts.empty()) return Error("prepare: at least one marker layout is needed");
  for (const auto* l : in.layouts) MOJO_RETURN_IF_ERROR(l->validateFor(*in.model));
  if (in.clips.empty()) return Error("prepare: no clips");
  return Status::Ok();
}

// Splits and duplicates, in sorted order (the first take of a recording wins).
std::vector<ClipWork> classifyClips(const PrepareInputs& in) {
  std::vector<ClipWork> work(in.clips.size());
  std::map<std::string, std::string> takes;
  for (std::size_t i = 0; i < in.clips.size(); ++i) {
    ClipWork& w = work[i];
    w.source = in.clips[i];
    auto decision = in.split.classify(w.source.path);
    w.split = decision.split;
    if (w.split.empty()) {
      w.skip = "excluded: " + decision.reason;
      continue;
    }
    auto dup = w.source.manifest.find("duplicate_of");
    if (dup != w.source.manifest.end() && !dup->second.empty()) {
      w.skip = "duplicate: of " + dup->second + " (MANIFEST.csv)";
      continue;
    }
    const std::string take = takeIdentity(w.source.path);
    if (!take.empty()) {
      auto [it, fresh] = takes.emplace(take, w.source.path);
      if (!fresh) w.skip = "duplicate: the same take as " + it->second;
    }
  }
  return work;
}

// The thread pool, the serialised progress reports and the cancel flag the stages share.
class StageRunner {
 public:
  StageRunner(int threads, const std::function<void(const PrepareProgress&)>& progress,
              const std::atomic<bool>* cancel)
      : pool_(threads), progress_(progress), cancel_(cancel) {}

  bool cancelled() const { return cancel_ && cancel_->load(); }
  void parallelFor(std::size_t n, const std::function<void(std::size_t)>& fn) {
    pool_.parallelFor(n, fn);
  }
  void setSkipped(int skipped) {
    std::lock_guard<std::mutex> lock(mutex_);
    state_.skipped = skipped;
  }
  // One item of `stage` done.
  void report(const std::string& stage, int total, int skipped_delta, int windows_delta) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (state_.stage != stage) state_.stage = stage, state_.done = 0;
    state_.total = total;
    ++state_.done;
    state_.skipped += skipped_delta;
    state_.windows += windows_delta;
    if (progress_) progress_(state_);
  }

 private:
  ThreadPool pool_;
  std::mutex mutex_;
  PrepareProgress state_;
  const std::function<void(const PrepareProgress&)>& progress_;
  const std::atomic<bool>* cancel_;
};

// Runs fn; an exception skips the clip with its message.
void guarded(ClipWork* w, const std::function<void()>& fn) {
  try {
    fn();
  } catch (const std::exception& e) {
    w->skip = std::string("internal error: ") + e.what();
  }
}

// 1. Read every clip not skipped yet; returns those (some skipped while reading).
std::vector<ClipWork*> readClips(const PrepareInputs& in, const PrepareOptions& options,
                                 const BodyModel* amass_model, std::vector<ClipWork>* work,
                                 StageRunner* run) {
  std::vector<ClipWork*> active;
  int skipped_before = 0;
  for (auto& w : *work) w.skip.empty() ? active.push_back(&w) : (void)++skipped_before;
  run->setSkipped(skipped_before);
  run->parallelFor(active.size(), [&](std::size_t i) {
    if (!run->cancelled())
      guarded(active[i], [&] { dataset::readClip(options, *in.model, amass_model, active[i]); });
    run->report("reading", static_cast<int>(active.size()), active[i]->skip.empty() ? 0 : 1, 0);
  });
  return active;
}

// Per skeleton group (performer): the fitted shape, its stature (metres) or why it failed.
struct GroupShapes {
  std::vector<std::vector<double>> shapes;
  std::vector<std::string> errors;
  std::vector<double> statures;
};

// Why a performer's fitted shape cannot be trusted, or "": two or more bone-group scales of
// its skeleton at the fit's lower bound (scale 1 + ScaledTargets::min_delta). Shrinking the
// source's bones and the body together fits as well as neither, so such a fit has slid along
// that ambiguity (SNU's boxing rig: a 1.14 m body for a 1.72 m skeleton) instead of finding the
// performer's proportions.
std::string degenerateScales(const std::vector<double>& scales) {
  const double floor = 1.0 + ScaledTargets().min_delta + 0.005;
  std::string at;
  int count = 0;
  for (std::size_t g = 0; g < scales.size(); ++g) {
    if (scales[g] > floor) continue;
    ++count;
    at += (at.empty() ? "" : ", ") + std::string(retargetBoneGroupName(static_cast<int>(g))) + " " +
          fixed(scales[g], 2);
  }
  if (count < 2) return "";
  return "degenerate: the source's bone-group scales at their lower bound (" + at +
         ") with the body shrunk to match";
}

// 2. One shape per skeleton (performer), from frames of all its clips; sets each clip's group.
GroupShapes fitGroupShapes(const PrepareInputs& in, const PrepareOptions& options,
                           const std::vector<ClipWork*>& active, StageRunner* run) {
  std::map<std::string, int> group_of;
  std::vector<std::vector<ClipWork*>> groups;
  for (auto* w : active) {
    if (!w->skip.empty()) continue;
    auto [it, fresh] = group_of.emplace(w->signature, static_cast<int>(groups.size()));
    if (fresh) groups.emplace_back();
    w->group = it->second;
    groups[it->second].push_back(w);
  }
  GroupShapes s{std::vector<std::vector<double>>(groups.size()),
                std::vector<std::string>(groups.size()), std::vector<double>(groups.size(), 0)};
  run->parallelFor(groups.size(), [&](std::size_t g) {
    if (!run->cancelled()) {
      try {
        std::vector<RetargetTargets*> clips;
        for (auto* w : groups[g]) clips.push_back(&w->targets);
        auto fitted = fitRetargetShapeAndScales(*in.model, clips, options.retarget);
        if (fitted.ok() && options.refuse_degenerate_shapes &&
            !degenerateScales(fitted->scales).empty()) {
          s.errors[g] = degenerateScales(fitted->scales);
        } else if (fitted.ok()) {
          s.shapes[g] = fitted->betas;
          s.statures[g] = stature(*in.model, fitted->betas);
        } else {
          s.errors[g] = fitted.error().message();
        }
      } catch (const std::exception& e) {
        s.errors[g] = std::string("internal error: ") + e.what();
      }
    }
    run->report("shapes", static_cast<int>(groups.size()), 0, 0);
  });
  return s;
}

// Shape copies: each kept training clip gets the fitted bodies of options.shape_copies other
// performers whose clips are all in the train split (never a validation or test body) and who
// kept at least one clip (a body fitted only to clips skipped afterwards is not lent), spread
// evenly over those performers sorted by stature and rotated by the clip's own group, so that
// different performers' clips borrow different bodies. Fewer when fewer performers exist.
void assignCopyShapes(const PrepareOptions& options, const std::vector<ClipWork*>& active,
                      const GroupShapes& shapes) {
  if (options.shape_copies <= 0 || !options.sequences) return;
  const int groups = static_cast<int>(shapes.shapes.size());
  std::vector<bool> donor(groups, false);
  for (const auto* w : active)
    if (w->group >= 0 && w->skip.empty()) donor[w->group] = true;
  for (int g = 0; g < groups; ++g)
    if (!shapes.errors[g].empty() || shapes.shapes[g].empty()) donor[g] = false;
  for (const auto* w : active)
    if (w->group >= 0 && w->split != "train") donor[w->group] = false;
  std::vector<int> sorted;
  for (int g = 0; g < groups; ++g)
    if (donor[g]) sorted.push_back(g);
  std::stable_sort(sorted.begin(), sorted.end(),
                   [&](int a, int b) { return shapes.statures[a] < shapes.statures[b]; });
  for (auto* w : active) {
    if (!w->skip.empty() || w->split != "train" || w->group < 0) continue;
    std::vector<int> others;
    for (int g : sorted)
      if (g != w->group) others.push_back(g);
    const int n = std::min<int>(options.shape_copies, static_cast<int>(others.size()));
    const int count = static_cast<int>(others.size());
    for (int k = 0; k < n; ++k) {
      const int at = (w->group + static_cast<int>((k + 0.5) * count / n)) % count;
      w->copy_shapes.push_back(shapes.shapes[others[at]]);
    }
  }
}

// One clip's poses of every frame, then its markers and windows; w->skip says why not.
void fitClip(const PrepareInputs& in, const PrepareOptions& options, const std::vector<int>& ids,
             const std::vector<int>* mirror_map, const std::vector<double>& shape, ClipWork* w) {
  auto fit = retargetFrames(*in.model, w->targets, shape, options.retarget);
  if (!fit.ok()) {
    w->skip = "retargeting failed: " + fit.error().message();
    return;
  }
  w->fit = std::move(*fit);
  if (w->fit.mean_error > options.max_mean_error) {
    w->skip = "retargeting error too large: mean " + fixed(1e3 * w->fit.mean_error, 1) +
              " mm (limit " + fixed(1e3 * options.max_mean_error, 1) + " mm)";
    return;
  }
  auto st = dataset::makeWindows(options, in, ids, mirror_map, w);
  if (!st.ok()) {
    w->skip = "retargeting failed: " + st.error().message();
    w->windows.clear();
  } else if (w->windows.empty()) {
    w->skip = "glitches: every window has a marker jump above " +
              fixed(options.max_marker_jump, 2) + " m per frame or a second difference above " +
              fixed(options.max_marker_accel, 2) + " m per frame^2";
  }
}

// 3. Poses of every frame, markers, windows, for every clip whose group has a shape.
void fitClips(const PrepareInputs& in, const PrepareOptions& options,
              const std::vector<ClipWork*>& active, const GroupShapes& shapes,
              const std::vector<int>* mirror_map, StageRunner* run) {
  std::vector<int> ids;
  for (const auto* l : in.layouts)
    ids.insert(ids.end(), l->vertex_ids.begin(), l->vertex_ids.end());
  std::vector<ClipWork*> fitting;
  for (auto* w : active) {
    if (!w->skip.empty()) continue;
    if (!shapes.errors[w->group].empty()) {
      w->skip = "retargeting failed: shape fit: " + shapes.errors[w->group];
      continue;
    }
    fitting.push_back(w);
  }
  run->parallelFor(fitting.size(), [&](std::size_t i) {
    ClipWork* w = fitting[i];
    if (!run->cancelled())
      guarded(w, [&] { fitClip(in, options, ids, mirror_map, shapes.shapes[w->group], w); });
    run->report("fitting", static_cast<int>(fitting.size()), w->skip.empty() ? 0 : 1,
                static_cast<int>(w->windows.size()));
  });
}

// 4. Body-shape copies of the kept training clips (after fitting: only bodies that kept a clip
// are lent).
void copyShapes(const PrepareInputs& in, const PrepareOptions& options,
                const std::vector<ClipWork*>& active, const GroupShapes& shapes,
                const std::vector<int>* mirror_map, StageRunner* run) {
  assignCopyShapes(options, active, shapes);
  std::vector<int> ids;
  for (const auto* l : in.layouts)
    ids.insert(ids.end(), l->vertex_ids.begin(), l->vertex_ids.end());
  std::vector<ClipWork*> copying;
  for (auto* w : active)
    if (w->skip.empty() && !w->copy_shapes.empty()) copying.push_back(w);
  run->parallelFor(copying.size(), [&](std::size_t i) {
    ClipWork* w = copying[i];
    if (!run->cancelled())
      guarded(w, [&] {
        auto st = dataset::makeShapeCopies(options, in, ids, mirror_map, w);
        if (!st.ok()) w->skip = "shape copies failed: " + st.error().message();
      });
    run->report("copies", static_cast<int>(copying.size()), w->skip.empty() ? 0 : 1, 0);
  });
}

}  // namespace

Status PrepareOptions::validate() const {
  if (!(fps >= 1 && fps <= 1000)) return Error("prepare options: fps must be 1 to 1000");
  if (units != "auto" && !parseLengthUnit(units).ok())
    return Error("prepare options: units '" + units +
                 "' (expected auto, m, cm, mm, inch, cmu or metres per unit)");
  if (!(source_fps == 0 || (source_fps >= 1 && source_fps <= 10000)))
    return Error("prepare options: the source fps must be 0 (from the file) or 1 to 10000");
  if (past_frames < 1 || past_frames > 10000 || future_frames < 1 || future_frames > 10000)
    return Error("prepare options: past and future frames must be 1 to 10000");
  if (stride < 0 || stride > 100000) return Error("prepare options: stride must be 0 to 100000");
  if (threads < 0 || threads > 1024) return Error("prepare options: threads must be 0 to 1024");
  if (shape_copies < 0 || shape_copies > MotionDataset::kMaxShapeCopies)
    return Error("prepare options: shape_copies must be 0 to " +
                 std::to_string(MotionDataset::kMaxShapeCopies) + ", not " +
                 std::to_string(shape_copies));
  if (shape_copies > 0 && !sequences)
    return Error("prepare options: shape copies are sequences: they need sequences on");
  if (!(max_mean_error > 0)) return Error("prepare options: max_mean_error must be positive (m)");
  if (!(max_marker_jump > 0)) return Error("prepare options: max_marker_jump must be positive (m)");
  if (!(max_marker_accel > 0))
    return Error("prepare options: max_marker_accel must be positive (m per frame^2)");
  if (ground != "clip" && ground != "recorded")
    return Error("prepare options: ground must be 'clip' or 'recorded', not '" + ground + "'");
  return retarget.validate();
}

std::string PrepareOptions::toJson() const {
  nlohmann::json j;
  j["fps"] = fps;
  j["past_frames"] = past_frames;
  j["future_frames"] = future_frames;
  j["stride"] = windowStride();
  j["mirror"] = mirror;
  j["sequences"] = sequences;
  j["shape_copies"] = shape_copies;
  j["units"] = units;
  j["source_fps"] = source_fps;
  j["amass_model"] = amass_model;
  j["max_mean_error_m"] = max_mean_error;
  j["max_marker_jump_m"] = max_marker_jump;
  j["max_marker_accel_m_per_frame2"] = max_marker_accel;
  j["ground"] = ground;
  j["retarget"] = {{"shape_frames", retarget.shape_frames},
                   {"shape_iterations", retarget.shape_iterations},
                   {"frame_iterations", retarget.frame_iterations},
                   {"pose_prior_weight", retarget.pose_prior_weight},
                   {"shape_prior_weight", retarget.shape_prior_weight},
                   {"refit_error_m", retarget.refit_error}};
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

Expected<MotionDataset> prepareDataset(const PrepareInputs& in, const PrepareOptions& options,
                                       const std::function<void(const PrepareProgress&)>& progress,
                                       const std::atomic<bool>* cancel) {
  MOJO_RETURN_IF_ERROR(checkInputs(in, options));
  std::vector<int> mirror_map;
  if (options.mirror) {
    MOJO_ASSIGN_OR_RETURN(mirror_map, mirrorJointMap(*in.model));
  }
  std::unique_ptr<BodyModel> amass_model;
  if (!options.amass_model.empty()) {
    MOJO_ASSIGN_OR_RETURN(BodyModel m, loadBodyModel(options.amass_model));
    amass_model = std::make_unique<BodyModel>(std::move(m));
  }
  std::vector<ClipWork> work = classifyClips(in);
  StageRunner run(options.threads, progress, cancel);

  const std::vector<ClipWork*> active = readClips(in, options, amass_model.get(), &work, &run);
  if (run.cancelled()) return Error("prepare: cancelled");
  const GroupShapes shapes = fitGroupShapes(in, options, active, &run);
  if (run.cancelled()) return Error("prepare: cancelled");
  fitClips(in, options, active, shapes, options.mirror ? &mirror_map : nullptr, &run);
  if (run.cancelled()) return Error("prepare: cancelled");
  copyShapes(in, options, active, shapes, options.mirror ? &mirror_map : nullptr, &run);
  if (run.cancelled()) return Error("prepare: cancelled");
  return dataset::assembleDataset(in, options, &work, shapes.statures);
}

}  // namespace mojo::engine
