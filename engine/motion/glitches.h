// Known defects of real mocap files (the cgspeed CMU conversions of ../shared/data/mocap and
// similar): a synthetic T-pose in frame 0, leading frames with the root at the origin or otherwise
// corrupt, and single-frame root jumps. Detection reports them; repair trims or interpolates.
#pragma once

#include <string>
#include <vector>

#include "engine/io/error.h"
#include "engine/motion/clip.h"

namespace mojo::engine {

enum class GlitchKind { kSyntheticTPose, kRootAtOrigin, kLeadingCorruption, kRootJump };

struct Glitch {
  GlitchKind kind;
  int first_frame = 0;  // inclusive, clip frames
  int last_frame = 0;   // inclusive
  std::string description;
  bool spike = false;  // kRootJump: out and straight back, so one bad frame to interpolate
};

const char* glitchKindName(GlitchKind kind);  // "synthetic T-pose", ...

struct GlitchOptions {
  double max_root_speed = 10.0;         // m/s; a faster root step is a jump (sprinters reach ~10)
  double leading_window_seconds = 1.0;  // leading corruption is searched for in this window
  Status validate() const;
};

std::vector<Glitch> detectGlitches(const Clip& clip, const GlitchOptions& options = {});

struct RepairOptions {
  bool trim_tpose = true;         // drop a synthetic T-pose frame 0
  bool trim_leading = true;       // drop leading corrupt / root-at-origin frames
  bool interpolate_jumps = true;  // replace spike frames by their neighbours' mean
};

// Applies the repairs to `clip` for the given glitches; returns one line per action taken.
std::vector<std::string> repairGlitches(Clip* clip, const std::vector<Glitch>& glitches,
                                        const RepairOptions& options = {});

}  // namespace mojo::engine
