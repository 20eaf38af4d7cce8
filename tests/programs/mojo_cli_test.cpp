// Runs the `mojo` binary: help texts, the bundled demo clip, and bad input.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/body/body_model_file.h"
#include "engine/body/marker_layout.h"
#include "engine/export/obj_mesh.h"
#include "engine/io/file_io.h"
#include "engine/io/npz.h"
#include "tests/engine/body/synthetic_body.h"
#include "tests/programs/run_program.h"
#include "tests/test_assets.h"
#include "tests/test_util.h"

namespace {
using mojo::test::Result;
using mojo::test::run;

const std::string kDemo = mojo::test::demoClipPath();

TEST(MojoCli, HelpForEveryCommand) {
  Result top = run("--help");
  EXPECT_EQ(top.exit_code, 0);
  EXPECT_NE(top.output.find("info"), std::string::npos);
  Result info = run("info --help");
  EXPECT_EQ(info.exit_code, 0);
  EXPECT_NE(info.output.find("--units"), std::string::npos);
  EXPECT_EQ(run("").exit_code, 2);
  EXPECT_EQ(run("frobnicate").exit_code, 2);
}

TEST(MojoCli, InfoOnTheDemoClip) {
  Result r = run("info " + kDemo);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("bvh"), std::string::npos);
  EXPECT_NE(r.output.find("frames"), std::string::npos);
  EXPECT_NE(r.output.find("height"), std::string::npos);
  Result j = run("info --json " + kDemo);
  ASSERT_EQ(j.exit_code, 0);
  EXPECT_NE(j.output.find("\"fps\":"), std::string::npos);
}

TEST(MojoCli, BadFilesExitNonZeroWithAReadableMessage) {
  mojo::test::TempDir dir;
  mojo::test::writeFile(dir.file("broken.bvh"), "HIERARCHY\nROOT a\n{\nOFFSET 0 x 0\n");
  Result r = run("info " + dir.file("broken.bvh"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("broken.bvh:4:"), std::string::npos) << r.output;
  Result missing = run("info " + dir.file("nope.bvh"));
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.output.find("cannot open"), std::string::npos);
  mojo::test::writeFile(dir.file("junk.npz"), "PK not really");
  Result junk = run("info " + dir.file("junk.npz"));
  EXPECT_EQ(junk.exit_code, 1);
  EXPECT_NE(junk.output.find("junk.npz"), std::string::npos);
  // One bad file does not hide the good ones.
  Result mixed = run("info " + dir.file("nope.bvh") + " " + kDemo);
  EXPECT_EQ(mixed.exit_code, 1);
  EXPECT_NE(mixed.output.find("demo_walk.bvh"), std::string::npos);
  EXPECT_EQ(run("info --units parsec " + kDemo).exit_code, 2);
  EXPECT_EQ(run("info --fps abc " + kDemo).exit_code, 2);
  EXPECT_EQ(run("info --bogus " + kDemo).exit_code, 2);
}

// Names that are not UTF-8 (a joint, the file name itself): JSON output replaces the bytes
// (U+FFFD) instead of aborting; prepare reads such a file like any other.
TEST(MojoCli, NonUtf8NamesAreReplacedInJson) {
  mojo::test::TempDir dir;
  std::string text = *mojo::engine::readFile(kDemo);
  text.insert(text.find("JOINT ") + 6, "\xff\xfe");
  const std::string odd_name = dir.file("na\xefve.bvh");
  mojo::test::writeFile(odd_name, text);
  Result r = run("info --json '" + odd_name + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto j = nlohmann::json::parse(r.output.substr(r.output.find('{')), nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << r.output;
  EXPECT_NE(j.dump().find("\xef\xbf\xbd"), std::string::npos);  // U+FFFD
  r = run("prepare " + dir.path().string() + " --out " + dir.file("d.npz"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

TEST(MojoCli, BodyBuildWritesTheBuiltinBodyAndItsMarkers) {
  mojo::test::TempDir dir;
  Result r = run("body build --out " + dir.file("b.npz"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir.file("b_CMU41.json")));
  EXPECT_TRUE(std::filesystem::exists(dir.file("b_SSM2_67.json")));
  Result info = run("body info " + dir.file("b.npz"));
  EXPECT_EQ(info.exit_code, 0);
  EXPECT_NE(info.output.find("MOJO built-in body"), std::string::npos) << info.output;
  Result check = run("body layout " + dir.file("b_SSM2_67.json") + " --model " + dir.file("b.npz"));
  EXPECT_EQ(check.exit_code, 0) << check.output;
  // The committed asset is what the command makes.
  auto shipped = mojo::engine::loadBodyModel(mojo::test::bodyPath(mojo::test::kBuiltinBody));
  auto made = mojo::engine::loadBodyModel(dir.file("b.npz"));
  ASSERT_TRUE(shipped.ok() && made.ok());
  ASSERT_EQ(shipped->numVertices(), made->numVertices());
  double worst = 0;
  for (std::size_t i = 0; i < made->arrays().v_template.size(); ++i) {
    worst =
        std::max(worst, std::abs(shipped->arrays().v_template[i] - made->arrays().v_template[i]));
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_EQ(run("body build --out " + dir.file("x.npz") + " --grid 0.5").exit_code, 2);
  EXPECT_EQ(run("body build").exit_code, 2);
  // An existing body or layout is not replaced without --force.
  EXPECT_EQ(run("body build --out " + dir.file("b.npz")).exit_code, 2);
  EXPECT_EQ(run("body build --out " + dir.file("b.npz") + " --force").exit_code, 0);
}

TEST(MojoCli, FitRetargetsTheDemoClip) {
  mojo::test::TempDir dir;
  Result r = run("fit " + kDemo + " --fps 15 --out " + dir.file("fit.npz"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("joint residuals: mean"), std::string::npos) << r.output;
  auto npz = mojo::engine::NpzFile::read(dir.file("fit.npz"));
  ASSERT_TRUE(npz.ok()) << npz.error().message();
  // 8 s at 15 fps: 121 frames; the default (MakeHuman) body has 52 joints; CMU-41 markers.
  EXPECT_EQ(npz->get("poses")->shape, (std::vector<std::int64_t>{121, 156}));
  EXPECT_EQ(npz->get("markers")->shape, (std::vector<std::int64_t>{121, 41, 3}));
  EXPECT_EQ(npz->get("joints")->shape, (std::vector<std::int64_t>{121, 52, 3}));
  auto errors = npz->get("joint_errors")->toDoubles();
  double sum = 0;
  for (double e : errors) sum += e;
  EXPECT_LT(sum / errors.size(), 0.005);  // metres: the demo's skeleton fits within 5 mm
  // The spine stays anatomical (it folded to -55 / +110 / -50 degrees before the bone-group
  // scales): every spine and neck joint within 20 degrees of rest on this walk.
  EXPECT_NE(r.output.find("share > 35"), std::string::npos) << r.output;
  const auto poses = npz->get("poses")->toDoubles();
  for (int f = 0; f < 121; ++f) {
    for (int j : {3, 6, 9, 12}) {
      const double* a = poses.data() + f * 156 + 3 * j;
      EXPECT_LT(std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]), 20 * 3.14159265 / 180)
          << "frame " << f << " joint " << j;
    }
  }
  // The built-in body remains available.
  Result builtin =
      run("fit " + kDemo + " --fps 15 --model " + mojo::test::bodyPath(mojo::test::kBuiltinBody) +
          " --out " + dir.file("fit_builtin.npz"));
  ASSERT_EQ(builtin.exit_code, 0) << builtin.output;
  EXPECT_EQ(run("fit " + dir.file("absent.bvh") + " --out " + dir.file("x.npz")).exit_code, 1);
  EXPECT_EQ(run("fit " + kDemo + " --fps -3 --out " + dir.file("x.npz")).exit_code, 2);
  EXPECT_EQ(run("fit " + kDemo).exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(dir.file("x.npz")));
}

TEST(MojoCli, BodyInfoAndExport) {
  mojo::test::TempDir dir;
  auto model = mojo::engine::BodyModel::fromArrays(mojo::test::syntheticBodyArrays());
  ASSERT_TRUE(model.ok());
  ASSERT_TRUE(mojo::engine::saveBodyModel(*model, dir.file("body.npz")).ok());
  mojo::engine::MarkerLayout layout;
  layout.name = "test";
  layout.names = {"A", "B"};
  layout.vertex_ids = {0, 59};
  ASSERT_TRUE(mojo::engine::saveMarkerLayout(layout, dir.file("markers.json")).ok());

  Result info = run("body info --joints " + dir.file("body.npz"));
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find("60 vertices, 20 triangles"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("knee"), std::string::npos);

  Result ex = run("body export " + dir.file("body.npz") +
                  " --betas 1,-1 --pose 'knee=90,0,0' --degrees --markers " +
                  dir.file("markers.json") + " --out " + dir.file("posed.obj"));
  ASSERT_EQ(ex.exit_code, 0) << ex.output;
  auto obj = mojo::engine::readObj(dir.file("posed.obj"));
  ASSERT_TRUE(obj.ok()) << obj.error().message();
  EXPECT_EQ(obj->vertices.size(), 60u + 2 * 42u);  // body + two subdivided icospheres

  EXPECT_EQ(run("body export " + dir.file("body.npz") + " --pose 'elbow=1,0,0' --out " +
                dir.file("x.obj"))
                .exit_code,
            2);
  EXPECT_EQ(
      run("body export " + dir.file("body.npz") + " --betas 1,2,3,4,5 --out " + dir.file("x.obj"))
          .exit_code,
      2);
  Result missing = run("body info " + dir.file("absent.npz"));
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.output.find("absent.npz"), std::string::npos);
  EXPECT_EQ(run("body frobnicate").exit_code, 2);

  // AMASS motion summarised with a body model: the stature for its betas.
  mojo::engine::NpzFile amass;
  amass.set("poses", mojo::engine::makeNpyArray(std::vector<double>(2 * 156, 0.0), {2, 156}));
  amass.set("trans", mojo::engine::makeNpyArray(std::vector<double>(6, 0.0), {2, 3}));
  amass.set("betas", mojo::engine::makeNpyArray(std::vector<double>(16, 0.0), {16}));
  amass.set("mocap_framerate", mojo::engine::makeNpyArray(std::vector<double>{60.0}, {}));
  ASSERT_TRUE(amass.write(dir.file("motion.npz")).ok());
  Result plain = run("info " + dir.file("motion.npz"));
  EXPECT_EQ(plain.exit_code, 0) << plain.output;
  EXPECT_NE(plain.output.find("--model"), std::string::npos);
  Result with_model = run("info --model " + dir.file("body.npz") + " " + dir.file("motion.npz"));
  EXPECT_EQ(with_model.exit_code, 0) << with_model.output;
  EXPECT_NE(with_model.output.find("for these betas"), std::string::npos) << with_model.output;
}

}  // namespace

// `mojo body build --makehuman` makes the shipped MakeHuman body and its transferred layouts.
TEST(MojoCli, BodyBuildMakeHumanMakesTheShippedAssets) {
  const std::string shared = mojo::test::sharedDir();
  if (shared.empty()) GTEST_SKIP() << "../shared is absent: skipping the MakeHuman conversion";
  mojo::test::TempDir dir;
  Result r =
      run("body build --makehuman " + shared + "/data/body/makehuman_cc0 --markers-from " + shared +
          "/reference/smpl-template-meshes/human_neutral.obj --out " + dir.file("mh.npz"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("52 joints, 16 shape components"), std::string::npos) << r.output;
  for (const char* layout : {"CMU41", "SSM2_67"}) {
    auto made = mojo::engine::loadMarkerLayout(dir.file(std::string("mh_") + layout + ".json"));
    auto shipped =
        mojo::engine::loadMarkerLayout(mojo::test::layoutPath(mojo::test::kMakeHumanBody, layout));
    ASSERT_TRUE(made.ok() && shipped.ok());
    EXPECT_EQ(made->names, shipped->names);
    EXPECT_EQ(made->vertex_ids, shipped->vertex_ids) << layout;
  }
  EXPECT_EQ(
      run("body build --makehuman " + dir.file("absent") + " --out " + dir.file("x.npz")).exit_code,
      1);
}
