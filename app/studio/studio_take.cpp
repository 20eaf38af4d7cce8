// The Studio's take authoring (docs/studio.md, "Make a take"): Keep appends the shown future to
// the take and predicts again from its end; undo and redo step through the keeps; the take is
// saved as a take file and reopened with File > Open; the take bar shows the clip's part and
// every kept future over the start slider.
#include <GLFW/glfw3.h>
#include <imgui.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "app/studio/scene_builder.h"
#include "app/studio/studio_app.h"

namespace mojo::app {

bool StudioApp::keepFuture(int sample) {
  if (!model_ || !document_ || !prediction_) {
    logMessage(LogEntry::kWarning, "keep: nothing predicted yet");
    return false;
  }
  if (document_->from_dataset) {
    logMessage(LogEntry::kWarning, "keep: a take starts from a clip, not a dataset window");
    return false;
  }
  if (!s_.observed_bodies) {
    logMessage(LogEntry::kWarning,
               "keep: turn on 'observed bodies' (the take continues the bodies it kept)");
    return false;
  }
  if (!editor_.edits().empty()) {
    logMessage(LogEntry::kWarning, "keep: the history is edited; save or reset the edit first");
    return false;
  }
  if (prediction_key_ != predictionKey() || prediction_->frames_ready < prediction_->frames) {
    logMessage(LogEntry::kWarning, "keep: the prediction of the current state is still running");
    return false;
  }
  if (sample < 0 || sample >= prediction_->samples) {
    logMessage(LogEntry::kWarning, "keep: no sample " + std::to_string(sample + 1));
    return false;
  }
  auto kept =
      keptTake(*document_, window_index_, *model_, *prediction_, sample, prediction_->options.seed);
  if (!kept.ok()) {
    logMessage(LogEntry::kError, kept.error().message());
    return false;
  }
  if (takes_.empty()) clip_document_ = document_;
  const int seam = document_->predictionStart(window_index_);
  auto take = std::make_shared<const engine::Take>(std::move(*kept));
  takes_.push(take);
  showTake(take);
  char line[256];
  std::snprintf(line, sizeof line,
                "kept sample %d from frame %d: the take is %d frames (%.1f s), %zu kept futures",
                sample + 1, seam, take->frames(), take->frames() / take->fps, take->seams.size());
  logMessage(LogEntry::kInfo, line);
  return true;
}

void StudioApp::keepShownFuture() {
  if (!prediction_) return logMessage(LogEntry::kWarning, "keep: nothing predicted yet");
  if (s_.solo == 0 && prediction_->samples > 1)
    return logMessage(LogEntry::kWarning,
                      "keep: solo the future to keep first (1-9, PageUp/PageDown or a row of the "
                      "metrics table)");
  keepFuture(s_.solo > 0 ? s_.solo - 1 : 0);
}

// The take (or, null, the clip it started from) as the document, predicting from its end.
void StudioApp::showTake(std::shared_ptr<const engine::Take> take) {
  std::shared_ptr<const ClipDocument> doc = clip_document_;
  if (take) {
    auto made = ClipDocument::fromTake(
        take,
        take == takes_.current() && document_ && document_->take ? document_->path : std::string(),
        *model_);
    if (!made.ok()) return logMessage(LogEntry::kError, made.error().message());
    doc = *made;
  }
  if (!doc) return;
  document_ = doc;
  window_index_ = take ? document_->numWindows() - 1 : document_->windowForStart(s_.start_frame);
  s_.start_frame = document_->predictionStart(window_index_);
  s_.frame = document_->pastFrames() - 1;
  s_.solo = 0;
  editor_ = HistoryEditor();
  prediction_.reset();
  meshes_dirty_ = true;
}

void StudioApp::undoKeep() {
  if (!takes_.undo()) return logMessage(LogEntry::kInfo, "take: nothing to undo");
  showTake(takes_.current());
  logMessage(LogEntry::kInfo,
             takes_.current()
                 ? "take: undid a keep (" + std::to_string(takes_.current()->frames()) + " frames)"
                 : "take: undid the first keep (the clip again)");
}

void StudioApp::redoKeep() {
  if (!takes_.redo()) return logMessage(LogEntry::kInfo, "take: nothing to redo");
  showTake(takes_.current());
  logMessage(LogEntry::kInfo,
             "take: redid a keep (" + std::to_string(takes_.current()->frames()) + " frames)");
}

bool StudioApp::saveTake(const std::string& path) {
  const auto take = document_ ? document_->take : nullptr;
  if (!take) {
    logMessage(LogEntry::kWarning, "save take: no take yet (keep a future first: Ctrl+K)");
    return false;
  }
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) {
    logMessage(LogEntry::kWarning, "save take: " + path + " exists; not overwritten");
    return false;
  }
  if (auto st = engine::writeTake(*take, path); !st.ok()) {
    logMessage(LogEntry::kError, "save take: " + st.error().message());
    return false;
  }
  logMessage(LogEntry::kInfo, "save take: wrote " + path + " (" + std::to_string(take->frames()) +
                                  " frames, " + std::to_string(take->seams.size()) +
                                  " kept futures)");
  return true;
}

// The whole take under the start slider: the clip's frames (grey), each kept future (its own
// colour), the current prediction's window (outlined); a click sets the start frame there.
void StudioApp::drawTakeBar() {
  const auto take = document_ ? document_->take : nullptr;
  if (!take) return;
  const int T = take->frames();
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  const float w = std::max(50.0f, ImGui::GetContentRegionAvail().x), h = 14;
  ImGui::InvisibleButton("take bar", ImVec2(w, h));
  ImDrawList* dl = ImGui::GetWindowDrawList();
  auto x = [&](int f) { return p0.x + w * float(f) / float(T); };
  dl->AddRectFilled(p0, ImVec2(x(take->source_frames), p0.y + h), IM_COL32(150, 150, 160, 255));
  for (std::size_t i = 0; i < take->seams.size(); ++i) {
    const int a = take->seams[i];
    const int b = i + 1 < take->seams.size() ? take->seams[i + 1] : T;
    const Rgba c = sampleColor(static_cast<int>(i));
    dl->AddRectFilled(ImVec2(x(a), p0.y), ImVec2(x(b), p0.y + h),
                      IM_COL32(int(255 * c[0]), int(255 * c[1]), int(255 * c[2]), 255));
    dl->AddLine(ImVec2(x(a), p0.y - 2), ImVec2(x(a), p0.y + h + 2), IM_COL32(20, 20, 20, 255));
  }
  const int start = document_->predictionStart(window_index_);
  dl->AddRect(ImVec2(x(start - document_->pastFrames()), p0.y - 1),
              ImVec2(x(std::min(T, start + document_->windowFrames() - document_->pastFrames())),
                     p0.y + h + 1),
              IM_COL32(255, 255, 255, 255), 0, 0, 2);
  if (ImGui::IsItemClicked()) {
    const int f = static_cast<int>((ImGui::GetIO().MousePos.x - p0.x) / w * T + 0.5f);
    window_index_ = document_->windowForStart(f);
    s_.start_frame = document_->predictionStart(window_index_);
    meshes_dirty_ = true;
  }
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip(
        "grey: the clip; colours: the kept futures (a line at each seam); white: the shown "
        "window. Click: predict from there (Keep then replaces what followed)");
  ImGui::TextDisabled("Ctrl+K keep the soloed future, Ctrl+Z undo");
}

}  // namespace mojo::app
