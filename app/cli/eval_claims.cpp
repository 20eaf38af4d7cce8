#include "app/cli/eval_claims.h"

#include <cmath>
#include <cstdio>

namespace mojo::app {

using engine::Error;
using Json = nlohmann::json;

engine::Status checkClaims(const Json& claims, const std::set<std::string>& run_names) {
  if (!claims.is_array()) return Error("claims: expected a list");
  static const std::set<std::string> kinds = {"greater",    "less",    "within",
                                              "within_abs", "at_most", "at_most_plus"};
  static const std::set<std::string> metrics = {"diversity",
                                                "ade",
                                                "fde",
                                                "mmade",
                                                "mmfde",
                                                "fse",
                                                "def_head",
                                                "def_upper",
                                                "def_lower",
                                                "skating",
                                                "bdf",
                                                "ade_vs_zero_velocity",
                                                "fde_vs_zero_velocity",
                                                "travel_median",
                                                "travel_correlation",
                                                "travel_spread",
                                                "travel_spread_correlation",
                                                "moving_travel_median",
                                                "moving_travel_ratio",
                                                "cmd",
                                                "apd_truth",
                                                "apde",
                                                "self_penetration",
                                                "ground_penetration",
                                                "ground_depth"};
  for (const auto& c : claims) {
    if (!c.is_object()) return Error("claims: every claim must be an object");
    const std::string text = c.value("claim", std::string("?"));
    if (!kinds.count(c.value("kind", std::string())))
      return Error("claim \"" + text +
                   "\": kind must be greater, less, within, within_abs, at_most or at_most_plus");
    if (!metrics.count(c.value("metric", std::string())))
      return Error("claim \"" + text + "\": no " + c.value("metric", std::string()) +
                   " metric (diversity, ade, fde, mmade, mmfde, fse, def_head, def_upper, "
                   "def_lower, skating, bdf, ade_vs_zero_velocity, fde_vs_zero_velocity, "
                   "travel_median, travel_correlation, travel_spread, "
                   "travel_spread_correlation, moving_travel_median, "
                   "moving_travel_ratio, cmd, apd_truth, apde, self_penetration, "
                   "ground_penetration, ground_depth)");
    for (const char* side : {"a", "b"}) {
      const std::string r = c.value(side, std::string());
      if (r != "ground truth" && !run_names.count(r))
        return Error("claim \"" + text + "\": " + side + " = \"" + r +
                     "\" is neither a run's name nor \"ground truth\"");
    }
    if (c.value("tolerance", 0.1) < 0 || c.value("factor", 1.0) < 0)
      return Error("claim \"" + text + "\": tolerance and factor must be >= 0");
  }
  return engine::Status::Ok();
}

engine::Expected<std::string> evaluateClaims(const Json& claims, Json* results) {
  std::set<std::string> names;
  for (const auto& r : (*results)["runs"]) names.insert(r["name"].get<std::string>());
  MOJO_RETURN_IF_ERROR(checkClaims(claims, names));
  auto value = [&](const std::string& run, const std::string& metric, double* out) {
    if (run == "ground truth") {
      if (!results->contains("ground_truth") || !(*results)["ground_truth"].contains(metric))
        return false;
      *out = (*results)["ground_truth"][metric].get<double>();
      return true;
    }
    for (const auto& r : (*results)["runs"])
      if (r["name"] == run && r.contains(metric)) return *out = r[metric].get<double>(), true;
    return false;
  };
  std::string md =
      "\n## The paper's claims on our data\n\n| claim | ours | holds |\n|---|---|---|\n";
  (*results)["claims"] = Json::array();
  for (const auto& c : claims) {
    const std::string text = c.value("claim", std::string("?")),
                      kind = c.value("kind", std::string());
    const std::string metric = c.value("metric", std::string()), a = c.value("a", std::string()),
                      b = c.value("b", std::string());
    double va = 0, vb = 0;
    if (!value(a, metric, &va) || !value(b, metric, &vb))
      return Error("claim \"" + text + "\": no " + metric + " for run \"" + a + "\" or \"" + b +
                   "\"");
    const double tol = c.value("tolerance", 0.1), factor = c.value("factor", 1.0);
    bool holds = false;
    std::string rel;
    if (kind == "greater") {
      holds = va > vb, rel = ">";
    } else if (kind == "less") {
      holds = va < vb, rel = "<";
    } else if (kind == "within") {
      holds = std::fabs(va - vb) <= tol * std::fabs(vb);
      rel = "within " + std::to_string(int(std::lround(100 * tol))) + " % of";
    } else if (kind == "at_most") {
      holds = va <= factor * vb, rel = "<= " + std::to_string(factor).substr(0, 4) + " x";
    } else if (kind == "at_most_plus") {
      holds = va <= vb + tol, rel = "<= " + std::to_string(tol).substr(0, 6) + " +";
    } else {  // within_abs
      holds = std::fabs(va - vb) <= tol, rel = "within " + std::to_string(tol).substr(0, 6) + " of";
    }
    char line[768];
    std::snprintf(line, sizeof line, "| %s | %s %s: %.4g %s %s %.4g | %s |\n", text.c_str(),
                  metric.c_str(), a.c_str(), va, rel.c_str(), b.c_str(), vb,
                  holds ? "yes" : "**no**");
    md += line;
    (*results)["claims"].push_back({{"claim", text},
                                    {"metric", metric},
                                    {"a", a},
                                    {"b", b},
                                    {"value_a", va},
                                    {"value_b", vb},
                                    {"kind", kind},
                                    {"holds", holds}});
  }
  return md;
}

}  // namespace mojo::app
