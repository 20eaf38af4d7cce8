// Loading any supported mocap file into a Clip: BVH, ASF/AMC (by extension, gzip-transparent),
// with the true frame rate applied and quirks detected (not repaired unless asked).
#pragma once

#include <string>
#include <vector>

#include "engine/io/error.h"
#include "engine/motion/clip.h"
#include "engine/motion/glitches.h"
#include "engine/motion/motion_read_options.h"

namespace mojo::engine {

struct LoadedClip {
  Clip clip;
  std::vector<Glitch> glitches;    // detected in the file as read
  std::vector<std::string> notes;  // frame-rate corrections, repairs, skipped members
};

struct ClipLoadOptions {
  MotionReadOptions read;
  GlitchOptions glitch;
  bool repair = false;  // apply `repairs` to the detected glitches
  RepairOptions repairs;
  Status validate() const;
};

// Formats readable as a skeleton clip: "bvh", "amc". AMASS .npz needs a body model (amassToClip).
Expected<LoadedClip> loadClip(const std::string& path, const ClipLoadOptions& options = {});

}  // namespace mojo::engine
