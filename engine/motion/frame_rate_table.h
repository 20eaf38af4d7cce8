// True capture rates for clips whose headers are wrong (cgspeed CMU BVH always say 120 fps;
// some CMU subjects were captured at 60). Sources, in order: a MANIFEST.csv in the clip's folder
// or up to three folders above it (columns file and fps_true_cmu | fps_true | fps), then the CMU
// trial index (cmu_trials_index.csv: Subject, Trial #, framerate) for files named SS_TT.
#pragma once

#include <optional>
#include <string>

#include "engine/io/error.h"

namespace mojo::engine {

struct TrueFrameRate {
  double fps = 0;
  std::string origin;  // "MANIFEST.csv (path)" or "CMU trial index (path)"
};

// `cmu_index` may name cmu_trials_index.csv; "" searches for cmu_index/cmu_trials_index.csv in
// the clip's folder and up to four folders above. Tables are parsed once and cached.
std::optional<TrueFrameRate> findTrueFrameRate(const std::string& clip_path,
                                               const std::string& cmu_index = "");

// Parses a CMU trial index; the key is "subject_trial" ("1_1"), the value frames per second.
Expected<std::size_t> loadCmuIndexForTest(const std::string& path);

}  // namespace mojo::engine
