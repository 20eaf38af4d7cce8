#include "engine/body/makehuman_phenotype.h"

#include <algorithm>
#include <cmath>

namespace mojo::engine {
namespace {

bool unit(double v) { return std::isfinite(v) && v >= 0 && v <= 1; }

// min / average / max factors of muscle and weight: max = max(0, 2v - 1), min = max(0, 1 - 2v).
void threeLevels(double v, const std::string& suffix, std::map<std::string, double>* f) {
  double mx = std::max(0.0, 2 * v - 1), mn = std::max(0.0, 1 - 2 * v);
  (*f)["max" + suffix] = mx;
  (*f)["min" + suffix] = mn;
  (*f)["average" + suffix] = 1 - mx - mn;
}

// Breast size and firmness: average = 1 - max if max > min, else 1 - min.
void breastLevels(double v, const std::string& suffix, std::map<std::string, double>* f) {
  double mx = std::max(0.0, 2 * v - 1), mn = std::max(0.0, 1 - 2 * v);
  (*f)["max" + suffix] = mx;
  (*f)["min" + suffix] = mn;
  (*f)["average" + suffix] = mx > mn ? 1 - mx : 1 - mn;
}

}  // namespace

Status MakeHumanPhenotype::validate() const {
  for (double v : {gender, age, muscle, weight, height, proportions, cupsize, firmness, african,
                   asian, caucasian}) {
    if (!unit(v)) return Error("phenotype: every macro variable must be in [0, 1]");
  }
  if (!(african + asian + caucasian > 0)) return Error("phenotype: the race weights sum to 0");
  return Status::Ok();
}

double makeHumanAgeYears(double age) { return age < 0.5 ? 1 + 48 * age : 25 + 130 * (age - 0.5); }
double makeHumanAgeVariable(double years) {
  return years < 25 ? (years - 1) / 48 : 0.5 + (years - 25) / 130;
}

std::map<std::string, double> makeHumanFactors(const MakeHumanPhenotype& p) {
  std::map<std::string, double> f;
  f["universal"] = 1;
  f["female"] = 1 - p.gender;
  f["male"] = p.gender;
  const double a = p.age;
  if (a < 0.5) {
    f["old"] = 0;
    f["baby"] = std::max(0.0, 1 - 5.333 * a);
    f["young"] = std::max(0.0, 3.2 * (a - 0.1875));
    f["child"] = std::max(0.0, std::min(1.0, 5.333 * a) - f["young"]);
  } else {
    f["baby"] = f["child"] = 0;
    f["old"] = 2 * a - 1;
    f["young"] = 1 - f["old"];
  }
  threeLevels(p.muscle, "muscle", &f);
  threeLevels(p.weight, "weight", &f);
  f["maxheight"] = std::max(0.0, 2 * p.height - 1);
  f["minheight"] = std::max(0.0, 1 - 2 * p.height);
  f["idealproportions"] = std::max(0.0, 2 * p.proportions - 1);
  f["uncommonproportions"] = std::max(0.0, 1 - 2 * p.proportions);
  breastLevels(p.cupsize, "cup", &f);
  breastLevels(p.firmness, "firmness", &f);
  const double races = p.african + p.asian + p.caucasian;
  f["african"] = p.african / races;
  f["asian"] = p.asian / races;
  f["caucasian"] = p.caucasian / races;
  return f;
}

Expected<double> makeHumanTargetWeight(const std::string& target_name,
                                       const std::map<std::string, double>& factors) {
  std::string stem = target_name.substr(target_name.find_last_of('/') + 1);
  for (const char* ext : {".gz", ".target"}) {
    const std::size_t n = std::string(ext).size();
    if (stem.size() > n && stem.compare(stem.size() - n, n, ext) == 0) stem.resize(stem.size() - n);
  }
  double w = 1;
  std::size_t start = 0;
  while (start <= stem.size()) {
    std::size_t dash = stem.find('-', start);
    std::string token =
        stem.substr(start, dash == std::string::npos ? std::string::npos : dash - start);
    auto it = factors.find(token);
    if (it == factors.end())
      return Error(target_name + ": '" + token +
                   "' is not a macro factor (expected names such as "
                   "female, young, maxmuscle, averageweight, minheight, idealproportions, maxcup, "
                   "african)");
    w *= it->second;
    if (dash == std::string::npos) break;
    start = dash + 1;
  }
  return w;
}

Status AdultPopulation::validate() const {
  if (!(min_age_years >= 1 && max_age_years <= 90 && min_age_years <= max_age_years))
    return Error("adult population: ages must satisfy 1 <= min <= max <= 90 years");
  const std::pair<double, double> ranges[] = {{0, max_female},
                                              {min_male, 1},
                                              {min_muscle, max_muscle},
                                              {min_weight, max_weight},
                                              {min_proportions, max_proportions},
                                              {min_cupsize, max_cupsize},
                                              {min_firmness, max_firmness}};
  if (!unit(height_mean) || !(height_sd_below >= 0 && height_sd_below <= 1) ||
      !(height_sd_above >= 0 && height_sd_above <= 1))
    return Error("adult population: height_mean must be in [0, 1] and its SDs in [0, 1]");
  for (const auto& [lo, hi] : ranges) {
    if (!unit(lo) || !unit(hi) || lo > hi)
      return Error("adult population: every range must satisfy 0 <= min <= max <= 1");
  }
  return Status::Ok();
}

MakeHumanPhenotype sampleAdult(const AdultPopulation& pop, std::mt19937_64* rng) {
  auto uniform = [&](double lo, double hi) {
    return lo + (hi - lo) * std::uniform_real_distribution<double>(0, 1)(*rng);
  };
  MakeHumanPhenotype p;
  p.gender = uniform(0, 1) < 0.5 ? uniform(0, pop.max_female) : uniform(pop.min_male, 1);
  p.age = makeHumanAgeVariable(uniform(pop.min_age_years, pop.max_age_years));
  p.muscle = uniform(pop.min_muscle, pop.max_muscle);
  p.weight = uniform(pop.min_weight, pop.max_weight);
  const double z = std::normal_distribution<double>(0, 1)(*rng);
  p.height = std::clamp(pop.height_mean + z * (z < 0 ? pop.height_sd_below : pop.height_sd_above),
                        0.0, 1.0);
  p.proportions = uniform(pop.min_proportions, pop.max_proportions);
  p.cupsize = uniform(pop.min_cupsize, pop.max_cupsize);
  p.firmness = uniform(pop.min_firmness, pop.max_firmness);
  std::exponential_distribution<double> e(1.0);  // Dirichlet(1, 1, 1) from three exponentials
  double r[3] = {e(*rng), e(*rng), e(*rng)};
  const double s = r[0] + r[1] + r[2];
  p.african = r[0] / s, p.asian = r[1] / s, p.caucasian = r[2] / s;
  return p;
}

}  // namespace mojo::engine
