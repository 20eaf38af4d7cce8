#include "engine/io/zip_archive.h"

#include <zlib.h>

#include <algorithm>
#include <cstring>

#include "engine/io/file_io.h"

namespace mojo::engine {
namespace {

constexpr std::uint32_t kEocdSig = 0x06054b50;
constexpr std::uint32_t kZip64EocdSig = 0x06064b50;
constexpr std::uint32_t kZip64LocatorSig = 0x07064b50;
constexpr std::uint32_t kCentralSig = 0x02014b50;
constexpr std::uint32_t kLocalSig = 0x04034b50;

std::uint64_t le(const std::string& b, std::uint64_t off, int n) {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= std::uint64_t(static_cast<unsigned char>(b[off + i])) << (8 * i);
  return v;
}

void putLe(std::string* out, std::uint64_t v, int n) {
  for (int i = 0; i < n; ++i) *out += static_cast<char>((v >> (8 * i)) & 0xff);
}

}  // namespace

Expected<ZipArchive> ZipArchive::open(const std::string* bytes_ptr, const std::string& name) {
  const std::string& b = *bytes_ptr;
  auto bad = [&](const std::string& why) {
    return fileError(name, 0, "corrupt zip archive: " + why);
  };
  if (b.size() < 22) return bad("too short for an end-of-central-directory record");
  // The EOCD record is the last 22 bytes plus a comment of up to 65535 bytes.
  std::uint64_t eocd = std::string::npos;
  std::uint64_t lowest = b.size() > 22 + 65535 ? b.size() - 22 - 65535 : 0;
  for (std::uint64_t p = b.size() - 22 + 1; p-- > lowest;) {
    if (le(b, p, 4) == kEocdSig) {
      eocd = p;
      break;
    }
  }
  if (eocd == std::string::npos) return bad("no end-of-central-directory record (truncated?)");
  std::uint64_t count = le(b, eocd + 10, 2);
  std::uint64_t cd_size = le(b, eocd + 12, 4);
  std::uint64_t cd_offset = le(b, eocd + 16, 4);
  if (eocd >= 20 && le(b, eocd - 20, 4) == kZip64LocatorSig) {
    std::uint64_t z64 = le(b, eocd - 20 + 8, 8);
    if (z64 + 56 > b.size() || le(b, z64, 4) != kZip64EocdSig) {
      return bad("the ZIP64 locator points outside the file");
    }
    count = le(b, z64 + 32, 8);
    cd_size = le(b, z64 + 40, 8);
    cd_offset = le(b, z64 + 48, 8);
  }
  if (cd_offset > b.size() || cd_size > b.size() - cd_offset) {
    return bad("the central directory lies outside the file");
  }
  if (count > cd_size / 46 + 1) return bad("absurd entry count " + std::to_string(count));

  ZipArchive archive;
  archive.bytes_ = bytes_ptr;
  archive.name_ = name;
  std::uint64_t p = cd_offset;
  std::uint64_t end = cd_offset + cd_size;
  for (std::uint64_t i = 0; i < count; ++i) {
    if (p + 46 > end || le(b, p, 4) != kCentralSig) {
      return bad("central directory entry " + std::to_string(i) + " is malformed");
    }
    ZipEntry e;
    e.flags = static_cast<std::uint16_t>(le(b, p + 8, 2));
    e.method = static_cast<std::uint16_t>(le(b, p + 10, 2));
    e.crc32 = static_cast<std::uint32_t>(le(b, p + 16, 4));
    e.compressed_size = le(b, p + 20, 4);
    e.uncompressed_size = le(b, p + 24, 4);
    std::uint64_t name_len = le(b, p + 28, 2), extra_len = le(b, p + 30, 2),
                  comment_len = le(b, p + 32, 2);
    e.local_header_offset = le(b, p + 42, 4);
    if (p + 46 + name_len + extra_len + comment_len > end) {
      return bad("central directory entry " + std::to_string(i) + " runs past its end");
    }
    e.name = b.substr(p + 46, name_len);
    // ZIP64 extended information: only the fields whose 32-bit value is 0xFFFFFFFF, in order.
    std::uint64_t x = p + 46 + name_len, xend = x + extra_len;
    while (x + 4 <= xend) {
      std::uint64_t id = le(b, x, 2), len = le(b, x + 2, 2);
      if (x + 4 + len > xend) break;
      if (id == 0x0001) {
        std::uint64_t q = x + 4, qend = q + len;
        auto take = [&](std::uint64_t* field) {
          if (*field == 0xFFFFFFFFu && q + 8 <= qend) {
            *field = le(b, q, 8);
            q += 8;
          }
        };
        take(&e.uncompressed_size);
        take(&e.compressed_size);
        take(&e.local_header_offset);
      }
      x += 4 + len;
    }
    archive.entries_.push_back(std::move(e));
    p += 46 + name_len + extra_len + comment_len;
  }
  return archive;
}

Expected<std::string> ZipArchive::read(const ZipEntry& e, std::uint64_t max_bytes) const {
  const std::string& b = *bytes_;
  std::string where = name_ + " member '" + e.name + "'";
  auto bad = [&](const std::string& why) { return fileError(where, 0, why); };
  if (e.flags & 1) return bad("encrypted zip members are not supported");
  if (e.local_header_offset + 30 > b.size() || le(b, e.local_header_offset, 4) != kLocalSig) {
    return bad("the local header is missing (corrupt or truncated archive)");
  }
  std::uint64_t data = e.local_header_offset + 30 + le(b, e.local_header_offset + 26, 2) +
                       le(b, e.local_header_offset + 28, 2);
  if (data > b.size() || e.compressed_size > b.size() - data) {
    return bad("the data runs past the end of the archive (truncated?)");
  }
  if (e.uncompressed_size > max_bytes) {
    return bad("uncompressed size " + std::to_string(e.uncompressed_size) + " exceeds the limit");
  }
  // A deflated member may expand beyond 64 MiB only 20-fold (file_io.h): a zip bomb is refused
  // before anything is allocated.
  const std::uint64_t limit = decompressionLimit(e.compressed_size, max_bytes);
  if (e.method == 8 && e.uncompressed_size > limit) {
    return bad("inflates " + std::to_string(e.compressed_size) + " bytes to " +
               std::to_string(e.uncompressed_size) + " (over " + std::to_string(limit >> 20) +
               " MiB: more than 20 times its size beyond 64 MiB; a zip bomb?)");
  }
  std::string out;
  if (e.method == 0) {
    if (e.compressed_size != e.uncompressed_size) return bad("stored member with unequal sizes");
    out = b.substr(data, e.compressed_size);
  } else if (e.method == 8) {
    // Deflate expands at most ~1032:1; a larger claim is corruption, refused before allocating.
    if (e.uncompressed_size > e.compressed_size * 1032 + 1024) {
      return bad("the directory claims " + std::to_string(e.uncompressed_size) + " bytes from " +
                 std::to_string(e.compressed_size) +
                 " compressed: impossible for deflate (corrupt archive)");
    }
    out.resize(e.uncompressed_size);
    z_stream zs{};
    if (inflateInit2(&zs, -MAX_WBITS) != Z_OK) return bad("cannot initialise the inflater");
    zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(b.data() + data));
    zs.next_out = reinterpret_cast<Bytef*>(out.data());
    std::uint64_t in_left = e.compressed_size, out_left = e.uncompressed_size;
    int rc = Z_OK;
    while (rc == Z_OK) {
      uInt in_chunk = static_cast<uInt>(std::min<std::uint64_t>(in_left, 1u << 30));
      uInt out_chunk = static_cast<uInt>(std::min<std::uint64_t>(out_left, 1u << 30));
      zs.avail_in = in_chunk;
      zs.avail_out = out_chunk;
      rc = inflate(&zs, Z_FINISH);
      in_left -= in_chunk - zs.avail_in;
      out_left -= out_chunk - zs.avail_out;
      if (rc == Z_BUF_ERROR && (in_left > 0 && out_left > 0)) rc = Z_OK;
      if (rc == Z_OK && in_chunk == zs.avail_in && out_chunk == zs.avail_out) break;
    }
    inflateEnd(&zs);
    if (rc != Z_STREAM_END || out_left != 0) {
      return bad("corrupt deflate data (sizes in the directory do not match the stream)");
    }
  } else {
    return bad("compression method " + std::to_string(e.method) +
               " is not supported (only stored and deflate)");
  }
  std::uint64_t crc = 0;
  std::uint64_t pos = 0;
  crc = crc32(0L, Z_NULL, 0);
  while (pos < out.size()) {
    uInt chunk = static_cast<uInt>(std::min<std::uint64_t>(out.size() - pos, 1u << 30));
    crc = crc32(crc, reinterpret_cast<const Bytef*>(out.data() + pos), chunk);
    pos += chunk;
  }
  if (crc != e.crc32) return bad("CRC-32 mismatch (corrupt data)");
  return out;
}

std::string buildStoredZip(const std::vector<std::pair<std::string, std::string>>& members) {
  return buildZip(members, false);
}

namespace {
std::string deflateRaw(const std::string& data) {
  z_stream zs{};
  deflateInit2(&zs, 6, Z_DEFLATED, -MAX_WBITS, 8, Z_DEFAULT_STRATEGY);
  std::string out(deflateBound(&zs, data.size()) + 16, '\0');
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  zs.avail_in = static_cast<uInt>(data.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(out.size());
  int rc = deflate(&zs, Z_FINISH);
  MOJO_CHECK(rc == Z_STREAM_END);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}
}  // namespace

std::string buildZip(const std::vector<std::pair<std::string, std::string>>& members,
                     bool compress) {
  std::string out, central;
  for (const auto& [name, raw] : members) {
    MOJO_CHECK(raw.size() < 0xFFFFFFFFu);  // no ZIP64 writing
    const std::string packed = compress ? deflateRaw(raw) : std::string();
    const std::string& data = compress ? packed : raw;
    const int method = compress ? 8 : 0;
    std::uint32_t crc = static_cast<std::uint32_t>(crc32(crc32(0L, Z_NULL, 0),
                                                         reinterpret_cast<const Bytef*>(raw.data()),
                                                         static_cast<uInt>(raw.size())));
    std::uint64_t offset = out.size();
    putLe(&out, kLocalSig, 4);
    putLe(&out, 20, 2);      // version needed
    putLe(&out, 0, 2);       // flags
    putLe(&out, method, 2);  // 0 stored, 8 deflate
    putLe(&out, 0, 2);       // time
    putLe(&out, 0x21, 2);    // date 1980-01-01
    putLe(&out, crc, 4);
    putLe(&out, data.size(), 4);  // compressed
    putLe(&out, raw.size(), 4);   // uncompressed
    putLe(&out, name.size(), 2);
    putLe(&out, 0, 2);
    out += name;
    out += data;
    putLe(&central, kCentralSig, 4);
    putLe(&central, 20, 2);
    putLe(&central, 20, 2);
    putLe(&central, 0, 2);
    putLe(&central, method, 2);
    putLe(&central, 0, 2);
    putLe(&central, 0x21, 2);
    putLe(&central, crc, 4);
    putLe(&central, data.size(), 4);
    putLe(&central, raw.size(), 4);
    putLe(&central, name.size(), 2);
    putLe(&central, 0, 2);
    putLe(&central, 0, 2);
    putLe(&central, 0, 2);
    putLe(&central, 0, 2);
    putLe(&central, 0, 4);
    putLe(&central, offset, 4);
    central += name;
  }
  std::uint64_t cd_offset = out.size();
  out += central;
  putLe(&out, kEocdSig, 4);
  putLe(&out, 0, 2);
  putLe(&out, 0, 2);
  putLe(&out, members.size(), 2);
  putLe(&out, members.size(), 2);
  putLe(&out, central.size(), 4);
  putLe(&out, cd_offset, 4);
  putLe(&out, 0, 2);
  return out;
}

}  // namespace mojo::engine
