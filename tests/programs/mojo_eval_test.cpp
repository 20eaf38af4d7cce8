// `mojo eval` on the demo clip's dataset with a small trained model: the report and JSON are
// written with every metric; bad configs are refused.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <vector>

#include "tests/programs/run_program.h"
#include "tests/test_assets.h"
#include "tests/test_util.h"

namespace {

using mojo::test::run;

// Trains a tiny CVAE of `representation` on `dataset` into `out` (2 epochs); returns the model.
std::string trainTiny(const mojo::test::TempDir& dir, const std::string& dataset,
                      const std::string& representation, const std::string& out) {
  const std::string cfg = dir.file(out + ".json");
  mojo::test::writeFile(
      cfg, "{\"dataset\": \"" + dataset + "\", \"representation\": \"" + representation +
               "\", \"epochs\": 2, \"lr_fixed_epochs\": 1, \"batch\": 2, \"threads\": 1, "
               "\"cvae\": {\"hidden\": 16, \"encoder_mlp\": [16], \"decoder_mlp\": [16]}, "
               "\"metrics_every\": 0, \"out\": \"" +
               dir.file(out) + "\"}");
  EXPECT_EQ(run("train " + cfg).exit_code, 0);
  return dir.file(out + "/model.pt");
}

TEST(MojoEval, BaselinesAndTravel) {
  mojo::test::TempDir dir;
  const std::string demo = mojo::test::demoClipPath();
  ASSERT_EQ(run("prepare " + demo + " --stride 20 --out " + dir.file("demo.npz")).exit_code, 0);
  std::string runs;
  for (const char* b :
       {"zero_velocity", "constant_velocity", "rigid_velocity", "rigid_translations"})
    runs += std::string(runs.empty() ? "" : ", ") + "{\"baseline\": \"" + b + "\"}";
  mojo::test::writeFile(dir.file("eval.json"), "{\"dataset\": \"" + dir.file("demo.npz") +
                                                   "\", \"split\": \"train\", \"runs\": [" + runs +
                                                   "]}");
  auto e = run("eval " + dir.file("eval.json") + " --out " + dir.file("report"));
  ASSERT_EQ(e.exit_code, 0) << e.output;
  std::ifstream in(dir.file("report/results.json"));
  auto r = nlohmann::json::parse(in)["runs"];
  ASSERT_EQ(r.size(), 4u);
  std::map<std::string, nlohmann::json> by;
  for (const auto& x : r) by[x["name"].get<std::string>()] = x;
  const auto& zero = by["zero_velocity"];
  EXPECT_NEAR(zero["ade_vs_zero_velocity"].get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(zero["travel_median"].get<double>(), 0.0, 1e-6);
  EXPECT_EQ(zero["diversity"].get<double>(), 0.0);  // one sample
  // The demo walks at about 1.3 m/s: about 3.9 m in the 3 s future, every window moving.
  EXPECT_NEAR(zero["travel_recorded"].get<double>(), 3.9, 0.6);
  EXPECT_EQ(zero["moving_windows"].get<int>(), static_cast<int>(zero["travel"].size()));
  // Walking on at the history's velocity travels about as far as the recording.
  EXPECT_NEAR(by["rigid_velocity"]["moving_travel_ratio"].get<double>(), 1.0, 0.25);
  EXPECT_LT(by["rigid_velocity"]["ade"].get<double>(), 0.7 * zero["ade"].get<double>());
  // CMD: the demo is one category (a walk); zero velocity does not move, so its CMD is the
  // recording's mean motion per frame times sum_{t=1}^{44} (45 - t) = 990.
  ASSERT_TRUE(zero["categories"].contains("walk")) << zero["categories"].dump();
  const auto& walk = zero["categories"]["walk"];
  EXPECT_EQ(walk["motion"].get<double>(), 0.0);
  EXPECT_NEAR(walk["motion_truth"].get<double>(), 1.3 / 15, 0.03);  // m per frame at 15 fps
  EXPECT_NEAR(zero["cmd"].get<double>(), 990 * walk["motion_truth"].get<double>(), 1e-9);
  EXPECT_LT(by["rigid_velocity"]["cmd"].get<double>(), 0.5 * zero["cmd"].get<double>());
  EXPECT_EQ(zero["travel"][0]["category"], "walk");
  // Travel spread and its correlations, recomputed from the per-window travel: one sample has
  // no spread; the 50 translations spread over 0-9 m in 3 s whatever the window.
  EXPECT_EQ(by["rigid_velocity"]["travel_spread"].get<double>(), 0.0);
  const auto& tr = by["rigid_translations"];
  double spread = 0, n = 0;
  for (const auto& t : tr["travel"])
    spread += t["p75"].get<double>() - t["p25"].get<double>(), n += 1;
  ASSERT_GT(n, 2);
  EXPECT_NEAR(tr["travel_spread"].get<double>(), spread / n, 1e-9);
  EXPECT_NEAR(tr["categories"]["walk"]["travel_spread"].get<double>(), spread / n, 1e-9);
  EXPECT_GT(spread / n, 1.0);
  // The translations' spread is the same for every window: it cannot follow the recording.
  EXPECT_EQ(tr["travel_spread_correlation"].get<double>(), 0.0);
  {  // rigid velocity's median travel is its one sample's: the correlation of the recording's
     // travel with it, by hand
    const auto& rv = by["rigid_velocity"];
    double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0, k = 0;
    for (const auto& t : rv["travel"]) {
      const double a = t["recorded"].get<double>(), b = t["median"].get<double>();
      sx += a, sy += b, sxx += a * a, syy += b * b, sxy += a * b, k += 1;
    }
    const double va = sxx / k - sx * sx / (k * k), vb = syy / k - sy * sy / (k * k);
    const double want =
        va > 1e-12 && vb > 1e-12 ? (sxy / k - sx * sy / (k * k)) / std::sqrt(va * vb) : 0;
    EXPECT_NEAR(rv["categories"]["walk"]["travel_correlation"].get<double>(), want, 1e-9);
    EXPECT_NEAR(rv["travel_correlation"].get<double>(), want, 1e-9);
  }
  // Standing still is one of the 50 translations: never worse than zero velocity.
  EXPECT_LE(by["rigid_translations"]["ade"].get<double>(), zero["ade"].get<double>() + 1e-9);
  EXPECT_GT(by["rigid_translations"]["diversity"].get<double>(), 1.0);
  std::ifstream md_in(dir.file("report/report.md"));
  std::string md((std::istreambuf_iterator<char>(md_in)), {});
  EXPECT_NE(md.find("| zero_velocity |"), std::string::npos) << md;
  EXPECT_NE(md.find("vs zero velocity"), std::string::npos) << md;
  // An existing report is replaced only with --force; a file given as the folder is refused;
  // an existing dataset likewise.
  auto again = run("eval " + dir.file("eval.json") + " --out " + dir.file("report"));
  EXPECT_EQ(again.exit_code, 2) << again.output;
  EXPECT_NE(again.output.find("report.md exists"), std::string::npos) << again.output;
  EXPECT_EQ(
      run("eval " + dir.file("eval.json") + " --out " + dir.file("report") + " --force").exit_code,
      0);
  auto onto_file = run("eval " + dir.file("eval.json") + " --out " + dir.file("demo.npz"));
  EXPECT_EQ(onto_file.exit_code, 2) << onto_file.output;
  EXPECT_NE(onto_file.output.find("is a file"), std::string::npos) << onto_file.output;
  const auto size_before = std::filesystem::file_size(dir.file("demo.npz"));
  auto prep = run("prepare " + demo + " --out " + dir.file("demo.npz"));
  EXPECT_EQ(prep.exit_code, 2) << prep.output;
  EXPECT_NE(prep.output.find("--force"), std::string::npos) << prep.output;
  EXPECT_EQ(std::filesystem::file_size(dir.file("demo.npz")), size_before);
  // Fields of the wrong type are refused with the field named, never a crash.
  for (const auto& [field, config] :
       std::vector<std::pair<std::string, std::string>>{{"samples", "\"samples\": \"many\", "},
                                                        {"windows", "\"windows\": -3, "},
                                                        {"title", "\"title\": 7, "},
                                                        {"split", "\"split\": [1], "}}) {
    mojo::test::writeFile(
        dir.file("typed.json"),
        "{" + config + "\"dataset\": \"" + dir.file("demo.npz") + "\", \"runs\": [" + runs + "]}");
    auto t = run("eval " + dir.file("typed.json") + " --out " + dir.file("rt"));
    EXPECT_EQ(t.exit_code, 2) << field << ": " << t.output;
    EXPECT_NE(t.output.find("'" + field + "'"), std::string::npos) << t.output;
  }
  mojo::test::writeFile(dir.file("typed.json"),
                        "{\"dataset\": \"" + dir.file("demo.npz") +
                            "\", \"runs\": [{\"model\": \"m.pt\", \"projection\": \"yes\"}]}");
  auto tp = run("eval " + dir.file("typed.json") + " --out " + dir.file("rt"));
  EXPECT_EQ(tp.exit_code, 2) << tp.output;
  EXPECT_NE(tp.output.find("runs[0]: field 'projection' is \"yes\""), std::string::npos)
      << tp.output;
  // An unknown baseline, or a model field on a baseline run, is refused before anything runs.
  mojo::test::writeFile(dir.file("bad.json"), "{\"dataset\": \"" + dir.file("demo.npz") +
                                                  "\", \"runs\": [{\"baseline\": \"oracle\"}]}");
  auto bad = run("eval " + dir.file("bad.json") + " --out " + dir.file("r2"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("oracle"), std::string::npos) << bad.output;
  mojo::test::writeFile(
      dir.file("bad2.json"),
      "{\"dataset\": \"" + dir.file("demo.npz") +
          "\", \"runs\": [{\"baseline\": \"zero_velocity\", \"model\": \"m.pt\"}]}");
  auto bad2 = run("eval " + dir.file("bad2.json") + " --out " + dir.file("r3"));
  EXPECT_EQ(bad2.exit_code, 2);
  EXPECT_NE(bad2.output.find("'model'"), std::string::npos) << bad2.output;
}

TEST(MojoEval, ReportWithAndWithoutProjection) {
  mojo::test::TempDir dir;
  const std::string demo = mojo::test::demoClipPath();
  ASSERT_EQ(run("prepare " + demo + " --stride 20 --out " + dir.file("demo.npz")).exit_code, 0);
  const std::string model = trainTiny(dir, dir.file("demo.npz"), "CMU41", "run");
  mojo::test::writeFile(
      dir.file("eval.json"),
      "{\"dataset\": \"" + dir.file("demo.npz") +
          "\", \"split\": \"train\", \"samples\": 3, "
          "\"threads\": 1, \"runs\": [{\"name\": \"plain\", \"model\": \"" +
          model +
          "\"}, "
          "{\"name\": \"projected\", \"model\": \"" +
          model + "\", \"projection\": true}, {\"name\": \"contacts\", \"model\": \"" + model +
          "\", \"projection\": true, \"contacts\": true}], \"claims\": ["
          "{\"claim\": \"same\", \"kind\": \"within\", \"metric\": \"ade\", "
          "\"a\": \"plain\", \"b\": \"plain\"}, "
          "{\"claim\": \"strictly more\", \"kind\": \"greater\", \"metric\": "
          "\"diversity\", \"a\": \"plain\", \"b\": \"plain\"}, "
          "{\"claim\": \"vs truth\", \"kind\": \"at_most\", \"metric\": "
          "\"def_upper\", \"a\": \"projected\", \"b\": \"ground truth\", "
          "\"factor\": 1000}, "
          "{\"claim\": \"plus\", \"kind\": \"at_most_plus\", \"metric\": "
          "\"ground_penetration\", \"a\": \"contacts\", \"b\": \"projected\", "
          "\"tolerance\": 0}]}");
  auto e = run("eval " + dir.file("eval.json") + " --windows 2 --out " + dir.file("report"));
  ASSERT_EQ(e.exit_code, 0) << e.output;
  EXPECT_TRUE(std::filesystem::exists(dir.file("report/report.md")));
  std::ifstream in(dir.file("report/results.json"));
  std::string json((std::istreambuf_iterator<char>(in)), {});
  for (const char* key : {"\"ade\"", "\"mmade\"", "\"fse\"", "\"def_upper\"", "\"skating\"",
                          "\"bdf\"", "\"ground_truth\""})
    EXPECT_NE(json.find(key), std::string::npos) << key;
  {
    // Penetration is measured on fitted bodies only: the projected run and the ground truth.
    auto results = nlohmann::json::parse(json);
    EXPECT_FALSE(results["runs"][0].contains("self_penetration"));
    const double self = results["runs"][1]["self_penetration"].get<double>();
    EXPECT_GE(self, 0.0);
    EXPECT_LE(self, 1.0);
    EXPECT_GE(results["ground_truth"]["ground_penetration"].get<double>(), 0.0);
    EXPECT_LT(results["ground_truth"]["ground_depth"].get<double>(), 0.05);  // feet on the floor
    // Contacts: recorded per run, and no deeper below the floor than without them.
    EXPECT_FALSE(results["runs"][1]["contacts"].get<bool>());
    EXPECT_TRUE(results["runs"][2]["contacts"].get<bool>());
    EXPECT_LE(results["runs"][2]["ground_depth"].get<double>(),
              results["runs"][1]["ground_depth"].get<double>() + 1e-9);
  }
  // The claims: checked on the numbers, "no" where they do not hold.
  auto claims = nlohmann::json::parse(json)["claims"];
  ASSERT_EQ(claims.size(), 4u);
  EXPECT_TRUE(claims[0]["holds"].get<bool>());
  EXPECT_FALSE(claims[1]["holds"].get<bool>());  // x > x never holds
  EXPECT_TRUE(claims[2]["holds"].get<bool>());
  EXPECT_TRUE(claims[3]["holds"].get<bool>());  // contacts lift bodies out of the floor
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
  // Several sampling seeds: every number is the mean of the single-seed evaluations (run here
  // one by one), each seed's ADE / FDE listed; the baseline runs once.
  auto seedConfig = [&](int seed, int seeds) {
    return "{\"dataset\": \"" + dir.file("demo.npz") +
           "\", \"split\": \"train\", \"samples\": 3, \"threads\": 1, \"seed\": " +
           std::to_string(seed) + ", \"seeds\": " + std::to_string(seeds) +
           ", \"runs\": [{\"name\": \"plain\", \"model\": \"" + model +
           "\"}, {\"baseline\": \"zero_velocity\"}]}";
  };
  std::vector<double> ades, fdes, divs;
  for (int seed = 5; seed < 8; ++seed) {
    mojo::test::writeFile(dir.file("one_seed.json"), seedConfig(seed, 1));
    auto one =
        run("eval " + dir.file("one_seed.json") + " --windows 2 --force --out " + dir.file("rs1"));
    ASSERT_EQ(one.exit_code, 0) << one.output;
    std::ifstream one_in(dir.file("rs1/results.json"));
    const auto r1 = nlohmann::json::parse(one_in)["runs"][0];
    ades.push_back(r1["ade"].get<double>());
    fdes.push_back(r1["fde"].get<double>());
    divs.push_back(r1["diversity"].get<double>());
  }
  EXPECT_NE(ades[0], ades[1]);  // the seeds do sample differently
  mojo::test::writeFile(dir.file("seeds.json"), seedConfig(5, 3));
  auto multi = run("eval " + dir.file("seeds.json") + " --windows 2 --out " + dir.file("rs3"));
  ASSERT_EQ(multi.exit_code, 0) << multi.output;
  std::ifstream multi_in(dir.file("rs3/results.json"));
  const auto rs = nlohmann::json::parse(multi_in)["runs"];
  EXPECT_NEAR(rs[0]["ade"].get<double>(), (ades[0] + ades[1] + ades[2]) / 3, 1e-9);
  EXPECT_NEAR(rs[0]["fde"].get<double>(), (fdes[0] + fdes[1] + fdes[2]) / 3, 1e-9);
  EXPECT_NEAR(rs[0]["diversity"].get<double>(), (divs[0] + divs[1] + divs[2]) / 3, 1e-9);
  ASSERT_EQ(rs[0]["seed_ade"].size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(rs[0]["seed_ade"][i].get<double>(), ades[i], 1e-12);
  EXPECT_GT(rs[0]["ade_seed_sd"].get<double>(), 0.0);
  EXPECT_FALSE(rs[1].contains("seed_ade"));  // zero velocity: once
  std::ifstream rs_md(dir.file("rs3/report.md"));
  const std::string seeds_md((std::istreambuf_iterator<char>(rs_md)), {});
  EXPECT_NE(seeds_md.find("seeds 5-7"), std::string::npos) << seeds_md;
  EXPECT_NE(seeds_md.find("## Sampling seeds"), std::string::npos) << seeds_md;
  mojo::test::writeFile(dir.file("seeds0.json"), seedConfig(0, 0));
  EXPECT_EQ(run("eval " + dir.file("seeds0.json") + " --out " + dir.file("rs0")).exit_code, 2);
  // Table 5's protocol: measured on joints, a joints model beside the marker model.
  const std::string joints_model = trainTiny(dir, dir.file("demo.npz"), "joints", "run_joints");
  const std::string joints_runs =
      "\"runs\": [{\"name\": \"joints\", \"model\": \"" + joints_model +
      "\"}, {\"name\": \"joints, projection\", \"model\": \"" + joints_model +
      "\", \"projection\": true}, {\"name\": \"markers\", \"model\": \"" + model + "\"}]";
  mojo::test::writeFile(dir.file("eval_joints.json"),
                        "{\"dataset\": \"" + dir.file("demo.npz") +
                            "\", \"split\": \"train\", \"samples\": 3, \"threads\": 1, "
                            "\"measure\": \"joints\", " +
                            joints_runs + "}");
  auto ej = run("eval " + dir.file("eval_joints.json") + " --windows 2 --out " + dir.file("rj"));
  ASSERT_EQ(ej.exit_code, 0) << ej.output;
  std::ifstream jin(dir.file("rj/results.json"));
  auto rj = nlohmann::json::parse(std::string((std::istreambuf_iterator<char>(jin)), {}));
  ASSERT_EQ(rj["runs"].size(), 3u);
  EXPECT_EQ(rj["measure"], "joints");
  // Bone lengths change in the network's joints, not in fitted bodies' (nor the ground truth's).
  EXPECT_GT(rj["runs"][0]["bdf"].get<double>(), 1e-3);
  EXPECT_LT(rj["runs"][1]["bdf"].get<double>(), 1e-4);
  EXPECT_LT(rj["runs"][2]["bdf"].get<double>(), 1e-4);  // marker model: its fitted bodies
  EXPECT_LT(rj["ground_truth"]["bdf"].get<double>(), 1e-4);
  EXPECT_FALSE(rj["runs"][0].contains("def_upper"));  // a joints model has no markers
  EXPECT_TRUE(rj["runs"][2].contains("def_upper"));
  EXPECT_GT(rj["runs"][0]["ade"].get<double>(), 0.0);
  // A joints model cannot be measured on markers.
  mojo::test::writeFile(dir.file("eval_joints_bad.json"),
                        "{\"dataset\": \"" + dir.file("demo.npz") +
                            "\", \"split\": \"train\", \"samples\": 2, " + joints_runs + "}");
  auto jb =
      run("eval " + dir.file("eval_joints_bad.json") + " --windows 1 --out " + dir.file("rb"));
  EXPECT_EQ(jb.exit_code, 2);
  EXPECT_NE(jb.output.find("measure it on joints"), std::string::npos) << jb.output;
  // mojo predict (and the Studio) need a marker model: a clear refusal.
  auto pj = run("predict --model " + joints_model + " --dataset " + dir.file("demo.npz") +
                " --window 0 --out " + dir.file("p.npz"));
  EXPECT_EQ(pj.exit_code, 2);
  EXPECT_NE(pj.output.find("a joints model"), std::string::npos) << pj.output;
  EXPECT_FALSE(std::filesystem::exists(dir.file("p.npz")));
  mojo::test::writeFile(dir.file("bad_measure.json"), "{\"dataset\": \"" + dir.file("demo.npz") +
                                                          "\", \"measure\": \"bones\", " +
                                                          joints_runs + "}");
  auto bm = run("eval " + dir.file("bad_measure.json") + " --out " + dir.file("rm"));
  EXPECT_EQ(bm.exit_code, 2);
  EXPECT_NE(bm.output.find("measure must be"), std::string::npos) << bm.output;
  // --check validates without predicting; a claim naming no run is refused before any run.
  auto check = run("eval " + dir.file("eval.json") + " --check");
  EXPECT_EQ(check.exit_code, 0) << check.output;
  EXPECT_NE(check.output.find("3 runs, 4 claims"), std::string::npos) << check.output;
  mojo::test::writeFile(dir.file("badname.json"),
                        "{\"dataset\": \"" + dir.file("demo.npz") +
                            "\", \"runs\": [{\"name\": \"plain\", \"model\": \"" + model +
                            "\"}], \"claims\": [{\"claim\": \"c\", \"kind\": \"less\", "
                            "\"metric\": \"ade\", \"a\": \"plain\", \"b\": \"plian\"}]}");
  auto bn = run("eval " + dir.file("badname.json") + " --out " + dir.file("r4"));
  EXPECT_EQ(bn.exit_code, 2);
  EXPECT_NE(bn.output.find("\"plian\" is neither a run's name"), std::string::npos) << bn.output;
  EXPECT_FALSE(std::filesystem::exists(dir.file("r4")));
  mojo::test::writeFile(dir.file("bad.json"), "{\"dataset\": \"x\", \"runz\": []}");
  auto bad = run("eval " + dir.file("bad.json") + " --out " + dir.file("r2"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("runz"), std::string::npos);
}

}  // namespace
