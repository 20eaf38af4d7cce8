#include "app/render/gl_functions.h"

namespace mojo::app {

bool loadGlFunctions(GlProcLoader loader, GlFunctions* gl, std::string* why) {
  *gl = GlFunctions{};
#define MOJO_GL_LOAD(ret, name, params)                                                  \
  gl->name = reinterpret_cast<ret(APIENTRY*) params>(loader("gl" #name));                \
  if (!gl->name) {                                                                       \
    if (why) *why = "the OpenGL context has no gl" #name " (OpenGL 3.3 core is needed)"; \
    return false;                                                                        \
  }
  MOJO_GL_FUNCTIONS(MOJO_GL_LOAD)
#undef MOJO_GL_LOAD
  return true;
}

}  // namespace mojo::app
