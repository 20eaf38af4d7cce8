#include "app/studio/studio_app.h"

#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <thread>

#include "app/render/headless_context.h"
#include "app/render/image_file.h"
#include "app/render/imgui_renderer.h"
#include "app/studio/render_job.h"
#include "app/studio/scene_builder.h"
#include "app/studio/studio_export.h"
#include "engine/body/skinned_mesh.h"

namespace mojo::app {
namespace {

constexpr double kSpeeds[] = {0.1, 0.25, 0.5, 1.0, 2.0, 4.0};
constexpr double kIdleFps = 60;  // the viewport's frame cap (a display's refresh)
constexpr double kBusyFps = 24;  // ... while a prediction runs (StudioApp::run's pacing)

StudioApp* appOf(GLFWwindow* w) { return static_cast<StudioApp*>(glfwGetWindowUserPointer(w)); }

void* glfwLoader(const char* name) { return reinterpret_cast<void*>(glfwGetProcAddress(name)); }

}  // namespace

// GLFW callbacks need a plain function; they forward to the app.
struct StudioCallbacks {
  static void key(GLFWwindow* w, int key, int, int action, int mods) {
    StudioApp* app = appOf(w);
    // Dear ImGui 1.86 sees keys as a state per frame: a press and release between two frames
    // (a quick tap at a low frame rate) would never reach it. Such a release is held one frame.
    if (action == GLFW_PRESS) app->pressed_in_poll_.push_back(key);
    if (action == GLFW_RELEASE &&
        std::find(app->pressed_in_poll_.begin(), app->pressed_in_poll_.end(), key) !=
            app->pressed_in_poll_.end())
      app->held_release_.push_back(key);
    if (action == GLFW_PRESS || action == GLFW_REPEAT)
      app->onKey(key, mods & 7, action == GLFW_REPEAT);
  }
  static void drop(GLFWwindow* w, int count, const char** paths) {
    if (count > 0) appOf(w)->openClip(paths[0]);
  }
};

StudioApp::StudioApp(StudioSettings settings, StudioRunOptions options)
    : s_(std::move(settings)), o_(std::move(options)), start_(std::chrono::steady_clock::now()) {
  registerCommands();
}

StudioApp::~StudioApp() {
  imgui_renderer_.reset();
  renderer_.reset();
  if (ImGui::GetCurrentContext()) {
    if (window_) ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
  }
  if (window_) {
    glfwDestroyWindow(window_);
    glfwTerminate();
  }
  headless_.reset();
}

void StudioApp::logMessage(LogEntry::Level level, const std::string& text) {
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (!log_.empty() && log_.back().text == text && log_.back().level == level) {
    ++log_.back().repeats;
    log_.back().time = t;
  } else {
    log_.push_back({level, text, 1, t});
  }
  if (level != LogEntry::kInfo) toast_ = log_.back();
  if (o_.headless || level != LogEntry::kInfo)
    std::fprintf(level == LogEntry::kInfo ? stdout : stderr, "[%s] %s\n",
                 level == LogEntry::kError     ? "error"
                 : level == LogEntry::kWarning ? "warning"
                                               : "info",
                 text.c_str());
}

bool StudioApp::initGraphics(std::string* why) {
  GlFunctions gl;
  if (o_.headless) {
    auto ctx = HeadlessContext::create(s_.width, s_.height);
    if (!ctx.ok()) return *why = ctx.error().message(), false;
    headless_ = std::move(*ctx);
    gl = headless_->gl();
  } else {
    if (!glfwInit()) return *why = "GLFW could not start (no display? use --headless)", false;
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    for (int attempt = 0; attempt < 2; ++attempt) {
      const int samples = s_.msaa >= 0 ? s_.msaa : attempt == 0 ? 4 : 0;
      glfwWindowHint(GLFW_SAMPLES, samples);
      window_ = glfwCreateWindow(s_.width, s_.height, "MOJO Studio", nullptr, nullptr);
      if (!window_) {
        glfwTerminate();
        return *why = "GLFW could not open an OpenGL 3.3 core window (use --headless)", false;
      }
      glfwMakeContextCurrent(window_);
      // Auto: a software renderer gets no multisampling (it would cost most of the frame).
      auto getString =
          reinterpret_cast<const GLubyte*(APIENTRY*)(GLenum)>(glfwGetProcAddress("glGetString"));
      const char* renderer =
          getString ? reinterpret_cast<const char*>(getString(GL_RENDERER)) : nullptr;
      const bool software =
          renderer && (std::strstr(renderer, "llvmpipe") || std::strstr(renderer, "softpipe"));
      if (s_.msaa >= 0 || attempt == 1 || !software) break;
      glfwDestroyWindow(window_);
      window_ = nullptr;
    }
    glfwSwapInterval(1);
    glfwSetWindowUserPointer(window_, this);
    glfwSetKeyCallback(window_, StudioCallbacks::key);  // before ImGui, which chains to it
    glfwSetDropCallback(window_, StudioCallbacks::drop);
    std::string e;
    if (!loadGlFunctions(glfwLoader, &gl, &e)) return *why = e, false;
  }
  auto r = Renderer::create(gl);
  if (!r.ok()) return *why = r.error().message(), false;
  renderer_ = std::move(*r);
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;
  if (!o_.headless && !o_.settings_path.empty()) {
    static std::string ini;
    ini = (std::filesystem::path(o_.settings_path).parent_path() / "imgui.ini").string();
    io.IniFilename = ini.c_str();  // remembers the window layout
  }
  ImGui::StyleColorsDark();
  ImGui::GetStyle().WindowRounding = 4.0f;
  ImGui::GetStyle().FrameRounding = 3.0f;
  // Menus, popups and tooltips opaque (the dark style's are see-through over the bodies).
  ImGui::GetStyle().Colors[ImGuiCol_PopupBg].w = 1.0f;
  ImGui::GetStyle().Colors[ImGuiCol_MenuBarBg].w = 1.0f;
  io.FontGlobalScale = s_.presentation ? 1.4f * s_.ui_scale : s_.ui_scale;
  if (window_) ImGui_ImplGlfw_InitForOpenGL(window_, true);
  auto ir = ImGuiRenderer::create(gl);
  if (!ir.ok()) return *why = ir.error().message(), false;
  imgui_renderer_ = std::move(*ir);
  logMessage(LogEntry::kInfo, "OpenGL " + renderer_->glVersion());
  return true;
}

void StudioApp::onKey(int key, int mods, bool auto_repeat) {
  // Viewport keys are ignored while a text field has focus.
  if (ImGui::GetCurrentContext() && ImGui::GetIO().WantTextInput) return;
  commands_.dispatch(key, mods, auto_repeat);
}

void StudioApp::registerCommands() {
  auto add = [&](const char* id, const char* menu, const char* label, const char* help,
                 std::vector<Shortcut> keys, std::function<void()> run,
                 std::function<bool()> checked = {}, std::function<bool()> enabled = {}) {
    commands_.add({id, menu, label, help, std::move(keys), std::move(run), std::move(checked),
                   std::move(enabled)});
  };
  auto toggle = [&](const char* id, const char* menu, const char* label, const char* help,
                    std::vector<Shortcut> keys, bool* flag) {
    add(
        id, menu, label, help, std::move(keys), [flag] { *flag = !*flag; },
        [flag] { return *flag; });
  };
  const int C = kModCtrl, S = kModShift;
  add("file.open", "File", "Open clip...",
      "open a BVH, ASF/AMC or dataset file (or drop one on the window)", {{GLFW_KEY_O, C}},
      [this] { open_popup_ = true; });
  add(
      "file.export", "File", "Export...",
      "the futures as glTF (an animation per sample or side by side), a sample as BVH, a video "
      "or a filmstrip",
      {{GLFW_KEY_E, C}}, [this] { export_popup_ = true; }, {},
      [this] {
        return prediction_ && prediction_->hasBodies() &&
               prediction_->frames_ready == prediction_->frames;
      });
  add(
      "file.save_edit", "File", "Save edited clip...", "the window with the edited history as BVH",
      {{GLFW_KEY_S, C}}, [this] { save_popup_ = true; }, {},
      [this] { return document_ != nullptr; });
  add("file.screenshot", "File", "Screenshot", "the viewport as a PNG in the current folder",
      {{GLFW_KEY_P, 0}}, [this] { screenshot(""); });
  add("file.quit", "File", "Quit", "", {{GLFW_KEY_Q, C}}, [this] { quit_ = true; });

  add(
      "edit.undo", "Edit", "Undo", "undo the last history edit", {{GLFW_KEY_Z, C}},
      [this] { editor_.undo(); }, {}, [this] { return editor_.canUndo(); });
  add(
      "edit.redo", "Edit", "Redo", "redo", {{GLFW_KEY_Y, C}, {GLFW_KEY_Z, C | S}},
      [this] { editor_.redo(); }, {}, [this] { return editor_.canRedo(); });
  add("edit.reset", "Edit", "Reset all edits", "back to the recorded history", {},
      [this] { editor_.resetAll(); });

  add(
      "play.toggle", "Playback", "Play / pause", "", {{GLFW_KEY_SPACE, 0}},
      [this] { s_.playing = !s_.playing; }, [this] { return s_.playing; });
  add("play.prev", "Playback", "Previous frame", "", {{GLFW_KEY_LEFT, 0}, {GLFW_KEY_COMMA, 0}},
      [this] { stepFrames(-1); });
  add("play.next", "Playback", "Next frame", "", {{GLFW_KEY_RIGHT, 0}, {GLFW_KEY_PERIOD, 0}},
      [this] { stepFrames(1); });
  add("play.back10", "Playback", "Back 10 frames", "", {{GLFW_KEY_LEFT, C}},
      [this] { stepFrames(-10); });
  add("play.fwd10", "Playback", "Forward 10 frames", "", {{GLFW_KEY_RIGHT, C}},
      [this] { stepFrames(10); });
  // Holding a frame-stepping key steps on; every other shortcut fires once per press.
  for (const char* id : {"play.prev", "play.next", "play.back10", "play.fwd10"})
    commands_.setRepeats(id, true);
  add("play.start", "Playback", "Go to start", "", {{GLFW_KEY_LEFT, S}, {GLFW_KEY_HOME, 0}},
      [this] { s_.frame = 0, s_.playing = false; });
  add("play.end", "Playback", "Go to end", "", {{GLFW_KEY_RIGHT, S}, {GLFW_KEY_END, 0}},
      [this] { s_.frame = document_ ? document_->windowFrames() - 1 : 59, s_.playing = false; });
  add("play.history_end", "Playback", "Jump to the history end", "the last observed frame",
      {{GLFW_KEY_UP, 0}}, [this] { s_.frame = document_ ? document_->pastFrames() - 1 : 14; });
  add("play.sample_end", "Playback", "Jump to the samples' end", "the last predicted frame",
      {{GLFW_KEY_DOWN, 0}}, [this] { s_.frame = document_ ? document_->windowFrames() - 1 : 59; });
  add("play.slower", "Playback", "Slower", "speed presets 0.1x to 4x", {{GLFW_KEY_MINUS, 0}},
      [this] {
        for (int i = 5; i >= 0; --i)
          if (kSpeeds[i] < s_.speed - 1e-6) return void(s_.speed = float(kSpeeds[i]));
      });
  add("play.faster", "Playback", "Faster", "", {{GLFW_KEY_EQUAL, 0}}, [this] {
    for (double v : kSpeeds)
      if (v > s_.speed + 1e-6) return void(s_.speed = float(v));
  });
  add("play.loop", "Playback", "Cycle loop mode", "off, all, the prediction range",
      {{GLFW_KEY_L, 0}}, [this] { s_.loop = LoopMode((int(s_.loop) + 1) % 3); });
  add("play.goto", "Playback", "Go to frame...", "", {{GLFW_KEY_G, 0}}, [this] {
    goto_popup_ = true;
    goto_frame_ = int(std::lround(s_.frame));
  });

  add("samples.next", "Samples", "Next sample", "solo the next sample", {{GLFW_KEY_PAGE_DOWN, 0}},
      [this] { jumpSample(1); });
  add("samples.prev", "Samples", "Previous sample", "", {{GLFW_KEY_PAGE_UP, 0}},
      [this] { jumpSample(-1); });
  for (int k = 1; k <= 9; ++k) {
    static const char* labels[] = {"",
                                   "Solo sample 1",
                                   "Solo sample 2",
                                   "Solo sample 3",
                                   "Solo sample 4",
                                   "Solo sample 5",
                                   "Solo sample 6",
                                   "Solo sample 7",
                                   "Solo sample 8",
                                   "Solo sample 9"};
    static const char* ids[] = {"",
                                "samples.solo1",
                                "samples.solo2",
                                "samples.solo3",
                                "samples.solo4",
                                "samples.solo5",
                                "samples.solo6",
                                "samples.solo7",
                                "samples.solo8",
                                "samples.solo9"};
    add(
        ids[k], "Samples", labels[k], "", {{GLFW_KEY_0 + k, 0}},
        [this, k] { s_.solo = std::min(k, s_.samples); }, [this, k] { return s_.solo == k; });
  }
  add(
      "samples.all", "Samples", "Show all samples", "", {{GLFW_KEY_0, 0}}, [this] { s_.solo = 0; },
      [this] { return s_.solo == 0; });
  add(
      "samples.predict_here", "Samples", "Predict from the cursor",
      "the frame at the play head becomes the last observed frame", {{GLFW_KEY_ENTER, 0}},
      [this] {
        if (!document_ || document_->from_dataset) return;
        const int P = document_->pastFrames();
        s_.start_frame = document_->predictionStart(window_index_) +
                         static_cast<int>(std::lround(s_.frame)) - (P - 1);
        window_index_ = document_->windowForStart(s_.start_frame);
        s_.start_frame = document_->predictionStart(window_index_);
        s_.frame = P - 1;
        meshes_dirty_ = true;
      },
      {}, [this] { return document_ && !document_->from_dataset; });
  add("samples.reseed", "Samples", "New seed", "predict again with the next seed",
      {{GLFW_KEY_N, 0}}, [this] { ++s_.seed; });
  add(
      "samples.projection", "Samples", "Recursive projection", "fit the body after every step",
      {{GLFW_KEY_P, C}}, [this] { s_.projection = !s_.projection; },
      [this] { return s_.projection; });
  add("samples.cancel", "Samples", "Cancel prediction", "", {{GLFW_KEY_ESCAPE, 0}},
      [this] { worker_.cancel(JobKind::kPredict); });
  add("samples.layout", "Samples", "Cycle layout", "overlay, line-up, grid", {{GLFW_KEY_TAB, 0}},
      [this] { s_.layout = SampleLayout((int(s_.layout) + 1) % 3), want_frame_ = true; });

  toggle("view.body", "View", "Bodies", "", {{GLFW_KEY_B, 0}}, &s_.show_body);
  toggle("view.markers", "View", "Markers", "hover one for its name", {{GLFW_KEY_M, 0}},
         &s_.show_markers);
  toggle("view.skeleton", "View", "Skeletons", "", {{GLFW_KEY_K, 0}}, &s_.show_skeleton);
  toggle("view.truth", "View", "Ground truth", "the recorded future as a ghost", {{GLFW_KEY_G, S}},
         &s_.show_ground_truth);
  toggle("view.errors", "View", "Error colours",
         "markers coloured by their distance to the ground truth", {{GLFW_KEY_E, 0}},
         &s_.error_colors);
  toggle("view.ghosts", "View", "Ghosts", "onion skin of earlier frames", {{GLFW_KEY_T, 0}},
         &s_.ghosts);
  toggle("view.trails", "View", "Trails", "pelvis paths", {{GLFW_KEY_T, S}}, &s_.trails);
  toggle("view.ground", "View", "Floor", "", {}, &s_.show_ground);
  add("view.frame", "View", "Frame subject", "", {{GLFW_KEY_F, 0}}, [this] { want_frame_ = true; });
  toggle("view.follow", "View", "Follow the body", "the camera tracks the pelvis",
         {{GLFW_KEY_F, S}}, &follow_);
  add(
      "view.ortho", "View", "Orthographic", "", {{GLFW_KEY_O, 0}},
      [this] { s_.camera.orthographic = !s_.camera.orthographic; },
      [this] { return s_.camera.orthographic; });
  add("view.front", "View", "Front view", "", {{GLFW_KEY_KP_1, 0}},
      [this] { s_.camera = Camera::front(s_.camera); });
  add("view.side", "View", "Side view", "", {{GLFW_KEY_KP_3, 0}},
      [this] { s_.camera = Camera::side(s_.camera); });
  add("view.top", "View", "Top view", "", {{GLFW_KEY_KP_7, 0}},
      [this] { s_.camera = Camera::top(s_.camera); });
  add("view.copy_camera", "View", "Copy camera", "the camera as JSON to the clipboard",
      {{GLFW_KEY_C, C | S}}, [this] { ImGui::SetClipboardText(s_.camera.toJson().c_str()); });
  add("view.paste_camera", "View", "Paste camera", "a camera JSON from the clipboard",
      {{GLFW_KEY_V, C | S}}, [this] {
        const char* t = ImGui::GetClipboardText();
        auto c = Camera::fromJson(t ? t : "");
        if (c.ok())
          s_.camera = *c, s_.auto_frame = false;
        else
          logMessage(LogEntry::kWarning, "paste camera: " + c.error().message());
      });
  toggle("view.presentation", "View", "Presentation preset", "clean background, larger fonts", {},
         &s_.presentation);
  add(
      "view.hide_ui", "View", "Hide UI", "", {{GLFW_KEY_H, 0}}, [this] { hide_ui_ = !hide_ui_; },
      [this] { return hide_ui_; });
  toggle("view.log", "View", "Log panel", "", {{GLFW_KEY_L, C}}, &show_log_);
  toggle("view.controls", "View", "Controls panel", "", {{GLFW_KEY_U, 0}}, &show_controls_);
  add(
      "help.help", "Help", "Keyboard and commands", "", {{GLFW_KEY_F1, 0}},
      [this] { show_help_ = !show_help_; }, [this] { return show_help_; });
}

void StudioApp::stepFrames(double n) {
  s_.playing = false;
  const int T = document_ ? document_->windowFrames() : 60;
  s_.frame = std::clamp(std::round(s_.frame) + n, 0.0, double(T - 1));
}

void StudioApp::jumpSample(int delta) {
  const int K = prediction_ ? prediction_->samples : s_.samples;
  s_.solo = ((s_.solo - 1 + delta) % K + K) % K + 1;
}

std::vector<float> StudioApp::currentHistory() const {
  return editedHistoryMarkers(*document_, window_index_, *model_, editor_.edits());
}

std::string StudioApp::predictionKey() const {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%p/%p/%d/%d/%d/%d/%d/%d/", static_cast<const void*>(model_.get()),
                static_cast<const void*>(document_.get()), window_index_, s_.samples, s_.bands,
                int(s_.dlow), int(s_.projection), s_.seed);
  return buf + editor_.edits().key();
}

void StudioApp::maybeRequestPrediction(bool force) {
  if (!model_ || !document_) return;
  const std::string key = predictionKey();
  if (!force && key == requested_key_) return;
  auto opts = predictOptionsFor(s_, *model_);
  opts.fit_thread_nice = 10;  // the viewport first (frames are also paced while predicting)
  if (auto st = opts.validate(model_->info()); !st.ok()) {
    if (key != requested_key_) logMessage(LogEntry::kWarning, st.error().message());
    requested_key_ = key;
    return;
  }
  requested_key_ = key;
  progress_what_ = "predicting";
  progress_step_ = 0, progress_steps_ = document_->windowFrames() - document_->pastFrames();
  predict_gen_ = worker_.predict(model_, currentHistory(), opts);
}

void StudioApp::openClip(const std::string& path) {
  if (!model_) {
    s_.clip = path;  // opened once the model is loaded
    return;
  }
  s_.clip = path;
  progress_what_ = "opening " + std::filesystem::path(path).filename().string();
  progress_step_ = 0, progress_steps_ = 0;
  engine::PrepareOptions reading;
  reading.amass_model = s_.amass_model, reading.units = s_.units,
  reading.source_fps = s_.source_fps;
  clip_gen_ = worker_.loadClip(model_, path, reading);
}

void StudioApp::pollWorker() {
  for (auto& e : worker_.poll()) {
    switch (e.kind) {
      case JobKind::kLoadModel:
        if (e.generation != model_gen_ || !e.done) break;
        if (!e.error.empty()) {
          model_failed_ = true;
          logMessage(LogEntry::kError, "model: " + e.error);
          progress_what_.clear();
          break;
        }
        model_ = e.model;
        logMessage(LogEntry::kInfo,
                   "model " + model_->model_path + " (" + model_->info().kind + ", " +
                       model_->info().layout + ", " + std::to_string(model_->info().dlow_bands) +
                       " DLow bands) loaded in " + std::to_string(e.seconds).substr(0, 4) + " s");
        if (!s_.clip.empty())
          openClip(s_.clip);
        else
          progress_what_.clear();
        break;
      case JobKind::kLoadClip:
        if (e.generation != clip_gen_) break;
        if (!e.done) {
          progress_step_ = e.step, progress_steps_ = e.steps;
          break;
        }
        progress_what_.clear();
        if (!e.error.empty()) {
          logMessage(LogEntry::kError, e.error);  // the app keeps running with what it had
          s_.clip = opened_clip_;
          break;
        }
        opened_clip_ = s_.clip;
        document_ = e.document;
        window_index_ = document_->from_dataset
                            ? std::clamp(s_.window, 0, document_->numWindows() - 1)
                            : document_->windowForStart(s_.start_frame);
        if (!document_->from_dataset) s_.start_frame = document_->predictionStart(window_index_);
        editor_ = HistoryEditor();
        prediction_.reset();
        meshes_dirty_ = true;
        want_frame_ = s_.auto_frame;
        logMessage(LogEntry::kInfo, document_->summary);
        break;
      case JobKind::kPredict:
        if (e.generation != predict_gen_) break;  // stale: a newer request replaced it
        if (!e.done) {
          progress_step_ = e.step, progress_steps_ = e.steps;
          if (e.prediction) {
            if (!prediction_ || prediction_->betas != e.prediction->betas) meshes_dirty_ = true;
            prediction_ = e.prediction;
            if (first_future_seconds_ < 0)
              first_future_seconds_ =
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
          }
          break;
        }
        progress_what_.clear();
        if (!e.error.empty()) {
          if (e.error.find("cancelled") == std::string::npos) logMessage(LogEntry::kError, e.error);
          break;
        }
        if (!prediction_ || prediction_->betas != e.prediction->betas) meshes_dirty_ = true;
        prediction_ = e.prediction;
        predict_seconds_ = e.seconds;
        if (first_future_seconds_ < 0)
          first_future_seconds_ =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
        {
          int failed = 0;
          for (const auto& m : prediction_->sample_errors) failed += !m.empty();
          char buf[200];
          std::snprintf(buf, sizeof buf,
                        "%d futures in %.2f s (shape %.2f s, network %.2f s, fitting %.2f s)%s",
                        prediction_->samples, e.seconds, prediction_->seconds_shape,
                        prediction_->seconds_network, prediction_->seconds_fitting,
                        failed ? (", " + std::to_string(failed) + " fit(s) failed").c_str() : "");
          logMessage(LogEntry::kInfo, buf);
        }
        break;
    }
  }
}

void StudioApp::advancePlayback(double dt) {
  if (!s_.playing || !document_) return;
  const double T = document_->windowFrames() - 1, P = document_->pastFrames() - 1;
  s_.frame += dt * document_->data.fps * s_.speed;
  const double lo = s_.loop == LoopMode::kRange ? P : 0.0;
  if (s_.frame > T) {
    if (s_.loop == LoopMode::kOff)
      s_.frame = T, s_.playing = false;
    else
      s_.frame = lo + std::fmod(s_.frame - lo, T - lo);
  }
  if (s_.loop == LoopMode::kRange && s_.frame < P) s_.frame = P;
}

void StudioApp::drawFrame(int width, int height) {
  if (meshes_dirty_ && model_) {
    renderer_->removeBodyMeshes();
    truth_mesh_ = prediction_mesh_ = -1;
    if (document_) {
      auto h = renderer_->addBodyMesh(
          engine::makeSkinnedMesh(model_->body, document_->bodyAt(window_index_, 0).betas),
          &model_->display_lod);
      if (h.ok()) truth_mesh_ = *h;
    }
    if (prediction_ && prediction_->hasBodies()) {
      auto h = renderer_->addBodyMesh(engine::makeSkinnedMesh(model_->body, prediction_->betas),
                                      &model_->display_lod);
      if (h.ok()) prediction_mesh_ = *h;
    }
    meshes_dirty_ = false;
  }
  std::vector<float> edited;
  SceneInputs in;
  in.settings = &s_;
  in.body = model_ ? &model_->body : nullptr;
  in.document = model_ ? document_.get() : nullptr;
  in.window = window_index_;
  in.prediction = prediction_;
  in.truth_mesh = truth_mesh_, in.prediction_mesh = prediction_mesh_;
  in.frame = s_.frame;
  in.width = width, in.height = height;
  in.edits = &editor_.edits();
  if (document_ && !editor_.edits().empty() && model_) {
    edited = currentHistory();
    in.history_markers = &edited;
  }
  in.bands_used = model_ ? (!s_.dlow ? 0 : s_.bands < 0 ? model_->info().dlow_bands : s_.bands) : 0;
  in.coarse_samples = window_ != nullptr;  // the interactive viewport; headless renders full
  // The subject centred in the part of the window the panels leave free: the lens shift, and
  // framing to that part's aspect.
  const bool panels = free_view_[2] > free_view_[0] && free_view_[3] > free_view_[1] && window_;
  int win_w = width, win_h = height;
  if (window_) glfwGetWindowSize(window_, &win_w, &win_h);
  const float fw = panels ? (free_view_[2] - free_view_[0]) / float(std::max(1, win_w)) : 1.0f;
  const float fh = panels ? (free_view_[3] - free_view_[1]) / float(std::max(1, win_h)) : 1.0f;
  if (want_frame_ && document_ && model_) {
    SceneInputs framing = in;
    framing.width = std::max(1, int(fw * float(width)));
    framing.height = std::max(1, int(fh * float(height)));
    s_.camera = autoFrameCamera(framing);
    want_frame_ = false;
  }
  s_.camera.shift_x =
      panels ? (free_view_[0] + free_view_[2]) / float(std::max(1, win_w)) - 1.0f : 0.0f;
  s_.camera.shift_y =
      panels ? 1.0f - (free_view_[1] + free_view_[3]) / float(std::max(1, win_h)) : 0.0f;
  SceneSummary summary;
  Scene scene = buildScene(in, &summary);
  if (follow_ && document_ && summary.hi[0] > summary.lo[0]) {
    s_.camera.target[0] = 0.5f * (summary.lo[0] + summary.hi[0]);
    s_.camera.target[2] = 0.5f * (summary.lo[2] + summary.hi[2]);
    scene.camera = s_.camera;
  }
  if (s_.presentation) scene.background = {1, 1, 1, 1};
  last_spheres_ = scene.spheres;
  sphere_labels_.clear();
  if (document_) {
    const auto& names = document_->data.layouts[document_->layout_index].markers;
    for (std::size_t i = 0; i < last_spheres_.size(); ++i)
      sphere_labels_.push_back(names[i % names.size()]);
  }
  renderer_->render(scene, width, height);
}

void StudioApp::handleViewportMouse() {
  if (!window_) return;
  ImGuiIO& io = ImGui::GetIO();
  double x = 0, y = 0;
  glfwGetCursorPos(window_, &x, &y);
  const double dx = x - last_mouse_x_, dy = y - last_mouse_y_;
  last_mouse_x_ = x, last_mouse_y_ = y;
  hovered_marker_.clear();
  if (io.WantCaptureMouse) return;
  if (glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS) {
    s_.camera.yaw_degrees -= float(dx) * 0.3f;
    s_.camera.pitch_degrees = std::clamp(s_.camera.pitch_degrees + float(dy) * 0.3f, -89.0f, 89.0f);
  }
  if (glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS ||
      glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS) {
    // Pan in the view plane, metres per pixel at the target's distance.
    const float k = s_.camera.distance * 0.0015f;
    const float yaw = s_.camera.yaw_degrees * float(M_PI) / 180.0f;
    s_.camera.target[0] -= float(dx) * k * std::cos(yaw);
    s_.camera.target[2] += float(dx) * k * std::sin(yaw);
    s_.camera.target[1] += float(dy) * k;
  }
  if (io.MouseWheel != 0)
    s_.camera.distance =
        std::clamp(s_.camera.distance * std::pow(0.9f, io.MouseWheel), 0.3f, 200.0f);
  // Marker under the cursor (within 8 pixels), for its label.
  if (s_.show_markers && !last_spheres_.empty()) {
    int w = 0, h = 0;
    glfwGetWindowSize(window_, &w, &h);
    const auto vp = s_.camera.viewProjection(float(w) / std::max(1, h));
    double best = 64;
    for (std::size_t i = 0; i < last_spheres_.size() && i < sphere_labels_.size(); ++i) {
      const auto& c = last_spheres_[i].center;
      const float cx = vp[0] * c[0] + vp[4] * c[1] + vp[8] * c[2] + vp[12];
      const float cy = vp[1] * c[0] + vp[5] * c[1] + vp[9] * c[2] + vp[13];
      const float cw = vp[3] * c[0] + vp[7] * c[1] + vp[11] * c[2] + vp[15];
      if (cw <= 0) continue;
      const double sx = (cx / cw * 0.5 + 0.5) * w, sy = (0.5 - cy / cw * 0.5) * h;
      const double d2 = (sx - x) * (sx - x) + (sy - y) * (sy - y);
      if (d2 < best) best = d2, hovered_marker_ = sphere_labels_[i];
    }
  }
}

void StudioApp::screenshot(const std::string& path_in) {
  std::string path = path_in;
  if (path.empty()) {
    char name[64];
    const std::time_t t = std::time(nullptr);
    std::strftime(name, sizeof name, "mojo-screenshot-%Y%m%d-%H%M%S", std::localtime(&t));
    path = std::string(name) + ".png";
    for (int i = 2; std::filesystem::exists(path); ++i)
      path = std::string(name) + "-" + std::to_string(i) + ".png";
  }
  int w = s_.width, h = s_.height;
  if (window_) glfwGetFramebufferSize(window_, &w, &h);
  auto img = renderer_->capture(w, h, 4, [&] { drawFrame(w, h); });
  if (!img.ok()) return logMessage(LogEntry::kError, "screenshot: " + img.error().message());
  if (auto st = writeImage(path, *img); !st.ok())
    return logMessage(LogEntry::kError, "screenshot: " + st.error().message());
  logMessage(LogEntry::kInfo, "screenshot: wrote " + path);
}

void StudioApp::startExport(const ExportRequest& request) {
  if (!prediction_ || !document_ || !model_)
    return logMessage(LogEntry::kWarning, "export: nothing predicted yet");
  if (export_job_.valid())
    return logMessage(LogEntry::kWarning,
                      "export: " + export_job_path_ + " is still being written");
  if (request.format == ExportFormat::kGltf || request.format == ExportFormat::kBvh) {
    auto r = writeExport(request, *model_, *prediction_, s_);
    if (!r.ok()) return logMessage(LogEntry::kError, r.error().message());
    return logMessage(LogEntry::kInfo, "export: " + *r);
  }
  // Video and filmstrip: a render job of its own (an OSMesa context, the same seed) beside the UI.
  if (auto st = request.validate(prediction_->samples); !st.ok())
    return logMessage(LogEntry::kError, st.error().message());
  export_job_path_ = request.path;
  logMessage(LogEntry::kInfo, "export: rendering " + request.path + " ...");
  export_job_ =
      std::async(std::launch::async, [request, model = model_, prediction = prediction_, s = s_] {
        return writeExport(request, *model, *prediction, s);
      });
}

void StudioApp::pollExport() {
  if (!export_job_.valid() ||
      export_job_.wait_for(std::chrono::seconds(0)) != std::future_status::ready)
    return;
  auto r = export_job_.get();
  if (!r.ok()) return logMessage(LogEntry::kError, r.error().message());
  logMessage(LogEntry::kInfo, "export: " + *r);
}

void StudioApp::saveEditedClip(const std::string& path) {
  if (!document_ || !model_) return;
  auto st = saveWindowBvh(path, *model_, *document_, window_index_, editor_.edits());
  if (!st.ok()) return logMessage(LogEntry::kError, "save: " + st.error().message());
  logMessage(LogEntry::kInfo, "save: wrote " + path + " (the window's " +
                                  std::to_string(document_->windowFrames()) +
                                  " frames, history edited)");
}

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
  auto last = std::chrono::steady_clock::now();
  double fps_time = 0;
  int fps_frames = 0;
  const auto headless_start = last;
  bool screenshot_done = false, export_done = false;
  while (!quit_) {
    const auto now = std::chrono::steady_clock::now();
    const double dt = std::chrono::duration<double>(now - last).count();
    last = now;
    fps_time += dt, ++fps_frames;
    if (fps_time >= 0.5) fps_measured_ = fps_frames / fps_time, fps_time = 0, fps_frames = 0;
    int w = s_.width, h = s_.height, fw = w, fh = h;
    if (window_) {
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
    if (window_) {
      drawFrame(fw, fh);
      imgui_renderer_->render(ImGui::GetDrawData());
      glfwSwapBuffers(window_);
      if (o_.frame_delay_ms > 0)
        std::this_thread::sleep_for(std::chrono::milliseconds(o_.frame_delay_ms));
      // Frame pacing: at most kIdleFps frames a second, and kBusyFps while the worker computes
      // futures, so that on a software rasteriser its fitting threads get the cores between
      // frames (the first partial future comes sooner, the viewport stays fluid).
      std::this_thread::sleep_until(
          now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                    std::chrono::duration<double>(1.0 / (worker_.busy() ? kBusyFps : kIdleFps))));
      const double elapsed = std::chrono::duration<double>(now - headless_start).count();
      if (o_.quit_after > 0 && elapsed >= o_.quit_after) {
        if (!o_.screenshot.empty()) screenshot(o_.screenshot), screenshot_done = true;
        quit_ = true;
      }
    } else {
      // Headless: run until the prediction is complete (or failed), then write the screenshot.
      const double elapsed = std::chrono::duration<double>(now - headless_start).count();
      // Settled: nothing queued or running and every event handled (a failed load counts).
      const bool settled = !worker_.busy() && progress_what_.empty();
      const bool enough = settled && frames_drawn_ + 1 >= std::max(2, o_.headless_frames);
      if (enough || elapsed > o_.headless_timeout) {
        if (elapsed > o_.headless_timeout)
          logMessage(LogEntry::kWarning, "headless: timed out waiting for the prediction");
        if (!o_.export_path.empty()) {
          ExportRequest request;
          request.path = o_.export_path;
          request.face_z = o_.export_face_z;
          request.layout = s_.layout == SampleLayout::kOverlay
                               ? engine::GltfLayout::kAnimationPerSample
                               : engine::GltfLayout::kSideBySide;
          request.sample = s_.solo > 0 ? s_.solo : 1;
          auto format = exportFormatForPath(request.path);
          if (!format.ok()) {
            logMessage(LogEntry::kError, format.error().message());
          } else if (!prediction_ || !model_) {
            logMessage(LogEntry::kError, "export: nothing was predicted");
          } else {
            request.format = *format;
            auto r = writeExport(request, *model_, *prediction_, s_);
            if (r.ok())
              logMessage(LogEntry::kInfo, "export: " + *r), export_done = true;
            else
              logMessage(LogEntry::kError, r.error().message());
          }
        }
        if (!o_.screenshot.empty()) {
          auto img = renderer_->capture(w, h, 4, [&] {
            drawFrame(w, h);
            if (o_.screenshot_ui) imgui_renderer_->render(ImGui::GetDrawData());
          });
          if (!img.ok())
            logMessage(LogEntry::kError, "screenshot: " + img.error().message());
          else if (auto st = writeImage(o_.screenshot, *img); !st.ok())
            logMessage(LogEntry::kError, st.error().message());
          else
            logMessage(LogEntry::kInfo, "wrote " + o_.screenshot), screenshot_done = true;
        }
        quit_ = true;
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    }
    ++frames_drawn_;
  }
  if (export_job_.valid()) {  // a video or filmstrip still rendering: finish it
    export_job_.wait();
    pollExport();
  }
  const double run_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - headless_start).count();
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
  if (!o_.log_path.empty()) {
    std::ofstream out(o_.log_path);
    for (const auto& e : log_)
      out << (e.level == LogEntry::kError     ? "error: "
              : e.level == LogEntry::kWarning ? "warning: "
                                              : "")
          << e.text << (e.repeats > 1 ? " (x" + std::to_string(e.repeats) + ")" : "") << "\n";
  }
  const bool screenshot_failed =
      !o_.screenshot.empty() && !screenshot_done && (o_.headless || o_.quit_after > 0);
  const bool export_failed = o_.headless && !o_.export_path.empty() && !export_done;
  return screenshot_failed || export_failed ? 1 : 0;
}

}  // namespace mojo::app
