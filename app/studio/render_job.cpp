#include "app/studio/render_job.h"

#include <stdlib.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "app/render/headless_context.h"
#include "app/render/image_file.h"
#include "app/studio/scene_builder.h"
#include "engine/body/skinned_mesh.h"
#include "engine/util/process.h"

namespace mojo::app {
namespace {

using clock_type = std::chrono::steady_clock;
double since(clock_type::time_point t) {
  return std::chrono::duration<double>(clock_type::now() - t).count();
}

}  // namespace

engine::Status RenderJob::validate() const {
  MOJO_RETURN_IF_ERROR(settings.validate());
  if (settings.clip.empty()) return engine::Error("no clip (--clip FILE)");
  if (out.empty()) return engine::Error("no output (--out FILE)");
  if (filmstrip_poses < 1 || filmstrip_poses > 24) return engine::Error("--poses expected 1 to 24");
  if (tile_width < 32 || tile_height < 32 || tile_width > 2048 || tile_height > 2048)
    return engine::Error("tile size expected 32 to 2048 pixels");
  if (!(sequence_fps >= 1 && sequence_fps <= 120)) return engine::Error("--fps expected 1 to 120");
  if (!(turntable_seconds >= 0 && turntable_seconds <= 120))
    return engine::Error("--turntable expected 0 to 120 seconds");
  if (turntable_seconds > 0 && output != RenderOutput::kSequence && output != RenderOutput::kVideo)
    return engine::Error("--turntable needs --sequence or --video");
  return engine::Status();
}

model::PredictOptions predictOptionsFor(const StudioSettings& s, const StudioModel& m) {
  model::PredictOptions o = m.predictOptions();
  o.samples = s.samples;
  o.bands = s.bands;
  o.dlow = s.dlow;
  o.projection = s.projection;
  o.contacts = s.contacts;
  o.normalize_size = s.normalize_size;
  o.fit_unprojected = true;  // bodies to show even without projection
  o.seed = static_cast<unsigned long>(s.seed);
  o.threads = s.threads;
  return o;
}

std::optional<model::ObservedBodies> observedBodiesFor(const StudioSettings& s,
                                                       const ClipDocument& doc, int window,
                                                       const HistoryEdits* edits) {
  if (!s.observed_bodies || doc.from_dataset) return std::nullopt;
  if (!edits || edits->empty()) return doc.observedBodies(window);
  return doc.observedBodies(window,
                            [edits](const engine::BodyPose& p) { return applyEdits(*edits, p); });
}

engine::Expected<RgbaImage> renderStateImage(Renderer* renderer, const RenderState& st,
                                             double frame, int width, int height,
                                             Camera* camera_used) {
  renderer->removeBodyMeshes();
  SceneInputs in;
  in.settings = st.settings;
  in.body = &st.model->body;
  in.document = st.document;
  in.window = st.window;
  in.prediction = st.prediction;
  in.frame = frame;
  in.width = width, in.height = height;
  const int model_bands = st.model->info().dlow_bands;
  in.bands_used = !st.settings->dlow       ? 0
                  : st.settings->bands < 0 ? model_bands
                                           : st.settings->bands;
  if (st.document) {
    MOJO_ASSIGN_OR_RETURN(in.truth_mesh,
                          renderer->addBodyMesh(engine::makeSkinnedMesh(
                              st.model->body, st.document->bodyAt(st.window, 0).betas)));
  }
  if (st.prediction && st.prediction->hasBodies()) {
    MOJO_ASSIGN_OR_RETURN(in.prediction_mesh, renderer->addBodyMesh(engine::makeSkinnedMesh(
                                                  st.model->body, st.prediction->betas)));
  }
  StudioSettings s = *st.settings;
  if (s.auto_frame)
    s.camera = st.frame_shown_only ? autoFrameCamera(in, {frame}) : autoFrameCamera(in);
  if (camera_used) *camera_used = s.camera;
  in.settings = &s;
  const Scene scene = buildScene(in);
  return renderer->renderToImage(scene, width, height);
}

namespace {

// Never replace the user's files without force: checked before anything is loaded.
engine::Status checkOutputIsFree(const RenderJob& job) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (job.output == RenderOutput::kSequence) {
    if (fs::exists(job.out, ec) && !fs::is_directory(job.out, ec))
      return engine::Error(job.out + " is a file (a folder is expected for --sequence)");
    if (!job.force && fs::is_directory(job.out, ec))
      for (const auto& e : fs::directory_iterator(job.out, ec)) {
        const std::string name = e.path().filename().string();
        if (name.rfind("frame_", 0) == 0 && e.path().extension() == ".png")
          return engine::Error(job.out + " holds frames already (" + name +
                               "); use --force to replace them, or another folder");
      }
  } else {
    if (fs::is_directory(job.out, ec))
      return engine::Error(job.out + " is a folder (a file name is expected)");
    if (!job.force && fs::exists(job.out, ec))
      return engine::Error(job.out + " exists (use --force to replace it)");
  }
  return engine::Status();
}

// The window the settings ask for: --window of a dataset, or the window whose prediction starts
// at --start-frame (15 fps clip frames; -1: the middle one) of a clip.
engine::Expected<int> chooseWindow(const StudioSettings& s, const ClipDocument& doc) {
  if (!doc.from_dataset && s.start_frame >= 0 &&
      (s.start_frame < doc.predictionStart(0) ||
       s.start_frame > doc.predictionStart(doc.numWindows() - 1)))
    return engine::Error("--start-frame " + std::to_string(s.start_frame) + ": " + s.clip +
                         " allows predictions from frame " +
                         std::to_string(doc.predictionStart(0)) + " to " +
                         std::to_string(doc.predictionStart(doc.numWindows() - 1)) + " (end)");
  const int window = doc.from_dataset ? s.window : doc.windowForStart(s.start_frame);
  if (!doc.from_dataset && s.start_frame >= 0 && window >= 0 &&
      doc.predictionStart(window) != s.start_frame)
    return engine::Error("--start-frame " + std::to_string(s.start_frame) + ": the history of " +
                         s.clip +
                         " before that frame holds a capture glitch; the nearest start is " +
                         std::to_string(doc.predictionStart(window)));
  if (window < 0 || window >= doc.numWindows())
    return engine::Error("window " + std::to_string(window) + ": the dataset has windows 0 to " +
                         std::to_string(doc.numWindows() - 1));
  return window;
}

// What was loaded and predicted, kept alive for the drawing.
struct LoadedState {
  std::shared_ptr<const StudioModel> model;
  std::shared_ptr<const ClipDocument> document;
  int window = 0;
  std::shared_ptr<const model::PredictionResult> prediction;
};

// Loads the model and the clip, chooses the window and predicts; fills the report's load and
// predict times and its summary.
engine::Expected<LoadedState> loadAndPredict(const StudioSettings& s, RenderReport* report,
                                             const std::function<void(const std::string&)>& say) {
  LoadedState st;
  auto t0 = clock_type::now();
  MOJO_ASSIGN_OR_RETURN(st.model, StudioModel::load({s.model, s.body, s.prior}));
  engine::PrepareOptions po;
  po.amass_model = s.amass_model;
  po.units = s.units;
  po.source_fps = s.source_fps;
  MOJO_ASSIGN_OR_RETURN(st.document, ClipDocument::load(s.clip, *st.model, po));
  report->seconds_load = since(t0);
  const ClipDocument& doc = *st.document;
  say(doc.summary);
  MOJO_ASSIGN_OR_RETURN(st.window, chooseWindow(s, doc));
  const auto opts = predictOptionsFor(s, *st.model);
  MOJO_RETURN_IF_ERROR(opts.validate(st.model->info()));
  auto t1 = clock_type::now();
  const auto observed = observedBodiesFor(s, doc, st.window);
  MOJO_ASSIGN_OR_RETURN(st.prediction,
                        st.model->predictor->predict(doc.history(st.window), opts, {}, nullptr, {},
                                                     observed ? &*observed : nullptr));
  report->seconds_predict = since(t1);
  char line[256];
  std::snprintf(line, sizeof line,
                "window %d (prediction from frame %d): %d futures, L %d, seed %d, projection %s, "
                "in %.2f s",
                st.window, doc.from_dataset ? doc.pastFrames() : doc.predictionStart(st.window),
                st.prediction->samples,
                !opts.dlow       ? 0
                : opts.bands < 0 ? st.model->info().dlow_bands
                                 : opts.bands,
                s.seed, s.projection ? "on" : "off", report->seconds_predict);
  report->summary = doc.summary + "\n" + line;
  say(line);
  return st;
}

// One image of the state at --frame; logs the camera used.
engine::Status renderImage(const RenderJob& job, Renderer* renderer, const RenderState& state,
                           RenderReport* report,
                           const std::function<void(const std::string&)>& say) {
  const StudioSettings& s = *state.settings;
  Camera used;
  MOJO_ASSIGN_OR_RETURN(auto img,
                        renderStateImage(renderer, state, s.frame, s.width, s.height, &used));
  say("camera " + used.toJson());
  MOJO_RETURN_IF_ERROR(writeImage(job.out, img));
  report->files.push_back(job.out);
  return engine::Status();
}

// Rows: the shown samples (solo respected); columns: poses from the last observed frame to the
// end of the prediction. Each tile is tile_width x tile_height pixels.
engine::Status renderFilmstrip(const RenderJob& job, Renderer* renderer, const RenderState& state,
                               RenderReport* report) {
  const StudioSettings& s = *state.settings;
  const int T = state.document->windowFrames(), P = state.document->pastFrames();
  std::vector<int> rows;
  for (int k = 0; k < state.prediction->samples; ++k)
    if (s.solo == 0 || s.solo == k + 1) rows.push_back(k);
  const int C = job.filmstrip_poses, W = job.tile_width, H = job.tile_height;
  RgbaImage strip;
  strip.width = C * W, strip.height = static_cast<int>(rows.size()) * H;
  strip.pixels.assign(static_cast<std::size_t>(strip.width) * strip.height * 4, 255);
  StudioSettings tile = s;
  tile.layout = SampleLayout::kOverlay;
  tile.show_text = false;
  tile.show_history = false;
  tile.show_ground_truth = false;
  std::vector<double> columns;  // window frames, fractional
  for (int c = 0; c < C; ++c)
    columns.push_back(C == 1 ? T - 1 : (P - 1) + c * double(T - P) / (C - 1));
  for (std::size_t r = 0; r < rows.size(); ++r) {
    tile.solo = rows[r] + 1;
    // Each tile is framed on its body (poses are what a filmstrip compares).
    RenderState row_state = state;
    row_state.settings = &tile;
    row_state.frame_shown_only = true;
    for (int c = 0; c < C; ++c) {
      const double f = columns[c];
      MOJO_ASSIGN_OR_RETURN(auto img, renderStateImage(renderer, row_state, f, W, H));
      for (int y = 0; y < H; ++y) {  // RGBA rows of the tile into row r, column c of the strip
        std::copy(img.pixels.begin() + static_cast<std::size_t>(y) * W * 4,
                  img.pixels.begin() + static_cast<std::size_t>(y + 1) * W * 4,
                  strip.pixels.begin() +
                      ((static_cast<std::size_t>(r) * H + y) * strip.width + c * W) * 4);
      }
    }
  }
  MOJO_RETURN_IF_ERROR(writeImage(job.out, strip));
  report->files.push_back(job.out);
  return engine::Status();
}

// The folder the frames go to: --out for a sequence (created), and for a video a fresh folder of
// our own beside it (never an existing one).
engine::Expected<std::string> makeFramesFolder(const RenderJob& job) {
  if (job.output == RenderOutput::kVideo) {
    std::string pattern = job.out + ".frames-XXXXXX";
    if (!::mkdtemp(pattern.data()))
      return engine::Error(job.out + ": cannot create a folder for the video's frames");
    return pattern;
  }
  std::error_code ec;
  std::filesystem::create_directories(job.out, ec);
  if (ec) return engine::Error(job.out + ": cannot create the folder");
  return job.out;
}

// One camera for the whole sequence (framed on every frame), so the view does not jump.
StudioSettings sequenceSettings(const RenderState& state) {
  const StudioSettings& s = *state.settings;
  StudioSettings seq = s;
  if (!s.auto_frame) return seq;
  const int T = state.document->windowFrames(), P = state.document->pastFrames();
  SceneInputs probe;
  probe.settings = &seq;
  probe.body = &state.model->body;
  probe.document = state.document;
  probe.window = state.window;
  probe.prediction = state.prediction;
  probe.truth_mesh = 0, probe.prediction_mesh = 1;
  probe.width = s.width, probe.height = s.height;
  seq.camera = autoFrameCamera(probe, {0.0, P - 1.0, (P + T) / 2.0, T - 1.0});
  seq.auto_frame = false;
  return seq;
}

// Writes folder/frame_NNNN.png at --fps display frames per second (window frames are 15 fps,
// scaled by the playback speed), or a turntable: the shown frame with the camera turned once
// about its target. Returns the number of frames written.
engine::Expected<int> writeFrames(const RenderJob& job, Renderer* renderer,
                                  const RenderState& state, const std::string& folder,
                                  RenderReport* report) {
  const StudioSettings& s = *state.settings;
  const int T = state.document->windowFrames();
  const double step = 15.0 / job.sequence_fps / std::max(0.05f, s.speed);  // window frames
  StudioSettings seq = sequenceSettings(state);
  RenderState seq_state = state;
  seq_state.settings = &seq;
  const bool turntable = job.turntable_seconds > 0;
  const int turn_frames = static_cast<int>(std::lround(job.turntable_seconds * job.sequence_fps));
  const float yaw0 = seq.camera.yaw_degrees;
  int n = 0;
  for (double f = 0; turntable ? n < turn_frames : f <= T - 1 + 1e-9; f += step, ++n) {
    if (turntable) {
      f = s.frame;
      seq.camera.yaw_degrees = yaw0 + 360.0f * float(n) / float(turn_frames);
    }
    MOJO_ASSIGN_OR_RETURN(auto img, renderStateImage(renderer, seq_state, f, s.width, s.height));
    char name[64];
    std::snprintf(name, sizeof name, "/frame_%04d.png", n);
    MOJO_RETURN_IF_ERROR(writeImage(folder + name, img));
    if (job.output == RenderOutput::kSequence) report->files.push_back(folder + name);
  }
  return n;
}

// Encodes the n frames of `folder` into --out with ffmpeg and removes the folder. Without ffmpeg
// the frames stay (under OUT.frames when that name is free) and the error says where.
engine::Status encodeVideo(const RenderJob& job, std::string folder, int n, RenderReport* report) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (engine::findProgram("ffmpeg").empty()) {
    // Keep the frames under the plain name when it is free.
    const std::string keep = job.out + ".frames";
    if (!fs::exists(keep, ec)) {
      fs::rename(folder, keep, ec);
      if (!ec) folder = keep;
    }
    return engine::Error("video: ffmpeg is not installed (apt-get install ffmpeg); the " +
                         std::to_string(n) + " frames are in " + folder);
  }
  // ffmpeg writes a temporary file beside the video (the suffix names the format), moved into
  // place only when complete; arguments go to ffmpeg as they are, through no shell.
  const std::string tmp = folder + ".mp4";
  std::string log;
  auto rc = engine::runProgram({"ffmpeg", "-nostdin", "-y", "-loglevel", "error", "-framerate",
                                std::to_string(job.sequence_fps), "-i", folder + "/frame_%04d.png",
                                "-pix_fmt", "yuv420p", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", tmp},
                               &log);
  if (!rc.ok() || *rc != 0) {
    fs::remove(tmp, ec);
    fs::remove_all(folder, ec);
    return engine::Error(
        "video: ffmpeg failed" +
        (rc.ok() ? " (exit " + std::to_string(*rc) + ")" : ": " + rc.error().message()) +
        (log.empty() ? "" : ": " + log));
  }
  fs::rename(tmp, job.out, ec);
  if (ec) {
    fs::remove(tmp, ec);
    fs::remove_all(folder, ec);
    return engine::Error(job.out + ": cannot move the video into place");
  }
  fs::remove_all(folder, ec);
  report->files.push_back(job.out);
  return engine::Status();
}

// A sequence (frames in --out) or a video (frames in a temporary folder, then ffmpeg).
engine::Status renderSequenceOrVideo(const RenderJob& job, Renderer* renderer,
                                     const RenderState& state, RenderReport* report) {
  MOJO_ASSIGN_OR_RETURN(const std::string folder, makeFramesFolder(job));
  MOJO_ASSIGN_OR_RETURN(const int n, writeFrames(job, renderer, state, folder, report));
  if (job.output == RenderOutput::kVideo) return encodeVideo(job, folder, n, report);
  return engine::Status();
}

}  // namespace

engine::Expected<RenderReport> runRenderJob(const RenderJob& job,
                                            const std::function<void(const std::string&)>& log) {
  MOJO_RETURN_IF_ERROR(job.validate());
  auto say = [&](const std::string& m) {
    if (log) log(m);
  };
  RenderReport report;
  const StudioSettings& s = job.settings;
  MOJO_RETURN_IF_ERROR(checkOutputIsFree(job));
  MOJO_ASSIGN_OR_RETURN(const LoadedState loaded, loadAndPredict(s, &report, say));

  auto t2 = clock_type::now();
  MOJO_ASSIGN_OR_RETURN(auto ctx, HeadlessContext::create());
  MOJO_ASSIGN_OR_RETURN(auto renderer, Renderer::create(ctx->gl()));
  report.gl_version = renderer->glVersion();
  const RenderState state{&s, loaded.model.get(), loaded.document.get(), loaded.window,
                          loaded.prediction};
  switch (job.output) {
    case RenderOutput::kImage:
      MOJO_RETURN_IF_ERROR(renderImage(job, renderer.get(), state, &report, say));
      break;
    case RenderOutput::kFilmstrip:
      MOJO_RETURN_IF_ERROR(renderFilmstrip(job, renderer.get(), state, &report));
      break;
    case RenderOutput::kSequence:
    case RenderOutput::kVideo:
      MOJO_RETURN_IF_ERROR(renderSequenceOrVideo(job, renderer.get(), state, &report));
      break;
  }
  report.seconds_render = since(t2);
  return report;
}

}  // namespace mojo::app
