// The OpenGL 3.3 core renderer: draws a Scene into the bound framebuffer of whatever context is
// current (GLFW window or OSMesa), through a GlFunctions table. Body meshes are uploaded once
// (addBodyMesh) and skinned on the GPU from each instance's bone transforms.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "app/render/gl_functions.h"
#include "app/render/scene.h"
#include "engine/body/skinned_mesh.h"
#include "engine/body/skinned_mesh_lod.h"
#include "engine/io/error.h"

namespace mojo::app {

struct RgbaImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;  // [height, width, 4], top row first
};

struct RenderStats {
  int bodies = 0, spheres = 0, line_segments = 0, triangles = 0;
};

class Renderer {
 public:
  // Compiles the embedded shaders in the current context; errors carry the GLSL log.
  static engine::Expected<std::unique_ptr<Renderer>> create(const GlFunctions& gl);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Uploads a body mesh (at most 64 joints) and, with a plan, its coarse display version
  // (BodyInstance::coarse; without one the coarse version is the mesh itself); returns its
  // handle for BodyInstance::mesh.
  engine::Expected<int> addBodyMesh(const engine::SkinnedMesh& mesh,
                                    const engine::MeshLod* lod = nullptr);
  void removeBodyMeshes();

  // Draws into the framebuffer bound now, viewport (0, 0, width, height).
  RenderStats render(const Scene& scene, int width, int height);
  // Draws into an offscreen multisampled framebuffer and reads it back (screenshots, headless).
  engine::Expected<RgbaImage> renderToImage(const Scene& scene, int width, int height,
                                            int samples = 4);
  // Runs `draw` with an offscreen multisampled framebuffer bound (width x height) and reads it
  // back: anything drawn through this context (scene, Dear ImGui) ends up in the image.
  engine::Expected<RgbaImage> capture(int width, int height, int samples,
                                      const std::function<void()>& draw);

  const GlFunctions& gl() const { return gl_; }
  std::string glVersion() const;

 private:
  explicit Renderer(const GlFunctions& gl);
  struct Impl;
  GlFunctions gl_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mojo::app
