// The Studio's Dear ImGui panels: menus (from the command registry), prediction controls, view
// options, history editing, metrics, the timeline, the status bar, the log and the help window.
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>

#include "app/studio/studio_app.h"
#include "app/studio/studio_export.h"
#include "engine/metrics/prediction_metrics.h"

namespace mojo::app {
namespace {

void menuFromRegistry(const CommandRegistry& reg, const std::string& menu) {
  for (const auto& c : reg.commands()) {
    if (c.menu != menu) continue;
    const std::string keys =
        c.shortcuts.empty() ? "" : CommandRegistry::shortcutText(c.shortcuts[0]);
    const bool enabled = !c.enabled || c.enabled();
    const bool checked = c.checked && c.checked();
    if (ImGui::MenuItem(c.label.c_str(), keys.empty() ? nullptr : keys.c_str(), checked, enabled))
      reg.run(c.id);
    if (!c.help.empty() && ImGui::IsItemHovered()) ImGui::SetTooltip("%s", c.help.c_str());
  }
}

// A checkbox bound to a registry toggle, its shortcut in the label (studio-ux: shortcut text in
// checkbox labels).
void toggleBox(const CommandRegistry& reg, const char* id) {
  const StudioCommand* c = reg.find(id);
  if (!c || !c->checked) return;
  bool v = c->checked();
  const std::string keys = reg.shortcutText(id);
  const std::string label = c->label + (keys.empty() ? "" : "  (" + keys + ")");
  if (ImGui::Checkbox(label.c_str(), &v)) reg.run(id);
  if (!c->help.empty() && ImGui::IsItemHovered()) ImGui::SetTooltip("%s", c->help.c_str());
}

}  // namespace

void StudioApp::drawUi(int width, int height) {
  if (hide_ui_) {
    free_view_ = {0.0f, 0.0f, float(width), float(height)};
    if (!hovered_marker_.empty()) ImGui::SetTooltip("%s", hovered_marker_.c_str());
    return;
  }
  const ImGuiIO& io = ImGui::GetIO();
  float menu_h = 0;
  if (ImGui::BeginMainMenuBar()) {
    for (const auto& menu : commands_.menus()) {
      if (ImGui::BeginMenu(menu.c_str())) {
        menuFromRegistry(commands_, menu);
        ImGui::EndMenu();
      }
    }
    menu_h = ImGui::GetWindowSize().y;
    ImGui::EndMainMenuBar();
  }
  const float panel_w = 330.0f * io.FontGlobalScale;
  const float bottom_h = 118.0f * io.FontGlobalScale;
  // The part of the window the panels leave to the bodies (F and the views centre there).
  free_view_ = {0.0f, menu_h, float(width), float(height) - bottom_h};

  // Controls: prediction, view, edit, metrics.
  if (show_controls_) {
    ImGui::SetNextWindowPos(ImVec2(0, menu_h), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(panel_w, float(height) - menu_h - bottom_h),
                             ImGuiCond_FirstUseEver);
    ImGui::Begin("Controls", &show_controls_);
    if (ImGui::GetWindowPos().x < 0.25f * float(width))  // docked at the left edge
      free_view_[0] = std::max(free_view_[0], ImGui::GetWindowPos().x + ImGui::GetWindowSize().x);
    if (ImGui::CollapsingHeader("Prediction", ImGuiTreeNodeFlags_DefaultOpen)) {
      if (document_) {
        ImGui::TextWrapped("%s", document_->summary.c_str());
        if (document_->from_dataset) {
          int w = window_index_;
          if (ImGui::SliderInt("window", &w, 0, document_->numWindows() - 1)) {
            window_index_ = w, s_.window = w, meshes_dirty_ = true, editor_ = HistoryEditor();
          }
        } else {
          int start = s_.start_frame;
          const int lo = document_->predictionStart(0),
                    hi = document_->predictionStart(document_->numWindows() - 1);
          if (ImGui::SliderInt("start frame", &start, lo, hi)) {
            s_.start_frame = start;
            window_index_ = document_->windowForStart(start);
            meshes_dirty_ = true;
          }
          if (ImGui::IsItemHovered())
            ImGui::SetTooltip("the first predicted frame of the clip (15 fps)");
        }
      } else {
        ImGui::TextDisabled(model_ ? "no clip: File > Open (Ctrl+O) or drop a file"
                                   : "loading the model...");
      }
      ImGui::SliderInt("samples K", &s_.samples, 1, 50);
      s_.solo = std::min(s_.solo, s_.samples);
      bool model_bands = s_.bands < 0;
      if (ImGui::Checkbox("model's L", &model_bands))
        s_.bands = model_bands ? -1 : (model_ ? model_->info().dlow_bands : 9);
      if (!model_bands)
        ImGui::SliderInt("bands L", &s_.bands, 0, 45);
      else if (model_)
        ImGui::Text("bands L = %d (the model's)", model_->info().dlow_bands);
      ImGui::Checkbox("DLow sampling", &s_.dlow);
      toggleBox(commands_, "samples.projection");
      ImGui::InputInt("seed", &s_.seed);
      s_.seed = std::max(0, s_.seed);
      ImGui::SameLine();
      if (ImGui::Button("new")) commands_.run("samples.reseed");
      if (!progress_what_.empty()) {
        const float f = progress_steps_ > 0 ? float(progress_step_) / progress_steps_ : 0.0f;
        char label[128];
        std::snprintf(label, sizeof label, "%s %d/%d", progress_what_.c_str(), progress_step_,
                      progress_steps_);
        ImGui::ProgressBar(f, ImVec2(-60, 0), label);
        ImGui::SameLine();
        if (ImGui::Button("cancel")) commands_.run("samples.cancel");
      } else if (prediction_) {
        ImGui::Text("%d futures in %.2f s (fitting %.2f s)", prediction_->samples, predict_seconds_,
                    prediction_->seconds_fitting);
      }
    }
    if (ImGui::CollapsingHeader("View", ImGuiTreeNodeFlags_DefaultOpen)) {
      int layout = int(s_.layout);
      bool changed = ImGui::RadioButton("overlay", &layout, 0);
      ImGui::SameLine();
      changed |= ImGui::RadioButton("line-up", &layout, 1);
      ImGui::SameLine();
      changed |= ImGui::RadioButton("grid", &layout, 2);
      if (changed) {
        s_.layout = SampleLayout(layout);
        want_frame_ = true;
      }
      ImGui::SliderInt("solo (0 = all)", &s_.solo, 0, s_.samples);
      for (const char* id :
           {"view.body", "view.markers", "view.skeleton", "view.truth", "view.errors",
            "view.ghosts", "view.trails", "view.ground", "view.follow", "view.ortho"})
        toggleBox(commands_, id);
      ImGui::Checkbox("observed body during the prediction", &s_.show_history);
      if (s_.ghosts) {
        ImGui::SliderInt("ghosts", &s_.ghost_count, 1, 10);
        ImGui::SliderInt("ghost step", &s_.ghost_step, 1, 15);
      }
      ImGui::SliderFloat("overlay opacity", &s_.overlay_alpha, 0.05f, 1.0f);
      ImGui::SliderFloat("spacing (m)", &s_.spacing, 0.3f, 3.0f);
      if (ImGui::Button("frame (F)")) commands_.run("view.frame");
      ImGui::SameLine();
      if (ImGui::Button("front")) commands_.run("view.front");
      ImGui::SameLine();
      if (ImGui::Button("side")) commands_.run("view.side");
      ImGui::SameLine();
      if (ImGui::Button("top")) commands_.run("view.top");
      if (ImGui::Button("copy camera")) commands_.run("view.copy_camera");
      ImGui::SameLine();
      if (ImGui::Button("paste camera")) commands_.run("view.paste_camera");
      ImGui::Checkbox("presentation preset", &s_.presentation);
    }
    if (ImGui::CollapsingHeader("Edit history") && document_ && model_) {
      const auto& names = model_->body.arrays().joint_names;
      const int J = std::min<int>(22, model_->body.numJoints());
      edit_joint_ = std::clamp(edit_joint_, 1, J - 1);
      if (ImGui::BeginCombo("joint", names[edit_joint_].c_str())) {
        for (int j = 1; j < J; ++j)
          if (ImGui::Selectable(names[j].c_str(), j == edit_joint_)) edit_joint_ = j;
        ImGui::EndCombo();
      }
      auto it = editor_.edits().offsets.find(edit_joint_);
      float e[3] = {0, 0, 0};
      if (it != editor_.edits().offsets.end())
        for (int a = 0; a < 3; ++a) e[a] = float(it->second[a]);
      const char* axes[] = {"rotate X", "rotate Y", "rotate Z"};
      for (int a = 0; a < 3; ++a) {
        if (ImGui::SliderFloat(axes[a], &e[a], -120.0f, 120.0f, "%.0f deg"))
          editor_.set(edit_joint_, a, e[a]);
        if (ImGui::IsItemDeactivatedAfterEdit()) editor_.commit();
      }
      if (ImGui::Button("reset joint")) editor_.resetJoint(edit_joint_);
      ImGui::SameLine();
      if (ImGui::Button("reset all")) editor_.resetAll();
      ImGui::SameLine();
      ImGui::BeginDisabled(!editor_.canUndo());
      if (ImGui::Button("undo")) editor_.undo();
      ImGui::EndDisabled();
      ImGui::SameLine();
      ImGui::BeginDisabled(!editor_.canRedo());
      if (ImGui::Button("redo")) editor_.redo();
      ImGui::EndDisabled();
      ImGui::TextDisabled(
          "edits apply to all 15 observed frames;\nthe prediction re-runs from the edit");
      if (ImGui::Button("save edited clip... (Ctrl+S)")) save_popup_ = true;
    }
    if (ImGui::CollapsingHeader("Metrics", ImGuiTreeNodeFlags_DefaultOpen) && prediction_ &&
        document_ && prediction_->frames_ready == prediction_->frames) {
      // Computed once per prediction (K = 50: 1,225 sequence pairs), not every frame.
      const int K = prediction_->samples, F = prediction_->frames, D = prediction_->markers * 3;
      if (metrics_for_ != prediction_.get() || metrics_window_ != window_index_) {
        const auto truth = document_->truth(window_index_);
        metrics_valid_ = static_cast<int>(truth.size()) == F * D;
        if (metrics_valid_) {
          metrics_ =
              engine::sampleSetMetrics(prediction_->marker_positions.data(), truth.data(), K, F, D);
          engine::perSampleErrors(prediction_->marker_positions.data(), truth.data(), K, F, D,
                                  &metrics_ade_, &metrics_fde_);
        }
        metrics_for_ = prediction_.get(), metrics_window_ = window_index_;
      }
      if (metrics_valid_) {
        const auto& m = metrics_;
        const auto& ade = metrics_ade_;
        const auto& fde = metrics_fde_;
        ImGui::Text("diversity %.3f   ADE %.3f   FDE %.3f", m.diversity, m.ade, m.fde);
        if (ImGui::IsItemHovered())
          ImGui::SetTooltip(
              "metres over all markers (docs/method.md section 7); against the recorded future");
        if (ImGui::BeginTable("per sample", 4, ImGuiTableFlags_ScrollY | ImGuiTableFlags_RowBg,
                              ImVec2(0, 140 * io.FontGlobalScale))) {
          ImGui::TableSetupColumn("sample");
          ImGui::TableSetupColumn("ADE");
          ImGui::TableSetupColumn("FDE");
          ImGui::TableSetupColumn("fit mm");
          ImGui::TableHeadersRow();
          for (int k = 0; k < K; ++k) {
            ImGui::TableNextRow();
            ImGui::TableNextColumn();
            char label[32];
            std::snprintf(label, sizeof label, "%d", k + 1);
            if (ImGui::Selectable(label, s_.solo == k + 1, ImGuiSelectableFlags_SpanAllColumns))
              s_.solo = s_.solo == k + 1 ? 0 : k + 1;
            ImGui::TableNextColumn();
            ImGui::Text("%.3f", ade[k]);
            ImGui::TableNextColumn();
            ImGui::Text("%.3f", fde[k]);
            ImGui::TableNextColumn();
            if (!prediction_->residuals.empty()) {
              double sum = 0;
              for (int f = 0; f < F; ++f)
                sum += prediction_->residuals[static_cast<std::size_t>(k) * F + f];
              ImGui::Text("%.1f%s", 1e3 * sum / F,
                          prediction_->sample_errors[k].empty() ? "" : " !");
              if (!prediction_->sample_errors[k].empty() && ImGui::IsItemHovered())
                ImGui::SetTooltip("%s", prediction_->sample_errors[k].c_str());
            }
          }
          ImGui::EndTable();
        }
      }
    }
    ImGui::End();
  }

  // Timeline and status bar.
  ImGui::SetNextWindowPos(ImVec2(0, float(height) - bottom_h), ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(float(width) * (show_log_ ? 0.62f : 1.0f), bottom_h),
                           ImGuiCond_Always);
  ImGui::Begin("Timeline", nullptr,
               ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoMove);
  {
    const int T = document_ ? document_->windowFrames() : 60,
              P = document_ ? document_->pastFrames() : 15;
    if (ImGui::Button(s_.playing ? "pause" : "play")) commands_.run("play.toggle");
    ImGui::SameLine();
    ImGui::Text("speed %.2gx", s_.speed);
    ImGui::SameLine();
    ImGui::Text("loop %s", loopModeName(s_.loop));
    ImGui::SameLine();
    const double sec = (s_.frame - (P - 1)) / 15.0;
    ImGui::Text("  frame %.1f / %d  (%s %+.2f s)", s_.frame, T - 1,
                s_.frame < P ? "history" : "future", sec);
    // The bar: history shaded, boundary marked, the frames computed so far, the play head.
    const ImVec2 p0 = ImGui::GetCursorScreenPos();
    const float bar_w = ImGui::GetContentRegionAvail().x, bar_h = 26.0f * io.FontGlobalScale;
    ImGui::InvisibleButton("timeline", ImVec2(bar_w, bar_h));
    if (ImGui::IsItemActive()) {
      s_.playing = false;
      s_.frame = std::clamp(double(io.MousePos.x - p0.x) / bar_w * (T - 1), 0.0, double(T - 1));
    }
    ImDrawList* dl = ImGui::GetWindowDrawList();
    auto xOf = [&](double f) { return p0.x + float(f / (T - 1)) * bar_w; };
    dl->AddRectFilled(p0, ImVec2(p0.x + bar_w, p0.y + bar_h), IM_COL32(40, 42, 48, 255), 3.0f);
    dl->AddRectFilled(p0, ImVec2(xOf(P - 1), p0.y + bar_h), IM_COL32(80, 90, 110, 255), 3.0f);
    if (prediction_) {
      const double ready = P - 1 + prediction_->frames_ready;
      dl->AddRectFilled(ImVec2(xOf(P - 1), p0.y + bar_h - 5),
                        ImVec2(xOf(std::min<double>(ready, T - 1)), p0.y + bar_h),
                        IM_COL32(90, 170, 110, 255));
    }
    for (int f = 0; f < T; f += 5)
      dl->AddLine(ImVec2(xOf(f), p0.y + bar_h - 8), ImVec2(xOf(f), p0.y + bar_h),
                  IM_COL32(150, 150, 160, 255));
    dl->AddLine(ImVec2(xOf(P - 1), p0.y - 2), ImVec2(xOf(P - 1), p0.y + bar_h + 2),
                IM_COL32(255, 200, 60, 255), 2.0f);
    dl->AddText(ImVec2(xOf(P - 1) + 4, p0.y + 2), IM_COL32(255, 200, 60, 255), "prediction");
    dl->AddTriangleFilled(ImVec2(xOf(s_.frame) - 6, p0.y), ImVec2(xOf(s_.frame) + 6, p0.y),
                          ImVec2(xOf(s_.frame), p0.y + 10), IM_COL32(255, 255, 255, 255));
    dl->AddLine(ImVec2(xOf(s_.frame), p0.y), ImVec2(xOf(s_.frame), p0.y + bar_h),
                IM_COL32(255, 255, 255, 255), 2.0f);
    // Status bar.
    ImGui::Text(
        "%s | %.0f fps | %s%s", s_.playing ? "playing" : "paused", fps_measured_,
        prediction_
            ? ("inference " + std::to_string(prediction_->seconds_network).substr(0, 4) +
               " s, fitting " + std::to_string(prediction_->seconds_fitting).substr(0, 4) + " s")
                  .c_str()
            : "no prediction",
        worker_.busy() ? " | working" : "");
  }
  ImGui::End();

  if (show_log_) {
    ImGui::SetNextWindowPos(ImVec2(float(width) * 0.62f, float(height) - bottom_h),
                            ImGuiCond_Always);
    ImGui::SetNextWindowSize(ImVec2(float(width) * 0.38f, bottom_h), ImGuiCond_Always);
    ImGui::Begin("Log", &show_log_, ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoMove);
    for (const auto& e : log_) {
      const ImVec4 col = e.level == LogEntry::kError     ? ImVec4(1.0f, 0.45f, 0.4f, 1)
                         : e.level == LogEntry::kWarning ? ImVec4(1.0f, 0.8f, 0.3f, 1)
                                                         : ImVec4(0.8f, 0.82f, 0.86f, 1);
      // Wrapped: long messages (paths, refusals) are read whole.
      ImGui::PushStyleColor(ImGuiCol_Text, col);
      if (e.repeats > 1)
        ImGui::TextWrapped("%s (x%d)", e.text.c_str(), e.repeats);
      else
        ImGui::TextWrapped("%s", e.text.c_str());
      ImGui::PopStyleColor();
    }
    if (ImGui::GetScrollY() >= ImGui::GetScrollMaxY() - 1) ImGui::SetScrollHereY(1.0f);
    ImGui::End();
  }

  if (show_help_) {
    ImGui::SetNextWindowSize(ImVec2(620, 520), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowBgAlpha(1.0f);  // readable over the bodies
    ImGui::Begin("Help: commands and shortcuts", &show_help_);
    for (const auto& menu : commands_.menus()) {
      if (!ImGui::CollapsingHeader(menu.c_str(), ImGuiTreeNodeFlags_DefaultOpen)) continue;
      if (ImGui::BeginTable(menu.c_str(), 3, ImGuiTableFlags_RowBg)) {
        for (const auto& c : commands_.commands()) {
          if (c.menu != menu) continue;
          ImGui::TableNextRow();
          ImGui::TableNextColumn();
          ImGui::TextUnformatted(c.label.c_str());
          ImGui::TableNextColumn();
          std::string keys;
          for (const auto& k : c.shortcuts)
            keys += (keys.empty() ? "" : ", ") + CommandRegistry::shortcutText(k);
          ImGui::TextUnformatted(keys.c_str());
          ImGui::TableNextColumn();
          ImGui::TextUnformatted(c.help.c_str());
        }
        ImGui::EndTable();
      }
    }
    ImGui::TextDisabled("Mouse: left drag orbits, right or middle drag pans, the wheel zooms.");
    ImGui::End();
  }

  // Popups: open, go to frame, export, save.
  auto pathPopup = [&](const char* title, bool* flag, const char* hint,
                       const std::function<void(const std::string&)>& ok) {
    if (*flag) {
      ImGui::OpenPopup(title);
      *flag = false;
      std::snprintf(path_buffer_, sizeof path_buffer_, "%s", hint);
    }
    if (ImGui::BeginPopupModal(title, nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
      ImGui::SetNextItemWidth(480);
      if (ImGui::IsWindowAppearing()) ImGui::SetKeyboardFocusHere();
      const bool enter = ImGui::InputText("path", path_buffer_, sizeof path_buffer_,
                                          ImGuiInputTextFlags_EnterReturnsTrue);
      if (ImGui::Button("OK") || enter) {
        ok(path_buffer_);
        ImGui::CloseCurrentPopup();
      }
      ImGui::SameLine();
      if (ImGui::Button("Cancel")) ImGui::CloseCurrentPopup();
      ImGui::EndPopup();
    }
  };
  pathPopup("Open clip", &open_popup_, s_.clip.c_str(),
            [this](const std::string& p) { openClip(p); });
  drawExportDialog();
  pathPopup("Save edited clip", &save_popup_, "mojo-edited.bvh", [this](const std::string& p) {
    if (std::filesystem::exists(p))
      logMessage(LogEntry::kWarning,
                 "save: " + p + " exists; not overwritten (choose another name)");
    else
      saveEditedClip(p);
  });
  if (goto_popup_) {
    ImGui::OpenPopup("Go to frame");
    goto_popup_ = false;
  }
  if (ImGui::BeginPopupModal("Go to frame", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    if (ImGui::IsWindowAppearing()) ImGui::SetKeyboardFocusHere();
    const bool enter =
        ImGui::InputInt("frame", &goto_frame_, 1, 5, ImGuiInputTextFlags_EnterReturnsTrue);
    if (ImGui::Button("Go") || enter) {
      s_.frame = std::clamp(goto_frame_, 0, (document_ ? document_->windowFrames() : 60) - 1);
      s_.playing = false;
      ImGui::CloseCurrentPopup();
    }
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
  }
  if (!hovered_marker_.empty()) ImGui::SetTooltip("%s", hovered_marker_.c_str());
  drawToast(width);
}

}  // namespace mojo::app
