// `mojo prepare`'s last per-clip stage: markers of every layout and the 22 joints of each
// retargeted frame (and of its mirrored copy), the clip's ground, the whole sequences and the
// windows of past + future frames in their canonical frames.
#pragma once

#include <vector>

#include "engine/dataset/clip_work.h"
#include "engine/fit/dataset_builder.h"
#include "engine/io/error.h"

namespace mojo::engine::dataset {

// ids: the body vertices of every layout's markers, layouts in order. mirror_map: the joint map
// of mirrorJointMap (null: no mirrored copy). Appends to w->windows and w->sequences, counts
// dropped windows, sets w->ground.
Status makeWindows(const PrepareOptions& options, const PrepareInputs& in,
                   const std::vector<int>& ids, const std::vector<int>* mirror_map, ClipWork* w);

// Body-shape augmentation, after makeWindows: w's fitted frames on each body of
// w->copy_shapes (the same joint rotations; the root's path scaled by the ratio of the bodies'
// rest pelvis heights above their soles), and their mirrored copies when mirror_map is given,
// appended to w->sequences with shape = 1, 2, ...; each copy grounded by clipGround on its
// unmirrored frames.
Status makeShapeCopies(const PrepareOptions& options, const PrepareInputs& in,
                       const std::vector<int>& ids, const std::vector<int>* mirror_map,
                       ClipWork* w);

}  // namespace mojo::engine::dataset
