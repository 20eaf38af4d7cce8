// The Studio's Export dialog (Ctrl+E): format (glTF, BVH of one sample, video, filmstrip),
// glTF layout, the BVH's sample, "face +Z", and a file name that does not exist yet (renewed
// whenever a choice changes until the name is edited by hand). Also the toast: the last
// warning or error over the viewport for a few seconds, wrapped.
#include <imgui.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "app/studio/studio_app.h"

namespace mojo::app {

void StudioApp::drawExportDialog() {
  static bool name_edited = false;
  auto renewName = [&] {
    export_request_.path = uniqueExportPath("", s_, export_request_);
    std::snprintf(path_buffer_, sizeof path_buffer_, "%s", export_request_.path.c_str());
    name_edited = false;
  };
  if (export_popup_) {
    export_popup_ = false;
    ImGui::OpenPopup("Export");
    export_request_.layout = s_.layout == SampleLayout::kOverlay
                                 ? engine::GltfLayout::kAnimationPerSample
                                 : engine::GltfLayout::kSideBySide;
    export_request_.sample = s_.solo > 0 ? s_.solo : std::max(1, export_request_.sample);
    renewName();
  }
  if (!ImGui::BeginPopupModal("Export", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
  bool changed = false;
  const int samples = prediction_ ? prediction_->samples : s_.samples;
  int format = static_cast<int>(export_request_.format);
  const char* formats[] = {
      exportFormatLabel(ExportFormat::kGltf), exportFormatLabel(ExportFormat::kBvh),
      exportFormatLabel(ExportFormat::kVideo), exportFormatLabel(ExportFormat::kFilmstrip)};
  ImGui::SetNextItemWidth(260);
  if (ImGui::Combo("format", &format, formats, 4)) {
    export_request_.format = static_cast<ExportFormat>(format);
    changed = true;
  }
  if (export_request_.format == ExportFormat::kGltf) {
    int layout = static_cast<int>(export_request_.layout);
    changed |= ImGui::RadioButton("an animation per sample", &layout, 0);
    ImGui::SameLine();
    changed |= ImGui::RadioButton("side by side", &layout, 1);
    export_request_.layout = static_cast<engine::GltfLayout>(layout);
  }
  if (export_request_.format == ExportFormat::kBvh) {
    ImGui::SetNextItemWidth(120);
    changed |= ImGui::SliderInt("sample", &export_request_.sample, 1, std::max(1, samples));
    export_request_.sample = std::clamp(export_request_.sample, 1, std::max(1, samples));
  }
  if (export_request_.format == ExportFormat::kGltf || export_request_.format == ExportFormat::kBvh)
    ImGui::Checkbox("face +Z (the last observed body at the origin)", &export_request_.face_z);
  else
    ImGui::TextDisabled("renders the current view settings (predicts again with the same seed)");
  if (changed && !name_edited) renewName();
  ImGui::SetNextItemWidth(480);
  if (ImGui::IsWindowAppearing()) ImGui::SetKeyboardFocusHere();
  const bool enter = ImGui::InputText("file", path_buffer_, sizeof path_buffer_,
                                      ImGuiInputTextFlags_EnterReturnsTrue);
  if (ImGui::IsItemEdited()) name_edited = true;
  const bool exists = std::filesystem::exists(path_buffer_);
  if (exists) ImGui::TextColored(ImVec4(1.0f, 0.8f, 0.3f, 1), "exists: choose another name");
  ImGui::BeginDisabled(exists || !prediction_);
  if (ImGui::Button("Export") || (enter && !exists && prediction_)) {
    export_request_.path = path_buffer_;
    startExport(export_request_);
    ImGui::CloseCurrentPopup();
  }
  ImGui::EndDisabled();
  ImGui::SameLine();
  if (ImGui::Button("Cancel")) ImGui::CloseCurrentPopup();
  ImGui::EndPopup();
}

void StudioApp::drawToast(int width) {
  const double now =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (toast_.text.empty() || now - toast_.time > 6.0) return;
  const float w = std::min(560.0f, float(width) * 0.6f);
  ImGui::SetNextWindowPos(ImVec2(0.5f * float(width), 34.0f), ImGuiCond_Always, ImVec2(0.5f, 0));
  ImGui::SetNextWindowSize(ImVec2(w, 0), ImGuiCond_Always);
  ImGui::SetNextWindowBgAlpha(0.95f);
  ImGui::Begin("##toast", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove |
                   ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoFocusOnAppearing |
                   ImGuiWindowFlags_NoNav | ImGuiWindowFlags_AlwaysAutoResize);
  const ImVec4 col =
      toast_.level == LogEntry::kError ? ImVec4(1.0f, 0.45f, 0.4f, 1) : ImVec4(1.0f, 0.8f, 0.3f, 1);
  ImGui::PushStyleColor(ImGuiCol_Text, col);
  ImGui::PushTextWrapPos(w - 16);
  ImGui::TextUnformatted(toast_.text.c_str());
  ImGui::PopTextWrapPos();
  ImGui::PopStyleColor();
  if (ImGui::IsWindowHovered() && ImGui::IsMouseClicked(0)) toast_.text.clear();
  ImGui::End();
}

}  // namespace mojo::app
