#include "engine/metrics/motion_category.h"

#include <algorithm>
#include <cctype>

namespace mojo::engine {
namespace {

struct CategoryKeywords {
  const char* name;
  std::vector<std::string> keywords;
};

const std::vector<CategoryKeywords>& table() {
  static const std::vector<CategoryKeywords> t = {
      {"run", {"run", "jog", "sprint"}},
      {"walk", {"walk", "step", "stroll", "march", "advance", "retreat"}},
      {"jump", {"jump", "hop", "skip", "leap"}},
      {"pick up", {"pick", "lift", "carry", "box"}},
      {"strike",
       {"kick", "punch", "jab", "hook", "uppercut", "block", "roundhouse", "crescent", "capoeira",
        "fight", "boxing", "dodge", "duck", "spin"}},
      {"ground", {"crawl", "lie", "crouch", "kneel", "sit", "roll", "squat"}},
  };
  return t;
}

std::string fileName(const std::string& path) {
  const auto slash = path.find_last_of("/\\");
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// Whether `at` starts a word of `name` (original case): its start, after a non-letter, or a
// capital.
bool startsWord(const std::string& name, std::size_t at) {
  if (at == 0) return true;
  const auto c = static_cast<unsigned char>(name[at]),
             before = static_cast<unsigned char>(name[at - 1]);
  return !std::isalpha(before) || std::isupper(c);
}

bool hasKeyword(const std::string& name, const std::string& lowered, const std::string& keyword) {
  for (std::size_t at = lowered.find(keyword); at != std::string::npos;
       at = lowered.find(keyword, at + 1)) {
    // "box" is a pick-up's box, not boxing (a strike).
    if (keyword == "box" && lowered.compare(at, 6, "boxing") == 0) continue;
    if (startsWord(name, at)) return true;
  }
  return false;
}

std::string categoryOfName(const std::string& name) {
  const std::string lowered = lower(name);
  for (const auto& c : table())
    for (const auto& k : c.keywords)
      if (hasKeyword(name, lowered, k)) return c.name;
  return "other";
}

}  // namespace

std::string motionCategory(const std::string& clip_path) {
  const std::string name = fileName(clip_path);
  const std::string category = categoryOfName(name);
  if (category != "other" || name.size() == clip_path.size()) return category;
  // Numbered files ("cmu/jumping/jumping_1.bvh" names itself; "walk/01.bvh" does not): the folder.
  return categoryOfName(fileName(clip_path.substr(0, clip_path.size() - name.size() - 1)));
}

const std::vector<std::string>& motionCategories() {
  static const std::vector<std::string> all = [] {
    std::vector<std::string> v;
    for (const auto& c : table()) v.push_back(c.name);
    v.push_back("other");
    return v;
  }();
  return all;
}

}  // namespace mojo::engine
