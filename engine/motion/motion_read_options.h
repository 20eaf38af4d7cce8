// Options shared by the mocap readers (BVH, ASF/AMC, AMASS) and the clip loader.
#pragma once

#include <string>

#include "engine/io/error.h"

namespace mojo::engine {

struct MotionReadOptions {
  std::string units = "auto";    // auto | m | cm | mm | inch | cmu | <metres per file unit>
  double fps = 0;                // > 0: the true frame rate, overriding header and tables
  bool look_up_true_fps = true;  // consult MANIFEST.csv and the CMU trial index near the file
  std::string cmu_index;         // cmu_trials_index.csv; "" = look for cmu_index/ near the file
  std::string asf;               // skeleton for an .amc file; "" = find the .asf beside it
  long max_frames = 10000000;    // refuse files declaring more frames than this

  Status validate() const;
};

}  // namespace mojo::engine
