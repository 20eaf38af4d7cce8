// A read-only ZIP archive held in memory: STORED and DEFLATE members, ZIP64 (end record, locator
// and per-entry extra fields). Sizes and offsets come from the central directory, so local headers
// with 0xFFFFFFFF sizes (numpy's force_zip64) are handled. CRC-32 of every member is checked.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/io/error.h"

namespace mojo::engine {

struct ZipEntry {
  std::string name;
  std::uint16_t method = 0;  // 0 stored, 8 deflate
  std::uint16_t flags = 0;
  std::uint32_t crc32 = 0;
  std::uint64_t compressed_size = 0;
  std::uint64_t uncompressed_size = 0;
  std::uint64_t local_header_offset = 0;
};

class ZipArchive {
 public:
  // Parses the central directory of `bytes` (kept by reference: it must outlive the archive).
  static Expected<ZipArchive> open(const std::string* bytes, const std::string& name);

  const std::vector<ZipEntry>& entries() const { return entries_; }
  // Decompresses one member and checks its CRC; `max_bytes` bounds the uncompressed size.
  Expected<std::string> read(const ZipEntry& entry, std::uint64_t max_bytes) const;

 private:
  const std::string* bytes_ = nullptr;
  std::string name_;
  std::vector<ZipEntry> entries_;
};

// Builds a zip archive from named members: STORED (np.savez) or DEFLATE (np.savez_compressed).
std::string buildStoredZip(const std::vector<std::pair<std::string, std::string>>& members);
std::string buildZip(const std::vector<std::pair<std::string, std::string>>& members, bool deflate);

}  // namespace mojo::engine
