#include "model/cvae_options.h"

#include <nlohmann/json.hpp>

#include "engine/util/json_reader.h"

namespace mojo::model {

using engine::Error;

engine::Expected<CvaeOptions> CvaeOptions::preset(const std::string& name, int input_dims) {
  CvaeOptions o;
  o.variant = name;
  o.input_dims = input_dims;
  if (name == "mojo") {
    // defaults
  } else if (name == "mojo_dct") {
    o.dct = false;
  } else if (name == "vae_dct") {
    o.residual = false;
    o.velocity_weight = 0;
    o.first_frame_weight = 1.0;
  } else if (name == "vanilla") {
    o.latent_mode = "global";
    o.latent_dims = 128;
    o.dct = false;
    o.velocity_weight = 0;
    o.robust_kld = false;
    o.kld_weight = 0.1;
  } else if (name == "dlow") {
    o.latent_mode = "global";
    o.latent_dims = 128;
    o.hidden = 128;
    o.dct = false;
    o.residual = false;
    o.reconstruction = "sse_batch";
    o.velocity_weight = 0;
    o.first_frame_weight = 1000.0;
    o.robust_kld = false;
    o.kld_weight = 0.1;
  } else {
    return Error("unknown CVAE variant '" + name +
                 "' (expected mojo, mojo_dct, vae_dct, vanilla, dlow)");
  }
  if (auto st = o.validate(); !st.ok()) return st.error();
  return o;
}

const engine::OptionTable<CvaeOptions>& cvaeOptionTable() {
  static const engine::OptionTable<CvaeOptions> table = [] {
    using O = CvaeOptions;
    engine::OptionTable<O> t("cvae");
    t.text("variant", &O::variant, "NAME", "the preset the options start from (recorded)");
    t.integer("input_dims", &O::input_dims, 1, 100000, "D", "values per frame");
    t.integer("past_frames", &O::past_frames, 1, 1000, "N", "observed frames");
    t.integer("future_frames", &O::future_frames, 2, 1000, "N", "predicted frames");
    t.integer("hidden", &O::hidden, 1, 4096, "H", "GRU width");
    t.integers("encoder_mlp", &O::encoder_mlp, 1, 8192, "W,W", "encoder MLP widths").items(1, 8);
    t.integers("decoder_mlp", &O::decoder_mlp, 1, 8192, "W,W", "decoder MLP widths").items(1, 8);
    t.choice("latent_mode", &O::latent_mode, {"sequence", "global"}, "MODE",
             "one latent per future frame (MOJO) or one for the future (DLow)");
    t.integer("latent_dims", &O::latent_dims, 1, 1024, "N", "per band, or in total (global)");
    t.boolean("dct", &O::dct, "sequence latents in DCT bands (MOJO)");
    t.boolean("residual", &O::residual, "y_i = y_prev + delta");
    t.boolean("carry_velocity", &O::carry_velocity,
              "residual decoder adds the centroid's last horizontal step to every point");
    t.choice("carry_mode", &O::carry_mode, {"running", "history"}, "MODE",
             "carry_velocity's step: the decoder's own last one, or the history's last one");
    t.choice("reconstruction", &O::reconstruction, {"l1_mean", "sse_batch"}, "LOSS",
             "mean |Y - Y_rec|, or the squared error summed over the batch");
    t.number("velocity_weight", &O::velocity_weight, 0, 1e6, "W", "weight of the velocity loss");
    t.number("first_frame_weight", &O::first_frame_weight, 0, 1e6, "W", "weight of |x_M - y_0|^2");
    t.number("kld_weight", &O::kld_weight, 0, 1e6, "W", "weight of the KLD");
    t.boolean("robust_kld", &O::robust_kld, "robust KLD: sqrt(1 + s^2) - 1");
    return t;
  }();
  return table;
}

engine::Status CvaeOptions::validate() const {
  MOJO_RETURN_IF_ERROR(cvaeOptionTable().checkRanges(*this));
  if (dct && latent_mode != "sequence") return Error("cvae: dct needs latent_mode 'sequence'");
  if (carry_velocity && !residual) return Error("cvae: carry_velocity needs residual");
  if (carry_velocity && input_dims % 3 != 0)
    return Error("cvae: carry_velocity needs input_dims = 3 x points, got " +
                 std::to_string(input_dims));
  return engine::Status::Ok();
}

std::string CvaeOptions::toJson() const {
  nlohmann::json j = nlohmann::json::object();
  cvaeOptionTable().writeJson(*this, &j);
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

engine::Expected<CvaeOptions> CvaeOptions::fromJson(const std::string& text) {
  auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return Error("cvae options: not a JSON object");
  CvaeOptions o;
  // Every field typed and bounded (engine/util/json_reader.h): sizes that fit in memory. A
  // variant starts from its preset (of the given input_dims); the other fields override it.
  engine::JsonReader r(j, "cvae options");
  if (r.has("variant")) {
    CvaeOptions given;
    cvaeOptionTable().read(r, &given);
    MOJO_RETURN_IF_ERROR(r.status());
    if (!given.variant.empty()) {
      auto p = preset(given.variant, given.input_dims);
      if (!p.ok()) return p.error();
      o = *p;
    }
  }
  cvaeOptionTable().read(r, &o);
  MOJO_RETURN_IF_ERROR(r.finish());
  if (auto st = o.validate(); !st.ok()) return st.error();
  return o;
}

}  // namespace mojo::model
