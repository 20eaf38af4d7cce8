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
  o.fit_unprojected = true;  // bodies to show even without projection
  o.seed = static_cast<unsigned long>(s.seed);
  o.threads = s.threads;
  return o;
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

engine::Expected<RenderReport> runRenderJob(const RenderJob& job,
                                            const std::function<void(const std::string&)>& log) {
  MOJO_RETURN_IF_ERROR(job.validate());
  auto say = [&](const std::string& m) {
    if (log) log(m);
  };
  RenderReport report;
  const StudioSettings& s = job.settings;
  // Never replace the user's files without force: checked before anything is loaded.
  {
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
  }
  auto t0 = clock_type::now();
  MOJO_ASSIGN_OR_RETURN(auto model, StudioModel::load({s.model, s.body, s.prior}));
  engine::PrepareOptions po;
  po.amass_model = s.amass_model;
  po.units = s.units;
  po.source_fps = s.source_fps;
  MOJO_ASSIGN_OR_RETURN(auto doc, ClipDocument::load(s.clip, *model, po));
  report.seconds_load = since(t0);
  say(doc->summary);
  if (!doc->from_dataset && s.start_frame >= 0 &&
      (s.start_frame < doc->predictionStart(0) ||
       s.start_frame > doc->predictionStart(doc->numWindows() - 1)))
    return engine::Error("--start-frame " + std::to_string(s.start_frame) + ": " + s.clip +
                         " allows predictions from frame " +
                         std::to_string(doc->predictionStart(0)) + " to " +
                         std::to_string(doc->predictionStart(doc->numWindows() - 1)));
  const int window = doc->from_dataset ? s.window : doc->windowForStart(s.start_frame);
  if (window < 0 || window >= doc->numWindows())
    return engine::Error("window " + std::to_string(window) + ": the dataset has windows 0 to " +
                         std::to_string(doc->numWindows() - 1));
  const auto opts = predictOptionsFor(s, *model);
  MOJO_RETURN_IF_ERROR(opts.validate(model->info()));
  auto t1 = clock_type::now();
  MOJO_ASSIGN_OR_RETURN(auto prediction, model->predictor->predict(doc->history(window), opts));
  report.seconds_predict = since(t1);
  char line[256];
  std::snprintf(line, sizeof line,
                "window %d (prediction from frame %d): %d futures, L %d, seed %d, projection %s, "
                "in %.2f s",
                window, doc->from_dataset ? doc->pastFrames() : doc->predictionStart(window),
                prediction->samples,
                !opts.dlow       ? 0
                : opts.bands < 0 ? model->info().dlow_bands
                                 : opts.bands,
                s.seed, s.projection ? "on" : "off", report.seconds_predict);
  report.summary = doc->summary + "\n" + line;
  say(line);

  auto t2 = clock_type::now();
  MOJO_ASSIGN_OR_RETURN(auto ctx, HeadlessContext::create());
  MOJO_ASSIGN_OR_RETURN(auto renderer, Renderer::create(ctx->gl()));
  report.gl_version = renderer->glVersion();
  RenderState state{&s, model.get(), doc.get(), window, prediction};
  const int T = doc->windowFrames(), P = doc->pastFrames();
  switch (job.output) {
    case RenderOutput::kImage: {
      Camera used;
      MOJO_ASSIGN_OR_RETURN(
          auto img, renderStateImage(renderer.get(), state, s.frame, s.width, s.height, &used));
      say("camera " + used.toJson());
      MOJO_RETURN_IF_ERROR(writeImage(job.out, img));
      report.files.push_back(job.out);
      break;
    }
    case RenderOutput::kFilmstrip: {
      // Rows: the shown samples (solo respected); columns: poses from the last observed frame
      // to the end of the prediction.
      std::vector<int> rows;
      for (int k = 0; k < prediction->samples; ++k)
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
      std::vector<double> columns;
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
          MOJO_ASSIGN_OR_RETURN(auto img, renderStateImage(renderer.get(), row_state, f, W, H));
          for (int y = 0; y < H; ++y) {
            std::copy(img.pixels.begin() + static_cast<std::size_t>(y) * W * 4,
                      img.pixels.begin() + static_cast<std::size_t>(y + 1) * W * 4,
                      strip.pixels.begin() +
                          ((static_cast<std::size_t>(r) * H + y) * strip.width + c * W) * 4);
          }
        }
      }
      MOJO_RETURN_IF_ERROR(writeImage(job.out, strip));
      report.files.push_back(job.out);
      break;
    }
    case RenderOutput::kSequence:
    case RenderOutput::kVideo: {
      namespace fs = std::filesystem;
      std::string folder = job.out;
      std::error_code ec;
      if (job.output == RenderOutput::kVideo) {
        // The frames go to a fresh folder of our own beside the video (never an existing one).
        std::string pattern = job.out + ".frames-XXXXXX";
        if (!::mkdtemp(pattern.data()))
          return engine::Error(job.out + ": cannot create a folder for the video's frames");
        folder = pattern;
      } else {
        fs::create_directories(folder, ec);
        if (ec) return engine::Error(folder + ": cannot create the folder");
      }
      const double step = 15.0 / job.sequence_fps / std::max(0.05f, s.speed);
      // One camera for the whole sequence (framed on every frame), so the view does not jump.
      StudioSettings seq = s;
      if (s.auto_frame) {
        SceneInputs probe;
        probe.settings = &seq;
        probe.body = &model->body;
        probe.document = doc.get();
        probe.window = window;
        probe.prediction = prediction;
        probe.truth_mesh = 0, probe.prediction_mesh = 1;
        probe.width = s.width, probe.height = s.height;
        seq.camera = autoFrameCamera(probe, {0.0, P - 1.0, (P + T) / 2.0, T - 1.0});
        seq.auto_frame = false;
      }
      RenderState seq_state = state;
      seq_state.settings = &seq;
      // A turntable holds the shown frame and turns the camera once about its target.
      const bool turntable = job.turntable_seconds > 0;
      const int turn_frames =
          static_cast<int>(std::lround(job.turntable_seconds * job.sequence_fps));
      const float yaw0 = seq.camera.yaw_degrees;
      int n = 0;
      for (double f = 0; turntable ? n < turn_frames : f <= T - 1 + 1e-9; f += step, ++n) {
        if (turntable) {
          f = s.frame;
          seq.camera.yaw_degrees = yaw0 + 360.0f * float(n) / float(turn_frames);
        }
        MOJO_ASSIGN_OR_RETURN(auto img,
                              renderStateImage(renderer.get(), seq_state, f, s.width, s.height));
        char name[64];
        std::snprintf(name, sizeof name, "/frame_%04d.png", n);
        MOJO_RETURN_IF_ERROR(writeImage(folder + name, img));
        if (job.output == RenderOutput::kSequence) report.files.push_back(folder + name);
      }
      if (job.output == RenderOutput::kVideo) {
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
        // ffmpeg writes a temporary file beside the video (the suffix names the format), moved
        // into place only when complete; arguments go to ffmpeg as they are, through no shell.
        const std::string tmp = folder + ".mp4";
        std::string log;
        auto rc =
            engine::runProgram({"ffmpeg", "-nostdin", "-y", "-loglevel", "error", "-framerate",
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
        report.files.push_back(job.out);
      }
      break;
    }
  }
  report.seconds_render = since(t2);
  return report;
}

}  // namespace mojo::app
