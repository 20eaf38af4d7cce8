// The take being authored in the Studio (docs/studio.md, "Make a take"): its states, one per
// kept future, for undo and redo, and how a kept future makes the next state. A keep cuts the
// take at the prediction's start (keeping from an earlier seam replaces what followed) and
// appends the chosen future (model/take_builder.h appendFuture).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "app/studio/clip_document.h"
#include "app/studio/studio_model.h"
#include "engine/export/take_file.h"

namespace mojo::app {

class TakeSession {
 public:
  bool empty() const { return index_ < 0; }
  // The current state, or null before the first keep (or after undoing it).
  std::shared_ptr<const engine::Take> current() const;
  // A take opened from a file: its only state.
  void start(std::shared_ptr<const engine::Take> take);
  // A kept future's take: the new current state; the states after the old one are dropped.
  void push(std::shared_ptr<const engine::Take> take);
  bool canUndo() const { return index_ > first_; }
  bool canRedo() const { return index_ + 1 < static_cast<int>(states_.size()); }
  bool undo();  // back one state (before the first keep: current() is null)
  bool redo();
  void clear();
  int keeps() const { return index_ - first_; }  // keeps since the take was opened or started

 private:
  std::vector<std::shared_ptr<const engine::Take>> states_;
  int index_ = -1;
  int first_ = -1;  // -1: the clip itself is the state before the first; 0: an opened take
};

// The take after keeping the whole of sample `sample` of `r`, predicted from window `window` of
// `doc` (with its observed bodies): `doc` cut at the window's prediction start and the future
// appended in the world, its choice recorded in the meta (clip, model, seed, sample).
engine::Expected<engine::Take> keptTake(const ClipDocument& doc, int window,
                                        const StudioModel& model, const model::PredictionResult& r,
                                        int sample, unsigned long seed);

}  // namespace mojo::app
