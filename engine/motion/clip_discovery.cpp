#include "engine/motion/clip_discovery.h"

#include <glob.h>

#include <algorithm>
#include <filesystem>
#include <mutex>
#include <set>

#include "engine/io/csv_table.h"
#include "engine/io/text_parser.h"

namespace mojo::engine {
namespace fs = std::filesystem;

namespace {

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string withoutGz(const std::string& s) {
  return endsWith(toLower(s), ".gz") ? s.substr(0, s.size() - 3) : s;
}

bool hasGlob(const std::string& s) { return s.find_first_of("*?[") != std::string::npos; }

// Parsed MANIFEST.csv tables, by path (shared across calls; guarded).
const CsvTable* cachedManifest(const std::string& path) {
  static std::mutex mutex;
  static std::map<std::string, std::unique_ptr<CsvTable>> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(path);
  if (it != cache.end()) return it->second.get();
  std::unique_ptr<CsvTable> table;
  auto parsed = readCsv(path);
  if (parsed.ok() && parsed->column("file") >= 0) table = std::make_unique<CsvTable>(*parsed);
  return (cache[path] = std::move(table)).get();
}

}  // namespace

bool isMotionFileName(const std::string& path) {
  const std::string n = toLower(withoutGz(path));
  return endsWith(n, ".bvh") || endsWith(n, ".amc") || endsWith(n, ".npz");
}

std::map<std::string, std::string> manifestRowFor(const std::string& clip_path) {
  std::error_code ec;
  fs::path p = fs::absolute(fs::path(withoutGz(clip_path)), ec);
  fs::path dir = p.parent_path();
  for (int up = 0; up < 4 && !dir.empty(); ++up, dir = dir.parent_path()) {
    const fs::path manifest = dir / "MANIFEST.csv";
    if (!fs::exists(manifest, ec)) {
      if (dir == dir.parent_path()) break;
      continue;
    }
    const CsvTable* table = cachedManifest(manifest.string());
    if (table) {
      const std::string rel = p.lexically_relative(dir).generic_string();
      const int file_col = table->column("file");
      for (const auto& row : table->rows) {
        if (row[file_col] == rel) {
          std::map<std::string, std::string> out;
          for (std::size_t c = 0; c < table->header.size(); ++c)
            out[std::string(trim(table->header[c]))] = row[c];
          return out;
        }
      }
    }
    if (dir == dir.parent_path()) break;
  }
  return {};
}

Expected<std::vector<DiscoveredClip>> discoverClips(const std::vector<std::string>& inputs) {
  std::vector<std::string> found;
  std::error_code ec;
  for (const std::string& input : inputs) {
    const fs::path p(input);
    if (fs::is_directory(p, ec)) {
      std::vector<std::string> here;
      for (auto it = fs::recursive_directory_iterator(
               p, fs::directory_options::skip_permission_denied, ec);
           !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
        if (it->is_regular_file(ec) && isMotionFileName(it->path().filename().string()))
          here.push_back(fs::absolute(it->path(), ec).lexically_normal().string());
      }
      if (ec) return Error(input + ": cannot list the folder: " + ec.message());
      found.insert(found.end(), here.begin(), here.end());
    } else if (fs::is_regular_file(p, ec) && p.filename() == "MANIFEST.csv") {
      auto table = readCsv(input);
      if (!table.ok()) return Error(table.error().message());
      const int col = table->column("file");
      if (col < 0) return Error(input + ": a MANIFEST.csv needs a 'file' column");
      const fs::path dir = fs::absolute(p, ec).parent_path();
      for (std::size_t r = 0; r < table->rows.size(); ++r) {
        const std::string& name = table->rows[r][col];
        fs::path clip = dir / name;
        if (!fs::exists(clip, ec) && fs::exists(clip.string() + ".gz", ec)) clip += ".gz";
        if (!fs::exists(clip, ec))
          return Error(input + ":" + std::to_string(r + 2) + ": listed file '" + name +
                       "' does not exist (nor with .gz)");
        found.push_back(clip.lexically_normal().string());
      }
    } else if (fs::is_regular_file(p, ec)) {
      if (!isMotionFileName(input))
        return Error(input +
                     ": not a motion file (expected .bvh, .amc or AMASS .npz, optionally "
                     ".gz, a folder, a glob or a MANIFEST.csv)");
      found.push_back(input);
    } else if (hasGlob(input)) {
      glob_t g{};
      const int rc = ::glob(input.c_str(), 0, nullptr, &g);
      std::vector<std::string> matches;
      if (rc == 0) {
        for (std::size_t i = 0; i < g.gl_pathc; ++i) {
          const std::string m = g.gl_pathv[i];
          if (fs::is_regular_file(m, ec) && isMotionFileName(m)) matches.push_back(m);
        }
      }
      globfree(&g);
      if (matches.empty()) return Error(input + ": the pattern matches no motion file");
      found.insert(found.end(), matches.begin(), matches.end());
    } else {
      return Error(input + ": no such file or folder");
    }
  }
  std::sort(found.begin(), found.end());
  std::vector<DiscoveredClip> out;
  std::set<std::string> seen;
  for (const auto& f : found) {
    const std::string key = fs::absolute(fs::path(f), ec).lexically_normal().string();
    if (!seen.insert(key).second) continue;
    out.push_back({f, manifestRowFor(f)});
  }
  return out;
}

}  // namespace mojo::engine
