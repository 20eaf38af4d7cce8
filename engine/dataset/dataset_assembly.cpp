#include "engine/dataset/dataset_assembly.h"

#include <string>
#include <utility>

#include "engine/body/smpl_skeleton.h"

namespace mojo::engine::dataset {
namespace {

// The dataset's metadata: body, rates, window shape, layouts, joint names, options.
MotionDataset datasetHeader(const PrepareInputs& in, const PrepareOptions& options) {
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
                       in.model->arrays().joint_names.begin() + kBodyJoints);
  d.options_json = options.toJson();
  d.markers.resize(in.layouts.size());
  if (options.sequences) d.sequence_markers.resize(in.layouts.size());
  return d;
}

std::string droppedWindowsNote(const PrepareOptions& options, int dropped) {
  return "glitches: " + std::to_string(dropped) + " window(s) dropped (a marker jump above " +
         fixed(options.max_marker_jump, 2) + " m per frame or a second difference above " +
         fixed(options.max_marker_accel, 2) + " m per frame^2)";
}

// One kept clip's record (its windows are counted by appendWindows). stature: metres.
DatasetClip clipRecord(const ClipWork& w, double stature) {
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
  c.stature = stature;
  c.refits = w.fit.refits;
  c.ground = w.ground;
  for (const auto& b : spineBendStats(w.fit.poses, w.targets.source_spine_bend)) {
    c.spine_bend_p95.push_back(b.p95);
    c.spine_bend_max.push_back(b.max);
    c.spine_bend_over.push_back(b.share_over);
  }
  c.bone_scales = w.targets.scales;
  return c;
}

// Appends w's windows to d; c->windows counts the original (not mirrored) ones.
void appendWindows(const ClipWork& w, int clip_index, DatasetClip* c, MotionDataset* d) {
  for (auto& win : w.windows) {
    if (!win.mirrored) ++c->windows;
    for (std::size_t l = 0; l < win.markers.size(); ++l)
      d->markers[l].insert(d->markers[l].end(), win.markers[l].begin(), win.markers[l].end());
    d->joints.insert(d->joints.end(), win.joints.begin(), win.joints.end());
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) d->canonical_rotation.push_back(win.frame.rotation(r, k));
    for (int k = 0; k < 3; ++k) d->canonical_origin.push_back(win.frame.origin[k]);
    for (double b : w.fit.betas) d->betas.push_back(float(b));
    d->trans.insert(d->trans.end(), win.trans.begin(), win.trans.end());
    d->poses.insert(d->poses.end(), win.poses.begin(), win.poses.end());
    d->window_clip.push_back(clip_index);
    d->window_start.push_back(win.start);
    d->window_source_frames.push_back(win.source_first);
    d->window_source_frames.push_back(win.source_last);
    d->window_split.push_back(d->splitIndex(w.split));
    d->window_mirrored.push_back(win.mirrored ? 1 : 0);
    d->window_max_jump.push_back(win.max_jump);
    d->window_max_accel.push_back(win.max_accel);
  }
}

void appendSequences(const ClipWork& w, int clip_index, MotionDataset* d) {
  for (auto& q : w.sequences) {
    MotionDataset::Sequence seq;
    seq.first = d->sequenceFrames();
    seq.frames = static_cast<int>(q.glitch.size());
    seq.clip = clip_index;
    seq.split = d->splitIndex(w.split);
    seq.mirrored = q.mirrored;
    seq.shape = q.shape;
    for (std::size_t l = 0; l < q.markers.size(); ++l)
      d->sequence_markers[l].insert(d->sequence_markers[l].end(), q.markers[l].begin(),
                                    q.markers[l].end());
    d->sequence_joints.insert(d->sequence_joints.end(), q.joints.begin(), q.joints.end());
    d->sequence_glitch.insert(d->sequence_glitch.end(), q.glitch.begin(), q.glitch.end());
    d->sequences.push_back(seq);
  }
}

}  // namespace

Expected<MotionDataset> assembleDataset(const PrepareInputs& in, const PrepareOptions& options,
                                        std::vector<ClipWork>* work,
                                        const std::vector<double>& statures) {
  MotionDataset d = datasetHeader(in, options);
  for (auto& w : *work) {
    if (!w.skip.empty()) {
      d.skipped.emplace_back(w.source.path, w.skip);
      continue;
    }
    if (w.dropped_windows > 0)
      d.skipped.emplace_back(w.source.path, droppedWindowsNote(options, w.dropped_windows));
    DatasetClip c = clipRecord(w, statures[w.group]);
    const int clip_index = static_cast<int>(d.clips.size());
    appendWindows(w, clip_index, &c, &d);
    appendSequences(w, clip_index, &d);
    w.sequences.clear();
    d.clips.push_back(std::move(c));
  }
  MOJO_RETURN_IF_ERROR(d.validate());
  return d;
}

}  // namespace mojo::engine::dataset
