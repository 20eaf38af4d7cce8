// BVH writer: the clip's skeleton and channel layout, in the clip's source units by default.
// Reading the written file gives the same skeleton and poses (round trip within 1e-9).
#pragma once

#include <string>

#include "engine/io/error.h"
#include "engine/motion/clip.h"

namespace mojo::engine {

struct BvhWriteOptions {
  double metres_per_unit = 0;  // 0: the clip's source unit (metres if it has none)
  int precision = 10;          // significant digits of every number
  Status validate() const;
};

std::string formatBvh(const Clip& clip, const BvhWriteOptions& options = {});
// Writes atomically (temporary file + rename).
Status writeBvh(const Clip& clip, const std::string& path, const BvhWriteOptions& options = {});

}  // namespace mojo::engine
