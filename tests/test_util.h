// Helpers shared by the test suites: temporary folders, writing files, gzip, ../shared lookup.
#pragma once

#include <gtest/gtest.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

namespace mojo::test {

// A fresh folder under the system temp dir, removed at destruction.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("mojo_test_" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline void writeFile(const std::string& path, const std::string& bytes) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

inline std::string gzipBytes(const std::string& data) {
  z_stream zs{};
  deflateInit2(&zs, 6, Z_DEFLATED, 16 + MAX_WBITS, 8, Z_DEFAULT_STRATEGY);
  std::string out(deflateBound(&zs, data.size()) + 32, '\0');
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  zs.avail_in = static_cast<uInt>(data.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(out.size());
  deflate(&zs, Z_FINISH);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}

// ../shared beside the repository, or "" (tests then skip with a message).
inline std::string sharedDir() {
  const char* env = std::getenv("MOJO_SHARED_DIR");
  std::string dir = env ? env : MOJO_SHARED_DIR;
  return std::filesystem::exists(std::filesystem::path(dir) / "data" / "mocap") ? dir : "";
}

#define MOJO_REQUIRE_SHARED(dir)                                                             \
  std::string dir = ::mojo::test::sharedDir();                                               \
  if (dir.empty()) {                                                                         \
    GTEST_SKIP() << "../shared/data/mocap is absent (set MOJO_SHARED_DIR): skipping a test " \
                    "that needs the shared mocap data";                                      \
  }

}  // namespace mojo::test
