// `mojo eval` on the demo clip's dataset with a small trained model: the report and JSON are
// written with every metric; bad configs are refused.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/programs/run_program.h"
#include "tests/test_util.h"

namespace {

using mojo::test::run;

TEST(MojoEval, ReportWithAndWithoutProjection) {
  mojo::test::TempDir dir;
  const std::string demo = std::string(MOJO_SOURCE_DIR) + "/assets/demo/demo_walk.bvh";
  ASSERT_EQ(run("prepare " + demo + " --stride 20 --out " + dir.file("demo.npz")).exit_code, 0);
  mojo::test::writeFile(
      dir.file("cfg.json"),
      "{\"dataset\": \"" + dir.file("demo.npz") +
          "\", \"epochs\": 2, \"lr_fixed_epochs\": 1, "
          "\"batch\": 2, \"threads\": 1, \"cvae\": {\"hidden\": 16, \"encoder_mlp\": [16], "
          "\"decoder_mlp\": [16]}, \"metrics_every\": 0, \"out\": \"" +
          dir.file("run") + "\"}");
  ASSERT_EQ(run("train " + dir.file("cfg.json")).exit_code, 0);
  const std::string model = dir.file("run/model.pt");
  mojo::test::writeFile(dir.file("eval.json"),
                        "{\"dataset\": \"" + dir.file("demo.npz") +
                            "\", \"split\": \"train\", \"samples\": 3, "
                            "\"threads\": 1, \"runs\": [{\"name\": \"plain\", \"model\": \"" +
                            model +
                            "\"}, "
                            "{\"name\": \"projected\", \"model\": \"" +
                            model + "\", \"projection\": true}]}");
  auto e = run("eval " + dir.file("eval.json") + " --windows 2 --out " + dir.file("report"));
  ASSERT_EQ(e.exit_code, 0) << e.output;
  EXPECT_TRUE(std::filesystem::exists(dir.file("report/report.md")));
  std::ifstream in(dir.file("report/results.json"));
  std::string json((std::istreambuf_iterator<char>(in)), {});
  for (const char* key : {"\"ade\"", "\"mmade\"", "\"fse\"", "\"def_upper\"", "\"skating\"",
                          "\"bdf\"", "\"ground_truth\""})
    EXPECT_NE(json.find(key), std::string::npos) << key;
  mojo::test::writeFile(dir.file("bad.json"), "{\"dataset\": \"x\", \"runz\": []}");
  auto bad = run("eval " + dir.file("bad.json") + " --out " + dir.file("r2"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("runz"), std::string::npos);
}

}  // namespace
