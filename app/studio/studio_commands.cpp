// The Studio's commands, menu by menu (the order here is the menus' and the help window's):
// each with its id, label, help, shortcuts (GLFW keys; tests/app/studio/studio_core_test.cpp
// checks none is bound twice) and what it does to the app's state.
#include <GLFW/glfw3.h>
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <utility>
#include <vector>

#include "app/studio/studio_app.h"

namespace mojo::app {
namespace {

constexpr double kSpeeds[] = {0.1, 0.25, 0.5, 1.0, 2.0, 4.0};  // playback speed presets

// Adds commands to a registry: add(id, menu, label, help, shortcuts, run[, checked[, enabled]]),
// and add.toggle(..., &flag) for one that flips a flag and shows it checked.
struct CommandAdder {
  CommandRegistry& reg;
  void operator()(const char* id, const char* menu, const char* label, const char* help,
                  std::vector<Shortcut> keys, std::function<void()> run,
                  std::function<bool()> checked = {}, std::function<bool()> enabled = {}) const {
    reg.add({id, menu, label, help, std::move(keys), std::move(run), std::move(checked),
             std::move(enabled)});
  }
  void toggle(const char* id, const char* menu, const char* label, const char* help,
              std::vector<Shortcut> keys, bool* flag) const {
    (*this)(
        id, menu, label, help, std::move(keys), [flag] { *flag = !*flag; },
        [flag] { return *flag; });
  }
};

}  // namespace

void StudioApp::registerCommands() {
  registerFileCommands();
  registerEditCommands();
  registerPlaybackCommands();
  registerSamplesCommands();
  registerTakeCommands();
  registerViewCommands();
  registerHelpCommands();
}

// File: open, export, save the edited clip, screenshot, quit.
void StudioApp::registerFileCommands() {
  const CommandAdder add{commands_};
  const int C = kModCtrl;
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
      "file.save_edit", "File", "Save take or edited clip...",
      "the take as a take file when one is open; else the window with the edited history as BVH",
      {{GLFW_KEY_S, C}},
      [this] {
        if (document_ && document_->take)
          save_take_popup_ = true;
        else
          save_popup_ = true;
      },
      {}, [this] { return document_ != nullptr; });
  add("file.screenshot", "File", "Screenshot", "the viewport as a PNG in the current folder",
      {{GLFW_KEY_P, 0}}, [this] { screenshot(""); });
  add("file.quit", "File", "Quit", "", {{GLFW_KEY_Q, C}}, [this] { quit_ = true; });
}

// Edit: undo, redo and reset of the history edits.
void StudioApp::registerEditCommands() {
  const CommandAdder add{commands_};
  const int C = kModCtrl, S = kModShift;
  // One undo for both kinds of work: a keep clears the history edits, so the edits come after
  // the last keep and are undone first.
  add(
      "edit.undo", "Edit", "Undo", "undo the last history edit, else the last keep of the take",
      {{GLFW_KEY_Z, C}},
      [this] {
        if (editor_.canUndo())
          editor_.undo();
        else
          undoKeep();
      },
      {}, [this] { return editor_.canUndo() || takes_.canUndo(); });
  add(
      "edit.redo", "Edit", "Redo", "redo a history edit, else a keep",
      {{GLFW_KEY_Y, C}, {GLFW_KEY_Z, C | S}},
      [this] {
        if (editor_.canRedo())
          editor_.redo();
        else
          redoKeep();
      },
      {}, [this] { return editor_.canRedo() || takes_.canRedo(); });
  add("edit.reset", "Edit", "Reset all edits", "back to the recorded history", {},
      [this] { editor_.resetAll(); });
}

// Playback: play, step (frames are window frames at 15 fps), jump, speed, loop, go to.
void StudioApp::registerPlaybackCommands() {
  const CommandAdder add{commands_};
  const int C = kModCtrl, S = kModShift;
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
}

// Samples: next / previous / solo 1-9 / all, predict from the cursor, seed, projection,
// cancel, layout.
void StudioApp::registerSamplesCommands() {
  const CommandAdder add{commands_};
  const int C = kModCtrl;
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
        const int asked = document_->predictionStart(window_index_) +
                          static_cast<int>(std::lround(s_.frame)) - (P - 1);
        window_index_ = document_->windowForStart(asked);
        s_.start_frame = document_->predictionStart(window_index_);
        if (s_.start_frame != asked)  // past the clip's end, or a glitch in that history
          logMessage(LogEntry::kWarning, "no history ends at frame " + std::to_string(asked - 1) +
                                             " (the clip has frames 0 to " +
                                             std::to_string(document_->data.clips[0].frames - 1) +
                                             "); predicting from frame " +
                                             std::to_string(s_.start_frame));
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
  add(
      "samples.contacts", "Samples", "Contacts in the projection",
      "keep hands out of the torso and the body above the floor", {},
      [this] { s_.contacts = !s_.contacts; }, [this] { return s_.contacts; });
  add(
      "samples.normalize_size", "Samples", "Body-size normalisation",
      "the network sees the history at its training bodies' size (models with a size reference)",
      {}, [this] { s_.normalize_size = !s_.normalize_size; }, [this] { return s_.normalize_size; });
  add("samples.cancel", "Samples", "Cancel prediction", "", {{GLFW_KEY_ESCAPE, 0}},
      [this] { worker_.cancel(JobKind::kPredict); });
  add("samples.layout", "Samples", "Cycle layout", "overlay, line-up, grid", {{GLFW_KEY_TAB, 0}},
      [this] { s_.layout = SampleLayout((int(s_.layout) + 1) % 3), want_frame_ = true; });
}

// View: what is drawn (toggles), the camera, the panels.
void StudioApp::registerViewCommands() {
  const CommandAdder add{commands_};
  const int C = kModCtrl, S = kModShift;
  add.toggle("view.body", "View", "Bodies", "", {{GLFW_KEY_B, 0}}, &s_.show_body);
  add.toggle("view.markers", "View", "Markers", "hover one for its name", {{GLFW_KEY_M, 0}},
             &s_.show_markers);
  add.toggle("view.skeleton", "View", "Skeletons", "", {{GLFW_KEY_K, 0}}, &s_.show_skeleton);
  add.toggle("view.truth", "View", "Ground truth", "the recorded future as a ghost",
             {{GLFW_KEY_G, S}}, &s_.show_ground_truth);
  add.toggle("view.errors", "View", "Error colours",
             "markers coloured by their distance to the ground truth", {{GLFW_KEY_E, 0}},
             &s_.error_colors);
  add.toggle("view.ghosts", "View", "Ghosts", "onion skin of earlier frames", {{GLFW_KEY_T, 0}},
             &s_.ghosts);
  add.toggle("view.trails", "View", "Trails", "pelvis paths", {{GLFW_KEY_T, S}}, &s_.trails);
  add.toggle("view.ground", "View", "Floor", "", {}, &s_.show_ground);
  add("view.frame", "View", "Frame subject", "", {{GLFW_KEY_F, 0}}, [this] { want_frame_ = true; });
  add.toggle("view.follow", "View", "Follow the body", "the camera tracks the pelvis",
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
  add.toggle("view.presentation", "View", "Presentation preset", "clean background, larger fonts",
             {}, &s_.presentation);
  add(
      "view.hide_ui", "View", "Hide UI", "", {{GLFW_KEY_H, 0}}, [this] { hide_ui_ = !hide_ui_; },
      [this] { return hide_ui_; });
  add.toggle("view.log", "View", "Log panel", "", {{GLFW_KEY_L, C}}, &show_log_);
  add.toggle("view.controls", "View", "Controls panel", "", {{GLFW_KEY_U, 0}}, &show_controls_);
}

// Help: the keyboard and commands window.
void StudioApp::registerHelpCommands() {
  const CommandAdder add{commands_};
  add(
      "help.help", "Help", "Keyboard and commands", "", {{GLFW_KEY_F1, 0}},
      [this] { show_help_ = !show_help_; }, [this] { return show_help_; });
}

// Take: keep the soloed future, undo and redo keeps, save the take (studio_take.cpp).
void StudioApp::registerTakeCommands() {
  const CommandAdder add{commands_};
  const int C = kModCtrl;
  add(
      "take.keep", "Take", "Keep this future",
      "append the soloed future to the take and predict again from its end", {{GLFW_KEY_K, C}},
      [this] { keepShownFuture(); }, {},
      [this] {
        return prediction_ && prediction_->hasBodies() &&
               prediction_->frames_ready == prediction_->frames && document_ &&
               !document_->from_dataset && prediction_key_ == predictionKey();
      });
  add(
      "take.undo", "Take", "Undo keep", "back to the take before the last keep", {},
      [this] { undoKeep(); }, {}, [this] { return takes_.canUndo(); });
  add(
      "take.redo", "Take", "Redo keep", "", {}, [this] { redoKeep(); }, {},
      [this] { return takes_.canRedo(); });
  add(
      "take.save", "Take", "Save take...", "the take as a take file (mojo export reads it)", {},
      [this] { save_take_popup_ = true; }, {},
      [this] { return document_ && document_->take != nullptr; });
}

}  // namespace mojo::app
