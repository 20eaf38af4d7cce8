#include "engine/fit/dataset_builder.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>

#include "engine/body/body_mirror.h"
#include "engine/body/body_model_file.h"
#include "engine/io/text_parser.h"
#include "engine/motion/amass_reader.h"
#include "engine/motion/canonical_frame.h"
#include "engine/motion/clip_loader.h"
#include "engine/motion/resample.h"
#include "engine/motion/units.h"
#include "engine/util/thread_pool.h"

namespace mojo::engine {
namespace {

// One window's arrays, in the dataset's layout.
struct WindowData {
  std::vector<std::vector<float>> markers;  // per layout [T * M * 3]
  std::vector<float> joints, trans, poses;  // [T * 22 * 3], [T * 3], [T * 3 J]
  CanonicalFrame frame;
  int start = 0, source_first = 0, source_last = 0;
  bool mirrored = false;
  float max_jump = 0, max_accel = 0;
};

// One copy (original or mirrored) of a clip's frames for the dataset's sequences.
struct SequenceWork {
  std::vector<std::vector<float>> markers;  // per layout [F * M * 3], world minus ground
  std::vector<float> joints;                // [F * 22 * 3]
  std::vector<std::int32_t> glitch;         // [F]
  bool mirrored = false;
};

struct ClipWork {
  DiscoveredClip source;
  std::string split;
  std::string skip;  // non-empty: skipped, with this reason
  std::vector<std::string> notes;
  double source_fps = 0;
  int source_frames = 0, first_source_frame = 0;
  RetargetTargets targets;
  std::string signature;
  int group = -1;
  RetargetResult fit;
  std::vector<WindowData> windows;
  std::vector<SequenceWork> sequences;
  int dropped_windows = 0;
  float largest_dropped_jump = 0;
  double ground = 0;
};

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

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

// Reads, repairs and resamples one clip, and computes its retargeting targets.
void readClip(const PrepareOptions& options, const BodyModel& model, const BodyModel* amass_model,
              ClipWork* w) {
  const std::string& path = w->source.path;
  Clip clip;
  const std::string lower = toLower(path);
  if (lower.size() > 4 &&
      (lower.rfind(".npz") == lower.size() - 4 || lower.rfind(".npz.gz") == lower.size() - 7)) {
    if (!amass_model) {
      w->skip =
          "unreadable: AMASS .npz clips need --amass-model (the SMPL-X/SMPL-H file they were "
          "fitted with)";
      return;
    }
    auto motion = readAmass(path);
    if (!motion.ok()) {
      w->skip = "unreadable: " + motion.error().message();
      return;
    }
    auto c = amassToClip(*motion, amass_model->restJoints(motion->betas));
    if (!c.ok()) {
      w->skip = "unreadable: " + c.error().message();
      return;
    }
    clip = std::move(*c);
  } else {
    ClipLoadOptions load;
    load.read.units = options.units;
    load.read.fps = options.source_fps;
    load.repair = true;
    auto loaded = loadClip(path, load);
    if (!loaded.ok()) {
      w->skip = "unreadable: " + loaded.error().message();
      return;
    }
    w->notes = loaded->notes;
    clip = std::move(loaded->clip);
  }
  w->source_fps = clip.fps;
  w->source_frames = clip.numFrames();
  w->first_source_frame = clip.source.first_source_frame;
  auto resampled = resampleClip(clip, {options.fps});
  if (!resampled.ok()) {
    w->skip = "unreadable: " + resampled.error().message();
    return;
  }
  const int frames = resampled->numFrames();
  if (frames < options.windowFrames()) {
    w->skip = "too short: " + std::to_string(frames) + " frames at " + fixed(options.fps, 0) +
              " fps (" + fixed(clip.duration(), 2) + " s); a window needs " +
              std::to_string(options.windowFrames());
    return;
  }
  auto targets = retargetTargets(*resampled, model);
  if (!targets.ok()) {
    w->skip = "cannot retarget: " + targets.error().message();
    return;
  }
  w->targets = std::move(*targets);
  w->signature = skeletonSignature(resampled->skeleton);
}

// Markers of every layout and the 22 joints of each fitted frame, cut into windows.
Status makeWindows(const PrepareOptions& options, const PrepareInputs& in,
                   const std::vector<int>& ids, const std::vector<int>* mirror_map, ClipWork* w) {
  const BodyModel& model = *in.model;
  const int F = static_cast<int>(w->fit.poses.size());
  const int T = options.windowFrames();
  const int J = model.numJoints();
  const Eigen::Matrix3d z_up = yUpToZUp();
  for (int copy = 0; copy < (mirror_map ? 2 : 1); ++copy) {
    // World (Z up) markers and joints per frame.
    std::vector<std::vector<Eigen::Vector3d>> points(F), joints(F);
    std::vector<BodyPose> poses(F);
    for (int f = 0; f < F; ++f) {
      poses[f] = copy == 0 ? w->fit.poses[f] : mirrorPose(model, *mirror_map, w->fit.poses[f]);
      MOJO_ASSIGN_OR_RETURN(auto out, model.evaluateSubset(poses[f], ids));
      for (auto& v : out.vertices) points[f].push_back(z_up * v);
      for (int j = 0; j < 22; ++j) joints[f].push_back(z_up * out.joints[j]);
    }
    if (copy == 0) {
      // The clip's floor: a low percentile of the per-frame lowest marker (robust to a frame or
      // two of glitches below the floor).
      if (options.ground == "clip") {
        std::vector<double> lowest(F);
        for (int f = 0; f < F; ++f) {
          lowest[f] = 1e9;
          for (const auto& p : points[f]) lowest[f] = std::min(lowest[f], p.z());
        }
        std::sort(lowest.begin(), lowest.end());
        w->ground = lowest[static_cast<std::size_t>(0.02 * (F - 1))];
      } else {
        w->ground = 0;
      }
    }
    if (options.sequences) {
      // The whole copy at the dataset rate, ground at z = 0, and its glitch frames (the same
      // limits as the windows below).
      SequenceWork q;
      q.mirrored = copy == 1;
      q.markers.resize(in.layouts.size());
      q.glitch.assign(F, 0);
      const Eigen::Vector3d up_ground(0, 0, w->ground);
      for (int f = 0; f < F; ++f) {
        std::size_t offset = 0;
        for (std::size_t l = 0; l < in.layouts.size(); ++l) {
          for (int m = 0; m < in.layouts[l]->size(); ++m) {
            const Eigen::Vector3d c = points[f][offset + m] - up_ground;
            q.markers[l].insert(q.markers[l].end(), {float(c.x()), float(c.y()), float(c.z())});
          }
          offset += in.layouts[l]->size();
        }
        for (int j = 0; j < 22; ++j) {
          const Eigen::Vector3d c = joints[f][j] - up_ground;
          q.joints.insert(q.joints.end(), {float(c.x()), float(c.y()), float(c.z())});
        }
        for (std::size_t k = 0; k < points[f].size(); ++k) {
          const auto& p = points;
          if (f > 0 && (p[f][k] - p[f - 1][k]).norm() > options.max_marker_jump) q.glitch[f] = 1;
          if (f > 1 && (p[f][k] - 2 * p[f - 1][k] + p[f - 2][k]).norm() > options.max_marker_accel)
            q.glitch[f] = 1;
        }
      }
      w->sequences.push_back(std::move(q));
    }
    for (int start = 0; start + T <= F; start += options.windowStride()) {
      WindowData win;
      win.start = start;
      win.mirrored = copy == 1;
      MOJO_ASSIGN_OR_RETURN(win.frame, canonicalFrameFromHips(joints[start][0], joints[start][1],
                                                              joints[start][2], w->ground));
      const double scale = w->source_fps / options.fps;
      win.source_first = w->first_source_frame + static_cast<int>(std::lround(start * scale));
      win.source_last =
          w->first_source_frame + static_cast<int>(std::lround((start + T - 1) * scale));
      win.markers.resize(in.layouts.size());
      double max_jump = 0, max_accel = 0;
      for (int t = 0; t < T; ++t) {
        const int f = start + t;
        std::size_t offset = 0;
        for (std::size_t l = 0; l < in.layouts.size(); ++l) {
          for (int m = 0; m < in.layouts[l]->size(); ++m) {
            const Eigen::Vector3d c = win.frame.toCanonical(points[f][offset + m]);
            win.markers[l].insert(win.markers[l].end(), {float(c.x()), float(c.y()), float(c.z())});
            const auto& p = points;
            const std::size_t k = offset + m;
            if (t > 0) max_jump = std::max(max_jump, (p[f][k] - p[f - 1][k]).norm());
            if (t > 1)
              max_accel = std::max(max_accel, (p[f][k] - 2 * p[f - 1][k] + p[f - 2][k]).norm());
          }
          offset += in.layouts[l]->size();
        }
        for (int j = 0; j < 22; ++j) {
          const Eigen::Vector3d c = win.frame.toCanonical(joints[f][j]);
          win.joints.insert(win.joints.end(), {float(c.x()), float(c.y()), float(c.z())});
        }
        for (int k = 0; k < 3; ++k) win.trans.push_back(float(poses[f].translation[k]));
        for (int k = 0; k < 3 * J; ++k) win.poses.push_back(float(poses[f].axis_angles[k]));
      }
      win.max_jump = float(max_jump);
      win.max_accel = float(max_accel);
      if (max_jump > options.max_marker_jump || max_accel > options.max_marker_accel) {
        ++w->dropped_windows;
        w->largest_dropped_jump = std::max(w->largest_dropped_jump, win.max_jump);
        continue;
      }
      w->windows.push_back(std::move(win));
    }
  }
  return Status::Ok();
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
  MOJO_RETURN_IF_ERROR(options.validate());
  MOJO_RETURN_IF_ERROR(in.split.validate());
  if (!in.model) return Error("prepare: no body model");
  if (in.model->numJoints() < 22) return Error("prepare: the body model needs the 22 body joints");
  if (in.layouts.empty()) return Error("prepare: at least one marker layout is needed");
  for (const auto* l : in.layouts) MOJO_RETURN_IF_ERROR(l->validateFor(*in.model));
  if (in.clips.empty()) return Error("prepare: no clips");
  std::vector<int> mirror_map;
  if (options.mirror) {
    MOJO_ASSIGN_OR_RETURN(mirror_map, mirrorJointMap(*in.model));
  }
  std::unique_ptr<BodyModel> amass_model;
  if (!options.amass_model.empty()) {
    MOJO_ASSIGN_OR_RETURN(BodyModel m, loadBodyModel(options.amass_model));
    amass_model = std::make_unique<BodyModel>(std::move(m));
  }
  auto cancelled = [&] { return cancel && cancel->load(); };

  // Splits and duplicates, in sorted order (the first take of a recording wins).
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

  ThreadPool pool(options.threads);
  std::mutex mutex;
  PrepareProgress state;
  auto report = [&](const std::string& stage, int total, int skipped_delta, int windows_delta) {
    std::lock_guard<std::mutex> lock(mutex);
    if (state.stage != stage) state.stage = stage, state.done = 0;
    state.total = total;
    ++state.done;
    state.skipped += skipped_delta;
    state.windows += windows_delta;
    if (progress) progress(state);
  };
  auto guarded = [](ClipWork* w, const std::function<void()>& fn) {
    try {
      fn();
    } catch (const std::exception& e) {
      w->skip = std::string("internal error: ") + e.what();
    }
  };

  // 1. Read every clip.
  std::vector<ClipWork*> active;
  int skipped_before = 0;
  for (auto& w : work) w.skip.empty() ? active.push_back(&w) : (void)++skipped_before;
  {
    std::lock_guard<std::mutex> lock(mutex);
    state.skipped = skipped_before;
  }
  pool.parallelFor(active.size(), [&](std::size_t i) {
    if (!cancelled())
      guarded(active[i], [&] { readClip(options, *in.model, amass_model.get(), active[i]); });
    report("reading", static_cast<int>(active.size()), active[i]->skip.empty() ? 0 : 1, 0);
  });
  if (cancelled()) return Error("prepare: cancelled");

  // 2. One shape per skeleton (performer), from frames of all its clips.
  std::vector<std::string> signatures;
  std::map<std::string, int> group_of;
  std::vector<std::vector<ClipWork*>> groups;
  for (auto* w : active) {
    if (!w->skip.empty()) continue;
    auto [it, fresh] = group_of.emplace(w->signature, static_cast<int>(groups.size()));
    if (fresh) groups.emplace_back();
    w->group = it->second;
    groups[it->second].push_back(w);
  }
  std::vector<std::vector<double>> shapes(groups.size());
  std::vector<std::string> shape_errors(groups.size());
  std::vector<double> statures(groups.size(), 0);
  pool.parallelFor(groups.size(), [&](std::size_t g) {
    if (!cancelled()) {
      try {
        std::vector<RetargetTargets*> clips;
        for (auto* w : groups[g]) clips.push_back(&w->targets);
        auto fitted = fitRetargetShapeAndScales(*in.model, clips, options.retarget);
        if (fitted.ok()) {
          shapes[g] = fitted->betas;
          statures[g] = stature(*in.model, fitted->betas);
        } else {
          shape_errors[g] = fitted.error().message();
        }
      } catch (const std::exception& e) {
        shape_errors[g] = std::string("internal error: ") + e.what();
      }
    }
    report("shapes", static_cast<int>(groups.size()), 0, 0);
  });
  if (cancelled()) return Error("prepare: cancelled");

  // 3. Poses of every frame, markers, windows.
  std::vector<int> ids;
  for (const auto* l : in.layouts)
    ids.insert(ids.end(), l->vertex_ids.begin(), l->vertex_ids.end());
  std::vector<ClipWork*> fitting;
  for (auto* w : active) {
    if (!w->skip.empty()) continue;
    if (!shape_errors[w->group].empty()) {
      w->skip = "retargeting failed: shape fit: " + shape_errors[w->group];
      continue;
    }
    fitting.push_back(w);
  }
  pool.parallelFor(fitting.size(), [&](std::size_t i) {
    ClipWork* w = fitting[i];
    if (!cancelled()) {
      guarded(w, [&] {
        auto fit = retargetFrames(*in.model, w->targets, shapes[w->group], options.retarget);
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
        auto st = makeWindows(options, in, ids, options.mirror ? &mirror_map : nullptr, w);
        if (!st.ok()) {
          w->skip = "retargeting failed: " + st.error().message();
          w->windows.clear();
        } else if (w->windows.empty()) {
          w->skip = "glitches: every window has a marker jump above " +
                    fixed(options.max_marker_jump, 2) +
                    " m per frame or a second difference above " +
                    fixed(options.max_marker_accel, 2) + " m per frame^2";
        }
      });
    }
    report("fitting", static_cast<int>(fitting.size()), w->skip.empty() ? 0 : 1,
           static_cast<int>(w->windows.size()));
  });
  if (cancelled()) return Error("prepare: cancelled");

  // 4. The dataset, in clip order.
  MotionDataset d;
  d.body_model = in.model_path;
  d.body_model_hash = in.model_hash;
  d.num_joints = in.model->numJoints();
  d.num_shapes = in.model->numShapes();
  d.fps = options.fps;
  d.past_frames = options.past_frames;
  d.future_frames = options.future_frames;
  d.stride = options.windowStride();
  for (const auto* l : in.layouts) d.layouts.push_back({l->name, l->names});
  d.joint_names.assign(in.model->arrays().joint_names.begin(),
                       in.model->arrays().joint_names.begin() + 22);
  d.options_json = options.toJson();
  d.markers.resize(in.layouts.size());
  if (options.sequences) d.sequence_markers.resize(in.layouts.size());
  for (auto& w : work) {
    if (!w.skip.empty()) {
      d.skipped.emplace_back(w.source.path, w.skip);
      continue;
    }
    if (w.dropped_windows > 0) {
      d.skipped.emplace_back(w.source.path, "glitches: " + std::to_string(w.dropped_windows) +
                                                " window(s) dropped (a marker jump above " +
                                                fixed(options.max_marker_jump, 2) +
                                                " m per frame or a second difference above " +
                                                fixed(options.max_marker_accel, 2) +
                                                " m per frame^2)");
    }
    DatasetClip c;
    c.path = w.source.path;
    c.split = w.split;
    c.family = w.targets.family;
    c.skeleton_group = w.group;
    c.source_fps = w.source_fps;
    c.source_frames = w.source_frames;
    c.frames = static_cast<int>(w.fit.poses.size());
    c.mean_error = w.fit.mean_error;
    c.p95_error = w.fit.p95_error;
    c.max_error = w.fit.max_error;
    c.stature = statures[w.group];
    c.refits = w.fit.refits;
    c.ground = w.ground;
    for (const auto& b : spineBendStats(w.fit.poses, w.targets.source_spine_bend)) {
      c.spine_bend_p95.push_back(b.p95);
      c.spine_bend_max.push_back(b.max);
      c.spine_bend_over.push_back(b.share_over);
    }
    c.bone_scales = w.targets.scales;
    const int clip_index = static_cast<int>(d.clips.size());
    for (auto& win : w.windows) {
      if (!win.mirrored) ++c.windows;
      for (std::size_t l = 0; l < win.markers.size(); ++l)
        d.markers[l].insert(d.markers[l].end(), win.markers[l].begin(), win.markers[l].end());
      d.joints.insert(d.joints.end(), win.joints.begin(), win.joints.end());
      for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k) d.canonical_rotation.push_back(win.frame.rotation(r, k));
      for (int k = 0; k < 3; ++k) d.canonical_origin.push_back(win.frame.origin[k]);
      for (double b : w.fit.betas) d.betas.push_back(float(b));
      d.trans.insert(d.trans.end(), win.trans.begin(), win.trans.end());
      d.poses.insert(d.poses.end(), win.poses.begin(), win.poses.end());
      d.window_clip.push_back(clip_index);
      d.window_start.push_back(win.start);
      d.window_source_frames.push_back(win.source_first);
      d.window_source_frames.push_back(win.source_last);
      d.window_split.push_back(d.splitIndex(w.split));
      d.window_mirrored.push_back(win.mirrored ? 1 : 0);
      d.window_max_jump.push_back(win.max_jump);
      d.window_max_accel.push_back(win.max_accel);
    }
    for (auto& q : w.sequences) {
      MotionDataset::Sequence seq;
      seq.first = d.sequenceFrames();
      seq.frames = static_cast<int>(q.glitch.size());
      seq.clip = clip_index;
      seq.split = d.splitIndex(w.split);
      seq.mirrored = q.mirrored;
      for (std::size_t l = 0; l < q.markers.size(); ++l)
        d.sequence_markers[l].insert(d.sequence_markers[l].end(), q.markers[l].begin(),
                                     q.markers[l].end());
      d.sequence_joints.insert(d.sequence_joints.end(), q.joints.begin(), q.joints.end());
      d.sequence_glitch.insert(d.sequence_glitch.end(), q.glitch.begin(), q.glitch.end());
      d.sequences.push_back(seq);
    }
    w.sequences.clear();
    d.clips.push_back(std::move(c));
  }
  MOJO_RETURN_IF_ERROR(d.validate());
  return d;
}

}  // namespace mojo::engine
