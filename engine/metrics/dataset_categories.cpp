#include "engine/metrics/dataset_categories.h"

#include <algorithm>
#include <iterator>
#include <set>

#include "engine/metrics/motion_category.h"

namespace mojo::engine {

std::vector<std::vector<DatasetCategoryCount>> datasetCategories(const MotionDataset& dataset) {
  const std::vector<std::string>& categories = motionCategories();
  std::vector<std::vector<DatasetCategoryCount>> out(dataset.splits.size());
  for (auto& split : out) {
    for (const std::string& c : categories) split.push_back({c, 0, 0, 0.0});
  }
  for (const DatasetClip& clip : dataset.clips) {
    const int s = dataset.splitIndex(clip.split);
    if (s < 0) continue;
    const std::string category = motionCategory(clip.path);
    auto it = std::find(categories.begin(), categories.end(), category);
    if (it == categories.end()) it = std::prev(categories.end());  // "other"
    DatasetCategoryCount& count = out[s][it - categories.begin()];
    ++count.clips;
    count.windows += clip.windows;
    if (dataset.fps > 0) count.minutes += clip.frames / dataset.fps / 60.0;
  }
  return out;
}

std::vector<std::pair<std::string, int>> skippedByReason(const MotionDataset& dataset) {
  std::set<std::string> kept;
  for (const DatasetClip& c : dataset.clips) kept.insert(c.path);
  std::vector<std::pair<std::string, int>> out;
  for (const auto& [clip, reason] : dataset.skipped) {
    const std::string kind = kept.count(clip) ? kKeptClipKind : reason.substr(0, reason.find(':'));
    auto it = std::find_if(out.begin(), out.end(), [&](const auto& k) { return k.first == kind; });
    if (it == out.end()) {
      out.emplace_back(kind, 1);
    } else {
      ++it->second;
    }
  }
  return out;
}

}  // namespace mojo::engine
