// libFuzzer target: the BVH reader and writer must never crash, hang or leak on any input.
#include <cstddef>
#include <cstdint>
#include <string>

#include "engine/motion/bvh_reader.h"
#include "engine/motion/bvh_writer.h"
#include "engine/motion/glitches.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  mojo::engine::MotionReadOptions options;
  options.max_frames = 100000;
  auto clip = mojo::engine::parseBvh(text, "fuzz.bvh", options);
  if (clip.ok()) {
    mojo::engine::detectGlitches(*clip);
    if (clip->numFrames() < 1000) (void)mojo::engine::formatBvh(*clip);
  }
  return 0;
}
