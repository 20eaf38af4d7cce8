// `mojo eval CONFIG.json --out DIR`: the evaluation protocols of docs/method.md section 7 on a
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
#include "app/cli/eval_claims.h"
#include "app/cli/json_fields.h"
#include "engine/body/body_model_file.h"
#include "engine/fit/pose_prior.h"
#include "engine/io/file_io.h"
#include "engine/metrics/baselines.h"
#include "engine/metrics/body_deformation.h"
#include "engine/metrics/motion_metrics.h"
#include "engine/metrics/prediction_metrics.h"
#include "engine/motion/motion_dataset.h"
#include "engine/util/assets.h"
#include "model/predictor.h"

#ifndef MOJO_ASSETS_DIR
#define MOJO_ASSETS_DIR "assets"
#endif

namespace mojo::app {
namespace {

using Json = nlohmann::json;

const CommandFailure fail{"eval"};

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
                  forceOption(),
                  {"windows", "N", "evaluate the first N windows only (0 = all)", ""},
                  {"check", "", "check the config, its models and dataset, then stop", ""}});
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
  auto text = engine::readFile(cl.positional()[0]);
  if (!text.ok()) return fail(text.error().message(), 2);
  Json cfg = Json::parse(*text, nullptr, false);
  if (cfg.is_discarded() || !cfg.is_object())
    return fail(cl.positional()[0] + ": not a JSON object", 2);
  {
    using K = FieldKind;
    const std::string& file = cl.positional()[0];
    if (auto st = checkFields(cfg,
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
        !st.ok())
      return fail(st.error().message(), 2);
    if (cfg.contains("runs")) {
      for (std::size_t i = 0; i < cfg["runs"].size(); ++i) {
        const auto& run = cfg["runs"][i];
        const std::string where = file + ": runs[" + std::to_string(i) + "]";
        auto st =
            run.is_object() && run.contains("baseline")
                ? checkFields(
                      run, {{"name", K::kString}, {"baseline", K::kString}, {"layout", K::kString}},
                      where + " (a baseline takes name, baseline, layout)")
                : checkFields(run,
                              {{"name", K::kString},
                               {"model", K::kString},
                               {"projection", K::kBool},
                               {"dlow", K::kBool},
                               {"bands", K::kNumber},
                               {"prior", K::kBool},
                               {"prior_weight", K::kNumber}},
                              where);
        if (!st.ok()) return fail(st.error().message(), 2);
        if (run.contains("bands") && (!run["bands"].is_number_integer() || run["bands"] < -1))
          return fail(where + ": field 'bands' must be a whole number >= -1 (-1 = the model's)", 2);
      }
    }
  }
  if (!cfg.contains("dataset") || !cfg.contains("runs") || !cfg["runs"].is_array() ||
      cfg["runs"].empty())
    return fail(cl.positional()[0] + ": 'dataset' and a non-empty 'runs' array are required", 2);
  // Relative paths in the config name files beside it, not in the current folder.
  {
    const std::filesystem::path folder = std::filesystem::path(cl.positional()[0]).parent_path();
    auto resolve = [&](nlohmann::json& v) {
      if (!v.is_string()) return;
      const std::filesystem::path p(v.get<std::string>());
      if (!p.empty() && p.is_relative()) v = (folder / p).lexically_normal().string();
    };
    resolve(cfg["dataset"]);
    for (auto& run : cfg["runs"])
      if (run.is_object() && run.contains("model")) resolve(run["model"]);
  }
  int K = cfg.value("samples", 50), windows = cfg.value("windows", 0),
      threads = cfg.value("threads", 0);
  const unsigned long seed = cfg.value("seed", 0UL);
  if (cl.has("windows")) {
    auto w = cl.getInt("windows");
    if (!w.ok() || *w < 0) return fail("--windows: expected a number >= 0", 2);
    windows = static_cast<int>(*w);
  }
  const std::string measure = cfg.value("measure", std::string("markers"));
  if (measure != "markers" && measure != "joints")
    return fail(cl.positional()[0] + ": measure must be \"markers\" or \"joints\", found \"" +
                    measure + "\"",
                2);
  const bool measure_joints = measure == "joints";
  if (K < 1 || K > 1000 || threads < 0 || windows < 0)
    return fail(cl.positional()[0] + ": samples 1-1000, threads >= 0, windows >= 0 expected", 2);
  // Runs and claims are checked before anything is predicted (a mistake in the last claim must
  // not cost the minutes of the runs before it).
  std::set<std::string> run_names;
  for (const auto& run : cfg["runs"]) {
    // Field names and types were checked above (checkFields).
    if (run.contains("baseline")) {
      if (auto b = engine::predictBaseline(run["baseline"].get<std::string>(),
                                           std::vector<float>(6 * 3, 0.f), 6, 3, 1, 15);
          !b.ok())
        return fail(cl.positional()[0] + ": " + b.error().message(), 2);
      const std::string name = run.value("name", run["baseline"].get<std::string>());
      if (!run_names.insert(name).second)
        return fail(cl.positional()[0] + ": two runs are named \"" + name + "\"", 2);
      continue;
    }
    if (!run.is_object() || !run.contains("model") || !run["model"].is_string())
      return fail(cl.positional()[0] + ": every run needs a \"model\" path (or a \"baseline\")", 2);
    const std::string name = run.value("name", run["model"].get<std::string>());
    if (!run_names.insert(name).second)
      return fail(cl.positional()[0] + ": two runs are named \"" + name + "\"", 2);
  }
  if (cfg.contains("claims")) {
    if (auto st = checkClaims(cfg["claims"], run_names); !st.ok())
      return fail(cl.positional()[0] + ": " + st.error().message(), 2);
  }
  std::vector<model::ModelInfo> infos;  // each run's model, loaded once here
  std::string first_layout;
  for (const auto& run : cfg["runs"]) {
    if (run.contains("baseline")) {
      infos.emplace_back();
      continue;
    }
    auto probe = model::Sampler::load(run["model"].get<std::string>());
    if (!probe.ok()) return fail(probe.error().message(), 1);
    infos.push_back((*probe)->info());
    if (first_layout.empty()) first_layout = infos.back().layout;
  }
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
  // A baseline predicts the measured points themselves: the 22 joints, or a layout's markers
  // (its "layout", else the first model run's, else the dataset's first).
  for (std::size_t ri = 0; ri < cfg["runs"].size(); ++ri) {
    const Json& run = cfg["runs"][ri];
    if (!run.contains("baseline")) continue;
    model::ModelInfo& info = infos[ri];
    info.kind = "baseline";
    info.fps = d->fps, info.past_frames = d->past_frames, info.future_frames = d->future_frames;
    if (measure_joints) {
      info.representation = "joints", info.dims = 66;
      continue;
    }
    std::string layout = run.value("layout", first_layout);
    if (layout.empty()) layout = d->layouts.empty() ? "" : d->layouts[0].name;
    const int li = d->layoutIndex(layout);
    if (li < 0) return fail("baseline run: the dataset has no '" + layout + "' markers", 2);
    info.representation = info.layout = layout;
    info.dims = 3 * static_cast<int>(d->layouts[li].markers.size());
  }
  // Every model run against the dataset: window lengths, frame rate and the layout's markers
  // (a smaller layout would be read past its end).
  for (std::size_t ri = 0; ri < cfg["runs"].size(); ++ri) {
    const model::ModelInfo& info = infos[ri];
    if (info.kind == "baseline") continue;
    const std::string& ds = cfg["dataset"].get<std::string>();
    if (info.past_frames != d->past_frames || info.future_frames != d->future_frames)
      return fail(ds + ": windows of " + std::to_string(d->past_frames) + " + " +
                      std::to_string(d->future_frames) + " frames; " + info.path + " needs " +
                      std::to_string(info.past_frames) + " + " + std::to_string(info.future_frames),
                  1);
    if (std::abs(info.fps - d->fps) > 1e-6)
      return fail(ds + ": " + std::to_string(d->fps) + " fps; " + info.path + " was trained at " +
                      std::to_string(info.fps),
                  1);
    if (info.representation.rfind("joints", 0) == 0) continue;
    const int li = d->layoutIndex(info.layout);
    if (li >= 0 && 3 * static_cast<int>(d->layouts[li].markers.size()) != info.dims)
      return fail(ds + ": its " + info.layout + " layout has " +
                      std::to_string(d->layouts[li].markers.size()) + " markers; " + info.path +
                      " reads " + std::to_string(info.dims / 3),
                  1);
  }
  if (cl.has("check")) {
    std::printf("%s: %zu runs, %zu claims, %zu windows of %s: ok\n", cl.positional()[0].c_str(),
                cfg["runs"].size(), cfg.contains("claims") ? cfg["claims"].size() : 0, ws.size(),
                cfg["dataset"].get<std::string>().c_str());
    return 0;
  }

  // The dataset's body (its recorded hash among the shipped bodies) and that body's prior.
  auto body_found = engine::bodyFor("", d->body_model_hash);
  if (!body_found.ok())
    return fail(cfg["dataset"].get<std::string>() + ": " + body_found.error().message(), 1);
  const std::string body_path = *body_found;
  auto body = engine::loadBodyModel(body_path);
  if (!body.ok()) return fail(body.error().message(), 1);
  const std::string hash = engine::fnv1a64Hex(*engine::readFile(body_path));
  auto prior = engine::loadPosePrior(engine::posePriorPath(body_path));
  const int T = d->windowFrames(), P = d->past_frames, F = d->future_frames;
  std::filesystem::create_directories(cl.get("out"));
  Json results = {
      {"config", cfg}, {"windows", ws.size()}, {"measure", measure}, {"runs", Json::array()}};
  std::string md =
      "# " + cfg.value("title", std::string("MOJO evaluation")) + "\n\nDataset " +
      cfg["dataset"].get<std::string>() + ", split " +
      cfg.value("split", std::string("validation")) + ", " + std::to_string(ws.size()) +
      " windows, K = " + std::to_string(K) + ", seed " + std::to_string(seed) +
      ". Metres unless marked; deformation in mm. " +
      (measure_joints ? "Diversity to FSE are measured on the 22 joints (of the fitted "
                        "bodies for marker models; BDF likewise).\n\n"
                      : "Diversity to FSE are measured on the markers.\n\n") +
      "| run | Diversity | ADE | FDE | MMADE | MMFDE | FSE (1e-3) | deformation head "
      "/ upper / lower | foot skating | BDF | ADE / FDE vs zero velocity | travel recorded / "
      "median sample (moving windows) | seconds per window |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  // Ground-truth deformation and skating (from the first marker run's layout) and bone
  // deformation (dataset joints); reported once, after the runs.
  std::map<std::string, double> gt_sum;
  bool gt_markers = false;
  for (int w : ws) {
    const float* j = d->joints.data() + (static_cast<std::size_t>(w) * T + P) * 66;
    gt_sum["bdf"] += engine::boneDeformation(framesOf(j, F, 22));
  }
  for (std::size_t ri = 0; ri < cfg["runs"].size(); ++ri) {
    const Json& run = cfg["runs"][ri];
    const std::string name =
        run.value("name", run.value("baseline", run.value("model", std::string("?"))));
    const model::ModelInfo& info = infos[ri];
    const bool joints_model = info.representation == "joints";
    if (!joints_model && info.representation != info.layout)
      return fail(name + ": representation '" + info.representation +
                      "': mojo eval measures marker models and joints models",
                  2);
    if (joints_model && !measure_joints)
      return fail(name +
                      ": a joints model predicts no markers; measure it on joints (\"measure\": "
                      "\"joints\")",
                  2);
    int li = -1;
    engine::MarkerLayout layout_value;
    if (!joints_model) {
      li = d->layoutIndex(info.layout);
      if (li < 0) return fail(name + ": the dataset has no " + info.layout + " markers", 1);
      auto layout = engine::loadMarkerLayout(engine::markerLayoutPath(body_path, info.layout));
      if (!layout.ok()) return fail(layout.error().message(), 1);
      layout_value = std::move(*layout);
    }
    const engine::MarkerLayout* layout = &layout_value;
    const bool baseline = run.contains("baseline");
    std::unique_ptr<model::Predictor> predictor;
    if (!baseline) {
      auto loaded = model::Predictor::load(run["model"].get<std::string>(), *body, hash, *layout);
      if (!loaded.ok()) return fail(loaded.error().message(), 1);
      predictor = std::move(*loaded);
    }
    model::PredictOptions o;
    o.samples = K, o.seed = seed, o.threads = threads;
    o.projection = run.value("projection", false);
    // Joints of marker models are the fitted bodies' (fitted without feeding back when off).
    o.fit_unprojected = measure_joints && !joints_model && !o.projection;
    o.dlow = run.value("dlow", true);
    o.bands = run.value("bands", -1);
    if (prior.ok() && run.value("prior", true)) {
      o.fit.pose_prior = &*prior;
      o.fit.learned_prior_weight = run.value("prior_weight", 1e-3);
    }
    if (predictor) {
      if (auto st = o.validate(predictor->info()); !st.ok())
        return fail(name + ": " + st.error().message(), 2);
    } else {
      o.projection = false, o.dlow = false;
    }
    const int M = info.dims / 3, D = info.dims;  // the model's points (markers or 22 joints)
    // The input windows (the model's representation) and the measured ones (Dm values a frame).
    const std::vector<float>& input = joints_model ? d->joints : d->markers[li];
    const std::vector<float>& measured = measure_joints ? d->joints : d->markers[li];
    const int Dm = measure_joints ? 66 : D;
    auto groups = engine::deformationGroups(layout->names);
    const int lhee = joints_model ? -1 : layout->find("LHEE"),
              rhee = joints_model ? -1 : layout->find("RHEE");
    const bool deformation = !joints_model && groups.ok();
    // Multimodal ground truth from the last observed frames.
    std::vector<float> last;
    for (int w : ws) {
      const float* v = measured.data() + (static_cast<std::size_t>(w) * T + P - 1) * Dm;
      last.insert(last.end(), v, v + Dm);
    }
    auto mm = engine::multimodalGroups(last, static_cast<int>(ws.size()), Dm, 0.5);
    std::map<std::string, double> sum;
    Json travel = Json::array();  // per window: the recording's and the samples' travel (m)
    const auto start = std::chrono::steady_clock::now();
    bool has_bdf = false;
    for (std::size_t i = 0; i < ws.size(); ++i) {
      const float* v = input.data() + static_cast<std::size_t>(ws[i]) * T * D;
      std::vector<float> history(v, v + P * D);
      std::vector<float> out;
      const float* joints = nullptr;  // to measure bone deformation on
      int Kr = K;                     // this run's samples
      std::shared_ptr<const model::PredictionResult> r;
      if (baseline) {
        auto b =
            engine::predictBaseline(run["baseline"].get<std::string>(), history, P, D, F, d->fps);
        if (!b.ok())
          return fail(name + ", window " + std::to_string(ws[i]) + ": " + b.error().message(), 1);
        out = std::move(b->futures);
        Kr = b->samples;
        if (measure_joints) joints = out.data();
      } else {
        auto p = predictor->predict(history, o);
        if (!p.ok())
          return fail(name + ", window " + std::to_string(ws[i]) + ": " + p.error().message(), 1);
        r = *p;
        out = r->marker_positions;
        // A joints model's output, or the fitted bodies' joints.
        joints = joints_model ? out.data()
                              : (r->joint_positions.empty() ? nullptr : r->joint_positions.data());
      }
      const float* pred = measure_joints ? joints : out.data();
      const float* gt = measured.data() + (static_cast<std::size_t>(ws[i]) * T + P) * Dm;
      auto m = engine::sampleSetMetrics(pred, gt, Kr, F, Dm);
      sum["diversity"] += m.diversity, sum["ade"] += m.ade, sum["fde"] += m.fde;
      std::vector<const float*> futures;
      for (int j : mm[i])
        futures.push_back(measured.data() + (static_cast<std::size_t>(ws[j]) * T + P) * Dm);
      double mmade = 0, mmfde = 0;
      engine::multimodalErrors(pred, Kr, F, Dm, futures, &mmade, &mmfde);
      sum["mmade"] += mmade, sum["mmfde"] += mmfde;
      sum["fse"] += engine::frequencySpectraEntropy(pred, Kr, gt, F, Dm);
      {
        // Against zero velocity (the last observed frame held), and the travel of the futures.
        const float* last_obs = gt - Dm;
        std::vector<float> held(static_cast<std::size_t>(F) * Dm);
        for (int t = 0; t < F; ++t) std::copy(last_obs, last_obs + Dm, held.begin() + t * Dm);
        auto z = engine::sampleSetMetrics(held.data(), gt, 1, F, Dm);
        sum["zero_velocity_ade"] += z.ade, sum["zero_velocity_fde"] += z.fde;
        const auto tr = engine::futureTravel(last_obs, gt, pred, Kr, F, Dm);
        travel.push_back({{"window", ws[i]},
                          {"clip", d->clips[d->window_clip[ws[i]]].path},
                          {"recorded", tr.recorded},
                          {"median", tr.median},
                          {"p25", tr.p25},
                          {"p75", tr.p75}});
      }
      const auto gt_frames = framesOf(v + (P - 1) * D, F + 1, M);  // last observed + future
      for (int k = 0; k < Kr; ++k) {
        auto frames = framesOf(out.data() + static_cast<std::size_t>(k) * F * D, F, M);
        if (deformation) {
          auto b = engine::bodyDeformation(frames, *groups);
          sum["def_head"] += b.head / Kr, sum["def_upper"] += b.upper_torso / Kr,
              sum["def_lower"] += b.lower_torso / Kr;
        }
        if (lhee >= 0 && rhee >= 0) {
          frames.insert(frames.begin(), gt_frames[0]);
          sum["skating"] += engine::footSkatingRatio(frames, lhee, rhee) / Kr;
        }
        if (joints) {
          has_bdf = true;
          sum["bdf"] += engine::boneDeformation(
                            framesOf(joints + static_cast<std::size_t>(k) * F * 66, F, 22)) /
                        Kr;
        }
      }
      if (deformation && !gt_markers) {
        auto g = engine::bodyDeformation(
            std::vector<std::vector<Eigen::Vector3d>>(gt_frames.begin() + 1, gt_frames.end()),
            *groups);
        sum["gt_def_head"] += g.head, sum["gt_def_upper"] += g.upper_torso,
            sum["gt_def_lower"] += g.lower_torso;
      }
      if (lhee >= 0 && rhee >= 0 && !gt_markers)
        sum["gt_skating"] += engine::footSkatingRatio(gt_frames, lhee, rhee);
      std::fprintf(stderr, "\r  %s: window %zu/%zu ", name.c_str(), i + 1, ws.size());
    }
    std::fprintf(stderr, "\n");
    const double n = static_cast<double>(ws.size());
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    Json row = {{"name", name},
                {"model", baseline ? Json(nullptr) : run["model"]},
                {"baseline", baseline ? run["baseline"] : Json(nullptr)},
                {"representation", info.representation},
                {"projection", o.projection},
                {"dlow", o.dlow},
                {"bands", o.bands},
                {"seconds_per_window", secs / n}};
    row["ade_vs_zero_velocity"] = sum["ade"] / std::max(1e-12, sum["zero_velocity_ade"]);
    row["fde_vs_zero_velocity"] = sum["fde"] / std::max(1e-12, sum["zero_velocity_fde"]);
    {
      // Travel over the future (3 s): all windows, and the moving ones (recorded >= 1 m).
      double rec = 0, med = 0, mrec = 0, mmed = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
      int moving = 0;
      for (const auto& t : travel) {
        const double a = t["recorded"], b = t["median"];
        rec += a, med += b, sx += a, sy += b, sxx += a * a, syy += b * b, sxy += a * b;
        if (a >= 1.0) ++moving, mrec += a, mmed += b;
      }
      const double cov = sxy / n - sx * sy / (n * n), va = sxx / n - sx * sx / (n * n),
                   vb = syy / n - sy * sy / (n * n);
      row["travel_recorded"] = rec / n;
      row["travel_median"] = med / n;
      row["travel_correlation"] = va > 0 && vb > 0 ? cov / std::sqrt(va * vb) : 0.0;
      row["moving_windows"] = moving;
      if (moving > 0) {
        row["moving_travel_recorded"] = mrec / moving;
        row["moving_travel_median"] = mmed / moving;
        row["moving_travel_ratio"] = mmed / mrec;
      }
      row["travel"] = travel;
    }
    for (const auto& [k, v] : sum) {
      if (k.rfind("gt_", 0) == 0) {
        gt_sum[k.substr(3)] = v;
      } else {
        row[k] = v / n;
      }
    }
    if (deformation) gt_markers = true;
    results["runs"].push_back(row);
    char line[512], def[96] = "-", skate[32] = "-", bdf[32] = "-";
    if (deformation)
      std::snprintf(def, sizeof def, "%.1f / %.1f / %.1f", 1e3 * sum["def_head"] / n,
                    1e3 * sum["def_upper"] / n, 1e3 * sum["def_lower"] / n);
    if (lhee >= 0 && rhee >= 0) std::snprintf(skate, sizeof skate, "%.3f", sum["skating"] / n);
    if (has_bdf) std::snprintf(bdf, sizeof bdf, "%.4f", sum["bdf"] / n);
    char travel_cell[96] = "-";
    if (row.contains("moving_travel_recorded"))
      std::snprintf(travel_cell, sizeof travel_cell, "%.2f / %.2f (%d)",
                    row["moving_travel_recorded"].get<double>(),
                    row["moving_travel_median"].get<double>(), row["moving_windows"].get<int>());
    std::snprintf(line, sizeof line,
                  "| %s | %.2f | %.3f | %.3f | %.3f | %.3f | %.2f | %s | %s | %s | %.3f / %.3f | "
                  "%s | %.2f |\n",
                  name.c_str(), sum["diversity"] / n, sum["ade"] / n, sum["fde"] / n,
                  sum["mmade"] / n, sum["mmfde"] / n, 1e3 * sum["fse"] / n, def, skate, bdf,
                  row["ade_vs_zero_velocity"].get<double>(),
                  row["fde_vs_zero_velocity"].get<double>(), travel_cell, secs / n);
    md += line;
  }
  {
    const double n = static_cast<double>(ws.size());
    Json g = {{"bdf", gt_sum["bdf"] / n}};
    char line[512], def[96] = "", skate[32] = "";
    if (gt_markers) {
      for (const char* k : {"def_head", "def_upper", "def_lower", "skating"}) g[k] = gt_sum[k] / n;
      std::snprintf(def, sizeof def, "%.1f / %.1f / %.1f", 1e3 * gt_sum["def_head"] / n,
                    1e3 * gt_sum["def_upper"] / n, 1e3 * gt_sum["def_lower"] / n);
      std::snprintf(skate, sizeof skate, "%.3f", gt_sum["skating"] / n);
    }
    results["ground_truth"] = g;
    std::snprintf(line, sizeof line, "| ground truth | | | | | | | %s | %s | %.4f | | | |\n", def,
                  skate, gt_sum["bdf"] / n);
    md += line;
  }
  md += "\n" +
        cfg.value("paper",
                  std::string("The paper (AMASS, SMPL-X CMU-41 markers, ACCAD, K = 50, no "
                              "projection): MOJO Div 28.89, ADE 1.993, FDE 3.141, MMADE 2.042, "
                              "MMFDE 3.202; MOJO-DCT Div 25.35, ADE 1.991, FDE 3.216. Ground-truth "
                              "deformation 2.2 / 36 / 10 mm; without projection 70-100 mm. Not "
                              "directly comparable (other data and body).")) +
        "\n";
  if (cfg.contains("claims")) {
    auto table = evaluateClaims(cfg["claims"], &results);
    if (!table.ok()) return fail(table.error().message(), 2);
    md += *table;
  }
  if (auto st = engine::writeFileAtomic(cl.get("out") + "/report.md", md); !st.ok())
    return fail(st.error().message(), 1);
  if (auto st = engine::writeFileAtomic(
          cl.get("out") + "/results.json",
          results.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
      !st.ok())
    return fail(st.error().message(), 1);
  std::printf("%s", md.c_str());
  std::printf("wrote %s/report.md and results.json\n", cl.get("out").c_str());
  return 0;
}

}  // namespace mojo::app
