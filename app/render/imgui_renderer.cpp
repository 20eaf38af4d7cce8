#include "app/render/imgui_renderer.h"

#include <imgui.h>

#include <cstddef>

#include "app/render/shader_program.h"

namespace mojo::app {

void setImDrawVertAttributes(const GlFunctions& gl) {
  gl.EnableVertexAttribArray(0);
  gl.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, sizeof(ImDrawVert), nullptr);
  gl.EnableVertexAttribArray(1);
  gl.VertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, sizeof(ImDrawVert),
                         reinterpret_cast<void*>(offsetof(ImDrawVert, uv)));
  gl.EnableVertexAttribArray(2);
  gl.VertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(ImDrawVert),
                         reinterpret_cast<void*>(offsetof(ImDrawVert, col)));
}

engine::Expected<std::unique_ptr<ImGuiRenderer>> ImGuiRenderer::create(const GlFunctions& gl) {
  std::unique_ptr<ImGuiRenderer> r(new ImGuiRenderer(gl));
  MOJO_ASSIGN_OR_RETURN(auto program, linkShaderProgram(gl, "overlay.vert", "overlay.frag",
                                                        {"uProjection", "uTexture"}));
  r->program_ = program.id;
  r->u_projection_ = program.uniforms["uProjection"];
  r->u_texture_ = program.uniforms["uTexture"];
  gl.GenVertexArrays(1, &r->vao_);
  gl.BindVertexArray(r->vao_);
  gl.GenBuffers(1, &r->vbo_);
  gl.GenBuffers(1, &r->ibo_);
  gl.BindBuffer(GL_ARRAY_BUFFER, r->vbo_);
  gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, r->ibo_);
  setImDrawVertAttributes(gl);
  gl.BindVertexArray(0);
  r->rebuildFonts();
  ImGui::GetIO().BackendRendererName = "mojo_render (GlFunctions)";
  return r;
}

ImGuiRenderer::~ImGuiRenderer() {
  if (program_) gl_.DeleteProgram(program_);
  if (vao_) gl_.DeleteVertexArrays(1, &vao_);
  GLuint bufs[] = {vbo_, ibo_};
  gl_.DeleteBuffers(2, bufs);
  if (font_) gl_.DeleteTextures(1, &font_);
}

void ImGuiRenderer::rebuildFonts() {
  ImGuiIO& io = ImGui::GetIO();
  unsigned char* pixels = nullptr;
  int w = 0, h = 0;
  io.Fonts->GetTexDataAsRGBA32(&pixels, &w, &h);
  if (font_) gl_.DeleteTextures(1, &font_);
  gl_.GenTextures(1, &font_);
  gl_.BindTexture(GL_TEXTURE_2D, font_);
  gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  gl_.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
  gl_.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, pixels);
  io.Fonts->SetTexID(reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(font_)));
}

void ImGuiRenderer::render(const ImDrawData* d) {
  if (!d) return;
  const int fb_w = static_cast<int>(d->DisplaySize.x * d->FramebufferScale.x);
  const int fb_h = static_cast<int>(d->DisplaySize.y * d->FramebufferScale.y);
  if (fb_w <= 0 || fb_h <= 0) return;
  const GlFunctions& gl = gl_;
  gl.Enable(GL_BLEND);
  gl.BlendEquation(GL_FUNC_ADD);
  gl.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  gl.Disable(GL_CULL_FACE);
  gl.Disable(GL_DEPTH_TEST);
  gl.Enable(GL_SCISSOR_TEST);
  gl.Viewport(0, 0, fb_w, fb_h);
  const float L = d->DisplayPos.x, R = d->DisplayPos.x + d->DisplaySize.x;
  const float T = d->DisplayPos.y, B = d->DisplayPos.y + d->DisplaySize.y;
  const float proj[16] = {
      2.0f / (R - L),    0, 0, 0, 0, 2.0f / (T - B), 0, 0, 0, 0, -1, 0, (R + L) / (L - R),
      (T + B) / (B - T), 0, 1};
  gl.UseProgram(program_);
  gl.UniformMatrix4fv(u_projection_, 1, GL_FALSE, proj);
  gl.Uniform1i(u_texture_, 0);
  gl.ActiveTexture(GL_TEXTURE0);
  gl.BindVertexArray(vao_);
  const ImVec2 off = d->DisplayPos, scale = d->FramebufferScale;
  for (int n = 0; n < d->CmdListsCount; ++n) {
    const ImDrawList* list = d->CmdLists[n];
    gl.BindBuffer(GL_ARRAY_BUFFER, vbo_);
    gl.BufferData(GL_ARRAY_BUFFER, list->VtxBuffer.Size * sizeof(ImDrawVert), list->VtxBuffer.Data,
                  GL_STREAM_DRAW);
    gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo_);
    gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, list->IdxBuffer.Size * sizeof(ImDrawIdx),
                  list->IdxBuffer.Data, GL_STREAM_DRAW);
    for (int c = 0; c < list->CmdBuffer.Size; ++c) {
      const ImDrawCmd& cmd = list->CmdBuffer[c];
      if (cmd.UserCallback) {
        if (cmd.UserCallback != ImDrawCallback_ResetRenderState) cmd.UserCallback(list, &cmd);
        continue;
      }
      const float x0 = (cmd.ClipRect.x - off.x) * scale.x, y0 = (cmd.ClipRect.y - off.y) * scale.y;
      const float x1 = (cmd.ClipRect.z - off.x) * scale.x, y1 = (cmd.ClipRect.w - off.y) * scale.y;
      if (x1 <= x0 || y1 <= y0) continue;
      gl.Scissor(static_cast<int>(x0), static_cast<int>(fb_h - y1), static_cast<int>(x1 - x0),
                 static_cast<int>(y1 - y0));
      gl.BindTexture(GL_TEXTURE_2D,
                     static_cast<GLuint>(reinterpret_cast<std::intptr_t>(cmd.GetTexID())));
      gl.DrawElements(GL_TRIANGLES, static_cast<GLsizei>(cmd.ElemCount),
                      sizeof(ImDrawIdx) == 2 ? GL_UNSIGNED_SHORT : GL_UNSIGNED_INT,
                      reinterpret_cast<void*>(cmd.IdxOffset * sizeof(ImDrawIdx)));
    }
  }
  gl.Disable(GL_SCISSOR_TEST);
  gl.BindVertexArray(0);
  gl.UseProgram(0);
}

}  // namespace mojo::app
