// A take (docs/studio.md, "Make a take"): a clip up to a start frame followed by the futures a
// person or a rule chose, one body moving through the world. Written by `mojo continue` and the
// Studio (Ctrl+S), read by `mojo export`, the Studio (Open) and tests. The file is an .npz:
//   meta           JSON text: format "mojo-take", version 1, fps, body_model_hash, layout, and
//                  how the take was made (clip, from, model, model_hash, options, one entry per
//                  kept future in "steps": seed, sample, rule, score)
//   joints         [T, 22, 3] float32  the fitted bodies' 22 SMPL body joints, world metres, Y up,
//                  the floor at y = 0 (the body model frame, as the Studio and exports show it)
//   markers        [T, M, 3]  float32  the bodies' markers of `layout`, the same frame
//   poses, trans   [T, 3J], [T, 3] float32  the bodies: axis-angles and translation, the same
//                  frame (the body model frame: translation added last, the root about J0)
//   betas          [S] float64 the one shape of every frame
//   source_frames  [] int32  frames 0 .. source_frames - 1 are the clip's (retargeted)
//   seams          [N] int32  the first frame of each kept future, ascending, source_frames first
//   marker_names   [M]
// Every array is checked on reading (types, shapes against each other, finite values, seams
// inside the take), and errors name the file and the member.
#pragma once

#include <string>
#include <vector>

#include "engine/body/body_model.h"
#include "engine/body/smpl_skeleton.h"
#include "engine/export/gltf_writer.h"
#include "engine/io/error.h"

namespace mojo::engine {

class NpzFile;

struct Take {
  static constexpr int kVersion = 1;
  static constexpr int kMaxFrames = 15 * 3600 * 4;  // four hours at 15 fps
  double fps = 15;
  std::string body_model_hash;            // the body the poses are of ("" when unknown)
  std::string layout;                     // the markers' layout ("CMU41")
  std::vector<std::string> marker_names;  // [M]
  std::vector<float> joints;              // [T * 22 * 3]
  std::vector<float> markers;             // [T * M * 3]
  std::vector<float> poses;               // [T * 3J]
  std::vector<float> trans;               // [T * 3]
  std::vector<double> betas;              // [S]
  int source_frames = 0;
  std::vector<int> seams;
  std::string meta_json = "{}";  // the whole meta object (format, version, fps, ... included)

  int frames() const { return static_cast<int>(trans.size() / 3); }
  int numMarkers() const { return static_cast<int>(marker_names.size()); }
  int numBodyJoints() const {
    return frames() > 0 ? static_cast<int>(poses.size()) / (3 * frames()) : 0;
  }
  // The body of frame f (0 <= f < frames()), with the take's shape.
  BodyPose bodyAt(int f) const;
  const float* jointsAt(int f) const {
    return joints.data() + static_cast<std::size_t>(f) * kBodyJointValues;
  }
  const float* markersAt(int f) const {
    return markers.data() + static_cast<std::size_t>(f) * numMarkers() * 3;
  }
  // Drops every frame from `frame` on (and the seams there and after).
  void truncate(int frame);
  // Every array consistent with the others, finite, seams ascending inside (0, frames()).
  Status validate() const;
};

// The take as glTF motion (engine/export/gltf_writer.h): the clip's frames as the history and, when
// the take goes on, the kept futures as one sample named "take" (its animation: the whole take).
GltfMotion takeMotion(const Take& take);

NpzFile takeNpz(const Take& take);
Status writeTake(const Take& take, const std::string& path);  // atomic
// `name` names the file in messages.
Expected<Take> takeFromNpz(const NpzFile& npz, const std::string& name);
Expected<Take> readTake(const std::string& path);
// Whether `path` is a take file: an npz whose meta says format "mojo-take" (a clip, prediction or
// dataset .npz is not), whatever its name. Reads the file; false when it cannot be read.
bool isTakeFile(const std::string& path);

}  // namespace mojo::engine
