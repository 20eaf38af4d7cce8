// The scene description (draw list) built from the app's state every frame and drawn by
// Renderer: nothing in it refers to GL objects except the body mesh handle. World = body model
// frame (metres, Y up); colours are straight-alpha RGBA in [0, 1].
#pragma once

#include <array>
#include <string>
#include <vector>

#include "app/render/camera.h"

namespace mojo::app {

using Rgba = std::array<float, 4>;
using Vec3 = std::array<float, 3>;

struct BodyInstance {
  int mesh = 0;              // Renderer::addBodyMesh handle
  std::vector<float> bones;  // [J * 12] row-major 3x4 skinning transforms (skinned_mesh.h)
  Rgba color = {0.8f, 0.8f, 0.8f, 1.0f};
  // Draw the mesh's coarse display version (engine/body/skinned_mesh_lod.h: about a sixth of
  // the vertices), for bodies that are not the focus of the view.
  bool coarse = false;
  // Optional: the ground truth's bones ([J * 12]); the body is then coloured by each vertex's
  // distance to the same vertex in that pose (the error colour map).
  std::vector<float> truth_bones;
};

struct SphereInstance {
  Vec3 center = {0, 0, 0};
  float radius = 0.012f;  // metres
  Rgba color = {1, 1, 1, 1};
};

struct LineVertex {
  Vec3 position = {0, 0, 0};
  Rgba color = {1, 1, 1, 1};
};

struct ContactShadow {
  float x = 0, z = 0;     // metres, on the ground
  float radius = 0.35f;   // metres
  float strength = 0.5f;  // 0..1 darkening at the centre
};

struct TextOverlay {
  float x = 0, y = 0;  // pixels from the top left
  std::string text;
  Rgba color = {1, 1, 1, 1};
  float scale = 1.0f;  // of the atlas font (13 px)
};

struct GroundPlane {
  bool visible = true;
  float height = 0.0f;  // metres (y)
  Vec3 center = {0, 0, 0};
  float extent = 6.0f;   // half size, metres
  float spacing = 0.5f;  // grid spacing, metres
  Rgba floor = {0.86f, 0.86f, 0.84f, 1.0f};
  Rgba line = {0.55f, 0.56f, 0.58f, 1.0f};
};

struct Scene {
  Camera camera;
  Rgba background = {0.93f, 0.94f, 0.95f, 1.0f};
  GroundPlane ground;
  std::vector<ContactShadow> shadows;  // at most 64 are drawn
  std::vector<BodyInstance> bodies;    // opaque ones first is not required: sorted by alpha
  std::vector<SphereInstance> spheres;
  std::vector<LineVertex> lines;  // pairs: one segment per two vertices
  std::vector<TextOverlay> texts;
};

}  // namespace mojo::app
