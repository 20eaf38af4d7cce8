// The MakeHuman readers and macro rules on small texts made here: formats as SOURCE.md
// describes them (quads with uvs, ".012" spellings, alphabetical bone order), and refusals that
// name the file, line or field.
#include "engine/body/makehuman_files.h"

#include <gtest/gtest.h>

#include "engine/body/makehuman_body.h"
#include "engine/body/makehuman_phenotype.h"

namespace mojo::engine {
namespace {

TEST(MakeHumanObj, QuadsWithTextureCoordinates) {
  const std::string obj =
      "# basemesh hm08\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\n"
      "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\ng body\ns off\nf 1/1 2/2 3/3 4/4\nf 2/2 5/1 3/3\n";
  auto mesh = parseMakeHumanObj(obj, "base.obj");
  ASSERT_TRUE(mesh.ok()) << mesh.error().message();
  EXPECT_EQ(mesh->vertices.size(), 5u);
  EXPECT_EQ(mesh->uvs.size(), 4u);
  ASSERT_EQ(mesh->faces.size(), 2u);
  EXPECT_EQ(mesh->faces[0], (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(mesh->uv_faces[1], (std::vector<int>{1, 0, 2}));
}

TEST(MakeHumanObj, RefusalsNameTheLine) {
  auto bad = parseMakeHumanObj("v 0 0 0\nv 1 0 0\nf 1 2 7\n", "base.obj");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message().find("base.obj"), std::string::npos);
  EXPECT_NE(bad.error().message().find("3"), std::string::npos);
  EXPECT_FALSE(parseMakeHumanObj("v 0 nan 0\nf 1 1 1\n", "x.obj").ok());
  EXPECT_FALSE(parseMakeHumanObj("v 0 0 0\n", "x.obj").ok());  // no faces
  // A word where a number belongs: the message names it and its line.
  for (const char* text : {"v 0 0 0\nv 1 zed 0\nf 1 2 2\n", "v 0 0 0\nvt zed 1\nvt 0 0\n"}) {
    auto word = parseMakeHumanObj(text, "w.obj");
    ASSERT_FALSE(word.ok());
    EXPECT_NE(word.error().message().find("'zed' is not a number"), std::string::npos)
        << word.error().message();
    EXPECT_NE(word.error().message().find(":2"), std::string::npos) << word.error().message();
  }
}

TEST(MakeHumanTarget, SparseOffsetsWithStrippedSpellings) {
  auto t = parseMakeHumanTarget("# CC0\n0 .012 -.004 0\n3 1.5 0 -2\n", "a.target", 4);
  ASSERT_TRUE(t.ok()) << t.error().message();
  ASSERT_EQ(t->offsets.size(), 2u);
  EXPECT_EQ(t->offsets[1].first, 3);
  EXPECT_DOUBLE_EQ(t->offsets[0].second.x(), 0.012);
  EXPECT_DOUBLE_EQ(t->offsets[0].second.y(), -0.004);
  auto out = parseMakeHumanTarget("# c\n4 0 0 0\n", "b.target", 4);
  ASSERT_FALSE(out.ok());
  EXPECT_NE(out.error().message().find("b.target"), std::string::npos);
  EXPECT_NE(out.error().message().find(":2"), std::string::npos) << out.error().message();
  EXPECT_FALSE(parseMakeHumanTarget("0 1 2\n", "c.target", 4).ok());
  EXPECT_FALSE(parseMakeHumanTarget("0 1 2 1e9\n", "d.target", 4).ok());
  auto word = parseMakeHumanTarget("0 1 2 3\n1 0 x1 0\n", "e.target", 4);
  ASSERT_FALSE(word.ok());
  EXPECT_NE(word.error().message().find("'x1' is not a number"), std::string::npos)
      << word.error().message();
}

TEST(MakeHumanSkeleton, ParentsComeFirstAndCyclesAreRefused) {
  const std::string skel = R"({"bones": {
      "b_child": {"head": "j1", "tail": "j2", "parent": "a_root"},
      "a_root": {"head": "j0", "tail": "j1", "parent": null},
      "c_grandchild": {"head": "j2", "tail": "j0", "parent": "b_child"}},
    "joints": {"j0": [0, 1], "j1": [2], "j2": [3]}})";
  auto s = parseMakeHumanSkeleton(skel, "x.mhskel", 4);
  ASSERT_TRUE(s.ok()) << s.error().message();
  ASSERT_EQ(s->bones.size(), 3u);
  EXPECT_EQ(s->bones[0].name, "a_root");
  EXPECT_LT(s->findBone("b_child"), s->findBone("c_grandchild"));
  EXPECT_EQ(s->joints.at("j0"), (std::vector<int>{0, 1}));
  const std::string cycle = R"({"bones": {
      "a": {"head": "j0", "tail": "j0", "parent": "b"}, "b": {"head": "j0", "tail": "j0", "parent": "a"}},
    "joints": {"j0": [0]}})";
  EXPECT_FALSE(parseMakeHumanSkeleton(cycle, "c.mhskel", 4).ok());
  auto missing = parseMakeHumanSkeleton(
      R"({"bones": {"a": {"head": "j9", "tail": "j0"}}, "joints": {"j0": [0]}})", "m.mhskel", 4);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message().find("j9"), std::string::npos);
  EXPECT_FALSE(
      parseMakeHumanSkeleton(R"({"bones": {}, "joints": {"j0": [7]}})", "v.mhskel", 4).ok());
}

TEST(MakeHumanWeights, ListsPerBoneAndRefusals) {
  auto w = parseMakeHumanWeights(R"({"weights": {"spine": [[0, 0.5], [2, 1]]}})", "w.json", 3);
  ASSERT_TRUE(w.ok()) << w.error().message();
  EXPECT_EQ(w->at("spine").size(), 2u);
  auto bad = parseMakeHumanWeights(R"({"weights": {"spine": [[0, 0.5], [5, 1]]}})", "w.json", 3);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message().find("weights.spine[1]"), std::string::npos);
  EXPECT_FALSE(parseMakeHumanWeights(R"({"weights": {"a": [[0, -1]]}})", "w.json", 3).ok());
  EXPECT_FALSE(parseMakeHumanWeights("{not json", "w.json", 3).ok());
}

TEST(MakeHumanMirror, InvolutionChecked) {
  auto m = parseMakeHumanMirror("0 1 l\n1 0 r\n2 2 m\n", "m", 3);
  ASSERT_TRUE(m.ok()) << m.error().message();
  EXPECT_EQ(*m, (std::vector<int>{1, 0, 2}));
  EXPECT_FALSE(parseMakeHumanMirror("0 1 l\n1 2 r\n2 2 m\n", "m", 3).ok());
  EXPECT_FALSE(parseMakeHumanMirror("0 1 l\n1 0 r\n", "m", 3).ok());  // vertex 2 missing
}

TEST(MakeHumanPhenotype, TheDefaultHumanIsTheSixYoungRaceTargets) {
  const auto f = makeHumanFactors(MakeHumanPhenotype{});
  EXPECT_NEAR(*makeHumanTargetWeight("caucasian-female-young.target.gz", f), 1.0 / 6, 1e-12);
  EXPECT_NEAR(*makeHumanTargetWeight("african-male-young", f), 1.0 / 6, 1e-12);
  EXPECT_EQ(*makeHumanTargetWeight("asian-male-old", f), 0.0);
  EXPECT_EQ(*makeHumanTargetWeight("height/male-young-averagemuscle-averageweight-maxheight", f),
            0.0);
  EXPECT_EQ(*makeHumanTargetWeight("universal-male-young-maxmuscle-averageweight", f), 0.0);
  EXPECT_NEAR(*makeHumanTargetWeight("universal-female-young-averagemuscle-averageweight", f), 0.5,
              1e-12);
  // averagecup-averagefirmness would be 1 at the defaults; MakeHuman ships no such file.
  EXPECT_EQ(*makeHumanTargetWeight(
                "breast/female-young-averagemuscle-averageweight-maxcup-averagefirmness", f),
            0.0);
  auto bad = makeHumanTargetWeight("height/male-teen-maxheight", f);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message().find("'teen'"), std::string::npos);
}

TEST(MakeHumanPhenotype, AgeWeightAndBreastRules) {
  MakeHumanPhenotype p;
  p.age = 0.1875;  // 10 years: all child
  auto f = makeHumanFactors(p);
  EXPECT_NEAR(f["child"], 1, 1e-3);
  EXPECT_NEAR(f["young"] + f["baby"] + f["old"], 0, 1e-3);
  p.age = 0.75;  // between young and old
  f = makeHumanFactors(p);
  EXPECT_NEAR(f["young"], 0.5, 1e-12);
  EXPECT_NEAR(f["old"], 0.5, 1e-12);
  p.weight = 0.75;
  p.cupsize = 0.25;
  f = makeHumanFactors(p);
  EXPECT_NEAR(f["maxweight"], 0.5, 1e-12);
  EXPECT_NEAR(f["averageweight"], 0.5, 1e-12);
  EXPECT_NEAR(f["mincup"], 0.5, 1e-12);
  EXPECT_NEAR(f["averagecup"], 0.5, 1e-12);
  EXPECT_NEAR(makeHumanAgeYears(makeHumanAgeVariable(47)), 47, 1e-9);
  EXPECT_NEAR(makeHumanAgeYears(0.5), 25, 1e-12);
  p.gender = 1.5;
  EXPECT_FALSE(p.validate().ok());
}

TEST(MakeHumanPhenotype, SampledAdultsStayInTheirRanges) {
  AdultPopulation pop;
  std::mt19937_64 a(7), b(7);
  int male = 0;
  for (int i = 0; i < 500; ++i) {
    const MakeHumanPhenotype p = sampleAdult(pop, &a);
    EXPECT_TRUE(p.validate().ok());
    EXPECT_GE(makeHumanAgeYears(p.age), pop.min_age_years - 1e-9);
    EXPECT_LE(makeHumanAgeYears(p.age), pop.max_age_years + 1e-9);
    EXPECT_TRUE(p.gender <= pop.max_female || p.gender >= pop.min_male);
    EXPECT_NEAR(p.african + p.asian + p.caucasian, 1, 1e-12);
    male += p.gender >= pop.min_male;
    EXPECT_EQ(p.height, sampleAdult(pop, &b).height);  // same seed, same draws
  }
  EXPECT_GT(male, 200);
  EXPECT_LT(male, 300);
  pop.max_age_years = 95;
  EXPECT_FALSE(pop.validate().ok());
}

TEST(SmplhSkeleton, FiftyTwoJointsWithSmplhParents) {
  const auto& names = smplhJointNames();
  const auto& parents = smplhParents();
  ASSERT_EQ(names.size(), 52u);
  ASSERT_EQ(parents.size(), 52u);
  EXPECT_EQ(names[22], "left_index1");
  EXPECT_EQ(names[36], "left_thumb3");
  EXPECT_EQ(names[37], "right_index1");
  EXPECT_EQ(parents[22], 20);
  EXPECT_EQ(parents[23], 22);
  EXPECT_EQ(parents[37], 21);
  EXPECT_EQ(parents[49], 21);  // right_thumb1
  for (int j = 1; j < 52; ++j) EXPECT_LT(parents[j], j);
  MakeHumanBuildOptions o;
  o.num_shapes = 0;
  EXPECT_FALSE(o.validate().ok());
}

}  // namespace
}  // namespace mojo::engine
