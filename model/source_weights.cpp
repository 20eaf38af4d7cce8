#include "model/source_weights.h"

#include <fnmatch.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "engine/io/text_parser.h"

namespace mojo::model {

using engine::Error;

engine::Expected<std::vector<SourceWeight>> parseSourceWeights(const std::string& text) {
  std::vector<SourceWeight> out;
  if (text.find_first_not_of(" \t") == std::string::npos) return out;
  std::stringstream in(text);
  std::string entry;
  for (int k = 1; std::getline(in, entry, ','); ++k) {
    const std::string where = "source_weights: entry " + std::to_string(k) + " (\"" + entry + "\")";
    const auto eq = entry.rfind('=');
    if (eq == std::string::npos)
      return Error(where + ": expected PATTERN=WEIGHT, e.g. \"*/cmu_daz_dance/*=0.3\"");
    SourceWeight w;
    w.pattern = std::string(engine::trim(std::string_view(entry).substr(0, eq)));
    if (w.pattern.empty()) return Error(where + ": the pattern is empty");
    const std::string number(engine::trim(std::string_view(entry).substr(eq + 1)));
    if (!engine::parseDouble(number, &w.weight))
      return Error(where + ": the weight must be a number from 0 to 100, not \"" + number + "\"");
    if (!(std::isfinite(w.weight) && w.weight >= 0 && w.weight <= 100))
      return Error(where + ": the weight must be 0 to 100, not " + number);
    for (const auto& before : out)
      if (before.pattern == w.pattern)
        return Error(where + ": the pattern \"" + w.pattern + "\" is given twice");
    out.push_back(w);
  }
  if (!text.empty() && text.back() == ',')
    return Error("source_weights: a trailing ',' (expected PATTERN=WEIGHT after it)");
  return out;
}

std::string formatSourceWeights(const std::vector<SourceWeight>& weights) {
  std::string out;
  for (const auto& w : weights) {
    char number[32] = "";
    if (w.weight == std::floor(w.weight)) {  // weights are 0 to 100: "10", not "1e+01"
      std::snprintf(number, sizeof number, "%.0f", w.weight);
    } else {
      for (int digits = 1; digits <= 17; ++digits) {  // the shortest form that reads back
        std::snprintf(number, sizeof number, "%.*g", digits, w.weight);
        if (std::strtod(number, nullptr) == w.weight) break;
      }
    }
    if (!out.empty()) out += ',';
    out += w.pattern + '=' + number;
  }
  return out;
}

bool sourcePatternMatches(const SourceWeight& weight, const std::string& path) {
  return fnmatch(weight.pattern.c_str(), path.c_str(), 0) == 0;
}

double sourceWeightOf(const std::vector<SourceWeight>& weights, const std::string& path,
                      int* matched) {
  for (std::size_t k = 0; k < weights.size(); ++k)
    if (sourcePatternMatches(weights[k], path)) {
      if (matched) *matched = static_cast<int>(k);
      return weights[k].weight;
    }
  if (matched) *matched = -1;
  return 1;
}

}  // namespace mojo::model
