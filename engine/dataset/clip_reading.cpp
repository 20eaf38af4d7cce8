#include "engine/dataset/clip_reading.h"

#include <string>
#include <utility>

#include "engine/io/text_parser.h"
#include "engine/motion/amass_reader.h"
#include "engine/motion/clip_loader.h"
#include "engine/motion/resample.h"

namespace mojo::engine::dataset {
namespace {

bool isAmassPath(const std::string& path) {
  const std::string lower = toLower(path);
  return lower.size() > 4 &&
         (lower.rfind(".npz") == lower.size() - 4 || lower.rfind(".npz.gz") == lower.size() - 7);
}

// An AMASS .npz clip as a Clip of the body it was fitted with; false (w->skip set) on failure.
bool readAmassClip(const BodyModel* amass_model, ClipWork* w, Clip* clip) {
  if (!amass_model) {
    w->skip =
        "unreadable: AMASS .npz clips need --amass-model (the SMPL-X/SMPL-H file they were "
        "fitted with)";
    return false;
  }
  auto motion = readAmass(w->source.path);
  if (!motion.ok()) {
    w->skip = "unreadable: " + motion.error().message();
    return false;
  }
  auto c = amassToClip(*motion, amass_model->restJoints(motion->betas));
  if (!c.ok()) {
    w->skip = "unreadable: " + c.error().message();
    return false;
  }
  *clip = std::move(*c);
  return true;
}

// A BVH or ASF/AMC clip, glitches repaired, with the loader's notes; false (w->skip set) on
// failure.
bool loadMocapClip(const PrepareOptions& options, ClipWork* w, Clip* clip) {
  ClipLoadOptions load;
  load.read.units = options.units;
  load.read.fps = options.source_fps;
  load.repair = true;
  auto loaded = loadClip(w->source.path, load);
  if (!loaded.ok()) {
    w->skip = "unreadable: " + loaded.error().message();
    return false;
  }
  w->notes = loaded->notes;
  *clip = std::move(loaded->clip);
  return true;
}

}  // namespace

void readClip(const PrepareOptions& options, const BodyModel& model, const BodyModel* amass_model,
              ClipWork* w) {
  Clip clip;
  const bool read = isAmassPath(w->source.path) ? readAmassClip(amass_model, w, &clip)
                                                : loadMocapClip(options, w, &clip);
  if (!read) return;
  w->source_fps = clip.fps;
  w->source_frames = clip.numFrames();
  w->first_source_frame = clip.source.first_source_frame;
  auto resampled = resampleClip(clip, {options.fps});
  if (!resampled.ok()) {
    w->skip = "unreadable: " + resampled.error().message();
    return;
  }
  const int frames = resampled->numFrames();
  if (frames < options.minimumClipFrames()) {
    w->skip = "too short: " + std::to_string(frames) + " frames at " + fixed(options.fps, 0) +
              " fps (" + fixed(clip.duration(), 2) + " s); " +
              (options.partial_futures ? "a history needs " : "a window needs ") +
              std::to_string(options.minimumClipFrames());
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

}  // namespace mojo::engine::dataset
