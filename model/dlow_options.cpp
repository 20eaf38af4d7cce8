#include "model/dlow_options.h"

#include <nlohmann/json.hpp>

namespace mojo::model {

using engine::Error;

const engine::OptionTable<DlowOptions>& dlowOptionTable() {
  static const engine::OptionTable<DlowOptions> table = [] {
    using D = DlowOptions;
    engine::OptionTable<D> t("dlow");
    t.integer("bands", &D::bands, 1, 1000, "L", "the lowest latent bands driven by Q");
    t.integer("samples", &D::samples, 2, 1000, "K", "the futures Q maps one noise to");
    t.integer("hidden", &D::hidden, 1, 4096, "H", "Q's GRU width");
    t.integers("mlp", &D::mlp, 1, 8192, "W,W", "Q's MLP widths").items(1, 8);
    t.number("kl_weight", &D::kl_weight, 0, 1e6, "W", "weight of the KL term");
    t.number("diversity_weight", &D::diversity_weight, 0, 1e6, "W", "weight of the diversity");
    t.number("reconstruction_weight", &D::reconstruction_weight, 0, 1e6, "W",
             "weight of the best sample's reconstruction");
    t.number("diversity_scale", &D::diversity_scale, 1e-9, 1e9, "S",
             "the diversity's scale: exp(-|Y_i - Y_j|^2 / scale)");
    t.integer("neighbours", &D::neighbours, 0, 256, "M",
              "other windows' futures matched to their best sample too (0: the paper's loss)");
    t.number("neighbour_radius", &D::neighbour_radius, 1e-9, 1e9, "R",
             "a neighbour's last observed frame within R (m, whole-frame norm)");
    t.number("neighbour_weight", &D::neighbour_weight, 0, 1e6, "W",
             "the neighbours' term as a multiple of the reconstruction's weight");
    return t;
  }();
  return table;
}

engine::Status DlowOptions::validate(const CvaeOptions& cvae) const {
  MOJO_RETURN_IF_ERROR(dlowOptionTable().checkRanges(*this));
  const int steps = cvae.latentSteps();
  if (bands > steps)
    return Error("dlow: bands must be 1 to " + std::to_string(steps) + " for this CVAE");
  return engine::Status::Ok();
}

std::string DlowOptions::toJson() const {
  nlohmann::json j = nlohmann::json::object();
  dlowOptionTable().writeJson(*this, &j);
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

engine::Expected<DlowOptions> DlowOptions::fromJson(const std::string& text) {
  auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return Error("dlow options: not a JSON object");
  DlowOptions o;
  MOJO_RETURN_IF_ERROR(dlowOptionTable().readJson(j, "dlow options", &o));
  return o;
}

}  // namespace mojo::model
