// `mojo eval`'s outputs from model/evaluation.h results: results.json (every number) and
// report.md (the tables of docs/evaluation.md: the metrics table with the ground truth's row,
// realism, and per motion category).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/cli/eval_config.h"
#include "model/evaluation.h"

namespace mojo::app {

// One run's row of results.json.
nlohmann::json evalRunJson(const model::EvalRunResult& run);
// results.json's "ground_truth".
nlohmann::json evalGroundTruthJson(const model::EvalGroundTruth& truth);

// The report's markdown, without the claims section (appended by the caller).
std::string evalReportMarkdown(const EvalConfig& config, std::size_t windows,
                               const std::vector<model::EvalRunResult>& runs,
                               const model::EvalGroundTruth& truth);

}  // namespace mojo::app
