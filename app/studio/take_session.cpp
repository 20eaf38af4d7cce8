#include "app/studio/take_session.h"

#include <nlohmann/json.hpp>

#include "model/take_builder.h"

namespace mojo::app {

std::shared_ptr<const engine::Take> TakeSession::current() const {
  return index_ >= 0 ? states_[index_] : nullptr;
}

void TakeSession::start(std::shared_ptr<const engine::Take> take) {
  states_ = {std::move(take)};
  index_ = first_ = 0;
}

void TakeSession::push(std::shared_ptr<const engine::Take> take) {
  states_.resize(index_ + 1);
  states_.push_back(std::move(take));
  ++index_;
}

bool TakeSession::undo() {
  if (!canUndo()) return false;
  --index_;
  return true;
}

bool TakeSession::redo() {
  if (!canRedo()) return false;
  ++index_;
  return true;
}

void TakeSession::clear() {
  states_.clear();
  index_ = first_ = -1;
}

engine::Expected<engine::Take> keptTake(const ClipDocument& doc, int window,
                                        const StudioModel& model, const model::PredictionResult& r,
                                        int sample, unsigned long seed) {
  if (r.frames_ready < r.frames) return engine::Error("keep: the prediction is still running");
  if (!r.hasBodies()) return engine::Error("keep: the futures have no bodies (projection off?)");
  const int start = doc.predictionStart(window);
  MOJO_ASSIGN_OR_RETURN(engine::Take take, doc.takeUpTo(start, model.body));
  MOJO_ASSIGN_OR_RETURN(const model::TakeHistory h,
                        model::takeHistory(take, model.body, model.info().past_frames));
  MOJO_RETURN_IF_ERROR(model::appendFuture(&take, h, model.body, r, sample, r.frames));
  auto meta = nlohmann::json::parse(take.meta_json, nullptr, false);
  if (!meta.is_object()) meta = nlohmann::json::object();
  if (!doc.take) meta = {{"clip", doc.path}, {"from", start}, {"steps", nlohmann::json::array()}};
  if (doc.take && start <= doc.take->source_frames) meta["from"] = start;
  meta["model"] = model.model_path;
  meta["body_model"] = model.body_path;
  // The steps kept before the cut stay; those at or after it were replaced.
  nlohmann::json steps = nlohmann::json::array();
  if (meta.contains("steps") && meta["steps"].is_array())
    for (const auto& s : meta["steps"])
      if (s.is_object() && s.contains("seam") && s["seam"].is_number_integer() &&
          s["seam"].get<long>() < start)
        steps.push_back(s);
  steps.push_back({{"seam", start},
                   {"seed", seed},
                   {"sample", sample + 1},
                   {"samples", r.samples},
                   {"rule", "chosen"},
                   {"bands", r.options.bands},
                   {"dlow", r.options.dlow}});
  meta["steps"] = steps;
  take.meta_json = meta.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  return take;
}

}  // namespace mojo::app
