#include "engine/io/npz.h"

#include "engine/io/file_io.h"
#include "engine/io/zip_archive.h"

namespace mojo::engine {

Expected<NpzFile> NpzFile::read(const std::string& path) {
  ReadOptions o;
  o.max_decompressed_bytes = std::size_t(4) << 30;  // datasets are large
  MOJO_ASSIGN_OR_RETURN(std::string bytes, readFile(path, o));
  return parse(bytes, path);
}

Expected<NpzFile> NpzFile::parse(const std::string& bytes, const std::string& name) {
  MOJO_ASSIGN_OR_RETURN(ZipArchive zip, ZipArchive::open(&bytes, name));
  NpzFile npz;
  npz.name_ = name;
  for (const ZipEntry& entry : zip.entries()) {
    if (!entry.name.empty() && entry.name.back() == '/') continue;  // folder entry
    std::string key = entry.name;
    if (key.size() > 4 && key.compare(key.size() - 4, 4, ".npy") == 0) key.resize(key.size() - 4);
    MOJO_ASSIGN_OR_RETURN(std::string member, zip.read(entry, std::uint64_t(4) << 30));
    Expected<NpyArray> array = parseNpy(member, name + " member '" + entry.name + "'");
    if (array.ok()) {
      npz.arrays_[key] = std::move(array).value();
    } else {
      const std::string& why = array.error().message();
      bool skippable = why.find("unsupported dtype") != std::string::npos ||
                       why.find("structured dtypes") != std::string::npos;
      if (!skippable) return array.error();
      npz.skipped_reason_[key] = why;
      npz.skipped_.push_back(key + ": " + why);
    }
  }
  return npz;
}

Expected<NpyArray> NpzFile::get(const std::string& key) const {
  auto it = arrays_.find(key);
  if (it != arrays_.end()) return it->second;
  auto skipped = skipped_reason_.find(key);
  if (skipped != skipped_reason_.end()) return Error(skipped->second);
  std::string have;
  for (const auto& [k, v] : arrays_) have += (have.empty() ? "" : ", ") + k;
  return fileError(name_, 0, "missing array '" + key + "' (the file has: " + have + ")");
}

const NpyArray* NpzFile::find(const std::string& key) const {
  auto it = arrays_.find(key);
  return it == arrays_.end() ? nullptr : &it->second;
}

std::vector<std::string> NpzFile::keys() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : arrays_) out.push_back(k);
  return out;
}

std::string NpzFile::serialize(bool compress) const {
  std::vector<std::pair<std::string, std::string>> members;
  for (const auto& [k, v] : arrays_) members.emplace_back(k + ".npy", serializeNpy(v));
  return buildZip(members, compress);
}

Status NpzFile::write(const std::string& path, bool compress) const {
  return writeFileAtomic(path, serialize(compress));
}

}  // namespace mojo::engine
