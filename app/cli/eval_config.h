// Reading a `mojo eval` config (docs/evaluation.md) into model::EvalOptions: every field's type
// checked (messages name the file, the place and the field), relative paths resolved against the
// config's folder, run names defaulted (a baseline's name, else the model path). The report's
// text fields (title, paper) and the claims stay JSON for the report.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "engine/io/error.h"
#include "model/evaluation.h"

namespace mojo::app {

struct EvalConfig {
  model::EvalOptions options;
  std::string title = "MOJO evaluation";
  std::string paper;                // "" = the default paragraph of the report
  std::string measure = "markers";  // or "joints" (options.measure_joints)
  nlohmann::json claims = nlohmann::json::array();
  nlohmann::json raw;  // the config as read (paths resolved), for results.json
};

// file: the config's path (for messages and relative paths); text: its contents.
engine::Expected<EvalConfig> parseEvalConfig(const std::string& file, const std::string& text);

}  // namespace mojo::app
