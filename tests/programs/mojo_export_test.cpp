// `mojo export` on hostile prediction files: arrays shorter than the poses say, non-finite or
// absurd values, a string fps, wrong names. Each is refused with exit 1 and a message naming the
// file and the array or field; nothing is written. Also --face-z and --name.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "engine/io/file_io.h"
#include "engine/io/npz.h"
#include "tests/programs/run_program.h"
#include "tests/test_assets.h"
#include "tests/test_util.h"

namespace {

using mojo::test::Result;
using mojo::test::run;
namespace engine = mojo::engine;

class MojoExportInput : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new mojo::test::TempDir;
    const std::string demo = mojo::test::demoClipPath();
    Result r = run("predict " + demo + " --frame 46 --samples 2 --out " + pred());
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string pred() { return dir_->file("p.npz"); }

  // The prediction with one array replaced; returns the new file's path.
  static std::string tampered(const std::string& name, const std::string& key,
                              engine::NpyArray array) {
    auto npz = engine::NpzFile::read(pred());
    EXPECT_TRUE(npz.ok());
    npz->set(key, std::move(array));
    const std::string path = dir_->file(name + ".npz");
    EXPECT_TRUE(npz->write(path).ok());
    return path;
  }
  static mojo::test::TempDir* dir_;
};
mojo::test::TempDir* MojoExportInput::dir_ = nullptr;

void expectRefused(const std::string& file, const std::string& needle) {
  for (const std::string out : {"x.glb", "x.bvh"}) {
    const std::string target = std::filesystem::path(file).parent_path() / out;
    const std::string flag = out == "x.glb" ? " --out " : " --bvh ";
    Result r = run("export " + file + flag + target);
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find(file), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(needle), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(target)) << target;
  }
}

TEST_F(MojoExportInput, ShortArraysAreRefusedWithTheirShapes) {
  auto npz = *engine::NpzFile::read(pred());
  const auto trans = *npz.get("trans");
  std::vector<float> t = trans.toFloats();
  t.resize(std::size_t(trans.shape[0] * (trans.shape[1] / 2) * 3));
  expectRefused(tampered("short_trans", "trans",
                         engine::makeNpyArray(t, {trans.shape[0], trans.shape[1] / 2, 3})),
                "trans has shape");
  expectRefused(tampered("short_htrans", "history_trans",
                         engine::makeNpyArray(std::vector<float>(6, 0.f), {2, 3})),
                "history_trans has shape");
  expectRefused(
      tampered("many_betas", "betas", engine::makeNpyArray(std::vector<double>(1000, 0.0), {1000})),
      "shape components");
  expectRefused(tampered("text_poses", "trans", engine::makeNpyStrings({"a", "b"})), "trans");
}

TEST_F(MojoExportInput, NonFiniteAndAbsurdValuesAreRefused) {
  auto npz = *engine::NpzFile::read(pred());
  const auto trans = *npz.get("trans");
  for (float bad : {std::nanf(""), INFINITY, 1e9f}) {
    std::vector<float> t = trans.toFloats();
    t[7] = bad;
    expectRefused(tampered("bad_trans", "trans", engine::makeNpyArray(t, trans.shape)),
                  "trans element 7");
  }
}

TEST_F(MojoExportInput, AStringFpsIsRefused) {
  auto npz = *engine::NpzFile::read(pred());
  auto meta = nlohmann::json::parse(npz.get("meta")->toStrings()[0]);
  meta["fps"] = "15";
  expectRefused(tampered("string_fps", "meta", engine::makeNpyString(meta.dump())),
                "\"fps\" is \"15\"");
  meta["fps"] = -3;
  expectRefused(tampered("negative_fps", "meta", engine::makeNpyString(meta.dump())),
                "\"fps\" is -3");
}

TEST_F(MojoExportInput, NameAndFaceZ) {
  Result r = run("export " + pred() + " --name 'a b' --out " + dir_->file("n.glb"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--name"), std::string::npos) << r.output;
  r = run("export " + pred() + " --name Walker --face-z --out " + dir_->file("n.glb"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // The GLB's JSON chunk names the armature.
  const std::string glb = *engine::readFile(dir_->file("n.glb"));
  EXPECT_NE(glb.find("\"Walker\""), std::string::npos);
  EXPECT_NE(glb.find("\"Walker_mesh\""), std::string::npos);
}

}  // namespace
