// The built-in body's anatomy (engine/body/builtin_body.cpp): the mean body's 30 joints and
// the cones and ellipsoids around them, the 12 shape parameters' analytic transforms, and the
// smooth union of the primitives whose zero set is the skin. Metres, Y up, +X the body's left,
// +Z forward. Internal to the built-in body's build.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

namespace mojo::engine::builtin {

using Vec3 = Eigen::Vector3d;
constexpr int kJoints = 30;
constexpr int kShapes = 12;

// Joint indices (SMPL order 0-21, then the hands).
enum : int {
  kPelvis = 0,
  kLHip = 1,
  kRHip = 2,
  kSpine1 = 3,
  kLKnee = 4,
  kRKnee = 5,
  kSpine2 = 6,
  kLAnkle = 7,
  kRAnkle = 8,
  kSpine3 = 9,
  kLFoot = 10,
  kRFoot = 11,
  kNeck = 12,
  kLCollar = 13,
  kRCollar = 14,
  kHead = 15,
  kLShoulder = 16,
  kRShoulder = 17,
  kLElbow = 18,
  kRElbow = 19,
  kLWrist = 20,
  kRWrist = 21,
  kLThumb1 = 22,
  kLThumb2 = 23,
  kLFingers1 = 24,
  kLFingers2 = 25,
  kRThumb1 = 26,
  kRThumb2 = 27,
  kRFingers1 = 28,
  kRFingers2 = 29
};

// Which anthropometric transforms move a point.
enum class Region { kLeg, kFoot, kPelvis, kTorso, kNeck, kHead, kArm, kHand };
// Which radius scalings apply to a primitive.
enum class Girth { kLimb, kTorso, kChest, kAbdomen, kPelvis, kHead, kHand, kFoot };

struct Point {
  Vec3 p;
  Region region;
  int side;  // +1 left (+X), -1 right, 0 centre
};

struct Prim {
  bool cone = true;
  int owner = 0;              // the joint whose rotation moves it
  Point a, b;                 // cone axis end points (a = centre for ellipsoids)
  double r1 = 0, r2 = 0;      // cone radii at a and b
  Vec3 radii = Vec3::Zero();  // ellipsoid semi-axes
  Girth girth = Girth::kLimb;
};

struct Anatomy {
  std::array<Vec3, kJoints> joints;
  std::vector<Prim> prims;
};

// Reference levels of the mean body (metres), used by the single-parameter transforms.
constexpr double kAnkleY = 0.085, kHipY = 0.865, kPelvisY = 0.935, kShoulderY = 1.42,
                 kShoulderX = 0.175, kWristX = 0.69, kHeadY = 1.575;

// Applies shape parameter q (standard deviations) to a point of the mean body. Only first-order
// behaviour matters: the shape space is the central difference at +-1 of each parameter alone.
Vec3 transformPoint(const Point& pt, const std::array<double, kShapes>& q);
// The radius scale of a primitive of girth g under q.
double radiusScale(Girth g, const std::array<double, kShapes>& q);
// The per-axis scale of an ellipsoid under q (with radiusScale's).
Vec3 ellipsoidScale(const Prim& prim, const std::array<double, kShapes>& q);

// The mean body: joints and primitives, left side mirrored to the right.
Anatomy meanAnatomy();

// Signed distance estimate to one primitive (negative inside), metres.
double primDistance(const Prim& prim, const Vec3& p);
// Smooth union: -k log sum exp(-d_i / k) (k: blend radius, metres), with the soft-min weights
// [prims] when asked.
double field(const std::vector<Prim>& prims, const Vec3& p, double k,
             std::vector<double>* weights = nullptr);

}  // namespace mojo::engine::builtin
