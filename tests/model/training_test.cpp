// Training runs on a tiny dataset the test makes: the loss goes down, an interrupted and resumed
// run ends with exactly the weights of an uninterrupted one, and bad configs are refused.
#include "model/training.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/body/smpl_skeleton.h"
#include "engine/io/file_io.h"
#include "engine/motion/motion_dataset.h"
#include "model/body_size.h"
#include "model/checkpoint.h"
#include "model/cvae.h"
#include "model/dlow.h"
#include "model/loaded_model.h"
#include "model/sampler.h"
#include "tests/test_util.h"

namespace mojo::model {
namespace {

// The joints' values of window w at frame t (22 joints x 3 on a line through the origin).
float tinyJoint(int w, int t, int k) {
  const double phase = 0.37 * w, speed = 0.3 + 0.05 * (w % 5);
  return float(0.01 * k * std::sin(phase + speed * t));
}

// 24 training and 6 validation windows of 8 frames (3 + 5) of two markers moving on circles.
// Each of `joint_scales` (one a window) multiplies the windows' joints in turn, rounded to float
// after each, as the trainer scales them.
void writeTinyDataset(const std::string& path, bool sequences = false,
                      const std::vector<std::vector<double>>& joint_scales = {}) {
  engine::MotionDataset d;
  d.body_model = "tiny";
  d.body_model_hash = "00";
  d.num_joints = 1;
  d.num_shapes = 1;
  d.fps = 15;
  d.past_frames = 3;
  d.future_frames = 5;
  d.stride = 8;
  d.layouts = {{"L", {"A", "B"}}};
  for (int j = 0; j < 22; ++j) d.joint_names.push_back("j" + std::to_string(j));
  d.clips.resize(2);
  d.clips[0].path = "train.bvh", d.clips[0].split = "train";
  d.clips[1].path = "val.bvh", d.clips[1].split = "validation";
  const int N = 30, T = 8;
  d.markers.resize(1);
  for (int w = 0; w < N; ++w) {
    const double phase = 0.37 * w, speed = 0.3 + 0.05 * (w % 5);
    for (int t = 0; t < T; ++t) {
      const double a = phase + speed * t;
      const float v[6] = {float(std::cos(a)),           float(std::sin(a)),       0.5f,
                          float(0.5 * std::cos(2 * a)), float(0.5 * std::sin(a)), 1.0f};
      d.markers[0].insert(d.markers[0].end(), v, v + 6);
      for (int k = 0; k < 66; ++k) {
        float x = tinyJoint(w, t, k);
        for (const auto& scales : joint_scales) x = static_cast<float>(x * scales[w]);
        d.joints.push_back(x);
      }
      d.trans.insert(d.trans.end(), {0, 0, 0});
      d.poses.insert(d.poses.end(), {0, 0, 0});
    }
    d.canonical_rotation.insert(d.canonical_rotation.end(), {1, 0, 0, 0, 1, 0, 0, 0, 1});
    d.canonical_origin.insert(d.canonical_origin.end(), {0, 0, 0});
    d.betas.push_back(0);
    const bool val = w >= 24;
    d.window_clip.push_back(val ? 1 : 0);
    d.window_start.push_back(w * 8);
    d.window_source_frames.insert(d.window_source_frames.end(), {w * 8, w * 8 + 7});
    d.window_split.push_back(val ? 1 : 0);
    d.window_mirrored.push_back(0);
    d.window_max_jump.push_back(0.1f);
    d.window_max_accel.push_back(0.01f);
  }
  if (sequences) {
    // One training sequence of 120 frames (markers on circles, hips across x) and its mirror.
    d.sequence_markers.resize(1);
    for (int copy = 0; copy < 2; ++copy) {
      engine::MotionDataset::Sequence q;
      q.first = d.sequenceFrames(), q.frames = 120, q.clip = 0, q.split = 0;
      q.mirrored = copy == 1;
      for (int f = 0; f < 120; ++f) {
        const double a = 0.3 * f * (copy ? -1 : 1);
        const float v[6] = {float(std::cos(a)),           float(std::sin(a)),       0.5f,
                            float(0.5 * std::cos(2 * a)), float(0.5 * std::sin(a)), 1.0f};
        d.sequence_markers[0].insert(d.sequence_markers[0].end(), v, v + 6);
        for (int j = 0; j < 22; ++j) {
          const float x = j == 1 ? -0.1f : j == 2 ? 0.1f : 0.f;
          d.sequence_joints.insert(d.sequence_joints.end(), {x, 0.01f * f, 0.9f});
        }
        d.sequence_glitch.push_back(0);
      }
      d.sequences.push_back(q);
    }
  }
  ASSERT_TRUE(engine::writeMotionDataset(d, path).ok());
}

TrainConfig tinyConfig(const test::TempDir& dir, const std::string& out) {
  TrainConfig c;
  c.dataset = dir.file("tiny.npz");
  c.representation = "L";
  c.cvae_overrides =
      R"({"hidden": 16, "encoder_mlp": [16], "decoder_mlp": [16], "latent_dims": 4})";
  c.epochs = 4;
  c.lr_fixed_epochs = 2;
  c.batch = 8;
  c.lr = 3e-3;
  c.threads = 1;
  c.metrics_every = 2;
  c.metrics_samples = 5;
  c.out = dir.file(out);
  return c;
}

// A tiny DLow run on the CVAE of `cvae` (trained by tinyConfig), written to `out`.
TrainConfig tinyDlowConfig(const test::TempDir& dir, const TrainConfig& cvae,
                           const std::string& out) {
  TrainConfig q = tinyConfig(dir, out);
  q.kind = "dlow";
  q.cvae_model = cvae.out + "/model.pt";
  q.dlow.bands = 2, q.dlow.samples = 4, q.dlow.hidden = 8, q.dlow.mlp = {16, 8};
  return q;
}

// A run's log.csv: one map per row, column -> value as written ("" where a row has none).
std::vector<std::map<std::string, std::string>> readLogCsv(const std::string& path) {
  std::ifstream in(path);
  std::string header, line;
  std::getline(in, header);
  std::vector<std::string> cols;
  std::stringstream hs(header);
  for (std::string c; std::getline(hs, c, ',');) cols.push_back(c);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::map<std::string, std::string> row;
    std::size_t i = 0;
    for (std::string v; std::getline(ls, v, ',') && i < cols.size(); ++i) row[cols[i]] = v;
    rows.push_back(row);
  }
  return rows;
}

std::vector<torch::Tensor> weightsOf(const std::string& model_file) {
  auto meta = nlohmann::json::parse(*readModelMeta(model_file));
  Cvae m(*CvaeOptions::fromJson(meta["cvae"].dump()));
  EXPECT_TRUE(loadModelWeights(model_file, "model", m.get()).ok());
  return m->parameters();
}

// `a` (finished) run again into `out`, stopped after 4 steps and resumed: the same weights.
void expectResumesExactly(const TrainConfig& a, const std::string& out) {
  TrainConfig b = a;
  b.out = out;
  b.max_steps = 4;
  ASSERT_TRUE(runTraining(b).ok());
  b.max_steps = 0;
  auto sb = runTraining(b);
  ASSERT_TRUE(sb.ok()) << sb.error().message();
  EXPECT_TRUE(sb->resumed);
  const auto wa = weightsOf(a.out + "/model.pt"), wb = weightsOf(b.out + "/model.pt");
  ASSERT_EQ(wa.size(), wb.size());
  for (std::size_t i = 0; i < wa.size(); ++i) EXPECT_TRUE(torch::equal(wa[i], wb[i])) << i;
}

// A run folder holding another run's files or the user's (no checkpoint) is refused before
// anything is written, and replaced only with force; a checkpoint of another configuration
// is refused even with force, and nothing in the folder changes.
TEST(Training, ForeignRunFoldersAreNeverReplacedWithoutForce) {
  test::TempDir dir;
  writeTinyDataset(dir.file("tiny.npz"));
  TrainConfig c = tinyConfig(dir, "run");
  c.epochs = 1, c.lr_fixed_epochs = 1;
  test::writeFile(c.out + "/config.json", "{\"mine\": true}");
  auto refused = runTraining(c);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message().find("--force"), std::string::npos)
      << refused.error().message();
  EXPECT_EQ(*engine::readFile(c.out + "/config.json"), "{\"mine\": true}");
  EXPECT_FALSE(std::filesystem::exists(c.out + "/log.csv"));
  c.force = true;
  ASSERT_TRUE(runTraining(c).ok());
  EXPECT_TRUE(std::filesystem::exists(c.out + "/model.pt"));
  const std::string before = *engine::readFile(c.out + "/config.json");
  TrainConfig other = c;
  other.lr = 1e-2;  // another configuration: its checkpoint is not this run's
  auto clash = runTraining(other);
  ASSERT_FALSE(clash.ok());
  EXPECT_NE(clash.error().message().find("different configuration"), std::string::npos);
  EXPECT_EQ(*engine::readFile(c.out + "/config.json"), before);
}

TEST(Training, LossGoesDownAndFilesAreWritten) {
  test::TempDir dir;
  writeTinyDataset(dir.file("tiny.npz"));
  TrainConfig c = tinyConfig(dir, "run");
  c.epochs = 30;
  c.lr_fixed_epochs = 20;
  std::vector<double> losses;
  auto s = runTraining(c, [&](const TrainProgress& p) {
    if (p.epoch_done) losses.push_back(p.terms.at("reconstruction"));
  });
  ASSERT_TRUE(s.ok()) << s.error().message();
  EXPECT_EQ(s->train_windows, 24);
  EXPECT_EQ(s->validation_windows, 6);
  ASSERT_EQ(losses.size(), 30u);
  EXPECT_LT(losses.back(), 0.5 * losses.front());
  EXPECT_TRUE(s->last_validation.count("ade"));
  for (const char* f : {"config.json", "log.csv", "loss.svg", "checkpoint.pt", "checkpoint.json",
                        "model.pt", "model.json"})
    EXPECT_TRUE(std::filesystem::exists(c.out + "/" + f)) << f;
  std::ifstream log(c.out + "/log.csv");
  std::string header;
  std::getline(log, header);
  EXPECT_EQ(header.rfind("epoch,step,lr,", 0), 0u) << header;
  EXPECT_NE(header.find("val_loss"), std::string::npos);
}

TEST(Training, InterruptedAndResumedEqualsUninterrupted) {
  test::TempDir dir;
  writeTinyDataset(dir.file("tiny.npz"));
  TrainConfig a = tinyConfig(dir, "a");
  a.keep_every = 2;  // epochs/epoch_2.pt and epoch_4.pt
  ASSERT_TRUE(runTraining(a).ok());
  TrainConfig b = tinyConfig(dir, "b");
  b.max_steps = 5;  // 3 steps per epoch: stops inside epoch 2
  auto first = runTraining(b);
  ASSERT_TRUE(first.ok()) << first.error().message();
  EXPECT_TRUE(first->interrupted);
  EXPECT_FALSE(std::filesystem::exists(b.out + "/model.pt"));
  b.max_steps = 0;
  b.keep_every = 2;  // changes nothing trained: the checkpoint still resumes
  auto second = runTraining(b);
  ASSERT_TRUE(second.ok()) << second.error().message();
  EXPECT_TRUE(second->resumed);
  EXPECT_EQ(second->steps, 12);
  auto wa = weightsOf(a.out + "/model.pt"), wb = weightsOf(b.out + "/model.pt");
  ASSERT_EQ(wa.size(), wb.size());
  for (std::size_t i = 0; i < wa.size(); ++i) EXPECT_TRUE(torch::equal(wa[i], wb[i])) << i;
  // The kept epochs: the last is the final model; epoch 2 is the same in both runs.
  EXPECT_FALSE(std::filesystem::exists(a.out + "/epochs/epoch_1.pt"));
  const auto a4 = weightsOf(a.out + "/epochs/epoch_4.pt");
  ASSERT_EQ(a4.size(), wa.size());
  for (std::size_t i = 0; i < wa.size(); ++i) EXPECT_TRUE(torch::equal(wa[i], a4[i])) << i;
  const auto a2 = weightsOf(a.out + "/epochs/epoch_2.pt"),
             b2 = weightsOf(b.out + "/epochs/epoch_2.pt");
  ASSERT_EQ(a2.size(), b2.size());
  bool moved = false;
  for (std::size_t i = 0; i < a2.size(); ++i) {
    EXPECT_TRUE(torch::equal(a2[i], b2[i])) << i;
    moved = moved || !torch::equal(a2[i], wa[i]);
  }
  EXPECT_TRUE(moved);  // epoch 2's weights are not the final ones
  // And the same log: the interrupted epoch's row averages all its batches (timings aside).
  auto table = [](const std::string& path) {
    std::vector<std::string> rows;
    for (const auto& row : readLogCsv(path)) {
      std::string kept;
      for (const auto& [column, value] : row)
        if (column != "windows_per_second") kept += column + "=" + value + ",";
      rows.push_back(kept);
    }
    return rows;
  };
  const auto la = table(a.out + "/log.csv"), lb = table(b.out + "/log.csv");
  ASSERT_EQ(la.size(), 4u);
  EXPECT_EQ(la, lb);
  // A different config on the same folder is refused.
  TrainConfig c = b;
  c.lr = 1e-3;
  auto refused = runTraining(c);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message().find("different configuration"), std::string::npos);
}

TEST(Training, RandomWindowsFromSequencesResumeExactly) {
  test::TempDir dir;
  writeTinyDataset(dir.file("tiny.npz"), true);
  TrainConfig a = tinyConfig(dir, "a");
  a.windows = "random";
  a.windows_per_epoch = 20;
  a.time_scale_min = 0.8, a.time_scale_max = 1.25;
  auto sa = runTraining(a);
  ASSERT_TRUE(sa.ok()) << sa.error().message();
  EXPECT_EQ(sa->train_windows, 20);
  auto meta = nlohmann::json::parse(*readModelMeta(a.out + "/model.pt"));
  EXPECT_EQ(meta["data"]["windows"], "random");
  EXPECT_EQ(meta["data"]["train_sequences"], 2);
  expectResumesExactly(a, dir.file("b"));  // 3 steps per epoch: stops inside epoch 2
  // "auto" draws random windows when the dataset has sequences, and fixed ones otherwise.
  TrainConfig c = tinyConfig(dir, "c");
  ASSERT_TRUE(runTraining(c).ok());
  EXPECT_EQ(nlohmann::json::parse(*readModelMeta(c.out + "/model.pt"))["data"]["windows"],
            "random");
  writeTinyDataset(dir.file("fixed.npz"), false);
  TrainConfig f = tinyConfig(dir, "f");
  f.dataset = dir.file("fixed.npz");
  ASSERT_TRUE(runTraining(f).ok());
  EXPECT_EQ(nlohmann::json::parse(*readModelMeta(f.out + "/model.pt"))["data"]["windows"], "fixed");
  f.windows = "random";
  f.out = dir.file("f2");
  auto refused = runTraining(f);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message().find("no sequences"), std::string::npos);
  auto bad = TrainConfig::fromJson(R"({"dataset": "x.npz", "out": "r", "time_scale": [2]})", "c");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message().find("time_scale"), std::string::npos);
  auto backwards =
      TrainConfig::fromJson(R"({"dataset": "x.npz", "out": "r", "time_scale": [1.2, 0.9]})", "c");
  ASSERT_TRUE(backwards.ok());
  EXPECT_FALSE(backwards->validate().ok());
}

// normalize_size on random windows: each epoch's draw is scaled (the sequences' bodies measure
// 0.2 m, the fixed windows' median is another size), and an interrupted run resumes exactly.
TEST(Training, NormalisedRandomWindowsResumeExactly) {
  test::TempDir dir;
  writeTinyDataset(dir.file("tiny.npz"), true);
  TrainConfig a = tinyConfig(dir, "a");
  a.representation = "joints";
  a.windows = "random";
  a.windows_per_epoch = 20;
  a.normalize_size = true;
  ASSERT_TRUE(runTraining(a).ok());
  auto meta = nlohmann::json::parse(*readModelMeta(a.out + "/model.pt"));
  ASSERT_GT(std::abs(meta["size_reference"]["size_m"].get<double>() - 0.2), 0.01);
  expectResumesExactly(a, dir.file("b"));  // 3 steps per epoch: stops inside epoch 2
  const auto wa = weightsOf(a.out + "/model.pt");
  // Without normalisation the same draws give other weights: the draws were scaled.
  TrainConfig raw = a;
  raw.normalize_size = false;
  raw.out = dir.file("raw");
  ASSERT_TRUE(runTraining(raw).ok());
  const auto wr = weightsOf(raw.out + "/model.pt");
  bool differs = false;
  for (std::size_t i = 0; i < wa.size(); ++i) differs = differs || !torch::equal(wa[i], wr[i]);
  EXPECT_TRUE(differs);
}

// Source weights reach the sampler (the run's metadata records what each pattern matched) and are
// refused where they would weigh nothing: fixed windows, a pattern matching no clip, bad text.
TEST(Training, SourceWeightsWeighTheRandomWindows) {
  test::TempDir dir;
  writeTinyDataset(dir.file("tiny.npz"), true);
  TrainConfig a = tinyConfig(dir, "a");
  a.windows_per_epoch = 20;
  a.source_weights = "*train.bvh=2.5";
  auto sa = runTraining(a);
  ASSERT_TRUE(sa.ok()) << sa.error().message();
  auto meta = nlohmann::json::parse(*readModelMeta(a.out + "/model.pt"));
  ASSERT_EQ(meta["data"]["source_weights"].size(), 1u);
  EXPECT_EQ(meta["data"]["source_weights"][0]["pattern"], "*train.bvh");
  EXPECT_EQ(meta["data"]["source_weights"][0]["weight"], 2.5);
  EXPECT_EQ(meta["data"]["source_weights"][0]["sequences"], 2);  // the clip and its mirror
  EXPECT_DOUBLE_EQ(meta["data"]["source_weights"][0]["share"].get<double>(), 1.0);
  EXPECT_EQ(meta["config"]["source_weights"], "*train.bvh=2.5");
  TrainConfig typo = a;
  typo.out = dir.file("typo");
  typo.source_weights = "*dance*=0.3";
  auto refused = runTraining(typo);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message().find("\"*dance*\" matches no clip of split 'train'"),
            std::string::npos)
      << refused.error().message();
  TrainConfig fixed = a;
  fixed.windows = "fixed";
  ASSERT_FALSE(fixed.validate().ok());
  EXPECT_NE(fixed.validate().error().message().find("need \"windows\""), std::string::npos);
  auto bad = TrainConfig::fromJson(
      R"({"dataset": "x.npz", "out": "r", "source_weights": "*dance*=-1"})", "cfg.json");
  ASSERT_TRUE(bad.ok());
  ASSERT_FALSE(bad->validate().ok());
  EXPECT_NE(bad->validate().error().message().find("entry 1"), std::string::npos);
  // A weighted run resumes exactly, and its resume key holds the weights; an unweighted run's
  // key does not mention them (so runs from before source weights resume).
  TrainConfig b = a;
  b.out = dir.file("b");
  b.max_steps = 4;  // inside epoch 2
  ASSERT_TRUE(runTraining(b).ok());
  auto key = [](const std::string& run) {
    auto j = nlohmann::json::parse(*readModelMeta(run + "/checkpoint.pt"));
    return nlohmann::json::parse(j["resume_key"].get<std::string>());
  };
  EXPECT_EQ(key(b.out)["source_weights"], "*train.bvh=2.5");
  b.max_steps = 0;
  b.source_weights = " *train.bvh = 2.50";  // the same weights spelled otherwise still resume
  auto sb = runTraining(b);
  ASSERT_TRUE(sb.ok()) << sb.error().message();
  EXPECT_TRUE(sb->resumed);
  auto wa = weightsOf(a.out + "/model.pt"), wb = weightsOf(b.out + "/model.pt");
  for (std::size_t i = 0; i < wa.size(); ++i) EXPECT_TRUE(torch::equal(wa[i], wb[i])) << i;
  TrainConfig plain = a;
  plain.source_weights = "";
  plain.out = dir.file("plain");
  plain.max_steps = 2;
  ASSERT_TRUE(runTraining(plain).ok());
  EXPECT_FALSE(key(plain.out).contains("source_weights"));
}

// Locomotion loops: read and range-checked from the config, recorded in the model's data and
// the resume key (only when set). The tiny dataset's clip circles in place: nothing to loop.
TEST(Training, LocomotionLoopsAreAnOptionOfTheRun) {
  auto bad = TrainConfig::fromJson(
      R"({"dataset": "x.npz", "out": "r", "loop_locomotion_seconds": 31})", "cfg.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message().find("loop_locomotion_seconds"), std::string::npos)
      << bad.error().message();
  TrainConfig shorter;
  shorter.dataset = "x.npz", shorter.out = "r", shorter.loop_locomotion_seconds = 0.5;
  ASSERT_FALSE(shorter.validate().ok());
  EXPECT_NE(shorter.validate().error().message().find("0 (off) or 1 to 30"), std::string::npos)
      << shorter.validate().error().message();
  test::TempDir dir;
  writeTinyDataset(dir.file("tiny.npz"), true);
  TrainConfig a = tinyConfig(dir, "a");
  a.windows_per_epoch = 20, a.max_steps = 2;
  a.loop_locomotion_seconds = 1.5;
  auto sa = runTraining(a);
  ASSERT_TRUE(sa.ok()) << sa.error().message();
  EXPECT_EQ(sa->looped_sequences, 0);
  TrainConfig plain = a;
  plain.out = dir.file("plain"), plain.loop_locomotion_seconds = 0;
  ASSERT_TRUE(runTraining(plain).ok());
  auto meta = [](const std::string& run) {
    return nlohmann::json::parse(*readModelMeta(run + "/checkpoint.pt"));
  };
  auto key = [&](const std::string& run) {
    return nlohmann::json::parse(meta(run)["resume_key"].get<std::string>());
  };
  EXPECT_EQ(key(a.out)["loop_locomotion_seconds"], 1.5);
  EXPECT_FALSE(key(plain.out).contains("loop_locomotion_seconds"));
  EXPECT_EQ(meta(a.out)["data"]["train_looped_sequences"], 0);
  EXPECT_TRUE(meta(a.out)["data"]["train_looped_clips"].empty());
  EXPECT_FALSE(meta(plain.out)["data"].contains("train_looped_clips"));
}

// KL warm-up: the KLD's weight rises with the step, the run differs from one without it and
// resumes exactly; the field is in the resume key only when set.
TEST(Training, KldWarmupRampsTheWeightAndResumes) {
  TrainConfig w;
  w.epochs = 10;
  EXPECT_EQ(kldWarmupScale(w, 0, 5), 1.0);  // off
  w.kld_warmup_epochs = 2;                  // 10 steps
  EXPECT_DOUBLE_EQ(kldWarmupScale(w, 0, 5), 0.1);
  EXPECT_DOUBLE_EQ(kldWarmupScale(w, 4, 5), 0.5);
  EXPECT_DOUBLE_EQ(kldWarmupScale(w, 9, 5), 1.0);
  EXPECT_DOUBLE_EQ(kldWarmupScale(w, 40, 5), 1.0);
  w.dataset = "x.npz", w.out = "r", w.lr_fixed_epochs = 5;
  EXPECT_TRUE(w.validate().ok()) << w.validate().error().message();
  w.kld_warmup_epochs = 11;
  ASSERT_FALSE(w.validate().ok());
  EXPECT_NE(w.validate().error().message().find("kld_warmup_epochs must be 0 to epochs (10)"),
            std::string::npos)
      << w.validate().error().message();
  w.kld_warmup_epochs = 2, w.kind = "dlow", w.cvae_model = "m.pt";
  ASSERT_FALSE(w.validate().ok());
  EXPECT_NE(w.validate().error().message().find("needs kind 'cvae'"), std::string::npos)
      << w.validate().error().message();

  test::TempDir dir;
  writeTinyDataset(dir.file("tiny.npz"));
  TrainConfig plain = tinyConfig(dir, "plain");
  plain.cvae_overrides =
      R"({"hidden": 16, "encoder_mlp": [16], "decoder_mlp": [16], "latent_dims": 4,
          "robust_kld": false, "kld_weight": 4})";
  ASSERT_TRUE(runTraining(plain).ok());
  TrainConfig a = plain;
  a.out = dir.file("a");
  a.kld_warmup_epochs = 3;
  ASSERT_TRUE(runTraining(a).ok());
  TrainConfig b = a;
  b.out = dir.file("b");
  b.max_steps = 4;  // inside epoch 2 of the warm-up
  ASSERT_TRUE(runTraining(b).ok());
  auto key = [](const std::string& run) {
    auto j = nlohmann::json::parse(*readModelMeta(run + "/checkpoint.pt"));
    return nlohmann::json::parse(j["resume_key"].get<std::string>());
  };
  EXPECT_EQ(key(b.out)["kld_warmup_epochs"], 3);
  EXPECT_FALSE(key(plain.out).contains("kld_warmup_epochs"));
  b.max_steps = 0;
  auto sb = runTraining(b);
  ASSERT_TRUE(sb.ok()) << sb.error().message();
  EXPECT_TRUE(sb->resumed);
  auto wa = weightsOf(a.out + "/model.pt"), wb = weightsOf(b.out + "/model.pt"),
       wp = weightsOf(plain.out + "/model.pt");
  bool differs = false;
  for (std::size_t i = 0; i < wa.size(); ++i) {
    EXPECT_TRUE(torch::equal(wa[i], wb[i])) << i;
    differs = differs || !torch::equal(wa[i], wp[i]);
  }
  EXPECT_TRUE(differs);  // the warm-up changed the training
  // The log's total carries the ramped weight: in epoch 1 (scales 1/9, 2/9, 3/9) it is below
  // reconstruction + velocity + 4 x KLD, at the end (scale 1) equal to it.
  auto rows = readLogCsv(a.out + "/log.csv");
  ASSERT_EQ(rows.size(), 4u);
  auto at = [](std::map<std::string, std::string>& r, const char* column) {
    return std::stod(r[column]);
  };
  auto full = [&](std::map<std::string, std::string>& r) {
    return at(r, "train_reconstruction") + 3.0 * at(r, "train_velocity") + 4.0 * at(r, "train_kld");
  };
  EXPECT_LT(at(rows[0], "train_total"), full(rows[0]) - 1e-6);
  EXPECT_NEAR(at(rows[3], "train_total"), full(rows[3]), 1e-5 * full(rows[3]));
}

TEST(Training, DlowOnTheTrainedCvae) {
  test::TempDir dir;
  writeTinyDataset(dir.file("tiny.npz"));
  TrainConfig c = tinyConfig(dir, "cvae");
  ASSERT_TRUE(runTraining(c).ok());
  TrainConfig q = tinyDlowConfig(dir, c, "dlow");
  q.lr = 1e-3;
  std::vector<double> diversity;
  auto s = runTraining(q, [&](const TrainProgress& p) {
    if (p.epoch_done) diversity.push_back(p.terms.at("diversity"));
  });
  ASSERT_TRUE(s.ok()) << s.error().message();
  EXPECT_TRUE(std::filesystem::exists(q.out + "/model.pt"));
  auto meta = nlohmann::json::parse(*readModelMeta(q.out + "/model.pt"));
  EXPECT_EQ(meta["kind"], "dlow");
  EXPECT_EQ(meta["dlow"]["bands"], 2);
  // The neighbour term (radius large enough for every window): logged, positive, and the
  // options recorded in the model.
  TrainConfig n = q;
  n.out = dir.file("dlow_nb");
  n.dlow.neighbours = 2, n.dlow.neighbour_radius = 1e6;
  std::vector<double> neighbour_terms;
  ASSERT_TRUE(runTraining(n, [&](const TrainProgress& p) {
                if (p.epoch_done) neighbour_terms.push_back(p.terms.at("neighbours"));
              }).ok());
  ASSERT_FALSE(neighbour_terms.empty());
  EXPECT_GT(neighbour_terms.back(), 0);
  EXPECT_EQ(nlohmann::json::parse(*readModelMeta(n.out + "/model.pt"))["dlow"]["neighbours"], 2);
  // A CVAE of another representation is refused.
  TrainConfig joints = q;
  joints.representation = "joints";
  joints.out = dir.file("dlow2");
  auto refused = runTraining(joints);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message().find("trained on"), std::string::npos);
}

// normalize_size: a run equals a run on the same windows scaled beforehand by r = reference /
// the size of each window's history (body_size.h), history and future, training and validation;
// the model records its reference; DLow must match its CVAE, and a body without the measure's
// points is refused.
TEST(Training, NormalisedSizesAreTheWindowsScaledByTheirHistories) {
  test::TempDir dir;
  auto measure = bodySizeMeasure(engine::smplBodyJointNames());
  ASSERT_TRUE(measure.ok());
  const int N = 30, T = 8, P = 3;
  auto historySize = [&](int w, const std::vector<std::vector<double>>& scales) {
    std::vector<float> v;
    for (int t = 0; t < P; ++t)
      for (int k = 0; k < 66; ++k) {
        float x = tinyJoint(w, t, k);
        for (const auto& s : scales) x = static_cast<float>(x * s[w]);
        v.push_back(x);
      }
    return *measure->measure(v);
  };
  // Bodies of sizes 0.8 to 1.22 (so that no r is clamped).
  std::vector<double> base(N);
  for (int w = 0; w < N; ++w) base[w] = (0.8 + 0.07 * (w % 7)) / historySize(w, {});
  writeTinyDataset(dir.file("tiny.npz"), false, {base});
  std::vector<float> train_windows, all_windows;
  std::vector<double> sizes;
  for (int w = 0; w < N; ++w) {
    std::vector<float> v;
    for (int t = 0; t < T; ++t)
      for (int k = 0; k < 66; ++k) v.push_back(static_cast<float>(tinyJoint(w, t, k) * base[w]));
    all_windows.insert(all_windows.end(), v.begin(), v.end());
    sizes.push_back(historySize(w, {base}));
    if (w < 24) train_windows.insert(train_windows.end(), v.begin(), v.end());
  }
  auto reference = medianHistorySize(*measure, train_windows, 24, T, P);
  ASSERT_TRUE(reference.ok());
  std::vector<double> r;
  for (double s : sizes) r.push_back(sizeScale(*reference, s));
  ASSERT_GT(*std::max_element(r.begin(), r.end()), 1.05);  // the windows differ in size
  ASSERT_LT(*std::min_element(r.begin(), r.end()), 0.95);
  writeTinyDataset(dir.file("scaled.npz"), false, {base, r});

  TrainConfig a = tinyConfig(dir, "normalised");
  a.representation = "joints";
  a.normalize_size = true;
  a.epochs = 2, a.lr_fixed_epochs = 1, a.metrics_every = 1;
  TrainConfig b = a;
  b.normalize_size = false;
  b.dataset = dir.file("scaled.npz");
  b.out = dir.file("prescaled");
  auto sa = runTraining(a);
  ASSERT_TRUE(sa.ok()) << sa.error().message();
  ASSERT_TRUE(runTraining(b).ok());
  const auto wa = weightsOf(a.out + "/model.pt"), wb = weightsOf(b.out + "/model.pt");
  ASSERT_EQ(wa.size(), wb.size());
  for (std::size_t i = 0; i < wa.size(); ++i) EXPECT_TRUE(torch::equal(wa[i], wb[i])) << i;
  const auto la = readLogCsv(a.out + "/log.csv"), lb = readLogCsv(b.out + "/log.csv");
  ASSERT_EQ(la.size(), 2u);
  ASSERT_EQ(lb.size(), 2u);
  EXPECT_EQ(la[1].at("val_loss"), lb[1].at("val_loss"));
  // The sampling metrics are in the recordings' metres. A third dataset whose validation windows
  // are b's divided by c: normalised, the network sees b's validation windows, each with r = c,
  // so its ADE and FDE are b's divided by c.
  const double c = 1.25;
  std::vector<double> val_only(N, 1.0);
  for (int w = 24; w < N; ++w) {
    ASSERT_GT(r[w], kMinSizeScale);  // not clamped: r = reference / size exactly
    ASSERT_LT(r[w], kMaxSizeScale);
    val_only[w] = r[w] / c;
  }
  writeTinyDataset(dir.file("val_only.npz"), false, {base, val_only});
  TrainConfig v = a;
  v.dataset = dir.file("val_only.npz");
  v.out = dir.file("val_only");
  ASSERT_TRUE(runTraining(v).ok());
  const auto lv = readLogCsv(v.out + "/log.csv");
  ASSERT_EQ(lv.size(), 2u);
  for (const char* k : {"ade", "fde", "diversity"})
    EXPECT_NEAR(std::stod(lv[1].at(k)), std::stod(lb[1].at(k)) / c, 1e-4 * std::stod(lb[1].at(k)))
        << k;
  EXPECT_EQ(la[1].at("train_reconstruction"), lv[1].at("train_reconstruction"));
  auto meta = nlohmann::json::parse(*readModelMeta(a.out + "/model.pt"));
  EXPECT_TRUE(meta["config"]["normalize_size"].get<bool>());
  EXPECT_NEAR(meta["size_reference"]["size_m"].get<double>(), *reference, 1e-9);
  EXPECT_TRUE(meta["size_reference"]["trained_normalized"].get<bool>());
  // The diagnosis and the latent spectrum see the windows as the network was trained on them:
  // the same numbers as the model marked unnormalised on the windows scaled beforehand.
  {
    auto unmarked = meta;
    unmarked["size_reference"]["trained_normalized"] = false;
    ASSERT_TRUE(
        rewriteModelMeta(a.out + "/model.pt", dir.file("unmarked.pt"), unmarked.dump()).ok());
    std::vector<float> prescaled = all_windows;
    for (int w = 0; w < N; ++w)
      for (int i = 0; i < T * 66; ++i) {
        float& x = prescaled[static_cast<std::size_t>(w) * T * 66 + i];
        x = static_cast<float>(x * r[w]);
      }
    auto na = Sampler::load(a.out + "/model.pt"), nb = Sampler::load(dir.file("unmarked.pt"));
    ASSERT_TRUE(na.ok() && nb.ok());
    auto da = (*na)->diagnose(all_windows, N, 3, 5), db = (*nb)->diagnose(prescaled, N, 3, 5);
    ASSERT_TRUE(da.ok() && db.ok());
    EXPECT_EQ(da->prior_ade, db->prior_ade);
    EXPECT_EQ(da->posterior_fde, db->posterior_fde);
    EXPECT_EQ(da->kl_per_band, db->kl_per_band);
    auto dc = (*nb)->diagnose(all_windows, N, 3, 5);
    ASSERT_TRUE(dc.ok());
    EXPECT_NE(dc->posterior_fde, da->posterior_fde);
    EXPECT_EQ(*(*na)->latentSpectrum(all_windows, N), *(*nb)->latentSpectrum(prescaled, N));
  }

  // DLow sees the windows as its CVAE did.
  TrainConfig q = tinyDlowConfig(dir, a, "dlow");
  q.representation = "joints";
  q.epochs = 1, q.lr_fixed_epochs = 1;
  auto mismatch = runTraining(q);
  ASSERT_FALSE(mismatch.ok());
  EXPECT_NE(mismatch.error().message().find("normalize_size"), std::string::npos)
      << mismatch.error().message();
  q.normalize_size = true;
  auto dlow = runTraining(q);
  ASSERT_TRUE(dlow.ok()) << dlow.error().message();
  auto dmeta = nlohmann::json::parse(*readModelMeta(q.out + "/model.pt"));
  EXPECT_NEAR(dmeta["size_reference"]["size_m"].get<double>(), *reference, 1e-9);
  EXPECT_TRUE(dmeta["size_reference"]["trained_normalized"].get<bool>());
  EXPECT_EQ(dmeta["size_reference"]["from_cvae"], q.cvae_model);
  // And it is DLow on the pre-scaled windows, weight for weight.
  TrainConfig qb = tinyDlowConfig(dir, b, "dlow_prescaled");
  qb.representation = "joints";
  qb.dataset = b.dataset;
  qb.epochs = 1, qb.lr_fixed_epochs = 1;
  ASSERT_TRUE(runTraining(qb).ok());
  {
    auto m1 = nlohmann::json::parse(*readModelMeta(q.out + "/model.pt"));
    auto m2 = nlohmann::json::parse(*readModelMeta(qb.out + "/model.pt"));
    auto cv = *CvaeOptions::fromJson(m1["cvae"].dump());
    Dlow d1(*DlowOptions::fromJson(m1["dlow"].dump()), cv),
        d2(*DlowOptions::fromJson(m2["dlow"].dump()), cv);
    ASSERT_TRUE(loadModelWeights(q.out + "/model.pt", "model", d1.get()).ok());
    ASSERT_TRUE(loadModelWeights(qb.out + "/model.pt", "model", d2.get()).ok());
    const auto p1 = d1->parameters(), p2 = d2->parameters();
    ASSERT_EQ(p1.size(), p2.size());
    for (std::size_t i = 0; i < p1.size(); ++i) EXPECT_TRUE(torch::equal(p1[i], p2[i])) << i;
  }
  TrainConfig q2 = tinyDlowConfig(dir, b, "dlow2");  // b's CVAE was not normalised
  q2.representation = "joints";
  q2.epochs = 1, q2.lr_fixed_epochs = 1, q2.normalize_size = true;
  auto unnormalised_cvae = runTraining(q2);
  ASSERT_FALSE(unnormalised_cvae.ok());
  EXPECT_NE(unnormalised_cvae.error().message().find("normalize_size false"), std::string::npos)
      << unnormalised_cvae.error().message();

  // Two markers named A and B have no knees to measure.
  TrainConfig markers = tinyConfig(dir, "markers");
  markers.normalize_size = true;
  auto refused = runTraining(markers);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message().find("LKNE"), std::string::npos) << refused.error().message();
}

TEST(Sampler, DeterministicFuturesWithDlowAndWithout) {
  test::TempDir dir;
  writeTinyDataset(dir.file("tiny.npz"));
  TrainConfig c = tinyConfig(dir, "cvae");
  ASSERT_TRUE(runTraining(c).ok());
  TrainConfig q = tinyDlowConfig(dir, c, "dlow");
  q.epochs = 2;
  ASSERT_TRUE(runTraining(q).ok());
  auto plain = Sampler::load(c.out + "/model.pt");
  ASSERT_TRUE(plain.ok()) << plain.error().message();
  EXPECT_EQ((*plain)->info().dims, 6);
  std::vector<float> history(3 * 6, 0.1f);
  SampleOptions o;
  o.samples = 7;
  o.seed = 3;
  auto a = (*plain)->sample(history, o), b = (*plain)->sample(history, o);
  ASSERT_TRUE(a.ok()) << a.error().message();
  EXPECT_EQ(a->futures.size(), 7u * 5 * 6);
  EXPECT_EQ(a->futures, b->futures);
  o.seed = 4;
  EXPECT_NE((*plain)->sample(history, o)->futures, a->futures);
  // DLow: at most its K; its L bands or fewer.
  auto dl = Sampler::load(q.out + "/model.pt");
  ASSERT_TRUE(dl.ok()) << dl.error().message();
  EXPECT_EQ((*dl)->info().dlow_bands, 2);
  o.samples = 4;
  EXPECT_TRUE((*dl)->sample(history, o).ok());
  o.samples = 5;
  EXPECT_FALSE((*dl)->sample(history, o).ok());
  o.samples = 4, o.bands = 3;
  EXPECT_FALSE((*dl)->sample(history, o).ok());
  o.bands = -1, o.dlow = false, o.samples = 9;
  EXPECT_TRUE((*dl)->sample(history, o).ok());
  // Bad histories and mismatching bodies or layouts.
  EXPECT_FALSE((*plain)->sample(std::vector<float>(5, 0.f), o).ok());
  history[4] = NAN;
  EXPECT_FALSE((*plain)->sample(history, o).ok());
  EXPECT_FALSE((*plain)->checkCompatible("ffff", "").ok());
  EXPECT_FALSE((*plain)->checkCompatible("", "SSM2_67").ok());
  EXPECT_TRUE((*plain)->checkCompatible("00", "L").ok());
  auto spectrum = (*plain)->latentSpectrum(std::vector<float>(2 * 8 * 6, 0.2f), 2);
  ASSERT_TRUE(spectrum.ok());
  EXPECT_EQ(spectrum->size(), 5u);
  EXPECT_FALSE(Sampler::load(dir.file("tiny.npz")).ok());
}

// Types and ranges are strict (engine/util/json_reader.h): nothing is coerced or wrapped.
TEST(Training, ConfigFieldsAreNotCoerced) {
  const std::pair<const char*, const char*> cases[] = {
      {R"("epochs": true)", "'epochs' is true, expected a whole number"},
      {R"("epochs": 1.9)", "'epochs' is 1.9"},
      {R"("seed": -1)", "'seed' is -1"},
      {R"("batch": "64")", "'batch' is \"64\""},
      {R"("lr": 1e400)", "cfg.json"},
      {R"("use_mirrored": 1)", "'use_mirrored' is 1, expected true or false"},
      {R"("windows": "sometimes")", "one of 'auto', 'random', 'fixed'"},
      {R"("cvae": {"hidden": 100000})",
       "'hidden' is 100000, expected a whole number from 1 to 4096"},
      {R"("cvae": {"encoder_mlp": [300, -2]})", "'encoder_mlp'"},
      {R"("cvae": 3)", "'cvae' must be an object"},
      {R"("dlow": {"samples": 0})", "'samples' is 0"},
  };
  for (const auto& [field, needle] : cases) {
    const std::string text = std::string(R"({"dataset": "x.npz", "out": "r", )") + field + "}";
    auto c = TrainConfig::fromJson(text, "cfg.json");
    ASSERT_FALSE(c.ok()) << text;
    EXPECT_NE(c.error().message().find(needle), std::string::npos)
        << text << " -> " << c.error().message();
  }
  // Whole numbers written as 3.0 are whole numbers.
  auto ok = TrainConfig::fromJson(R"({"dataset": "x.npz", "out": "r", "epochs": 3.0})", "cfg.json");
  ASSERT_TRUE(ok.ok()) << ok.error().message();
  EXPECT_EQ(ok->epochs, 3);
}

// The shipped training configs read under the strict reader.
TEST(Training, ShippedConfigsParse) {
  int n = 0;
  for (const auto& e :
       std::filesystem::directory_iterator(std::string(MOJO_SOURCE_DIR) + "/configs")) {
    const std::string name = e.path().filename().string();
    if (e.path().extension() != ".json" || name.rfind("eval_", 0) == 0) continue;
    auto c = TrainConfig::load(e.path().string());
    ASSERT_TRUE(c.ok()) << c.error().message();
    EXPECT_TRUE(c->validate().ok()) << name << ": " << c->validate().error().message();
    ++n;
  }
  EXPECT_GE(n, 10);
}

// Relative paths resolve against the config's folder.
TEST(Training, ConfigPathsAreRelativeToTheConfigFile) {
  test::TempDir dir;
  test::writeFile(dir.file("configs/a.json"),
                  R"({"dataset": "../data/d.npz", "out": "../runs/a", "cvae_model": "/abs/m.pt"})");
  auto c = TrainConfig::load(dir.file("configs/a.json"));
  ASSERT_TRUE(c.ok()) << c.error().message();
  EXPECT_EQ(c->dataset, (dir.path() / "data/d.npz").string());
  EXPECT_EQ(c->out, (dir.path() / "runs/a").string());
  EXPECT_EQ(c->cvae_model, "/abs/m.pt");
}

TEST(Training, ConfigErrorsNameTheField) {
  auto bad = TrainConfig::fromJson(R"({"dataset": "x.npz", "epoch": 3})", "cfg.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message().find("'epoch'"), std::string::npos);
  auto type = TrainConfig::fromJson(R"({"dataset": "x.npz", "epochs": "many"})", "cfg.json");
  EXPECT_FALSE(type.ok());
  auto c = TrainConfig::fromJson(R"({"dataset": "x.npz", "out": "r", "kind": "dlow"})", "cfg.json");
  ASSERT_TRUE(c.ok());
  EXPECT_DOUBLE_EQ(c->lr, 1e-4);  // DLow's default
  EXPECT_NE(c->validate().error().message().find("cvae_model"), std::string::npos);
  TrainConfig missing;
  missing.dataset = "/nonexistent.npz";
  missing.out = "/tmp/x";
  EXPECT_FALSE(runTraining(missing).ok());
}

}  // namespace
}  // namespace mojo::model
