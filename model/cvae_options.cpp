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

engine::Status CvaeOptions::validate() const {
  auto in = [](int v, int lo, int hi) { return v >= lo && v <= hi; };
  if (!in(input_dims, 1, 100000)) return Error("cvae: input_dims must be 1 to 100000");
  if (!in(past_frames, 1, 10000) || !in(future_frames, 2, 10000))
    return Error("cvae: past_frames >= 1 and future_frames >= 2 expected");
  if (!in(hidden, 1, 100000) || !in(latent_dims, 1, 100000))
    return Error("cvae: hidden and latent_dims must be positive");
  for (int w : encoder_mlp) {
    if (!in(w, 1, 100000)) return Error("cvae: encoder_mlp widths must be positive");
  }
  for (int w : decoder_mlp) {
    if (!in(w, 1, 100000)) return Error("cvae: decoder_mlp widths must be positive");
  }
  if (encoder_mlp.empty() || decoder_mlp.empty())
    return Error("cvae: MLPs need at least one layer");
  if (latent_mode != "sequence" && latent_mode != "global")
    return Error("cvae: latent_mode must be 'sequence' or 'global', not '" + latent_mode + "'");
  if (dct && latent_mode != "sequence") return Error("cvae: dct needs latent_mode 'sequence'");
  if (reconstruction != "l1_mean" && reconstruction != "sse_batch")
    return Error("cvae: reconstruction must be 'l1_mean' or 'sse_batch'");
  if (!(velocity_weight >= 0) || !(first_frame_weight >= 0) || !(kld_weight >= 0))
    return Error("cvae: loss weights must be >= 0");
  return engine::Status::Ok();
}

std::string CvaeOptions::toJson() const {
  nlohmann::json j = {{"variant", variant},
                      {"input_dims", input_dims},
                      {"past_frames", past_frames},
                      {"future_frames", future_frames},
                      {"hidden", hidden},
                      {"encoder_mlp", encoder_mlp},
                      {"decoder_mlp", decoder_mlp},
                      {"latent_mode", latent_mode},
                      {"latent_dims", latent_dims},
                      {"dct", dct},
                      {"residual", residual},
                      {"reconstruction", reconstruction},
                      {"velocity_weight", velocity_weight},
                      {"first_frame_weight", first_frame_weight},
                      {"kld_weight", kld_weight},
                      {"robust_kld", robust_kld}};
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

engine::Expected<CvaeOptions> CvaeOptions::fromJson(const std::string& text) {
  auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return Error("cvae options: not a JSON object");
  CvaeOptions o;
  // Every field typed and bounded (engine/util/json_reader.h): sizes that fit in memory.
  engine::JsonReader r(j, "cvae options");
  std::string variant;
  r.text("variant", &variant);
  if (!variant.empty()) {
    int dims = 123;
    r.integer("input_dims", &dims, 1, 100000);
    MOJO_RETURN_IF_ERROR(r.status());
    auto p = preset(variant, dims);
    if (!p.ok()) return p.error();
    o = *p;
  }
  r.integer("input_dims", &o.input_dims, 1, 100000)
      .integer("past_frames", &o.past_frames, 1, 1000)
      .integer("future_frames", &o.future_frames, 1, 1000)
      .integer("hidden", &o.hidden, 1, 4096)
      .integers("encoder_mlp", &o.encoder_mlp, 1, 8192, 8)
      .integers("decoder_mlp", &o.decoder_mlp, 1, 8192, 8)
      .text("latent_mode", &o.latent_mode, {"sequence", "global"})
      .integer("latent_dims", &o.latent_dims, 1, 1024)
      .boolean("dct", &o.dct)
      .boolean("residual", &o.residual)
      .text("reconstruction", &o.reconstruction, {"l1_mean", "sse_batch"})
      .number("velocity_weight", &o.velocity_weight, 0, 1e6)
      .number("first_frame_weight", &o.first_frame_weight, 0, 1e6)
      .number("kld_weight", &o.kld_weight, 0, 1e6)
      .boolean("robust_kld", &o.robust_kld);
  MOJO_RETURN_IF_ERROR(r.finish());
  if (auto st = o.validate(); !st.ok()) return st.error();
  return o;
}

}  // namespace mojo::model
