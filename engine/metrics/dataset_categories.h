// What a prepared dataset holds by kind of motion: per split, the clips, windows and minutes of
// each motion category (motion_category.h: from the clips' file names, else their folders'), and
// what `mojo prepare` left out, by reason. `mojo info DATASET.npz` prints both, so a model's weak
// categories on the test split can be set against how much of them it was trained on.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "engine/motion/motion_dataset.h"

namespace mojo::engine {

struct DatasetCategoryCount {
  std::string category;  // one of motionCategories()
  int clips = 0;         // clips of the split in this category
  int windows = 0;       // their unmirrored windows (DatasetClip::windows)
  double minutes = 0;    // their frames at the dataset's rate (each clip once, unmirrored)
};

// Per split of `dataset.splits` (same order), every category in table order, zeros included.
// A clip whose split is not in `dataset.splits` is not counted.
std::vector<std::vector<DatasetCategoryCount>> datasetCategories(const MotionDataset& dataset);

// The skipped entries (`MotionDataset::skipped`) counted by the kind of their reason: the
// reason's text before its first ':' ("too short", "glitches", "duplicate", ...; the whole text
// when it has none), kinds in the order first seen. An entry of a clip the dataset kept (its path
// is in `dataset.clips`: some of its windows were dropped, not the clip) counts as kKeptClipKind.
inline constexpr const char* kKeptClipKind = "windows dropped from kept clips";
std::vector<std::pair<std::string, int>> skippedByReason(const MotionDataset& dataset);

}  // namespace mojo::engine
