#include "engine/motion/units.h"

#include <cstdio>

#include "engine/io/text_parser.h"

namespace mojo::engine {

Expected<LengthUnit> parseLengthUnit(const std::string& text) {
  std::string t = toLower(trim(text));
  if (t == "m" || t == "metre" || t == "meter" || t == "metres") return LengthUnit{1.0, "m"};
  if (t == "cm") return LengthUnit{0.01, "cm"};
  if (t == "mm") return LengthUnit{0.001, "mm"};
  if (t == "inch" || t == "in" || t == "inches") return LengthUnit{0.0254, "inch"};
  if (t == "cmu" || t == "asf") return LengthUnit{kCmuUnitMetres, "CMU ASF units (0.056444 m)"};
  double v = 0;
  if (parseDouble(t, &v) && v > 0) return LengthUnit{v, t + " m"};
  return Error("unknown length unit '" + text +
               "' (expected m, cm, mm, inch, cmu or a number of metres per unit)");
}

Expected<LengthUnit> detectLengthUnit(double extent) {
  if (extent >= 0.5 && extent < 3.0) return LengthUnit{1.0, "m"};
  if (extent >= 14.0 && extent < 48.0) {
    return LengthUnit{kCmuUnitMetres, "CMU ASF units (0.056444 m)"};
  }
  if (extent >= 48.0 && extent < 115.0) return LengthUnit{0.0254, "inch"};
  if (extent >= 115.0 && extent < 300.0) return LengthUnit{0.01, "cm"};
  if (extent >= 800.0 && extent < 3000.0) return LengthUnit{0.001, "mm"};
  char buf[160];
  std::snprintf(buf, sizeof(buf),
                "cannot detect the length unit: the rest skeleton spans %.4g file units, which "
                "fits no human in m, CMU units, inch, cm or mm; pass the unit (--units)",
                extent);
  return Error(buf);
}

}  // namespace mojo::engine
