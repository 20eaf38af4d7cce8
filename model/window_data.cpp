#include "model/window_data.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "engine/body/smpl_skeleton.h"
#include "engine/motion/locomotion_loop.h"
#include "engine/motion/representation.h"

namespace mojo::model {

using engine::Error;

namespace {

// The representation and its layout's index in the dataset (-1 for joints only).
struct Parts {
  bool joints = false;
  int layout = -1;
};

engine::Expected<Parts> parse(const engine::MotionDataset& d, const std::string& rep) {
  MOJO_ASSIGN_OR_RETURN(auto r, engine::Representation::parse(rep));
  MOJO_ASSIGN_OR_RETURN(int layout, r.layoutIn(d));
  return Parts{r.joints, layout};
}

}  // namespace

engine::Expected<WindowData> windowData(const engine::MotionDataset& d, const std::string& rep,
                                        const std::string& split, bool use_mirrored) {
  MOJO_ASSIGN_OR_RETURN(Parts p, parse(d, rep));
  const int s = d.splitIndex(split);
  if (s < 0) return Error("the dataset has no split '" + split + "'");
  const int T = d.windowFrames();
  const int M = p.layout >= 0 ? static_cast<int>(d.layouts[p.layout].markers.size()) : 0;
  WindowData out;
  out.dims = (p.joints ? engine::kBodyJointValues : 0) + 3 * M;
  if (p.layout >= 0)
    out.layout = d.layouts[p.layout].name, out.marker_names = d.layouts[p.layout].markers;
  std::vector<float> values;
  std::set<int> clips;
  for (int w = 0; w < d.numWindows(); ++w) {
    if (d.window_split[w] != s || (!use_mirrored && d.window_mirrored[w])) continue;
    out.window_index.push_back(w);
    clips.insert(d.window_clip[w]);
    for (int t = 0; t < T; ++t) {
      if (p.joints) {
        const float* j =
            d.joints.data() + (static_cast<std::size_t>(w) * T + t) * engine::kBodyJoints * 3;
        values.insert(values.end(), j, j + engine::kBodyJointValues);
      }
      if (p.layout >= 0) {
        const float* m = d.markers[p.layout].data() + (static_cast<std::size_t>(w) * T + t) * M * 3;
        values.insert(values.end(), m, m + 3 * M);
      }
    }
  }
  const long N = static_cast<long>(out.window_index.size());
  out.windows = torch::from_blob(values.data(), {N, T, out.dims}, torch::kFloat32).clone();
  for (int c : clips) out.clips.push_back(d.clips[c].path);
  return out;
}

engine::Status WindowDrawOptions::validate() const {
  if (count < 1 || count > 10000000)
    return Error("window draw: count must be 1 to 10000000, not " + std::to_string(count));
  if (!(min_scale >= 0.25 && max_scale <= 4 && min_scale <= max_scale))
    return Error("window draw: time scales must satisfy 0.25 <= min <= max <= 4");
  return engine::Status::Ok();
}

engine::Expected<WindowSampler> WindowSampler::create(const engine::MotionDataset& d,
                                                      const std::string& rep,
                                                      const std::string& split, bool use_mirrored,
                                                      bool use_shape_copies,
                                                      const std::vector<SourceWeight>& weights,
                                                      double loop_seconds) {
  MOJO_ASSIGN_OR_RETURN(Parts p, parse(d, rep));
  if (!(loop_seconds == 0 || (loop_seconds >= 1 && loop_seconds <= 30)))
    return Error("window draw: loop_seconds must be 0 or 1 to 30, not " +
                 std::to_string(loop_seconds));
  const int s = d.splitIndex(split);
  if (s < 0) return Error("the dataset has no split '" + split + "'");
  if (!d.hasSequences())
    return Error(
        "the dataset holds no sequences (made with --no-sequences or by an older mojo "
        "prepare): run mojo prepare again, or train on its fixed windows "
        "(\"windows\": \"fixed\")");
  if (d.joint_names.size() < 3) return Error("the dataset needs the pelvis and hip joints");
  WindowSampler w;
  w.joints_ = p.joints;
  w.markers_ = p.layout >= 0 ? static_cast<int>(d.layouts[p.layout].markers.size()) : 0;
  w.dims_ = (p.joints ? engine::kBodyJointValues : 0) + 3 * w.markers_;
  w.frames_ = d.windowFrames();
  const std::size_t J = d.joint_names.size();
  int at = 0;
  w.cumulative_.push_back(0);
  w.weighted_cumulative_.push_back(0);
  for (const auto& sw : weights) w.shares_.push_back({sw, 0, 0, 0});
  // Per pattern: the split's sequences it matches at all (the first match gives the weight) and
  // (first_pattern) the pattern giving each sampler sequence's weight.
  std::vector<int> matches_any(weights.size(), 0), first_pattern;
  std::string example_path;  // a clip path of the split, for the messages
  int split_sequences = 0;
  for (int qi = 0; qi < static_cast<int>(d.sequences.size()); ++qi) {
    const auto& q = d.sequences[qi];
    if (q.split != s || (!use_mirrored && q.mirrored) || (!use_shape_copies && q.shape > 0))
      continue;
    ++split_sequences;
    const std::string& path = d.clips[q.clip].path;
    if (example_path.empty()) example_path = path;
    for (std::size_t k = 0; k < weights.size(); ++k)
      matches_any[k] += sourcePatternMatches(weights[k], path);
    int matched = -1;
    const double weight = sourceWeightOf(weights, path, &matched);
    if (weight != 1) w.weighted_ = true;
    if (weight == 0) {
      if (matched >= 0) w.shares_[matched].sequences++, w.shares_[matched].frames += q.frames;
      continue;
    }
    // The sequence's frames: values [frames, D], hips [frames, 3 x 3], glitch flags.
    std::vector<float> values, hips;
    std::vector<int> glitch;
    for (int f = 0; f < q.frames; ++f) {
      const std::size_t g = static_cast<std::size_t>(q.first) + f;
      if (p.joints) {
        const float* j = d.sequence_joints.data() + g * J * 3;
        values.insert(values.end(), j, j + engine::kBodyJointValues);
      }
      if (p.layout >= 0) {
        const float* m = d.sequence_markers[p.layout].data() + g * w.markers_ * 3;
        values.insert(values.end(), m, m + 3 * w.markers_);
      }
      const float* h = d.sequence_joints.data() + g * J * 3;
      hips.insert(hips.end(), h, h + 9);
      glitch.push_back(d.sequence_glitch[g] != 0);
    }
    if (loop_seconds > 0) {
      const std::size_t g0 = static_cast<std::size_t>(q.first);
      auto loop =
          engine::findLocomotionLoop(d.sequence_joints.data() + g0 * J * 3, q.frames,
                                     static_cast<int>(J), d.fps, {}, d.sequence_glitch.data() + g0);
      if (loop) {
        const int extra = static_cast<int>(std::lround(loop_seconds * d.fps));
        engine::extendByLoop(*loop, w.dims_ / 3, extra, &values);
        engine::extendByLoop(*loop, 3, extra, &hips);
        glitch.resize(loop->to + 1 + extra, 0);  // the cycle copied holds no glitch
        w.looped_sequences_++;
        if (std::find(w.looped_clips_.begin(), w.looped_clips_.end(), path) ==
            w.looped_clips_.end())
          w.looped_clips_.push_back(path);
        w.looped_frames_ += loop->to + 1 + extra - q.frames;
      }
    }
    const int frames = static_cast<int>(glitch.size());
    if (matched >= 0) w.shares_[matched].sequences++, w.shares_[matched].frames += frames;
    first_pattern.push_back(matched);
    w.dataset_sequence_.push_back(qi);
    w.weight_.push_back(weight);
    w.weighted_cumulative_.push_back(w.weighted_cumulative_.back() + weight * frames);
    w.first_.push_back(at);
    w.length_.push_back(frames);
    w.glitch_base_.push_back(static_cast<int>(w.glitches_before_.size()));
    w.values_.insert(w.values_.end(), values.begin(), values.end());
    w.hips_.insert(w.hips_.end(), hips.begin(), hips.end());
    int count = 0;
    w.glitches_before_.push_back(0);
    for (int flag : glitch) w.glitches_before_.push_back(count += flag);
    at += frames;
    w.cumulative_.push_back(at);
  }
  if (split_sequences == 0) return Error("the dataset has no sequences in split '" + split + "'");
  for (std::size_t k = 0; k < weights.size(); ++k) {
    const std::string pattern = "source_weights: the pattern \"" + weights[k].pattern + "\"";
    if (matches_any[k] == 0)
      return Error(pattern + " matches no clip of split '" + split +
                   "' (it is matched against a clip's path as the dataset records it, e.g. \"" +
                   example_path + "\")");
    if (w.shares_[k].sequences == 0)
      return Error(pattern +
                   " weighs nothing: an earlier pattern matches every clip it matches (the "
                   "first matching pattern gives a clip's weight: put the more specific first)");
  }
  if (w.first_.empty())
    return Error("source_weights: every clip of split '" + split + "' weighs 0");
  // The expected share of the drawn windows at time scale 1: a draw proposes start frames in
  // proportion to weight x frames and keeps those where a window fits.
  double total = 0;
  std::vector<double> fitting(weights.size(), 0);
  for (int q = 0; q < w.sequences(); ++q) {
    const long starts = w.validStartsIn(q, 1.0);
    total += w.weight_[q] * starts;
    if (first_pattern[q] >= 0) fitting[first_pattern[q]] += w.weight_[q] * starts;
  }
  if (total == 0)
    return Error("no window of " + std::to_string(w.frames_) +
                 " frames fits in the sequences of split '" + split + "' without a glitch");
  for (std::size_t k = 0; k < weights.size(); ++k) {
    if (weights[k].weight > 0 && fitting[k] == 0)
      return Error("source_weights: the pattern \"" + weights[k].pattern +
                   "\" matches only clips in which no window of " + std::to_string(w.frames_) +
                   " frames fits without a glitch: it would weigh nothing");
    w.shares_[k].share = fitting[k] / total;
  }
  return w;
}

bool WindowSampler::fits(int q, int start, double scale) const {
  const double last = start + scale * (frames_ - 1);
  const int end = static_cast<int>(std::ceil(last - 1e-9));
  if (start < 0 || end >= length_[q]) return false;
  // No glitch on frames start + 1 .. end (a glitch frame jumps from its predecessor).
  const int* g = glitches_before_.data() + glitch_base_[q];
  return g[end + 1] - g[start + 1] == 0;
}

long WindowSampler::validStartsIn(int q, double scale) const {
  long n = 0;
  for (int f = 0; f < length_[q]; ++f) n += fits(q, f, scale);
  return n;
}

long WindowSampler::validStarts(double scale) const {
  long n = 0;
  for (int q = 0; q < sequences(); ++q) n += validStartsIn(q, scale);
  return n;
}

engine::Expected<torch::Tensor> WindowSampler::draw(const WindowDrawOptions& o, std::uint64_t seed,
                                                    std::vector<int>* drawn) const {
  MOJO_RETURN_IF_ERROR(o.validate());
  if (validStarts(o.max_scale) == 0)
    return Error("window draw: no window at time scale " + std::to_string(o.max_scale) +
                 " fits in the sequences");
  std::mt19937_64 rng(seed);
  auto uniform = [&]() { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };  // [0, 1)
  const int T = frames_, D = dims_;
  auto out = torch::empty({o.count, T, D}, torch::kFloat32);
  float* dst = out.data_ptr<float>();
  const long total = cumulative_.back();
  const double weighted_total = weighted_cumulative_.back();
  if (drawn) drawn->assign(o.count, -1);
  const double log_lo = std::log(o.min_scale), log_hi = std::log(o.max_scale);
  for (int i = 0; i < o.count; ++i) {
    double scale = 1;
    int q = 0, start = 0;
    for (int tries = 0;; ++tries) {
      scale = std::exp(log_lo + (log_hi - log_lo) * uniform());
      if (weighted_) {
        // A point of the weighted frames: sequence q spans weight_[q] x its frames.
        const double x = uniform() * weighted_total;
        q = static_cast<int>(
                std::upper_bound(weighted_cumulative_.begin(), weighted_cumulative_.end(), x) -
                weighted_cumulative_.begin()) -
            1;
        q = std::clamp(q, 0, sequences() - 1);
        start =
            std::min(length_[q] - 1, static_cast<int>((x - weighted_cumulative_[q]) / weight_[q]));
      } else {
        const long frame = std::min<long>(total - 1, static_cast<long>(uniform() * total));
        q = static_cast<int>(std::upper_bound(cumulative_.begin(), cumulative_.end(), frame) -
                             cumulative_.begin()) -
            1;
        start = static_cast<int>(frame - cumulative_[q]);
      }
      if (fits(q, start, scale)) break;
      if (tries > 100000) return Error("window draw: too few windows fit in the sequences");
    }
    if (drawn) (*drawn)[i] = dataset_sequence_[q];
    // Frame t at sequence position start + scale t, linearly interpolated.
    auto sampleAt = [&](const std::vector<float>& v, int width, double pos, float* to) {
      const int a = std::min(static_cast<int>(std::floor(pos)), length_[q] - 1);
      const int b = std::min(a + 1, length_[q] - 1);
      const float w = static_cast<float>(pos - a);
      const float* va = v.data() + static_cast<std::size_t>(first_[q] + a) * width;
      const float* vb = v.data() + static_cast<std::size_t>(first_[q] + b) * width;
      for (int k = 0; k < width; ++k) to[k] = va[k] + w * (vb[k] - va[k]);
    };
    // The canonical frame of the window's first frame (canonical_frame.h): x = horizontal
    // (right hip - left hip), z up, y = z x x, origin = the pelvis on the ground (z = 0 here).
    float hips[9];
    sampleAt(hips_, 9, start, hips);
    double xx = hips[6] - hips[3], xy = hips[7] - hips[4];
    const double norm = std::hypot(xx, xy);
    if (norm < 1e-4)
      xx = 1, xy = 0;
    else
      xx /= norm, xy /= norm;
    const double yx = -xy, yy = xx;  // (0, 0, 1) x (xx, xy, 0)
    const double ox = hips[0], oy = hips[1];
    for (int t = 0; t < T; ++t) {
      float* row = dst + (static_cast<std::size_t>(i) * T + t) * D;
      sampleAt(values_, D, start + scale * t, row);
      for (int k = 0; k < D; k += 3) {
        const double px = row[k] - ox, py = row[k + 1] - oy;
        row[k] = static_cast<float>(xx * px + xy * py);
        row[k + 1] = static_cast<float>(yx * px + yy * py);
      }
    }
  }
  return out;
}

}  // namespace mojo::model
