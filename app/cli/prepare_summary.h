// The summary `mojo prepare` prints once a dataset is written: windows per split, then per
// source folder the retargeting accuracy, statures, ground, smoothness and body deformation of
// the ground truth, the spine and neck bends, one line per performer's skeleton, and the
// skipped clips by reason.
#pragma once

#include <string>

#include "engine/motion/motion_dataset.h"

namespace mojo::app {

// `seconds`: the time the preparation took; `out`: the file written.
void printPrepareSummary(const engine::MotionDataset& d, double seconds, const std::string& out);

}  // namespace mojo::app
