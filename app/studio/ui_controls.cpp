// The Studio's Controls panel (docked at the left): the prediction's inputs (window or start
// frame, K, L, DLow, projection, seed, progress), the view options, history editing and the
// metrics readout with its per-sample table.
#include <imgui.h>

#include <algorithm>
#include <cstdio>

#include "app/studio/studio_app.h"
#include "engine/body/smpl_skeleton.h"
#include "engine/metrics/prediction_metrics.h"

namespace mojo::app {
namespace {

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

void StudioApp::drawControlsPanel(int width, int height, const UiLayout& layout) {
  ImGui::SetNextWindowPos(ImVec2(0, layout.menu_h), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(layout.panel_w, float(height) - layout.menu_h - layout.bottom_h),
                           ImGuiCond_FirstUseEver);
  ImGui::Begin("Controls", &show_controls_);
  if (ImGui::GetWindowPos().x < 0.25f * float(width))  // docked at the left edge
    free_view_[0] = std::max(free_view_[0], ImGui::GetWindowPos().x + ImGui::GetWindowSize().x);
  if (ImGui::CollapsingHeader("Prediction", ImGuiTreeNodeFlags_DefaultOpen))
    drawPredictionControls();
  if (ImGui::CollapsingHeader("View", ImGuiTreeNodeFlags_DefaultOpen)) drawViewControls();
  if (ImGui::CollapsingHeader("Edit history") && document_ && model_) drawHistoryEditControls();
  if (ImGui::CollapsingHeader("Metrics", ImGuiTreeNodeFlags_DefaultOpen) && prediction_ &&
      document_ && prediction_->frames_ready == prediction_->frames)
    drawMetricsReadout();
  ImGui::End();
}

// The clip's window (a dataset) or first predicted frame (a clip), 15 fps frames.
void StudioApp::drawWindowChoice() {
  if (!document_) {
    ImGui::TextDisabled(model_ ? "no clip: File > Open (Ctrl+O) or drop a file"
                               : "loading the model...");
    return;
  }
  ImGui::TextWrapped("%s", document_->summary.c_str());
  if (document_->from_dataset) {
    int w = window_index_;
    if (ImGui::SliderInt("window", &w, 0, document_->numWindows() - 1)) {
      window_index_ = w, s_.window = w, meshes_dirty_ = true, editor_ = HistoryEditor();
    }
    return;
  }
  drawTakeBar();
  int start = s_.start_frame;
  const int lo = document_->predictionStart(0),
            hi = document_->predictionStart(document_->numWindows() - 1);
  if (ImGui::SliderInt("start frame", &start, lo, hi)) {
    s_.start_frame = start;
    window_index_ = document_->windowForStart(start);
    meshes_dirty_ = true;
  }
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("the first predicted frame of the clip (15 fps)");
}

void StudioApp::drawPredictionControls() {
  drawWindowChoice();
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
  toggleBox(commands_, "samples.contacts");
  toggleBox(commands_, "samples.normalize_size");
  ImGui::InputInt("seed", &s_.seed);
  s_.seed = std::max(0, s_.seed);
  ImGui::SameLine();
  if (ImGui::Button("new")) commands_.run("samples.reseed");
  // The worker's progress (steps of the running job) with a cancel button, or the last timing.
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

void StudioApp::drawViewControls() {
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
  for (const char* id : {"view.body", "view.markers", "view.skeleton", "view.truth", "view.errors",
                         "view.ghosts", "view.trails", "view.ground", "view.follow", "view.ortho"})
    toggleBox(commands_, id);
  ImGui::Checkbox("observed body during the prediction", &s_.show_history);
  if (s_.ghosts) {
    ImGui::SliderInt("ghosts", &s_.ghost_count, 1, 10);
    ImGui::SliderInt("ghost step", &s_.ghost_step, 1, 15);
  }
  ImGui::SliderFloat("overlay opacity", &s_.overlay_alpha, 0.05f, 1.0f);
  ImGui::SliderFloat("spacing (m)", &s_.spacing, 0.3f, 3.0f);
  // Camera buttons: each runs the command of the same name.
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

// One joint of the 22 body joints (the root excluded) rotated about X, Y, Z, degrees, in all
// observed frames; undo and redo through the HistoryEditor.
void StudioApp::drawHistoryEditControls() {
  const auto& names = model_->body.arrays().joint_names;
  const int J = std::min<int>(engine::kBodyJoints, model_->body.numJoints());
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

// Computed once per prediction and window (K = 50: 1,225 sequence pairs), not every frame.
void StudioApp::updateMetricsCache() {
  if (metrics_for_ == prediction_.get() && metrics_window_ == window_index_) return;
  const int K = prediction_->samples, F = prediction_->frames, D = prediction_->markers * 3;
  // [R * M * 3] metres: the recorded frames of the future (R < F near the clip's end).
  const auto truth = document_->truth(window_index_);
  const int R = D > 0 ? static_cast<int>(truth.size()) / D : 0;
  metrics_recorded_ = R;
  metrics_valid_ = R > 0 && R <= F;
  if (metrics_valid_) {
    std::vector<float> predicted(static_cast<std::size_t>(K) * R * D);
    for (int k = 0; k < K; ++k)
      std::copy_n(prediction_->marker_positions.data() + static_cast<std::size_t>(k) * F * D,
                  static_cast<std::size_t>(R) * D,
                  predicted.data() + static_cast<std::size_t>(k) * R * D);
    metrics_ = engine::sampleSetMetrics(predicted.data(), truth.data(), K, R, D);
    engine::perSampleErrors(predicted.data(), truth.data(), K, R, D, &metrics_ade_, &metrics_fde_);
  }
  metrics_for_ = prediction_.get(), metrics_window_ = window_index_;
}

void StudioApp::drawMetricsReadout() {
  updateMetricsCache();
  if (!metrics_valid_) {
    ImGui::TextDisabled("no recorded future: the history ends on the clip's last frame");
    return;
  }
  const auto& m = metrics_;
  ImGui::Text("diversity %.3f   ADE %.3f   FDE %.3f", m.diversity, m.ade, m.fde);
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip(
        "metres over all markers (docs/method.md section 7); against the recorded future");
  if (metrics_recorded_ < prediction_->frames)
    ImGui::TextDisabled("over the %d recorded frames of %d (the clip ends)", metrics_recorded_,
                        prediction_->frames);
  drawMetricsTable();
}

// One row per sample: ADE, FDE (metres) and the projection's mean fit residual (millimetres,
// "!" where the fit failed); a click solos the sample.
void StudioApp::drawMetricsTable() {
  const ImGuiIO& io = ImGui::GetIO();
  const int K = prediction_->samples, F = prediction_->frames;
  if (!ImGui::BeginTable("per sample", 4, ImGuiTableFlags_ScrollY | ImGuiTableFlags_RowBg,
                         ImVec2(0, 140 * io.FontGlobalScale)))
    return;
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
    ImGui::Text("%.3f", metrics_ade_[k]);
    ImGui::TableNextColumn();
    ImGui::Text("%.3f", metrics_fde_[k]);
    ImGui::TableNextColumn();
    if (!prediction_->residuals.empty()) {
      double sum = 0;  // residuals: [K, F] metres
      for (int f = 0; f < F; ++f)
        sum += prediction_->residuals[static_cast<std::size_t>(k) * F + f];
      ImGui::Text("%.1f%s", 1e3 * sum / F, prediction_->sample_errors[k].empty() ? "" : " !");
      if (!prediction_->sample_errors[k].empty() && ImGui::IsItemHovered())
        ImGui::SetTooltip("%s", prediction_->sample_errors[k].c_str());
    }
  }
  ImGui::EndTable();
}

}  // namespace mojo::app
