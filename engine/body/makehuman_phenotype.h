// MakeHuman's macro variables (a phenotype) and the weights they give each macro target, with the
// rules of MakeHuman 1.x (apps/human.py; ../shared/data/body/makehuman_cc0/SOURCE.md section
// 6.2). A target's weight is the product of the factors its file name lists, e.g.
// "height/male-young-averagemuscle-maxweight-maxheight" gets male * young * averagemuscle *
// maxweight * maxheight.
#pragma once

#include <map>
#include <random>
#include <string>
#include <vector>

#include "engine/io/error.h"

namespace mojo::engine {

// Every variable in [0, 1]; 0.5 and races 1/3 is MakeHuman's default human.
struct MakeHumanPhenotype {
  double gender = 0.5;  // 0 female, 1 male
  double age = 0.5;     // 0 = 1 year, 0.1875 = 10, 0.5 = 25, 1 = 90 years
  double muscle = 0.5, weight = 0.5, height = 0.5, proportions = 0.5;
  double cupsize = 0.5, firmness = 0.5;
  double african = 1.0 / 3, asian = 1.0 / 3, caucasian = 1.0 / 3;  // normalised to sum 1
  Status validate() const;
};

// Age in years <-> MakeHuman's age variable.
double makeHumanAgeYears(double age);
double makeHumanAgeVariable(double years);

// Factor values by name ("female", "young", "maxweight", "african", "universal" = 1, ...).
std::map<std::string, double> makeHumanFactors(const MakeHumanPhenotype& p);

// The weight of a target from its name (folder and extension are ignored). Errors name the token
// that is not a factor.
Expected<double> makeHumanTargetWeight(const std::string& target_name,
                                       const std::map<std::string, double>& factors);

// How to sample adults for the shape space. Gender is bimodal (half the samples female in
// [0, max_female], half male in [min_male, 1]); height is a split normal about height_mean,
// because MakeHuman's stature grows 0.73 m per unit of height below 0.5 and 1.45 m above
// (measured on the young male and female), so the two scales give the same stature spread
// (7 cm SD, adult statures' spread within a sex; the mean adds about 3 cm); every other variable is
// uniform in its range; races come from a flat Dirichlet. Ages from 25 (MakeHuman's "young"
// peak; younger ages mix in the child targets' proportions) to 70.
struct AdultPopulation {
  double min_age_years = 25, max_age_years = 70;
  double max_female = 0.2, min_male = 0.8;
  double height_mean = 0.535, height_sd_below = 0.096, height_sd_above = 0.048;
  double min_muscle = 0, max_muscle = 1;
  double min_weight = 0.1, max_weight = 0.9;  // the extremes are beyond typical adults
  double min_proportions = 0.25, max_proportions = 1;
  double min_cupsize = 0.2, max_cupsize = 0.8;
  double min_firmness = 0.2, max_firmness = 0.8;
  Status validate() const;
};
MakeHumanPhenotype sampleAdult(const AdultPopulation& population, std::mt19937_64* rng);

}  // namespace mojo::engine
