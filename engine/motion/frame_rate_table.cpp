#include "engine/motion/frame_rate_table.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <mutex>

#include "engine/io/csv_table.h"
#include "engine/io/file_io.h"
#include "engine/io/text_parser.h"

namespace mojo::engine {
namespace {

namespace fs = std::filesystem;
using Table = std::map<std::string, double>;

std::mutex g_mutex;
std::map<std::string, Table> g_cache;  // by table path; an empty table when unreadable

// file -> true fps from a MANIFEST.csv (columns file and fps_true_cmu | fps_true | fps).
Table parseManifest(const std::string& path) {
  Table table;
  auto csv = readCsv(path);
  if (!csv.ok()) return table;
  int file_col = csv->column("file");
  int fps_col = csv->column("fps_true_cmu");
  if (fps_col < 0) fps_col = csv->column("fps_true");
  if (fps_col < 0) fps_col = csv->column("fps");
  if (file_col < 0 || fps_col < 0) return table;
  for (const auto& row : csv->rows) {
    double fps = 0;
    if (parseDouble(trim(row[fps_col]), &fps) && fps > 0)
      table[std::string(trim(row[file_col]))] = fps;
  }
  return table;
}

// "subject_trial" -> fps from the CMU trial index (columns Subject, Trial #, framerate).
Table parseCmuIndex(const std::string& path) {
  Table table;
  auto csv = readCsv(path);
  if (!csv.ok()) return table;
  int s_col = csv->column("Subject"), t_col = csv->column("Trial #"),
      r_col = csv->column("framerate");
  if (s_col < 0 || t_col < 0 || r_col < 0) return table;
  for (const auto& row : csv->rows) {
    long s = 0, t = 0;
    double r = 0;
    if (parseLong(trim(row[s_col]), &s) && parseLong(trim(row[t_col]), &t) &&
        parseDouble(trim(row[r_col]), &r) && r > 0) {
      table[std::to_string(s) + "_" + std::to_string(t)] = r;
    }
  }
  return table;
}

const Table& cached(const std::string& path, Table (*parse)(const std::string&)) {
  std::lock_guard<std::mutex> lock(g_mutex);
  auto it = g_cache.find(path);
  if (it == g_cache.end()) it = g_cache.emplace(path, parse(path)).first;
  return it->second;
}

// "01_02.bvh" -> "1_2"; "" when the name is not SUBJECT_TRIAL.ext.
std::string cmuKey(const std::string& file_name) {
  std::string stem = baseNameWithoutGz(file_name);
  std::size_t dot = stem.find('.');
  if (dot != std::string::npos) stem.resize(dot);
  std::size_t us = stem.find('_');
  if (us == std::string::npos || us == 0 || us + 1 >= stem.size()) return "";
  long s = 0, t = 0;
  if (!parseLong(stem.substr(0, us), &s) || !parseLong(stem.substr(us + 1), &t)) return "";
  return std::to_string(s) + "_" + std::to_string(t);
}

}  // namespace

std::optional<TrueFrameRate> findTrueFrameRate(const std::string& clip_path,
                                               const std::string& cmu_index) {
  std::error_code ec;
  fs::path clip = fs::absolute(fs::path(clip_path), ec).lexically_normal();
  std::string rel_name = baseNameWithoutGz(clip_path);
  fs::path dir = clip.parent_path();
  fs::path rel = rel_name;
  for (int up = 0; up <= 3 && !dir.empty(); ++up) {
    fs::path manifest = dir / "MANIFEST.csv";
    if (fs::exists(manifest, ec)) {
      const Table& t = cached(manifest.string(), parseManifest);
      auto it = t.find(rel.generic_string());
      if (it != t.end())
        return TrueFrameRate{it->second, "MANIFEST.csv (" + manifest.string() + ")"};
    }
    rel = dir.filename() / rel;
    if (dir == dir.parent_path()) break;
    dir = dir.parent_path();
  }
  std::string key = cmuKey(clip_path);
  if (key.empty()) return std::nullopt;
  std::string index = cmu_index;
  if (index.empty()) {
    fs::path d = clip.parent_path();
    for (int up = 0; up <= 4 && !d.empty(); ++up) {
      fs::path candidate = d / "cmu_index" / "cmu_trials_index.csv";
      if (fs::exists(candidate, ec)) {
        index = candidate.string();
        break;
      }
      if (d == d.parent_path()) break;
      d = d.parent_path();
    }
  }
  if (index.empty()) return std::nullopt;
  const Table& t = cached(index, parseCmuIndex);
  auto it = t.find(key);
  if (it == t.end()) return std::nullopt;
  return TrueFrameRate{it->second, "CMU trial index (" + index + ")"};
}

Expected<std::size_t> loadCmuIndexForTest(const std::string& path) {
  if (!fs::exists(path)) return fileError(path, 0, "not found");
  return cached(path, parseCmuIndex).size();
}

}  // namespace mojo::engine
