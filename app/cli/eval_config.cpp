#include "app/cli/eval_config.h"

#include <filesystem>

#include "app/cli/json_fields.h"

namespace mojo::app {
namespace {

using Json = nlohmann::json;

engine::Status checkTopLevelFields(const Json& cfg, const std::string& file) {
  using K = FieldKind;
  return checkFields(cfg,
                     {{"dataset", K::kString},
                      {"split", K::kString},
                      {"samples", K::kCount},
                      {"seed", K::kCount},
                      {"windows", K::kCount},
                      {"threads", K::kCount},
                      {"runs", K::kArray},
                      {"comment", K::kAny},
                      {"title", K::kString},
                      {"paper", K::kString},
                      {"claims", K::kArray},
                      {"measure", K::kString}},
                     file);
}

engine::Status checkRunFields(const Json& run, const std::string& where) {
  using K = FieldKind;
  auto st = run.is_object() && run.contains("baseline")
                ? checkFields(
                      run, {{"name", K::kString}, {"baseline", K::kString}, {"layout", K::kString}},
                      where + " (a baseline takes name, baseline, layout)")
                : checkFields(run,
                              {{"name", K::kString},
                               {"model", K::kString},
                               {"projection", K::kBool},
                               {"contacts", K::kBool},
                               {"dlow", K::kBool},
                               {"bands", K::kNumber},
                               {"prior", K::kBool},
                               {"prior_weight", K::kNumber}},
                              where);
  if (!st.ok()) return st;
  if (run.contains("bands") && (!run["bands"].is_number_integer() || run["bands"] < -1))
    return engine::Error(where + ": field 'bands' must be a whole number >= -1 (-1 = the model's)");
  return engine::Status::Ok();
}

// Relative paths in the config name files beside it, not in the current folder.
void resolvePaths(Json* cfg, const std::string& file) {
  const std::filesystem::path folder = std::filesystem::path(file).parent_path();
  auto resolve = [&](Json& v) {
    if (!v.is_string()) return;
    const std::filesystem::path p(v.get<std::string>());
    if (!p.empty() && p.is_relative()) v = (folder / p).lexically_normal().string();
  };
  resolve((*cfg)["dataset"]);
  for (auto& run : (*cfg)["runs"])
    if (run.is_object() && run.contains("model")) resolve(run["model"]);
}

model::EvalRun runOf(const Json& run) {
  model::EvalRun r;
  r.baseline = run.value("baseline", std::string());
  r.model = run.value("model", std::string());
  r.layout = run.value("layout", std::string());
  r.name = run.value("name", r.isBaseline() ? r.baseline : r.model);
  r.projection = run.value("projection", false);
  r.contacts = run.value("contacts", false);
  r.dlow = run.value("dlow", true);
  r.bands = run.value("bands", -1);
  r.prior = run.value("prior", true);
  r.prior_weight = run.value("prior_weight", r.prior_weight);
  return r;
}

}  // namespace

engine::Expected<EvalConfig> parseEvalConfig(const std::string& file, const std::string& text) {
  Json cfg = Json::parse(text, nullptr, false);
  if (cfg.is_discarded() || !cfg.is_object()) return engine::Error(file + ": not a JSON object");
  MOJO_RETURN_IF_ERROR(checkTopLevelFields(cfg, file));
  if (cfg.contains("runs"))
    for (std::size_t i = 0; i < cfg["runs"].size(); ++i)
      MOJO_RETURN_IF_ERROR(
          checkRunFields(cfg["runs"][i], file + ": runs[" + std::to_string(i) + "]"));
  if (!cfg.contains("dataset") || !cfg.contains("runs") || !cfg["runs"].is_array() ||
      cfg["runs"].empty())
    return engine::Error(file + ": 'dataset' and a non-empty 'runs' array are required");
  resolvePaths(&cfg, file);
  EvalConfig c;
  model::EvalOptions& o = c.options;
  o.dataset = cfg["dataset"].get<std::string>();
  o.split = cfg.value("split", o.split);
  o.samples = cfg.value("samples", o.samples);
  o.windows = cfg.value("windows", o.windows);
  o.threads = cfg.value("threads", o.threads);
  o.seed = cfg.value("seed", o.seed);
  const std::string measure = cfg.value("measure", std::string("markers"));
  if (measure != "markers" && measure != "joints")
    return engine::Error(file + ": measure must be \"markers\" or \"joints\", found \"" + measure +
                         "\"");
  o.measure_joints = measure == "joints";
  for (const auto& run : cfg["runs"]) {
    if (!run.is_object() || (!run.contains("baseline") && !run.contains("model")))
      return engine::Error(file + ": every run needs a \"model\" path (or a \"baseline\")");
    o.runs.push_back(runOf(run));
  }
  c.title = cfg.value("title", c.title);
  c.paper = cfg.value("paper", std::string());
  if (cfg.contains("claims")) c.claims = cfg["claims"];
  c.raw = cfg;
  return c;
}

}  // namespace mojo::app
