// runTraining (model/training.h) as a Trainer: check the run folder, load the windows, build the
// networks, resume, then epochs of steps (each a global batch, split over the processes of a
// data-parallel group), validation, log and checkpoints. The order of every random draw is part of
// the contract (a resumed or data-parallel run equals an uninterrupted single process).
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numeric>
#include <optional>
#include <random>

#include "engine/io/file_io.h"
#include "engine/metrics/prediction_metrics.h"
#include "engine/motion/motion_dataset.h"
#include "model/body_size.h"
#include "model/checkpoint.h"
#include "model/cvae.h"
#include "model/distributed.h"
#include "model/dlow.h"
#include "model/dlow_neighbours.h"
#include "model/loaded_model.h"
#include "model/model_meta.h"
#include "model/source_weights.h"
#include "model/training.h"
#include "model/training_log.h"
#include "model/window_data.h"

namespace mojo::model {

using engine::Error;
using Json = nlohmann::json;

namespace {

std::string dumpJson(const Json& j) {
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

double lrAt(const TrainConfig& c, int epoch0) {
  const double decay = std::max(0, epoch0 - c.lr_fixed_epochs) /
                       static_cast<double>(c.epochs - c.lr_fixed_epochs + 1);
  return c.lr * (1.0 - decay);
}

// The config fields that must match for a resume (not threads, max_steps, out, device).
std::string resumeKey(const TrainConfig& c) {
  auto j = Json::parse(c.toJson());
  for (const char* k : {"threads", "max_steps", "out", "device", "checkpoint_every", "keep_every"})
    j.erase(k);
  // Fields added later leave the key of a run at their default unchanged (runs started before
  // them resume): use_shape_copies (2026-12-17; changes nothing on a dataset without copies).
  if (j.value("use_shape_copies", true)) j.erase("use_shape_copies");
  // kld_warmup_epochs (2026-12-24): out of the key while 0.
  if (j.value("kld_warmup_epochs", 0) == 0) j.erase("kld_warmup_epochs");
  // loop_locomotion_seconds (2026-12-24): out of the key while 0.
  if (j.value("loop_locomotion_seconds", 0.0) == 0) j.erase("loop_locomotion_seconds");
  // normalize_size (2026-12-25): out of the key while off.
  if (!j.value("normalize_size", false)) j.erase("normalize_size");
  // source_weights (2026-12-24): out of the key while empty; in its canonical form otherwise, so
  // that " */a/* = 0.250" resumes a run started with "*/a/*=0.25".
  if (j.value("source_weights", std::string()).empty()) {
    j.erase("source_weights");
  } else if (auto weights = parseSourceWeights(c.source_weights); weights.ok()) {
    j["source_weights"] = formatSourceWeights(*weights);
  }
  // dlow.neighbours and its radius and weight (2026-12-17): out of the key while off.
  if (j.contains("dlow") && j["dlow"].value("neighbours", 0) == 0)
    for (const char* k : {"neighbours", "neighbour_radius", "neighbour_weight"}) j["dlow"].erase(k);
  j.erase("world_size"), j.erase("rank"), j.erase("master");
  return dumpJson(j);
}

double secondsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// One optimisation step's outcome.
struct StepOutcome {
  std::map<std::string, double> terms;  // the loss terms of the global batch
  bool finite = true;                   // false: the batch was skipped (NaN or inf loss)
  bool stop_requested = false;          // the cancel flag of any process
};

class Trainer {
 public:
  Trainer(const TrainConfig& config, const std::function<void(const TrainProgress&)>& progress,
          const std::atomic<bool>* cancel)
      : config_(config), progress_(progress), cancel_(cancel) {}

  engine::Expected<TrainSummary> run();

 private:
  engine::Status setUpDevice();
  engine::Status checkRunFolder() const;
  engine::Status loadData();
  engine::Status checkCvaeNormalisation();
  engine::Status normalizeSizes(torch::Tensor* windows, std::vector<double>* scales) const;
  engine::Expected<CvaeOptions> cvaeOptions() const;
  engine::Status buildNetworks();
  Json metadata() const;
  engine::Status writeConfigJson() const;
  engine::Status resume();
  engine::Status saveCheckpoint(int epoch, long batch_in_epoch) const;
  engine::Status keepEpochModel(int epoch) const;
  Json weightsMeta(int epoch, bool complete) const;
  std::vector<std::pair<std::string, const torch::nn::Module*>> modules() const;
  std::pair<torch::Tensor, torch::Tensor> batchTensors(const torch::Tensor& windows,
                                                       const torch::Tensor& idx) const;
  TrainProgress baseProgress(int epoch, long batch_in_epoch, double lr) const;
  engine::Expected<bool> trainEpoch(int epoch, double lr);  // true: stopped (checkpointed)
  StepOutcome step(const std::vector<int64_t>& order, long b);
  bool allReduce(bool stop_requested);
  std::map<std::string, double> validate(int epoch);
  std::map<std::string, double> validationMetrics();
  engine::Status finishEpoch(int epoch, double lr);
  engine::Status writeFinalModel() const;

  const TrainConfig& config_;
  const std::function<void(const TrainProgress&)>& progress_;
  const std::atomic<bool>* cancel_;
  const std::chrono::steady_clock::time_point start_time_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point loop_start_;
  torch::Device device_{torch::kCPU};
  std::unique_ptr<ProcessGroup> group_;
  bool lead_ = true;  // rank 0: validates, logs and writes the run's files
  // Data.
  engine::MotionDataset dataset_;
  WindowData train_, val_;
  double size_reference_ = 0;  // median body size of the training windows (body_size.h), m
  std::optional<BodySizeMeasure> size_measure_;
  std::vector<double> val_scales_;  // normalize_size: each validation window's scale r
  Json cvae_size_reference_;        // kind dlow, normalize_size: the CVAE's size_reference
  bool random_windows_ = false;
  std::optional<WindowSampler> sampler_;
  WindowDrawOptions draw_;
  int D_ = 0, P_ = 0, F_ = 0;
  // Networks.
  CvaeOptions cvae_options_;
  Cvae cvae_{nullptr};
  Dlow dlow_{nullptr};
  std::vector<torch::Tensor> params_;
  std::unique_ptr<torch::optim::Adam> optimizer_;
  Json meta_;
  // Progress.
  TrainSummary summary_;
  int start_epoch_ = 0;
  long start_batch_ = 0, step_ = 0, N_ = 0, steps_per_epoch_ = 0;
  std::vector<std::map<std::string, double>> log_rows_;
  std::map<std::string, double> epoch_sums_;  // this epoch's loss terms so far
  long epoch_counted_ = 0, epoch_skipped_ = 0;
  double windows_done_ = 0;
};

engine::Status Trainer::setUpDevice() {
  if (config_.threads > 0) torch::set_num_threads(config_.threads);
  if (config_.device == "cuda") {
    if (!torch::cuda::is_available())
      return Error("train: --device cuda, but this LibTorch build has no usable CUDA device");
    device_ = torch::Device(torch::kCUDA);
  }
  if (config_.world_size > 1) {
    MOJO_ASSIGN_OR_RETURN(group_,
                          ProcessGroup::join(config_.master, config_.rank, config_.world_size,
                                             std::chrono::seconds(300)));
  }
  lead_ = config_.rank == 0;
  return engine::Status::Ok();
}

// The run folder is this run's: a checkpoint of another configuration, or files of a run without
// a checkpoint (or of the user's), are never replaced without force. Checked before anything is
// written.
engine::Status Trainer::checkRunFolder() const {
  const std::string ckpt_path = config_.out + "/checkpoint.pt";
  if (std::filesystem::exists(ckpt_path)) {
    auto text = readModelMeta(ckpt_path);
    auto saved = Json::parse(text.ok() ? *text : "", nullptr, false);
    if (saved.is_discarded() || saved.value("resume_key", "") != resumeKey(config_))
      return Error(config_.out +
                   " holds a checkpoint of a different configuration: use another "
                   "--out folder, or delete " +
                   ckpt_path + " to start afresh");
  } else if (!config_.force && lead_) {  // rank 0 writes the files (the others would race it)
    for (const char* f : {"config.json", "log.csv", "loss.svg", "model.pt", "model.json",
                          "latest_model.pt", "latest_model.json"})
      if (std::filesystem::exists(config_.out + "/" + f))
        return Error(config_.out + "/" + f +
                     " exists and the folder holds no checkpoint to resume: use another "
                     "--out folder, or --force to replace the run");
  }
  return engine::Status::Ok();
}

// The training windows (fixed, or a sampler drawing them anew every epoch) and the validation's.
engine::Status Trainer::loadData() {
  MOJO_ASSIGN_OR_RETURN(dataset_, engine::readMotionDataset(config_.dataset));
  MOJO_ASSIGN_OR_RETURN(train_, windowData(dataset_, config_.representation, config_.train_split,
                                           config_.use_mirrored));
  auto val_or = windowData(dataset_, config_.representation, config_.validation_split, false);
  if (val_or.ok()) val_ = *val_or;
  random_windows_ =
      config_.windows == "random" || (config_.windows == "auto" && dataset_.hasSequences());
  MOJO_ASSIGN_OR_RETURN(auto weights, parseSourceWeights(config_.source_weights));
  if (!weights.empty() && !random_windows_)
    return Error(config_.dataset +
                 ": source_weights weigh random windows, and the dataset holds no sequences "
                 "(made with --no-sequences or by an older mojo prepare): run mojo prepare again");
  if (random_windows_) {
    MOJO_ASSIGN_OR_RETURN(
        WindowSampler s,
        WindowSampler::create(dataset_, config_.representation, config_.train_split,
                              config_.use_mirrored, config_.use_shape_copies, weights,
                              config_.loop_locomotion_seconds));
    sampler_ = std::move(s);
    draw_.count = config_.windows_per_epoch > 0 ? config_.windows_per_epoch
                                                : static_cast<int>(train_.windows.size(0));
    if (draw_.count == 0)
      draw_.count = static_cast<int>(sampler_->validStarts(1.0) / sampler_->windowFrames()) + 1;
    draw_.min_scale = config_.time_scale_min;
    draw_.max_scale = config_.time_scale_max;
    MOJO_RETURN_IF_ERROR(draw_.validate());
  } else if (train_.windows.size(0) == 0) {
    return Error(config_.dataset + ": split '" + config_.train_split + "' holds no windows");
  }
  D_ = train_.dims, P_ = dataset_.past_frames, F_ = dataset_.future_frames;
  // The training bodies' size, recorded in the model files (inference scales histories to it).
  ModelInfo names_of;
  names_of.representation = config_.representation, names_of.marker_names = train_.marker_names;
  auto measure = bodySizeMeasure(sizePointNames(names_of));
  const bool from_cvae = config_.kind == "dlow" && config_.normalize_size;  // its CVAE's reference
  if (measure.ok() && !from_cvae && train_.windows.defined() && train_.windows.size(0) > 0) {
    const auto w = train_.windows.contiguous();
    std::vector<float> v(w.data_ptr<float>(), w.data_ptr<float>() + w.numel());
    auto size = medianHistorySize(*measure, v, static_cast<int>(w.size(0)),
                                  static_cast<int>(w.size(1)), P_);
    if (size.ok())
      size_reference_ = *size;
    else if (!config_.normalize_size)
      std::fprintf(stderr,
                   "mojo train: no body-size reference recorded (the model will not be size-"
                   "normalised): %s\n",
                   size.error().message().c_str());
    else
      return Error(config_.dataset +
                   ": normalize_size: the size reference is the median over the "
                   "fixed windows of split '" +
                   config_.train_split + "': " + size.error().message());
  }
  if (measure.ok()) size_measure_ = *measure;
  MOJO_RETURN_IF_ERROR(checkCvaeNormalisation());
  if (config_.normalize_size) {
    if (!measure.ok())
      return Error("normalize_size: " + measure.error().message() + " (representation '" +
                   config_.representation + "')");
    if (!(size_reference_ > 0))
      return Error(config_.dataset +
                   ": normalize_size: the size reference is the median over the "
                   "fixed windows of split '" +
                   config_.train_split + "', and it holds none (mojo prepare makes them)");
    // Fixed training windows once; random ones as each epoch draws them (trainEpoch).
    if (!random_windows_) MOJO_RETURN_IF_ERROR(normalizeSizes(&train_.windows, nullptr));
    if (val_.windows.defined() && val_.windows.size(0) > 0)
      MOJO_RETURN_IF_ERROR(normalizeSizes(&val_.windows, &val_scales_));
  }
  return engine::Status::Ok();
}

// Kind dlow: DLow samples the frozen CVAE's latents, so it sees windows as the CVAE was trained
// on them: normalize_size must match, and a normalised run takes the CVAE's size reference.
engine::Status Trainer::checkCvaeNormalisation() {
  if (config_.kind != "dlow") return engine::Status::Ok();
  MOJO_ASSIGN_OR_RETURN(std::string text, readModelMeta(config_.cvae_model));
  auto meta = Json::parse(text, nullptr, false);
  if (meta.is_discarded() || !meta.is_object())
    return Error(config_.cvae_model + ": not a trained CVAE model file");
  MOJO_ASSIGN_OR_RETURN(ModelMeta cvae_meta, parseModelMeta(text, config_.cvae_model));
  const bool cvae_normalised = cvae_meta.info.size_trained_normalized;
  if (cvae_normalised != config_.normalize_size)
    return Error(config_.cvae_model + ": the CVAE was trained with normalize_size " +
                 (cvae_normalised ? "true" : "false") + ", this config asks for " +
                 (config_.normalize_size ? "true" : "false") +
                 " (DLow must see the windows as its CVAE did)");
  if (cvae_normalised) {  // parseModelMeta checked size_reference.size_m
    size_reference_ = cvae_meta.info.size_reference;
    cvae_size_reference_ = meta["size_reference"];
    cvae_size_reference_["from_cvae"] = config_.cvae_model;
  }
  return engine::Status::Ok();
}

// Scales every window of `windows` [N, T, D] to the size reference (body_size.h); the scales r
// go to `scales` when given.
engine::Status Trainer::normalizeSizes(torch::Tensor* windows, std::vector<double>* scales) const {
  *windows = windows->to(torch::kCPU, torch::kFloat32).contiguous();
  MOJO_ASSIGN_OR_RETURN(
      auto r, normalizeWindowSizes(*size_measure_, size_reference_, windows->data_ptr<float>(),
                                   static_cast<std::size_t>(windows->numel()),
                                   static_cast<int>(windows->size(0)),
                                   static_cast<int>(windows->size(1)), P_));
  if (scales) *scales = std::move(r);
  return engine::Status::Ok();
}

// The CVAE's options: the variant's preset with the config's overrides, or (DLow) the frozen
// CVAE's, after checking it was trained on this representation and body.
engine::Expected<CvaeOptions> Trainer::cvaeOptions() const {
  if (config_.kind == "cvae") {
    MOJO_ASSIGN_OR_RETURN(CvaeOptions preset, CvaeOptions::preset(config_.variant, D_));
    auto overrides = Json::parse(config_.cvae_overrides);
    auto merged = Json::parse(preset.toJson());
    for (auto it = overrides.begin(); it != overrides.end(); ++it) merged[it.key()] = it.value();
    merged["input_dims"] = D_;
    merged["past_frames"] = P_;
    merged["future_frames"] = F_;
    return CvaeOptions::fromJson(dumpJson(merged));
  }
  MOJO_ASSIGN_OR_RETURN(std::string meta, readModelMeta(config_.cvae_model));
  auto cvae_meta = Json::parse(meta, nullptr, false);
  if (cvae_meta.is_discarded() || cvae_meta.value("kind", "") != "cvae")
    return Error(config_.cvae_model + ": not a trained CVAE model file");
  if (cvae_meta.value("representation", "") != config_.representation)
    return Error(config_.cvae_model + ": trained on '" + cvae_meta.value("representation", "") +
                 "', the config asks for '" + config_.representation + "'");
  if (cvae_meta.value("body_model_hash", "") != dataset_.body_model_hash)
    return Error(config_.cvae_model + ": trained on another body model (hash " +
                 cvae_meta.value("body_model_hash", "") + ", the dataset's is " +
                 dataset_.body_model_hash + ")");
  return CvaeOptions::fromJson(dumpJson(cvae_meta["cvae"]));
}

// The networks (initialised from the seed: the CVAE first, then DLow) and the optimizer of the
// trained one.
engine::Status Trainer::buildNetworks() {
  MOJO_ASSIGN_OR_RETURN(cvae_options_, cvaeOptions());
  torch::manual_seed(config_.seed);
  cvae_ = Cvae(cvae_options_);
  if (config_.kind == "cvae") {
    params_ = cvae_->parameters();
  } else {
    MOJO_RETURN_IF_ERROR(loadModelWeights(config_.cvae_model, "model", cvae_.get()));
    for (auto& p : cvae_->parameters()) p.set_requires_grad(false);
    MOJO_RETURN_IF_ERROR(config_.dlow.validate(cvae_options_));
    dlow_ = Dlow(config_.dlow, cvae_options_);
    dlow_->to(device_);
    params_ = dlow_->parameters();
  }
  cvae_->to(device_);
  optimizer_ = std::make_unique<torch::optim::Adam>(params_, torch::optim::AdamOptions(config_.lr));
  return engine::Status::Ok();
}

// Metadata of the files this run writes.
Json Trainer::metadata() const {
  Json meta = {{"format", "mojo-model"},
               {"version", 1},
               {"kind", config_.kind},
               {"cvae", Json::parse(cvae_options_.toJson())},
               {"representation", config_.representation},
               {"layout", train_.layout},
               {"marker_names", train_.marker_names},
               {"body_model", dataset_.body_model},
               {"body_model_hash", dataset_.body_model_hash},
               {"fps", dataset_.fps},
               {"past_frames", P_},
               {"future_frames", F_},
               {"config", Json::parse(config_.toJson())},
               {"resume_key", resumeKey(config_)},
               {"data",
                {{"dataset", config_.dataset},
                 {"windows", random_windows_ ? "random" : "fixed"},
                 {"train_windows", random_windows_ ? draw_.count : train_.windows.size(0)},
                 {"train_sequences", sampler_ ? sampler_->sequences() : 0},
                 {"train_valid_starts", sampler_ ? sampler_->validStarts(1.0) : 0},
                 {"train_looped_sequences", sampler_ ? sampler_->loopedSequences() : 0},
                 {"train_looped_frames", sampler_ ? sampler_->loopedFrames() : 0},
                 {"validation_windows", val_.windows.defined() ? val_.windows.size(0) : 0},
                 {"clips", train_.clips}}}};
  if (size_reference_ > 0)
    meta["size_reference"] = {{"size_m", size_reference_},
                              {"measure", "shanks + thighs + trunk, mean over the history"},
                              {"dataset", config_.dataset},
                              {"split", config_.train_split},
                              {"windows", train_.windows.size(0)},
                              {"made_by", "mojo train"}};
  if (size_reference_ > 0 && config_.normalize_size)
    meta["size_reference"]["trained_normalized"] = true;
  // A DLow network sees the windows as its CVAE did: the CVAE's reference, as it records it.
  if (!cvae_size_reference_.is_null()) meta["size_reference"] = cvae_size_reference_;
  if (sampler_ && config_.loop_locomotion_seconds > 0)
    meta["data"]["train_looped_clips"] = sampler_->loopedClips();
  if (sampler_ && !sampler_->sourceShares().empty()) {
    Json shares = Json::array();
    for (const auto& s : sampler_->sourceShares())
      shares.push_back({{"pattern", s.weight.pattern},
                        {"weight", s.weight.weight},
                        {"sequences", s.sequences},
                        {"frames", s.frames},
                        {"share", s.share}});
    meta["data"]["source_weights"] = shares;
  }
  if (config_.kind == "dlow") meta["dlow"] = Json::parse(config_.dlow.toJson());
  return meta;
}

engine::Status Trainer::writeConfigJson() const {
  std::error_code ec;
  std::filesystem::create_directories(config_.out, ec);
  if (ec) return Error(config_.out + ": cannot create the run folder: " + ec.message());
  if (!lead_) return engine::Status::Ok();
  Json summary = meta_;
  summary.erase("resume_key");
  return engine::writeFileAtomic(
      config_.out + "/config.json",
      summary.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
}

std::vector<std::pair<std::string, const torch::nn::Module*>> Trainer::modules() const {
  std::vector<std::pair<std::string, const torch::nn::Module*>> m;
  if (config_.kind == "cvae") {
    m.emplace_back("model", cvae_.get());
  } else {
    m.emplace_back("model", dlow_.get());
    m.emplace_back("cvae", cvae_.get());
  }
  return m;
}

// From the run folder's checkpoint, if any: weights, Adam state, position and the interrupted
// epoch's running sums (so its log row equals an uninterrupted run's).
engine::Status Trainer::resume() {
  summary_.train_windows = random_windows_ ? draw_.count : static_cast<int>(train_.windows.size(0));
  if (sampler_) {
    summary_.looped_sequences = sampler_->loopedSequences();
    summary_.looped_frames = sampler_->loopedFrames();
  }
  summary_.validation_windows = val_.windows.defined() ? static_cast<int>(val_.windows.size(0)) : 0;
  const std::string ckpt = config_.out + "/checkpoint.pt";
  if (std::filesystem::exists(ckpt)) {
    MOJO_ASSIGN_OR_RETURN(std::string text, readModelMeta(ckpt));
    auto saved = Json::parse(text, nullptr, false);
    if (saved.is_discarded() || saved.value("resume_key", "") != resumeKey(config_))
      return Error(config_.out +
                   " holds a checkpoint of a different configuration: use another "
                   "--out folder, or delete " +
                   ckpt + " to start afresh");
    torch::nn::Module* trained = config_.kind == "cvae"
                                     ? static_cast<torch::nn::Module*>(cvae_.get())
                                     : static_cast<torch::nn::Module*>(dlow_.get());
    MOJO_RETURN_IF_ERROR(loadModelWeights(ckpt, "model", trained, optimizer_.get()));
    start_epoch_ = saved.value("epoch", 0);
    start_batch_ = saved.value("batch_in_epoch", 0L);
    if (saved.contains("epoch_sums"))
      epoch_sums_ = saved["epoch_sums"].get<std::map<std::string, double>>();
    epoch_counted_ = saved.value("epoch_counted", 0L);
    epoch_skipped_ = saved.value("epoch_skipped", 0L);
    step_ = saved.value("step", 0L);
    for (const auto& r : saved.value("log", Json::array()))
      log_rows_.push_back(r.get<std::map<std::string, double>>());
    summary_.resumed = true;
  }
  // Every process starts from rank 0's weights (equal by the seed already; this makes sure).
  if (group_) group_->broadcast(params_);
  return engine::Status::Ok();
}

engine::Status Trainer::saveCheckpoint(int epoch, long batch_in_epoch) const {
  if (!lead_) return engine::Status::Ok();
  Json m = meta_;
  m["epoch"] = epoch;
  m["batch_in_epoch"] = batch_in_epoch;
  m["step"] = step_;
  m["epoch_sums"] = epoch_sums_;
  m["epoch_counted"] = epoch_counted_;
  m["epoch_skipped"] = epoch_skipped_;
  m["log"] = log_rows_;
  MOJO_RETURN_IF_ERROR(
      saveModelFile(config_.out + "/checkpoint.pt", dumpJson(m), modules(), optimizer_.get()));
  // The same weights without the optimizer state, usable for sampling before the run ends.
  return saveModelFile(config_.out + "/latest_model.pt", dumpJson(weightsMeta(epoch, false)),
                       modules());
}

// x [P, B, D] and y [F, B, D] of the windows idx.
std::pair<torch::Tensor, torch::Tensor> Trainer::batchTensors(const torch::Tensor& windows,
                                                              const torch::Tensor& idx) const {
  auto w = windows.index_select(0, idx).to(device_);                 // [B, T, D]
  auto x = w.slice(1, 0, P_).permute({1, 0, 2}).contiguous();        // [P, B, D]
  auto y = w.slice(1, P_, P_ + F_).permute({1, 0, 2}).contiguous();  // [F, B, D]
  return std::make_pair(x, y);
}

// The fields every progress report shares; the running means of this epoch's loss terms.
TrainProgress Trainer::baseProgress(int epoch, long batch_in_epoch, double lr) const {
  TrainProgress p;
  p.epoch = epoch + 1;
  p.epochs = config_.epochs;
  p.step = step_;
  p.steps_per_epoch = steps_per_epoch_;
  p.batch_in_epoch = batch_in_epoch;
  for (const auto& [k, v] : epoch_sums_) p.terms[k] = v / std::max(1L, epoch_counted_);
  p.lr = lr;
  return p;
}

// The epoch's windows in a shuffled order, then its steps; true when asked to stop (the
// checkpoint is written).
engine::Expected<bool> Trainer::trainEpoch(int epoch, double lr) {
  for (auto& group : optimizer_->param_groups())
    static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
  if (sampler_) {
    // This epoch's windows: a function of the seed and the epoch (so a resume draws the same).
    MOJO_ASSIGN_OR_RETURN(train_.windows,
                          sampler_->draw(draw_, config_.seed * 2654435761ull + 104729ull * epoch));
    if (config_.normalize_size) MOJO_RETURN_IF_ERROR(normalizeSizes(&train_.windows, nullptr));
  }
  std::vector<int64_t> order(N_);
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(config_.seed * 1000003ull + static_cast<unsigned long>(epoch));
  std::shuffle(order.begin(), order.end(), rng);
  if (!(epoch == start_epoch_ && start_batch_ > 0))
    epoch_sums_.clear(), epoch_counted_ = 0, epoch_skipped_ = 0;
  config_.kind == "cvae" ? cvae_->train() : dlow_->train();
  for (long b = epoch == start_epoch_ ? start_batch_ : 0; b < steps_per_epoch_; ++b) {
    const StepOutcome outcome = step(order, b);
    if (!outcome.finite) {
      ++epoch_skipped_;  // NaN batches are skipped (docs/method.md section 3)
    } else {
      optimizer_->step();
      for (const auto& [k, v] : outcome.terms) epoch_sums_[k] += v;
      ++epoch_counted_;
    }
    ++step_;
    const long lo = b * config_.batch, hi = std::min(N_, lo + config_.batch);
    windows_done_ += static_cast<double>(hi - lo);
    if (progress_ && lead_) {
      const double elapsed = secondsSince(loop_start_);
      TrainProgress p = baseProgress(epoch, b + 1, lr);
      p.windows_per_second = windows_done_ / std::max(elapsed, 1e-9);
      const long remaining = steps_per_epoch_ * config_.epochs - step_;
      p.eta_seconds = remaining * elapsed / std::max(1.0, windows_done_ / config_.batch);
      progress_(p);
    }
    if (outcome.stop_requested || (config_.max_steps > 0 && step_ >= config_.max_steps)) {
      MOJO_RETURN_IF_ERROR(saveCheckpoint(epoch, b + 1));
      summary_.interrupted = true;
      summary_.steps = step_;
      summary_.epochs_done = epoch;
      return true;
    }
  }
  return false;
}

// Batch b of the epoch's order: the loss of this process's share of the global batch, its
// gradients (summed over the processes), not yet applied.
StepOutcome Trainer::step(const std::vector<int64_t>& order, long b) {
  const long lo = b * config_.batch, hi = std::min(N_, lo + config_.batch), global = hi - lo;
  // This process's share [slo, shi) of the global batch [lo, hi); a process with no windows (a
  // last batch smaller than the group) runs one window at weight 0.
  long slo = lo, shi = hi;
  BatchShard shard;
  if (group_) {
    const long W = group_->size(), r = group_->rank();
    slo = lo + global * r / W, shi = lo + global * (r + 1) / W;
    shard.global_batch = static_cast<double>(global);
    shard.fraction = static_cast<double>(shi - slo) / global;
    shard.sum = [this](std::vector<double>* v) { group_->sum(v); };
    if (shi == slo) slo = lo, shi = lo + 1;
  }
  auto idx = torch::from_blob(const_cast<int64_t*>(order.data()) + slo, {shi - slo}, torch::kInt64)
                 .clone();
  auto [x, y] = batchTensors(train_.windows, idx);
  torch::manual_seed(config_.seed * 7919ull + static_cast<unsigned long>(step_));
  optimizer_->zero_grad();
  StepOutcome out;
  torch::Tensor total;
  if (config_.kind == "cvae") {
    // The noise of the global batch, this share's slice of it (as one process draws it).
    torch::Tensor eps;
    if (group_)
      eps = torch::randn({cvae_options_.latentSteps(), global, cvae_options_.latent_dims})
                .slice(1, slo - lo, shi - lo);
    auto fwd = cvae_->forward(x, y, eps);
    // KL warm-up (TrainConfig::kld_warmup_epochs): a function of the step, so resumes stay exact.
    auto t = cvae_->loss(x, y, fwd, group_ ? &shard : nullptr,
                         kldWarmupScale(config_, step_, steps_per_epoch_));
    total = t.total;
    out.terms = {{"total", t.total_value},
                 {"reconstruction", t.reconstruction},
                 {"velocity", t.velocity},
                 {"first_frame", t.first_frame},
                 {"kld", t.kld}};
  } else {
    torch::Tensor eps, high;
    if (group_) {
      const long Lb = config_.dlow.bands, K = config_.dlow.samples, Ld = cvae_options_.latent_dims,
                 rest = cvae_options_.latentSteps() - Lb;
      eps = torch::randn({Lb, global, Ld}).slice(1, slo - lo, shi - lo);
      if (rest > 0)
        high = torch::randn({rest, global * K, Ld}).slice(1, (slo - lo) * K, (shi - lo) * K);
    }
    // Neighbour futures among this epoch's training windows (DlowOptions::neighbours).
    DlowNeighbours nb;
    const DlowNeighbours* neighbours = nullptr;
    if (config_.dlow.neighbours > 0) {
      nb = findNeighbours(train_.windows, idx, P_, F_, config_.dlow.neighbours,
                          config_.dlow.neighbour_radius);
      nb.futures = nb.futures.to(device_), nb.mask = nb.mask.to(device_);
      neighbours = &nb;
    }
    auto t = dlow_->loss(cvae_, x, y, group_ ? &shard : nullptr, eps, high, neighbours);
    total = t.total;
    out.terms = {{"total", t.total_value},
                 {"kl", t.kl},
                 {"diversity", t.diversity},
                 {"reconstruction", t.reconstruction}};
    if (config_.dlow.neighbours > 0) out.terms["neighbours"] = t.neighbours;
  }
  // The total is the global batch's: every process decides alike.
  out.finite = std::isfinite(out.terms["total"]);
  if (out.finite) total.backward();
  out.stop_requested = allReduce(cancel_ && cancel_->load());
  return out;
}

// One sum over the processes: every gradient, and whether any was asked to stop.
bool Trainer::allReduce(bool stop_requested) {
  if (!group_) return stop_requested;
  std::vector<torch::Tensor> flat;
  for (auto& p : params_)
    flat.push_back(p.grad().defined() ? p.grad().reshape({-1})
                                      : torch::zeros({p.numel()}, p.options()));
  flat.push_back(torch::full({1}, stop_requested ? 1.0f : 0.0f));
  auto all = torch::cat(flat);
  group_->sum(&all);
  long at = 0;
  for (auto& p : params_) {
    if (p.grad().defined()) p.mutable_grad().copy_(all.slice(0, at, at + p.numel()).view_as(p));
    at += p.numel();
  }
  return all[at].item<float>() > 0;
}

// The loss on the validation windows, and sampling metrics every metrics_every epochs (rank 0).
std::map<std::string, double> Trainer::validate(int epoch) {
  std::map<std::string, double> validation;
  if (!lead_ || !val_.windows.defined() || val_.windows.size(0) == 0) return validation;
  torch::NoGradGuard no_grad;
  cvae_->eval();
  if (dlow_) dlow_->eval();
  torch::manual_seed(config_.seed + 17);
  const long V = val_.windows.size(0);
  double loss_sum = 0;
  long loss_n = 0;
  for (long lo = 0; lo < V; lo += 256) {
    auto idx = torch::arange(lo, std::min(V, lo + 256), torch::kInt64);
    auto [x, y] = batchTensors(val_.windows, idx);
    const double l = config_.kind == "cvae"
                         ? cvae_->loss(x, y, cvae_->forward(x, y)).total.item<double>()
                         : dlow_->loss(cvae_, x, y).total.item<double>();
    loss_sum += l * idx.size(0);
    loss_n += idx.size(0);
  }
  validation["val_loss"] = loss_sum / loss_n;
  const bool metrics = config_.metrics_every > 0 &&
                       ((epoch + 1) % config_.metrics_every == 0 || epoch + 1 == config_.epochs);
  if (metrics)
    for (const auto& [k, v] : validationMetrics()) validation[k] = v;
  return validation;
}

// Diversity, ADE and FDE of K samples (DLow: its K) on every validation window.
std::map<std::string, double> Trainer::validationMetrics() {
  const long V = val_.windows.size(0);
  const int K = config_.kind == "dlow" ? config_.dlow.samples : config_.metrics_samples;
  double div = 0, ade = 0, fde = 0;
  for (long lo = 0; lo < V; lo += 32) {
    auto idx = torch::arange(lo, std::min(V, lo + 32), torch::kInt64);
    auto [x, y] = batchTensors(val_.windows, idx);
    const long B = idx.size(0);
    auto xk = x.unsqueeze(2).expand({-1, -1, K, -1}).reshape({P_, B * K, D_});
    torch::Tensor z;
    if (config_.kind == "cvae") {
      z = torch::randn({cvae_options_.latentSteps(), B * K, cvae_options_.latent_dims});
    } else {
      auto [a, bb] = dlow_->forward(x);
      z = dlow_->latents(a, bb, torch::randn({a.size(0), B, a.size(3)}));
    }
    auto pred = cvae_->decode(xk, cvae_->encodePast(xk), z.to(device_));  // [F, B*K, D]
    auto pk = pred.view({F_, B, K, D_}).permute({1, 2, 0, 3}).contiguous().to(torch::kCPU);
    auto gt = y.permute({1, 0, 2}).contiguous().to(torch::kCPU);
    for (long i = 0; i < B; ++i) {
      auto m =
          engine::sampleSetMetrics(pk[i].data_ptr<float>(), gt[i].data_ptr<float>(), K, F_, D_);
      // normalize_size: back in the recording's metres (the metrics scale with the body).
      const double r = val_scales_.empty() ? 1.0 : val_scales_[static_cast<std::size_t>(lo + i)];
      div += m.diversity / r, ade += m.ade / r, fde += m.fde / r;
    }
  }
  return {{"diversity", div / V}, {"ade", ade / V}, {"fde", fde / V}, {"metrics_samples", K}};
}

// The epoch's log row (training means, validation), the progress report and the checkpoint.
engine::Status Trainer::finishEpoch(int epoch, double lr) {
  std::map<std::string, double> row = {{"epoch", epoch + 1.0}, {"step", double(step_)}, {"lr", lr}};
  for (const auto& [k, v] : epoch_sums_) row["train_" + k] = v / std::max(1L, epoch_counted_);
  if (epoch_skipped_) row["nan_batches"] = double(epoch_skipped_);
  row["windows_per_second"] = windows_done_ / std::max(1e-9, secondsSince(loop_start_));
  const std::map<std::string, double> validation = validate(epoch);
  for (const auto& [k, v] : validation) row[k] = v;
  log_rows_.push_back(row);
  if (lead_) writeTrainingLog(config_.out, log_rows_);
  summary_.last_validation = validation;
  if (progress_ && lead_) {
    TrainProgress p = baseProgress(epoch, steps_per_epoch_, lr);
    p.epoch_done = true;
    p.validation = validation;
    progress_(p);
  }
  if ((epoch + 1) % config_.checkpoint_every == 0 || epoch + 1 == config_.epochs)
    MOJO_RETURN_IF_ERROR(saveCheckpoint(epoch + 1, 0));
  if (config_.keep_every > 0 && (epoch + 1) % config_.keep_every == 0 && lead_)
    MOJO_RETURN_IF_ERROR(keepEpochModel(epoch + 1));
  return engine::Status::Ok();
}

// OUT/epochs/epoch_N.pt: this epoch's weights, as latest_model.pt holds them.
engine::Status Trainer::keepEpochModel(int epoch) const {
  std::error_code ec;
  std::filesystem::create_directories(config_.out + "/epochs", ec);
  if (ec) return Error(config_.out + "/epochs: " + ec.message());
  return saveModelFile(config_.out + "/epochs/epoch_" + std::to_string(epoch) + ".pt",
                       dumpJson(weightsMeta(epoch, epoch == config_.epochs)), modules());
}

// The metadata of a weights-only model file (latest, kept epoch, final): no resume key.
Json Trainer::weightsMeta(int epoch, bool complete) const {
  Json m = meta_;
  m.erase("resume_key");
  m["epoch"] = epoch;
  m["step"] = step_;
  m["validation"] = summary_.last_validation;
  m["complete"] = complete;
  return m;
}

// The final model (weights only) for sampling.
engine::Status Trainer::writeFinalModel() const {
  if (!lead_) return engine::Status::Ok();
  return saveModelFile(config_.out + "/model.pt", dumpJson(weightsMeta(config_.epochs, true)),
                       modules());
}

engine::Expected<TrainSummary> Trainer::run() {
  MOJO_RETURN_IF_ERROR(config_.validate());
  MOJO_RETURN_IF_ERROR(setUpDevice());
  MOJO_RETURN_IF_ERROR(checkRunFolder());
  MOJO_RETURN_IF_ERROR(loadData());
  MOJO_RETURN_IF_ERROR(buildNetworks());
  meta_ = metadata();
  MOJO_RETURN_IF_ERROR(writeConfigJson());
  MOJO_RETURN_IF_ERROR(resume());
  N_ = summary_.train_windows;
  steps_per_epoch_ = (N_ + config_.batch - 1) / config_.batch;
  loop_start_ = std::chrono::steady_clock::now();
  for (int epoch = start_epoch_; epoch < config_.epochs; ++epoch) {
    const double lr = lrAt(config_, epoch);
    MOJO_ASSIGN_OR_RETURN(bool stopped, trainEpoch(epoch, lr));
    if (stopped) {
      summary_.seconds = secondsSince(start_time_);
      return summary_;
    }
    MOJO_RETURN_IF_ERROR(finishEpoch(epoch, lr));
  }
  MOJO_RETURN_IF_ERROR(writeFinalModel());
  if (group_) group_->barrier();  // no process leaves before the files are written
  summary_.epochs_done = config_.epochs;
  summary_.steps = step_;
  summary_.seconds = secondsSince(start_time_);
  return summary_;
}

}  // namespace

engine::Expected<TrainSummary> runTraining(
    const TrainConfig& config, const std::function<void(const TrainProgress&)>& progress,
    const std::atomic<bool>* cancel) {
  Trainer trainer(config, progress, cancel);
  return trainer.run();
}

}  // namespace mojo::model
