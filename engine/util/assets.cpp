#include "engine/util/assets.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "engine/io/file_io.h"
#include "engine/motion/motion_dataset.h"

#ifndef MOJO_ASSETS_DIR
#define MOJO_ASSETS_DIR "assets"
#endif

namespace mojo::engine {

std::string assetsDir() {
  const char* env = std::getenv("MOJO_ASSETS");
  return env && *env ? env : MOJO_ASSETS_DIR;
}

std::string defaultBodyPath() { return assetsDir() + "/body/mojo_makehuman.npz"; }
std::string defaultModelPath() {
  return assetsDir() + "/models/dlow_makehuman_kl4_dance025_loop3_walk3_cmu41.pt";
}

std::string bodyStem(const std::string& body_path) {
  std::string base = body_path.substr(body_path.find_last_of('/') + 1);
  if (base.size() > 4 && base.compare(base.size() - 4, 4, ".npz") == 0)
    base.resize(base.size() - 4);
  return base;
}

std::string markerLayoutPath(const std::string& body_path, const std::string& layout) {
  if (layout.find('/') != std::string::npos ||
      (layout.size() > 5 && layout.compare(layout.size() - 5, 5, ".json") == 0))
    return layout;
  return assetsDir() + "/markers/" + bodyStem(body_path) + "_" + layout + ".json";
}

std::string posePriorPath(const std::string& body_path) {
  return assetsDir() + "/prior/" + bodyStem(body_path) + "_pose_prior.json";
}

std::vector<std::string> shippedBodies() {
  std::vector<std::string> out;
  std::error_code ec;
  for (auto it = std::filesystem::directory_iterator(assetsDir() + "/body", ec);
       !ec && it != std::filesystem::directory_iterator(); it.increment(ec)) {
    const std::string p = it->path().string();
    if (p.size() > 4 && p.compare(p.size() - 4, 4, ".npz") == 0) out.push_back(p);
  }
  std::sort(out.begin(), out.end());
  return out;
}

Expected<std::string> shippedBodyWithHash(const std::string& hash) {
  std::string looked;
  for (const std::string& path : shippedBodies()) {
    auto bytes = readFile(path);
    if (!bytes.ok()) continue;
    if (fnv1a64Hex(*bytes) == hash) return path;
    looked += (looked.empty() ? "" : ", ") + bodyStem(path);
  }
  return Error("no shipped body has hash " + hash + " (looked at " +
               (looked.empty() ? std::string("none") : looked) + " in " + assetsDir() +
               "/body); give the body the model was trained on with --body");
}

Expected<std::string> bodyFor(const std::string& explicit_body, const std::string& recorded_hash) {
  if (!explicit_body.empty()) return explicit_body;
  if (recorded_hash.empty()) return defaultBodyPath();
  return shippedBodyWithHash(recorded_hash);
}

}  // namespace mojo::engine
