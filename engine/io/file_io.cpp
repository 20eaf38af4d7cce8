#include "engine/io/file_io.h"

#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "engine/io/temp_file.h"

namespace mojo::engine {

std::uint64_t decompressionLimit(std::uint64_t compressed, std::uint64_t ceiling,
                                 const ReadOptions& options) {
  const double by_ratio = options.max_expansion * static_cast<double>(compressed);
  const std::uint64_t ratio_bound = std::max<std::uint64_t>(
      options.expansion_floor, by_ratio >= 1.8e19 ? UINT64_MAX : std::uint64_t(by_ratio));
  return std::min(ceiling, ratio_bound);
}

Expected<std::string> gunzip(const std::string& bytes, const std::string& name,
                             const ReadOptions& options) {
  std::string out;
  const std::uint64_t limit =
      decompressionLimit(bytes.size(), options.max_decompressed_bytes, options);
  // Room for the most the input may inflate to, when that is moderate: the string never doubles
  // (a doubling holds the old and the new buffer at once); untouched pages cost no memory.
  if (limit <= (std::uint64_t(512) << 20)) out.reserve(limit);
  z_stream zs{};
  if (inflateInit2(&zs, 16 + MAX_WBITS) != Z_OK) {  // 16 + MAX_WBITS: gzip wrapper only
    return fileError(name, 0, "cannot initialise the gzip decoder");
  }
  const auto* data = reinterpret_cast<const Bytef*>(bytes.data());
  std::size_t member_start = 0;
  char buffer[1 << 16];
  for (;;) {
    // One gzip member; concatenated members (valid gzip) are read in turn.
    for (;;) {
      std::size_t next = member_start + static_cast<std::size_t>(zs.total_in);
      if (zs.avail_in == 0) {
        zs.next_in = const_cast<Bytef*>(data + next);
        zs.avail_in = static_cast<uInt>(std::min<std::size_t>(bytes.size() - next, 1u << 30));
      }
      zs.next_out = reinterpret_cast<Bytef*>(buffer);
      zs.avail_out = sizeof(buffer);
      int rc = inflate(&zs, Z_NO_FLUSH);
      const std::size_t produced = sizeof(buffer) - zs.avail_out;
      if (out.size() + produced > limit) {  // before growing
        inflateEnd(&zs);
        return fileError(
            name, 0,
            "decompresses to more than " + std::to_string(limit >> 20) + " MiB from " +
                std::to_string(bytes.size()) + " bytes (the limit for this kind of input is " +
                std::to_string(options.max_decompressed_bytes >> 20) + " MiB, and " +
                std::to_string(int(options.max_expansion)) + " times the compressed size beyond " +
                std::to_string(options.expansion_floor >> 20) + " MiB; a gzip bomb?)");
      }
      out.append(buffer, produced);
      if (rc == Z_STREAM_END) break;
      bool input_left = member_start + zs.total_in < bytes.size();
      if ((rc == Z_OK || rc == Z_BUF_ERROR) && (zs.avail_in > 0 || input_left)) continue;
      if (rc == Z_OK || rc == Z_BUF_ERROR) {
        inflateEnd(&zs);
        return fileError(name, 0, "truncated gzip stream (it ends before its end marker)");
      }
      std::string why = zs.msg ? zs.msg : "zlib error " + std::to_string(rc);
      inflateEnd(&zs);
      return fileError(name, 0, "corrupt gzip stream: " + why);
    }
    member_start += static_cast<std::size_t>(zs.total_in);
    if (member_start + 2 <= bytes.size() && data[member_start] == 0x1f &&
        data[member_start + 1] == 0x8b) {
      inflateReset(&zs);
      zs.avail_in = 0;
      continue;
    }
    break;  // trailing bytes that are not a gzip member are ignored, as gzip(1) does
  }
  inflateEnd(&zs);
  return out;
}

Expected<std::string> readFile(const std::string& path, const ReadOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return fileError(path, 0, std::string("cannot open: ") + std::strerror(errno));
  }
  in.seekg(0, std::ios::end);
  std::streamoff size = in.tellg();
  if (size < 0) {
    return fileError(path, 0, "cannot determine the file size (is it a folder?)");
  }
  if (static_cast<std::size_t>(size) > options.max_bytes) {
    return fileError(
        path, 0,
        "file is larger than the limit of " + std::to_string(options.max_bytes) + " bytes");
  }
  in.seekg(0, std::ios::beg);
  std::string bytes(static_cast<std::size_t>(size), '\0');
  if (size > 0 && !in.read(bytes.data(), size)) {
    return fileError(path, 0, "read error");
  }
  if (bytes.size() >= 2 && static_cast<unsigned char>(bytes[0]) == 0x1f &&
      static_cast<unsigned char>(bytes[1]) == 0x8b) {
    return gunzip(bytes, path, options);
  }
  return bytes;
}

Status writeFileAtomic(const std::string& path, const std::string& bytes) {
  // The temporary file (engine/io/temp_file.h) is created exclusively beside the destination
  // and removed on every failure and on SIGINT/SIGTERM.
  MOJO_ASSIGN_OR_RETURN(TempFile tmp, TempFile::create(path));
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n =
        ::write(tmp.fd(), bytes.data() + done, std::min<std::size_t>(bytes.size() - done, 1 << 30));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0)
      return fileError(tmp.path(), 0, std::string("write error: ") + std::strerror(errno));
    done += static_cast<std::size_t>(n);
  }
  return tmp.commit();
}

std::string baseNameWithoutGz(const std::string& path) {
  std::string name = path;
  std::size_t slash = name.find_last_of('/');
  if (slash != std::string::npos) name = name.substr(slash + 1);
  if (name.size() > 3 && name.compare(name.size() - 3, 3, ".gz") == 0) {
    name.resize(name.size() - 3);
  }
  return name;
}

std::string formatExtension(const std::string& path) {
  std::string name = baseNameWithoutGz(path);
  std::size_t dot = name.find_last_of('.');
  if (dot == std::string::npos) return "";
  std::string ext = name.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

}  // namespace mojo::engine
