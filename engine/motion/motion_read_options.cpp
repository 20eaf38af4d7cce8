#include "engine/motion/motion_read_options.h"

#include <cmath>

#include "engine/motion/units.h"

namespace mojo::engine {

Status MotionReadOptions::validate() const {
  if (units != "auto") {
    auto unit = parseLengthUnit(units);
    if (!unit.ok()) return Error("option units: " + unit.error().message());
  }
  if (!(fps >= 0) || !std::isfinite(fps) || fps > 10000) {
    return Error("option fps: expected 0 (from the file) or a rate in (0, 10000], got " +
                 std::to_string(fps));
  }
  if (max_frames <= 0) return Error("option max_frames must be positive");
  return Status::Ok();
}

}  // namespace mojo::engine
