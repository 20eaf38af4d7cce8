#include "model/model_meta.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "engine/motion/representation.h"
#include "engine/util/json_reader.h"

namespace mojo::model {

using engine::Error;

namespace {

engine::Expected<ModelMeta> parse(const std::string& text, const std::string& path) {
  ModelMeta mm;
  auto meta = nlohmann::json::parse(text, nullptr, false);
  if (meta.is_discarded() || !engine::jsonStringIs(meta, "format", "mojo-model"))
    return Error(path + ": not a MOJO model file");
  if (!engine::jsonIntegerIs(meta, "version", 1))
    return Error(path + ": model file version " +
                 engine::jsonValueText(engine::jsonFieldOrNull(meta, "version")) +
                 " is not supported (expected 1)");
  ModelInfo& info = mm.info;
  info.path = path;
  info.meta_json = text;
  try {
    info.kind = meta.at("kind").get<std::string>();
    info.representation = meta.at("representation").get<std::string>();
    info.layout = meta.value("layout", "");
    info.marker_names = meta.value("marker_names", std::vector<std::string>{});
    info.body_model_hash = meta.value("body_model_hash", "");
    info.fps = meta.value("fps", 15.0);
    info.past_frames = meta.at("past_frames").get<int>();
    info.future_frames = meta.at("future_frames").get<int>();
    if (meta.contains("size_reference")) {
      const auto& ref = meta["size_reference"];
      if (!ref.is_object() || !ref.contains("size_m") || !ref["size_m"].is_number())
        return Error(path +
                     ": metadata size_reference: expected an object with a number size_m "
                     "(metres)");
      info.size_reference = ref["size_m"].get<double>();
      if (!(std::isfinite(info.size_reference) && info.size_reference >= 0.1 &&
            info.size_reference <= 100))
        return Error(path + ": metadata size_reference.size_m " +
                     std::to_string(info.size_reference) + " (expected 0.1 to 100 metres)");
      if (ref.contains("trained_normalized")) {
        if (!ref["trained_normalized"].is_boolean())
          return Error(path +
                       ": metadata size_reference.trained_normalized: expected true or false");
        info.size_trained_normalized = ref["trained_normalized"].get<bool>();
      }
    }
  } catch (const std::exception& e) {
    return Error(path + ": malformed model metadata: " + e.what());
  }
  MOJO_ASSIGN_OR_RETURN(CvaeOptions cvae,
                        CvaeOptions::fromJson(meta["cvae"].dump(
                            -1, ' ', false, nlohmann::json::error_handler_t::replace)));
  // The metadata must agree with itself: the network's frames and widths are the model's.
  if (cvae.past_frames != info.past_frames || cvae.future_frames != info.future_frames)
    return Error(path + ": metadata disagrees: past/future frames " +
                 std::to_string(info.past_frames) + " + " + std::to_string(info.future_frames) +
                 ", the network's " + std::to_string(cvae.past_frames) + " + " +
                 std::to_string(cvae.future_frames));
  if (!info.marker_names.empty() && !engine::Representation::named(info.representation).joints &&
      static_cast<int>(3 * info.marker_names.size()) != cvae.input_dims)
    return Error(path + ": metadata disagrees: " + std::to_string(info.marker_names.size()) +
                 " markers, the network reads " + std::to_string(cvae.input_dims) + " values");
  if (!(info.fps > 0 && info.fps <= 1000))
    return Error(path + ": metadata fps " + std::to_string(info.fps) + " (expected 0 to 1000)");
  info.variant = cvae.variant;
  info.dims = cvae.input_dims;
  info.latent_steps = cvae.latentSteps();
  info.latent_dims = cvae.latent_dims;
  if (info.kind == "dlow") {
    if (!meta.contains("dlow")) return Error(path + ": a DLow model without 'dlow' options");
    MOJO_ASSIGN_OR_RETURN(DlowOptions d,
                          DlowOptions::fromJson(meta["dlow"].dump(
                              -1, ' ', false, nlohmann::json::error_handler_t::replace)));
    MOJO_RETURN_IF_ERROR(d.validate(cvae));
    info.dlow_bands = d.bands;
    info.dlow_samples = d.samples;
    mm.dlow = d;
  } else if (info.kind != "cvae") {
    return Error(path + ": unknown model kind '" + info.kind + "'");
  }
  mm.cvae = cvae;
  return mm;
}

}  // namespace

engine::Expected<ModelMeta> parseModelMeta(const std::string& text, const std::string& path) {
  try {
    return parse(text, path);
  } catch (const std::exception& e) {  // a field of another type than the format's
    return Error(path + ": malformed model metadata: " + e.what());
  }
}

}  // namespace mojo::model
