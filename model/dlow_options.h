// Options of the DLow Q network and its losses (docs/method.md section 5). Torch-free; the
// table, validate and JSON in dlow_options.cpp.
#pragma once

#include <string>
#include <vector>

#include "engine/io/error.h"
#include "engine/util/option_table.h"
#include "model/cvae_options.h"

namespace mojo::model {

struct DlowOptions {
  int bands = 9;     // L: the lowest bands driven by Q (1 for a global latent)
  int samples = 50;  // K
  int hidden = 256;
  std::vector<int> mlp = {1024, 512};
  double kl_weight = 1.0, diversity_weight = 25.0, reconstruction_weight = 2.0;
  double diversity_scale = 100.0;  // exp(-|Y_i - Y_j|^2 / scale)
  // Neighbour futures [ours, not the paper's; 0 = off]: the futures of up to `neighbours` other
  // training windows of the same epoch whose last observed frame lies within `neighbour_radius`
  // of the window's (whole-frame norm in the canonical frame, m: MMADE's test) are matched to
  // their best sample too, at `neighbour_weight` times the reconstruction's weight, so that more
  // of the K samples are futures that similar histories had.
  int neighbours = 0;
  double neighbour_radius = 0.5, neighbour_weight = 1.0;
  engine::Status validate(const CvaeOptions& cvae) const;
  std::string toJson() const;
  static engine::Expected<DlowOptions> fromJson(const std::string& json);
};

// Every field declared once (engine/util/option_table.h): JSON, ranges (validate adds the bands
// the CVAE has).
const engine::OptionTable<DlowOptions>& dlowOptionTable();

}  // namespace mojo::model
