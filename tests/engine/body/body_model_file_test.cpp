#include "engine/body/body_model_file.h"

#include <gtest/gtest.h>

#include "engine/body/marker_layout.h"
#include "tests/engine/body/synthetic_body.h"
#include "tests/test_util.h"

namespace mojo::engine {
namespace {

TEST(BodyModelFile, SaveLoadRoundTrip) {
  test::TempDir dir;
  auto model = BodyModel::fromArrays(test::syntheticBodyArrays());
  ASSERT_TRUE(model.ok());
  ASSERT_TRUE(saveBodyModel(*model, dir.file("body.npz")).ok());
  auto again = loadBodyModel(dir.file("body.npz"));
  ASSERT_TRUE(again.ok()) << again.error().message();
  EXPECT_EQ(again->numVertices(), 60);
  EXPECT_EQ(again->arrays().parents, model->arrays().parents);
  BodyPose pose = test::randomPose(*model, 2);
  auto a = model->evaluate(pose), b = again->evaluate(pose);
  for (int v = 0; v < 60; ++v) EXPECT_EQ(a->vertices[v], b->vertices[v]);
}

TEST(BodyModelFile, KeepsAtMostMaxShapes) {
  test::TempDir dir;
  auto model = BodyModel::fromArrays(test::syntheticBodyArrays(8));
  ASSERT_TRUE(saveBodyModel(*model, dir.file("b.npz")).ok());
  BodyModelLoadOptions options;
  options.max_shapes = 5;
  auto few = loadBodyModel(dir.file("b.npz"), options);
  ASSERT_TRUE(few.ok()) << few.error().message();
  EXPECT_EQ(few->numShapes(), 5);
  BodyPose pose = model->restPose();
  pose.betas = {0.3, -0.2, 0.1, 0.5, 1.0};
  EXPECT_LT((model->evaluate(pose)->vertices[9] - few->evaluate(pose)->vertices[9]).norm(), 1e-15);
}

TEST(BodyModelFile, BadFilesAreClear) {
  test::TempDir dir;
  auto model = BodyModel::fromArrays(test::syntheticBodyArrays());
  ASSERT_TRUE(saveBodyModel(*model, dir.file("b.npz")).ok());
  auto npz = NpzFile::read(dir.file("b.npz"));
  NpzFile broken = *npz;
  broken.set("weights", makeNpyArray(std::vector<double>(60 * 4, 0.25), {60, 4}));
  auto w = bodyModelFromNpz(*NpzFile::parse(broken.serialize(), "w.npz"));
  ASSERT_FALSE(w.ok());
  EXPECT_NE(w.error().message().find("'weights' must have shape (60, 5)"), std::string::npos)
      << w.error().message();
  NpzFile missing;
  for (const auto& k : npz->keys()) {
    if (k != "J_regressor") missing.set(k, *npz->get(k));
  }
  auto m = bodyModelFromNpz(*NpzFile::parse(missing.serialize(), "m.npz"));
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.error().message().find("'J_regressor'"), std::string::npos);
  EXPECT_FALSE(loadBodyModel(dir.file("absent.npz")).ok());
}

TEST(MarkerLayout, ParseSaveAndValidate) {
  const char* json =
      R"({"surface_model_type": "smplx", "markersets": [{"distance_from_skin": 0.0095,
      "marker_radius": 0.0095, "type": "body", "indices": {"C7": 3, "CLAV": 0, "LANK": 59}}]})";
  auto layout = parseMarkerLayout(json, "x.json");
  ASSERT_TRUE(layout.ok()) << layout.error().message();
  EXPECT_EQ(layout->names, (std::vector<std::string>{"C7", "CLAV", "LANK"}));  // file order kept
  EXPECT_EQ(layout->vertex_ids, (std::vector<int>{3, 0, 59}));
  auto again = parseMarkerLayout(formatMarkerLayout(*layout), "y.json");
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->names, layout->names);
  EXPECT_EQ(again->vertex_ids, layout->vertex_ids);
  auto model = BodyModel::fromArrays(test::syntheticBodyArrays());
  EXPECT_TRUE(layout->validateFor(*model).ok());
  layout->vertex_ids[2] = 60;
  auto st = layout->validateFor(*model);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message().find("LANK"), std::string::npos);
  EXPECT_FALSE(parseMarkerLayout("{", "bad.json").ok());
  EXPECT_FALSE(parseMarkerLayout(R"({"markersets": [{"indices": {"A": -1}}]})", "neg.json").ok());
  EXPECT_FALSE(parseMarkerLayout(R"({"markersets": []})", "none.json").ok());
  // A marker given twice in one object (a parser keeps one silently), and an absurd skin
  // distance, are refused with the file and what was expected.
  auto twice =
      parseMarkerLayout(R"({"markersets": [{"indices": {"A": 1, "B": 2, "A": 3}}]})", "twice.json");
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.error().message().find("'A' appears twice"), std::string::npos)
      << twice.error().message();
  auto far = parseMarkerLayout(
      R"({"markersets": [{"distance_from_skin": 1e308, "indices": {"A": 1}}]})", "far.json");
  ASSERT_FALSE(far.ok());
  EXPECT_NE(far.error().message().find("expected 0 to 0.2 metres"), std::string::npos)
      << far.error().message();
}

}  // namespace
}  // namespace mojo::engine
