// Studio state -> Scene (the draw list): the observed body, the K predicted futures in the chosen
// layout, the recorded future as a ghost, markers (optionally coloured by their error), skeletons,
// ghosts, trails, the floor with contact shadows. Pure function of its inputs, so the window,
// headless renders and golden-image tests draw exactly the same thing.
#pragma once

#include <memory>

#include "app/render/scene.h"
#include "app/studio/clip_document.h"
#include "app/studio/history_edit.h"
#include "app/studio/studio_model.h"
#include "app/studio/studio_settings.h"

namespace mojo::app {

struct SceneInputs {
  const StudioSettings* settings = nullptr;
  const engine::BodyModel* body = nullptr;
  const ClipDocument* document = nullptr;  // may be null (empty scene with the floor)
  int window = 0;
  std::shared_ptr<const model::PredictionResult> prediction;  // may be null or partial
  int truth_mesh = -1;       // renderer handle of the mesh with the window's (retargeted) shape
  int prediction_mesh = -1;  // ... with the prediction's estimated shape
  double frame = 0;          // display frame of the window, 0 .. T - 1 (fractions interpolate)
  int width = 1280, height = 720;
  const HistoryEdits* edits = nullptr;  // applied to the observed body
  const std::vector<float>* history_markers =
      nullptr;         // edited history [P * M * 3]; null: the clip's
  int bands_used = 0;  // L of the prediction (the model's when the settings say -1), for text
  // With more than one sample shown, draw the samples with the mesh's coarse display version
  // (the interactive viewport; renders and exports keep the full meshes).
  bool coarse_samples = false;
};

struct SceneSummary {
  int shown_samples = 0;
  Vec3 lo = {0, 0, 0}, hi = {0, 0, 0};  // bounding box of everything drawn (metres)
};

Scene buildScene(const SceneInputs& in, SceneSummary* summary = nullptr);

// A camera that frames the window (history, ground truth and the samples at every frame) from
// the side of the motion's main direction.
// frames: the display frames to keep in view (empty: the shown frame and the last observed one).
Camera autoFrameCamera(const SceneInputs& in, const std::vector<double>& frames = {});

// Colours: sample k of K (0-based) and a marker error in metres (0: blue .. >= 0.5 m: red).
Rgba sampleColor(int k);
Rgba errorColor(double metres);

// Canonical frame (Z up) -> body model frame (Y up).
inline Vec3 canonicalToModel(const float* p) { return {p[0], p[2], -p[1]}; }

}  // namespace mojo::app
