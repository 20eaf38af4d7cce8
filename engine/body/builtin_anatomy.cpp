#include "engine/body/builtin_anatomy.h"

#include <algorithm>
#include <cmath>

namespace mojo::engine::builtin {

Vec3 transformPoint(const Point& pt, const std::array<double, kShapes>& q) {
  Vec3 p = pt.p;
  const double s = pt.side;
  const bool upper = pt.region != Region::kLeg && pt.region != Region::kFoot;
  const bool arm = pt.region == Region::kArm || pt.region == Region::kHand;
  // 7 head size: scale about the head joint.
  if (pt.region == Region::kHead)
    p = Vec3(0, kHeadY, 0) + (p - Vec3(0, kHeadY, 0)) * (1 + 0.06 * q[7]);
  // 10 hand size: scale about the wrist.
  if (pt.region == Region::kHand) {
    Vec3 w(s * kWristX, kShoulderY, -0.015);
    p = w + (p - w) * (1 + 0.07 * q[10]);
  }
  // 11 foot size: horizontal about the ankle, vertical from the ground.
  if (pt.region == Region::kFoot) {
    p.x() = s * 0.10 + (p.x() - s * 0.10) * (1 + 0.07 * q[11]);
    p.z() = -0.025 + (p.z() + 0.025) * (1 + 0.07 * q[11]);
    p.y() *= 1 + 0.07 * q[11];
  }
  // 4 arm length: along the arm from the shoulder; the hand moves with the wrist.
  if (pt.region == Region::kArm)
    p.x() = s * kShoulderX + (p.x() - s * kShoulderX) * (1 + 0.035 * q[4]);
  if (pt.region == Region::kHand) p.x() += s * (kWristX - kShoulderX) * 0.035 * q[4];
  // 2 shoulder breadth: the arms move out.
  if (arm) p.x() += s * 0.009 * q[2];
  // 3 hip breadth: the legs move out.
  if (!upper) p.x() += s * 0.008 * q[3];
  // 5 leg length: legs stretch above the ankle, the upper body rises.
  if (pt.region == Region::kLeg && p.y() > kAnkleY)
    p.y() = kAnkleY + (p.y() - kAnkleY) * (1 + 0.04 * q[5]);
  if (upper) p.y() += (kHipY - kAnkleY) * 0.04 * q[5];
  // 6 torso length: the torso stretches above the pelvis, neck, head and arms rise.
  if (pt.region == Region::kTorso && p.y() > kPelvisY)
    p.y() = kPelvisY + (p.y() - kPelvisY) * (1 + 0.045 * q[6]);
  if (pt.region == Region::kNeck || pt.region == Region::kHead || arm)
    p.y() += (kShoulderY - kPelvisY) * 0.045 * q[6];
  // 0 stature: everything scales from the ground and the body axis.
  p *= 1 + 0.045 * q[0];
  return p;
}

double radiusScale(Girth g, const std::array<double, kShapes>& q) {
  double k = 1 + 0.045 * q[0];
  switch (g) {
    case Girth::kHead:
      return k * (1 + 0.06 * q[7]);
    case Girth::kHand:
      return k * (1 + 0.07 * q[10]);
    case Girth::kFoot:
      return k * (1 + 0.07 * q[11]);
    default:
      return k * (1 + 0.10 * q[1]);
  }
}

Vec3 ellipsoidScale(const Prim& prim, const std::array<double, kShapes>& q) {
  Vec3 s = Vec3::Constant(radiusScale(prim.girth, q));
  if (prim.girth == Girth::kChest) s.z() *= 1 + 0.10 * q[8], s.x() *= 1 + 0.04 * q[2];
  if (prim.girth == Girth::kAbdomen) s.x() *= 1 + 0.15 * q[9], s.z() *= 1 + 0.15 * q[9];
  if (prim.girth == Girth::kPelvis) s.x() *= 1 + 0.06 * q[3];
  if (prim.girth == Girth::kTorso) s.y() *= 1 + 0.045 * q[6];
  return s;
}

namespace {

// Builds the mean body's joints and primitives (metres, Y up, +X left, +Z forward).
struct AnatomyBuilder {
  Anatomy a;
  void joint(int j, double x, double y, double z) { a.joints[j] = Vec3(x, y, z); }
  void cone(int owner, Point p, Point q, double r1, double r2, Girth g) {
    Prim prim;
    prim.cone = true, prim.owner = owner, prim.a = p, prim.b = q, prim.r1 = r1, prim.r2 = r2,
    prim.girth = g;
    a.prims.push_back(prim);
  }
  void ellipsoid(int owner, Point c, Vec3 radii, Girth g) {
    Prim prim;
    prim.cone = false, prim.owner = owner, prim.a = c, prim.b = c, prim.radii = radii,
    prim.girth = g;
    a.prims.push_back(prim);
  }
  // The point at joint j (set before).
  Point at(int j, Region r, int side) const { return Point{a.joints[j], r, side}; }
};

Point P(double x, double y, double z, Region r, int side) { return Point{Vec3(x, y, z), r, side}; }

// One side's joints; s = +1 left, -1 right.
struct Side {
  int hip, knee, ankle, foot, collar, shoulder, elbow, wrist, thumb1, thumb2, fingers1, fingers2;
  double s;
};

// The spine's joints, then the torso, neck and head primitives.
void addTrunk(AnatomyBuilder* b) {
  b->joint(kPelvis, 0, kPelvisY, 0);
  b->joint(kSpine1, 0, 1.045, -0.01);
  b->joint(kSpine2, 0, 1.17, -0.015);
  b->joint(kSpine3, 0, 1.29, -0.01);
  b->joint(kNeck, 0, 1.49, -0.02);
  b->joint(kHead, 0, kHeadY, 0.0);
  // Torso, neck and head.
  b->ellipsoid(kPelvis, P(0, 0.925, -0.01, Region::kPelvis, 0), Vec3(0.160, 0.100, 0.112),
               Girth::kPelvis);
  b->ellipsoid(kSpine1, P(0, 1.07, 0.0, Region::kTorso, 0), Vec3(0.140, 0.150, 0.105),
               Girth::kAbdomen);
  b->ellipsoid(kSpine2, P(0, 1.18, -0.005, Region::kTorso, 0), Vec3(0.148, 0.140, 0.107),
               Girth::kChest);
  b->ellipsoid(kSpine3, P(0, 1.30, 0.0, Region::kTorso, 0), Vec3(0.160, 0.145, 0.112),
               Girth::kChest);
  b->cone(kNeck, P(0, 1.40, -0.025, Region::kNeck, 0), P(0, 1.565, -0.005, Region::kNeck, 0), 0.062,
          0.052, Girth::kLimb);
  b->ellipsoid(kHead, P(0, 1.635, 0.012, Region::kHead, 0), Vec3(0.080, 0.106, 0.097),
               Girth::kHead);
  b->ellipsoid(kHead, P(0, 1.568, 0.040, Region::kHead, 0), Vec3(0.058, 0.048, 0.058),
               Girth::kHead);  // jaw
  b->ellipsoid(kHead, P(0, 1.612, 0.104, Region::kHead, 0), Vec3(0.012, 0.020, 0.018),
               Girth::kHead);  // nose
}

void addSideJoints(const Side& sd, AnatomyBuilder* b) {
  const double s = sd.s;
  b->joint(sd.hip, s * 0.085, kHipY, 0.0);
  b->joint(sd.knee, s * 0.095, 0.49, 0.01);
  b->joint(sd.ankle, s * 0.10, kAnkleY, -0.025);
  b->joint(sd.foot, s * 0.105, 0.025, 0.10);
  b->joint(sd.collar, s * 0.07, 1.43, -0.01);
  b->joint(sd.shoulder, s * kShoulderX, kShoulderY, -0.015);
  b->joint(sd.elbow, s * 0.445, kShoulderY, -0.025);
  b->joint(sd.wrist, s * kWristX, kShoulderY, -0.015);
  b->joint(sd.thumb1, s * 0.715, 1.41, 0.02);
  b->joint(sd.thumb2, s * 0.745, 1.405, 0.045);
  b->joint(sd.fingers1, s * 0.785, kShoulderY, -0.01);
  b->joint(sd.fingers2, s * 0.83, kShoulderY, -0.01);
}

// The side's pelvis, leg and foot primitives.
void addLeg(const Side& sd, AnatomyBuilder* b) {
  const double s = sd.s;
  const int i = s > 0 ? 1 : -1;
  // Pelvis sides and buttocks move with the pelvis.
  b->ellipsoid(kPelvis, P(s * 0.075, 0.87, -0.045, Region::kPelvis, i), Vec3(0.082, 0.088, 0.085),
               Girth::kPelvis);
  // Leg.
  b->cone(sd.hip, P(s * 0.088, 0.86, -0.005, Region::kLeg, i), b->at(sd.knee, Region::kLeg, i),
          0.080, 0.051, Girth::kLimb);
  b->cone(sd.knee, b->at(sd.knee, Region::kLeg, i), b->at(sd.ankle, Region::kLeg, i), 0.049, 0.033,
          Girth::kLimb);
  b->ellipsoid(sd.knee, P(s * 0.097, 0.36, -0.025, Region::kLeg, i), Vec3(0.047, 0.10, 0.048),
               Girth::kLimb);  // calf
  // Foot: heel to the ball (ankle), ball to the toe tips (foot joint).
  b->cone(sd.ankle, P(s * 0.10, 0.040, -0.060, Region::kFoot, i),
          P(s * 0.105, 0.028, 0.10, Region::kFoot, i), 0.038, 0.030, Girth::kFoot);
  b->cone(sd.foot, P(s * 0.105, 0.028, 0.10, Region::kFoot, i),
          P(s * 0.11, 0.022, 0.175, Region::kFoot, i), 0.028, 0.019, Girth::kFoot);
}

// The side's shoulder girdle, arm and hand primitives.
void addArm(const Side& sd, AnatomyBuilder* b) {
  const double s = sd.s;
  const int i = s > 0 ? 1 : -1;
  b->cone(sd.collar, P(s * 0.05, 1.40, -0.015, Region::kTorso, i),
          P(s * 0.16, 1.415, -0.015, Region::kArm, i), 0.068, 0.055, Girth::kLimb);
  b->ellipsoid(sd.shoulder, P(s * 0.19, 1.425, -0.015, Region::kArm, i), Vec3(0.060, 0.055, 0.055),
               Girth::kLimb);
  b->cone(sd.shoulder, b->at(sd.shoulder, Region::kArm, i), b->at(sd.elbow, Region::kArm, i), 0.050,
          0.038, Girth::kLimb);
  b->cone(sd.elbow, b->at(sd.elbow, Region::kArm, i), b->at(sd.wrist, Region::kArm, i), 0.037,
          0.026, Girth::kLimb);
  b->ellipsoid(sd.wrist, P(s * 0.738, kShoulderY, -0.008, Region::kHand, i),
               Vec3(0.052, 0.016, 0.042), Girth::kHand);
  b->ellipsoid(sd.fingers1, P(s * 0.805, kShoulderY, -0.01, Region::kHand, i),
               Vec3(0.028, 0.0125, 0.038), Girth::kHand);
  b->ellipsoid(sd.fingers2, P(s * 0.848, kShoulderY, -0.01, Region::kHand, i),
               Vec3(0.030, 0.0115, 0.036), Girth::kHand);
  b->cone(sd.thumb1, b->at(sd.thumb1, Region::kHand, i), b->at(sd.thumb2, Region::kHand, i), 0.0125,
          0.011, Girth::kHand);
  b->cone(sd.thumb2, b->at(sd.thumb2, Region::kHand, i), P(s * 0.77, 1.40, 0.062, Region::kHand, i),
          0.011, 0.009, Girth::kHand);
}

}  // namespace

// The mean body: joints and primitives, left side mirrored to the right.
Anatomy meanAnatomy() {
  AnatomyBuilder b;
  addTrunk(&b);
  const Side sides[2] = {{kLHip, kLKnee, kLAnkle, kLFoot, kLCollar, kLShoulder, kLElbow, kLWrist,
                          kLThumb1, kLThumb2, kLFingers1, kLFingers2, 1.0},
                         {kRHip, kRKnee, kRAnkle, kRFoot, kRCollar, kRShoulder, kRElbow, kRWrist,
                          kRThumb1, kRThumb2, kRFingers1, kRFingers2, -1.0}};
  for (const Side& sd : sides) {
    addSideJoints(sd, &b);
    addLeg(sd, &b);
    addArm(sd, &b);
  }
  return b.a;
}

// Signed distance estimate to one primitive (negative inside).
double primDistance(const Prim& prim, const Vec3& p) {
  if (prim.cone) {
    Vec3 ab = prim.b.p - prim.a.p;
    double t = std::clamp((p - prim.a.p).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    return (p - (prim.a.p + t * ab)).norm() - (prim.r1 + t * (prim.r2 - prim.r1));
  }
  Vec3 u = (p - prim.a.p).cwiseQuotient(prim.radii);
  return (u.norm() - 1.0) * prim.radii.minCoeff();
}

// Smooth union: -k log sum exp(-d_i / k), with the soft-min weights when asked.
double field(const std::vector<Prim>& prims, const Vec3& p, double k,
             std::vector<double>* weights) {
  double dmin = 1e9;
  static thread_local std::vector<double> d;
  d.resize(prims.size());
  for (std::size_t i = 0; i < prims.size(); ++i)
    dmin = std::min(dmin, d[i] = primDistance(prims[i], p));
  double sum = 0;
  for (std::size_t i = 0; i < prims.size(); ++i) sum += std::exp(-(d[i] - dmin) / k);
  if (weights) {
    weights->resize(prims.size());
    for (std::size_t i = 0; i < prims.size(); ++i)
      (*weights)[i] = std::exp(-(d[i] - dmin) / k) / sum;
  }
  return dmin - k * std::log(sum);
}

}  // namespace mojo::engine::builtin
