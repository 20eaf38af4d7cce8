// `mojo calibrate-size MODEL.pt --dataset D.npz --out NEW.pt`: a copy of a trained model that
// records the median body size of its training windows (model/body_size.h), so that the Sampler
// and the Predictor show the network every history at that size. Models trained since
// 2026-12-25 record it themselves; this gives it to older ones.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "app/cli/command_line.h"
#include "app/cli/commands.h"
#include "app/cli/window_values.h"
#include "engine/motion/motion_dataset.h"
#include "model/body_size.h"
#include "model/loaded_model.h"
#include "model/sampler.h"

namespace mojo::app {
namespace {

const CommandFailure fail{"calibrate-size"};

}  // namespace

int runCalibrateSizeCommand(const std::vector<std::string>& args) {
  CommandLine cl(
      "mojo calibrate-size [options] MODEL.pt --dataset D.npz --out NEW.pt",
      "Writes a copy of a trained model whose metadata records the median body size of the\n"
      "dataset's windows of its training split (the histories' shanks, thighs and trunk,\n"
      "metres). Sampling and prediction then scale each history to that size for the network\n"
      "and its futures back (docs/method.md, \"Body size\"). The weights are not changed.",
      {{"dataset", "D.npz", "the dataset the model was trained on", ""},
       {"split", "SPLIT", "the split to measure (default: the model's training split)", ""},
       {"out", "FILE", "the calibrated model (atomically, with its .json)", ""},
       forceOption()});
  if (auto st = cl.parse(args); !st.ok()) return fail(st.error().message(), 2);
  if (cl.helpRequested()) return std::printf("%s", cl.helpText().c_str()), 0;
  if (cl.positional().size() != 1) return fail("expected MODEL.pt (see --help)", 2);
  if (!cl.has("dataset")) return fail("--dataset: expected the training dataset", 2);
  if (!cl.has("out")) return fail("--out: expected the calibrated model's path", 2);
  const std::string in = cl.positional()[0], out = cl.get("out");
  std::error_code ec;
  if (out == in || std::filesystem::equivalent(out, in, ec))
    return fail("--out: " + out + " is the model itself (its file is kept)", 2);
  if (auto why = refuseExistingOutput(out, cl.has("force")); !why.empty()) return fail(why, 1);
  auto sampler = model::Sampler::load(in);
  if (!sampler.ok()) return fail(sampler.error().message(), 1);
  const model::ModelInfo& info = (*sampler)->info();
  auto meta = nlohmann::json::parse(info.meta_json);
  if (info.size_trained_normalized)
    return fail(in + ": trained on size-normalised windows (normalize_size): its size reference "
                     "is the one it was trained at and cannot be calibrated again",
                1);
  std::string split = cl.get("split");
  if (split.empty()) {
    split = "train";
    if (meta.contains("config") && meta["config"].is_object() &&
        meta["config"].contains("train_split") && meta["config"]["train_split"].is_string())
      split = meta["config"]["train_split"].get<std::string>();
  }
  auto d = engine::readMotionDataset(cl.get("dataset"));
  if (!d.ok()) return fail(d.error().message(), 1);
  if (!d->body_model_hash.empty() && !info.body_model_hash.empty() &&
      d->body_model_hash != info.body_model_hash)
    return fail(cl.get("dataset") + ": made on another body model (hash " + d->body_model_hash +
                    ") than " + in + " (" + info.body_model_hash + ")",
                1);
  if (d->past_frames != info.past_frames || d->future_frames != info.future_frames ||
      std::abs(d->fps - info.fps) > 1e-9)
    return fail(cl.get("dataset") + ": windows of " + std::to_string(d->past_frames) + " + " +
                    std::to_string(d->future_frames) + " frames at " + std::to_string(d->fps) +
                    " fps; the model's are " + std::to_string(info.past_frames) + " + " +
                    std::to_string(info.future_frames) + " at " + std::to_string(info.fps),
                1);
  const int s = d->splitIndex(split);
  if (s < 0) return fail(cl.get("dataset") + ": no split '" + split + "'", 2);
  std::vector<float> windows;
  int n = 0;
  for (int w = 0; w < d->numWindows(); ++w) {
    if (d->window_split[w] != s || d->window_mirrored[w]) continue;
    auto v = windowValues(*d, w, info);
    if (!v.ok()) return fail(cl.get("dataset") + ": " + v.error().message(), 1);
    windows.insert(windows.end(), v->begin(), v->end());
    ++n;
  }
  if (n == 0) return fail(cl.get("dataset") + ": the split '" + split + "' holds no windows", 1);
  auto measure = model::bodySizeMeasure(model::sizePointNames(info));
  if (!measure.ok()) return fail(in + ": " + measure.error().message(), 1);
  auto size = model::medianHistorySize(*measure, windows, n, d->windowFrames(), info.past_frames);
  if (!size.ok()) return fail(cl.get("dataset") + ": " + size.error().message(), 1);
  meta["size_reference"] = {{"size_m", *size},
                            {"measure", "shanks + thighs + trunk, mean over the history"},
                            {"dataset", cl.get("dataset")},
                            {"split", split},
                            {"windows", n},
                            {"made_by", "mojo calibrate-size"}};
  const std::string text = meta.dump(1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (auto st = model::rewriteModelMeta(in, out, text); !st.ok())
    return fail(st.error().message(), 1);
  std::printf("%s: body size reference %.4f m (median of %d %s windows of %s); wrote %s\n",
              in.c_str(), *size, n, split.c_str(), cl.get("dataset").c_str(), out.c_str());
  return 0;
}

}  // namespace mojo::app
