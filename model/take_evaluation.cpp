#include "model/take_evaluation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <set>

#include "engine/fit/clip_windows.h"
#include "engine/metrics/motion_category.h"
#include "engine/motion/clip_discovery.h"
#include "engine/motion/dataset_split.h"

namespace mojo::model {

using engine::Error;

engine::Status TakeEvalOptions::validate() const {
  if (inputs.empty()) return Error("takes: \"clips\" names no clip, folder or glob");
  if (split != "" && split != "train" && split != "validation" && split != "test")
    return Error("takes: split must be train, validation, test or \"\" (every clip)");
  if (max_clips < 1 || max_clips > 10000) return Error("takes: max_clips must be 1 to 10000");
  if (!(from_seconds >= 1.0) || from_seconds > 3600)
    return Error("takes: from_seconds must be 1 (one history) to 3600");
  if (!(seconds > 0) || seconds > 3600) return Error("takes: seconds must be in (0, 3600]");
  if (!(metrics.segment_seconds > 0) || metrics.segment_seconds > 3600)
    return Error("takes: segment_seconds must be in (0, 3600]");
  return engine::Status::Ok();
}

namespace {

// The clips of the split, one per recorded take (duplicates by name dropped), spread evenly.
engine::Expected<std::vector<std::string>> chooseClips(const TakeEvalOptions& o) {
  MOJO_ASSIGN_OR_RETURN(auto found, engine::discoverClips(o.inputs));
  const auto rules = engine::SplitRules::sharedMocapDefault();
  std::vector<std::string> paths;
  std::set<std::string> seen;
  for (const auto& c : found) {
    std::error_code ec;
    const std::string abs = std::filesystem::absolute(c.path, ec).string();
    if (!o.split.empty() && rules.classify(abs).split != o.split) continue;
    const std::string id = engine::takeIdentity(abs);
    if (!id.empty() && !seen.insert(id).second) continue;
    paths.push_back(c.path);
  }
  std::sort(paths.begin(), paths.end());
  if (static_cast<int>(paths.size()) <= o.max_clips) return paths;
  std::vector<std::string> spread;
  for (int i = 0; i < o.max_clips; ++i)
    spread.push_back(paths[static_cast<std::size_t>((i + 0.5) * paths.size() / o.max_clips)]);
  return spread;
}

// One clip's take from c->from and the recording's own frames after it, measured into c.
engine::Status measureTake(const PredictionKit& kit, const PredictOptions& predict,
                           const ContinueOptions& pick, const TakeEvalOptions& options,
                           const engine::MotionDataset& d, TakeEvalClip* c) {
  MOJO_ASSIGN_OR_RETURN(auto take, takeFromClip(d, kit.body, 0, c->from));
  MOJO_ASSIGN_OR_RETURN(auto whole, takeFromClip(d, kit.body, 0, d.clips[0].frames));
  whole.source_frames = c->from;
  if (whole.frames() > c->from) whole.seams = {c->from};
  MOJO_ASSIGN_OR_RETURN(c->recording, engine::takeStats(whole, options.metrics));
  auto steps = continueTake(*kit.predictor, kit.body, predict, pick, &take);
  if (!steps.ok()) return steps.error();
  MOJO_ASSIGN_OR_RETURN(c->take, engine::takeStats(take, options.metrics));
  return engine::Status::Ok();
}

}  // namespace

engine::Expected<TakeEvalResult> evaluateTakes(const PredictionKit& kit,
                                               const PredictOptions& predict,
                                               const TakeEvalOptions& options,
                                               const std::function<void(int, int)>& progress,
                                               const std::atomic<bool>* cancel) {
  MOJO_RETURN_IF_ERROR(options.validate());
  MOJO_ASSIGN_OR_RETURN(const auto paths, chooseClips(options));
  if (paths.empty()) return Error("takes: no clip of the " + options.split + " split was found");
  const ModelInfo& info = kit.info();
  engine::ClipWindowsInputs in;
  in.model = &kit.body, in.model_path = kit.body_path, in.model_hash = kit.body_hash;
  in.layouts = {&kit.layout};
  engine::PrepareOptions po;
  po.fps = info.fps, po.past_frames = info.past_frames, po.future_frames = info.future_frames;
  po.units = options.units;
  ContinueOptions pick = options.pick;
  pick.seconds = options.seconds;
  TakeEvalResult result;
  for (std::size_t i = 0; i < paths.size(); ++i) {
    if (cancel && cancel->load()) return Error("takes: cancelled");
    const auto t0 = std::chrono::steady_clock::now();
    auto d = engine::prepareClipWindows(paths[i], in, po);
    const int from =
        std::max(info.past_frames, static_cast<int>(std::lround(options.from_seconds * info.fps)));
    if (!d.ok() || d->clips[0].frames < from) {
      result.skipped.emplace_back(paths[i],
                                  d.ok() ? "shorter than from_seconds" : d.error().message());
      if (progress) progress(static_cast<int>(i + 1), static_cast<int>(paths.size()));
      continue;
    }
    TakeEvalClip c;
    c.path = paths[i];
    c.category = engine::motionCategory(paths[i]);
    c.from = from;
    auto made = measureTake(kit, predict, pick, options, *d, &c);
    if (!made.ok()) {
      if (cancel && cancel->load()) return made.error();
      result.skipped.emplace_back(paths[i], made.error().message());
    } else {
      c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      result.clips.push_back(std::move(c));
    }
    if (progress) progress(static_cast<int>(i + 1), static_cast<int>(paths.size()));
  }
  return result;
}

}  // namespace mojo::model
