#include "app/studio/history_edit.h"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>

namespace mojo::app {

bool HistoryEdits::empty() const {
  for (const auto& [j, e] : offsets)
    if (e[0] != 0 || e[1] != 0 || e[2] != 0) return false;
  return true;
}

std::string HistoryEdits::key() const {
  std::string k;
  char buf[96];
  for (const auto& [j, e] : offsets) {
    if (e[0] == 0 && e[1] == 0 && e[2] == 0) continue;
    std::snprintf(buf, sizeof buf, "%d:%.3f,%.3f,%.3f;", j, e[0], e[1], e[2]);
    k += buf;
  }
  return k;
}

engine::BodyPose applyEdits(const HistoryEdits& edits, const engine::BodyPose& pose) {
  engine::BodyPose p = pose;
  const int J = static_cast<int>(pose.axis_angles.size() / 3);
  for (const auto& [j, e] : edits.offsets) {
    if (j < 0 || j >= J) continue;
    const double d = M_PI / 180.0;
    const Eigen::Matrix3d off = (Eigen::AngleAxisd(e[0] * d, Eigen::Vector3d::UnitX()) *
                                 Eigen::AngleAxisd(e[1] * d, Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(e[2] * d, Eigen::Vector3d::UnitZ()))
                                    .toRotationMatrix();
    engine::setJointRotation(&p, j, engine::jointRotation(pose, j) * off);
  }
  return p;
}

void HistoryEditor::begin() {
  if (!pending_) {
    undo_.push_back(current_);
    redo_.clear();
    pending_ = true;
  }
}

void HistoryEditor::set(int joint, int axis, double degrees) {
  if (axis < 0 || axis > 2) return;
  begin();
  current_.offsets[joint][axis] = degrees;
}

void HistoryEditor::resetJoint(int joint) {
  if (!current_.offsets.count(joint)) return;
  commit();
  begin();
  current_.offsets.erase(joint);
  commit();
}

void HistoryEditor::resetAll() {
  if (current_.offsets.empty()) return;
  commit();
  begin();
  current_.offsets.clear();
  commit();
}

void HistoryEditor::commit() {
  if (pending_ && !undo_.empty() && undo_.back() == current_) undo_.pop_back();  // no change
  pending_ = false;
}

bool HistoryEditor::undo() {
  commit();
  if (undo_.empty()) return false;
  redo_.push_back(current_);
  current_ = undo_.back();
  undo_.pop_back();
  return true;
}

bool HistoryEditor::redo() {
  commit();
  if (redo_.empty()) return false;
  undo_.push_back(current_);
  current_ = redo_.back();
  redo_.pop_back();
  return true;
}

std::vector<float> editedHistoryMarkers(const ClipDocument& doc, int window, const StudioModel& m,
                                        const HistoryEdits& edits) {
  if (edits.empty()) return doc.history(window);
  const int P = doc.pastFrames(), M = doc.markers();
  std::vector<float> out(static_cast<std::size_t>(P) * M * 3);
  // Body (canonical frame turned Y up) -> canonical (Z up): (x, y, z) -> (x, -z, y).
  for (int f = 0; f < P; ++f) {
    const auto pose = applyEdits(edits, doc.bodyAt(window, f));
    auto e = m.body.evaluateSubset(pose, m.layout.vertex_ids);
    if (!e.ok()) return doc.history(window);
    for (int q = 0; q < M; ++q) {
      const auto& v = e->vertices[q];
      float* o = out.data() + (static_cast<std::size_t>(f) * M + q) * 3;
      o[0] = float(v[0]), o[1] = float(-v[2]), o[2] = float(v[1]);
    }
  }
  return out;
}

}  // namespace mojo::app
