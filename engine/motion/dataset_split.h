// Which split (train / validation / test) a clip belongs to, by performer: ordered glob rules on
// the clip's absolute path (fnmatch, '*' also crosses '/'), the first match wins; a rule with an
// empty split excludes the clip with its reason. The default rules are the split suggested in
// ../shared/data/mocap/README.md (CMU subjects and HDM05 actors; cmu_li2018 by its folders).
// Takes that are the same recording as an earlier clip are excluded as duplicates: CMU takes by
// their SS_TT name, HDM05 takes by their HDM_* name, and MANIFEST rows with a duplicate_of field.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "engine/io/error.h"

namespace mojo::engine {

struct SplitRule {
  std::string pattern;  // glob on the absolute path, e.g. "*/cmu_mb/0[38]/*"
  std::string split;    // "train", "validation", "test", or "" to exclude
  std::string reason;   // why (shown for exclusions)
};

struct SplitRules {
  std::string name = "default";
  std::vector<SplitRule> rules;
  std::string unmatched = "train";  // split of clips no rule matches; "" excludes them

  // The default: ../shared/data/mocap/README.md's suggested split.
  static SplitRules sharedMocapDefault();
  // JSON: {"rules": [{"pattern": ..., "split": ..., "reason": ...}], "unmatched": "train"}.
  static Expected<SplitRules> load(const std::string& path);

  struct Decision {
    std::string split;  // "" = excluded
    std::string reason;
  };
  Decision classify(const std::string& path) const;
  Status validate() const;
};

// The identity of the recorded take, for duplicate detection: "cmu:SS_TT" for CMU names,
// "hdm05:<name>" for HDM05 names, else "" (no duplicate detection by name).
std::string takeIdentity(const std::string& path);

}  // namespace mojo::engine
