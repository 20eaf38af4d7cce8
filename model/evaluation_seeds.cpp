// averageOverSeeds (model/evaluation.h): one run's results under several sampling seeds, as
// the means over the seeds.
#include <cmath>

#include "model/evaluation.h"

namespace mojo::model {
namespace {

double standardDeviation(const std::vector<double>& v) {
  double mean = 0, sq = 0;
  for (double x : v) mean += x / v.size();
  for (double x : v) sq += (x - mean) * (x - mean) / v.size();
  return std::sqrt(sq);
}

}  // namespace

EvalRunResult averageOverSeeds(const std::vector<EvalRunResult>& seeds) {
  EvalRunResult out = seeds.front();
  if (seeds.size() == 1) return out;
  const double n = static_cast<double>(seeds.size());
  out.metrics.clear(), out.categories.clear(), out.seconds_per_window = 0;
  for (auto& t : out.travel) t.median = t.p25 = t.p75 = 0;
  out.seed_ade.clear(), out.seed_fde.clear();
  for (const auto& r : seeds) {
    for (const auto& [k, v] : r.metrics) out.metrics[k] += v / n;
    for (const auto& [name, c] : r.categories) {
      EvalCategory& a = out.categories[name];
      a.windows = c.windows;
      a.ade += c.ade / n, a.fde += c.fde / n;
      a.travel_recorded += c.travel_recorded / n, a.travel_median += c.travel_median / n;
      a.travel_spread += c.travel_spread / n, a.travel_correlation += c.travel_correlation / n;
      a.cmd += c.cmd / n, a.motion += c.motion / n, a.motion_truth += c.motion_truth / n;
    }
    for (std::size_t i = 0; i < out.travel.size() && i < r.travel.size(); ++i) {
      out.travel[i].median += r.travel[i].median / n;
      out.travel[i].p25 += r.travel[i].p25 / n;
      out.travel[i].p75 += r.travel[i].p75 / n;
    }
    out.seconds_per_window += r.seconds_per_window / n;
    out.seed_ade.push_back(r.metrics.count("ade") ? r.metrics.at("ade") : 0.0);
    out.seed_fde.push_back(r.metrics.count("fde") ? r.metrics.at("fde") : 0.0);
  }
  out.metrics["ade_seed_sd"] = standardDeviation(out.seed_ade);
  out.metrics["fde_seed_sd"] = standardDeviation(out.seed_fde);
  return out;
}

}  // namespace mojo::model
