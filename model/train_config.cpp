#include "model/train_config.h"

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "engine/io/file_io.h"
#include "engine/util/json_reader.h"
#include "model/distributed.h"
#include "model/source_weights.h"

namespace mojo::model {

using engine::Error;
using Json = nlohmann::json;

const engine::OptionTable<TrainConfig>& trainConfigTable() {
  static const engine::OptionTable<TrainConfig> table = [] {
    using C = TrainConfig;
    engine::OptionTable<C> t("train config");
    t.choice("kind", &C::kind, {"cvae", "dlow"}, "KIND", "the CVAE, or DLow's Q network");
    t.text("dataset", &C::dataset, "FILE", "a mojo prepare .npz (required)");
    t.text("representation", &C::representation, "REP",
           "a marker layout of the dataset, \"joints\", or \"joints+LAYOUT\"");
    t.text("train_split", &C::train_split, "SPLIT", "the dataset split trained on");
    t.text("validation_split", &C::validation_split, "SPLIT", "the split validated on");
    t.boolean("use_mirrored", &C::use_mirrored, "mirrored windows of the dataset, if any");
    t.boolean("use_shape_copies", &C::use_shape_copies,
              "random windows: the dataset's body-shape copies too (mojo prepare --shape-copies)");
    t.choice("windows", &C::windows, {"auto", "random", "fixed"}, "MODE",
             "training windows: random starts (and time scales), the dataset's fixed ones, or "
             "auto (random when the dataset holds sequences)");
    t.integer("windows_per_epoch", &C::windows_per_epoch, 0, 10000000, "N",
              "random windows per epoch (0: as many as the fixed ones)");
    t.text("source_weights", &C::source_weights, "PATTERN=W,...",
           "random windows: draw a frame of the clips whose path matches PATTERN (fnmatch, e.g. "
           "*/cmu_daz_dance/*) W times as often (0 to 100; others 1)");
    t.number("loop_locomotion_seconds", &C::loop_locomotion_seconds, 0, 30, "S",
             "random windows: carry clips that end in a walk or run on by S seconds (1 to 30) of "
             "their last gait cycle (0 = off)");
    t.boolean("normalize_size", &C::normalize_size,
              "scale every window to the training windows' median body size (kind dlow: as its "
              "CVAE was trained)");
    t.text("variant", &C::variant, "NAME", "the CVAE preset (cvae_options.h)");
    t.text("cvae_model", &C::cvae_model, "FILE", "kind dlow: the trained CVAE (model.pt)");
    t.integer("epochs", &C::epochs, 1, 100000, "N", "epochs");
    t.integer("batch", &C::batch, 1, 100000, "N", "windows per step (over all processes)");
    t.number("lr", &C::lr, 1e-12, 1, "LR", "learning rate (DLow's default: 1e-4)");
    t.integer("seed", &C::seed, 0, 4294967295.0, "S", "random seed");
    t.integer("threads", &C::threads, 0, 1024, "N", "LibTorch threads (0 = all cores)");
    t.choice("device", &C::device, {"cpu", "cuda"}, "DEV", "cpu or cuda");
    t.integer("checkpoint_every", &C::checkpoint_every, 1, 100000, "N", "epochs per checkpoint");
    t.integer("keep_every", &C::keep_every, 0, 100000, "N",
              "keep the model of every N-th epoch as epochs/epoch_N.pt (0 = none)");
    t.integer("metrics_every", &C::metrics_every, 0, 100000, "N",
              "epochs between validation sampling metrics (0 = never)");
    t.integer("metrics_samples", &C::metrics_samples, 1, 1000, "K", "K of those metrics");
    t.integer("max_steps", &C::max_steps, 0, 1e12, "N", "stop after N steps in total (resumable)");
    t.text("out", &C::out, "DIR", "the run folder (required)");
    t.integer("lr_fixed_epochs", &C::lr_fixed_epochs, 0, 100000, "N",
              "epochs at a constant learning rate, then a linear decay (at most epochs)");
    t.integer(
        "kld_warmup_epochs", &C::kld_warmup_epochs, 0, 100000, "N",
        "kind cvae: the KLD's weight rises linearly from 0 over the first N epochs (0 = off)");
    // In the JSON as "time_scale": [min, max] (fromJson, toJson).
    t.number("time_scale_min", &C::time_scale_min, 0.25, 4, "X", "random: shortest time scale")
        .notInJson();
    t.number("time_scale_max", &C::time_scale_max, 0.25, 4, "X", "random: longest time scale")
        .notInJson();
    // The data-parallel group: recorded, never read from a config (a run may resume with
    // another number of processes).
    t.integer("world_size", &C::world_size, 1, 256, "N", "the number of processes of the group")
        .writeOnly();
    t.integer("rank", &C::rank, 0, 255, "R",
              "join a data-parallel group as process R (with --world-size, --master)")
        .notInJson();
    t.text("master", &C::master, "HOST:PORT", "where the group meets (rank 0 listens there)")
        .notInJson();
    return t;
  }();
  return table;
}

engine::Status TrainConfig::validate() const {
  MOJO_RETURN_IF_ERROR(trainConfigTable().checkRanges(*this));
  if (dataset.empty()) return Error("train config: 'dataset' (a mojo prepare .npz) is required");
  if (kind == "dlow" && cvae_model.empty())
    return Error("train config: kind 'dlow' needs 'cvae_model' (the trained CVAE's model.pt)");
  if (lr_fixed_epochs > epochs) return Error("train config: lr_fixed_epochs must be 0 to epochs");
  if (kld_warmup_epochs > epochs)
    return Error("train config: kld_warmup_epochs must be 0 to epochs (" + std::to_string(epochs) +
                 "), not " + std::to_string(kld_warmup_epochs));
  if (loop_locomotion_seconds > 0 && loop_locomotion_seconds < 1)
    return Error(
        "train config: loop_locomotion_seconds must be 0 (off) or 1 to 30 (the loop "
        "replaces up to 0.5 s of a clip's last frames), not " +
        std::to_string(loop_locomotion_seconds));
  if (kld_warmup_epochs > 0 && kind != "cvae")
    return Error("train config: kld_warmup_epochs warms up the CVAE's KLD: it needs kind 'cvae'");
  if (out.empty()) return Error("train config: 'out' (the run folder) is required");
  if (rank >= world_size)
    return Error("train config: expected 1 <= world size <= 256 and 0 <= rank < world size");
  if (world_size > batch)
    return Error("train config: batch (" + std::to_string(batch) +
                 ") must be at least the number of processes (" + std::to_string(world_size) + ")");
  if (world_size > 1) {
    auto address = parseMasterAddress(master);
    if (!address.ok()) return Error("train config: " + address.error().message());
  }
  if (!(time_scale_min <= time_scale_max))
    return Error("train config: time_scale must be [min, max] with 0.25 <= min <= max <= 4");
  auto weights = parseSourceWeights(source_weights);
  if (!weights.ok()) return Error("train config: " + weights.error().message());
  if (!weights->empty() && windows == "fixed")
    return Error(
        "train config: source_weights weigh random windows: they need \"windows\": \"random\" "
        "or \"auto\", not \"fixed\"");
  auto o = Json::parse(cvae_overrides, nullptr, false);
  if (o.is_discarded() || !o.is_object())
    return Error("train config: 'cvae' must be a JSON object");
  return engine::Status::Ok();
}

std::string TrainConfig::toJson() const {
  Json j = Json::object();
  trainConfigTable().writeJson(*this, &j);
  j["time_scale"] = {time_scale_min, time_scale_max};
  j["cvae"] = Json::parse(cvae_overrides, nullptr, false);
  j["dlow"] = Json::parse(dlow.toJson());
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

engine::Expected<TrainConfig> TrainConfig::fromJson(const std::string& text,
                                                    const std::string& name) {
  auto j = Json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return Error(name + ": not a JSON object");
  TrainConfig c;
  // Every field typed and bounded (engine/util/json_reader.h): `true` is not 1 epoch, 1.9 not 1,
  // -1 not a seed of 2^64 - 1. The nested objects and time_scale are checked below.
  engine::JsonReader r(j, name);
  trainConfigTable().read(r, &c);
  r.any("cvae").any("dlow").any("time_scale").any("comment");
  if (c.kind == "dlow" && !r.has("lr")) c.lr = 1e-4;
  if (!r.has("lr_fixed_epochs")) c.lr_fixed_epochs = std::min(c.lr_fixed_epochs, c.epochs);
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

double kldWarmupScale(const TrainConfig& config, long step, long steps_per_epoch) {
  if (config.kld_warmup_epochs <= 0 || steps_per_epoch <= 0) return 1.0;
  const double ramp = static_cast<double>(config.kld_warmup_epochs) * steps_per_epoch;
  return std::min(1.0, (static_cast<double>(step) + 1) / ramp);
}

}  // namespace mojo::model
