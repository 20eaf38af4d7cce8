// `mojo eval CONFIG.json --out DIR`: the evaluation protocols of docs/method.md section 7 on a
// dataset split (docs/evaluation.md). The config is read by app/cli/eval_config.h, the runs are
// evaluated by model/evaluation.h, the claims checked by app/cli/eval_claims.h and the report
// written by app/cli/eval_report.h; this file only connects them.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "app/cli/command_line.h"
#include "app/cli/commands.h"
#include "app/cli/eval_claims.h"
#include "app/cli/eval_config.h"
#include "app/cli/eval_report.h"
#include "app/cli/eval_takes.h"
#include "engine/io/file_io.h"
#include "model/evaluation.h"

namespace mojo::app {
namespace {

using Json = nlohmann::json;

const CommandFailure fail{"eval"};

CommandLine evalCommandLine() {
  return CommandLine(
      "mojo eval [options] CONFIG.json --out DIR",
      "Runs the configured predictions on every window of a dataset split and writes\n"
      "DIR/report.md and DIR/results.json (docs/evaluation.md). A config with a \"takes\"\n"
      "object makes long takes from clips instead and measures them per segment\n"
      "(docs/evaluation.md, \"Takes\").",
      {{"out", "DIR", "the report folder", ""},
       forceOption(),
       {"windows", "N", "evaluate the first N windows only (0 = all)", ""},
       {"check", "", "check the config, its models and dataset, then stop", ""}});
}

// The config with the command line's overrides; runs and claims checked before anything runs
// (a mistake in the last claim must not cost the minutes of the runs before it).
engine::Expected<EvalConfig> readConfig(const CommandLine& cl) {
  const std::string& file = cl.positional()[0];
  MOJO_ASSIGN_OR_RETURN(auto text, engine::readFile(file));
  MOJO_ASSIGN_OR_RETURN(auto config, parseEvalConfig(file, text));
  if (cl.has("windows")) {
    auto w = cl.getInt("windows");
    if (!w.ok() || *w < 0) return engine::Error("--windows: expected a number >= 0");
    config.options.windows = static_cast<int>(*w);
  }
  if (auto st = config.options.validate(); !st.ok()) return st.error().withContext(file);
  std::set<std::string> names;
  for (const auto& run : config.options.runs) names.insert(run.name);
  if (auto st = checkClaims(config.claims, names); !st.ok()) return st.error().withContext(file);
  return config;
}

// Every run, then results.json and report.md in `out`.
int evaluateAndReport(model::Evaluation& evaluation, const EvalConfig& config,
                      const std::string& out) {
  std::vector<model::EvalRunResult> runs;
  // On a terminal the window count is redrawn in place; into a file or pipe (a log), a line per
  // tenth of the windows, so the log stays readable.
  const bool tty = isatty(fileno(stderr));
  for (std::size_t ri = 0; ri < config.options.runs.size(); ++ri) {
    const model::EvalRun& run = config.options.runs[ri];
    // Baselines are deterministic: one seed.
    const int seeds = run.isBaseline() ? 1 : config.options.seeds;
    std::vector<model::EvalRunResult> per_seed;
    for (int s = 0; s < seeds; ++s) {
      const std::string name =
          seeds > 1 ? run.name + " (seed " + std::to_string(config.options.seed + s) + ")"
                    : run.name;
      auto r = evaluation.evaluate(
          ri,
          [&](int w, int n) {
            if (tty) {
              std::fprintf(stderr, "\r  %s: window %d/%d ", name.c_str(), w, n);
            } else if (w == n || (n >= 10 && w % (n / 10) == 0)) {
              std::fprintf(stderr, "  %s: window %d/%d\n", name.c_str(), w, n);
            }
          },
          static_cast<unsigned long>(s));
      if (tty) std::fprintf(stderr, "\n");
      if (!r.ok()) return fail(r.error().message(), 1);
      per_seed.push_back(std::move(*r));
    }
    runs.push_back(model::averageOverSeeds(per_seed));
  }
  const model::EvalGroundTruth truth = evaluation.groundTruth();
  Json results = {{"config", config.raw},
                  {"windows", evaluation.windows().size()},
                  {"measure", config.options.measure_joints ? "joints" : "markers"},
                  {"runs", Json::array()}};
  for (const auto& r : runs) results["runs"].push_back(evalRunJson(r));
  results["ground_truth"] = evalGroundTruthJson(truth);
  std::string md = evalReportMarkdown(config, evaluation.windows().size(), runs, truth);
  if (!config.claims.empty()) {
    auto table = evaluateClaims(config.claims, &results);
    if (!table.ok()) return fail(table.error().message(), 2);
    md += *table;
  }
  std::filesystem::create_directories(out);
  if (auto st = engine::writeFileAtomic(out + "/report.md", md); !st.ok())
    return fail(st.error().message(), 1);
  if (auto st = engine::writeFileAtomic(
          out + "/results.json",
          results.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
      !st.ok())
    return fail(st.error().message(), 1);
  std::printf("%s", md.c_str());
  std::printf("wrote %s/report.md and results.json\n", out.c_str());
  return 0;
}

// A config with a "takes" object: long-horizon takes instead of windows (app/cli/eval_takes.h).
// -1 when the config is not one.
int maybeEvaluateTakes(const CommandLine& cl) {
  const std::string& file = cl.positional()[0];
  auto text = engine::readFile(file);
  if (!text.ok()) return -1;  // readConfig reports it
  const auto json = Json::parse(*text, nullptr, false);
  if (!isTakeEvalConfig(json)) return -1;
  auto config = parseTakeEvalConfig(file, json);
  if (!config.ok()) return fail(config.error().message(), 2);
  if (cl.has("check")) {
    std::printf("%s: takes of %g s from the %s split: ok\n", file.c_str(), config->takes.seconds,
                config->takes.split.c_str());
    return 0;
  }
  auto md = runTakeEvaluation(*config, cl.get("out"));
  if (!md.ok()) return fail(md.error().message(), 1);
  std::printf("%s", md->c_str());
  std::printf("wrote %s/report.md and results.json\n", cl.get("out").c_str());
  return 0;
}

}  // namespace

int runEvalCommand(const std::vector<std::string>& args) {
  CommandLine cl = evalCommandLine();
  if (auto st = cl.parse(args); !st.ok()) return fail(st.error().message(), 2);
  if (cl.helpRequested()) return std::printf("%s", cl.helpText().c_str()), 0;
  if (cl.positional().size() != 1 || (!cl.has("out") && !cl.has("check")))
    return fail("expected CONFIG.json and --out DIR (or --check)", 2);
  if (cl.has("out")) {
    if (auto why =
            refuseExistingOutput(cl.get("out"), cl.has("force"), {"report.md", "results.json"});
        !why.empty())
      return fail(why, 2);
  }
  if (int rc = maybeEvaluateTakes(cl); rc >= 0) return rc;
  auto config = readConfig(cl);
  if (!config.ok()) return fail(config.error().message(), 2);
  auto evaluation = model::Evaluation::load(config->options);
  if (!evaluation.ok()) return fail(evaluation.error().message(), 1);
  if (auto st = (*evaluation)->checkRuns(); !st.ok()) return fail(st.error().message(), 2);
  if ((*evaluation)->windows().empty()) return fail("the split holds no windows", 1);
  if (cl.has("check")) {
    std::printf("%s: %zu runs, %zu claims, %zu windows of %s: ok\n", cl.positional()[0].c_str(),
                config->options.runs.size(), config->claims.size(), (*evaluation)->windows().size(),
                config->options.dataset.c_str());
    return 0;
  }
  return evaluateAndReport(**evaluation, *config, cl.get("out"));
}

}  // namespace mojo::app
