// Reading whole files, gzip-transparent, and writing files atomically (temporary file + rename).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "engine/io/error.h"

namespace mojo::engine {

struct ReadOptions {
  std::size_t max_bytes = std::size_t(4) << 30;  // refuse files larger than this (4 GiB)
  // Refuse gzip inputs that decompress to more than this, checked while inflating, so a gzip
  // bomb fails fast and small: 128 MiB suits mocap text (the largest CMU BVH is ~50 MB); the
  // npz readers (datasets, predictions) allow 4 GiB.
  std::size_t max_decompressed_bytes = std::size_t(128) << 20;
  // And beyond `expansion_floor` bytes, at most `max_expansion` times the compressed size: real
  // mocap text, datasets and predictions compress 1.1-10x, a gzip or zip bomb about 1000x, so a
  // bomb is refused after inflating at most max(floor, ratio x its size), whatever the ceiling.
  double max_expansion = 20;
  std::size_t expansion_floor = std::size_t(64) << 20;
};

// The most bytes `compressed` bytes may inflate to under `options` with `ceiling` as the upper
// bound (e.g. options.max_decompressed_bytes).
std::uint64_t decompressionLimit(std::uint64_t compressed, std::uint64_t ceiling,
                                 const ReadOptions& options = {});

// Reads a file into memory. Files whose first bytes are the gzip magic (1f 8b), whatever their
// name, are decompressed; concatenated gzip members are read in turn. Errors name the file.
Expected<std::string> readFile(const std::string& path, const ReadOptions& options = {});

// Decompresses gzip bytes held in memory; `name` is used in error messages.
Expected<std::string> gunzip(const std::string& bytes, const std::string& name,
                             const ReadOptions& options = {});

// Writes `bytes` to `path` through a temporary file in the same folder and a rename, so an
// existing file is never left half-written. Parent folders must exist.
Status writeFileAtomic(const std::string& path, const std::string& bytes);

// The file name without folders and without a trailing ".gz" ("a/b/x.bvh.gz" -> "x.bvh").
std::string baseNameWithoutGz(const std::string& path);

// Lower-case extension of the name without ".gz" ("x.BVH.gz" -> "bvh").
std::string formatExtension(const std::string& path);

}  // namespace mojo::engine
