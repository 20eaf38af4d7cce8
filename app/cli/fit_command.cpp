// `mojo fit CLIP`: retargets a skeleton clip onto a body model (the built-in body by default):
// one shape from a window of frames, then every frame's pose warm-started from the previous one;
// writes the body parameters, joints and markers per frame and prints the joint residuals.
#include <algorithm>
#include <chrono>
#include <cstdio>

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

}  // namespace

int runFitCommand(const std::vector<std::string>& args) {
  CommandLine cl(
      "mojo fit [options] CLIP --out FITTED.npz",
      "Retargets a BVH or ASF/AMC clip onto a body model: the shape from --shape-frames\n"
      "frames spread over the clip, then each frame's pose (warm start from the previous\n"
      "frame). Writes betas, trans (F,3), poses (F,3J) axis-angle, joints (F,J,3), markers\n"
      "(F,M,3) of --markers, joint_errors (F,C) in metres, and fps; prints residual\n"
      "statistics. Glitches are repaired first (T-pose, corrupt leading frames, spikes).",
      {{"out", "FILE", "the result (npz, atomically)", ""},
       forceOption(),
       {"model", "MODEL.npz", "body model", engine::defaultBodyPath()},
       {"markers", "LAYOUT",
        "marker layout for the markers array: a name (the model's\n"
        "assets/markers/<model>_NAME.json) or a file",
        "CMU41"},
       {"fps", "FPS", "resample to this rate first (0 = keep the clip's)", "0"},
       {"shape-frames", "N", "frames used to fit the shape", "30"},
       {"units", "UNIT", "length unit of the clip (see mojo info)", "auto"}});
  if (auto st = cl.parse(args); !st.ok()) return fail(st.error().message(), 2);
  if (cl.helpRequested()) return std::printf("%s", cl.helpText().c_str()), 0;
  if (cl.positional().size() != 1 || !cl.has("out"))
    return fail("expected CLIP and --out FITTED.npz (see --help)", 2);
  if (auto why = refuseExistingOutput(cl.get("out"), cl.has("force")); !why.empty())
    return fail(why, 2);
  auto fps = cl.getDouble("fps");
  auto shape_frames = cl.getInt("shape-frames");
  if (!fps.ok() || *fps < 0) return fail("--fps: expected a rate >= 0", 2);
  if (!shape_frames.ok() || *shape_frames < 1 || *shape_frames > 1000)
    return fail("--shape-frames: expected 1 to 1000", 2);
  auto model = engine::loadBodyModel(cl.get("model"));
  if (!model.ok()) return fail(model.error().message());
  auto layout =
      engine::loadMarkerLayout(engine::markerLayoutPath(cl.get("model"), cl.get("markers")));
  if (!layout.ok()) return fail(layout.error().message());
  if (auto st = layout->validateFor(*model); !st.ok()) return fail(st.error().message());

  engine::ClipLoadOptions load;
  load.read.units = cl.get("units");
  load.repair = true;
  auto loaded = engine::loadClip(cl.positional()[0], load);
  if (!loaded.ok()) return fail(loaded.error().message());
  engine::Clip clip = loaded->clip;
  for (const auto& n : loaded->notes) std::printf("note: %s\n", n.c_str());
  if (*fps > 0) {
    auto resampled = engine::resampleClip(clip, {*fps});
    if (!resampled.ok()) return fail(resampled.error().message());
    clip = *resampled;
  }
  auto targets = engine::retargetTargets(clip, *model);
  if (!targets.ok()) return fail(cl.positional()[0] + ": " + targets.error().message());
  const int F = clip.numFrames(), C = static_cast<int>(targets->pairs.size());
  if (F < 1) return fail("the clip has no frames");
  const auto start = std::chrono::steady_clock::now();
  engine::RetargetOptions options;
  options.shape_frames = static_cast<int>(*shape_frames);
  auto shape_fit = engine::fitRetargetShapeAndScales(*model, {&*targets}, options);
  if (!shape_fit.ok()) return fail(shape_fit.error().message());
  const std::vector<double>* betas = &shape_fit->betas;
  const auto shape_done = std::chrono::steady_clock::now();
  auto fitted = engine::retargetFrames(*model, *targets, *betas, options);
  if (!fitted.ok()) return fail(fitted.error().message());
  const auto end = std::chrono::steady_clock::now();
  const double shape_seconds = std::chrono::duration<double>(shape_done - start).count();
  const double frame_seconds = std::chrono::duration<double>(end - shape_done).count();
  const std::vector<engine::BodyPose>& poses = fitted->poses;
  const std::vector<double>& errors = fitted->joint_errors;
  const std::string& family = targets->family;
  auto shape = &*fitted;

  const int J = model->numJoints(), M = layout->size();
  std::vector<double> trans, axis, joints, markers;
  for (const auto& p : poses) {
    trans.insert(trans.end(), p.translation.data(), p.translation.data() + 3);
    axis.insert(axis.end(), p.axis_angles.begin(), p.axis_angles.end());
    auto out = model->evaluateSubset(p, layout->vertex_ids);
    if (!out.ok()) return fail(out.error().message());
    for (const auto& v : out->joints) joints.insert(joints.end(), {v.x(), v.y(), v.z()});
    for (const auto& v : out->vertices) markers.insert(markers.end(), {v.x(), v.y(), v.z()});
  }
  engine::NpzFile npz;
  npz.set("betas",
          engine::makeNpyArray(shape->betas, {static_cast<std::int64_t>(shape->betas.size())}));
  npz.set("trans", engine::makeNpyArray(trans, {F, 3}));
  npz.set("poses", engine::makeNpyArray(axis, {F, 3 * J}));
  npz.set("joints", engine::makeNpyArray(joints, {F, J, 3}));
  npz.set("markers", engine::makeNpyArray(markers, {F, M, 3}));
  npz.set("joint_errors", engine::makeNpyArray(errors, {F, C}));
  npz.set("fps", engine::makeNpyArray(std::vector<double>{clip.fps}, {}));
  npz.set("marker_names", engine::makeNpyStrings(layout->names));
  if (auto st = npz.write(cl.get("out"), true); !st.ok()) return fail(st.error().message());

  std::vector<double> sorted = errors;
  std::sort(sorted.begin(), sorted.end());
  double sum = 0;
  for (double e : sorted) sum += e;
  engine::BodyPose rest = model->restPose();
  rest.betas = shape->betas;
  auto body = model->evaluate(rest);
  double lo = 1e9, hi = -1e9;
  for (const auto& v : body->vertices) lo = std::min(lo, v.y()), hi = std::max(hi, v.y());
  std::printf("%s: %d frames at %.6g fps, %s, %d joint correspondences\n",
              cl.positional()[0].c_str(), F, clip.fps, family.c_str(), C);
  std::printf("  source bones scaled to the body's proportions:");
  for (int g = 0; g < engine::kRetargetBoneGroups; ++g)
    std::printf(" %s %.3f%s", engine::retargetBoneGroupName(g), shape_fit->scales[g],
                g + 1 < engine::kRetargetBoneGroups ? "," : "\n");
  std::printf(
      "  joint residuals: mean %.1f mm, median %.1f mm, 95th percentile %.1f mm, max %.1f mm\n",
      1e3 * sum / sorted.size(), 1e3 * sorted[sorted.size() / 2],
      1e3 * sorted[(sorted.size() - 1) * 95 / 100], 1e3 * sorted.back());
  std::printf(
      "  stature of the fitted body %.3f m; shape fit %.2f s, poses %.2f ms per frame"
      " (%d re-solved from a torso alignment)\n",
      hi - lo, shape_seconds, 1e3 * frame_seconds / F, fitted->refits);
  std::printf(
      "  spine and neck bend from rest (degrees, median / 95th percentile / max, share > 35 while "
      "the source bends less):");
  for (const auto& b : engine::spineBendStats(poses, targets->source_spine_bend))
    std::printf(" %s %.0f / %.0f / %.0f, %.0f %%;", b.joint.c_str(), b.p50, b.p95, b.max,
                100 * b.share_over);
  std::printf("\n");
  std::printf("wrote %s\n", cl.get("out").c_str());
  return 0;
}

}  // namespace mojo::app
