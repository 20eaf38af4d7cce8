// The OpenGL 3.3 core functions the renderer uses, as one table of pointers resolved through the
// current context's GetProcAddress (glfwGetProcAddress for a window, OSMesaGetProcAddress
// headless). Nothing links libGL: one binary can draw into either context.
#pragma once

#include <GL/glcorearb.h>

#include <string>

namespace mojo::app {

// X(return type, name, parameter list): every entry point the drawing code may call.
#define MOJO_GL_FUNCTIONS(X)                                                             \
  X(void, Viewport, (GLint, GLint, GLsizei, GLsizei))                                    \
  X(void, Scissor, (GLint, GLint, GLsizei, GLsizei))                                     \
  X(void, ClearColor, (GLfloat, GLfloat, GLfloat, GLfloat))                              \
  X(void, Clear, (GLbitfield))                                                           \
  X(void, Enable, (GLenum))                                                              \
  X(void, Disable, (GLenum))                                                             \
  X(void, BlendFunc, (GLenum, GLenum))                                                   \
  X(void, BlendFuncSeparate, (GLenum, GLenum, GLenum, GLenum))                           \
  X(void, BlendEquation, (GLenum))                                                       \
  X(void, DepthMask, (GLboolean))                                                        \
  X(void, ColorMask, (GLboolean, GLboolean, GLboolean, GLboolean))                       \
  X(void, DepthFunc, (GLenum))                                                           \
  X(void, CullFace, (GLenum))                                                            \
  X(void, PolygonOffset, (GLfloat, GLfloat))                                             \
  X(void, GenVertexArrays, (GLsizei, GLuint*))                                           \
  X(void, BindVertexArray, (GLuint))                                                     \
  X(void, DeleteVertexArrays, (GLsizei, const GLuint*))                                  \
  X(void, GenBuffers, (GLsizei, GLuint*))                                                \
  X(void, BindBuffer, (GLenum, GLuint))                                                  \
  X(void, BufferData, (GLenum, GLsizeiptr, const void*, GLenum))                         \
  X(void, DeleteBuffers, (GLsizei, const GLuint*))                                       \
  X(void, VertexAttribPointer, (GLuint, GLint, GLenum, GLboolean, GLsizei, const void*)) \
  X(void, VertexAttribIPointer, (GLuint, GLint, GLenum, GLsizei, const void*))           \
  X(void, EnableVertexAttribArray, (GLuint))                                             \
  X(void, VertexAttribDivisor, (GLuint, GLuint))                                         \
  X(GLuint, CreateShader, (GLenum))                                                      \
  X(void, ShaderSource, (GLuint, GLsizei, const GLchar* const*, const GLint*))           \
  X(void, CompileShader, (GLuint))                                                       \
  X(void, GetShaderiv, (GLuint, GLenum, GLint*))                                         \
  X(void, GetShaderInfoLog, (GLuint, GLsizei, GLsizei*, GLchar*))                        \
  X(void, DeleteShader, (GLuint))                                                        \
  X(GLuint, CreateProgram, (void))                                                       \
  X(void, AttachShader, (GLuint, GLuint))                                                \
  X(void, LinkProgram, (GLuint))                                                         \
  X(void, GetProgramiv, (GLuint, GLenum, GLint*))                                        \
  X(void, GetProgramInfoLog, (GLuint, GLsizei, GLsizei*, GLchar*))                       \
  X(void, DeleteProgram, (GLuint))                                                       \
  X(void, UseProgram, (GLuint))                                                          \
  X(GLint, GetUniformLocation, (GLuint, const GLchar*))                                  \
  X(void, Uniform1i, (GLint, GLint))                                                     \
  X(void, Uniform1f, (GLint, GLfloat))                                                   \
  X(void, Uniform3fv, (GLint, GLsizei, const GLfloat*))                                  \
  X(void, Uniform4fv, (GLint, GLsizei, const GLfloat*))                                  \
  X(void, UniformMatrix4fv, (GLint, GLsizei, GLboolean, const GLfloat*))                 \
  X(void, DrawElements, (GLenum, GLsizei, GLenum, const void*))                          \
  X(void, DrawElementsInstanced, (GLenum, GLsizei, GLenum, const void*, GLsizei))        \
  X(void, DrawArrays, (GLenum, GLint, GLsizei))                                          \
  X(void, GenTextures, (GLsizei, GLuint*))                                               \
  X(void, BindTexture, (GLenum, GLuint))                                                 \
  X(void, DeleteTextures, (GLsizei, const GLuint*))                                      \
  X(void, TexImage2D,                                                                    \
    (GLenum, GLint, GLint, GLsizei, GLsizei, GLint, GLenum, GLenum, const void*))        \
  X(void, TexParameteri, (GLenum, GLenum, GLint))                                        \
  X(void, ActiveTexture, (GLenum))                                                       \
  X(void, PixelStorei, (GLenum, GLint))                                                  \
  X(void, ReadPixels, (GLint, GLint, GLsizei, GLsizei, GLenum, GLenum, void*))           \
  X(void, GenFramebuffers, (GLsizei, GLuint*))                                           \
  X(void, BindFramebuffer, (GLenum, GLuint))                                             \
  X(void, DeleteFramebuffers, (GLsizei, const GLuint*))                                  \
  X(void, GenRenderbuffers, (GLsizei, GLuint*))                                          \
  X(void, BindRenderbuffer, (GLenum, GLuint))                                            \
  X(void, DeleteRenderbuffers, (GLsizei, const GLuint*))                                 \
  X(void, RenderbufferStorageMultisample, (GLenum, GLsizei, GLenum, GLsizei, GLsizei))   \
  X(void, FramebufferRenderbuffer, (GLenum, GLenum, GLenum, GLuint))                     \
  X(GLenum, CheckFramebufferStatus, (GLenum))                                            \
  X(void, BlitFramebuffer,                                                               \
    (GLint, GLint, GLint, GLint, GLint, GLint, GLint, GLint, GLbitfield, GLenum))        \
  X(void, Finish, (void))                                                                \
  X(GLenum, GetError, (void))                                                            \
  X(const GLubyte*, GetString, (GLenum))

struct GlFunctions {
#define MOJO_GL_MEMBER(ret, name, params) ret(APIENTRY* name) params = nullptr;
  MOJO_GL_FUNCTIONS(MOJO_GL_MEMBER)
#undef MOJO_GL_MEMBER
};

using GlProcLoader = void* (*)(const char* name);

// Resolves every entry ("gl" + name) with `loader` in the current context. Returns false and
// names the first missing function in *why when the context lacks one.
bool loadGlFunctions(GlProcLoader loader, GlFunctions* gl, std::string* why);

}  // namespace mojo::app
