#include "app/render/headless_context.h"

#include <GL/osmesa.h>

#include <vector>

namespace mojo::app {

struct HeadlessContext::Impl {
  OSMesaContext context = nullptr;
  std::vector<unsigned char> buffer;
};

HeadlessContext::~HeadlessContext() {
  if (impl_ && impl_->context) OSMesaDestroyContext(impl_->context);
}

engine::Expected<std::unique_ptr<HeadlessContext>> HeadlessContext::create(int width, int height) {
  std::unique_ptr<HeadlessContext> c(new HeadlessContext());
  c->impl_ = std::make_unique<Impl>();
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         24,
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         3,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         3,
                         0};
  c->impl_->context = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!c->impl_->context)
    return engine::Error(
        "OSMesa could not create an OpenGL 3.3 core context (libosmesa6 with llvmpipe is needed)");
  c->impl_->buffer.assign(static_cast<std::size_t>(width) * height * 4, 0);
  if (!OSMesaMakeCurrent(c->impl_->context, c->impl_->buffer.data(), GL_UNSIGNED_BYTE, width,
                         height))
    return engine::Error("OSMesa could not make its context current");
  std::string why;
  if (!loadGlFunctions(reinterpret_cast<GlProcLoader>(&OSMesaGetProcAddress), &c->gl_, &why))
    return engine::Error("OSMesa: " + why);
  return c;
}

}  // namespace mojo::app
