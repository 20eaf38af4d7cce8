// A Studio state rendered without a display (`mojo render`, `mojo-studio --headless`, golden
// images): load the model and the clip, predict, build the scene, draw it with OSMesa and write
// a PNG, a filmstrip (rows = samples, columns = N poses), an image sequence or a video (ffmpeg).
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/render/renderer.h"
#include "app/studio/clip_document.h"
#include "app/studio/history_edit.h"
#include "app/studio/studio_model.h"
#include "app/studio/studio_settings.h"

namespace mojo::app {

enum class RenderOutput { kImage, kFilmstrip, kSequence, kVideo };

struct RenderJob {
  StudioSettings settings;
  RenderOutput output = RenderOutput::kImage;
  std::string out;          // .png (image, filmstrip), a folder (sequence), .mp4 (video)
  int filmstrip_poses = 6;  // columns of a filmstrip, spread over the prediction
  int tile_width = 240, tile_height = 320;  // filmstrip tile size, pixels
  double sequence_fps = 30;                 // display frames per second of sequences and videos
  double turntable_seconds = 0;  // > 0: sequences and videos orbit the camera once at --frame
  // Replace an existing image or video, or frames in the sequence folder (mojo render --force);
  // without it the job refuses before predicting.
  bool force = false;
  engine::Status validate() const;
};

struct RenderReport {
  std::vector<std::string> files;  // what was written
  std::string gl_version;
  double seconds_load = 0, seconds_predict = 0, seconds_render = 0;
  std::string summary;  // clip, window and prediction
};

// The prediction options a Studio state asks for.
model::PredictOptions predictOptionsFor(const StudioSettings& s, const StudioModel& m);
// The bodies a prediction of window `window` continues from when the settings ask for them
// (observed_bodies, a clip or take rather than a dataset); `edits` applied to each.
std::optional<model::ObservedBodies> observedBodiesFor(const StudioSettings& s,
                                                       const ClipDocument& doc, int window,
                                                       const HistoryEdits* edits = nullptr);

// Runs the job; `log` receives progress lines.
engine::Expected<RenderReport> runRenderJob(
    const RenderJob& job, const std::function<void(const std::string&)>& log = {});

// Shared by the job and the Studio: one state drawn into an image with a given renderer.
struct RenderState {
  const StudioSettings* settings = nullptr;
  const StudioModel* model = nullptr;
  const ClipDocument* document = nullptr;
  int window = 0;
  std::shared_ptr<const model::PredictionResult> prediction;
  bool frame_shown_only = false;  // auto-framing keeps only the drawn frame in view
};
engine::Expected<RgbaImage> renderStateImage(Renderer* renderer, const RenderState& state,
                                             double frame, int width, int height,
                                             Camera* camera_used = nullptr);

}  // namespace mojo::app
