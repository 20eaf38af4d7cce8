#include "app/render/renderer.h"

#include <imgui.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <map>
#include <vector>

#include "app/render/imgui_renderer.h"
#include "app/render/shader_program.h"
#include "engine/body/skinned_mesh_lod.h"

namespace mojo::app {
namespace {

constexpr int kMaxJoints = 64;
constexpr std::size_t kShadowBudget = 16;  // contact shadows merged down to this many

// One skinned mesh on the GPU.
struct GpuMesh {
  GLuint vao = 0, vbo_pos = 0, vbo_nrm = 0, vbo_jnt = 0, vbo_wgt = 0, ibo = 0;
  GLsizei index_count = 0;
};

// A body mesh: its full version and its coarse display version (skinned_mesh_lod.h).
struct MeshBuffers {
  GpuMesh full, coarse;
  int joints = 0;
};

GpuMesh uploadMesh(const GlFunctions& gl, const engine::SkinnedMesh& mesh) {
  GpuMesh b;
  b.index_count = static_cast<GLsizei>(mesh.indices.size());
  gl.GenVertexArrays(1, &b.vao);
  gl.BindVertexArray(b.vao);
  auto upload = [&](GLuint* vbo, const void* data, std::size_t bytes) {
    gl.GenBuffers(1, vbo);
    gl.BindBuffer(GL_ARRAY_BUFFER, *vbo);
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(bytes), data, GL_STATIC_DRAW);
  };
  upload(&b.vbo_pos, mesh.positions.data(), mesh.positions.size() * 4);
  gl.EnableVertexAttribArray(0);
  gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  upload(&b.vbo_nrm, mesh.normals.data(), mesh.normals.size() * 4);
  gl.EnableVertexAttribArray(1);
  gl.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  upload(&b.vbo_jnt, mesh.joints.data(), mesh.joints.size() * 2);
  gl.EnableVertexAttribArray(2);
  gl.VertexAttribIPointer(2, 4, GL_UNSIGNED_SHORT, 0, nullptr);
  upload(&b.vbo_wgt, mesh.weights.data(), mesh.weights.size() * 4);
  gl.EnableVertexAttribArray(3);
  gl.VertexAttribPointer(3, 4, GL_FLOAT, GL_FALSE, 0, nullptr);
  gl.GenBuffers(1, &b.ibo);
  gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, b.ibo);
  gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, mesh.indices.size() * 4, mesh.indices.data(),
                GL_STATIC_DRAW);
  gl.BindVertexArray(0);
  return b;
}

void deleteMesh(const GlFunctions& gl, GpuMesh* b) {
  GLuint bufs[] = {b->vbo_pos, b->vbo_nrm, b->vbo_jnt, b->vbo_wgt, b->ibo};
  gl.DeleteBuffers(5, bufs);
  gl.DeleteVertexArrays(1, &b->vao);
  *b = {};
}

// At most `budget` contact shadows (each is one more pass over its square of the ground):
// while there are more, the two closest (centre distance relative to their radii) become one
// at their strength-weighted centre with the combined darkening 1 - (1 - a)(1 - b). Overlaid
// samples stand on nearly the same spot, so K = 50 bodies cost a few shadows, not 50.
std::vector<ContactShadow> mergeShadows(std::vector<ContactShadow> s, std::size_t budget) {
  if (budget == 0) return {};
  while (s.size() > budget) {
    std::size_t a = 0, b = 1;
    float best = 1e30f;
    for (std::size_t i = 0; i < s.size(); ++i) {
      for (std::size_t j = i + 1; j < s.size(); ++j) {
        const float dx = s[i].x - s[j].x, dz = s[i].z - s[j].z;
        const float d = (dx * dx + dz * dz) / std::max(1e-6f, s[i].radius * s[j].radius);
        if (d < best) best = d, a = i, b = j;
      }
    }
    const float wa = std::max(1e-6f, s[a].strength), wb = std::max(1e-6f, s[b].strength);
    ContactShadow m;
    m.x = (wa * s[a].x + wb * s[b].x) / (wa + wb);
    m.z = (wa * s[a].z + wb * s[b].z) / (wa + wb);
    m.radius = std::max(s[a].radius, s[b].radius);
    m.strength = 1.0f - (1.0f - s[a].strength) * (1.0f - s[b].strength);
    s[a] = m;
    s.erase(s.begin() + static_cast<long>(b));
  }
  return s;
}

// A unit icosphere (subdivided twice: 320 triangles): positions = normals.
void icosphere(std::vector<float>* pos, std::vector<std::uint32_t>* idx) {
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  std::vector<std::array<float, 3>> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                         {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                         {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<std::uint32_t, 3>> f = {
      {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
      {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
      {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  auto normalise = [](std::array<float, 3> p) {
    const float l = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    return std::array<float, 3>{p[0] / l, p[1] / l, p[2] / l};
  };
  for (auto& p : v) p = normalise(p);
  for (int level = 0; level < 2; ++level) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
    auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back(normalise({v[a][0] + v[b][0], v[a][1] + v[b][1], v[a][2] + v[b][2]}));
      return mid[key] = static_cast<std::uint32_t>(v.size() - 1);
    };
    std::vector<std::array<std::uint32_t, 3>> next;
    for (auto& tri : f) {
      const auto a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]),
                 c = midpoint(tri[2], tri[0]);
      next.push_back({tri[0], a, c});
      next.push_back({tri[1], b, a});
      next.push_back({tri[2], c, b});
      next.push_back({a, b, c});
    }
    f = std::move(next);
  }
  for (auto& p : v) pos->insert(pos->end(), p.begin(), p.end());
  for (auto& tri : f) idx->insert(idx->end(), tri.begin(), tri.end());
}

// Everything the renderer keeps on the GPU (programs, meshes, buffers, the font atlas); the
// file's drawing steps take it as Renderer::Impl is private.
struct GpuState {
  ShaderProgram body, body_coarse, body_depth, sphere, line, ground, shadow, overlay;
  std::vector<MeshBuffers> meshes;
  GLuint sphere_vao = 0, sphere_vbo = 0, sphere_ibo = 0, sphere_instances = 0;
  GLsizei sphere_index_count = 0;
  GLuint line_vao = 0, line_vbo = 0;
  GLuint ground_vao = 0, ground_vbo = 0;
  GLuint text_vao = 0, text_vbo = 0, font_texture = 0;
  ImFontAtlas atlas;
  ImFont* font = nullptr;
};

using Mat4 = std::array<float, 16>;  // column-major view-projection
using Vec3 = std::array<float, 3>;

// ---- create: the shaders and the static buffers ----

engine::Status linkShaders(const GlFunctions& gl, GpuState* m) {
  MOJO_ASSIGN_OR_RETURN(m->body, linkShaderProgram(gl, "body.vert", "body.frag",
                                                   {"uBones", "uTruthBones", "uErrorMap",
                                                    "uViewProj", "uColor", "uEye"}));
  MOJO_ASSIGN_OR_RETURN(
      m->body_coarse,
      linkShaderProgram(gl, "body_coarse.vert", "body_coarse.frag",
                        {"uBones", "uTruthBones", "uErrorMap", "uViewProj", "uColor", "uEye"}));
  MOJO_ASSIGN_OR_RETURN(m->body_depth, linkShaderProgram(gl, "body_depth.vert", "body_depth.frag",
                                                         {"uBones", "uViewProj"}));
  MOJO_ASSIGN_OR_RETURN(m->sphere,
                        linkShaderProgram(gl, "sphere.vert", "sphere.frag", {"uViewProj", "uEye"}));
  MOJO_ASSIGN_OR_RETURN(m->line, linkShaderProgram(gl, "line.vert", "line.frag", {"uViewProj"}));
  MOJO_ASSIGN_OR_RETURN(m->ground, linkShaderProgram(gl, "ground.vert", "ground.frag",
                                                     {"uViewProj", "uCenter", "uExtent", "uSpacing",
                                                      "uFloorColor", "uLineColor"}));
  MOJO_ASSIGN_OR_RETURN(m->shadow, linkShaderProgram(gl, "shadow.vert", "shadow.frag",
                                                     {"uViewProj", "uShadow", "uHeight"}));
  MOJO_ASSIGN_OR_RETURN(m->overlay, linkShaderProgram(gl, "overlay.vert", "overlay.frag",
                                                      {"uProjection", "uTexture"}));
  return engine::Status();
}

// Sphere: static unit mesh (attribute 0) + per-instance (centre, radius) (attribute 2) and
// colour (attribute 3), 8 floats an instance.
void makeSphereBuffers(const GlFunctions& gl, GpuState* m) {
  std::vector<float> pos;
  std::vector<std::uint32_t> idx;
  icosphere(&pos, &idx);
  m->sphere_index_count = static_cast<GLsizei>(idx.size());
  gl.GenVertexArrays(1, &m->sphere_vao);
  gl.BindVertexArray(m->sphere_vao);
  gl.GenBuffers(1, &m->sphere_vbo);
  gl.BindBuffer(GL_ARRAY_BUFFER, m->sphere_vbo);
  gl.BufferData(GL_ARRAY_BUFFER, pos.size() * sizeof(float), pos.data(), GL_STATIC_DRAW);
  gl.EnableVertexAttribArray(0);
  gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  gl.GenBuffers(1, &m->sphere_ibo);
  gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, m->sphere_ibo);
  gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, idx.size() * 4, idx.data(), GL_STATIC_DRAW);
  gl.GenBuffers(1, &m->sphere_instances);
  gl.BindBuffer(GL_ARRAY_BUFFER, m->sphere_instances);
  gl.EnableVertexAttribArray(2);
  gl.VertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, 8 * sizeof(float), nullptr);
  gl.VertexAttribDivisor(2, 1);
  gl.EnableVertexAttribArray(3);
  gl.VertexAttribPointer(3, 4, GL_FLOAT, GL_FALSE, 8 * sizeof(float),
                         reinterpret_cast<void*>(4 * sizeof(float)));
  gl.VertexAttribDivisor(3, 1);
}

// Lines: interleaved position + colour (LineVertex).
void makeLineBuffers(const GlFunctions& gl, GpuState* m) {
  gl.GenVertexArrays(1, &m->line_vao);
  gl.BindVertexArray(m->line_vao);
  gl.GenBuffers(1, &m->line_vbo);
  gl.BindBuffer(GL_ARRAY_BUFFER, m->line_vbo);
  gl.EnableVertexAttribArray(0);
  gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(LineVertex), nullptr);
  gl.EnableVertexAttribArray(1);
  gl.VertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, sizeof(LineVertex),
                         reinterpret_cast<void*>(offsetof(LineVertex, color)));
}

// Ground: one quad as a triangle strip of corners in [-1, 1]^2.
void makeGroundBuffers(const GlFunctions& gl, GpuState* m) {
  const float corners[] = {-1, -1, 1, -1, -1, 1, 1, 1};
  gl.GenVertexArrays(1, &m->ground_vao);
  gl.BindVertexArray(m->ground_vao);
  gl.GenBuffers(1, &m->ground_vbo);
  gl.BindBuffer(GL_ARRAY_BUFFER, m->ground_vbo);
  gl.BufferData(GL_ARRAY_BUFFER, sizeof corners, corners, GL_STATIC_DRAW);
  gl.EnableVertexAttribArray(0);
  gl.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
}

// Text: ImGui's default font atlas (ProggyClean 13 px) as an RGBA texture, quads as
// (x, y, u, v, rgba8) ImDrawVerts.
void makeTextBuffers(const GlFunctions& gl, GpuState* m) {
  m->font = m->atlas.AddFontDefault();
  unsigned char* pixels = nullptr;
  int aw = 0, ah = 0;
  m->atlas.GetTexDataAsRGBA32(&pixels, &aw, &ah);
  gl.GenTextures(1, &m->font_texture);
  gl.BindTexture(GL_TEXTURE_2D, m->font_texture);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
  gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, aw, ah, 0, GL_RGBA, GL_UNSIGNED_BYTE, pixels);
  gl.GenVertexArrays(1, &m->text_vao);
  gl.BindVertexArray(m->text_vao);
  gl.GenBuffers(1, &m->text_vbo);
  gl.BindBuffer(GL_ARRAY_BUFFER, m->text_vbo);
  setImDrawVertAttributes(gl);
}

// ---- render: one pass per kind of thing in the scene ----

// Viewport, clear to the background, depth test, alpha blending.
void beginFrame(const GlFunctions& gl, const Scene& scene, int width, int height) {
  gl.Viewport(0, 0, width, height);
  gl.ClearColor(scene.background[0], scene.background[1], scene.background[2], scene.background[3]);
  gl.DepthMask(GL_TRUE);
  gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  gl.Enable(GL_DEPTH_TEST);
  gl.DepthFunc(GL_LEQUAL);
  gl.Disable(GL_CULL_FACE);
  gl.Disable(GL_SCISSOR_TEST);
  gl.Enable(GL_BLEND);
  gl.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
}

// Contact shadows multiply the ground's colour, each on its own square (the ground's depth sits
// behind them by the polygon offset). Uses the bound ground quad.
void drawShadows(const GlFunctions& gl, GpuState& m, const std::vector<ContactShadow>& shadows,
                 float ground_height, const Mat4& vp) {
  const std::vector<ContactShadow> merged = mergeShadows(shadows, kShadowBudget);
  if (merged.empty()) return;
  gl.UseProgram(m.shadow.id);
  gl.UniformMatrix4fv(m.shadow.uniforms["uViewProj"], 1, GL_FALSE, vp.data());
  gl.Uniform1f(m.shadow.uniforms["uHeight"], ground_height);
  gl.DepthMask(GL_FALSE);
  gl.BlendFuncSeparate(GL_ZERO, GL_SRC_COLOR, GL_ZERO, GL_ONE);
  for (const auto& sh : merged) {
    const float v[4] = {sh.x, sh.z, std::max(1e-3f, sh.radius), sh.strength};
    gl.Uniform4fv(m.shadow.uniforms["uShadow"], 1, v);
    gl.DrawArrays(GL_TRIANGLE_STRIP, 0, 4);
  }
  gl.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  gl.DepthMask(GL_TRUE);
}

// Ground (its grid fades out at the edge; it writes depth so bodies below it are hidden), then
// its contact shadows.
void drawGround(const GlFunctions& gl, GpuState& m, const Scene& scene, const Mat4& vp) {
  if (!scene.ground.visible) return;
  const auto& g = scene.ground;
  gl.UseProgram(m.ground.id);
  gl.UniformMatrix4fv(m.ground.uniforms["uViewProj"], 1, GL_FALSE, vp.data());
  const float center[3] = {g.center[0], g.height, g.center[2]};
  gl.Uniform3fv(m.ground.uniforms["uCenter"], 1, center);
  gl.Uniform1f(m.ground.uniforms["uExtent"], g.extent);
  gl.Uniform1f(m.ground.uniforms["uSpacing"], g.spacing);
  gl.Uniform4fv(m.ground.uniforms["uFloorColor"], 1, g.floor.data());
  gl.Uniform4fv(m.ground.uniforms["uLineColor"], 1, g.line.data());
  gl.BindVertexArray(m.ground_vao);
  gl.Enable(GL_POLYGON_OFFSET_FILL);
  gl.PolygonOffset(1.0f, 1.0f);
  gl.DrawArrays(GL_TRIANGLE_STRIP, 0, 4);
  gl.Disable(GL_POLYGON_OFFSET_FILL);
  drawShadows(gl, m, scene.shadows, g.height, vp);
}

const GpuMesh& meshOf(const GpuState& m, const BodyInstance& b) {
  const MeshBuffers& mb = m.meshes[b.mesh];
  return b.coarse ? mb.coarse : mb.full;
}

// One body, colour pass. Coarse bodies are lit per vertex (body_coarse.vert), the others per
// pixel (body.frag); with truth bones of the same size the error map colours the distance.
void drawBody(const GlFunctions& gl, GpuState& m, const BodyInstance& b, RenderStats* stats) {
  const MeshBuffers& mb = m.meshes[b.mesh];
  const GpuMesh& g = meshOf(m, b);
  ShaderProgram& p = b.coarse ? m.body_coarse : m.body;
  gl.UseProgram(p.id);
  gl.Uniform4fv(p.uniforms["uBones"], 3 * mb.joints, b.bones.data());
  const bool error_map = b.truth_bones.size() == b.bones.size();
  gl.Uniform1i(p.uniforms["uErrorMap"], error_map ? 1 : 0);
  if (error_map) gl.Uniform4fv(p.uniforms["uTruthBones"], 3 * mb.joints, b.truth_bones.data());
  gl.Uniform4fv(p.uniforms["uColor"], 1, b.color.data());
  gl.BindVertexArray(g.vao);
  gl.DrawElements(GL_TRIANGLES, g.index_count, GL_UNSIGNED_INT, nullptr);
  stats->triangles += g.index_count / 3;
}

// The depth pre-pass of a see-through body: positions only, colour writes off.
void drawBodyDepth(const GlFunctions& gl, GpuState& m, const BodyInstance& b, const Mat4& vp) {
  const GpuMesh& g = meshOf(m, b);
  gl.UseProgram(m.body_depth.id);
  gl.UniformMatrix4fv(m.body_depth.uniforms["uViewProj"], 1, GL_FALSE, vp.data());
  gl.Uniform4fv(m.body_depth.uniforms["uBones"], 3 * m.meshes[b.mesh].joints, b.bones.data());
  gl.ColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
  gl.BindVertexArray(g.vao);
  gl.DrawElements(GL_TRIANGLES, g.index_count, GL_UNSIGNED_INT, nullptr);
  gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
}

// The drawable bodies (a known mesh, 12 floats of bones per joint) split into opaque ones and
// transparent ones sorted back to front (squared distance of the root from the eye).
void sortBodies(const GpuState& m, const std::vector<BodyInstance>& bodies, const Vec3& eye,
                std::vector<const BodyInstance*>* opaque,
                std::vector<const BodyInstance*>* transparent) {
  for (const auto& b : bodies) {
    if (b.mesh < 0 || b.mesh >= static_cast<int>(m.meshes.size())) continue;
    if (b.bones.size() != 12u * m.meshes[b.mesh].joints) continue;
    (b.color[3] >= 0.999f ? *opaque : *transparent).push_back(&b);
  }
  auto depthOf = [&](const BodyInstance* b) {
    const float x = b->bones[3], y = b->bones[7], z = b->bones[11];  // root-ish: joint 0 offset
    return (x - eye[0]) * (x - eye[0]) + (y - eye[1]) * (y - eye[1]) + (z - eye[2]) * (z - eye[2]);
  };
  std::sort(transparent->begin(), transparent->end(),
            [&](auto* a, auto* b) { return depthOf(a) > depthOf(b); });
}

// Bodies: opaque first, then transparent ones back to front, each with a depth pre-pass so a
// see-through body shows only its front surface.
void drawBodies(const GlFunctions& gl, GpuState& m, const Scene& scene, const Mat4& vp,
                const Vec3& eye, RenderStats* stats) {
  std::vector<const BodyInstance*> opaque, transparent;
  sortBodies(m, scene.bodies, eye, &opaque, &transparent);
  for (ShaderProgram* p : {&m.body, &m.body_coarse}) {
    gl.UseProgram(p->id);
    gl.UniformMatrix4fv(p->uniforms["uViewProj"], 1, GL_FALSE, vp.data());
    gl.Uniform3fv(p->uniforms["uEye"], 1, eye.data());
  }
  // Back faces culled: the body meshes are closed and wound counter-clockwise seen from
  // outside, so a back face is hidden by a front one in both passes anyway; culling halves the
  // triangles a software rasteriser sets up and shades.
  gl.Enable(GL_CULL_FACE);
  gl.CullFace(GL_BACK);  // front faces are counter-clockwise, OpenGL's default
  for (const auto* b : opaque) drawBody(gl, m, *b, stats), ++stats->bodies;
  for (const auto* b : transparent) {
    // Coarse bodies (several overlaid samples, none in focus) skip the pre-pass: with back faces
    // culled only a limb in front of the same body's torso blends twice, and the pre-pass cost
    // as much as the colour pass on a software rasteriser.
    if (!b->coarse) drawBodyDepth(gl, m, *b, vp);
    gl.DepthMask(GL_FALSE);
    drawBody(gl, m, *b, stats);
    gl.DepthMask(GL_TRUE);
    ++stats->bodies;
  }
  gl.Disable(GL_CULL_FACE);
}

// Marker spheres, instanced: (centre, radius, rgba) per sphere.
void drawSpheres(const GlFunctions& gl, GpuState& m, const Scene& scene, const Mat4& vp,
                 const Vec3& eye, RenderStats* stats) {
  if (scene.spheres.empty()) return;
  std::vector<float> inst;
  inst.reserve(scene.spheres.size() * 8);
  for (const auto& s : scene.spheres) {
    inst.insert(inst.end(), {s.center[0], s.center[1], s.center[2], s.radius});
    inst.insert(inst.end(), s.color.begin(), s.color.end());
  }
  gl.UseProgram(m.sphere.id);
  gl.UniformMatrix4fv(m.sphere.uniforms["uViewProj"], 1, GL_FALSE, vp.data());
  gl.Uniform3fv(m.sphere.uniforms["uEye"], 1, eye.data());
  gl.BindVertexArray(m.sphere_vao);
  gl.BindBuffer(GL_ARRAY_BUFFER, m.sphere_instances);
  gl.BufferData(GL_ARRAY_BUFFER, inst.size() * 4, inst.data(), GL_STREAM_DRAW);
  gl.DrawElementsInstanced(GL_TRIANGLES, m.sphere_index_count, GL_UNSIGNED_INT, nullptr,
                           static_cast<GLsizei>(scene.spheres.size()));
  stats->spheres = static_cast<int>(scene.spheres.size());
  stats->triangles += stats->spheres * m.sphere_index_count / 3;
}

// Lines (skeletons, trails) drawn on top of bodies' depth with a small bias; vertex pairs.
void drawLines(const GlFunctions& gl, GpuState& m, const Scene& scene, const Mat4& vp,
               RenderStats* stats) {
  if (scene.lines.size() < 2) return;
  gl.UseProgram(m.line.id);
  gl.UniformMatrix4fv(m.line.uniforms["uViewProj"], 1, GL_FALSE, vp.data());
  gl.BindVertexArray(m.line_vao);
  gl.BindBuffer(GL_ARRAY_BUFFER, m.line_vbo);
  gl.BufferData(GL_ARRAY_BUFFER, scene.lines.size() * sizeof(LineVertex), scene.lines.data(),
                GL_STREAM_DRAW);
  gl.DrawArrays(GL_LINES, 0, static_cast<GLsizei>(scene.lines.size() / 2 * 2));
  stats->line_segments = static_cast<int>(scene.lines.size() / 2);
}

// Two triangles per glyph of every text, pixels from the top left ('\n' starts a new line).
std::vector<ImDrawVert> textQuads(const ImFont& font, const std::vector<TextOverlay>& texts) {
  std::vector<ImDrawVert> verts;
  for (const auto& t : texts) {
    const ImU32 col =
        ImGui::ColorConvertFloat4ToU32(ImVec4(t.color[0], t.color[1], t.color[2], t.color[3]));
    float x = t.x, y = t.y;
    for (unsigned char c : t.text) {
      if (c == '\n') {
        x = t.x, y += font.FontSize * t.scale;
        continue;
      }
      const ImFontGlyph* g = font.FindGlyph(static_cast<ImWchar>(c));
      if (!g) continue;
      const float x0 = x + g->X0 * t.scale, y0 = y + g->Y0 * t.scale;
      const float x1 = x + g->X1 * t.scale, y1 = y + g->Y1 * t.scale;
      const ImDrawVert q[6] = {{{x0, y0}, {g->U0, g->V0}, col}, {{x1, y0}, {g->U1, g->V0}, col},
                               {{x1, y1}, {g->U1, g->V1}, col}, {{x0, y0}, {g->U0, g->V0}, col},
                               {{x1, y1}, {g->U1, g->V1}, col}, {{x0, y1}, {g->U0, g->V1}, col}};
      verts.insert(verts.end(), q, q + 6);
      x += g->AdvanceX * t.scale;
    }
  }
  return verts;
}

// Text overlays in pixels from the top left, over everything (no depth test).
void drawTexts(const GlFunctions& gl, GpuState& m, const Scene& scene, int width, int height) {
  if (scene.texts.empty()) return;
  const std::vector<ImDrawVert> verts = textQuads(*m.font, scene.texts);
  const float proj[16] = {2.0f / width, 0, 0, 0, 0, -2.0f / height, 0, 0, 0, 0, -1, 0, -1, 1, 0, 1};
  gl.Disable(GL_DEPTH_TEST);
  gl.UseProgram(m.overlay.id);
  gl.UniformMatrix4fv(m.overlay.uniforms["uProjection"], 1, GL_FALSE, proj);
  gl.Uniform1i(m.overlay.uniforms["uTexture"], 0);
  gl.ActiveTexture(GL_TEXTURE0);
  gl.BindTexture(GL_TEXTURE_2D, m.font_texture);
  gl.BindVertexArray(m.text_vao);
  gl.BindBuffer(GL_ARRAY_BUFFER, m.text_vbo);
  gl.BufferData(GL_ARRAY_BUFFER, verts.size() * sizeof(ImDrawVert), verts.data(), GL_STREAM_DRAW);
  gl.DrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(verts.size()));
  gl.Enable(GL_DEPTH_TEST);
}

}  // namespace

struct Renderer::Impl : GpuState {};

Renderer::Renderer(const GlFunctions& gl) : gl_(gl), impl_(std::make_unique<Impl>()) {}

Renderer::~Renderer() {
  removeBodyMeshes();
  const GlFunctions& gl = gl_;
  for (ShaderProgram* p : {&impl_->body, &impl_->body_depth, &impl_->sphere, &impl_->line,
                           &impl_->ground, &impl_->overlay})
    if (p->id) gl.DeleteProgram(p->id);
  GLuint vaos[] = {impl_->sphere_vao, impl_->line_vao, impl_->ground_vao, impl_->text_vao};
  GLuint bufs[] = {impl_->sphere_vbo, impl_->sphere_ibo, impl_->sphere_instances,
                   impl_->line_vbo,   impl_->ground_vbo, impl_->text_vbo};
  gl.DeleteVertexArrays(4, vaos);
  gl.DeleteBuffers(6, bufs);
  if (impl_->font_texture) gl.DeleteTextures(1, &impl_->font_texture);
}

engine::Expected<std::unique_ptr<Renderer>> Renderer::create(const GlFunctions& gl) {
  std::unique_ptr<Renderer> r(new Renderer(gl));
  Impl& m = *r->impl_;
  MOJO_RETURN_IF_ERROR(linkShaders(gl, &m));
  makeSphereBuffers(gl, &m);
  makeLineBuffers(gl, &m);
  makeGroundBuffers(gl, &m);
  makeTextBuffers(gl, &m);
  gl.BindVertexArray(0);
  if (GLenum e = gl.GetError(); e != GL_NO_ERROR)
    return engine::Error("OpenGL error " + std::to_string(e) + " while creating the renderer");
  return r;
}

std::string Renderer::glVersion() const {
  const GLubyte* v = gl_.GetString(GL_VERSION);
  const GLubyte* r = gl_.GetString(GL_RENDERER);
  return std::string(v ? reinterpret_cast<const char*>(v) : "?") + " (" +
         (r ? reinterpret_cast<const char*>(r) : "?") + ")";
}

engine::Expected<int> Renderer::addBodyMesh(const engine::SkinnedMesh& mesh,
                                            const engine::MeshLod* lod) {
  if (mesh.num_joints > kMaxJoints)
    return engine::Error("body mesh: " + std::to_string(mesh.num_joints) +
                         " joints; the renderer skins at most " + std::to_string(kMaxJoints));
  if (mesh.positions.size() != 3u * mesh.num_vertices ||
      mesh.joints.size() != 4u * mesh.num_vertices)
    return engine::Error("body mesh: arrays do not match its vertex count");
  MeshBuffers b;
  b.joints = mesh.num_joints;
  if (lod) {
    MOJO_ASSIGN_OR_RETURN(const engine::SkinnedMesh coarse, engine::applyMeshLod(mesh, *lod));
    b.coarse = uploadMesh(gl_, coarse);
  }
  b.full = uploadMesh(gl_, mesh);
  if (!lod) b.coarse = b.full;
  impl_->meshes.push_back(b);
  return static_cast<int>(impl_->meshes.size() - 1);
}

void Renderer::removeBodyMeshes() {
  for (auto& b : impl_->meshes) {
    if (b.coarse.vao != b.full.vao) deleteMesh(gl_, &b.coarse);
    deleteMesh(gl_, &b.full);
  }
  impl_->meshes.clear();
}

RenderStats Renderer::render(const Scene& scene, int width, int height) {
  const GlFunctions& gl = gl_;
  Impl& m = *impl_;
  RenderStats stats;
  const float aspect = static_cast<float>(width) / std::max(1, height);
  const Mat4 vp = scene.camera.viewProjection(aspect);
  const Vec3 eye = scene.camera.eye();
  beginFrame(gl, scene, width, height);
  drawGround(gl, m, scene, vp);
  drawBodies(gl, m, scene, vp, eye, &stats);
  drawSpheres(gl, m, scene, vp, eye, &stats);
  drawLines(gl, m, scene, vp, &stats);
  drawTexts(gl, m, scene, width, height);
  gl.BindVertexArray(0);
  gl.UseProgram(0);
  return stats;
}

engine::Expected<RgbaImage> Renderer::renderToImage(const Scene& scene, int width, int height,
                                                    int samples) {
  return capture(width, height, samples, [&] { render(scene, width, height); });
}

engine::Expected<RgbaImage> Renderer::capture(int width, int height, int samples,
                                              const std::function<void()>& draw) {
  if (width < 1 || height < 1 || width > 8192 || height > 8192)
    return engine::Error("image size " + std::to_string(width) + "x" + std::to_string(height) +
                         ": expected 1 to 8192 pixels each way");
  const GlFunctions& gl = gl_;
  GLuint fbo[2] = {0, 0}, rb[3] = {0, 0, 0};
  gl.GenFramebuffers(2, fbo);
  gl.GenRenderbuffers(3, rb);
  const int s = std::max(1, samples);
  gl.BindRenderbuffer(GL_RENDERBUFFER, rb[0]);
  gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, s, GL_RGBA8, width, height);
  gl.BindRenderbuffer(GL_RENDERBUFFER, rb[1]);
  gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, s, GL_DEPTH_COMPONENT24, width, height);
  gl.BindFramebuffer(GL_FRAMEBUFFER, fbo[0]);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb[0]);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rb[1]);
  const bool ok_ms = gl.CheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
  gl.BindRenderbuffer(GL_RENDERBUFFER, rb[2]);
  gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, 0, GL_RGBA8, width, height);
  gl.BindFramebuffer(GL_FRAMEBUFFER, fbo[1]);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb[2]);
  const bool ok_resolve = gl.CheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
  RgbaImage img;
  if (ok_ms && ok_resolve) {
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo[0]);
    draw();
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, fbo[0]);
    gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo[1]);
    gl.BlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, fbo[1]);
    img.width = width, img.height = height;
    img.pixels.resize(static_cast<std::size_t>(width) * height * 4);
    gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
    gl.ReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, img.pixels.data());
    // GL rows run bottom-up; images top-down.
    const std::size_t row = static_cast<std::size_t>(width) * 4;
    std::vector<std::uint8_t> tmp(row);
    for (int y = 0; y < height / 2; ++y) {
      std::uint8_t* a = img.pixels.data() + y * row;
      std::uint8_t* b = img.pixels.data() + (height - 1 - y) * row;
      std::copy(a, a + row, tmp.data());
      std::copy(b, b + row, a);
      std::copy(tmp.data(), tmp.data() + row, b);
    }
  }
  gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
  gl.DeleteFramebuffers(2, fbo);
  gl.DeleteRenderbuffers(3, rb);
  if (!ok_ms || !ok_resolve)
    return engine::Error("the OpenGL context cannot make a " + std::to_string(s) +
                         "x multisampled " + std::to_string(width) + "x" + std::to_string(height) +
                         " framebuffer");
  if (GLenum e = gl.GetError(); e != GL_NO_ERROR)
    return engine::Error("OpenGL error " + std::to_string(e) + " while rendering");
  return img;
}

}  // namespace mojo::app
