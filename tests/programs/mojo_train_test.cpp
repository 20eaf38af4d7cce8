// `mojo train`, `mojo sample` and `mojo model-info` as a user runs them, on the demo clip's
// dataset with a small network (a few epochs).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "engine/io/npz.h"
#include "engine/motion/bvh_reader.h"
#include "engine/motion/bvh_writer.h"
#include "tests/programs/run_program.h"
#include "tests/test_assets.h"
#include "tests/test_util.h"

namespace {

using mojo::test::run;

// A model trained on size-normalised windows: the programs that would run it at another size
// say so, and calibrate-size refuses to give it another reference.
TEST(MojoTrain, SizeNormalisedModelsAreRunNormalised) {
  mojo::test::TempDir dir;
  const std::string demo = mojo::test::demoClipPath();
  ASSERT_EQ(run("prepare " + demo + " --mirror --out " + dir.file("demo.npz")).exit_code, 0);
  mojo::test::writeFile(dir.file("cfg.json"),
                        mojo::test::tinyTrainConfig(dir.file("demo.npz"), dir.file("run"), 1,
                                                    "\"normalize_size\": true"));
  auto t = run("train " + dir.file("cfg.json"));
  ASSERT_EQ(t.exit_code, 0) << t.output;
  const std::string model = dir.file("run/model.pt");
  auto info = run("model-info " + model);
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find("as in training"), std::string::npos) << info.output;
  auto off = run("predict " + demo + " --frame 20 --model " + model +
                 " --samples 2 --projection off --normalize-size off --out " + dir.file("p.npz"));
  ASSERT_EQ(off.exit_code, 0) << off.output;
  EXPECT_NE(off.output.find("trained on bodies of one size"), std::string::npos) << off.output;
  auto on = run("predict " + demo + " --frame 20 --model " + model +
                " --samples 2 --projection off --out " + dir.file("q.npz"));
  ASSERT_EQ(on.exit_code, 0) << on.output;
  EXPECT_EQ(on.output.find("trained on bodies of one size"), std::string::npos) << on.output;
  auto sample = run("sample " + model + " --dataset " + dir.file("demo.npz") +
                    " --window 0 --samples 2 --no-normalize-size --out " + dir.file("s.npz"));
  ASSERT_EQ(sample.exit_code, 0) << sample.output;
  EXPECT_NE(sample.output.find("trained on bodies of one size"), std::string::npos)
      << sample.output;
  auto diagnose = run("model-info " + model + " --diagnose " + dir.file("demo.npz") +
                      " --split train --samples 2");
  ASSERT_EQ(diagnose.exit_code, 0) << diagnose.output;
  EXPECT_NE(diagnose.output.find("size-normalised windows"), std::string::npos) << diagnose.output;
  auto calibrate = run("calibrate-size " + model + " --dataset " + dir.file("demo.npz") +
                       " --out " + dir.file("c.pt"));
  EXPECT_EQ(calibrate.exit_code, 1) << calibrate.output;
  EXPECT_NE(calibrate.output.find("size-normalised"), std::string::npos) << calibrate.output;
  EXPECT_FALSE(std::filesystem::exists(dir.file("c.pt")));
}

TEST(MojoTrain, TrainSampleAndInspectOnTheDemoClip) {
  mojo::test::TempDir dir;
  const std::string demo = mojo::test::demoClipPath();
  ASSERT_EQ(run("prepare " + demo + " --mirror --out " + dir.file("demo.npz")).exit_code, 0);
  mojo::test::writeFile(dir.file("cfg.json"),
                        mojo::test::tinyTrainConfig(dir.file("demo.npz"), dir.file("run"), 3));
  auto t = run("train " + dir.file("cfg.json"));
  ASSERT_EQ(t.exit_code, 0) << t.output;
  EXPECT_NE(t.output.find("epoch 3/3"), std::string::npos) << t.output;
  EXPECT_TRUE(std::filesystem::exists(dir.file("run/model.pt")));
  EXPECT_TRUE(std::filesystem::exists(dir.file("run/loss.svg")));
  auto s = run("sample " + dir.file("run/model.pt") + " --dataset " + dir.file("demo.npz") +
               " --window 1 --samples 6 --seed 2 --out " + dir.file("f.npz"));
  ASSERT_EQ(s.exit_code, 0) << s.output;
  auto npz = mojo::engine::NpzFile::read(dir.file("f.npz"));
  ASSERT_TRUE(npz.ok());
  EXPECT_EQ(npz->find("futures")->shapeString(), "(6, 45, 41, 3)");
  EXPECT_EQ(npz->find("history")->shapeString(), "(15, 41, 3)");
  auto info = run("model-info " + dir.file("run/model.pt") + " --spectrum " + dir.file("demo.npz") +
                  " --split train");
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find("latent spectrum"), std::string::npos);
  // Prediction with recursive projection, from a dataset window and from the clip itself.
  auto p = run("predict --model " + dir.file("run/model.pt") + " --dataset " +
               dir.file("demo.npz") + " --window 0 --samples 4 --out " + dir.file("p.npz"));
  ASSERT_EQ(p.exit_code, 0) << p.output;
  EXPECT_NE(p.output.find("projection on"), std::string::npos);
  auto pred = mojo::engine::NpzFile::read(dir.file("p.npz"));
  ASSERT_TRUE(pred.ok());
  EXPECT_EQ(pred->find("markers")->shapeString(), "(4, 45, 41, 3)");
  EXPECT_EQ(pred->find("joints")->shapeString(), "(4, 45, 22, 3)");
  EXPECT_TRUE(pred->has("betas") && pred->has("residuals") && pred->has("meta"));
  auto c = run("predict " + demo + " --frame 20 --model " + dir.file("run/model.pt") +
               " --samples 2 --projection off --out " + dir.file("c.npz"));
  ASSERT_EQ(c.exit_code, 0) << c.output;
  EXPECT_EQ(run("predict " + demo + " --frame 5 --model " + dir.file("run/model.pt") + " --out " +
                dir.file("c.npz"))
                .exit_code,
            2);
  EXPECT_EQ(run("predict " + demo + " --frame 500 --model " + dir.file("run/model.pt") + " --out " +
                dir.file("c.npz"))
                .exit_code,
            2);
  EXPECT_EQ(run("predict --dataset " + dir.file("demo.npz") + " --model " +
                dir.file("run/model.pt") + " --projection maybe --out " + dir.file("c.npz"))
                .exit_code,
            2);
  // Bad input.
  mojo::test::writeFile(dir.file("bad.json"), "{\"dataset\": \"x.npz\", \"epoks\": 3}");
  auto bad = run("train " + dir.file("bad.json"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("epoks"), std::string::npos);
  EXPECT_EQ(run("sample " + dir.file("run/model.pt") + " --dataset " + dir.file("demo.npz") +
                " --samples 0 --out " + dir.file("g.npz"))
                .exit_code,
            2);
  EXPECT_EQ(run("sample " + dir.file("run/model.pt") + " --dataset " + dir.file("demo.npz") +
                " --window 99 --out " + dir.file("g.npz"))
                .exit_code,
            2);
  EXPECT_EQ(run("sample " + dir.file("demo.npz") + " --dataset " + dir.file("demo.npz") +
                " --out " + dir.file("g.npz"))
                .exit_code,
            1);
}

TEST(MojoBench, RunsAndReportsEveryFigure) {
  // A Python that is not there: the figures still come, with the reason for no reference.
  auto b = run("bench --samples 2 --repeats 1 --threads 1 --reference /nonexistent/python3");
  ASSERT_EQ(b.exit_code, 0) << b.output;
  for (const char* line :
       {"training:", "projection fit", "projection off", "projection on", "first partial future",
        "sampling only", "no Python reference: /nonexistent/python3 not found"})
    EXPECT_NE(b.output.find(line), std::string::npos) << line;
  EXPECT_EQ(run("bench --samples 0").exit_code, 2);
  auto missing = run("bench --body /nonexistent/body.npz");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.output.find("/nonexistent/body.npz"), std::string::npos) << missing.output;
}

// The futures a trained model samples for window 1 with seed 2: [K * F * D] floats.
std::vector<float> sampled(const mojo::test::TempDir& dir, const std::string& run_dir) {
  const std::string out = dir.file(run_dir + "_f.npz");
  auto s = run("sample " + dir.file(run_dir + "/model.pt") + " --dataset " + dir.file("demo.npz") +
               " --window 1 --samples 4 --seed 2 --force --out " + out);
  EXPECT_EQ(s.exit_code, 0) << s.output;
  auto npz = mojo::engine::NpzFile::read(out);
  if (!npz.ok()) return {};
  return npz->find("futures")->toFloats();
}

double maxDifference(const std::vector<float>& a, const std::vector<float>& b) {
  EXPECT_EQ(a.size(), b.size());
  double worst = 0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i)
    worst = std::max(worst, double(std::abs(a[i] - b[i])));
  return worst;
}

// Two processes (c10d, Gloo over loopback) train the model one process trains at the same
// global batch: batches of 3 over 4 windows, so the last batch of 1 leaves one process without
// a window. Interrupted (--max-steps) and resumed with two processes, the same again.
TEST(MojoTrain, TwoWorkersTrainTheModelOneProcessTrains) {
  mojo::test::TempDir dir;
  const std::string demo = mojo::test::demoClipPath();
  ASSERT_EQ(run("prepare " + demo + " --mirror --out " + dir.file("demo.npz")).exit_code, 0);
  auto config = [&](const std::string& out, int seed) {
    const std::string path = dir.file(out + ".json");
    mojo::test::writeFile(path,
                          "{\"dataset\": \"" + dir.file("demo.npz") +
                              "\", \"epochs\": 4, \"batch\": 3, \"seed\": " + std::to_string(seed) +
                              ", \"threads\": 1, \"cvae\": {\"hidden\": 16, "
                              "\"encoder_mlp\": [16], \"decoder_mlp\": [16]}, "
                              "\"metrics_every\": 0, \"out\": \"" +
                              dir.file(out) + "\"}");
    return path;
  };
  ASSERT_EQ(run("train " + config("one", 1)).exit_code, 0);
  auto two = run("train " + config("two", 1) + " --workers 2");
  ASSERT_EQ(two.exit_code, 0) << two.output;
  EXPECT_NE(two.output.find("2 processes"), std::string::npos) << two.output;
  EXPECT_NE(two.output.find("epoch 4/4"), std::string::npos) << two.output;
  const auto f_one = sampled(dir, "one"), f_two = sampled(dir, "two");
  ASSERT_FALSE(f_one.empty());
  // Float rounding of the split sums, grown by Adam over 8 steps: 1e-3 of the values' scale.
  double scale = 0;
  for (float v : f_one) scale = std::max(scale, double(std::abs(v)));
  const double tolerance = 1e-3 * scale;
  EXPECT_LT(maxDifference(f_one, f_two), tolerance);
  // The tolerance means something: another seed trains another model.
  ASSERT_EQ(run("train " + config("other", 5)).exit_code, 0);
  EXPECT_GT(maxDifference(f_one, sampled(dir, "other")), 10 * tolerance);
  // Interrupted after 3 of 8 steps and resumed, both times with two processes.
  const std::string part = config("part", 1);
  auto first = run("train " + part + " --workers 2 --max-steps 3");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_FALSE(std::filesystem::exists(dir.file("part/model.pt")));
  auto rest = run("train " + part + " --workers 2");
  ASSERT_EQ(rest.exit_code, 0) << rest.output;
  EXPECT_NE(rest.output.find("resumed"), std::string::npos) << rest.output;
  EXPECT_LT(maxDifference(f_one, sampled(dir, "part")), tolerance);
  // Misuse is refused with a message.
  EXPECT_EQ(run("train " + part + " --rank 1").exit_code, 2);
  EXPECT_EQ(run("train " + part + " --workers 2 --rank 0 --world-size 2").exit_code, 2);
  auto small = run("train " + part + " --workers 4");
  EXPECT_EQ(small.exit_code, 2);
  EXPECT_NE(small.output.find("at least the number of processes"), std::string::npos)
      << small.output;
}

// A clip whose unit cannot be detected (feet) is predicted with the reading options of mojo info.
TEST(MojoPredict, ClipReadingOptionsLikeMojoInfo) {
  mojo::test::TempDir dir;
  auto clip = mojo::engine::readBvh(mojo::test::demoClipPath());
  ASSERT_TRUE(clip.ok());
  mojo::engine::BvhWriteOptions feet;
  feet.metres_per_unit = 0.3048;
  ASSERT_TRUE(mojo::engine::writeBvh(*clip, dir.file("feet.bvh"), feet).ok());
  auto refused =
      run("predict " + dir.file("feet.bvh") + " --frame 20 --samples 2 --out " + dir.file("a.npz"));
  EXPECT_NE(refused.exit_code, 0) << refused.output;
  auto ok =
      run("predict " + dir.file("feet.bvh") +
          " --units 0.3048 --frame 20 --samples 2 --projection off --out " + dir.file("b.npz"));
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_EQ(run("predict " + dir.file("feet.bvh") + " --units furlong --frame 20 --out " +
                dir.file("c.npz"))
                .exit_code,
            2);
}

}  // namespace
