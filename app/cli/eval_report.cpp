#include "app/cli/eval_report.h"

#include <cstdio>

#include "engine/metrics/motion_category.h"

namespace mojo::app {
namespace {

using Json = nlohmann::json;

double metric(const model::EvalRunResult& r, const std::string& key) {
  const auto it = r.metrics.find(key);
  return it == r.metrics.end() ? 0.0 : it->second;
}

std::string format(const char* fmt, double a, double b = 0, double c = 0) {
  char s[128];
  std::snprintf(s, sizeof s, fmt, a, b, c);
  return s;
}

std::string header(const EvalConfig& c, std::size_t windows) {
  const auto& o = c.options;
  return "# " + c.title + "\n\nDataset " + o.dataset + ", split " + o.split + ", " +
         std::to_string(windows) + " windows, K = " + std::to_string(o.samples) +
         (o.seeds > 1
              ? ", seeds " + std::to_string(o.seed) + "-" + std::to_string(o.seed + o.seeds - 1) +
                    " (a model run's numbers are the means over the seeds; the last "
                    "table lists each seed's ADE and FDE)"
              : ", seed " + std::to_string(o.seed)) +
         ". Metres unless marked; deformation in mm. " +
         (o.measure_joints ? "Diversity to FSE are measured on the 22 joints (of the fitted "
                             "bodies for marker models; BDF likewise).\n\n"
                           : "Diversity to FSE are measured on the markers.\n\n") +
         "| run | Diversity | ADE | FDE | MMADE | MMFDE | FSE (1e-3) | deformation head "
         "/ upper / lower | foot skating | BDF | ADE / FDE vs zero velocity | travel recorded / "
         "median sample (moving windows) | seconds per window |\n"
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
}

std::string metricsRow(const model::EvalRunResult& r) {
  auto m = [&](const char* k) { return metric(r, k); };
  const std::string def = r.has_deformation ? format("%.1f / %.1f / %.1f", 1e3 * m("def_head"),
                                                     1e3 * m("def_upper"), 1e3 * m("def_lower"))
                                            : "-";
  const std::string skate = r.has_skating ? format("%.3f", m("skating")) : "-";
  const std::string bdf = r.has_bdf ? format("%.4f", m("bdf")) : "-";
  std::string travel = "-";
  if (r.metrics.count("moving_travel_recorded"))
    travel = format("%.2f / %.2f (%.0f)", m("moving_travel_recorded"), m("moving_travel_median"),
                    m("moving_windows"));
  char line[768];
  std::snprintf(line, sizeof line,
                "| %s | %.2f | %.3f | %.3f | %.3f | %.3f | %.2f | %s | %s | %s | %.3f / %.3f | "
                "%s | %.2f |\n",
                r.run.name.c_str(), m("diversity"), m("ade"), m("fde"), m("mmade"), m("mmfde"),
                1e3 * m("fse"), def.c_str(), skate.c_str(), bdf.c_str(), m("ade_vs_zero_velocity"),
                m("fde_vs_zero_velocity"), travel.c_str(), r.seconds_per_window);
  return line;
}

std::string groundTruthRow(const model::EvalGroundTruth& g) {
  auto m = [&](const char* k) { return g.metrics.count(k) ? g.metrics.at(k) : 0.0; };
  std::string def, skate;
  if (g.has_markers) {
    def = format("%.1f / %.1f / %.1f", 1e3 * m("def_head"), 1e3 * m("def_upper"),
                 1e3 * m("def_lower"));
    skate = format("%.3f", m("skating"));
  }
  return "| ground truth | | | | | | | " + def + " | " + skate + " | " + format("%.4f", m("bdf")) +
         " | | | |\n";
}

std::string penetrationCells(const std::map<std::string, double>& m) {
  if (!m.count("self_penetration")) return "- | -";
  return format("%.1f %%", 100 * m.at("self_penetration")) + " | " +
         format("%.1f %% (%.1f mm)", 100 * m.at("ground_penetration"), 1e3 * m.at("ground_depth"));
}

std::string realismTable(const std::vector<model::EvalRunResult>& runs,
                         const model::EvalGroundTruth& g) {
  std::string md =
      "\n## Realism\n\nCMD: BeLFusion's cumulative motion distribution distance per motion "
      "category, weighted by the categories' windows (m per frame; 0 = moves as much as the "
      "recordings, frame by frame). APD of the samples against the ground truth's multimodal "
      "APD (the futures of windows that start alike; windows with two or more) and their mean "
      "absolute difference APDE. Penetration of the fitted bodies (runs with bodies) on every "
      "third future frame: share of frames with a hand or forearm vertex over 1 cm inside the "
      "torso, and share over 2 cm below the floor (mean depth below the floor).\n\n"
      "| run | CMD | APD / truth's multimodal APD (APDE, windows) | self-penetration | ground "
      "penetration (depth) |\n|---|---|---|---|---|\n";
  for (const auto& r : runs)
    md += "| " + r.run.name + " | " + format("%.4f", metric(r, "cmd")) + " | " +
          format("%.2f / %.2f (%.2f, ", metric(r, "diversity"), metric(r, "apd_truth"),
                 metric(r, "apde")) +
          format("%.0f)", metric(r, "apd_windows")) + " | " + penetrationCells(r.metrics) + " |\n";
  md += "| ground truth | | | " + penetrationCells(g.metrics) + " |\n";
  return md;
}

std::string categoryTable(const std::vector<model::EvalRunResult>& runs) {
  std::string md =
      "\n## Per motion category\n\nCategories from the clips' names "
      "(engine/metrics/motion_category.h). Travel: horizontal distance covered in 3 s (m), the "
      "recording's and the samples' median; spread: the samples' interquartile range of travel "
      "(m), a mean over windows; corr: correlation over the category's windows between the "
      "recording's travel and the samples' median (does the travel follow the motion being "
      "continued? - with fewer than 3 windows); motion: mean displacement per frame of samples / "
      "recording (mm per "
      "frame).\n\n"
      "| run | category | windows | ADE | FDE | travel recorded / median | spread | corr | motion "
      "samples / recording | CMD |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : runs)
    for (const auto& name : engine::motionCategories()) {
      const auto it = r.categories.find(name);
      if (it == r.categories.end()) continue;
      const auto& c = it->second;
      md += "| " + r.run.name + " | " + name + " | " + std::to_string(c.windows) + " | " +
            format("%.3f | %.3f | ", c.ade, c.fde) +
            format("%.2f / %.2f | ", c.travel_recorded, c.travel_median) +
            format("%.2f | ", c.travel_spread) +
            (c.windows >= 3 ? format("%.2f | ", c.travel_correlation) : std::string("- | ")) +
            format("%.1f / %.1f | %.4f |\n", 1e3 * c.motion, 1e3 * c.motion_truth, c.cmd);
    }
  return md;
}

// Each seed's ADE and FDE of the runs evaluated with several, and their standard deviations.
std::string seedTable(const std::vector<model::EvalRunResult>& runs) {
  std::string md;
  for (const auto& r : runs) {
    if (r.seed_ade.size() < 2) continue;
    if (md.empty())
      md = "\n## Sampling seeds\n\nADE and FDE of every seed, and their standard deviation over "
           "the seeds (ddof 0): differences between runs smaller than a few of these are "
           "sampling noise.\n\n| run | ADE per seed | sd | FDE per seed | sd |\n"
           "|---|---|---|---|---|\n";
    std::string ade, fde;
    for (std::size_t i = 0; i < r.seed_ade.size(); ++i) {
      ade += (i ? " / " : "") + format("%.3f", r.seed_ade[i]);
      fde += (i ? " / " : "") + format("%.3f", r.seed_fde[i]);
    }
    md += "| " + r.run.name + " | " + ade + " | " + format("%.3f", metric(r, "ade_seed_sd")) +
          " | " + fde + " | " + format("%.3f", metric(r, "fde_seed_sd")) + " |\n";
  }
  return md;
}

}  // namespace

Json evalRunJson(const model::EvalRunResult& r) {
  Json row = {{"name", r.run.name},
              {"model", r.run.isBaseline() ? Json(nullptr) : Json(r.run.model)},
              {"baseline", r.run.isBaseline() ? Json(r.run.baseline) : Json(nullptr)},
              {"representation", r.info.representation},
              {"projection", r.projection},
              {"contacts", r.contacts},
              {"normalize_size", r.normalize_size},
              {"dlow", r.dlow},
              {"bands", r.bands},
              {"seconds_per_window", r.seconds_per_window}};
  for (const auto& [k, v] : r.metrics) {
    if (k == "moving_windows" || k == "apd_windows") {
      row[k] = static_cast<int>(v);
    } else {
      row[k] = v;
    }
  }
  Json travel = Json::array();
  for (const auto& t : r.travel)
    travel.push_back({{"window", t.window},
                      {"clip", t.clip},
                      {"category", t.category},
                      {"recorded", t.recorded},
                      {"median", t.median},
                      {"p25", t.p25},
                      {"p75", t.p75}});
  row["travel"] = travel;
  Json categories = Json::object();
  for (const auto& [name, c] : r.categories)
    categories[name] = {{"windows", c.windows},
                        {"ade", c.ade},
                        {"fde", c.fde},
                        {"travel_recorded", c.travel_recorded},
                        {"travel_median", c.travel_median},
                        {"travel_spread", c.travel_spread},
                        {"travel_correlation", c.travel_correlation},
                        {"motion", c.motion},
                        {"motion_truth", c.motion_truth},
                        {"cmd", c.cmd}};
  row["categories"] = categories;
  if (!r.seed_ade.empty()) row["seed_ade"] = r.seed_ade, row["seed_fde"] = r.seed_fde;
  return row;
}

Json evalGroundTruthJson(const model::EvalGroundTruth& g) {
  Json out = Json::object();
  for (const auto& [k, v] : g.metrics) {
    const bool marker_key = k.rfind("def_", 0) == 0 || k == "skating";
    if (!marker_key || g.has_markers) out[k] = v;
  }
  return out;
}

std::string evalReportMarkdown(const EvalConfig& config, std::size_t windows,
                               const std::vector<model::EvalRunResult>& runs,
                               const model::EvalGroundTruth& truth) {
  std::string md = header(config, windows);
  for (const auto& r : runs) md += metricsRow(r);
  md += groundTruthRow(truth);
  md += "\n" +
        (config.paper.empty()
             ? std::string("The paper (AMASS, SMPL-X CMU-41 markers, ACCAD, K = 50, no "
                           "projection): MOJO Div 28.89, ADE 1.993, FDE 3.141, MMADE 2.042, "
                           "MMFDE 3.202; MOJO-DCT Div 25.35, ADE 1.991, FDE 3.216. Ground-truth "
                           "deformation 2.2 / 36 / 10 mm; without projection 70-100 mm. Not "
                           "directly comparable (other data and body).")
             : config.paper) +
        "\n";
  md += realismTable(runs, truth);
  md += categoryTable(runs);
  md += seedTable(runs);
  return md;
}

}  // namespace mojo::app
