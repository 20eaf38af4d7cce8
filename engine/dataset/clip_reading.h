// `mojo prepare`'s first stage for one clip: read (BVH, ASF/AMC, AMASS), repaired, resampled to
// the dataset rate, and its retargeting targets computed.
#pragma once

#include "engine/body/body_model.h"
#include "engine/dataset/clip_work.h"
#include "engine/fit/dataset_builder.h"

namespace mojo::engine::dataset {

// Fills w's source fields, targets and signature, or sets w->skip with the reason.
// amass_model: the body AMASS .npz clips were fitted with (null: such clips are skipped).
void readClip(const PrepareOptions& options, const BodyModel& model, const BodyModel* amass_model,
              ClipWork* w);

}  // namespace mojo::engine::dataset
