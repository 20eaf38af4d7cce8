#include "engine/motion/glitches.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "engine/motion/rotation.h"

namespace mojo::engine {
namespace {

std::string frames(int a, int b) {
  return a == b ? "frame " + std::to_string(a)
                : "frames " + std::to_string(a) + "-" + std::to_string(b);
}

// The typical pose change after frame 1 (radians): the median over frames 1-10 of the largest
// joint turn between consecutive frames.
double typicalEarlyChange(const Clip& clip) {
  const int n = clip.numFrames();
  std::vector<double> changes;
  for (int f = 1; f < std::min(n - 1, 11); ++f) {
    double worst = 0;
    for (int j = 1; j < clip.numJoints(); ++j) {
      if (clip.skeleton.joint(j).end_site) continue;
      worst =
          std::max(worst, rotationAngle(clip.rotation(f, j).inverse() * clip.rotation(f + 1, j)));
    }
    changes.push_back(worst);
  }
  std::sort(changes.begin(), changes.end());
  return changes[changes.size() / 2];
}

// 1. Synthetic T-pose (cgspeed): frame 0 has an unrotated root, at least 60 % of the joints at
//    their rest rotation, and an isolated pose discontinuity into frame 1: over 10 degrees and
//    over 3x the median change over frames 1-10 (or frame 1 has under 30 % of its joints at
//    rest). (Some Daz conversions start in the rest pose and ease out of it quickly; their frame
//    0 is reported too, which is what it is.) Returns whether frame 0 is one.
bool detectSyntheticTPose(const Clip& clip, std::vector<Glitch>* out) {
  int articulated = 0, at_rest = 0, at_rest_next = 0;
  double jump = 0;
  for (int j = 1; j < clip.numJoints(); ++j) {
    if (clip.skeleton.joint(j).end_site) continue;
    ++articulated;
    if (rotationAngle(clip.rotation(0, j)) < 1e-4) ++at_rest;  // 0.006 degrees
    if (rotationAngle(clip.rotation(1, j)) < 1e-4) ++at_rest_next;
    jump = std::max(jump, rotationAngle(clip.rotation(0, j).inverse() * clip.rotation(1, j)));
  }
  const double next = typicalEarlyChange(clip);
  bool root_still = rotationAngle(clip.rotation(0, 0)) < 1e-4;
  if (!(root_still && articulated > 0 && at_rest >= 0.6 * articulated && jump > 10 * kDegToRad &&
        (jump > 3 * next || at_rest_next < 0.3 * articulated)))
    return false;
  char buf[160];
  std::snprintf(buf, sizeof(buf),
                "frame 0 is a synthetic T-pose (%d of %d joints at rest; a joint turns %.0f "
                "degrees into frame 1)",
                at_rest, articulated, jump * kRadToDeg);
  out->push_back({GlitchKind::kSyntheticTPose, 0, 0, buf});
  return true;
}

// The root's steps between frames (metres per frame) and which are jumps.
class RootSteps {
 public:
  RootSteps(const Clip& clip, const GlitchOptions& options)
      : clip_(clip), options_(options), n_(clip.numFrames()), step_(n_ - 1) {
    for (int f = 0; f + 1 < n_; ++f) step_[f] = (root(f + 1) - root(f)).norm();
  }
  Eigen::Vector3d root(int f) const { return clip_.translation(f, 0); }
  double step(int f) const { return step_[f]; }
  // A jump: a step faster than max_root_speed and 4x the median step around it (a run's strides
  // are fast but similar to their neighbours; a glitch stands out).
  bool isJump(int f) const {
    if (step_[f] * clip_.fps <= options_.max_root_speed) return false;
    std::vector<double> around;
    for (int k = std::max(0, f - 6); k <= std::min(n_ - 2, f + 6); ++k) {
      if (std::abs(k - f) > 1) around.push_back(step_[k]);
    }
    if (around.empty()) return true;
    std::nth_element(around.begin(), around.begin() + around.size() / 2, around.end());
    return step_[f] > 4 * around[around.size() / 2];
  }

 private:
  const Clip& clip_;
  const GlitchOptions& options_;
  const int n_;
  std::vector<double> step_;
};

// 3. Leading corruption: a prefix within the first second that ends in a jump and whose root
//    lies far (> 0.3 m) from the next five frames. Returns the first frame after it.
int detectLeadingCorruption(const Clip& clip, const GlitchOptions& options, const RootSteps& r,
                            int start, std::vector<Glitch>* out) {
  const int n = clip.numFrames();
  int window = std::min(
      n - 2, start + static_cast<int>(std::ceil(options.leading_window_seconds * clip.fps)));
  int last_bad = -1;
  for (int f = start; f <= window; ++f) {
    if (!r.isJump(f)) continue;
    Eigen::Vector3d before = Eigen::Vector3d::Zero(), after = Eigen::Vector3d::Zero();
    for (int k = start; k <= f; ++k) before += r.root(k);
    before /= (f - start + 1);
    int after_end = std::min(n, f + 6);
    for (int k = f + 1; k < after_end; ++k) after += r.root(k);
    after /= std::max(1, after_end - f - 1);
    if ((before - after).norm() > 0.3) last_bad = f;
  }
  if (last_bad < start) return start;
  char buf[200];
  std::snprintf(buf, sizeof(buf), "%s: corrupt root (then a jump of %.2f m in one frame)",
                frames(start, last_bad).c_str(), r.step(last_bad));
  out->push_back({GlitchKind::kLeadingCorruption, start, last_bad, buf});
  return last_bad + 1;
}

}  // namespace

const char* glitchKindName(GlitchKind kind) {
  switch (kind) {
    case GlitchKind::kSyntheticTPose:
      return "synthetic T-pose";
    case GlitchKind::kRootAtOrigin:
      return "root at the origin";
    case GlitchKind::kLeadingCorruption:
      return "corrupt leading frames";
    case GlitchKind::kRootJump:
      return "single-frame root jump";
  }
  return "?";
}

Status GlitchOptions::validate() const {
  if (!(max_root_speed > 0)) return Error("option max_root_speed must be positive (m/s)");
  if (!(leading_window_seconds >= 0)) return Error("option leading_window_seconds must be >= 0");
  return Status::Ok();
}

std::vector<Glitch> detectGlitches(const Clip& clip, const GlitchOptions& options) {
  std::vector<Glitch> out;
  const int n = clip.numFrames();
  if (n < 3 || clip.numJoints() < 2) return out;
  // 1. A synthetic T-pose at frame 0.
  int start = detectSyntheticTPose(clip, &out) ? 1 : 0;
  const RootSteps r(clip, options);

  // 2. Leading frames with the root exactly at the origin.
  int origin_end = start;
  while (origin_end < n && r.root(origin_end).norm() < 1e-9) ++origin_end;
  if (origin_end > start && origin_end < n) {
    out.push_back({GlitchKind::kRootAtOrigin, start, origin_end - 1,
                   frames(start, origin_end - 1) + ": the root sits exactly at the origin"});
    start = origin_end;
  }
  // 3. Corrupt leading frames.
  start = detectLeadingCorruption(clip, options, r, start, &out);

  // 4. Root jumps in the rest of the clip. A spike (out and straight back) is one bad frame.
  for (int f = start; f + 1 < n; ++f) {
    if (!r.isJump(f)) continue;
    bool spike =
        f + 2 < n && r.isJump(f + 1) && (r.root(f + 2) - r.root(f)).norm() < 0.5 * r.step(f);
    char buf[160];
    std::snprintf(buf, sizeof(buf), "frame %d: the root jumps %.3f m (%.1f m/s)%s", f + 1,
                  r.step(f), r.step(f) * clip.fps, spike ? " and back" : "");
    out.push_back({GlitchKind::kRootJump, f + 1, f + 1, buf, spike});
    if (spike) ++f;
  }
  return out;
}

std::vector<std::string> repairGlitches(Clip* clip, const std::vector<Glitch>& glitches,
                                        const RepairOptions& options) {
  std::vector<std::string> log;
  // Interpolate jumps first (frame numbers refer to the untrimmed clip).
  if (options.interpolate_jumps) {
    for (const Glitch& g : glitches) {
      if (g.kind != GlitchKind::kRootJump || !g.spike) continue;
      int f = g.first_frame;
      if (f <= 0 || f + 1 >= clip->numFrames()) continue;
      for (int j = 0; j < clip->numJoints(); ++j) {
        clip->translation(f, j) = 0.5 * (clip->translation(f - 1, j) + clip->translation(f + 1, j));
        clip->rotation(f, j) =
            clip->rotation(f - 1, j).slerp(0.5, clip->rotation(f + 1, j)).normalized();
      }
      log.push_back("interpolated frame " + std::to_string(f + clip->source.first_source_frame) +
                    " (root jump)");
    }
  }
  int trim = 0;
  for (const Glitch& g : glitches) {
    bool leading = g.kind == GlitchKind::kRootAtOrigin || g.kind == GlitchKind::kLeadingCorruption;
    if ((g.kind == GlitchKind::kSyntheticTPose && options.trim_tpose) ||
        (leading && options.trim_leading)) {
      if (g.first_frame <= trim) trim = std::max(trim, g.last_frame + 1);
    }
  }
  trim = std::min(trim, clip->numFrames());
  if (trim > 0) {
    int first = clip->source.first_source_frame;
    clip->keepFrames(trim, clip->numFrames() - trim);
    log.push_back("trimmed " + std::to_string(trim) + " leading frame(s) (file frames " +
                  std::to_string(first) + "-" + std::to_string(first + trim - 1) + ")");
  }
  return log;
}

}  // namespace mojo::engine
