#include "model/source_weights.h"

#include <fnmatch.h>

#include <cmath>
#include <sstream>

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
    w.pattern = entry.substr(0, eq);
    const auto first = w.pattern.find_first_not_of(" \t");
    if (first == std::string::npos) return Error(where + ": the pattern is empty");
    w.pattern = w.pattern.substr(first, w.pattern.find_last_not_of(" \t") - first + 1);
    const std::string number = entry.substr(eq + 1);
    std::size_t used = 0;
    try {
      w.weight = std::stod(number, &used);
    } catch (...) {
      used = 0;
    }
    if (used == 0 || number.find_first_not_of(" \t", used) != std::string::npos)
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

std::string sourceWeightsText(const std::vector<SourceWeight>& weights) {
  std::string out;
  for (const auto& w : weights) {
    std::ostringstream number;
    number.precision(17);
    number << w.weight;
    out += (out.empty() ? "" : ",") + w.pattern + "=" + number.str();
  }
  return out;
}

double sourceWeightOf(const std::vector<SourceWeight>& weights, const std::string& path,
                      int* matched) {
  for (std::size_t k = 0; k < weights.size(); ++k)
    if (fnmatch(weights[k].pattern.c_str(), path.c_str(), 0) == 0) {
      if (matched) *matched = static_cast<int>(k);
      return weights[k].weight;
    }
  if (matched) *matched = -1;
  return 1;
}

}  // namespace mojo::model
