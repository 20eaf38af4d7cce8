// Authoring the history: per-joint rotation offsets (Euler X, Y, Z in degrees, applied in the
// joint's local frame to every observed frame) with undo/redo. The edited history's markers are
// the body's markers in the edited poses, so a prediction from an edit sees a consistent body.
// Editable data (HistoryEdits) vs the immutable documents it is applied to (rule 1).
#pragma once

#include <array>
#include <map>
#include <string>
#include <vector>

#include "app/studio/clip_document.h"
#include "app/studio/studio_model.h"

namespace mojo::app {

struct HistoryEdits {
  std::map<int, std::array<double, 3>> offsets;  // joint -> Euler XYZ degrees
  bool empty() const;
  bool operator==(const HistoryEdits& o) const { return offsets == o.offsets; }
  std::string key() const;  // for change detection
};

// The edited pose: each joint's local rotation R_j becomes R_j * Rx * Ry * Rz (offsets).
engine::BodyPose applyEdits(const HistoryEdits& edits, const engine::BodyPose& pose);

class HistoryEditor {
 public:
  const HistoryEdits& edits() const { return current_; }
  // Changes one value; consecutive changes of the same joint merge into one undo step until
  // commit() (a slider released).
  void set(int joint, int axis, double degrees);
  void resetJoint(int joint);
  void resetAll();
  void commit();
  bool undo();
  bool redo();
  bool canUndo() const { return !undo_.empty() || pending_; }
  bool canRedo() const { return !redo_.empty(); }

 private:
  void begin();
  HistoryEdits current_;
  std::vector<HistoryEdits> undo_, redo_;
  bool pending_ = false;
};

// The history markers of a window with the edits applied ([P * M * 3], canonical frame).
std::vector<float> editedHistoryMarkers(const ClipDocument& doc, int window, const StudioModel& m,
                                        const HistoryEdits& edits);

}  // namespace mojo::app
