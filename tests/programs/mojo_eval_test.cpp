// `mojo eval` on the demo clip's dataset with a small trained model: the report and JSON are
// written with every metric; bad configs are refused.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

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
                            model +
                            "\", \"projection\": true}], \"claims\": ["
                            "{\"claim\": \"same\", \"kind\": \"within\", \"metric\": \"ade\", "
                            "\"a\": \"plain\", \"b\": \"plain\"}, "
                            "{\"claim\": \"strictly more\", \"kind\": \"greater\", \"metric\": "
                            "\"diversity\", \"a\": \"plain\", \"b\": \"plain\"}, "
                            "{\"claim\": \"vs truth\", \"kind\": \"at_most\", \"metric\": "
                            "\"def_upper\", \"a\": \"projected\", \"b\": \"ground truth\", "
                            "\"factor\": 1000}]}");
  auto e = run("eval " + dir.file("eval.json") + " --windows 2 --out " + dir.file("report"));
  ASSERT_EQ(e.exit_code, 0) << e.output;
  EXPECT_TRUE(std::filesystem::exists(dir.file("report/report.md")));
  std::ifstream in(dir.file("report/results.json"));
  std::string json((std::istreambuf_iterator<char>(in)), {});
  for (const char* key : {"\"ade\"", "\"mmade\"", "\"fse\"", "\"def_upper\"", "\"skating\"",
                          "\"bdf\"", "\"ground_truth\""})
    EXPECT_NE(json.find(key), std::string::npos) << key;
  // The claims: checked on the numbers, "no" where they do not hold.
  auto claims = nlohmann::json::parse(json)["claims"];
  ASSERT_EQ(claims.size(), 3u);
  EXPECT_TRUE(claims[0]["holds"].get<bool>());
  EXPECT_FALSE(claims[1]["holds"].get<bool>());  // x > x never holds
  EXPECT_TRUE(claims[2]["holds"].get<bool>());
  std::ifstream md_in(dir.file("report/report.md"));
  std::string md((std::istreambuf_iterator<char>(md_in)), {});
  EXPECT_NE(md.find("The paper's claims on our data"), std::string::npos) << md;
  EXPECT_NE(md.find("| strictly more | diversity plain:"), std::string::npos) << md;
  EXPECT_NE(md.find("**no**"), std::string::npos) << md;
  mojo::test::writeFile(dir.file("badclaim.json"),
                        "{\"dataset\": \"" + dir.file("demo.npz") +
                            "\", \"split\": \"train\", \"samples\": 2, \"runs\": [{\"name\": "
                            "\"plain\", \"model\": \"" +
                            model +
                            "\"}], \"claims\": [{\"claim\": \"c\", \"kind\": \"less\", "
                            "\"metric\": \"nonsense\", \"a\": \"plain\", \"b\": \"plain\"}]}");
  auto bc = run("eval " + dir.file("badclaim.json") + " --windows 1 --out " + dir.file("r3"));
  EXPECT_EQ(bc.exit_code, 2);
  EXPECT_NE(bc.output.find("no nonsense"), std::string::npos) << bc.output;
  mojo::test::writeFile(dir.file("bad.json"), "{\"dataset\": \"x\", \"runz\": []}");
  auto bad = run("eval " + dir.file("bad.json") + " --out " + dir.file("r2"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("runz"), std::string::npos);
}

}  // namespace
