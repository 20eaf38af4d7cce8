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

#include "app/render/headless_context.h"
#include "app/render/image_file.h"
#include "app/render/imgui_renderer.h"
#include "app/studio/render_job.h"
#include "app/studio/scene_builder.h"
#include "app/studio/studio_export.h"
#include "engine/body/skinned_mesh.h"

namespace mojo::app {
namespace {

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
  std::snprintf(buf, sizeof buf, "%p/%p/%d/%d/%d/%d/%d/%d/%d/%d/%d/",
                static_cast<const void*>(model_.get()), static_cast<const void*>(document_.get()),
                window_index_, s_.samples, s_.bands, int(s_.dlow), int(s_.projection),
                int(s_.contacts), int(s_.normalize_size), int(s_.observed_bodies), s_.seed);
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
  // A model trained on bodies of one size, run without normalisation: said once per model.
  if (!s_.normalize_size && model_->info().size_trained_normalized &&
      warned_unnormalised_ != model_.get()) {
    logMessage(LogEntry::kWarning,
               model_->model_path + " was trained on bodies of one size (" +
                   std::to_string(model_->info().size_reference) +
                   " m): without body-size normalisation the network sees sizes it was never "
                   "trained on");
    warned_unnormalised_ = model_.get();
  }
  progress_what_ = "predicting";
  progress_step_ = 0, progress_steps_ = document_->windowFrames() - document_->pastFrames();
  pending_key_ = key;
  predict_gen_ =
      worker_.predict(model_, currentHistory(), opts,
                      observedBodiesFor(s_, *document_, window_index_, &editor_.edits()));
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
  for (const auto& e : worker_.poll()) {
    switch (e.kind) {
      case JobKind::kLoadModel:
        onModelEvent(e);
        break;
      case JobKind::kLoadClip:
        onClipEvent(e);
        break;
      case JobKind::kPredict:
        onPredictEvent(e);
        break;
    }
  }
}

// The model loaded (then the clip of the settings opens) or failed.
void StudioApp::onModelEvent(const WorkerEvent& e) {
  if (e.generation != model_gen_ || !e.done) return;
  if (!e.error.empty()) {
    model_failed_ = true;
    logMessage(LogEntry::kError, "model: " + e.error);
    progress_what_.clear();
    return;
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
}

// The clip's progress, or the document: the window of the settings, fresh edits, no prediction.
void StudioApp::onClipEvent(const WorkerEvent& e) {
  if (e.generation != clip_gen_) return;
  if (!e.done) {
    progress_step_ = e.step, progress_steps_ = e.steps;
    return;
  }
  progress_what_.clear();
  if (!e.error.empty()) {
    logMessage(LogEntry::kError, e.error);  // the app keeps running with what it had
    clip_failed_ = true;
    s_.clip = opened_clip_;
    return;
  }
  opened_clip_ = s_.clip;
  clip_failed_ = false;
  document_ = e.document;
  // A take file opens as the take's one state; a clip starts without a take.
  takes_.clear();
  clip_document_ = nullptr;
  if (document_->take) takes_.start(document_->take);
  // A take opens at its end (what comes next); a clip at the settings' start frame.
  if (document_->take) s_.start_frame = StudioSettings::kStartAtEnd;
  window_index_ = document_->from_dataset ? std::clamp(s_.window, 0, document_->numWindows() - 1)
                                          : document_->windowForStart(s_.start_frame);
  if (!document_->from_dataset) {
    const int asked = s_.start_frame;
    s_.start_frame = document_->predictionStart(window_index_);
    if (asked >= 0 && asked != s_.start_frame)
      logMessage(LogEntry::kWarning, "start frame " + std::to_string(asked) +
                                         ": no prediction starts there; predicting from frame " +
                                         std::to_string(s_.start_frame));
  }
  editor_ = HistoryEditor();
  prediction_.reset();
  meshes_dirty_ = true;
  want_frame_ = s_.auto_frame;
  logMessage(LogEntry::kInfo, document_->summary);
}

// A partial or the complete prediction replaces the shown one (new meshes when the shape
// changed); a stale one (a newer request replaced it) is dropped.
void StudioApp::onPredictEvent(const WorkerEvent& e) {
  if (e.generation != predict_gen_) return;
  prediction_key_ = pending_key_;  // what prediction_ (partial or whole) was asked for
  if (!e.done) {
    progress_step_ = e.step, progress_steps_ = e.steps;
    if (e.prediction) {
      if (!prediction_ || prediction_->betas != e.prediction->betas) meshes_dirty_ = true;
      prediction_ = e.prediction;
      noteFirstFuture();
    }
    return;
  }
  progress_what_.clear();
  if (!e.error.empty()) {
    if (e.error.find("cancelled") == std::string::npos) logMessage(LogEntry::kError, e.error);
    return;
  }
  if (!prediction_ || prediction_->betas != e.prediction->betas) meshes_dirty_ = true;
  prediction_ = e.prediction;
  predict_seconds_ = e.seconds;
  noteFirstFuture();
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

// Seconds from launch to the first future on screen (logged at exit).
void StudioApp::noteFirstFuture() {
  if (first_future_seconds_ < 0)
    first_future_seconds_ =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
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
  const bool file_export =
      request.format == ExportFormat::kGltf || request.format == ExportFormat::kBvh;
  if (file_export && document_->take) {  // the take, not one prediction's window
    std::error_code ec;
    if (std::filesystem::exists(request.path, ec))
      return logMessage(LogEntry::kWarning, "export: " + request.path + " exists; not overwritten");
    auto st = exportTake(request.path, *model_, *document_->take,
                         request.format == ExportFormat::kBvh, request.face_z);
    if (!st.ok()) return logMessage(LogEntry::kError, "export: " + st.error().message());
    loop_.export_done = true;
    return logMessage(LogEntry::kInfo, "export: wrote the take (" +
                                           std::to_string(document_->take->frames()) +
                                           " frames) to " + request.path);
  }
  if (file_export) {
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

}  // namespace mojo::app
