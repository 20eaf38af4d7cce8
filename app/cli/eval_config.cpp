#include "app/cli/eval_config.h"

#include <filesystem>
#include <limits>

#include "engine/util/json_reader.h"
#include "engine/util/option_table.h"

namespace mojo::app {
namespace {

using Json = nlohmann::json;
using engine::OptionTable;

constexpr double kCount = std::numeric_limits<int>::max();  // a count: a whole number >= 0

// The evaluation's fields of the config; the defaults are EvalOptions' (the ranges proper are
// EvalOptions::validate()'s).
const OptionTable<model::EvalOptions>& optionsTable() {
  static const OptionTable<model::EvalOptions> t = [] {
    using O = model::EvalOptions;
    OptionTable<O> t;
    t.text("dataset", &O::dataset, "FILE", "a `mojo prepare` dataset (relative: to the config)");
    t.text("split", &O::split, "SPLIT", "the split evaluated");
    t.integer("samples", &O::samples, 0, kCount, "K", "futures per window");
    t.integer("seed", &O::seed, "S", "random seed");
    t.integer("seeds", &O::seeds, 0, kCount, "N",
              "sampling seeds seed .. seed + N - 1, model runs' numbers averaged over them");
    t.integer("windows", &O::windows, 0, kCount, "N", "the first N windows only (0: all)");
    t.integer("threads", &O::threads, 0, kCount, "N", "fitting threads (0: all cores)");
    return t;
  }();
  return t;
}

// The report's fields.
const OptionTable<EvalConfig>& reportTable() {
  static const OptionTable<EvalConfig> t = [] {
    OptionTable<EvalConfig> t;
    t.text("title", &EvalConfig::title, "TEXT", "the report's title");
    t.text("paper", &EvalConfig::paper, "TEXT", "the report's first paragraph");
    t.text("measure", &EvalConfig::measure, "markers|joints", "what Diversity to FSE measure");
    return t;
  }();
  return t;
}

// A model run's fields; the defaults are EvalRun's.
const OptionTable<model::EvalRun>& runTable() {
  static const OptionTable<model::EvalRun> t = [] {
    using R = model::EvalRun;
    OptionTable<R> t;
    t.text("name", &R::name, "NAME", "the run's name (default: the model path)");
    t.text("model", &R::model, "FILE", "the model (relative: to the config)");
    t.boolean("projection", &R::projection, "recursive projection");
    t.boolean("contacts", &R::contacts, "projection fits with contacts");
    t.boolean("normalize_size", &R::normalize_size,
              "the network sees the history at its training body size (models with a size "
              "reference)");
    t.boolean("dlow", &R::dlow, "DLow sampling on the lowest bands");
    t.integer("bands", &R::bands, -1, kCount, "L", "DLow band threshold (-1: the model's)");
    t.boolean("prior", &R::prior, "the pose prior in projection fits");
    t.number("prior_weight", &R::prior_weight, "W", "the pose prior's weight");
    return t;
  }();
  return t;
}

// A baseline run's fields.
const OptionTable<model::EvalRun>& baselineTable() {
  static const OptionTable<model::EvalRun> t = [] {
    using R = model::EvalRun;
    OptionTable<R> t;
    t.text("name", &R::name, "NAME", "the run's name (default: the baseline's)");
    t.text("baseline", &R::baseline, "NAME", "the baseline");
    t.text("layout", &R::layout, "LAYOUT", "its markers (default: the first model run's)");
    return t;
  }();
  return t;
}

// Relative paths in the config name files beside it, not in the current folder.
std::string resolved(const std::string& path, const std::string& file) {
  const std::filesystem::path p(path);
  if (p.empty() || !p.is_relative()) return path;
  return (std::filesystem::path(file).parent_path() / p).lexically_normal().string();
}

engine::Status readRun(const Json& run, const std::string& file, const std::string& where,
                       model::EvalRun* r) {
  const bool baseline = run.is_object() && run.contains("baseline");
  const auto& table = baseline ? baselineTable() : runTable();
  MOJO_RETURN_IF_ERROR(table.readJson(
      run, baseline ? where + " (a baseline takes name, baseline, layout)" : where, r));
  r->model = resolved(r->model, file);
  if (!run.contains("name")) r->name = r->isBaseline() ? r->baseline : r->model;
  return engine::Status::Ok();
}

}  // namespace

engine::Expected<EvalConfig> parseEvalConfig(const std::string& file, const std::string& text) {
  Json cfg = Json::parse(text, nullptr, false);
  if (cfg.is_discarded() || !cfg.is_object()) return engine::Error(file + ": not a JSON object");
  EvalConfig c;
  model::EvalOptions& o = c.options;
  {
    engine::JsonReader r(cfg, file);
    optionsTable().read(r, &o);
    reportTable().read(r, &c);
    r.array("runs").array("claims").any("comment");
    MOJO_RETURN_IF_ERROR(r.finish());
  }
  std::vector<model::EvalRun> runs;
  if (cfg.contains("runs"))
    for (std::size_t i = 0; i < cfg["runs"].size(); ++i)
      MOJO_RETURN_IF_ERROR(readRun(cfg["runs"][i], file, file + ": runs[" + std::to_string(i) + "]",
                                   &runs.emplace_back()));
  if (!cfg.contains("dataset") || runs.empty())
    return engine::Error(file + ": 'dataset' and a non-empty 'runs' array are required");
  if (c.measure != "markers" && c.measure != "joints")
    return engine::Error(file + ": measure must be \"markers\" or \"joints\", found \"" +
                         c.measure + "\"");
  o.measure_joints = c.measure == "joints";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (!cfg["runs"][i].contains("baseline") && !cfg["runs"][i].contains("model"))
      return engine::Error(file + ": every run needs a \"model\" path (or a \"baseline\")");
    o.runs.push_back(runs[i]);
  }
  o.dataset = resolved(o.dataset, file);
  if (cfg.contains("claims")) c.claims = cfg["claims"];
  // The config as read, its paths resolved (results.json).
  cfg["dataset"] = o.dataset;
  for (std::size_t i = 0; i < runs.size(); ++i)
    if (cfg["runs"][i].contains("model")) cfg["runs"][i]["model"] = runs[i].model;
  c.raw = cfg;
  return c;
}

}  // namespace mojo::app
