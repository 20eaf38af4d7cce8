// Biovision BVH reader: any channel and rotation order, End Sites, LF/CRLF/tabs, units given or
// detected. Frame rate = 1 / Frame Time (snapped to a whole number when within 0.05 %).
#pragma once

#include <string>

#include "engine/io/error.h"
#include "engine/motion/clip.h"
#include "engine/motion/motion_read_options.h"

namespace mojo::engine {

Expected<Clip> readBvh(const std::string& path, const MotionReadOptions& options = {});
// Parses BVH text; `name` is used in error messages ("name:line: ...").
Expected<Clip> parseBvh(const std::string& text, const std::string& name,
                        const MotionReadOptions& options = {});

// Snaps a rate computed from a frame time to a whole number when within 0.05 % of one.
double snapFrameRate(double fps);

}  // namespace mojo::engine
