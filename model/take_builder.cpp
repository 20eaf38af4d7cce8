#include "model/take_builder.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>

#include "engine/body/body_transform.h"

namespace mojo::model {

using engine::Error;
using engine::Take;

namespace {

// The body model frame (Y up) <-> the Z-up world of canonical frames.
const Eigen::Matrix3d kYtoZ = engine::yUpToZUp();

Eigen::Vector3d at(const float* p) { return Eigen::Vector3d(p[0], p[1], p[2]); }
void put(const Eigen::Vector3d& v, std::vector<float>* out) {
  out->insert(out->end(), {float(v.x()), float(v.y()), float(v.z())});
}

// Frame f's body of the clip from the first window that covers it (the fitted pose, world Y up,
// the floor moved to y = 0); false when no window does (a stretch of capture glitches).
bool clipPose(const engine::MotionDataset& d, int f, double ground, int* hint,
              engine::BodyPose* out) {
  const int T = d.windowFrames(), J3 = 3 * d.num_joints, frames = d.clips[0].frames;
  for (int w = std::max(0, *hint); w < d.numWindows(); ++w) {
    const int s = d.window_start[w];
    if (s > f) break;
    if (f >= s + T || f >= frames) continue;
    const std::size_t wf = static_cast<std::size_t>(w) * T + (f - s);
    out->axis_angles.assign(d.poses.begin() + wf * J3, d.poses.begin() + (wf + 1) * J3);
    for (int a = 0; a < 3; ++a) out->translation[a] = d.trans[wf * 3 + a];
    out->translation.y() -= ground;
    *hint = w;
    return true;
  }
  return false;
}

}  // namespace

engine::Expected<Take> takeFromClip(const engine::MotionDataset& d, const engine::BodyModel& body,
                                    int layout_index, int from) {
  if (d.clips.empty() || !d.hasSequences() || d.numWindows() == 0)
    return Error("take: the clip has no retargeted frames");
  if (layout_index < 0 || layout_index >= static_cast<int>(d.layouts.size()))
    return Error("take: no such marker layout in the clip's data");
  const auto& seq = d.sequences[0];
  if (from < 1 || from > seq.frames)
    return Error("take: the clip has frames 0 to " + std::to_string(seq.frames - 1) +
                 "; a take starts after 1 to " + std::to_string(seq.frames) + " of them");
  if (d.num_joints != body.numJoints())
    return Error("take: the clip was retargeted onto a body with " + std::to_string(d.num_joints) +
                 " joints, not " + std::to_string(body.numJoints()));
  Take t;
  t.fps = d.fps;
  t.body_model_hash = d.body_model_hash;
  t.layout = d.layouts[layout_index].name;
  t.marker_names = d.layouts[layout_index].markers;
  const int M = t.numMarkers(), S = d.num_shapes;
  t.betas.assign(d.betas.begin(), d.betas.begin() + S);  // one shape per clip
  const Eigen::Matrix3d to_y = kYtoZ.transpose();
  const double ground = d.clips[0].ground;
  std::vector<int> missing;
  std::vector<engine::BodyPose> poses(from);
  int hint = 0;
  for (int f = 0; f < from; ++f) {
    const std::size_t g = static_cast<std::size_t>(seq.first) + f;
    for (int m = 0; m < M; ++m)
      put(to_y * at(d.sequence_markers[layout_index].data() + (g * M + m) * 3), &t.markers);
    for (int j = 0; j < engine::kBodyJoints; ++j)
      put(to_y * at(d.sequence_joints.data() + (g * engine::kBodyJoints + j) * 3), &t.joints);
    if (!clipPose(d, f, ground, &hint, &poses[f])) missing.push_back(f);
  }
  if (static_cast<int>(missing.size()) == from)
    return Error("take: no window of the clip covers its first " + std::to_string(from) +
                 " frames (capture glitches)");
  // A frame no window covers holds the body of the nearest covered frame before it (after it
  // for leading ones).
  for (int f : missing) {
    int src = f;
    while (src >= 0 && std::find(missing.begin(), missing.end(), src) != missing.end()) --src;
    if (src < 0) {
      src = f;
      while (std::find(missing.begin(), missing.end(), src) != missing.end()) ++src;
    }
    poses[f] = poses[src];
  }
  for (const auto& p : poses) {
    t.poses.insert(t.poses.end(), p.axis_angles.begin(), p.axis_angles.end());
    put(p.translation, &t.trans);
  }
  t.source_frames = from;
  return t;
}

engine::Expected<TakeHistory> takeHistory(const Take& take, const engine::BodyModel& body,
                                          int past_frames) {
  const int T = take.frames(), P = past_frames, M = take.numMarkers();
  if (P < 1 || T < P)
    return Error("take: " + std::to_string(T) + " frames; a prediction needs a history of " +
                 std::to_string(P));
  if (take.numBodyJoints() != body.numJoints())
    return Error("take: its bodies have " + std::to_string(take.numBodyJoints()) +
                 " joints; the body model has " + std::to_string(body.numJoints()));
  TakeHistory h;
  h.fps = take.fps;
  const float* j = take.jointsAt(T - P);
  MOJO_ASSIGN_OR_RETURN(h.frame, engine::canonicalFrameFromHips(kYtoZ * at(j), kYtoZ * at(j + 3),
                                                                kYtoZ * at(j + 6), 0.0));
  for (int f = T - P; f < T; ++f)
    for (int m = 0; m < M; ++m)
      put(h.frame.toCanonical(kYtoZ * at(take.markersAt(f) + 3 * m)), &h.markers);
  h.A = kYtoZ.transpose() * h.frame.rotation * kYtoZ;
  h.b = -(kYtoZ.transpose() * h.frame.rotation * h.frame.origin);
  h.bodies.betas = take.betas;
  const Eigen::Vector3d j0 = body.restJoints(take.betas)[0];
  for (int f = T - P; f < T; ++f)
    h.bodies.poses.push_back(engine::movedRigidly(take.bodyAt(f), j0, h.A, h.b));
  return h;
}

engine::Status appendFuture(Take* take, const TakeHistory& h, const engine::BodyModel& body,
                            const PredictionResult& r, int sample, int frames) {
  if (!r.hasBodies()) return Error("take: a kept future needs its bodies (projection on)");
  if (sample < 0 || sample >= r.samples) return Error("take: no such sample");
  if (sample < static_cast<int>(r.sample_errors.size()) && !r.sample_errors[sample].empty())
    return Error("take: sample " + std::to_string(sample + 1) + "'s projection failed (" +
                 r.sample_errors[sample] + "): it has no bodies to keep");
  {
    std::vector<double> a = r.betas, b = take->betas;
    const std::size_t n = std::max(a.size(), b.size());
    a.resize(n, 0.0), b.resize(n, 0.0);
    for (std::size_t i = 0; i < n; ++i)
      if (std::abs(a[i] - b[i]) > 1e-9)
        return Error(
            "take: the prediction's body shape is not the take's (predict from the "
            "take's bodies: ObservedBodies)");
  }
  if (frames < 1 || frames > r.frames_ready)
    return Error("take: a kept future has 1 to " + std::to_string(r.frames_ready) + " frames");
  const int M = take->numMarkers(), J = body.numJoints();
  if (r.markers != M || r.body_joints != J || take->numBodyJoints() != J)
    return Error("take: the prediction's markers or joints are not the take's");
  const Eigen::Matrix3d to_y = kYtoZ.transpose();
  const Eigen::Matrix3d At = h.A.transpose();
  const Eigen::Vector3d bt = -(At * h.b);
  const Eigen::Vector3d j0 = body.restJoints(take->betas)[0];
  take->seams.push_back(take->frames());
  for (int i = 0; i < frames; ++i) {
    const std::size_t kf = static_cast<std::size_t>(sample) * r.frames + i;
    for (int m = 0; m < M; ++m)
      put(to_y * h.frame.toWorld(at(r.marker_positions.data() + (kf * M + m) * 3)), &take->markers);
    for (int q = 0; q < engine::kBodyJoints; ++q)
      put(to_y * h.frame.toWorld(at(r.joint_positions.data() + (kf * engine::kBodyJoints + q) * 3)),
          &take->joints);
    engine::BodyPose c;
    c.axis_angles.assign(r.poses.begin() + kf * 3 * J, r.poses.begin() + (kf + 1) * 3 * J);
    c.translation = at(r.translations.data() + kf * 3).cast<double>();
    const engine::BodyPose w = engine::movedRigidly(c, j0, At, bt);
    take->poses.insert(take->poses.end(), w.axis_angles.begin(), w.axis_angles.end());
    put(w.translation, &take->trans);
  }
  return engine::Status::Ok();
}

engine::Expected<PickRule> parsePickRule(const std::string& name) {
  for (PickRule r : {PickRule::kSteady, PickRule::kTypical, PickRule::kGoal, PickRule::kRandom,
                     PickRule::kFirst})
    if (name == pickRuleName(r)) return r;
  return Error("--pick: expected steady, typical, goal, random or first, got \"" +
               name.substr(0, 40) + "\"");
}

const char* pickRuleName(PickRule rule) {
  switch (rule) {
    case PickRule::kSteady:
      return "steady";
    case PickRule::kTypical:
      return "typical";
    case PickRule::kGoal:
      return "goal";
    case PickRule::kRandom:
      return "random";
    case PickRule::kFirst:
      return "first";
  }
  return "steady";
}

engine::Status ContinueOptions::validate(int future_frames) const {
  if (!(seconds > 0) || seconds > 3600)
    return Error("--seconds: expected more than 0 and at most 3600 seconds");
  if (keep_frames < 0 || keep_frames > future_frames)
    return Error("--keep: expected 0 (the whole future) to " + std::to_string(future_frames) +
                 " frames");
  if (pick != "auto") {
    MOJO_ASSIGN_OR_RETURN(const PickRule r, parsePickRule(pick));
    if (r == PickRule::kGoal && !has_goal) return Error("--pick goal needs a --goal X,Z");
  }
  if (!std::isfinite(pace) || pace > 20)
    return Error("pace: expected m/s up to 20 (< 0: the take's)");
  if (has_goal && !(std::isfinite(goal_x) && std::isfinite(goal_z) && std::abs(goal_x) < 1e5 &&
                    std::abs(goal_z) < 1e5))
    return Error("--goal: expected two finite numbers of metres (X,Z), within 100 km");
  return engine::Status::Ok();
}

PickRule ContinueOptions::rule() const {
  if (pick == "auto") return has_goal ? PickRule::kGoal : PickRule::kSteady;
  auto r = parsePickRule(pick);
  return r.ok() ? *r : PickRule::kSteady;
}

namespace {

// Mean horizontal speed (m per frame) along a path of points (Z up).
double meanSpeed(const std::vector<Eigen::Vector3d>& pelvis) {
  double s = 0;
  for (std::size_t i = 1; i < pelvis.size(); ++i)
    s += std::hypot(pelvis[i].x() - pelvis[i - 1].x(), pelvis[i].y() - pelvis[i - 1].y());
  return pelvis.size() > 1 ? s / (pelvis.size() - 1) : 0.0;
}

}  // namespace

int pickSample(const PredictionResult& r, const TakeHistory& h, const ContinueOptions& o,
               PickRule rule, int frames, unsigned long seed, double* score) {
  const int K = r.samples, F = r.frames, M = r.markers;
  frames = std::clamp(frames, 1, F);
  std::vector<int> usable;
  for (int k = 0; k < K; ++k)
    if (r.sample_errors.empty() || r.sample_errors[k].empty()) usable.push_back(k);
  if (usable.empty())
    for (int k = 0; k < K; ++k) usable.push_back(k);
  *score = 0;
  if (rule == PickRule::kFirst) return usable.front();
  if (rule == PickRule::kRandom) {
    std::mt19937_64 rng(seed);
    return usable[std::uniform_int_distribution<std::size_t>(0, usable.size() - 1)(rng)];
  }
  auto marker = [&](int k, int i, int m) {
    return at(r.marker_positions.data() + ((static_cast<std::size_t>(k) * F + i) * M + m) * 3);
  };
  if (rule == PickRule::kSteady) {
    // The typical half, then the nearest pace: the horizontal speed of the markers' centroid
    // (the history's and each future's, canonical frame).
    std::vector<std::pair<double, int>> typical;
    for (int k : usable) {
      double t = 0;
      for (int j : usable) {
        if (j == k) continue;
        double d = 0;
        for (int i = 0; i < frames; ++i)
          for (int m = 0; m < M; ++m) d += (marker(k, i, m) - marker(j, i, m)).norm();
        t += d / (frames * M);
      }
      typical.push_back({t, k});
    }
    std::sort(typical.begin(), typical.end());
    typical.resize(std::max<std::size_t>(1, (typical.size() * 4 + 4) / 5));
    const double pace = std::max(0.0, o.pace);  // m/s
    int best = typical.front().second;
    double best_score = std::numeric_limits<double>::infinity();
    for (const auto& [t, k] : typical) {
      std::vector<Eigen::Vector3d> path;
      for (int i = 0; i < frames; ++i) {
        Eigen::Vector3d c = Eigen::Vector3d::Zero();
        for (int m = 0; m < M; ++m) c += marker(k, i, m);
        path.push_back(c / M);
      }
      const double s = std::abs(meanSpeed(path) * h.fps - pace);
      if (s < best_score) best_score = s, best = k;
    }
    *score = best_score;
    return best;
  }
  int best = usable.front();
  double best_score = std::numeric_limits<double>::infinity();
  for (int k : usable) {
    double s = 0;
    if (rule == PickRule::kGoal) {
      // The pelvis (joint 0) at the last kept frame, in the world, against the goal (metres).
      const Eigen::Vector3d c =
          at(r.joint_positions.data() +
             (static_cast<std::size_t>(k) * F + frames - 1) * engine::kBodyJoints * 3);
      const Eigen::Vector3d w = h.frame.toWorld(c);  // Z up: the floor is x, y
      s = std::hypot(w.x() - o.goal_x, -w.y() - o.goal_z);
    } else {
      for (int j : usable) {
        if (j == k) continue;
        double d = 0;
        for (int i = 0; i < frames; ++i)
          for (int m = 0; m < M; ++m) d += (marker(k, i, m) - marker(j, i, m)).norm();
        s += d / (frames * M);
      }
      s /= std::max<std::size_t>(1, usable.size() - 1);
    }
    if (s < best_score) best_score = s, best = k;
  }
  *score = best_score;
  return best;
}

double takePace(const Take& take, int frames) {
  const int T = take.frames(), M = take.numMarkers();
  std::vector<Eigen::Vector3d> path;
  for (int f = std::max(0, T - frames); f < T; ++f) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int m = 0; m < M; ++m) c += at(take.markersAt(f) + 3 * m);
    path.push_back(kYtoZ * (c / M));  // Y up -> Z up: meanSpeed's floor is x, y
  }
  return meanSpeed(path) * take.fps;
}

engine::Expected<std::vector<TakeStep>> continueTake(const Predictor& predictor,
                                                     const engine::BodyModel& body,
                                                     const PredictOptions& predict,
                                                     const ContinueOptions& options, Take* take,
                                                     const std::function<void(int, int)>& progress,
                                                     const std::atomic<bool>* cancel) {
  const ModelInfo& info = predictor.info();
  MOJO_RETURN_IF_ERROR(options.validate(info.future_frames));
  if (!predict.projection)
    return Error("continue: a take is made of fitted bodies: projection must be on");
  if (!take->layout.empty() && !info.layout.empty() && take->layout != info.layout)
    return Error("continue: the take's markers are " + take->layout + "; the model predicts " +
                 info.layout);
  const int wanted = std::max(1, static_cast<int>(std::lround(options.seconds * take->fps)));
  if (take->frames() + static_cast<long>(wanted) > engine::Take::kMaxFrames)
    return Error("continue: the take would have " + std::to_string(take->frames() + wanted) +
                 " frames; a take holds at most " + std::to_string(engine::Take::kMaxFrames));
  const int keep = options.keep_frames > 0 ? options.keep_frames : info.future_frames;
  const PickRule rule = options.rule();
  ContinueOptions o_pick = options;
  if (o_pick.pace < 0) o_pick.pace = takePace(*take, info.past_frames);
  std::vector<TakeStep> steps;
  int added = 0;
  while (added < wanted) {
    if (cancel && cancel->load()) return Error("continue: cancelled");
    MOJO_ASSIGN_OR_RETURN(const TakeHistory h, takeHistory(*take, body, info.past_frames));
    PredictOptions o = predict;
    o.seed = predict.seed + steps.size();
    const auto t0 = std::chrono::steady_clock::now();
    MOJO_ASSIGN_OR_RETURN(auto r, predictor.predict(h.markers, o, {}, cancel, {}, &h.bodies));
    TakeStep step;
    step.seconds_predict =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const int frames = std::min(keep, wanted - added);
    step.seam = take->frames();
    step.seed = o.seed;
    step.rule = rule;
    bool any = false;
    for (const auto& e : r->sample_errors) any = any || e.empty();
    if (!any)
      return Error("continue: every future's projection failed at the take's frame " +
                   std::to_string(take->frames()) + " (" + r->sample_errors.front() + ")");
    step.sample = pickSample(*r, h, o_pick, rule, frames, o.seed, &step.score);
    MOJO_RETURN_IF_ERROR(appendFuture(take, h, body, *r, step.sample, frames));
    added += frames;
    steps.push_back(step);
    if (progress) progress(added, wanted);
  }
  return steps;
}

}  // namespace mojo::model
