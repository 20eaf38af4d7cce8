#include "app/render/shader_program.h"

#include "app/render/embedded_shaders.h"

namespace mojo::app {
namespace {

engine::Expected<GLuint> compile(const GlFunctions& gl, GLenum type, const char* name) {
  const char* src = embeddedShader(name);
  if (!src) return engine::Error(std::string("shader ") + name + " was not embedded");
  GLuint s = gl.CreateShader(type);
  gl.ShaderSource(s, 1, &src, nullptr);
  gl.CompileShader(s);
  GLint ok = 0;
  gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096] = {0};
    gl.GetShaderInfoLog(s, sizeof log, nullptr, log);
    gl.DeleteShader(s);
    return engine::Error(std::string("shaders/") + name + ": " + log);
  }
  return s;
}

}  // namespace

engine::Expected<ShaderProgram> linkShaderProgram(const GlFunctions& gl, const char* vs,
                                                  const char* fs,
                                                  std::initializer_list<const char*> uniforms) {
  MOJO_ASSIGN_OR_RETURN(GLuint v, compile(gl, GL_VERTEX_SHADER, vs));
  auto f = compile(gl, GL_FRAGMENT_SHADER, fs);
  if (!f.ok()) {
    gl.DeleteShader(v);
    return f.error();
  }
  ShaderProgram p;
  p.id = gl.CreateProgram();
  gl.AttachShader(p.id, v);
  gl.AttachShader(p.id, *f);
  gl.LinkProgram(p.id);
  gl.DeleteShader(v);
  gl.DeleteShader(*f);
  GLint ok = 0;
  gl.GetProgramiv(p.id, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096] = {0};
    gl.GetProgramInfoLog(p.id, sizeof log, nullptr, log);
    gl.DeleteProgram(p.id);
    return engine::Error(std::string("linking ") + vs + " + " + fs + ": " + log);
  }
  for (const char* u : uniforms) p.uniforms[u] = gl.GetUniformLocation(p.id, u);
  return p;
}

}  // namespace mojo::app
