// What a network predicts each frame (its "representation", docs/method.md section 8): a marker
// layout's markers ("CMU41", "SSM2_67": D = 3 M), the 22 body joints ("joints": D = 66), or both
// ("joints+CMU41": the joints first, then the markers). The one parser of these names; the
// values a frame for a dataset come from the dataset's layout.
#pragma once

#include <string>

#include "engine/io/error.h"
#include "engine/motion/motion_dataset.h"

namespace mojo::engine {

struct Representation {
  bool joints = false;  // the 22 body joints (66 values) first
  std::string layout;   // a marker layout's name, "" for joints only

  bool jointsOnly() const { return joints && layout.empty(); }
  bool markersOnly() const { return !joints && !layout.empty(); }
  std::string name() const;  // as written: "joints", "CMU41", "joints+CMU41"

  // "joints", "joints+LAYOUT" or "LAYOUT" (any non-empty layout name; whether the dataset or
  // model has it is checked where it is used).
  static Expected<Representation> parse(const std::string& name);
  // parse() for names already checked (model metadata): an invalid name reads as a layout of
  // that name, refused later where the layout is looked up.
  static Representation named(const std::string& name);
  // The dataset's layout index (-1 for joints only); an error naming the layouts it has.
  Expected<int> layoutIn(const MotionDataset& dataset) const;
  // Values a frame: 66 for the joints plus 3 per marker of the dataset's layout.
  Expected<int> dims(const MotionDataset& dataset) const;
};

}  // namespace mojo::engine
