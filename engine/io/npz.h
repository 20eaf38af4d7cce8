// NumPy .npz archives (np.savez and np.savez_compressed): every member parsed as .npy. Members
// that cannot be read without Python (object arrays) or have unsupported dtypes are skipped with
// a note instead of failing the file; asking for such a member returns that note as the error.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "engine/io/error.h"
#include "engine/io/npy.h"

namespace mojo::engine {

class NpzFile {
 public:
  // Reads `path` (gzip-transparent); each member may hold at most 4 GiB uncompressed.
  static Expected<NpzFile> read(const std::string& path);
  static Expected<NpzFile> parse(const std::string& bytes, const std::string& name);

  bool has(const std::string& key) const { return arrays_.count(key) > 0; }
  // The array stored under `key` ("poses", not "poses.npy"), or an error naming file and key.
  Expected<NpyArray> get(const std::string& key) const;
  const NpyArray* find(const std::string& key) const;

  std::vector<std::string> keys() const;
  // "member: reason" for each member that was skipped.
  const std::vector<std::string>& skipped() const { return skipped_; }
  const std::string& name() const { return name_; }

  void set(const std::string& key, NpyArray array) { arrays_[key] = std::move(array); }
  // Serialises as an np.savez (stored) or np.savez_compressed (deflate) archive.
  std::string serialize(bool compress = false) const;
  Status write(const std::string& path, bool compress = false) const;  // atomic

 private:
  std::string name_;
  std::map<std::string, NpyArray> arrays_;
  std::map<std::string, std::string> skipped_reason_;
  std::vector<std::string> skipped_;
};

}  // namespace mojo::engine
