// The paper's claims in a `mojo eval` config (docs/evaluation.md): each compares one metric of
// run a with run b (or with the ground truth, b = "ground truth") by a kind: greater (a > b),
// less (a < b), within (|a - b| <= tolerance |b|), within_abs (|a - b| <= tolerance, in the
// metric's unit) or at_most (a <= factor b).
#pragma once

#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "engine/io/error.h"

namespace mojo::app {

// Every claim's kind and metric are known and a and b name runs (or "ground truth"); checked
// before any run is predicted.
engine::Status checkClaims(const nlohmann::json& claims, const std::set<std::string>& run_names);

// The claims on the numbers of `results` ("runs": [{name, metric...}], "ground_truth"): appends
// results["claims"] (each with its values and whether it holds) and returns the report's markdown
// section. An error when a run lacks the claim's metric.
engine::Expected<std::string> evaluateClaims(const nlohmann::json& claims, nlohmann::json* results);

}  // namespace mojo::app
