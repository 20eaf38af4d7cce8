// The GLSL sources of shaders/, embedded at build time (app/render/CMakeLists.txt).
#pragma once

namespace mojo::app {

// The source of a shader file ("body.vert"), or nullptr when no such file was embedded.
const char* embeddedShader(const char* name);

}  // namespace mojo::app
