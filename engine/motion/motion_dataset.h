// The MOJO training dataset file (`mojo prepare` writes it, training and evaluation read it): an
// .npz whose member "meta" is a JSON text (format "mojo-dataset", version 1: body model and its
// hash, marker layouts, fps, window lengths, splits, clips with their retargeting statistics,
// skipped clips with reasons, the options used) and whose arrays hold N windows of T frames:
//   markers_<LAYOUT>  [N, T, M, 3] float32  canonical frame, metres (one per layout)
//   joints            [N, T, 22, 3] float32 canonical frame, metres (the SMPL body joints)
//   canonical_rotation [N, 3, 3], canonical_origin [N, 3] float64: canonical = R (world - o),
//                     world = the body model frame turned Z up (canonical_frame.h)
//   betas [N, S], trans [N, T, 3], poses [N, T, 3 J] float32: the fitted body, model frame (Y up)
//   window_clip, window_start [N] int32 (index into meta clips; first frame at the dataset fps)
//   window_source_frames [N, 2] int32 (first and last frame of the source file covered)
//   window_split [N] int32 (index into meta splits), window_mirrored [N] int32 (0/1)
//   window_max_jump [N] float32: largest frame-to-frame marker displacement, metres
//   window_max_accel [N] float32: largest marker second difference, metres per frame^2
// Optional (written by `mojo prepare` unless --no-sequences; the trainer draws windows at random
// start frames and time scales from them): Q sequences, one per clip and copy (mirrored copies
// are their own sequence), S frames in all, at the dataset fps:
//   sequence_markers_<LAYOUT> [S, M, 3] float32  world (Z up) minus the clip's ground height,
//                     metres: canonical frames are made per drawn window (canonical_frame.h)
//   sequence_joints   [S, 22, 3] float32  the same frame
//   sequence_glitch   [S] int32: 1 where the frame's marker jump from the previous frame or its
//                     second difference exceeds the prepare limits (no window may cover it)
//   sequence_info     [Q, 6] int32: first frame (into S), frames, clip, split, mirrored (0/1),
//                     shape (0: the performer's own fitted body; k >= 1: the k-th shape copy,
//                     the same motion on another training performer's body, `--shape-copies`;
//                     files with 5 columns, before shape copies, read as shape 0)
// numpy reads it: d = np.load(f); json.loads(str(d["meta"])).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "engine/io/error.h"

namespace mojo::engine {

class NpzFile;

struct DatasetLayout {
  std::string name;                  // e.g. "CMU41"
  std::vector<std::string> markers;  // [M] in layout order
};

struct DatasetClip {
  std::string path;        // as given on the command line or found in a folder
  std::string split;       // "train", "validation", "test"
  std::string family;      // skeleton family used for retargeting
  int skeleton_group = 0;  // clips of one skeleton (performer) share the fitted shape
  double source_fps = 0;
  int source_frames = 0;
  int frames = 0;                                       // at the dataset fps
  int windows = 0;                                      // unmirrored windows taken from it
  double mean_error = 0, p95_error = 0, max_error = 0;  // metres, retargeting joint residuals
  double stature = 0;                                   // metres, of the fitted body
  double ground = 0;  // metres: the clip's floor height in the world (Z up); canonical z = 0 there
  int refits = 0;
  // Retargeting: per joint (spine1, spine2, spine3, neck) the 95th percentile and maximum bend
  // from rest (degrees) and the share of frames bent beyond 35 degrees while the source's own
  // spine bends less (see spineBendStats); the source's bone-group scales (RetargetBoneGroup).
  std::vector<double> spine_bend_p95, spine_bend_max, spine_bend_over;
  std::vector<double> bone_scales;
};

struct MotionDataset {
  static constexpr int kVersion = 1;
  static constexpr int kMaxShapeCopies = 16;  // sequences' shape copies per clip and copy
  // Metadata.
  std::string body_model;       // path or name
  std::string body_model_hash;  // FNV-1a 64 of the model file, hex
  int num_joints = 0, num_shapes = 0;
  double fps = 15;
  int past_frames = 15, future_frames = 45;
  int stride = 60;
  std::vector<DatasetLayout> layouts;
  std::vector<std::string> joint_names;  // the 22 body joints
  std::vector<std::string> splits = {"train", "validation", "test"};
  std::string options_json = "{}";  // the options used (a JSON object text)
  std::vector<DatasetClip> clips;
  std::vector<std::pair<std::string, std::string>> skipped;  // (clip, reason)
  std::string created_by;
  // Windows.
  std::vector<std::vector<float>> markers;  // per layout [N * T * M * 3]
  std::vector<float> joints;                // [N * T * 22 * 3]
  std::vector<double> canonical_rotation;   // [N * 9] row-major
  std::vector<double> canonical_origin;     // [N * 3]
  std::vector<float> betas, trans, poses;   // [N * S], [N * T * 3], [N * T * 3 J]
  std::vector<std::int32_t> window_clip, window_start, window_source_frames, window_split,
      window_mirrored;
  std::vector<float> window_max_jump, window_max_accel;
  // Sequences (optional: empty when the file has none).
  struct Sequence {
    int first = 0, frames = 0, clip = 0, split = 0;
    bool mirrored = false;
    int shape = 0;  // 0: the performer's own body; k >= 1: shape copy k (another body)
  };
  std::vector<Sequence> sequences;
  std::vector<std::vector<float>> sequence_markers;  // per layout [S * M * 3]
  std::vector<float> sequence_joints;                // [S * 22 * 3]
  std::vector<std::int32_t> sequence_glitch;         // [S]

  int windowFrames() const { return past_frames + future_frames; }
  int numWindows() const { return static_cast<int>(window_clip.size()); }
  bool hasSequences() const { return !sequences.empty(); }
  int sequenceFrames() const { return static_cast<int>(sequence_glitch.size()); }
  int layoutIndex(const std::string& name) const;  // -1 when absent
  int splitIndex(const std::string& name) const;   // -1 when absent
  // Checks that every array has the size the metadata implies.
  Status validate() const;
};

Status writeMotionDataset(const MotionDataset& dataset, const std::string& path);  // atomic
Expected<MotionDataset> readMotionDataset(const std::string& path);
// The same from an archive already read (`path` names it in messages; fuzzing, tests).
Expected<MotionDataset> motionDatasetFromNpz(const NpzFile& npz, const std::string& path);

// FNV-1a 64-bit of bytes, as 16 hex digits.
std::string fnv1a64Hex(const std::string& bytes);

}  // namespace mojo::engine
