// Length units of mocap files: parsing a user's choice and detecting them from skeleton size.
#pragma once

#include <string>

#include "engine/io/error.h"

namespace mojo::engine {

// One CMU/Acclaim ASF length unit (":units length 0.45"): 1/0.45 inch in metres.
constexpr double kCmuUnitMetres = 0.0254 / 0.45;

struct LengthUnit {
  double metres_per_unit = 1.0;
  std::string name;  // "m", "cm", "mm", "inch", "CMU ASF units (0.056444 m)", "0.01 m"
};

// "auto" is not accepted here. Accepts m, cm, mm, inch|in, cmu, or a number of metres per unit.
Expected<LengthUnit> parseLengthUnit(const std::string& text);

// Guesses the unit from the largest extent of a rest-pose human skeleton in file units, assuming
// an adult or child of 0.8 - 2.6 m. Fails with the extent in the message when nothing fits.
Expected<LengthUnit> detectLengthUnit(double rest_extent_file_units);

}  // namespace mojo::engine
