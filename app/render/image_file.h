// PNG (and any format OpenImageIO writes) for RGBA images: atomic writes (temporary file, then
// rename), reads for golden-image comparisons.
#pragma once

#include <string>

#include "app/render/renderer.h"
#include "engine/io/error.h"

namespace mojo::app {

engine::Status writeImage(const std::string& path, const RgbaImage& image);
engine::Expected<RgbaImage> readImage(const std::string& path);

struct ImageDifference {
  double mean_abs = 0;       // mean |a - b| over all channels, 0..255
  double fraction_over = 0;  // of pixels whose largest channel difference exceeds `threshold`
  int max_abs = 0;           // 0..255
  RgbaImage diff;            // |a - b| x 4, alpha 255
};
// Images of equal size only (an Error otherwise).
engine::Expected<ImageDifference> compareImages(const RgbaImage& a, const RgbaImage& b,
                                                int threshold = 16);

}  // namespace mojo::app
