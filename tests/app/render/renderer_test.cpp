// The renderer in an OSMesa context: shaders compile, a body, markers, lines, ground and text
// land where the camera says, and renderToImage is deterministic.
#include "app/render/renderer.h"

#include <gtest/gtest.h>

#include "app/render/headless_context.h"
#include "app/render/image_file.h"
#include "tests/test_assets.h"
#include "tests/test_util.h"

namespace mojo::app {
namespace {

class RendererTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto ctx = HeadlessContext::create();
    ASSERT_TRUE(ctx.ok()) << ctx.error().message();
    ctx_ = std::move(*ctx);
    auto r = Renderer::create(ctx_->gl());
    ASSERT_TRUE(r.ok()) << r.error().message();
    renderer_ = std::move(*r);
  }
  std::unique_ptr<HeadlessContext> ctx_;
  std::unique_ptr<Renderer> renderer_;
};

const std::uint8_t* pixel(const RgbaImage& img, int x, int y) {
  return img.pixels.data() + (static_cast<std::size_t>(y) * img.width + x) * 4;
}

TEST_F(RendererTest, EmptySceneIsTheBackground) {
  Scene s;
  s.ground.visible = false;
  s.background = {1.0f, 0.0f, 0.0f, 1.0f};
  auto img = renderer_->renderToImage(s, 32, 16);
  ASSERT_TRUE(img.ok()) << img.error().message();
  EXPECT_EQ(img->width, 32);
  for (int y = 0; y < 16; ++y) {
    for (int x = 0; x < 32; ++x) {
      EXPECT_EQ(pixel(*img, x, y)[0], 255);
      EXPECT_EQ(pixel(*img, x, y)[1], 0);
    }
  }
}

TEST_F(RendererTest, BodyIsDrawnWhereTheCameraLooks) {
  const engine::BodyModel& body = test::builtinBody();
  const auto mesh = engine::makeSkinnedMesh(body, {});
  auto handle = renderer_->addBodyMesh(mesh);
  ASSERT_TRUE(handle.ok());
  Scene s;
  s.ground.visible = false;
  s.background = {0, 0, 0, 1};
  BodyInstance b;
  b.mesh = *handle;
  b.bones = engine::skinningTransforms(body, body.restPose());
  b.color = {0.2f, 0.9f, 0.2f, 1.0f};
  s.bodies.push_back(b);
  s.camera.target = {0, 0.9f, 0};
  s.camera.yaw_degrees = 0, s.camera.pitch_degrees = 0, s.camera.distance = 4;
  auto img = renderer_->renderToImage(s, 64, 64);
  ASSERT_TRUE(img.ok()) << img.error().message();
  // The chest (image centre) is green; the corners are background.
  const auto* c = pixel(*img, 32, 30);
  EXPECT_GT(c[1], 100);
  EXPECT_GT(c[1], c[0] + 50);
  EXPECT_EQ(pixel(*img, 1, 1)[1], 0);
  // Moving the body 3 m to the side leaves the centre empty.
  s.bodies[0].bones = engine::skinningTransforms(body, [&] {
    auto p = body.restPose();
    p.translation = {3, 0, 0};
    return p;
  }());
  auto moved = renderer_->renderToImage(s, 64, 64);
  ASSERT_TRUE(moved.ok());
  EXPECT_LT(pixel(*moved, 32, 30)[1], 10);
}

TEST_F(RendererTest, MarkersLinesGroundAndTextAndDeterminism) {
  Scene s;
  s.background = {0, 0, 0, 1};
  s.camera.target = {0, 0.5f, 0}, s.camera.distance = 3, s.camera.yaw_degrees = 0;
  s.camera.pitch_degrees = 20;
  s.spheres.push_back({{0, 0.5f, 0}, 0.2f, {1, 1, 0, 1}});
  s.lines.push_back({{-1, 1.2f, 0}, {0, 0, 1, 1}});
  s.lines.push_back({{1, 1.2f, 0}, {0, 0, 1, 1}});
  s.texts.push_back({2, 2, "MOJO", {1, 1, 1, 1}, 1.0f});
  s.shadows.push_back({0, 0, 0.4f, 0.6f});
  auto a = renderer_->renderToImage(s, 96, 96);
  ASSERT_TRUE(a.ok()) << a.error().message();
  const auto* m = pixel(*a, 48, 48);
  EXPECT_GT(m[0], 100);  // yellow sphere at the centre
  EXPECT_GT(m[1], 100);
  EXPECT_LT(m[2], 60);
  // The ground fills the bottom rows (light grey floor).
  EXPECT_GT(pixel(*a, 48, 92)[0], 120);
  // Text pixels in the top-left corner.
  int bright = 0;
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 40; ++x) bright += pixel(*a, x, y)[0] > 128;
  EXPECT_GT(bright, 10);
  auto b = renderer_->renderToImage(s, 96, 96);
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(a->pixels, b->pixels);
}

TEST_F(RendererTest, ImageFilesRoundTripAndCompare) {
  test::TempDir dir;
  RgbaImage img;
  img.width = 4, img.height = 2;
  img.pixels.assign(32, 0);
  for (std::size_t i = 0; i < img.pixels.size(); ++i)
    img.pixels[i] = static_cast<std::uint8_t>(i * 7);
  ASSERT_TRUE(writeImage(dir.file("a.png"), img).ok());
  auto back = readImage(dir.file("a.png"));
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_EQ(back->pixels, img.pixels);
  auto same = compareImages(img, *back);
  ASSERT_TRUE(same.ok());
  EXPECT_EQ(same->max_abs, 0);
  img.pixels[0] += 40;
  auto diff = compareImages(img, *back);
  ASSERT_TRUE(diff.ok());
  EXPECT_EQ(diff->max_abs, 40);
  EXPECT_DOUBLE_EQ(diff->fraction_over, 1.0 / 8.0);
  EXPECT_FALSE(writeImage(dir.file("missing/a.png"), img).ok());
  EXPECT_FALSE(readImage(dir.file("nothing.png")).ok());
  RgbaImage small = img;
  small.width = 2, small.pixels.resize(16);
  EXPECT_FALSE(compareImages(img, small).ok());
}

// The lens shift: the target lands at (shift_x, shift_y) in normalised device coordinates, in
// perspective and orthographic views, and is not saved with the camera.
TEST(Camera, LensShiftMovesTheTargetOnScreen) {
  for (bool ortho : {false, true}) {
    Camera c;
    c.orthographic = ortho;
    c.shift_x = 0.3f, c.shift_y = -0.2f;
    const auto vp = c.viewProjection(16.0f / 9.0f);
    const auto& t = c.target;
    const float x = vp[0] * t[0] + vp[4] * t[1] + vp[8] * t[2] + vp[12];
    const float y = vp[1] * t[0] + vp[5] * t[1] + vp[9] * t[2] + vp[13];
    const float w = vp[3] * t[0] + vp[7] * t[1] + vp[11] * t[2] + vp[15];
    EXPECT_NEAR(x / w, 0.3f, 1e-5f) << ortho;
    EXPECT_NEAR(y / w, -0.2f, 1e-5f) << ortho;
    EXPECT_EQ(c.toJson().find("shift"), std::string::npos);
  }
}

}  // namespace
}  // namespace mojo::app
