// The shipped assets (assets/ in the source tree) as the test suites use them: their paths, and
// the bodies and marker layouts loaded once per test binary. Engine only (no model/ header), so
// the engine suites build without LibTorch.
//
// Naming, as in engine/util/assets.h: a body's stem is its file name without .npz, and names its
// companions (assets/body/<stem>.npz, assets/markers/<stem>_<LAYOUT>.json).
#pragma once

#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>

#include "engine/body/body_model_file.h"
#include "engine/body/marker_layout.h"

namespace mojo::test {

// The body stems: the built-in body (engine/body/builtin_body.h makes it) and the MakeHuman body
// (the programs' default body, 52 joints).
inline constexpr const char* kBuiltinBody = "mojo_body";
inline constexpr const char* kMakeHumanBody = "mojo_makehuman";

// <source tree>/assets/<relative>, e.g. assetPath("models/dlow_cmu41.pt"). Always the source
// tree's assets (MOJO_SOURCE_DIR), never $MOJO_ASSETS.
inline std::string assetPath(const std::string& relative) {
  return std::string(MOJO_SOURCE_DIR) + "/assets/" + relative;
}

// assets/demo/demo_walk.bvh: the bundled demo clip (a walk with a turn, 481 frames at 60 fps,
// centimetres).
inline std::string demoClipPath() { return assetPath("demo/demo_walk.bvh"); }

// assets/body/<stem>.npz, e.g. bodyPath(kBuiltinBody).
inline std::string bodyPath(const std::string& stem) { return assetPath("body/" + stem + ".npz"); }

// assets/markers/<stem>_<layout>.json, e.g. layoutPath(kMakeHumanBody, "SSM2_67").
inline std::string layoutPath(const std::string& stem, const std::string& layout) {
  return assetPath("markers/" + stem + "_" + layout + ".json");
}

namespace detail {

// Loads `path` with `load` the first time a path is asked for and keeps it for the rest of the
// test binary. A file that does not load throws: GoogleTest fails the test that asked with the
// path and the reason, and the binary's other tests still run.
template <typename T, typename Load>
const T& cachedAsset(const std::string& path, Load load) {
  static std::mutex mutex;
  static std::map<std::string, T> cache;  // a map's elements never move: references stay valid
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(path);
  if (it == cache.end()) {
    engine::Expected<T> loaded = load(path);
    if (!loaded.ok()) {
      const std::string& why = loaded.error().message();  // names the file, mostly
      throw std::runtime_error("a shipped test asset does not load: " +
                               (why.find(path) == std::string::npos ? path + ": " + why : why));
    }
    it = cache.emplace(path, std::move(loaded).value()).first;
  }
  return it->second;
}

}  // namespace detail

// The body assets/body/<stem>.npz, loaded once per test binary (default load options). Fails
// the calling test when the file does not load.
inline const engine::BodyModel& shippedBody(const std::string& stem) {
  return detail::cachedAsset<engine::BodyModel>(
      bodyPath(stem), [](const std::string& path) { return engine::loadBodyModel(path); });
}

// The marker layout assets/markers/<stem>_<layout>.json of that body (vertex ids of
// shippedBody(stem)), loaded once per test binary. Fails the calling test when it does not load.
inline const engine::MarkerLayout& shippedLayout(const std::string& stem,
                                                 const std::string& layout) {
  return detail::cachedAsset<engine::MarkerLayout>(
      layoutPath(stem, layout),
      [](const std::string& path) { return engine::loadMarkerLayout(path); });
}

// The built-in body and its layouts ("CMU41", "SSM2_67"), the bodies most engine tests fit:
// shippedBody(kBuiltinBody) and shippedLayout(kBuiltinBody, layout).
inline const engine::BodyModel& builtinBody() { return shippedBody(kBuiltinBody); }
inline const engine::MarkerLayout& builtinLayout(const std::string& layout) {
  return shippedLayout(kBuiltinBody, layout);
}

}  // namespace mojo::test
