// `mojo export`: a prediction file (mojo predict) -> glTF 2.0 binary with a skinned body of the
// fitted shape (one animation per sample, or all samples side by side), or one sample's body as
// BVH. The prediction's settings go into the glTF asset's extras.
//
// The steps, in runExportCommand's order: the command line checked (readExportRequest), the
// prediction's bodies and the body model loaded (loadExportInputs), then one sample written as
// BVH (writeBvhSample) or every sample as glTF (writeGltfFile).
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>

#include "app/cli/command_line.h"
#include "app/cli/commands.h"
#include "engine/body/body_model_file.h"
#include "engine/export/body_clip.h"
#include "engine/export/body_motion.h"
#include "engine/export/face_forward.h"
#include "engine/export/gltf_writer.h"
#include "engine/export/prediction_file.h"
#include "engine/export/take_file.h"
#include "engine/io/npz.h"
#include "engine/motion/bvh_writer.h"
#include "engine/util/assets.h"

#ifndef MOJO_ASSETS_DIR
#define MOJO_ASSETS_DIR "assets"
#endif

namespace mojo::app {
namespace {

const CommandFailure fail{"export"};

CommandLine exportCommandLine() {
  return CommandLine(
      "mojo export (PRED.npz | TAKE.npz) --out FILE.glb [--layout animations|side-by-side] | --bvh "
      "FILE",
      "Exports a prediction (mojo predict, recursive projection on) as glTF 2.0 binary:\n"
      "a skinned mesh of the fitted body shape with the body model's skeleton; either\n"
      "one body with an animation per sample (the 15 observed frames, then the future)\n"
      "plus the history alone, or all samples side by side in one animation. Frames at\n"
      "k / fps seconds; the prediction's settings in the asset's extras. --bvh writes one\n"
      "sample's body (--sample K) as BVH instead. The armature is named after the body\n"
      "(Blender's actions: sample_1_NAME); the frame rate is in the extras (\"fps\").\n"
      "A take (mojo continue) exports as the clip's frames (\"history\") and the whole take\n"
      "(\"take\": the clip's frames, then every kept future); --bvh writes the whole take.",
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
}

// What to write and where: the output (--out or --bvh) and the glTF options of the command line.
struct ExportRequest {
  std::string out;
  std::string layout;  // "animations" or "side-by-side"
  engine::GltfExportOptions gltf;
};

engine::Expected<ExportRequest> readExportRequest(const CommandLine& cl) {
  using engine::Error;
  if (cl.positional().size() != 1) return Error("expected one PRED.npz (see --help)");
  if (cl.has("out") == cl.has("bvh")) return Error("give --out FILE.glb or --bvh FILE.bvh");
  ExportRequest r;
  r.out = cl.has("out") ? cl.get("out") : cl.get("bvh");
  if (std::filesystem::exists(r.out) && !cl.has("force"))
    return Error(r.out + " exists (use --force to overwrite)");
  r.layout = cl.get("layout");
  auto layout = engine::parseGltfLayout(r.layout);
  if (!layout.ok()) return Error("--" + layout.error().message());
  r.gltf.layout = *layout;
  auto spacing = cl.getDouble("spacing");
  if (!spacing.ok()) return Error("--spacing: expected metres");
  r.gltf.spacing = *spacing;  // metres
  if (cl.has("name")) {
    r.gltf.name = cl.get("name");
    if (auto st = r.gltf.validate(); !st.ok()) return Error("--name: " + st.error().message());
  }
  return r;
}

// The prediction's bodies (every array checked, engine/export/prediction_file.h), its metadata,
// and the body model it records (or --body), which must have its joints and enough shapes.
struct ExportInputs {
  std::string path;  // the prediction file
  std::optional<engine::PredictionBodies> pred;
  nlohmann::json meta;  // the prediction's metadata; not an object if it does not parse
  std::string body_path;
  std::optional<engine::BodyModel> body;
  engine::GltfMotion motion;       // the body poses to export, turned with --face-z
  bool is_take = false;            // a take file: one sample, "take", after the source frames
  engine::GltfMotion take_motion;  // a take's (engine/export/take_file.h takeMotion)
};

int loadTake(const std::string& path, ExportInputs* in) {
  auto take = engine::readTake(path);
  if (!take.ok()) return fail(take.error().message(), 1);
  engine::PredictionBodies p;
  p.meta_json = take->meta_json;
  p.body_model_hash = take->body_model_hash;
  p.fps = take->fps;
  p.joints = take->numBodyJoints();
  p.betas = take->betas;
  p.history_frames = take->source_frames;
  p.samples = take->frames() > take->source_frames ? 1 : 0;
  p.frames = take->frames() - take->source_frames;
  in->pred.emplace(std::move(p));
  in->take_motion = engine::takeMotion(*take);
  in->is_take = true;
  return 0;
}

int loadExportInputs(const CommandLine& cl, ExportInputs* in) {
  const std::string& path = in->path;
  if (engine::isTakeFile(path)) {
    if (int rc = loadTake(path, in)) return rc;
  } else {
    auto pred = engine::readPredictionBodies(path);
    if (!pred.ok()) return fail(pred.error().message(), 1);
    in->pred.emplace(std::move(*pred));
  }
  in->meta = nlohmann::json::parse(in->pred->meta_json, nullptr, false);
  auto body_path = engine::bodyFor(cl.get("body"), in->pred->body_model_hash);
  if (!body_path.ok()) return fail(path + ": " + body_path.error().message(), 1);
  in->body_path = *body_path;
  auto body = engine::loadBodyModel(in->body_path);
  if (!body.ok()) return fail(body.error().message(), 1);
  in->body.emplace(std::move(*body));
  const engine::PredictionBodies& p = *in->pred;
  if (p.joints != in->body->numJoints())
    return fail(path + ": poses have " + std::to_string(p.joints) + " joints; the body model " +
                    in->body_path + " has " + std::to_string(in->body->numJoints()),
                1);
  if (p.betas.size() > std::size_t(in->body->numShapes()))
    return fail(path + ": betas has " + std::to_string(p.betas.size()) + " values; the body " +
                    in->body_path + " has " + std::to_string(in->body->numShapes()) +
                    " shape components",
                1);
  in->motion = in->is_take ? in->take_motion : p.motion();
  return 0;
}

// Sample --sample (1-based) after the history, as one BVH clip of the body in --units.
int writeBvhSample(const CommandLine& cl, const ExportInputs& in, const ExportRequest& r) {
  const engine::BodyModel& body = *in.body;
  const int K = in.pred->samples;
  auto s = cl.getInt("sample");
  if (in.is_take && K == 0)
    s = 0;  // a take of source frames only: those
  else if (!s.ok() || *s < 1 || *s > K)
    return fail("--sample: expected 1 to " + std::to_string(K), 2);
  auto clip =
      K == 0 ? engine::bodyPosesToClip(body, in.motion.betas, in.motion.history, r.gltf.fps)
             : engine::sampleClip(body, in.motion, static_cast<std::size_t>(*s - 1), r.gltf.fps);
  if (!clip.ok()) return fail(clip.error().message(), 1);
  engine::BvhWriteOptions bo;
  if (cl.get("units") == "cm")
    bo.metres_per_unit = 0.01;
  else if (cl.get("units") == "m")
    bo.metres_per_unit = 1.0;
  else
    return fail("--units: expected m or cm, not '" + cl.get("units") + "'", 2);
  if (auto st = engine::writeBvh(*clip, r.out, bo); !st.ok()) return fail(st.error().message(), 1);
  if (in.is_take)
    std::printf("wrote %s: the take, %zu frames at %g fps, %d joints\n", r.out.c_str(),
                static_cast<std::size_t>(clip->numFrames()), r.gltf.fps, body.numJoints());
  else
    std::printf("wrote %s: sample %ld, %zu frames at %g fps, %d joints\n", r.out.c_str(), *s,
                static_cast<std::size_t>(clip->numFrames()), r.gltf.fps, body.numJoints());
  return 0;
}

// Every sample as glTF, the prediction's metadata in the asset's extras ("mojo").
int writeGltfFile(const ExportInputs& in, ExportRequest r) {
  nlohmann::json extras = {{"mojo", in.meta.is_object() ? in.meta : nlohmann::json::object()}};
  extras["mojo"]["exported_from"] = in.path;
  r.gltf.extras_json = extras.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (auto st = engine::writeGltf(r.out, *in.body, in.motion, r.gltf); !st.ok())
    return fail(st.error().message(), 1);
  if (in.is_take) {
    std::printf(
        "wrote %s: a take of %d frames (%d of the clip, %d predicted) at %g fps, %d joints, "
        "%d vertices\n",
        r.out.c_str(), in.pred->history_frames + in.pred->frames, in.pred->history_frames,
        in.pred->frames, r.gltf.fps, in.body->numJoints(), in.body->numVertices());
    return 0;
  }
  std::printf("wrote %s: %s, %d samples of %d + %d frames at %g fps, %d joints, %d vertices\n",
              r.out.c_str(), r.layout.c_str(), in.pred->samples, in.pred->history_frames,
              in.pred->frames, r.gltf.fps, in.body->numJoints(), in.body->numVertices());
  return 0;
}

}  // namespace

int runExportCommand(const std::vector<std::string>& args) {
  CommandLine cl = exportCommandLine();
  if (auto st = cl.parse(args); !st.ok()) return fail(st.error().message(), 2);
  if (cl.helpRequested()) return std::printf("%s", cl.helpText().c_str()), 0;
  auto request = readExportRequest(cl);
  if (!request.ok()) return fail(request.error().message(), 2);
  ExportInputs in;
  in.path = cl.positional()[0];
  if (int rc = loadExportInputs(cl, &in)) return rc;
  if (!cl.has("name")) request->gltf.name = engine::gltfName(engine::bodyStem(in.body_path));
  if (cl.has("face-z"))
    if (auto st = engine::faceForward(*in.body, &in.motion); !st.ok())
      return fail(in.path + ": " + st.error().message(), 1);
  request->gltf.fps = in.pred->fps;
  if (cl.has("bvh")) return writeBvhSample(cl, in, *request);
  return writeGltfFile(in, *request);
}

}  // namespace mojo::app
