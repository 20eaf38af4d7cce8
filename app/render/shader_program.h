// A linked GLSL program from two embedded shaders (shaders/), with its uniform locations.
#pragma once

#include <initializer_list>
#include <map>
#include <string>

#include "app/render/gl_functions.h"
#include "engine/io/error.h"

namespace mojo::app {

struct ShaderProgram {
  GLuint id = 0;
  std::map<std::string, GLint> uniforms;  // name -> location (-1 when the compiler dropped it)
};

// Compiles vertex + fragment shader files (e.g. "body.vert", "body.frag") in the current context;
// errors carry the file name and the GLSL log.
engine::Expected<ShaderProgram> linkShaderProgram(const GlFunctions& gl, const char* vertex,
                                                  const char* fragment,
                                                  std::initializer_list<const char*> uniforms);

}  // namespace mojo::app
