// An OSMesa (llvmpipe) OpenGL 3.3+ core context with its own colour buffer, for rendering
// without a display: `mojo render`, `mojo-studio --headless`, golden-image tests.
#pragma once

#include <memory>

#include "app/render/gl_functions.h"
#include "engine/io/error.h"

namespace mojo::app {

class HeadlessContext {
 public:
  // Creates the context and makes it current on this thread (width x height default buffer).
  static engine::Expected<std::unique_ptr<HeadlessContext>> create(int width = 64, int height = 64);
  ~HeadlessContext();
  HeadlessContext(const HeadlessContext&) = delete;
  HeadlessContext& operator=(const HeadlessContext&) = delete;
  const GlFunctions& gl() const { return gl_; }

 private:
  HeadlessContext() = default;
  struct Impl;
  std::unique_ptr<Impl> impl_;
  GlFunctions gl_;
};

}  // namespace mojo::app
