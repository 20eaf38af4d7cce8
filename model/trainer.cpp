#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <optional>
#include <random>

#include "engine/export/svg_plot.h"
#include "engine/io/file_io.h"
#include "engine/metrics/prediction_metrics.h"
#include "engine/motion/motion_dataset.h"
#include "engine/util/json_reader.h"
#include "model/checkpoint.h"
#include "model/cvae.h"
#include "model/distributed.h"
#include "model/dlow.h"
#include "model/training.h"
#include "model/window_data.h"

namespace mojo::model {

using engine::Error;
using Json = nlohmann::json;

// ---------------------------------------------------------------------------------------------
// TrainConfig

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

// ---------------------------------------------------------------------------------------------
// Training

namespace {

double lrAt(const TrainConfig& c, int epoch0) {
  const double decay = std::max(0, epoch0 - c.lr_fixed_epochs) /
                       static_cast<double>(c.epochs - c.lr_fixed_epochs + 1);
  return c.lr * (1.0 - decay);
}

// The config fields that must match for a resume (not threads, max_steps, out, device).
std::string resumeKey(const TrainConfig& c) {
  auto j = Json::parse(c.toJson());
  for (const char* k : {"threads", "max_steps", "out", "device", "checkpoint_every"}) j.erase(k);
  j.erase("world_size"), j.erase("rank"), j.erase("master");
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

void writeLog(const std::string& dir, const std::vector<std::map<std::string, double>>& rows) {
  if (rows.empty()) return;
  std::vector<std::string> cols;
  for (const auto& r : rows)
    for (const auto& [k, v] : r)
      if (std::find(cols.begin(), cols.end(), k) == cols.end()) cols.push_back(k);
  std::sort(cols.begin(), cols.end(), [](const std::string& a, const std::string& b) {
    auto rank = [](const std::string& s) {
      return s == "epoch" ? 0 : s == "step" ? 1 : s == "lr" ? 2 : 3;
    };
    return rank(a) != rank(b) ? rank(a) < rank(b) : a < b;
  });
  std::string csv;
  for (std::size_t i = 0; i < cols.size(); ++i) csv += (i ? "," : "") + cols[i];
  csv += "\n";
  for (const auto& r : rows) {
    for (std::size_t i = 0; i < cols.size(); ++i) {
      if (i) csv += ",";
      auto it = r.find(cols[i]);
      if (it != r.end()) {
        char b[32];
        std::snprintf(b, sizeof b, "%.8g", it->second);
        csv += b;
      }
    }
    csv += "\n";
  }
  (void)engine::writeFileAtomic(dir + "/log.csv", csv);
  std::vector<engine::PlotSeries> series;
  const char* colors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};
  int ci = 0;
  for (const auto& k : cols) {
    if (k.rfind("train_", 0) != 0 && k != "val_loss") continue;
    engine::PlotSeries s;
    s.name = k;
    s.color = colors[ci++ % 6];
    for (const auto& r : rows) {
      auto it = r.find(k);
      if (it != r.end()) s.x.push_back(r.at("epoch")), s.y.push_back(it->second);
    }
    series.push_back(s);
  }
  engine::PlotOptions po;
  po.title = "training (" + dir + ")";
  po.x_label = "epoch";
  po.y_label = "loss terms (log scale)";
  po.log_y = true;
  (void)engine::writeFileAtomic(dir + "/loss.svg", engine::svgLinePlot(series, po));
}

}  // namespace

engine::Expected<TrainSummary> runTraining(
    const TrainConfig& config, const std::function<void(const TrainProgress&)>& progress,
    const std::atomic<bool>* cancel) {
  MOJO_RETURN_IF_ERROR(config.validate());
  const auto start_time = std::chrono::steady_clock::now();
  if (config.threads > 0) torch::set_num_threads(config.threads);
  torch::Device device(torch::kCPU);
  if (config.device == "cuda") {
    if (!torch::cuda::is_available())
      return Error("train: --device cuda, but this LibTorch build has no usable CUDA device");
    device = torch::Device(torch::kCUDA);
  }
  std::unique_ptr<ProcessGroup> group;
  if (config.world_size > 1) {
    MOJO_ASSIGN_OR_RETURN(group, ProcessGroup::join(config.master, config.rank, config.world_size,
                                                    std::chrono::seconds(300)));
  }
  const bool lead = config.rank == 0;  // validates, logs and writes the run's files
  // The run folder is this run's: a checkpoint of another configuration, or files of a run
  // without a checkpoint (or of the user's), are never replaced without force. Checked before
  // anything is written.
  {
    const std::string ckpt_path = config.out + "/checkpoint.pt";
    if (std::filesystem::exists(ckpt_path)) {
      auto text = readModelMeta(ckpt_path);
      auto saved = Json::parse(text.ok() ? *text : "", nullptr, false);
      if (saved.is_discarded() || saved.value("resume_key", "") != resumeKey(config))
        return Error(config.out +
                     " holds a checkpoint of a different configuration: use another "
                     "--out folder, or delete " +
                     ckpt_path + " to start afresh");
    } else if (!config.force && lead) {  // rank 0 writes the files (the others would race it)
      for (const char* f : {"config.json", "log.csv", "loss.svg", "model.pt", "model.json",
                            "latest_model.pt", "latest_model.json"})
        if (std::filesystem::exists(config.out + "/" + f))
          return Error(config.out + "/" + f +
                       " exists and the folder holds no checkpoint to resume: use another "
                       "--out folder, or --force to replace the run");
    }
  }
  MOJO_ASSIGN_OR_RETURN(engine::MotionDataset dataset, engine::readMotionDataset(config.dataset));
  MOJO_ASSIGN_OR_RETURN(WindowData train, windowData(dataset, config.representation,
                                                     config.train_split, config.use_mirrored));
  auto val_or = windowData(dataset, config.representation, config.validation_split, false);
  WindowData val = val_or.ok() ? *val_or : WindowData{};
  const bool random_windows =
      config.windows == "random" || (config.windows == "auto" && dataset.hasSequences());
  std::optional<WindowSampler> sampler;
  WindowDrawOptions draw;
  if (random_windows) {
    MOJO_ASSIGN_OR_RETURN(WindowSampler s,
                          WindowSampler::create(dataset, config.representation, config.train_split,
                                                config.use_mirrored));
    sampler = std::move(s);
    draw.count = config.windows_per_epoch > 0 ? config.windows_per_epoch
                                              : static_cast<int>(train.windows.size(0));
    if (draw.count == 0)
      draw.count = static_cast<int>(sampler->validStarts(1.0) / sampler->windowFrames()) + 1;
    draw.min_scale = config.time_scale_min;
    draw.max_scale = config.time_scale_max;
    MOJO_RETURN_IF_ERROR(draw.validate());
  } else if (train.windows.size(0) == 0) {
    return Error(config.dataset + ": split '" + config.train_split + "' holds no windows");
  }
  const int D = train.dims, P = dataset.past_frames, F = dataset.future_frames;

  // The networks.
  CvaeOptions cvae_options;
  Json cvae_meta;
  if (config.kind == "cvae") {
    MOJO_ASSIGN_OR_RETURN(cvae_options, CvaeOptions::preset(config.variant, D));
    auto overrides = Json::parse(config.cvae_overrides);
    auto merged = Json::parse(cvae_options.toJson());
    for (auto it = overrides.begin(); it != overrides.end(); ++it) merged[it.key()] = it.value();
    merged["input_dims"] = D;
    merged["past_frames"] = P;
    merged["future_frames"] = F;
    MOJO_ASSIGN_OR_RETURN(
        cvae_options, CvaeOptions::fromJson(
                          merged.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)));
  } else {
    MOJO_ASSIGN_OR_RETURN(std::string meta, readModelMeta(config.cvae_model));
    cvae_meta = Json::parse(meta, nullptr, false);
    if (cvae_meta.is_discarded() || cvae_meta.value("kind", "") != "cvae")
      return Error(config.cvae_model + ": not a trained CVAE model file");
    if (cvae_meta.value("representation", "") != config.representation)
      return Error(config.cvae_model + ": trained on '" + cvae_meta.value("representation", "") +
                   "', the config asks for '" + config.representation + "'");
    if (cvae_meta.value("body_model_hash", "") != dataset.body_model_hash)
      return Error(config.cvae_model + ": trained on another body model (hash " +
                   cvae_meta.value("body_model_hash", "") + ", the dataset's is " +
                   dataset.body_model_hash + ")");
    MOJO_ASSIGN_OR_RETURN(cvae_options,
                          CvaeOptions::fromJson(cvae_meta["cvae"].dump(
                              -1, ' ', false, nlohmann::json::error_handler_t::replace)));
  }
  torch::manual_seed(config.seed);
  Cvae cvae(cvae_options);
  Dlow dlow{nullptr};
  std::vector<torch::Tensor> params;
  if (config.kind == "cvae") {
    params = cvae->parameters();
  } else {
    MOJO_RETURN_IF_ERROR(loadModelWeights(config.cvae_model, "model", cvae.get()));
    for (auto& p : cvae->parameters()) p.set_requires_grad(false);
    MOJO_RETURN_IF_ERROR(config.dlow.validate(cvae_options));
    dlow = Dlow(config.dlow, cvae_options);
    dlow->to(device);
    params = dlow->parameters();
  }
  cvae->to(device);
  torch::optim::Adam optimizer(params, torch::optim::AdamOptions(config.lr));

  // Metadata of the files this run writes.
  Json meta = {{"format", "mojo-model"},
               {"version", 1},
               {"kind", config.kind},
               {"cvae", Json::parse(cvae_options.toJson())},
               {"representation", config.representation},
               {"layout", train.layout},
               {"marker_names", train.marker_names},
               {"body_model", dataset.body_model},
               {"body_model_hash", dataset.body_model_hash},
               {"fps", dataset.fps},
               {"past_frames", P},
               {"future_frames", F},
               {"config", Json::parse(config.toJson())},
               {"resume_key", resumeKey(config)},
               {"data",
                {{"dataset", config.dataset},
                 {"windows", random_windows ? "random" : "fixed"},
                 {"train_windows", random_windows ? draw.count : train.windows.size(0)},
                 {"train_sequences", sampler ? sampler->sequences() : 0},
                 {"train_valid_starts", sampler ? sampler->validStarts(1.0) : 0},
                 {"validation_windows", val.windows.defined() ? val.windows.size(0) : 0},
                 {"clips", train.clips}}}};
  if (config.kind == "dlow") meta["dlow"] = Json::parse(config.dlow.toJson());
  std::error_code ec;
  std::filesystem::create_directories(config.out, ec);
  if (ec) return Error(config.out + ": cannot create the run folder: " + ec.message());
  if (lead) {
    Json summary = meta;
    summary.erase("resume_key");
    MOJO_RETURN_IF_ERROR(engine::writeFileAtomic(
        config.out + "/config.json",
        summary.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n"));
  }
  auto modules = [&]() {
    std::vector<std::pair<std::string, const torch::nn::Module*>> m;
    if (config.kind == "cvae") {
      m.emplace_back("model", cvae.get());
    } else {
      m.emplace_back("model", dlow.get());
      m.emplace_back("cvae", cvae.get());
    }
    return m;
  };

  // Resume.
  TrainSummary summary;
  summary.train_windows = random_windows ? draw.count : static_cast<int>(train.windows.size(0));
  summary.validation_windows = val.windows.defined() ? static_cast<int>(val.windows.size(0)) : 0;
  const std::string ckpt = config.out + "/checkpoint.pt";
  int start_epoch = 0;
  long start_batch = 0, step = 0;
  std::vector<std::map<std::string, double>> log_rows;
  std::map<std::string, double> epoch_sums;  // this epoch's loss terms so far
  long epoch_counted = 0, epoch_skipped = 0;
  if (std::filesystem::exists(ckpt)) {
    MOJO_ASSIGN_OR_RETURN(std::string text, readModelMeta(ckpt));
    auto saved = Json::parse(text, nullptr, false);
    if (saved.is_discarded() || saved.value("resume_key", "") != resumeKey(config))
      return Error(config.out +
                   " holds a checkpoint of a different configuration: use another "
                   "--out folder, or delete " +
                   ckpt + " to start afresh");
    torch::nn::Module* trained = config.kind == "cvae"
                                     ? static_cast<torch::nn::Module*>(cvae.get())
                                     : static_cast<torch::nn::Module*>(dlow.get());
    MOJO_RETURN_IF_ERROR(loadModelWeights(ckpt, "model", trained, &optimizer));
    start_epoch = saved.value("epoch", 0);
    start_batch = saved.value("batch_in_epoch", 0L);
    // The interrupted epoch's running sums, so its log row equals an uninterrupted run's.
    if (saved.contains("epoch_sums"))
      epoch_sums = saved["epoch_sums"].get<std::map<std::string, double>>();
    epoch_counted = saved.value("epoch_counted", 0L);
    epoch_skipped = saved.value("epoch_skipped", 0L);
    step = saved.value("step", 0L);
    for (const auto& r : saved.value("log", Json::array()))
      log_rows.push_back(r.get<std::map<std::string, double>>());
    summary.resumed = true;
  }
  // Every process starts from rank 0's weights (equal by the seed already; this makes sure).
  if (group) group->broadcast(params);
  auto saveCheckpoint = [&](int epoch, long batch_in_epoch) -> engine::Status {
    if (!lead) return engine::Status::Ok();
    Json m = meta;
    m["epoch"] = epoch;
    m["batch_in_epoch"] = batch_in_epoch;
    m["step"] = step;
    m["epoch_sums"] = epoch_sums;
    m["epoch_counted"] = epoch_counted;
    m["epoch_skipped"] = epoch_skipped;
    m["log"] = log_rows;
    MOJO_RETURN_IF_ERROR(
        saveModelFile(ckpt, m.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace),
                      modules(), &optimizer));
    // The same weights without the optimizer state, usable for sampling before the run ends.
    Json latest = meta;
    latest.erase("resume_key");
    latest["epoch"] = epoch;
    latest["step"] = step;
    latest["validation"] = summary.last_validation;
    latest["complete"] = false;
    return saveModelFile(config.out + "/latest_model.pt",
                         latest.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace),
                         modules());
  };

  const long N = summary.train_windows;
  const long steps_per_epoch = (N + config.batch - 1) / config.batch;
  double windows_done = 0;
  const auto loop_start = std::chrono::steady_clock::now();
  const long steps_total = steps_per_epoch * config.epochs;
  auto batchTensors = [&](const torch::Tensor& windows, const torch::Tensor& idx) {
    auto w = windows.index_select(0, idx).to(device);               // [B, T, D]
    auto x = w.slice(1, 0, P).permute({1, 0, 2}).contiguous();      // [P, B, D]
    auto y = w.slice(1, P, P + F).permute({1, 0, 2}).contiguous();  // [F, B, D]
    return std::make_pair(x, y);
  };

  // The fields every progress report shares; the running means of this epoch's loss terms.
  auto baseProgress = [&](int epoch, long batch_in_epoch, const std::map<std::string, double>& sums,
                          long counted, double lr) {
    TrainProgress p;
    p.epoch = epoch + 1;
    p.epochs = config.epochs;
    p.step = step;
    p.steps_per_epoch = steps_per_epoch;
    p.batch_in_epoch = batch_in_epoch;
    for (const auto& [k, v] : sums) p.terms[k] = v / std::max(1L, counted);
    p.lr = lr;
    return p;
  };
  for (int epoch = start_epoch; epoch < config.epochs; ++epoch) {
    const double lr = lrAt(config, epoch);
    for (auto& group : optimizer.param_groups())
      static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
    if (sampler) {
      // This epoch's windows: a function of the seed and the epoch (so a resume draws the same).
      MOJO_ASSIGN_OR_RETURN(train.windows,
                            sampler->draw(draw, config.seed * 2654435761ull + 104729ull * epoch));
    }
    std::vector<int64_t> order(N);
    std::iota(order.begin(), order.end(), 0);
    std::mt19937_64 rng(config.seed * 1000003ull + static_cast<unsigned long>(epoch));
    std::shuffle(order.begin(), order.end(), rng);
    std::map<std::string, double>& sums = epoch_sums;
    long &counted = epoch_counted, &skipped_nan = epoch_skipped;
    if (!(epoch == start_epoch && start_batch > 0)) sums.clear(), counted = 0, skipped_nan = 0;
    config.kind == "cvae" ? cvae->train() : dlow->train();
    for (long b = epoch == start_epoch ? start_batch : 0; b < steps_per_epoch; ++b) {
      const long lo = b * config.batch, hi = std::min(N, lo + config.batch), global = hi - lo;
      // This process's share [slo, shi) of the global batch [lo, hi); a process with no
      // windows (a last batch smaller than the group) runs one window at weight 0.
      long slo = lo, shi = hi;
      BatchShard shard;
      if (group) {
        const long W = group->size(), r = group->rank();
        slo = lo + global * r / W, shi = lo + global * (r + 1) / W;
        shard.global_batch = static_cast<double>(global);
        shard.fraction = static_cast<double>(shi - slo) / global;
        shard.sum = [&](std::vector<double>* v) { group->sum(v); };
        if (shi == slo) slo = lo, shi = lo + 1;
      }
      auto idx = torch::from_blob(order.data() + slo, {shi - slo}, torch::kInt64).clone();
      auto [x, y] = batchTensors(train.windows, idx);
      torch::manual_seed(config.seed * 7919ull + static_cast<unsigned long>(step));
      optimizer.zero_grad();
      std::map<std::string, double> terms;
      torch::Tensor total;
      if (config.kind == "cvae") {
        // The noise of the global batch, this share's slice of it (as one process draws it).
        torch::Tensor eps;
        if (group)
          eps = torch::randn({cvae_options.latentSteps(), global, cvae_options.latent_dims})
                    .slice(1, slo - lo, shi - lo);
        auto out = cvae->forward(x, y, eps);
        auto t = cvae->loss(x, y, out, group ? &shard : nullptr);
        total = t.total;
        terms = {{"total", t.total_value},
                 {"reconstruction", t.reconstruction},
                 {"velocity", t.velocity},
                 {"first_frame", t.first_frame},
                 {"kld", t.kld}};
      } else {
        torch::Tensor eps, high;
        if (group) {
          const long Lb = config.dlow.bands, K = config.dlow.samples, Ld = cvae_options.latent_dims,
                     rest = cvae_options.latentSteps() - Lb;
          eps = torch::randn({Lb, global, Ld}).slice(1, slo - lo, shi - lo);
          if (rest > 0)
            high = torch::randn({rest, global * K, Ld}).slice(1, (slo - lo) * K, (shi - lo) * K);
        }
        auto t = dlow->loss(cvae, x, y, group ? &shard : nullptr, eps, high);
        total = t.total;
        terms = {{"total", t.total_value},
                 {"kl", t.kl},
                 {"diversity", t.diversity},
                 {"reconstruction", t.reconstruction}};
      }
      // The total is the global batch's: every process decides alike.
      const bool finite = std::isfinite(terms["total"]);
      if (finite) total.backward();
      bool stop_requested = cancel && cancel->load();
      if (group) {
        // One sum over the processes: every gradient, and whether any was asked to stop.
        std::vector<torch::Tensor> flat;
        for (auto& p : params)
          flat.push_back(p.grad().defined() ? p.grad().reshape({-1})
                                            : torch::zeros({p.numel()}, p.options()));
        flat.push_back(torch::full({1}, stop_requested ? 1.0f : 0.0f));
        auto all = torch::cat(flat);
        group->sum(&all);
        long at = 0;
        for (auto& p : params) {
          if (p.grad().defined())
            p.mutable_grad().copy_(all.slice(0, at, at + p.numel()).view_as(p));
          at += p.numel();
        }
        stop_requested = all[at].item<float>() > 0;
      }
      if (!finite) {
        ++skipped_nan;  // NaN batches are skipped (docs/method.md section 3)
      } else {
        optimizer.step();
        for (const auto& [k, v] : terms) sums[k] += v;
        ++counted;
      }
      ++step;
      windows_done += static_cast<double>(hi - lo);
      const double elapsed =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - loop_start).count();
      if (progress && lead) {
        TrainProgress p = baseProgress(epoch, b + 1, sums, counted, lr);
        p.windows_per_second = windows_done / std::max(elapsed, 1e-9);
        const long remaining = steps_total - step;
        p.eta_seconds = remaining * elapsed / std::max(1.0, windows_done / config.batch);
        progress(p);
      }
      const bool stop = stop_requested || (config.max_steps > 0 && step >= config.max_steps);
      if (stop) {
        MOJO_RETURN_IF_ERROR(saveCheckpoint(epoch, b + 1));
        summary.interrupted = true;
        summary.steps = step;
        summary.epochs_done = epoch;
        summary.seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
        return summary;
      }
    }
    // Validation: the loss on the validation windows, and sampling metrics every metrics_every.
    std::map<std::string, double> row = {
        {"epoch", epoch + 1.0}, {"step", double(step)}, {"lr", lr}};
    for (const auto& [k, v] : sums) row["train_" + k] = v / std::max(1L, counted);
    if (skipped_nan) row["nan_batches"] = double(skipped_nan);
    row["windows_per_second"] =
        windows_done /
        std::max(
            1e-9,
            std::chrono::duration<double>(std::chrono::steady_clock::now() - loop_start).count());
    std::map<std::string, double> validation;
    if (lead && val.windows.defined() && val.windows.size(0) > 0) {
      torch::NoGradGuard no_grad;
      cvae->eval();
      if (dlow) dlow->eval();
      torch::manual_seed(config.seed + 17);
      const long V = val.windows.size(0);
      double loss_sum = 0;
      long loss_n = 0;
      for (long lo = 0; lo < V; lo += 256) {
        auto idx = torch::arange(lo, std::min(V, lo + 256), torch::kInt64);
        auto [x, y] = batchTensors(val.windows, idx);
        double l = 0;
        if (config.kind == "cvae") {
          l = cvae->loss(x, y, cvae->forward(x, y)).total.item<double>();
        } else {
          l = dlow->loss(cvae, x, y).total.item<double>();
        }
        loss_sum += l * idx.size(0);
        loss_n += idx.size(0);
      }
      validation["val_loss"] = loss_sum / loss_n;
      const bool metrics = config.metrics_every > 0 &&
                           ((epoch + 1) % config.metrics_every == 0 || epoch + 1 == config.epochs);
      if (metrics) {
        const int K = config.kind == "dlow" ? config.dlow.samples : config.metrics_samples;
        double div = 0, ade = 0, fde = 0;
        for (long lo = 0; lo < V; lo += 32) {
          auto idx = torch::arange(lo, std::min(V, lo + 32), torch::kInt64);
          auto [x, y] = batchTensors(val.windows, idx);
          const long B = idx.size(0);
          auto xk = x.unsqueeze(2).expand({-1, -1, K, -1}).reshape({P, B * K, D});
          torch::Tensor z;
          if (config.kind == "cvae") {
            z = torch::randn({cvae_options.latentSteps(), B * K, cvae_options.latent_dims});
          } else {
            auto [a, bb] = dlow->forward(x);
            z = dlow->latents(a, bb, torch::randn({a.size(0), B, a.size(3)}));
          }
          auto pred = cvae->decode(xk, cvae->encodePast(xk), z.to(device));  // [F, B*K, D]
          auto pk = pred.view({F, B, K, D}).permute({1, 2, 0, 3}).contiguous().to(torch::kCPU);
          auto gt = y.permute({1, 0, 2}).contiguous().to(torch::kCPU);
          for (long i = 0; i < B; ++i) {
            auto m =
                engine::sampleSetMetrics(pk[i].data_ptr<float>(), gt[i].data_ptr<float>(), K, F, D);
            div += m.diversity, ade += m.ade, fde += m.fde;
          }
        }
        validation["diversity"] = div / V;
        validation["ade"] = ade / V;
        validation["fde"] = fde / V;
        validation["metrics_samples"] = K;
      }
    }
    for (const auto& [k, v] : validation) row[k] = v;
    log_rows.push_back(row);
    if (lead) writeLog(config.out, log_rows);
    summary.last_validation = validation;
    if (progress && lead) {
      TrainProgress p = baseProgress(epoch, steps_per_epoch, sums, counted, lr);
      p.epoch_done = true;
      p.validation = validation;
      progress(p);
    }
    if ((epoch + 1) % config.checkpoint_every == 0 || epoch + 1 == config.epochs)
      MOJO_RETURN_IF_ERROR(saveCheckpoint(epoch + 1, 0));
  }
  // The final model (weights only) for sampling.
  Json final_meta = meta;
  final_meta.erase("resume_key");
  final_meta["epoch"] = config.epochs;
  final_meta["step"] = step;
  final_meta["validation"] = summary.last_validation;
  final_meta["complete"] = true;
  if (lead)
    MOJO_RETURN_IF_ERROR(saveModelFile(
        config.out + "/model.pt",
        final_meta.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace), modules()));
  if (group) group->barrier();  // no process leaves before the files are written
  summary.epochs_done = config.epochs;
  summary.steps = step;
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  return summary;
}

}  // namespace mojo::model
