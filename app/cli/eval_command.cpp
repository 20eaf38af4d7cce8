// `mojo eval CONFIG.json --out DIR`: the evaluation protocols of mojo-method.md section 7 on a
// dataset split: every configured run (a model, projection on/off, DLow or N(0, I), L) predicts K
// futures for every window, and the report gives Diversity, ADE, FDE, MMADE, MMFDE, FSE, body
// deformation (head / upper / lower torso), foot skating and bone deformation (joints of the
// fitted bodies), plus the ground truth's deformation and skating, in DIR/report.md and
// DIR/results.json. The paper's tables are configs of this (docs/evaluation.md).
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "app/cli/command_line.h"
#include "app/cli/commands.h"
#include "engine/body/body_model_file.h"
#include "engine/fit/pose_prior.h"
#include "engine/io/file_io.h"
#include "engine/metrics/body_deformation.h"
#include "engine/metrics/motion_metrics.h"
#include "engine/metrics/prediction_metrics.h"
#include "engine/motion/motion_dataset.h"
#include "model/predictor.h"

#ifndef MOJO_ASSETS_DIR
#define MOJO_ASSETS_DIR "assets"
#endif

namespace mojo::app {
namespace {

using Json = nlohmann::json;

int fail(const std::string& m, int code) {
  std::fprintf(stderr, "mojo eval: %s\n", m.c_str());
  return code;
}

std::vector<std::vector<Eigen::Vector3d>> framesOf(const float* v, int T, int M) {
  std::vector<std::vector<Eigen::Vector3d>> f(T);
  for (int t = 0; t < T; ++t)
    for (int m = 0; m < M; ++m) {
      const float* p = v + (static_cast<std::size_t>(t) * M + m) * 3;
      f[t].emplace_back(p[0], p[1], p[2]);
    }
  return f;
}

}  // namespace

int runEvalCommand(const std::vector<std::string>& args) {
  CommandLine cl("mojo eval [options] CONFIG.json --out DIR",
                 "Runs the configured predictions on every window of a dataset split and writes\n"
                 "DIR/report.md and DIR/results.json (docs/evaluation.md).",
                 {{"out", "DIR", "the report folder", ""},
                  {"windows", "N", "evaluate the first N windows only (0 = all)", ""}});
  if (auto st = cl.parse(args); !st.ok()) return fail(st.error().message(), 2);
  if (cl.helpRequested()) return std::printf("%s", cl.helpText().c_str()), 0;
  if (cl.positional().size() != 1 || !cl.has("out"))
    return fail("expected CONFIG.json and --out DIR", 2);
  auto text = engine::readFile(cl.positional()[0]);
  if (!text.ok()) return fail(text.error().message(), 2);
  Json cfg = Json::parse(*text, nullptr, false);
  if (cfg.is_discarded() || !cfg.is_object())
    return fail(cl.positional()[0] + ": not a JSON object", 2);
  for (auto it = cfg.begin(); it != cfg.end(); ++it) {
    static const std::set<std::string> known = {"dataset", "split",   "samples", "seed",
                                                "windows", "threads", "runs",    "comment",
                                                "title",   "paper",   "claims"};
    if (!known.count(it.key()))
      return fail(cl.positional()[0] + ": unknown field '" + it.key() + "'", 2);
  }
  if (!cfg.contains("dataset") || !cfg.contains("runs") || !cfg["runs"].is_array() ||
      cfg["runs"].empty())
    return fail(cl.positional()[0] + ": 'dataset' and a non-empty 'runs' array are required", 2);
  int K = cfg.value("samples", 50), windows = cfg.value("windows", 0),
      threads = cfg.value("threads", 0);
  const unsigned long seed = cfg.value("seed", 0UL);
  if (cl.has("windows")) {
    auto w = cl.getInt("windows");
    if (!w.ok() || *w < 0) return fail("--windows: expected a number >= 0", 2);
    windows = static_cast<int>(*w);
  }
  if (K < 1 || K > 1000 || threads < 0 || windows < 0)
    return fail(cl.positional()[0] + ": samples 1-1000, threads >= 0, windows >= 0 expected", 2);
  auto d = engine::readMotionDataset(cfg["dataset"].get<std::string>());
  if (!d.ok()) return fail(d.error().message(), 1);
  const int split = d->splitIndex(cfg.value("split", std::string("validation")));
  if (split < 0)
    return fail("the dataset has no split '" + cfg.value("split", std::string("validation")) + "'",
                2);
  std::vector<int> ws;
  for (int w = 0; w < d->numWindows(); ++w)
    if (d->window_split[w] == split && !d->window_mirrored[w]) ws.push_back(w);
  if (windows > 0 && static_cast<int>(ws.size()) > windows) ws.resize(windows);
  if (ws.empty()) return fail("the split holds no windows", 1);

  const std::string body_path = std::string(MOJO_ASSETS_DIR) + "/body/mojo_body.npz";
  auto body = engine::loadBodyModel(body_path);
  if (!body.ok()) return fail(body.error().message(), 1);
  const std::string hash = engine::fnv1a64Hex(*engine::readFile(body_path));
  auto prior =
      engine::loadPosePrior(std::string(MOJO_ASSETS_DIR) + "/prior/mojo_body_pose_prior.json");
  const int T = d->windowFrames(), P = d->past_frames, F = d->future_frames;
  std::filesystem::create_directories(cl.get("out"));
  Json results = {{"config", cfg}, {"windows", ws.size()}, {"runs", Json::array()}};
  std::string md = "# " + cfg.value("title", std::string("MOJO evaluation")) + "\n\nDataset " +
                   cfg["dataset"].get<std::string>() + ", split " +
                   cfg.value("split", std::string("validation")) + ", " +
                   std::to_string(ws.size()) + " windows, K = " + std::to_string(K) + ", seed " +
                   std::to_string(seed) +
                   ". Metres unless marked; deformation in mm.\n\n"
                   "| run | Diversity | ADE | FDE | MMADE | MMFDE | FSE (1e-3) | deformation head "
                   "/ upper / lower | foot skating | BDF | seconds per window |\n"
                   "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& run : cfg["runs"]) {
    const std::string name = run.value("name", run.value("model", std::string("?")));
    auto layout_probe = model::Sampler::load(run.value("model", std::string()));
    if (!layout_probe.ok()) return fail(layout_probe.error().message(), 1);
    const std::string layout_name = (*layout_probe)->info().layout;
    const int li = d->layoutIndex(layout_name);
    if (li < 0) return fail(name + ": the dataset has no " + layout_name + " markers", 1);
    auto layout = engine::loadMarkerLayout(std::string(MOJO_ASSETS_DIR) + "/markers/mojo_body_" +
                                           layout_name + ".json");
    if (!layout.ok()) return fail(layout.error().message(), 1);
    auto predictor = model::Predictor::load(run["model"].get<std::string>(), *body, hash, *layout);
    if (!predictor.ok()) return fail(predictor.error().message(), 1);
    model::PredictOptions o;
    o.samples = K, o.seed = seed, o.threads = threads;
    o.projection = run.value("projection", false);
    o.dlow = run.value("dlow", true);
    o.bands = run.value("bands", -1);
    if (prior.ok() && run.value("prior", true)) {
      o.fit.pose_prior = &*prior;
      o.fit.learned_prior_weight = run.value("prior_weight", 1e-3);
    }
    if (auto st = o.validate((*predictor)->info()); !st.ok())
      return fail(name + ": " + st.error().message(), 2);
    const int M = layout->size(), D = 3 * M;
    auto groups = engine::deformationGroups(layout->names);
    const int lhee = layout->find("LHEE"), rhee = layout->find("RHEE");
    // Multimodal ground truth from the last observed frames.
    std::vector<float> last;
    for (int w : ws) {
      const float* v = d->markers[li].data() + (static_cast<std::size_t>(w) * T + P - 1) * D;
      last.insert(last.end(), v, v + D);
    }
    auto mm = engine::multimodalGroups(last, static_cast<int>(ws.size()), D, 0.5);
    std::map<std::string, double> sum;
    const auto start = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < ws.size(); ++i) {
      const float* v = d->markers[li].data() + static_cast<std::size_t>(ws[i]) * T * D;
      std::vector<float> history(v, v + P * D);
      auto r = (*predictor)->predict(history, o);
      if (!r.ok())
        return fail(name + ", window " + std::to_string(ws[i]) + ": " + r.error().message(), 1);
      const float* pred = (*r)->marker_positions.data();
      const float* gt = v + P * D;
      auto m = engine::sampleSetMetrics(pred, gt, K, F, D);
      sum["diversity"] += m.diversity, sum["ade"] += m.ade, sum["fde"] += m.fde;
      std::vector<const float*> futures;
      for (int j : mm[i])
        futures.push_back(d->markers[li].data() + (static_cast<std::size_t>(ws[j]) * T + P) * D);
      double mmade = 0, mmfde = 0;
      engine::multimodalErrors(pred, K, F, D, futures, &mmade, &mmfde);
      sum["mmade"] += mmade, sum["mmfde"] += mmfde;
      sum["fse"] += engine::frequencySpectraEntropy(pred, K, gt, F, D);
      const auto gt_frames = framesOf(v + (P - 1) * D, F + 1, M);  // last observed + future
      for (int k = 0; k < K; ++k) {
        auto frames = framesOf(pred + static_cast<std::size_t>(k) * F * D, F, M);
        if (groups.ok()) {
          auto b = engine::bodyDeformation(frames, *groups);
          sum["def_head"] += b.head / K, sum["def_upper"] += b.upper_torso / K,
              sum["def_lower"] += b.lower_torso / K;
        }
        if (lhee >= 0 && rhee >= 0) {
          frames.insert(frames.begin(), gt_frames[0]);
          sum["skating"] += engine::footSkatingRatio(frames, lhee, rhee) / K;
        }
        if (o.projection) {
          auto joints =
              framesOf((*r)->joint_positions.data() + static_cast<std::size_t>(k) * F * 66, F, 22);
          sum["bdf"] += engine::boneDeformation(joints) / K;
        }
      }
      if (groups.ok()) {
        auto g = engine::bodyDeformation(
            std::vector<std::vector<Eigen::Vector3d>>(gt_frames.begin() + 1, gt_frames.end()),
            *groups);
        sum["gt_def_head"] += g.head, sum["gt_def_upper"] += g.upper_torso,
            sum["gt_def_lower"] += g.lower_torso;
      }
      if (lhee >= 0 && rhee >= 0)
        sum["gt_skating"] += engine::footSkatingRatio(gt_frames, lhee, rhee);
      std::fprintf(stderr, "\r  %s: window %zu/%zu ", name.c_str(), i + 1, ws.size());
    }
    std::fprintf(stderr, "\n");
    const double n = static_cast<double>(ws.size());
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    Json row = {{"name", name},   {"model", run["model"]}, {"projection", o.projection},
                {"dlow", o.dlow}, {"bands", o.bands},      {"seconds_per_window", secs / n}};
    for (const auto& [k, v] : sum) row[k] = v / n;
    results["runs"].push_back(row);
    char line[512];
    std::snprintf(
        line, sizeof line,
        "| %s | %.2f | %.3f | %.3f | %.3f | %.3f | %.2f | %.1f / %.1f / %.1f | %.3f | %s | %.2f "
        "|\n",
        name.c_str(), sum["diversity"] / n, sum["ade"] / n, sum["fde"] / n, sum["mmade"] / n,
        sum["mmfde"] / n, 1e3 * sum["fse"] / n, 1e3 * sum["def_head"] / n,
        1e3 * sum["def_upper"] / n, 1e3 * sum["def_lower"] / n, sum["skating"] / n,
        o.projection ? std::to_string(sum["bdf"] / n).substr(0, 6).c_str() : "-", secs / n);
    md += line;
    if (results["runs"].size() == 1) {
      std::snprintf(line, sizeof line,
                    "| ground truth | | | | | | | %.1f / %.1f / %.1f | %.3f | | |\n",
                    1e3 * sum["gt_def_head"] / n, 1e3 * sum["gt_def_upper"] / n,
                    1e3 * sum["gt_def_lower"] / n, sum["gt_skating"] / n);
      results["ground_truth"] = {{"def_head", sum["gt_def_head"] / n},
                                 {"def_upper", sum["gt_def_upper"] / n},
                                 {"def_lower", sum["gt_def_lower"] / n},
                                 {"skating", sum["gt_skating"] / n}};
      md += line;
    }
  }
  md += "\n" +
        cfg.value("paper",
                  std::string("The paper (AMASS, SMPL-X CMU-41 markers, ACCAD, K = 50, no "
                              "projection): MOJO Div 28.89, ADE 1.993, FDE 3.141, MMADE 2.042, "
                              "MMFDE 3.202; MOJO-DCT Div 25.35, ADE 1.991, FDE 3.216. Ground-truth "
                              "deformation 2.2 / 36 / 10 mm; without projection 70-100 mm. Not "
                              "directly comparable (other data and body).")) +
        "\n";
  // The paper's claims, checked on these numbers: each compares a metric of run a with run b
  // (or with the ground truth: b = "ground truth").
  if (cfg.contains("claims")) {
    if (!cfg["claims"].is_array()) return fail("claims: expected a list", 2);
    md += "\n## The paper's claims on our data\n\n| claim | ours | holds |\n|---|---|---|\n";
    results["claims"] = Json::array();
    auto value = [&](const std::string& run, const std::string& metric, double* out) {
      if (run == "ground truth") {
        if (!results.contains("ground_truth") || !results["ground_truth"].contains(metric))
          return false;
        *out = results["ground_truth"][metric].get<double>();
        return true;
      }
      for (const auto& r : results["runs"])
        if (r["name"] == run && r.contains(metric)) return *out = r[metric].get<double>(), true;
      return false;
    };
    for (const auto& c : cfg["claims"]) {
      const std::string text = c.value("claim", std::string("?")),
                        kind = c.value("kind", std::string());
      const std::string metric = c.value("metric", std::string()), a = c.value("a", std::string()),
                        b = c.value("b", std::string());
      double va = 0, vb = 0;
      if (!value(a, metric, &va) || !value(b, metric, &vb))
        return fail(
            "claim \"" + text + "\": no " + metric + " for run \"" + a + "\" or \"" + b + "\"", 2);
      const double tol = c.value("tolerance", 0.1), factor = c.value("factor", 1.0);
      bool holds = false;
      std::string rel;
      if (kind == "greater")
        holds = va > vb, rel = ">";
      else if (kind == "less")
        holds = va < vb, rel = "<";
      else if (kind == "within")
        holds = std::fabs(va - vb) <= tol * std::fabs(vb),
        rel = "within " + std::to_string(int(std::lround(100 * tol))) + " % of";
      else if (kind == "at_most")
        holds = va <= factor * vb, rel = "<= " + std::to_string(factor).substr(0, 4) + " x";
      else if (kind == "within_abs")
        holds = std::fabs(va - vb) <= tol,
        rel = "within " + std::to_string(tol).substr(0, 6) + " of";
      else
        return fail(
            "claim \"" + text + "\": kind must be greater, less, within, within_abs or at_most", 2);
      char line[512];
      std::snprintf(line, sizeof line, "| %s | %s %s: %.4g %s %s %.4g | %s |\n", text.c_str(),
                    metric.c_str(), a.c_str(), va, rel.c_str(), b.c_str(), vb,
                    holds ? "yes" : "**no**");
      md += line;
      results["claims"].push_back({{"claim", text},
                                   {"metric", metric},
                                   {"a", a},
                                   {"b", b},
                                   {"value_a", va},
                                   {"value_b", vb},
                                   {"kind", kind},
                                   {"holds", holds}});
    }
  }
  if (auto st = engine::writeFileAtomic(cl.get("out") + "/report.md", md); !st.ok())
    return fail(st.error().message(), 1);
  if (auto st = engine::writeFileAtomic(cl.get("out") + "/results.json", results.dump(1) + "\n");
      !st.ok())
    return fail(st.error().message(), 1);
  std::printf("%s", md.c_str());
  std::printf("wrote %s/report.md and results.json\n", cl.get("out").c_str());
  return 0;
}

}  // namespace mojo::app
