// Draws Dear ImGui's draw lists through the renderer's GlFunctions table (instead of the
// imgui_impl_opengl3 backend, which has its own GL loader), so the UI works in any context the
// renderer works in, headless included.
#pragma once

#include <memory>

#include "app/render/gl_functions.h"
#include "engine/io/error.h"

struct ImDrawData;

namespace mojo::app {

// The overlay shader's vertex layout (position, uv, 8-bit colour) on the bound VAO and
// GL_ARRAY_BUFFER: Dear ImGui's ImDrawVert, used by the UI and by the renderer's text overlays.
void setImDrawVertAttributes(const GlFunctions& gl);

class ImGuiRenderer {
 public:
  // Needs a current ImGui context; uploads its font atlas and sets io.Fonts->TexID.
  static engine::Expected<std::unique_ptr<ImGuiRenderer>> create(const GlFunctions& gl);
  ~ImGuiRenderer();
  void render(const ImDrawData* data);
  void rebuildFonts();  // after changing the atlas (UI scale)

 private:
  explicit ImGuiRenderer(const GlFunctions& gl) : gl_(gl) {}
  GlFunctions gl_;
  unsigned program_ = 0, vao_ = 0, vbo_ = 0, ibo_ = 0, font_ = 0;
  int u_projection_ = -1, u_texture_ = -1;
};

}  // namespace mojo::app
