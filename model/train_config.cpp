#include "model/train_config.h"

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "engine/io/file_io.h"
#include "engine/util/json_reader.h"
#include "model/distributed.h"

namespace mojo::model {

using engine::Error;
using Json = nlohmann::json;

engine::Status TrainConfig::validate() const {
  if (kind != "cvae" && kind != "dlow") return Error("train config: kind must be 'cvae' or 'dlow'");
  if (dataset.empty()) return Error("train config: 'dataset' (a mojo prepare .npz) is required");
  if (kind == "dlow" && cvae_model.empty())
    return Error("train config: kind 'dlow' needs 'cvae_model' (the trained CVAE's model.pt)");
  if (epochs < 1 || epochs > 100000) return Error("train config: epochs must be 1 to 100000");
  if (batch < 1 || batch > 100000) return Error("train config: batch must be 1 to 100000");
  if (!(lr > 0 && lr < 1)) return Error("train config: lr must be in (0, 1)");
  if (lr_fixed_epochs < 0 || lr_fixed_epochs > epochs)
    return Error("train config: lr_fixed_epochs must be 0 to epochs");
  if (threads < 0 || threads > 1024) return Error("train config: threads must be 0 to 1024");
  if (device != "cpu" && device != "cuda")
    return Error("train config: device must be 'cpu' or 'cuda'");
  if (checkpoint_every < 1) return Error("train config: checkpoint_every must be >= 1");
  if (metrics_every < 0 || metrics_samples < 1 || metrics_samples > 1000)
    return Error("train config: metrics_every >= 0 and metrics_samples 1 to 1000 expected");
  if (max_steps < 0) return Error("train config: max_steps must be >= 0");
  if (out.empty()) return Error("train config: 'out' (the run folder) is required");
  if (world_size < 1 || world_size > 256 || rank < 0 || rank >= world_size)
    return Error("train config: expected 1 <= world size <= 256 and 0 <= rank < world size");
  if (world_size > batch)
    return Error("train config: batch (" + std::to_string(batch) +
                 ") must be at least the number of processes (" + std::to_string(world_size) + ")");
  if (world_size > 1) {
    auto address = parseMasterAddress(master);
    if (!address.ok()) return Error("train config: " + address.error().message());
  }
  if (windows != "auto" && windows != "random" && windows != "fixed")
    return Error("train config: windows must be 'auto', 'random' or 'fixed', not '" + windows +
                 "'");
  if (windows_per_epoch < 0 || windows_per_epoch > 10000000)
    return Error("train config: windows_per_epoch must be 0 to 10000000");
  if (!(time_scale_min >= 0.25 && time_scale_max <= 4 && time_scale_min <= time_scale_max))
    return Error("train config: time_scale must be [min, max] with 0.25 <= min <= max <= 4");
  auto o = Json::parse(cvae_overrides, nullptr, false);
  if (o.is_discarded() || !o.is_object())
    return Error("train config: 'cvae' must be a JSON object");
  return engine::Status::Ok();
}

std::string TrainConfig::toJson() const {
  Json j = {{"kind", kind},
            {"dataset", dataset},
            {"representation", representation},
            {"train_split", train_split},
            {"validation_split", validation_split},
            {"use_mirrored", use_mirrored},
            {"windows", windows},
            {"windows_per_epoch", windows_per_epoch},
            {"time_scale", {time_scale_min, time_scale_max}},
            {"variant", variant},
            {"cvae", Json::parse(cvae_overrides, nullptr, false)},
            {"dlow", Json::parse(dlow.toJson())},
            {"cvae_model", cvae_model},
            {"epochs", epochs},
            {"batch", batch},
            {"lr", lr},
            {"lr_fixed_epochs", lr_fixed_epochs},
            {"seed", seed},
            {"threads", threads},
            {"device", device},
            {"checkpoint_every", checkpoint_every},
            {"metrics_every", metrics_every},
            {"metrics_samples", metrics_samples},
            {"max_steps", max_steps},
            {"out", out},
            {"world_size", world_size}};
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

engine::Expected<TrainConfig> TrainConfig::fromJson(const std::string& text,
                                                    const std::string& name) {
  auto j = Json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return Error(name + ": not a JSON object");
  TrainConfig c;
  // Every field typed and bounded (engine/util/json_reader.h): `true` is not 1 epoch, 1.9 not 1,
  // -1 not a seed of 2^64 - 1.
  engine::JsonReader r(j, name);
  r.text("kind", &c.kind, {"cvae", "dlow"});
  if (c.kind == "dlow") c.lr = 1e-4;
  r.text("dataset", &c.dataset)
      .text("representation", &c.representation)
      .text("train_split", &c.train_split)
      .text("validation_split", &c.validation_split)
      .boolean("use_mirrored", &c.use_mirrored)
      .text("windows", &c.windows, {"auto", "random", "fixed"})
      .integer("windows_per_epoch", &c.windows_per_epoch, 0, 10000000)
      .text("variant", &c.variant)
      .any("cvae")
      .any("dlow")
      .any("time_scale")
      .any("comment")
      .text("cvae_model", &c.cvae_model)
      .integer("epochs", &c.epochs, 1, 100000)
      .integer("batch", &c.batch, 1, 100000)
      .number("lr", &c.lr, 1e-12, 1)
      .integer("seed", &c.seed, 0, 4294967295LL)
      .integer("threads", &c.threads, 0, 1024)
      .text("device", &c.device, {"cpu", "cuda"})
      .integer("checkpoint_every", &c.checkpoint_every, 1, 100000)
      .integer("metrics_every", &c.metrics_every, 0, 100000)
      .integer("metrics_samples", &c.metrics_samples, 1, 1000)
      .integer("max_steps", &c.max_steps, 0, 1000000000000LL)
      .text("out", &c.out);
  c.lr_fixed_epochs = std::min(c.lr_fixed_epochs, c.epochs);
  r.integer("lr_fixed_epochs", &c.lr_fixed_epochs, 0, 100000);
  MOJO_RETURN_IF_ERROR(r.finish());
  if (j.contains("time_scale")) {
    const auto& ts = j["time_scale"];
    if (!ts.is_array() || ts.size() != 2 || !ts[0].is_number() || !ts[1].is_number())
      return Error(name + ": field 'time_scale' must be [min, max], e.g. [0.8, 1.25]");
    c.time_scale_min = ts[0].get<double>();
    c.time_scale_max = ts[1].get<double>();
  }
  if (j.contains("cvae")) {
    if (!j["cvae"].is_object()) return Error(name + ": field 'cvae' must be an object");
    // Checked now as the run will merge it: onto the variant's preset.
    auto preset = CvaeOptions::preset(c.variant, 123);
    if (!preset.ok()) return Error(name + ": " + preset.error().message());
    auto merged = Json::parse(preset->toJson());
    for (auto it = j["cvae"].begin(); it != j["cvae"].end(); ++it) merged[it.key()] = it.value();
    auto o = CvaeOptions::fromJson(
        merged.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
    if (!o.ok()) return Error(name + ": cvae: " + o.error().message());
    c.cvae_overrides = j["cvae"].dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  }
  if (j.contains("dlow")) {
    if (!j["dlow"].is_object()) return Error(name + ": field 'dlow' must be an object");
    auto d = DlowOptions::fromJson(
        j["dlow"].dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
    if (!d.ok()) return Error(name + ": " + d.error().message());
    c.dlow = *d;
  }
  return c;
}

engine::Expected<TrainConfig> TrainConfig::load(const std::string& path) {
  MOJO_ASSIGN_OR_RETURN(std::string text, engine::readFile(path));
  MOJO_ASSIGN_OR_RETURN(TrainConfig c, fromJson(text, path));
  // Relative paths in a config name files beside it (not in the current folder): "out": "../x"
  // in configs/a.json is x beside configs/, wherever mojo train runs.
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  for (std::string* p : {&c.dataset, &c.cvae_model, &c.out}) {
    if (p->empty() || std::filesystem::path(*p).is_absolute()) continue;
    *p = (folder / *p).lexically_normal().string();
  }
  return c;
}

}  // namespace mojo::model
