// Finding the clips a dataset is made from: files, folders (searched recursively), glob patterns
// and MANIFEST.csv lists (the `file` column, relative to the list's folder, ".gz" added when only
// the compressed file exists). Motion files: .bvh, .amc, AMASS .npz, each optionally .gz. The
// result is sorted by path and free of repeats, so datasets and splits are reproducible.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "engine/io/error.h"

namespace mojo::engine {

struct DiscoveredClip {
  std::string path;                             // as found (absolute when found in a folder)
  std::map<std::string, std::string> manifest;  // its MANIFEST.csv row (column -> value), if any
};

// Errors name an input that is neither a file, a folder, a matching glob nor a MANIFEST.csv.
Expected<std::vector<DiscoveredClip>> discoverClips(const std::vector<std::string>& inputs);

// True for names ending in .bvh, .amc or .npz, optionally followed by .gz (case-insensitive).
bool isMotionFileName(const std::string& path);

// The MANIFEST.csv row of a clip: a MANIFEST.csv in its folder or up to three folders above,
// whose `file` column names the clip's path relative to the list (without ".gz").
std::map<std::string, std::string> manifestRowFor(const std::string& clip_path);

}  // namespace mojo::engine
