#include "app/studio/scene_builder.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "engine/body/skinned_mesh.h"
#include "engine/body/smpl_skeleton.h"

namespace mojo::app {
namespace {

constexpr Rgba kHistoryColor = {0.62f, 0.66f, 0.74f, 1.0f};
constexpr Rgba kTruthColor = {0.30f, 0.72f, 0.36f, 0.35f};

// Per-joint slerp between two axis-angle poses (t in [0, 1]); translation lerped.
engine::BodyPose interpolate(const engine::BodyPose& a, const engine::BodyPose& b, double t) {
  if (t <= 0) return a;
  if (t >= 1) return b;
  engine::BodyPose p = a;
  const int J = static_cast<int>(a.axis_angles.size() / 3);
  for (int j = 0; j < J; ++j) {
    const Eigen::Quaterniond qa(engine::jointRotation(a, j)), qb(engine::jointRotation(b, j));
    engine::setJointRotation(&p, j, qa.slerp(t, qb).toRotationMatrix());
  }
  p.translation = (1 - t) * a.translation + t * b.translation;
  return p;
}

engine::BodyPose predictedPose(const model::PredictionResult& r, int k, int f) {
  engine::BodyPose p;
  const int J3 = 3 * r.body_joints;
  const float* a = r.poses.data() + (static_cast<std::size_t>(k) * r.frames + f) * J3;
  p.axis_angles.assign(a, a + J3);
  const float* t = r.translations.data() + (static_cast<std::size_t>(k) * r.frames + f) * 3;
  p.translation = {t[0], t[1], t[2]};
  p.betas = r.betas;
  return p;
}

const float* predictedMarkers(const model::PredictionResult& r, int k, int f) {
  return r.marker_positions.data() + (static_cast<std::size_t>(k) * r.frames + f) * r.markers * 3;
}

struct Box {
  Vec3 lo = {1e9f, 1e9f, 1e9f}, hi = {-1e9f, -1e9f, -1e9f};
  void add(const Vec3& p, float pad = 0) {
    for (int i = 0; i < 3; ++i)
      lo[i] = std::min(lo[i], p[i] - pad), hi[i] = std::max(hi[i], p[i] + pad);
  }
  bool empty() const { return lo[0] > hi[0]; }
};

// Where each shown sample goes: offsets across the direction of travel (line-up) or on a grid.
struct Placement {
  Vec3 across = {1, 0, 0}, along = {0, 0, 1};
};

Placement placementFor(const SceneInputs& in) {
  Placement p;
  if (!in.document) return p;
  const auto a = in.document->bodyAt(in.window, 0).translation;
  const auto b = in.document->bodyAt(in.window, in.document->windowFrames() - 1).translation;
  double dx = b[0] - a[0], dz = b[2] - a[2];
  const double len = std::hypot(dx, dz);
  if (len < 0.3)
    dx = 0, dz = 1;  // standing still: line up along X
  else
    dx /= len, dz /= len;
  p.along = {float(dx), 0, float(dz)};
  p.across = {float(dz), 0, float(-dx)};
  return p;
}

Vec3 offsetFor(const StudioSettings& s, const Placement& pl, int slot, int slots) {
  if (s.layout == SampleLayout::kOverlay || slots <= 1) return {0, 0, 0};
  float u = 0, v = 0;
  if (s.layout == SampleLayout::kLineUp) {
    u = (slot - 0.5f * (slots - 1)) * s.spacing;
  } else {
    const int cols = static_cast<int>(std::ceil(std::sqrt(double(slots))));
    const int rows = (slots + cols - 1) / cols;
    u = (slot % cols - 0.5f * (cols - 1)) * s.spacing;
    v = -(slot / cols - 0.5f * (rows - 1)) * s.spacing * 1.6f;
  }
  return {u * pl.across[0] + v * pl.along[0], 0, u * pl.across[2] + v * pl.along[2]};
}

void addBody(Scene* scene, Box* box, const engine::BodyModel& body, int mesh,
             const engine::BodyPose& pose, const Vec3& offset, Rgba color, bool shadow,
             const engine::BodyPose* truth = nullptr) {
  const Eigen::Vector3d shift(offset[0], offset[1], offset[2]);
  engine::BodyPose p = pose;
  p.translation += shift;
  BodyInstance b;
  b.mesh = mesh;
  const auto g = engine::jointWorldTransforms(body, p);  // once: bones, box and shadow
  b.bones = engine::skinningTransforms(g, body.restJoints(p.betas));
  b.color = color;
  if (truth) {
    // The error colour map of a body: each vertex's distance to the same vertex in the ground
    // truth's pose placed at this body's pelvis (pose error; the markers show the global error).
    engine::BodyPose t = *truth;
    t.translation = p.translation;
    t.betas = pose.betas;
    b.truth_bones = engine::skinningTransforms(body, t);
  }
  scene->bodies.push_back(std::move(b));
  for (const auto& t : g)
    box->add({float(t.translation()[0]), float(t.translation()[1]), float(t.translation()[2])},
             0.15f);
  box->add({float(g[0].translation()[0]), 0.0f, float(g[0].translation()[2])});
  if (shadow)
    scene->shadows.push_back(
        {float(g[0].translation()[0]), float(g[0].translation()[2]), 0.32f, 0.45f * color[3]});
}

void addSkeleton(Scene* scene, const engine::BodyModel& body, const engine::BodyPose& pose,
                 const Vec3& offset, Rgba color) {
  engine::BodyPose p = pose;
  p.translation += Eigen::Vector3d(offset[0], offset[1], offset[2]);
  const auto g = engine::jointWorldTransforms(body, p);
  const int J = std::min(engine::kBodyJoints, body.numJoints());  // the body joints (no fingers)
  for (int j = 1; j < J; ++j) {
    const int q = body.arrays().parents[j];
    if (q < 0) continue;
    auto v = [&](int i) {
      return Vec3{float(g[i].translation()[0]), float(g[i].translation()[1]),
                  float(g[i].translation()[2])};
    };
    scene->lines.push_back({v(q), color});
    scene->lines.push_back({v(j), color});
  }
}

void addMarkers(Scene* scene, Box* box, const float* markers, const float* truth, int M,
                const Vec3& offset, Rgba color, bool error_colors) {
  for (int m = 0; m < M; ++m) {
    Vec3 c = canonicalToModel(markers + 3 * m);
    for (int a = 0; a < 3; ++a) c[a] += offset[a];
    Rgba col = color;
    if (error_colors && truth) {
      const float* t = truth + 3 * m;
      const float* q = markers + 3 * m;
      col = errorColor(std::sqrt((q[0] - t[0]) * (q[0] - t[0]) + (q[1] - t[1]) * (q[1] - t[1]) +
                                 (q[2] - t[2]) * (q[2] - t[2])));
    }
    col[3] = 1.0f;
    scene->spheres.push_back({c, 0.016f, col});
    box->add(c, 0.05f);
  }
}

}  // namespace

Rgba sampleColor(int k) {
  // Golden-angle hues at fixed saturation and value: neighbours differ, any K stays distinct.
  const double h = std::fmod(0.07 + k * 0.618033988749895, 1.0) * 6.0;
  const double s = 0.55, v = 0.92, c = v * s, x = c * (1 - std::fabs(std::fmod(h, 2.0) - 1));
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(h)) {
    case 0:
      r = c, g = x;
      break;
    case 1:
      r = x, g = c;
      break;
    case 2:
      g = c, b = x;
      break;
    case 3:
      g = x, b = c;
      break;
    case 4:
      r = x, b = c;
      break;
    default:
      r = c, b = x;
      break;
  }
  const double m = v - c;
  return {float(r + m), float(g + m), float(b + m), 1.0f};
}

Rgba errorColor(double metres) {
  // Blue (0) -> cyan -> green -> yellow -> red (>= 0.5 m).
  const double t = std::clamp(metres / 0.5, 0.0, 1.0) * 4.0;
  const double stops[5][3] = {
      {0.15, 0.3, 0.95}, {0.1, 0.8, 0.9}, {0.2, 0.8, 0.2}, {0.95, 0.85, 0.1}, {0.9, 0.15, 0.1}};
  const int i = std::min(3, static_cast<int>(t));
  const double f = t - i;
  Rgba c = {1, 1, 1, 1};
  for (int a = 0; a < 3; ++a) c[a] = float(stops[i][a] * (1 - f) + stops[i + 1][a] * f);
  return c;
}

namespace {

// The shown frame of one buildScene call and what every step draws from. Frames are window
// frames at 15 fps: 0..P-1 observed, P..T-1 the future.
struct FrameView {
  const SceneInputs& in;
  const StudioSettings& s;
  const ClipDocument& d;
  const engine::BodyModel& body;
  const model::PredictionResult* r;  // may be null
  int P, T, M;                       // observed frames, window frames, markers
  double frame;                      // the shown frame, clamped to [0, T - 1]
  int f0, f1;                        // the frames either side of it
  double t;                          // frame - f0, in [0, 1)
  Placement pl;
  bool overlay;
  // From the last observed frame on, futures show; overlaid, only after it: at that frame every
  // sample and the observed body are the same body (they would z-fight).
  bool in_future;
  std::vector<int> samples;  // the shown samples (0-based), solo respected
  int slots;                 // slot 0 holds the observed body and the recorded future
  Vec3 origin;               // slot 0's offset

  explicit FrameView(const SceneInputs& inputs)
      : in(inputs),
        s(*inputs.settings),
        d(*inputs.document),
        body(*inputs.body),
        r(inputs.prediction.get()),
        P(d.pastFrames()),
        T(d.windowFrames()),
        M(d.markers()),
        frame(std::clamp(inputs.frame, 0.0, double(T - 1))),
        f0(static_cast<int>(std::floor(frame))),
        f1(std::min(T - 1, f0 + 1)),
        t(frame - f0),
        pl(placementFor(inputs)),
        overlay(s.layout == SampleLayout::kOverlay),
        in_future(overlay ? frame >= P : frame >= P - 1) {
    if (r && in_future) {
      for (int k = 0; k < r->samples; ++k)
        if (s.solo == 0 || s.solo == k + 1) samples.push_back(k);
    }
    slots = 1 + shown();
    origin = overlay ? Vec3{0, 0, 0} : offsetFor(s, pl, 0, slots);
  }
  int shown() const { return static_cast<int>(samples.size()); }
  // The observed (edited) body of window frame f.
  engine::BodyPose bodyAt(int f) const {
    auto p = d.bodyAt(in.window, f);
    return in.edits && f < P ? applyEdits(*in.edits, p) : p;
  }
  // Whether the clip recorded window frame fr (false past its end).
  bool recorded(double fr) const { return fr <= P - 1 + d.recordedFutureFrames(in.window); }
  // The recorded body at a fractional frame.
  engine::BodyPose truthPose(double fr) const {
    const int a = static_cast<int>(std::floor(fr)), b = std::min(T - 1, a + 1);
    return interpolate(bodyAt(a), bodyAt(b), fr - a);
  }
};

// The observed body: solid during the history; a faint ghost of its last frame afterwards.
void addObserved(const FrameView& v, Scene* scene, Box* box) {
  const StudioSettings& s = v.s;
  const int truth_mesh = v.in.truth_mesh;
  if (!v.in_future || (v.frame < v.P && v.shown() == 0)) {
    const double shown_frame = std::min(v.frame, double(v.P - 1));
    if (s.show_body && truth_mesh >= 0)
      addBody(scene, box, v.body, truth_mesh, v.truthPose(shown_frame), v.origin, kHistoryColor,
              true);
    if (s.show_skeleton)
      addSkeleton(scene, v.body, v.truthPose(shown_frame), v.origin, {0.2f, 0.2f, 0.25f, 1});
    if (s.show_markers) {
      const int f = std::min(v.f0, v.P - 1);
      addMarkers(scene, box,
                 v.in.history_markers
                     ? v.in.history_markers->data() + static_cast<std::size_t>(f) * v.M * 3
                     : v.d.markersAt(v.in.window, f),
                 nullptr, v.M, v.origin, {0.25f, 0.3f, 0.4f, 1}, false);
    }
  } else if (s.show_history && s.show_body && truth_mesh >= 0 && v.shown() > 0) {
    Rgba c = kHistoryColor;
    c[3] = 0.25f;
    addBody(scene, box, v.body, truth_mesh, v.bodyAt(v.P - 1), v.origin, c, false);
    scene->bodies.back().coarse = v.in.coarse_samples && v.shown() > 1;  // a faint ghost
  }
}

// The recorded future (ground truth), in slot 0.
void addRecordedFuture(const FrameView& v, Scene* scene, Box* box) {
  const StudioSettings& s = v.s;
  // Nothing past the clip's end (a prediction from near or at it).
  if (!s.show_ground_truth || v.frame < v.P || !v.recorded(v.frame)) return;
  const int truth_mesh = v.in.truth_mesh;
  if (s.show_body && truth_mesh >= 0)
    addBody(scene, box, v.body, truth_mesh, v.truthPose(v.frame), v.origin, kTruthColor, false);
  if (s.show_markers)
    addMarkers(scene, box, v.d.markersAt(v.in.window, v.f0), nullptr, v.M, v.origin,
               {0.2f, 0.6f, 0.25f, 1}, false);
  if (s.show_skeleton)
    addSkeleton(scene, v.body, v.truthPose(v.frame), v.origin, {0.15f, 0.5f, 0.2f, 1});
}

// One shown future and how it is drawn. Prediction frame i = window frame P + i.
struct ShownSample {
  int k = 0;                    // the sample (0-based)
  Vec3 off = {0, 0, 0};         // its slot's offset, metres
  Rgba col = {1, 1, 1, 1};      // its colour, alpha = the overlay opacity
  float alpha = 1.0f;           // the overlay opacity
  int i0 = 0, i1 = 0;           // prediction frames either side of the shown one (computed ones)
  bool bodies = false;          // the prediction has bodies and a mesh to draw them with
  bool coarse = false;          // drawn with the coarse mesh
  Eigen::Vector3d pelvis_rest;  // J_0(beta) of the prediction's shape (trails only)
};

// The sample's body at the shown frame. Between the last observed frame and the first
// predicted one: blended from the history.
engine::BodyPose samplePose(const FrameView& v, const ShownSample& smp) {
  engine::BodyPose pose;
  if (!smp.bodies) return pose;
  const model::PredictionResult& r = *v.r;
  if (v.frame < v.P) {
    pose = interpolate(v.bodyAt(v.P - 1), predictedPose(r, smp.k, 0), v.frame - (v.P - 1));
    pose.betas = r.betas;
  } else {
    pose = interpolate(predictedPose(r, smp.k, smp.i0), predictedPose(r, smp.k, smp.i1),
                       smp.i1 > smp.i0 ? v.t : 0.0);
  }
  return pose;
}

// Fading copies of the sample's body every ghost_step frames back.
void addGhosts(const FrameView& v, const ShownSample& smp, Scene* scene, Box* box) {
  const StudioSettings& s = v.s;
  for (int g = 1; g <= s.ghost_count; ++g) {
    const int gi = smp.i0 - g * s.ghost_step;
    if (gi < 0) break;
    Rgba c = smp.col;
    c[3] = smp.alpha * 0.35f * (1.0f - float(g) / (s.ghost_count + 1));
    addBody(scene, box, v.body, v.in.prediction_mesh, predictedPose(*v.r, smp.k, gi), smp.off, c,
            false);
    scene->bodies.back().coarse = smp.coarse;
  }
}

// The pelvis on the floor: J_0(beta) + translation of each predicted frame up to the shown one.
void addTrail(const FrameView& v, const ShownSample& smp, Scene* scene) {
  const model::PredictionResult& r = *v.r;
  Rgba c = smp.col;
  c[3] = 1;
  auto pelvis = [&](int i) {
    const float* t = r.translations.data() + (static_cast<std::size_t>(smp.k) * r.frames + i) * 3;
    return Vec3{float(t[0] + smp.pelvis_rest[0] + smp.off[0]), 0.01f,
                float(t[2] + smp.pelvis_rest[2] + smp.off[2])};
  };
  for (int i = 1; i <= smp.i0; ++i) {
    scene->lines.push_back({pelvis(i - 1), c});
    scene->lines.push_back({pelvis(i), c});
  }
}

// One future: body (error-coloured against the recorded future if asked), skeleton, markers,
// ghosts and trail.
void addSample(const FrameView& v, const ShownSample& smp, Scene* scene, Box* box) {
  const StudioSettings& s = v.s;
  const engine::BodyPose pose = samplePose(v, smp);
  if (s.show_body && smp.bodies) {
    const bool error_map = s.error_colors && v.frame >= v.P && v.recorded(v.frame);
    const engine::BodyPose truth = error_map ? v.truthPose(v.frame) : engine::BodyPose();
    addBody(scene, box, v.body, v.in.prediction_mesh, pose, smp.off, smp.col, true,
            error_map ? &truth : nullptr);
    scene->bodies.back().coarse = smp.coarse;
  }
  if (s.show_skeleton && smp.bodies) {
    Rgba c = smp.col;
    c[0] *= 0.6f, c[1] *= 0.6f, c[2] *= 0.6f, c[3] = 1;
    addSkeleton(scene, v.body, pose, smp.off, c);
  }
  if (s.show_markers || !smp.bodies) {
    const float* truth = v.frame >= v.P && v.recorded(v.P + smp.i0)
                             ? v.d.markersAt(v.in.window, v.P + smp.i0)
                             : nullptr;
    addMarkers(scene, box, predictedMarkers(*v.r, smp.k, smp.i0), truth, v.r->markers, smp.off,
               smp.col, s.error_colors);
  }
  if (s.ghosts && smp.bodies && s.show_body) addGhosts(v, smp, scene, box);
  if (s.trails && smp.bodies) addTrail(v, smp, scene);
}

// The futures, one slot each after slot 0; frames not computed yet hold the last computed one.
void addFutures(const FrameView& v, Scene* scene, Box* box) {
  if (!v.r || v.shown() == 0) return;
  const model::PredictionResult& r = *v.r;
  const StudioSettings& s = v.s;
  const int ready = std::max(1, r.frames_ready);
  auto clampF = [&](int wf) { return std::clamp(wf - v.P, 0, ready - 1); };
  ShownSample smp;
  smp.i0 = clampF(v.f0), smp.i1 = clampF(v.f1);
  smp.bodies = r.hasBodies() && v.in.prediction_mesh >= 0;
  smp.alpha = v.overlay && v.shown() > 1 ? s.overlay_alpha : 1.0f;
  // Several samples in the viewport: none is the focus, each drawn with the coarse mesh.
  smp.coarse = v.in.coarse_samples && v.shown() > 1;
  smp.pelvis_rest =
      s.trails && smp.bodies ? v.body.restJoints(r.betas)[0] : Eigen::Vector3d::Zero();
  for (int n = 0; n < v.shown(); ++n) {
    smp.k = v.samples[n];
    smp.off = v.overlay ? Vec3{0, 0, 0} : offsetFor(s, v.pl, n + 1, v.slots);
    smp.col = sampleColor(smp.k);
    smp.col[3] = smp.alpha;
    addSample(v, smp, scene, box);
  }
}

// The readout at the top left: frame, seconds from the last observed frame, K, L, seed.
void addFrameText(const FrameView& v, Scene* scene) {
  const StudioSettings& s = v.s;
  char text[256];
  const double sec = (v.frame - (v.P - 1)) / v.d.data.fps;
  std::snprintf(text, sizeof text,
                "frame %.1f / %d   %s %+.2f s   K %d  L %d  seed %d  projection %s", v.frame,
                v.T - 1, v.frame < v.P ? "history" : "future", sec, v.r ? v.r->samples : s.samples,
                v.in.bands_used, s.seed, s.projection ? "on" : "off");
  scene->texts.push_back({8, 8, text, {0.1f, 0.1f, 0.12f, 1}, 1.0f});
}

}  // namespace

Scene buildScene(const SceneInputs& in, SceneSummary* summary) {
  const StudioSettings& s = *in.settings;
  Scene scene;
  scene.camera = s.camera;
  if (s.presentation) scene.background = {1, 1, 1, 1};
  scene.ground.visible = s.show_ground;
  Box box;
  int shown = 0;
  if (in.document && in.body) {
    const FrameView v(in);
    shown = v.shown();
    addObserved(v, &scene, &box);
    addRecordedFuture(v, &scene, &box);
    addFutures(v, &scene, &box);
    if (s.show_text) addFrameText(v, &scene);
  }
  // The floor under everything drawn (metres), at least 4 m across.
  if (!box.empty()) {
    scene.ground.center = {0.5f * (box.lo[0] + box.hi[0]), 0, 0.5f * (box.lo[2] + box.hi[2])};
    scene.ground.extent =
        std::max(4.0f, 0.8f * std::max(box.hi[0] - box.lo[0], box.hi[2] - box.lo[2]) + 2.0f);
  }
  if (summary) {
    summary->shown_samples = shown;
    if (!box.empty()) summary->lo = box.lo, summary->hi = box.hi;
  }
  return scene;
}

Camera autoFrameCamera(const SceneInputs& in, const std::vector<double>& frames_in) {
  Camera c = in.settings->camera;
  if (!in.document) return c;
  // The scene's box at the shown frame (and the last observed one, so the start stays in view).
  Box box;
  SceneInputs probe = in;
  std::vector<double> frames = frames_in;
  if (frames.empty()) frames = {in.frame, double(in.document->pastFrames() - 1)};
  for (double f : frames) {
    probe.frame = f;
    SceneSummary s;
    buildScene(probe, &s);
    box.add(s.lo), box.add(s.hi);
  }
  if (box.empty()) return c;
  const Placement pl = placementFor(in);
  // Look across the direction of travel: the motion runs left to right on screen.
  c.yaw_degrees = float(std::atan2(pl.across[0], pl.across[2]) * 180.0 / M_PI);
  if (in.settings->layout == SampleLayout::kLineUp) c.yaw_degrees += 35.0f;
  c.pitch_degrees = in.settings->layout == SampleLayout::kGrid ? 35.0f : 15.0f;
  box.lo[1] = 0;
  c.frame(box.lo, box.hi, float(in.width) / std::max(1, in.height));
  c.target[1] = std::max(0.8f, c.target[1]);
  return c;
}

}  // namespace mojo::app
