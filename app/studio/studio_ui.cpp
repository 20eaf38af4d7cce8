// The Studio's Dear ImGui panels, drawn in this order every frame: the menus (from the command
// registry), the Controls panel (ui_controls.cpp), the timeline and status bar
// (ui_timeline.cpp), the log, the help window, the popups (open, export, save, go to frame) and
// the toast (studio_export_dialog.cpp).
#include <imgui.h>

#include <algorithm>
#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <functional>

#include "app/studio/studio_app.h"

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

// A modal asking for a path (pre-filled with `hint` when it opens); OK or Enter calls `ok`.
void pathPopup(const char* title, bool* flag, const char* hint, char* buffer,
               std::size_t buffer_size, const std::function<void(const std::string&)>& ok) {
  if (*flag) {
    ImGui::OpenPopup(title);
    *flag = false;
    std::snprintf(buffer, buffer_size, "%s", hint);
  }
  if (!ImGui::BeginPopupModal(title, nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
  ImGui::SetNextItemWidth(480);
  if (ImGui::IsWindowAppearing()) ImGui::SetKeyboardFocusHere();
  const bool enter =
      ImGui::InputText("path", buffer, buffer_size, ImGuiInputTextFlags_EnterReturnsTrue);
  if (ImGui::Button("OK") || enter) {
    ok(buffer);
    ImGui::CloseCurrentPopup();
  }
  ImGui::SameLine();
  if (ImGui::Button("Cancel")) ImGui::CloseCurrentPopup();
  ImGui::EndPopup();
}

}  // namespace

void StudioApp::drawUi(int width, int height) {
  if (hide_ui_) {
    free_view_ = {0.0f, 0.0f, float(width), float(height)};
    if (!hovered_marker_.empty()) ImGui::SetTooltip("%s", hovered_marker_.c_str());
    return;
  }
  const ImGuiIO& io = ImGui::GetIO();
  UiLayout layout;
  layout.menu_h = drawMenuBar();
  layout.panel_w = 330.0f * io.FontGlobalScale;
  layout.bottom_h = 118.0f * io.FontGlobalScale;
  // The part of the window the panels leave to the bodies (F and the views centre there).
  free_view_ = {0.0f, layout.menu_h, float(width), float(height) - layout.bottom_h};
  if (show_controls_) drawControlsPanel(width, height, layout);
  drawTimeline(width, height, layout);
  if (show_log_) drawLogPanel(width, height, layout);
  if (show_help_) drawHelpWindow();
  drawPopups();
  if (!hovered_marker_.empty()) ImGui::SetTooltip("%s", hovered_marker_.c_str());
  drawToast(width);
}

// The main menu bar, one menu per registry menu; returns its height, pixels (0 when not drawn).
float StudioApp::drawMenuBar() {
  float menu_h = 0;
  if (!ImGui::BeginMainMenuBar()) return menu_h;
  for (const auto& menu : commands_.menus()) {
    if (ImGui::BeginMenu(menu.c_str())) {
      menuFromRegistry(commands_, menu);
      ImGui::EndMenu();
    }
  }
  menu_h = ImGui::GetWindowSize().y;
  ImGui::EndMainMenuBar();
  return menu_h;
}

// The log beside the timeline: errors red, warnings amber, repeats counted.
void StudioApp::drawLogPanel(int width, int height, const UiLayout& layout) {
  ImGui::SetNextWindowPos(ImVec2(float(width) * 0.62f, float(height) - layout.bottom_h),
                          ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(float(width) * 0.38f, layout.bottom_h), ImGuiCond_Always);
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

// Every command of every menu with its shortcuts and help, and the mouse bindings.
void StudioApp::drawHelpWindow() {
  ImGui::SetNextWindowSize(ImVec2(620, 520), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowBgAlpha(1.0f);  // readable over the bodies
  ImGui::Begin("Help: commands and shortcuts", &show_help_);
  for (const auto& menu : commands_.menus()) {
    if (!ImGui::CollapsingHeader(menu.c_str(), ImGuiTreeNodeFlags_DefaultOpen)) continue;
    if (!ImGui::BeginTable(menu.c_str(), 3, ImGuiTableFlags_RowBg)) continue;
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
  ImGui::TextDisabled("Mouse: left drag orbits, right or middle drag pans, the wheel zooms.");
  ImGui::End();
}

// Popups: open, export, save, go to frame (each opened by its flag, set by a command).
void StudioApp::drawPopups() {
  const std::size_t size = sizeof path_buffer_;
  pathPopup("Open clip", &open_popup_, s_.clip.c_str(), path_buffer_, size,
            [this](const std::string& p) { openClip(p); });
  drawExportDialog();
  pathPopup("Save edited clip", &save_popup_, "mojo-edited.bvh", path_buffer_, size,
            [this](const std::string& p) {
              if (std::filesystem::exists(p))
                logMessage(LogEntry::kWarning,
                           "save: " + p + " exists; not overwritten (choose another name)");
              else
                saveEditedClip(p);
            });
  pathPopup("Save take", &save_take_popup_, "mojo-take.npz", path_buffer_, size,
            [this](const std::string& p) { saveTake(p); });
  drawGotoFramePopup();
}

// Go to a window frame (0..T-1, 15 fps); pauses playback.
void StudioApp::drawGotoFramePopup() {
  if (goto_popup_) {
    ImGui::OpenPopup("Go to frame");
    goto_popup_ = false;
  }
  if (!ImGui::BeginPopupModal("Go to frame", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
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

}  // namespace mojo::app
