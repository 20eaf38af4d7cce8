// MOJO Studio: the interactive application. One StudioApp runs either in a GLFW window or
// headless in an OSMesa context (the same UI loop, scene and drawing code; headless runs a fixed
// number of frames or until the prediction is done and writes a screenshot). The UI thread never
// blocks: models, clips and predictions go through the PredictionWorker.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <future>
#include <memory>
#include <string>
#include <vector>

#include "app/render/renderer.h"
#include "app/studio/command_registry.h"
#include "app/studio/export_request.h"
#include "app/studio/history_edit.h"
#include "app/studio/prediction_worker.h"
#include "app/studio/studio_settings.h"
#include "app/studio/take_session.h"
#include "engine/metrics/prediction_metrics.h"

struct GLFWwindow;

namespace mojo::app {

class HeadlessContext;
class ImGuiRenderer;

struct StudioRunOptions {
  bool headless = false;
  int headless_frames = 0;       // at least this many frames, and until the work is done
  double headless_timeout = 60;  // seconds
  std::string screenshot;        // headless: where the last frame goes (PNG)
  bool screenshot_ui = false;    // headless: with the UI drawn
  std::string settings_path;     // loaded at start (if it exists) and saved on exit ("" = none)
  bool save_settings = true;
  std::string log_path;   // the log panel's lines are also written here at exit
  double quit_after = 0;  // window: quit this many seconds after launch (0: never)
  // headless: after the prediction, export it here (format by the extension, as the Export
  // dialog: .glb/.gltf, .bvh (sample = solo or 1), .mp4, .png filmstrip); a failure exits 1.
  std::string export_path;
  bool export_face_z = false;
  // window: sleep this long after every frame, milliseconds (a slow machine, for tests of input
  // at low frame rates; 0 = none).
  int frame_delay_ms = 0;
  // headless: after each prediction keep sample N (1-based) of it, in order (a take made as
  // Keep makes it), then write the take to save_take; a failure exits 1.
  std::vector<int> keep_samples;
  std::string save_take;
  // The settings file could not be read (the defaults ran): a headless run exits 1.
  bool settings_failed = false;
};

struct LogEntry {
  enum Level { kInfo, kWarning, kError } level = kInfo;
  std::string text;
  int repeats = 1;  // identical consecutive messages are batched
  double time = 0;  // seconds since start
};

class StudioApp {
 public:
  StudioApp(StudioSettings settings, StudioRunOptions options);
  ~StudioApp();
  int run();  // exit code

  // For tests and the headless mode.
  const std::vector<LogEntry>& log() const { return log_; }
  const CommandRegistry& commands() const { return commands_; }
  const StudioSettings& settings() const { return s_; }

  void logMessage(LogEntry::Level level, const std::string& text);

 private:
  friend struct StudioCallbacks;
  bool initGraphics(std::string* why);
  void registerCommands();  // studio_commands.cpp, one function per menu
  void registerFileCommands();
  void registerEditCommands();
  void registerPlaybackCommands();
  void registerSamplesCommands();
  void registerViewCommands();
  void registerHelpCommands();
  void onKey(int key, int mods, bool auto_repeat = false);
  void pollWorker();
  void onModelEvent(const WorkerEvent& e);
  void onClipEvent(const WorkerEvent& e);
  void onPredictEvent(const WorkerEvent& e);
  void noteFirstFuture();
  // The app loop's steps (studio_run.cpp).
  void runFrame();
  void pollWindowEvents();
  void presentWindowFrame(std::chrono::steady_clock::time_point now, int fw, int fh);
  void headlessStep(std::chrono::steady_clock::time_point now, int w, int h);
  void headlessExport();
  void headlessScreenshot(int w, int h);
  int finishRun();
  void writeLogFile(const std::string& path) const;
  void openClip(const std::string& path);
  void maybeRequestPrediction(bool force = false);
  void advancePlayback(double dt);
  void drawFrame(int width, int height);
  // The panels (studio_ui.cpp, ui_controls.cpp, ui_timeline.cpp), pixels.
  struct UiLayout {
    float menu_h = 0;    // the main menu bar's height
    float panel_w = 0;   // the Controls panel's first width
    float bottom_h = 0;  // the timeline's and the log's height
  };
  void drawUi(int width, int height);
  float drawMenuBar();
  void drawControlsPanel(int width, int height, const UiLayout& layout);
  void drawWindowChoice();
  void drawPredictionControls();
  void drawViewControls();
  void drawHistoryEditControls();
  void updateMetricsCache();
  void drawMetricsReadout();
  void drawMetricsTable();
  void drawTimeline(int width, int height, const UiLayout& layout);
  void drawTimelineBar(int T, int P);
  void drawStatusBar();
  void drawLogPanel(int width, int height, const UiLayout& layout);
  void drawHelpWindow();
  void drawPopups();
  void drawGotoFramePopup();
  void handleViewportMouse();
  void screenshot(const std::string& path);
  void drawExportDialog();
  void startExport(const ExportRequest& request);  // glTF/BVH now, video/filmstrip in background
  void pollExport();
  void drawToast(int width);
  void saveEditedClip(const std::string& path);
  // Takes (studio_take.cpp): keep the shown future, undo and redo keeps, save the take, the
  // take bar over the start slider.
  bool keepFuture(int sample);  // 0-based; false (logged) when it could not
  void keepShownFuture();
  void showTake(std::shared_ptr<const engine::Take> take);
  void undoKeep();
  void redoKeep();
  bool saveTake(const std::string& path);
  void drawTakeBar();
  void registerTakeCommands();
  std::string predictionKey() const;
  std::vector<float> currentHistory() const;
  void stepFrames(double n);
  void jumpSample(int delta);

  StudioSettings s_;
  StudioRunOptions o_;
  GLFWwindow* window_ = nullptr;
  std::unique_ptr<HeadlessContext> headless_;
  std::unique_ptr<Renderer> renderer_;
  std::unique_ptr<ImGuiRenderer> imgui_renderer_;
  PredictionWorker worker_;
  CommandRegistry commands_;
  std::vector<LogEntry> log_;
  std::chrono::steady_clock::time_point start_;

  std::shared_ptr<const StudioModel> model_;
  std::shared_ptr<const ClipDocument> document_;
  std::shared_ptr<const model::PredictionResult> prediction_;
  int window_index_ = 0;
  std::uint64_t model_gen_ = 0, clip_gen_ = 0, predict_gen_ = 0;
  std::string requested_key_;
  // The state (predictionKey) of the running job and of prediction_: Keep refuses a prediction
  // of another state (the start, seed, edits or settings changed since).
  std::string pending_key_, prediction_key_;
  const void* warned_unnormalised_ =
      nullptr;  // the model last warned of (see maybeRequestPrediction)
  int progress_step_ = 0, progress_steps_ = 0;
  std::string progress_what_;
  double predict_seconds_ = 0, first_future_seconds_ = -1;
  bool model_failed_ = false;
  // The last clip that opened, restored into the settings when an Open fails (so a failed Open
  // is never remembered as the clip of the next launch).
  std::string opened_clip_;

  // Meshes uploaded for the current shapes.
  int truth_mesh_ = -1, prediction_mesh_ = -1;
  std::vector<double> truth_betas_, prediction_betas_;
  bool meshes_dirty_ = true;

  // Playback and view.
  double fps_measured_ = 0;
  // The window area the panels leave free, pixels {x0, y0, x1, y1} (set by drawUi; the camera's
  // lens shift centres the subject there).
  std::array<float, 4> free_view_ = {0, 0, 0, 0};
  int frames_drawn_ = 0;
  // The app loop's clock and what it wrote (studio_run.cpp).
  struct RunLoop {
    std::chrono::steady_clock::time_point start, last;  // the loop's start, the last frame's
    double fps_time = 0;  // seconds and frames since fps_measured_ was last set
    int fps_frames = 0;
    bool screenshot_done = false, export_done = false, take_saved = false;
  } loop_;
  bool hide_ui_ = false, show_help_ = false, show_log_ = true, show_controls_ = true;
  bool follow_ = false, want_frame_ = true, quit_ = false;
  bool open_popup_ = false, goto_popup_ = false, export_popup_ = false, save_popup_ = false;
  char path_buffer_[1024] = {0};
  // The Export dialog's choices and a running video or filmstrip export.
  ExportRequest export_request_;
  std::future<engine::Expected<std::string>> export_job_;
  std::string export_job_path_;
  // The last warning or error, shown over the viewport for a few seconds.
  LogEntry toast_;
  int goto_frame_ = 0;
  double last_mouse_x_ = 0, last_mouse_y_ = 0;
  // Keys pressed during this frame's event poll, releases held back one frame (a tap between two
  // frames still reaches Dear ImGui), and those to release at the next frame.
  std::vector<int> pressed_in_poll_, held_release_, release_now_;
  std::string hovered_marker_;
  std::vector<SphereInstance> last_spheres_;
  std::vector<std::string> sphere_labels_;

  // The metrics readout, cached per prediction and window.
  const model::PredictionResult* metrics_for_ = nullptr;
  int metrics_window_ = -1;
  bool metrics_valid_ = false;
  int metrics_recorded_ = 0;  // future frames the metrics cover (fewer near the clip's end)
  engine::SampleSetMetrics metrics_;
  std::vector<double> metrics_ade_, metrics_fde_;

  // Authoring: the take (kept futures, undo/redo) and the clip it started from.
  TakeSession takes_;
  std::shared_ptr<const ClipDocument> clip_document_;
  bool save_take_popup_ = false;
  std::size_t headless_keeps_ = 0;  // of o_.keep_samples done
  bool keep_failed_ = false;
  bool clip_failed_ = false;  // the last clip asked for did not open
  // Authoring: edits of the history poses with undo/redo.
  HistoryEditor editor_;
  int edit_joint_ = 18;  // left elbow
};

}  // namespace mojo::app
