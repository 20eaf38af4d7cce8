// `mojo fit CLIP`: retargets a skeleton clip onto a body model (the built-in body by default):
// one shape from a window of frames, then every frame's pose warm-started from the previous one;
// writes the body parameters, joints and markers per frame and prints the joint residuals.
//
// The steps, in runFitCommand's order: the options checked (readFitOptions), the body and
// layout loaded (loadBody), the clip loaded, repaired and resampled (loadFitClip), retargeted
// (retargetClip), the result written (fittedFile) and summarised (printFitSummary).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <optional>

#include "app/cli/command_line.h"
#include "app/cli/commands.h"
#include "engine/body/body_model_file.h"
#include "engine/body/marker_layout.h"
#include "engine/fit/retarget.h"
#include "engine/io/npz.h"
#include "engine/motion/clip_loader.h"
#include "engine/motion/resample.h"
#include "engine/util/assets.h"

#ifndef MOJO_ASSETS_DIR
#define MOJO_ASSETS_DIR "assets"
#endif

namespace mojo::app {
namespace {

const CommandFailure fail{"fit"};

// The numbers of the command line; the defaults are the engine's.
struct FitOptions {
  double fps = 0;                                             // resample first (0: keep the clip's)
  int shape_frames = engine::RetargetOptions().shape_frames;  // frames the shape is fitted on
  std::string units = engine::MotionReadOptions().units;      // length unit of the clip
};

const engine::OptionTable<FitOptions>& fitOptionTable() {
  static const engine::OptionTable<FitOptions> table = [] {
    engine::OptionTable<FitOptions> t;
    t.number("fps", &FitOptions::fps, 0, 10000, "FPS",
             "resample to this rate first (0 = keep the clip's)");
    t.integer("shape_frames", &FitOptions::shape_frames, 1, 1000, "N",
              "frames used to fit the shape");
    t.text("units", &FitOptions::units, "UNIT", "length unit of the clip (see mojo info)");
    return t;
  }();
  return table;
}

CommandLine fitCommandLine() {
  return CommandLine(
      "mojo fit [options] CLIP --out FITTED.npz",
      "Retargets a BVH or ASF/AMC clip onto a body model: the shape from --shape-frames\n"
      "frames spread over the clip, then each frame's pose (warm start from the previous\n"
      "frame). Writes betas, trans (F,3), poses (F,3J) axis-angle, joints (F,J,3), markers\n"
      "(F,M,3) of --markers, joint_errors (F,C) in metres, and fps; prints residual\n"
      "statistics. Glitches are repaired first (T-pose, corrupt leading frames, spikes).",
      joinSpecs({{{"out", "FILE", "the result (npz, atomically)", ""},
                  forceOption(),
                  {"model", "MODEL.npz", "body model", engine::defaultBodyPath()},
                  {"markers", "LAYOUT",
                   "marker layout for the markers array: a name (the model's\n"
                   "assets/markers/<model>_NAME.json) or a file",
                   "CMU41"}},
                 optionSpecs(fitOptionTable())}));
}

engine::Expected<FitOptions> readFitOptions(const CommandLine& cl) {
  FitOptions o;
  MOJO_RETURN_IF_ERROR(applyOptions(cl, fitOptionTable(), &o));
  MOJO_RETURN_IF_ERROR(fitOptionTable().checkRanges(o));
  return o;
}

// The body model and the --markers layout, checked against it.
int loadBody(const CommandLine& cl, std::optional<engine::BodyModel>* model,
             engine::MarkerLayout* layout) {
  auto m = engine::loadBodyModel(cl.get("model"));
  if (!m.ok()) return fail(m.error().message());
  model->emplace(std::move(*m));
  auto l = engine::loadMarkerLayout(engine::markerLayoutPath(cl.get("model"), cl.get("markers")));
  if (!l.ok()) return fail(l.error().message());
  if (auto st = l->validateFor(**model); !st.ok()) return fail(st.error().message());
  *layout = std::move(*l);
  return 0;
}

// The clip, its glitches repaired (each repair printed as a note), resampled to `fps` (> 0).
int loadFitClip(const CommandLine& cl, double fps, const std::string& units, engine::Clip* clip) {
  engine::ClipLoadOptions load;
  load.read.units = units;
  load.repair = true;
  auto loaded = engine::loadClip(cl.positional()[0], load);
  if (!loaded.ok()) return fail(loaded.error().message());
  *clip = loaded->clip;
  for (const auto& n : loaded->notes) std::printf("note: %s\n", n.c_str());
  if (fps > 0) {
    auto resampled = engine::resampleClip(*clip, {fps});
    if (!resampled.ok()) return fail(resampled.error().message());
    *clip = *resampled;
  }
  return 0;
}

// The clip retargeted: its joint targets, the shape and bone scales, every frame's pose, and
// how long the shape and the poses took.
struct Retargeted {
  std::optional<engine::RetargetTargets> targets;
  std::optional<engine::RetargetShape> shape;
  std::optional<engine::RetargetResult> frames;
  double shape_seconds = 0, frame_seconds = 0;
};

int retargetClip(const CommandLine& cl, const engine::BodyModel& model, const engine::Clip& clip,
                 int shape_frames, Retargeted* r) {
  auto targets = engine::retargetTargets(clip, model);
  if (!targets.ok()) return fail(cl.positional()[0] + ": " + targets.error().message());
  r->targets.emplace(std::move(*targets));
  if (clip.numFrames() < 1) return fail("the clip has no frames");
  const auto start = std::chrono::steady_clock::now();
  engine::RetargetOptions options;
  options.shape_frames = shape_frames;
  auto shape_fit = engine::fitRetargetShapeAndScales(model, {&*r->targets}, options);
  if (!shape_fit.ok()) return fail(shape_fit.error().message());
  r->shape.emplace(std::move(*shape_fit));
  const auto shape_done = std::chrono::steady_clock::now();
  auto fitted = engine::retargetFrames(model, *r->targets, r->shape->betas, options);
  if (!fitted.ok()) return fail(fitted.error().message());
  r->frames.emplace(std::move(*fitted));
  const auto end = std::chrono::steady_clock::now();
  r->shape_seconds = std::chrono::duration<double>(shape_done - start).count();
  r->frame_seconds = std::chrono::duration<double>(end - shape_done).count();
  return 0;
}

// The file --help describes: betas, trans [F, 3], poses [F, 3J] axis-angle, joints [F, J, 3],
// markers [F, M, 3], joint_errors [F, C] (metres), fps and the marker names.
int fittedFile(const engine::BodyModel& model, const engine::MarkerLayout& layout,
               const engine::Clip& clip, const Retargeted& r, engine::NpzFile* npz) {
  const int F = clip.numFrames(), C = static_cast<int>(r.targets->pairs.size());
  const int J = model.numJoints(), M = layout.size();
  std::vector<double> trans, axis, joints, markers;
  for (const auto& p : r.frames->poses) {
    trans.insert(trans.end(), p.translation.data(), p.translation.data() + 3);
    axis.insert(axis.end(), p.axis_angles.begin(), p.axis_angles.end());
    auto out = model.evaluateSubset(p, layout.vertex_ids);
    if (!out.ok()) return fail(out.error().message());
    for (const auto& v : out->joints) joints.insert(joints.end(), {v.x(), v.y(), v.z()});
    for (const auto& v : out->vertices) markers.insert(markers.end(), {v.x(), v.y(), v.z()});
  }
  const std::vector<double>& betas = r.frames->betas;
  npz->set("betas", engine::makeNpyArray(betas, {static_cast<std::int64_t>(betas.size())}));
  npz->set("trans", engine::makeNpyArray(trans, {F, 3}));
  npz->set("poses", engine::makeNpyArray(axis, {F, 3 * J}));
  npz->set("joints", engine::makeNpyArray(joints, {F, J, 3}));
  npz->set("markers", engine::makeNpyArray(markers, {F, M, 3}));
  npz->set("joint_errors", engine::makeNpyArray(r.frames->joint_errors, {F, C}));
  npz->set("fps", engine::makeNpyArray(std::vector<double>{clip.fps}, {}));
  npz->set("marker_names", engine::makeNpyStrings(layout.names));
  return 0;
}

// The clip, the bone scales, the joint residuals (mm), the fitted body's stature (m), the
// timings and the spine and neck bends (degrees).
void printFitSummary(const CommandLine& cl, const engine::BodyModel& model,
                     const engine::Clip& clip, const Retargeted& r) {
  const int F = clip.numFrames(), C = static_cast<int>(r.targets->pairs.size());
  std::vector<double> sorted = r.frames->joint_errors;
  std::sort(sorted.begin(), sorted.end());
  double sum = 0;
  for (double e : sorted) sum += e;
  engine::BodyPose rest = model.restPose();
  rest.betas = r.frames->betas;
  auto body = model.evaluate(rest);
  double lo = 1e9, hi = -1e9;  // the rest body's lowest and highest vertex, Y up, metres
  for (const auto& v : body->vertices) lo = std::min(lo, v.y()), hi = std::max(hi, v.y());
  std::printf("%s: %d frames at %.6g fps, %s, %d joint correspondences\n",
              cl.positional()[0].c_str(), F, clip.fps, r.targets->family.c_str(), C);
  std::printf("  source bones scaled to the body's proportions:");
  for (int g = 0; g < engine::kRetargetBoneGroups; ++g)
    std::printf(" %s %.3f%s", engine::retargetBoneGroupName(g), r.shape->scales[g],
                g + 1 < engine::kRetargetBoneGroups ? "," : "\n");
  std::printf(
      "  joint residuals: mean %.1f mm, median %.1f mm, 95th percentile %.1f mm, max %.1f mm\n",
      1e3 * sum / sorted.size(), 1e3 * sorted[sorted.size() / 2],
      1e3 * sorted[(sorted.size() - 1) * 95 / 100], 1e3 * sorted.back());
  std::printf(
      "  stature of the fitted body %.3f m; shape fit %.2f s, poses %.2f ms per frame"
      " (%d re-solved from a torso alignment)\n",
      hi - lo, r.shape_seconds, 1e3 * r.frame_seconds / F, r.frames->refits);
  std::printf(
      "  spine and neck bend from rest (degrees, median / 95th percentile / max, share > 35 while "
      "the source bends less):");
  for (const auto& b : engine::spineBendStats(r.frames->poses, r.targets->source_spine_bend))
    std::printf(" %s %.0f / %.0f / %.0f, %.0f %%;", b.joint.c_str(), b.p50, b.p95, b.max,
                100 * b.share_over);
  std::printf("\n");
}

}  // namespace

int runFitCommand(const std::vector<std::string>& args) {
  CommandLine cl = fitCommandLine();
  if (auto st = cl.parse(args); !st.ok()) return fail(st.error().message(), 2);
  if (cl.helpRequested()) return std::printf("%s", cl.helpText().c_str()), 0;
  if (cl.positional().size() != 1 || !cl.has("out"))
    return fail("expected CLIP and --out FITTED.npz (see --help)", 2);
  if (auto why = refuseExistingOutput(cl.get("out"), cl.has("force")); !why.empty())
    return fail(why, 2);
  auto options = readFitOptions(cl);
  if (!options.ok()) return fail(options.error().message(), 2);
  std::optional<engine::BodyModel> model;
  engine::MarkerLayout layout;
  if (int rc = loadBody(cl, &model, &layout)) return rc;

  engine::Clip clip;
  if (int rc = loadFitClip(cl, options->fps, options->units, &clip)) return rc;
  Retargeted r;
  if (int rc = retargetClip(cl, *model, clip, options->shape_frames, &r)) return rc;
  engine::NpzFile npz;
  if (int rc = fittedFile(*model, layout, clip, r, &npz)) return rc;
  if (auto st = npz.write(cl.get("out"), true); !st.ok()) return fail(st.error().message());
  printFitSummary(cl, *model, clip, r);
  std::printf("wrote %s\n", cl.get("out").c_str());
  return 0;
}

}  // namespace mojo::app
