// `mojo eval` of takes (app/cli/eval_takes.cpp): the config's "takes" object read and checked,
// the takes evaluated (model/take_evaluation.h), report.md and results.json written.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "engine/io/error.h"
#include "model/take_evaluation.h"

namespace mojo::app {

struct TakeEvalConfig {
  model::TakeEvalOptions takes;
  std::string model;  // "" = the shipped default
  int samples = 10;   // K per step
  unsigned long seed = 0;
};

bool isTakeEvalConfig(const nlohmann::json& config);
// `file` names the config in messages; paths in it are relative to its folder.
engine::Expected<TakeEvalConfig> parseTakeEvalConfig(const std::string& file,
                                                     const nlohmann::json& config);
// Writes out/report.md and out/results.json; returns the report.
engine::Expected<std::string> runTakeEvaluation(const TakeEvalConfig& config,
                                                const std::string& out);

}  // namespace mojo::app
