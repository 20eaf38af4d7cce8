#include "engine/motion/dataset_split.h"

#include <fnmatch.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <regex>

#include "engine/io/file_io.h"

namespace mojo::engine {

SplitRules SplitRules::sharedMocapDefault() {
  SplitRules r;
  r.name = "shared/data/mocap/README.md (by performer)";
  const std::string dup_mb = "cmu_daz subjects 02-09 are the takes of cmu_mb (not in the split)";
  r.rules = {
      {"*/cmu_mb/0[125679]/*", "train", ""},
      {"*/cmu_mb/0[38]/*", "validation", ""},
      {"*/cmu_daz/1[02346]/*", "train", ""},
      {"*/cmu_daz/*", "", dup_mb},
      {"*/cmu_daz_dance/*", "train", ""},
      {"*/cmu_li2018/train/*", "train", ""},
      {"*/cmu_li2018/test/*", "validation", ""},
      {"*/hdm05_*/*HDM_b[dk]_*", "train", ""},
      {"*/hdm05_*/*HDM_dg_*", "train", ""},
      {"*/hdm05_*/*HDM_mm_*", "validation", ""},
      {"*/hdm05_*/*HDM_tr_*", "validation", ""},
      // The paper's test lab: never train or tune on it.
      {"*/accad/*", "test", ""},
  };
  r.unmatched = "train";
  return r;
}

Status SplitRules::validate() const {
  auto ok = [](const std::string& s) {
    return s.empty() || s == "train" || s == "validation" || s == "test";
  };
  for (std::size_t i = 0; i < rules.size(); ++i) {
    if (rules[i].pattern.empty())
      return Error("split rules: rule " + std::to_string(i) + " has an empty pattern");
    if (!ok(rules[i].split))
      return Error("split rules: rule " + std::to_string(i) + ": split '" + rules[i].split +
                   "' (expected train, validation, test or \"\" to exclude)");
  }
  if (!ok(unmatched))
    return Error("split rules: unmatched = '" + unmatched +
                 "' (expected train, validation, test or \"\")");
  return Status::Ok();
}

Expected<SplitRules> SplitRules::load(const std::string& path) {
  MOJO_ASSIGN_OR_RETURN(std::string text, readFile(path));
  auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return Error(path + ": not a JSON object");
  if (!j.contains("rules") || !j["rules"].is_array())
    return Error(path + ": field 'rules' must be an array of {pattern, split, reason}");
  SplitRules r;
  r.name = path;
  for (std::size_t i = 0; i < j["rules"].size(); ++i) {
    const auto& e = j["rules"][i];
    if (!e.is_object() || !e.contains("pattern") || !e["pattern"].is_string() ||
        !e.contains("split") || !e["split"].is_string())
      return Error(path + ": rules[" + std::to_string(i) +
                   "] needs string fields pattern and split");
    r.rules.push_back({e["pattern"].get<std::string>(), e["split"].get<std::string>(),
                       e.value("reason", std::string("excluded by ") + path)});
  }
  if (j.contains("unmatched")) {
    if (!j["unmatched"].is_string()) return Error(path + ": field 'unmatched' must be a string");
    r.unmatched = j["unmatched"].get<std::string>();
  }
  if (auto st = r.validate(); !st.ok()) return Error(path + ": " + st.error().message());
  return r;
}

SplitRules::Decision SplitRules::classify(const std::string& path) const {
  std::error_code ec;
  const std::string abs = std::filesystem::absolute(std::filesystem::path(path), ec)
                              .lexically_normal()
                              .generic_string();
  for (const auto& rule : rules) {
    if (fnmatch(rule.pattern.c_str(), abs.c_str(), 0) == 0)
      return {rule.split, rule.split.empty() ? rule.reason : ""};
  }
  return {unmatched, unmatched.empty() ? "matches no split rule of " + name : ""};
}

std::string takeIdentity(const std::string& path) {
  std::string base = std::filesystem::path(path).filename().string();
  for (const char* ext : {".gz", ".bvh", ".amc", ".npz"}) {
    const std::string e(ext);
    if (base.size() > e.size() && base.compare(base.size() - e.size(), e.size(), e) == 0)
      base.resize(base.size() - e.size());
  }
  static const std::regex cmu("^0*([0-9]{1,3})_0*([0-9]{1,3})$");
  std::smatch m;
  if (std::regex_match(base, m, cmu)) return "cmu:" + m[1].str() + "_" + m[2].str();
  if (base.rfind("HDM_", 0) == 0) return "hdm05:" + base;
  return "";
}

}  // namespace mojo::engine
