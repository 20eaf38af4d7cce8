// `mojo prior DATASET.npz --out PRIOR.json`: learns the pose prior of the projection fit (a
// Gaussian per body joint on its axis-angle plus joint-angle limits; engine/fit/pose_prior.h) from
// the fitted body poses of a prepared dataset's split, and prints how far the poses of the other
// splits fall from it.
#include <algorithm>
#include <cstdio>
#include <set>
#include <tuple>

#include "app/cli/command_line.h"
#include "app/cli/commands.h"
#include "engine/fit/pose_prior.h"
#include "engine/motion/motion_dataset.h"
#include "engine/util/fit_option_tables.h"

namespace mojo::app {
namespace {

const CommandFailure fail{"prior"};

// The options of engine::PosePriorLearnOptions on the command line (their ranges:
// PosePriorLearnOptions::validate).
const std::vector<std::string> kLearnFlags = {"limit_quantile", "limit_margin"};

CommandLine priorCommandLine() {
  return CommandLine(
      "mojo prior [options] DATASET.npz --out PRIOR.json",
      "Learns a pose prior (per-joint Gaussian on axis-angles + joint limits) from the fitted\n"
      "body poses of a dataset made by mojo prepare; mirrored windows included. Each source\n"
      "frame is used once (overlapping windows are not counted twice).",
      joinSpecs({{{"out", "FILE", "the prior (JSON, atomically)", ""},
                  forceOption(),
                  {"split", "SPLIT", "the split to learn from", "train"}},
                 optionSpecs(engine::posePriorLearnOptionTable(), kLearnFlags)}));
}

engine::Expected<engine::PosePriorLearnOptions> readLearnOptions(const CommandLine& cl) {
  engine::PosePriorLearnOptions options;
  MOJO_RETURN_IF_ERROR(
      applyOptions(cl, engine::posePriorLearnOptionTable(), &options, kLearnFlags));
  if (auto st = options.validate(); !st.ok()) return st.error();
  return options;
}

// The fitted body poses of the dataset's windows, each source frame once (overlapping windows
// share frames): those of split `split` in `learn`, the others in `other`. Each pose: [3 J]
// axis-angles, radians.
void posesBySplit(const engine::MotionDataset& d, int split,
                  std::vector<std::vector<double>>* learn,
                  std::vector<std::vector<double>>* other) {
  const int T = d.windowFrames(), P = 3 * d.num_joints;
  std::set<std::tuple<int, int, int>> seen;  // (clip, frame, mirrored)
  for (int w = 0; w < d.numWindows(); ++w) {
    for (int t = 0; t < T; ++t) {
      if (!seen.insert({d.window_clip[w], d.window_start[w] + t, d.window_mirrored[w]}).second)
        continue;
      const float* p = d.poses.data() + (static_cast<std::size_t>(w) * T + t) * P;
      (d.window_split[w] == split ? learn : other)->emplace_back(p, p + P);
    }
  }
}

// How typical `poses` are under the prior: the median and 99th percentile over frames of the
// mean Mahalanobis distance of the 21 body joints, and the share of components outside limits.
void describeFit(const engine::PosePrior& prior, const char* name,
                 const std::vector<std::vector<double>>& poses) {
  if (poses.empty()) return;
  std::vector<double> dist;
  long outside = 0, total = 0;
  for (const auto& p : poses) {
    double s = 0;
    for (int j = 1; j <= 21; ++j) {
      const Eigen::Vector3d th(p[3 * j], p[3 * j + 1], p[3 * j + 2]);
      s += prior.mahalanobis(j, th);
      for (int k = 0; k < 3; ++k) {
        outside += th[k] < prior.lower[j][k] || th[k] > prior.upper[j][k];
        ++total;
      }
    }
    dist.push_back(s / 21);
  }
  std::sort(dist.begin(), dist.end());
  std::printf(
      "  %-22s %7zu frames: mean Mahalanobis per joint median %.2f, 99th pct %.2f; "
      "%.3f %% of components outside the limits\n",
      name, poses.size(), dist[dist.size() / 2], dist[(dist.size() - 1) * 99 / 100],
      100.0 * outside / std::max(1L, total));
}

}  // namespace

int runPriorCommand(const std::vector<std::string>& args) {
  CommandLine cl = priorCommandLine();
  if (auto st = cl.parse(args); !st.ok()) return fail(st.error().message(), 2);
  if (cl.helpRequested()) return std::printf("%s", cl.helpText().c_str()), 0;
  if (cl.positional().size() != 1 || !cl.has("out"))
    return fail("expected DATASET.npz and --out PRIOR.json (see --help)", 2);
  if (auto why = refuseExistingOutput(cl.get("out"), cl.has("force")); !why.empty())
    return fail(why, 2);
  auto options = readLearnOptions(cl);
  if (!options.ok()) return fail(options.error().message(), 2);
  auto d = engine::readMotionDataset(cl.positional()[0]);
  if (!d.ok()) return fail(d.error().message());
  const int split = d->splitIndex(cl.get("split"));
  if (split < 0) return fail("--split: the dataset has no split '" + cl.get("split") + "'", 2);
  std::vector<std::vector<double>> train, other;
  posesBySplit(*d, split, &train, &other);
  if (train.empty())
    return fail(cl.positional()[0] + ": split '" + cl.get("split") + "' holds no windows");
  auto prior = engine::learnPosePrior(train, *options);
  if (!prior.ok()) return fail(prior.error().message());
  prior->body_model = d->body_model_hash;
  prior->source = cl.positional()[0] + " (split " + cl.get("split") + ", " +
                  std::to_string(train.size()) + " frames)";
  if (auto st = engine::savePosePrior(*prior, cl.get("out")); !st.ok())
    return fail(st.error().message());
  std::printf("learned from %zu frames of split '%s' (%d joints)\n", train.size(),
              cl.get("split").c_str(), prior->numJoints());
  describeFit(*prior, "the learning split", train);
  describeFit(*prior, "the other splits", other);
  std::printf("wrote %s\n", cl.get("out").c_str());
  return 0;
}

}  // namespace mojo::app
