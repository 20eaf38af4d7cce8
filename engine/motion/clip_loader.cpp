#include "engine/motion/clip_loader.h"

#include <cstdio>

#include "engine/io/file_io.h"
#include "engine/motion/asf_amc_reader.h"
#include "engine/motion/bvh_reader.h"
#include "engine/motion/frame_rate_table.h"

namespace mojo::engine {

Status ClipLoadOptions::validate() const {
  MOJO_RETURN_IF_ERROR(read.validate());
  MOJO_RETURN_IF_ERROR(glitch.validate());
  return Status::Ok();
}

Expected<LoadedClip> loadClip(const std::string& path, const ClipLoadOptions& options) {
  MOJO_RETURN_IF_ERROR(options.validate());
  std::string ext = formatExtension(path);
  LoadedClip out;
  if (ext == "bvh") {
    MOJO_ASSIGN_OR_RETURN(out.clip, readBvh(path, options.read));
  } else if (ext == "amc") {
    MOJO_ASSIGN_OR_RETURN(out.clip, readAmc(path, options.read));
  } else if (ext == "npz") {
    return fileError(path, 0,
                     "an AMASS .npz holds body-model parameters, not a skeleton: it needs a "
                     "body model to become a clip");
  } else {
    return fileError(
        path, 0,
        "unknown motion format '" + ext + "' (expected .bvh, .amc or .npz, optionally .gz)");
  }
  Clip& clip = out.clip;
  if (options.read.fps > 0) {
    if (clip.fps != options.read.fps) {
      char buf[120];
      std::snprintf(buf, sizeof(buf), "frame rate %.6g fps given (file: %.6g)", options.read.fps,
                    clip.fps);
      out.notes.push_back(buf);
    }
    clip.fps = options.read.fps;
    clip.source.fps_origin = "given";
  } else if (options.read.look_up_true_fps) {
    if (auto rate = findTrueFrameRate(path, options.read.cmu_index)) {
      if (rate->fps != clip.fps) {
        char buf[200];
        std::snprintf(buf, sizeof(buf), "true frame rate %.6g fps from %s (the file says %.6g)",
                      rate->fps, rate->origin.c_str(), clip.fps);
        out.notes.push_back(buf);
      }
      clip.fps = rate->fps;
      clip.source.fps_origin = rate->origin;
    }
  }
  out.glitches = detectGlitches(clip, options.glitch);
  if (options.repair) {
    for (std::string& line : repairGlitches(&clip, out.glitches, options.repairs)) {
      out.notes.push_back(std::move(line));
    }
  }
  MOJO_RETURN_IF_ERROR(clip.validate());
  return out;
}

}  // namespace mojo::engine
