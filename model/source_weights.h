// Per-source weights of the random training windows (TrainConfig::source_weights,
// docs/training.md "Random windows"): how often windows are drawn from a clip, relative to its
// frames. Torch-free.
//
// Text form (a training config's "source_weights" string):
//   "PATTERN=W[,PATTERN=W...]"
// PATTERN: a shell pattern (fnmatch: * ? [...], \ escapes; '*' also matches '/'; no ',', which
// separates the entries) matched against a clip's path as the dataset records it (absolute
// where `mojo prepare` was given absolute paths, so start a pattern with '*':
// "*/cmu_daz_dance/*"). The first pattern that matches a clip gives its weight; a clip no
// pattern matches weighs 1. W: a weight from 0 (never drawn) to 100. A frame of a clip of weight
// W is drawn W times as often as a frame of a clip of weight 1.
#pragma once

#include <string>
#include <vector>

#include "engine/io/error.h"

namespace mojo::model {

struct SourceWeight {
  std::string pattern;
  double weight = 1;
};

// The weights of the text form above; an error naming the entry and what was expected. An empty
// text is no weights (every clip weighs 1).
engine::Expected<std::vector<SourceWeight>> parseSourceWeights(const std::string& text);

// The weight of the clip at `path`, and (matched != nullptr) the index of the pattern that gave
// it (-1: none matched, weight 1).
double sourceWeightOf(const std::vector<SourceWeight>& weights, const std::string& path,
                      int* matched = nullptr);

// The canonical text form of `weights`: "PATTERN=W" entries joined by ',' without spaces, each
// weight in the shortest decimal form that reads back to it ("0.25", "3"). Texts that parse to
// the same weights print the same (the resume key compares this form).
std::string formatSourceWeights(const std::vector<SourceWeight>& weights);

// Whether `weight`'s pattern matches the clip at `path`.
bool sourcePatternMatches(const SourceWeight& weight, const std::string& path);

}  // namespace mojo::model
