// The Studio's timeline (bottom of the window): play/pause, speed, loop, the frame readout, the
// scrub bar (history shaded, the prediction's boundary, the frames computed so far, the play
// head) and the status bar. Frames are window frames at 15 fps: 0..P-1 observed, P..T-1 future.
#include <imgui.h>

#include <algorithm>
#include <string>

#include "app/studio/studio_app.h"

namespace mojo::app {

void StudioApp::drawTimeline(int width, int height, const UiLayout& layout) {
  ImGui::SetNextWindowPos(ImVec2(0, float(height) - layout.bottom_h), ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(float(width) * (show_log_ ? 0.62f : 1.0f), layout.bottom_h),
                           ImGuiCond_Always);
  ImGui::Begin("Timeline", nullptr,
               ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoMove);
  const int T = document_ ? document_->windowFrames() : 60,
            P = document_ ? document_->pastFrames() : 15;
  if (ImGui::Button(s_.playing ? "pause" : "play")) commands_.run("play.toggle");
  ImGui::SameLine();
  ImGui::Text("speed %.2gx", s_.speed);
  ImGui::SameLine();
  ImGui::Text("loop %s", loopModeName(s_.loop));
  ImGui::SameLine();
  const double sec = (s_.frame - (P - 1)) / 15.0;  // seconds after the last observed frame
  ImGui::Text("  frame %.1f / %d  (%s %+.2f s)", s_.frame, T - 1,
              s_.frame < P ? "history" : "future", sec);
  drawTimelineBar(T, P);
  drawStatusBar();
  ImGui::End();
}

// The bar: history shaded, boundary marked, the frames computed so far, the play head. Dragging
// on it pauses and scrubs. T: window frames, P: observed frames.
void StudioApp::drawTimelineBar(int T, int P) {
  const ImGuiIO& io = ImGui::GetIO();
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  const float bar_w = ImGui::GetContentRegionAvail().x, bar_h = 26.0f * io.FontGlobalScale;
  ImGui::InvisibleButton("timeline", ImVec2(bar_w, bar_h));
  if (ImGui::IsItemActive()) {
    s_.playing = false;
    s_.frame = std::clamp(double(io.MousePos.x - p0.x) / bar_w * (T - 1), 0.0, double(T - 1));
  }
  ImDrawList* dl = ImGui::GetWindowDrawList();
  auto xOf = [&](double f) { return p0.x + float(f / (T - 1)) * bar_w; };  // frame -> pixel x
  dl->AddRectFilled(p0, ImVec2(p0.x + bar_w, p0.y + bar_h), IM_COL32(40, 42, 48, 255), 3.0f);
  dl->AddRectFilled(p0, ImVec2(xOf(P - 1), p0.y + bar_h), IM_COL32(80, 90, 110, 255), 3.0f);
  if (prediction_) {
    const double ready = P - 1 + prediction_->frames_ready;
    dl->AddRectFilled(ImVec2(xOf(P - 1), p0.y + bar_h - 5),
                      ImVec2(xOf(std::min<double>(ready, T - 1)), p0.y + bar_h),
                      IM_COL32(90, 170, 110, 255));
  }
  for (int f = 0; f < T; f += 5)  // a tick every 5 frames (1/3 s)
    dl->AddLine(ImVec2(xOf(f), p0.y + bar_h - 8), ImVec2(xOf(f), p0.y + bar_h),
                IM_COL32(150, 150, 160, 255));
  dl->AddLine(ImVec2(xOf(P - 1), p0.y - 2), ImVec2(xOf(P - 1), p0.y + bar_h + 2),
              IM_COL32(255, 200, 60, 255), 2.0f);
  dl->AddText(ImVec2(xOf(P - 1) + 4, p0.y + 2), IM_COL32(255, 200, 60, 255), "prediction");
  dl->AddTriangleFilled(ImVec2(xOf(s_.frame) - 6, p0.y), ImVec2(xOf(s_.frame) + 6, p0.y),
                        ImVec2(xOf(s_.frame), p0.y + 10), IM_COL32(255, 255, 255, 255));
  dl->AddLine(ImVec2(xOf(s_.frame), p0.y), ImVec2(xOf(s_.frame), p0.y + bar_h),
              IM_COL32(255, 255, 255, 255), 2.0f);
}

// Playing or paused, the measured frame rate, the last prediction's timings, the worker.
void StudioApp::drawStatusBar() {
  ImGui::Text(
      "%s | %.0f fps | %s%s", s_.playing ? "playing" : "paused", fps_measured_,
      prediction_
          ? ("inference " + std::to_string(prediction_->seconds_network).substr(0, 4) +
             " s, fitting " + std::to_string(prediction_->seconds_fitting).substr(0, 4) + " s")
                .c_str()
          : "no prediction",
      worker_.busy() ? " | working" : "");
}

}  // namespace mojo::app
