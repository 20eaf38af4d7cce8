// `mojo prepare`'s final stage: every clip's windows and sequences, in clip order, gathered into
// one MotionDataset with its metadata and the skipped clips' reasons.
#pragma once

#include <vector>

#include "engine/dataset/clip_work.h"
#include "engine/fit/dataset_builder.h"
#include "engine/io/error.h"
#include "engine/motion/motion_dataset.h"

namespace mojo::engine::dataset {

// statures: metres, per skeleton group. Moves the sequences out of `work` (clears them).
Expected<MotionDataset> assembleDataset(const PrepareInputs& in, const PrepareOptions& options,
                                        std::vector<ClipWork>* work,
                                        const std::vector<double>& statures);

}  // namespace mojo::engine::dataset
