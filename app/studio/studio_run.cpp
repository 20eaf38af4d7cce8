// The Studio's app loop (StudioApp::run): one frame after another, in a window (events, the UI,
// the scene, pacing) or headless (until the work is done, then the export and the screenshot),
// and what is written at exit (settings, the log, the exit code).
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "app/render/image_file.h"
#include "app/render/imgui_renderer.h"
#include "app/studio/studio_app.h"
#include "app/studio/studio_export.h"

namespace mojo::app {
namespace {

constexpr double kIdleFps = 60;  // the viewport's frame cap (a display's refresh)
constexpr double kBusyFps = 24;  // ... while a prediction runs

double secondsSince(std::chrono::steady_clock::time_point t,
                    std::chrono::steady_clock::time_point now = std::chrono::steady_clock::now()) {
  return std::chrono::duration<double>(now - t).count();
}

}  // namespace

int StudioApp::run() {
  std::string why;
  if (!initGraphics(&why)) {
    std::fprintf(stderr, "mojo-studio: %s\n", why.c_str());
    return 1;
  }
  if (auto st = s_.validate(); !st.ok()) {
    logMessage(LogEntry::kError, "settings: " + st.error().message());
    s_ = StudioSettings();
  }
  model_gen_ = worker_.loadModel({s_.model, s_.body, s_.prior});
  progress_what_ = "loading the model";
  loop_ = RunLoop();
  loop_.start = loop_.last = std::chrono::steady_clock::now();
  while (!quit_) runFrame();
  return finishRun();
}

void StudioApp::runFrame() {
  const auto now = std::chrono::steady_clock::now();
  const double dt = secondsSince(loop_.last, now);
  loop_.last = now;
  loop_.fps_time += dt, ++loop_.fps_frames;
  if (loop_.fps_time >= 0.5)
    fps_measured_ = loop_.fps_frames / loop_.fps_time, loop_.fps_time = 0, loop_.fps_frames = 0;
  // The window's size (screen coordinates, the UI's) and its framebuffer's (pixels).
  int w = s_.width, h = s_.height, fw = w, fh = h;
  if (window_) {
    pollWindowEvents();
    glfwGetWindowSize(window_, &w, &h);
    glfwGetFramebufferSize(window_, &fw, &fh);
    ImGui_ImplGlfw_NewFrame();
  } else {
    ImGuiIO& io = ImGui::GetIO();
    io.DisplaySize = ImVec2(float(w), float(h));
    io.DeltaTime = float(std::max(dt, 1e-4));
  }
  ImGui::GetIO().FontGlobalScale = s_.presentation ? 1.4f * s_.ui_scale : s_.ui_scale;
  ImGui::NewFrame();
  pollWorker();
  pollExport();
  maybeRequestPrediction();
  advancePlayback(dt);
  handleViewportMouse();
  drawUi(w, h);
  ImGui::Render();
  if (window_)
    presentWindowFrame(now, fw, fh);
  else
    headlessStep(now, w, h);
  ++frames_drawn_;
}

// GLFW's events, with the key releases held back one frame (StudioCallbacks::key) handed to
// Dear ImGui a frame late.
void StudioApp::pollWindowEvents() {
  ImGuiIO& keys = ImGui::GetIO();
  for (int k : release_now_)  // held one frame: released now, unless pressed again below
    if (k >= 0 && k < IM_ARRAYSIZE(keys.KeysDown)) keys.KeysDown[k] = false;
  release_now_.clear();
  pressed_in_poll_.clear();
  glfwPollEvents();
  for (int k : held_release_)
    if (k >= 0 && k < IM_ARRAYSIZE(keys.KeysDown)) keys.KeysDown[k] = true;
  release_now_.swap(held_release_);
  held_release_.clear();
  if (glfwWindowShouldClose(window_)) quit_ = true;
}

// The scene and the UI on screen, then the frame pacing; --quit-after ends the loop (with its
// screenshot). fw, fh: the framebuffer's size, pixels.
void StudioApp::presentWindowFrame(std::chrono::steady_clock::time_point now, int fw, int fh) {
  drawFrame(fw, fh);
  imgui_renderer_->render(ImGui::GetDrawData());
  glfwSwapBuffers(window_);
  if (o_.frame_delay_ms > 0)
    std::this_thread::sleep_for(std::chrono::milliseconds(o_.frame_delay_ms));
  // Frame pacing: at most kIdleFps frames a second, and kBusyFps while the worker computes
  // futures, so that on a software rasteriser its fitting threads get the cores between frames
  // (the first partial future comes sooner, the viewport stays fluid).
  std::this_thread::sleep_until(
      now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                std::chrono::duration<double>(1.0 / (worker_.busy() ? kBusyFps : kIdleFps))));
  const double elapsed = secondsSince(loop_.start, now);
  if (o_.quit_after > 0 && elapsed >= o_.quit_after) {
    if (!o_.screenshot.empty()) screenshot(o_.screenshot), loop_.screenshot_done = true;
    quit_ = true;
  }
}

// Headless: run until the prediction is complete (or failed), then export and write the
// screenshot (w x h pixels) and quit; until then, wait 10 ms a frame.
void StudioApp::headlessStep(std::chrono::steady_clock::time_point now, int w, int h) {
  const double elapsed = secondsSince(loop_.start, now);
  // Settled: nothing queued or running and every event handled (a failed load counts).
  const bool settled = !worker_.busy() && progress_what_.empty();
  const bool enough = settled && frames_drawn_ + 1 >= std::max(2, o_.headless_frames);
  if (!enough && elapsed <= o_.headless_timeout) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return;
  }
  if (elapsed > o_.headless_timeout)
    logMessage(LogEntry::kWarning, "headless: timed out waiting for the prediction");
  // --keep-samples: keep the next one once its prediction is complete, and go on.
  if (elapsed <= o_.headless_timeout && headless_keeps_ < o_.keep_samples.size() && !keep_failed_) {
    if (!prediction_ || prediction_->frames_ready < prediction_->frames) {
      if (!model_failed_ && document_) return;  // the prediction comes
      keep_failed_ = true;
    } else if (!keepFuture(o_.keep_samples[headless_keeps_] - 1)) {
      keep_failed_ = true;
    } else {
      ++headless_keeps_;
      return;
    }
  }
  if (!o_.save_take.empty() && headless_keeps_ == o_.keep_samples.size() && !keep_failed_)
    loop_.take_saved = saveTake(o_.save_take);
  if (!o_.export_path.empty()) headlessExport();
  if (!o_.screenshot.empty()) headlessScreenshot(w, h);
  quit_ = true;
}

// --export: the prediction in the format the file name says, the layout and sample as the
// Export dialog would choose them.
void StudioApp::headlessExport() {
  ExportRequest request;
  request.path = o_.export_path;
  request.face_z = o_.export_face_z;
  request.layout = s_.layout == SampleLayout::kOverlay ? engine::GltfLayout::kAnimationPerSample
                                                       : engine::GltfLayout::kSideBySide;
  request.sample = s_.solo > 0 ? s_.solo : 1;
  auto format = exportFormatForPath(request.path);
  if (!format.ok()) return logMessage(LogEntry::kError, format.error().message());
  if (!prediction_ || !model_) return logMessage(LogEntry::kError, "export: nothing was predicted");
  request.format = *format;
  if (document_ && document_->take &&
      (request.format == ExportFormat::kGltf || request.format == ExportFormat::kBvh))
    return startExport(request);  // the take (sets loop_.export_done when written)
  auto r = writeExport(request, *model_, *prediction_, s_);
  if (!r.ok()) return logMessage(LogEntry::kError, r.error().message());
  logMessage(LogEntry::kInfo, "export: " + *r), loop_.export_done = true;
}

// --screenshot: the last frame (with the UI when --screenshot-ui), w x h pixels.
void StudioApp::headlessScreenshot(int w, int h) {
  auto img = renderer_->capture(w, h, 4, [&] {
    drawFrame(w, h);
    if (o_.screenshot_ui) imgui_renderer_->render(ImGui::GetDrawData());
  });
  if (!img.ok()) return logMessage(LogEntry::kError, "screenshot: " + img.error().message());
  if (auto st = writeImage(o_.screenshot, *img); !st.ok())
    return logMessage(LogEntry::kError, st.error().message());
  logMessage(LogEntry::kInfo, "wrote " + o_.screenshot), loop_.screenshot_done = true;
}

// After the loop: a running export finished, the timings logged, the settings and the log
// written; 1 when an asked-for screenshot or export was not written.
int StudioApp::finishRun() {
  if (export_job_.valid()) {  // a video or filmstrip still rendering: finish it
    export_job_.wait();
    pollExport();
  }
  const double run_seconds = secondsSince(loop_.start);
  if (window_ && run_seconds > 0)
    logMessage(LogEntry::kInfo, "drew " + std::to_string(frames_drawn_) + " frames in " +
                                    std::to_string(run_seconds).substr(0, 5) + " s (" +
                                    std::to_string(frames_drawn_ / run_seconds).substr(0, 5) +
                                    " fps on average, last " +
                                    std::to_string(fps_measured_).substr(0, 5) + " fps)");
  if (first_future_seconds_ >= 0)
    logMessage(LogEntry::kInfo, "first future on screen " +
                                    std::to_string(first_future_seconds_).substr(0, 4) +
                                    " s after launch");
  if (!o_.settings_path.empty() && o_.save_settings && !o_.headless) {
    std::error_code ec;
    std::filesystem::create_directories(std::filesystem::path(o_.settings_path).parent_path(), ec);
    if (auto st = saveSettingsFile(o_.settings_path, s_); !st.ok())
      std::fprintf(stderr, "mojo-studio: %s\n", st.error().message().c_str());
  }
  if (!o_.log_path.empty()) writeLogFile(o_.log_path);
  const bool screenshot_failed =
      !o_.screenshot.empty() && !loop_.screenshot_done && (o_.headless || o_.quit_after > 0);
  const bool export_failed = o_.headless && !o_.export_path.empty() && !loop_.export_done;
  const bool take_failed = o_.headless && (headless_keeps_ < o_.keep_samples.size() ||
                                           (!o_.save_take.empty() && !loop_.take_saved));
  if (take_failed)
    std::fprintf(stderr, "mojo-studio: headless: kept %zu of %zu futures%s\n", headless_keeps_,
                 o_.keep_samples.size(),
                 !o_.save_take.empty() && !loop_.take_saved ? "; the take was not saved" : "");
  // Headless runs do what they were asked or exit 1: the model, the clip and the settings file
  // must have loaded (the screenshot still shows what there was), as `mojo render` does.
  const bool load_failed = o_.headless && (model_failed_ || clip_failed_ || o_.settings_failed);
  if (load_failed)
    std::fprintf(stderr, "mojo-studio: headless: %s could not be read (see the log)\n",
                 model_failed_  ? "the model"
                 : clip_failed_ ? "the clip"
                                : "the settings file");
  return screenshot_failed || export_failed || take_failed || load_failed ? 1 : 0;
}

// The log panel's lines, "error: " and "warning: " marked, repeats counted.
void StudioApp::writeLogFile(const std::string& path) const {
  std::ofstream out(path);
  for (const auto& e : log_)
    out << (e.level == LogEntry::kError     ? "error: "
            : e.level == LogEntry::kWarning ? "warning: "
                                            : "")
        << e.text << (e.repeats > 1 ? " (x" + std::to_string(e.repeats) + ")" : "") << "\n";
}

}  // namespace mojo::app
