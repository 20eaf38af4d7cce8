// `mojo export`: a prediction file (mojo predict) -> glTF 2.0 binary with a skinned body of the
// fitted shape (one animation per sample, or all samples side by side), or one sample's body as
// BVH. The prediction's settings go into the glTF asset's extras.
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "app/cli/command_line.h"
#include "app/cli/commands.h"
#include "engine/body/body_model_file.h"
#include "engine/export/body_clip.h"
#include "engine/export/face_forward.h"
#include "engine/export/gltf_writer.h"
#include "engine/export/prediction_file.h"
#include "engine/motion/bvh_writer.h"
#include "engine/util/assets.h"

#ifndef MOJO_ASSETS_DIR
#define MOJO_ASSETS_DIR "assets"
#endif

namespace mojo::app {
namespace {

const CommandFailure fail{"export"};

}  // namespace

int runExportCommand(const std::vector<std::string>& args) {
  CommandLine cl(
      "mojo export PRED.npz --out FILE.glb [--layout animations|side-by-side] | --bvh FILE",
      "Exports a prediction (mojo predict, recursive projection on) as glTF 2.0 binary:\n"
      "a skinned mesh of the fitted body shape with the body model's skeleton; either\n"
      "one body with an animation per sample (the 15 observed frames, then the future)\n"
      "plus the history alone, or all samples side by side in one animation. Frames at\n"
      "k / fps seconds; the prediction's settings in the asset's extras. --bvh writes one\n"
      "sample's body (--sample K) as BVH instead. The armature is named after the body\n"
      "(Blender's actions: sample_1_NAME); the frame rate is in the extras (\"fps\").",
      {{"out", "FILE.glb", "the glTF file: .glb binary, or .gltf JSON (written atomically)", ""},
       {"layout", "NAME", "animations | side-by-side", "animations"},
       {"spacing", "M", "metres between samples side by side", "1.0"},
       {"body", "BODY.npz",
        "the body model of the prediction (default: the shipped body whose hash it records)", ""},
       {"bvh", "FILE.bvh", "write one sample as BVH instead", ""},
       {"sample", "K", "the sample for --bvh (1-based)", "1"},
       {"units", "UNIT", "length unit of --bvh: m, or cm (MotionBuilder, Maya)", "m"},
       {"name", "NAME", "the armature's name (default: the body file's stem)", ""},
       {"face-z", "",
        "turn and move everything so the last observed body faces +Z above the origin", ""},
       {"force", "", "overwrite an existing output", ""}});
  if (auto st = cl.parse(args); !st.ok()) return fail(st.error().message(), 2);
  if (cl.helpRequested()) return std::printf("%s", cl.helpText().c_str()), 0;
  if (cl.positional().size() != 1) return fail("expected one PRED.npz (see --help)", 2);
  if (cl.has("out") == cl.has("bvh")) return fail("give --out FILE.glb or --bvh FILE.bvh", 2);
  const std::string out = cl.has("out") ? cl.get("out") : cl.get("bvh");
  if (std::filesystem::exists(out) && !cl.has("force"))
    return fail(out + " exists (use --force to overwrite)", 2);
  engine::GltfExportOptions o;
  const std::string layout = cl.get("layout");
  if (layout == "animations")
    o.layout = engine::GltfLayout::kAnimationPerSample;
  else if (layout == "side-by-side")
    o.layout = engine::GltfLayout::kSideBySide;
  else
    return fail("--layout: expected animations or side-by-side, got \"" + layout + "\"", 2);
  auto spacing = cl.getDouble("spacing");
  if (!spacing.ok()) return fail("--spacing: expected metres", 2);
  o.spacing = *spacing;
  if (cl.has("name")) {
    o.name = cl.get("name");
    if (auto st = o.validate(); !st.ok()) return fail("--name: " + st.error().message(), 2);
  }

  const std::string path = cl.positional()[0];
  // The prediction's bodies, every array checked (engine/export/prediction_file.h).
  auto pred = engine::readPredictionBodies(path);
  if (!pred.ok()) return fail(pred.error().message(), 1);
  const auto meta = nlohmann::json::parse(pred->meta_json, nullptr, false);
  auto body_path = engine::bodyFor(cl.get("body"), pred->body_model_hash);
  if (!body_path.ok()) return fail(path + ": " + body_path.error().message(), 1);
  auto body = engine::loadBodyModel(*body_path);
  if (!body.ok()) return fail(body.error().message(), 1);
  if (pred->joints != body->numJoints())
    return fail(path + ": poses have " + std::to_string(pred->joints) + " joints; the body model " +
                    *body_path + " has " + std::to_string(body->numJoints()),
                1);
  if (pred->betas.size() > std::size_t(body->numShapes()))
    return fail(path + ": betas has " + std::to_string(pred->betas.size()) + " values; the body " +
                    *body_path + " has " + std::to_string(body->numShapes()) + " shape components",
                1);
  const int K = pred->samples, F = pred->frames, P = pred->history_frames;
  const auto& b = pred->betas;
  engine::GltfMotion motion = pred->motion();
  if (!cl.has("name")) o.name = engine::gltfName(engine::bodyStem(*body_path));
  if (cl.has("face-z"))
    if (auto st = engine::faceForward(*body, &motion); !st.ok())
      return fail(path + ": " + st.error().message(), 1);
  o.fps = pred->fps;
  if (cl.has("bvh")) {
    auto s = cl.getInt("sample");
    if (!s.ok() || *s < 1 || *s > K) return fail("--sample: expected 1 to " + std::to_string(K), 2);
    auto frames = motion.history;
    frames.insert(frames.end(), motion.samples[*s - 1].begin(), motion.samples[*s - 1].end());
    auto clip = engine::bodyPosesToClip(*body, b, frames, o.fps);
    if (!clip.ok()) return fail(clip.error().message(), 1);
    engine::BvhWriteOptions bo;
    if (cl.get("units") == "cm")
      bo.metres_per_unit = 0.01;
    else if (cl.get("units") == "m")
      bo.metres_per_unit = 1.0;
    else
      return fail("--units: expected m or cm, not '" + cl.get("units") + "'", 2);
    if (auto st = engine::writeBvh(*clip, out, bo); !st.ok()) return fail(st.error().message(), 1);
    std::printf("wrote %s: sample %ld, %zu frames at %g fps, %d joints\n", out.c_str(), *s,
                frames.size(), o.fps, body->numJoints());
    return 0;
  }
  nlohmann::json extras = {{"mojo", meta.is_object() ? meta : nlohmann::json::object()}};
  extras["mojo"]["exported_from"] = path;
  o.extras_json = extras.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (auto st = engine::writeGltf(out, *body, motion, o); !st.ok())
    return fail(st.error().message(), 1);
  std::printf("wrote %s: %s, %d samples of %d + %d frames at %g fps, %d joints, %d vertices\n",
              out.c_str(), layout.c_str(), K, P, F, o.fps, body->numJoints(), body->numVertices());
  return 0;
}

}  // namespace mojo::app
