#include "engine/body/builtin_body.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <unordered_map>

#include "engine/motion/amass_reader.h"

namespace mojo::engine {
namespace {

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
             std::vector<double>* weights = nullptr) {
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

struct Mesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> faces;
  std::vector<Vec3> cell_lo;  // the grid cell of each vertex
};

// The regular grid of surfaceNets: nodes lo + h (i, j, k), i in 0..nx, cells between them.
struct Grid {
  Vec3 lo;
  double h = 0;
  int nx = 0, ny = 0, nz = 0;  // cells per axis
  std::size_t node(int i, int j, int k) const {
    return (static_cast<std::size_t>(k) * (ny + 1) + j) * (nx + 1) + i;
  }
  std::size_t cell(int i, int j, int k) const {
    return (static_cast<std::size_t>(k) * ny + j) * nx + i;
  }
};

// A primitive's bounding box.
Eigen::AlignedBox3d primBox(const Prim& p) {
  Eigen::AlignedBox3d b;
  if (p.cone) {
    double r = std::max(p.r1, p.r2);
    b.extend(p.a.p - Vec3::Constant(r)).extend(p.a.p + Vec3::Constant(r));
    b.extend(p.b.p - Vec3::Constant(r)).extend(p.b.p + Vec3::Constant(r));
  } else {
    b.extend(p.a.p - p.radii).extend(p.a.p + p.radii);
  }
  return b;
}

// The field at every grid node. Blocks of 8^3 nodes evaluate only the primitives within 15 cm of
// the block (the others add less than 1 mm to the smooth union); a block far from every
// primitive is outside.
std::vector<double> sampleField(const std::vector<Prim>& prims, const Grid& g, double blend) {
  const int nx = g.nx, ny = g.ny, nz = g.nz;
  std::vector<double> f(static_cast<std::size_t>(nx + 1) * (ny + 1) * (nz + 1));
  constexpr int kBlock = 8;
  constexpr double kMargin = 0.15;
  std::vector<Eigen::AlignedBox3d> boxes;
  for (const Prim& p : prims) boxes.push_back(primBox(p));
  std::vector<Prim> local;
  for (int bk = 0; bk <= nz; bk += kBlock) {
    for (int bj = 0; bj <= ny; bj += kBlock) {
      for (int bi = 0; bi <= nx; bi += kBlock) {
        Eigen::AlignedBox3d block(g.lo + g.h * Vec3(bi, bj, bk),
                                  g.lo + g.h * Vec3(bi + kBlock, bj + kBlock, bk + kBlock));
        local.clear();
        for (std::size_t i = 0; i < prims.size(); ++i) {
          if (boxes[i].exteriorDistance(block) < kMargin) local.push_back(prims[i]);
        }
        for (int k = bk; k < std::min(bk + kBlock, nz + 1); ++k) {
          for (int j = bj; j < std::min(bj + kBlock, ny + 1); ++j) {
            for (int i = bi; i < std::min(bi + kBlock, nx + 1); ++i) {
              double v = local.empty() ? 1.0 : field(local, g.lo + g.h * Vec3(i, j, k), blend);
              f[g.node(i, j, k)] =
                  v == 0.0 ? 1e-12 : v;  // no exact zeros: every crossing is strict
            }
          }
        }
      }
    }
  }
  return f;
}

// One vertex per cell crossing the surface, at the mean of its edges' crossings; returns
// cell -> vertex.
std::unordered_map<std::size_t, int> placeCellVertices(const std::vector<double>& f, const Grid& g,
                                                       Mesh* mesh) {
  static const int kCorner[8][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0},
                                    {0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};
  static const int kEdge[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3},
                                   {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  std::unordered_map<std::size_t, int> cell_vertex;
  for (int k = 0; k < g.nz; ++k) {
    for (int j = 0; j < g.ny; ++j) {
      for (int i = 0; i < g.nx; ++i) {
        double c[8];
        int inside = 0;
        for (int n = 0; n < 8; ++n) {
          c[n] = f[g.node(i + kCorner[n][0], j + kCorner[n][1], k + kCorner[n][2])];
          inside += c[n] < 0;
        }
        if (inside == 0 || inside == 8) continue;
        Vec3 sum = Vec3::Zero();
        int count = 0;
        for (const auto& e : kEdge) {
          if ((c[e[0]] < 0) == (c[e[1]] < 0)) continue;
          double t = c[e[0]] / (c[e[0]] - c[e[1]]);
          Vec3 p0(kCorner[e[0]][0], kCorner[e[0]][1], kCorner[e[0]][2]),
              p1(kCorner[e[1]][0], kCorner[e[1]][1], kCorner[e[1]][2]);
          sum += p0 + t * (p1 - p0);
          ++count;
        }
        Vec3 cell_lo = g.lo + g.h * Vec3(i, j, k);
        cell_vertex[g.cell(i, j, k)] = static_cast<int>(mesh->vertices.size());
        mesh->vertices.push_back(cell_lo + g.h * sum / count);
        mesh->cell_lo.push_back(cell_lo);
      }
    }
  }
  return cell_vertex;
}

// Two triangles of a quad, split along its shorter diagonal.
void addQuad(const int quad[4], Mesh* mesh) {
  const Vec3& a = mesh->vertices[quad[0]];
  const Vec3& b = mesh->vertices[quad[1]];
  const Vec3& c = mesh->vertices[quad[2]];
  const Vec3& d = mesh->vertices[quad[3]];
  if ((a - c).squaredNorm() <= (b - d).squaredNorm()) {
    mesh->faces.push_back({quad[0], quad[1], quad[2]});
    mesh->faces.push_back({quad[0], quad[2], quad[3]});
  } else {
    mesh->faces.push_back({quad[0], quad[1], quad[3]});
    mesh->faces.push_back({quad[1], quad[2], quad[3]});
  }
}

// Quads around every crossing grid edge; the 4 cells sharing the edge exist inside the box.
void addEdgeQuads(const std::vector<double>& f, const Grid& g,
                  const std::unordered_map<std::size_t, int>& cell_vertex, Mesh* mesh) {
  const int nx = g.nx, ny = g.ny, nz = g.nz;
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, w = (axis + 2) % 3;
    for (int k = 1; k < nz; ++k) {
      for (int j = 1; j < ny; ++j) {
        for (int i = 1; i < nx; ++i) {
          int idx[3] = {i, j, k};
          if (idx[axis] >= (axis == 0 ? nx : axis == 1 ? ny : nz)) continue;
          int n1[3] = {i, j, k};
          n1[axis] += 1;
          double f0 = f[g.node(i, j, k)], f1 = f[g.node(n1[0], n1[1], n1[2])];
          if ((f0 < 0) == (f1 < 0)) continue;
          int quad[4];
          const int du[4] = {-1, 0, 0, -1}, dw[4] = {-1, -1, 0, 0};
          for (int q = 0; q < 4; ++q) {
            int cidx[3] = {i, j, k};
            cidx[u] += du[q];
            cidx[w] += dw[q];
            quad[q] = cell_vertex.at(g.cell(cidx[0], cidx[1], cidx[2]));
          }
          // Winding (u, w) counter-clockwise gives a normal along +axis; flip when the field
          // decreases along +axis (outside -> inside).
          bool flip = f1 < f0;
          if (flip) std::swap(quad[1], quad[3]);
          addQuad(quad, mesh);
        }
      }
    }
  }
}

// Surface nets on a regular grid: one vertex per cell crossing the surface, one quad per grid
// edge crossing it, oriented along the field's gradient (outwards).
Mesh surfaceNets(const std::vector<Prim>& prims, double h, double blend) {
  Grid g;
  const Vec3 lo(-0.95, -0.03, -0.19), hi(0.95, 1.78, 0.24);
  g.lo = lo;
  g.h = h;
  g.nx = static_cast<int>(std::ceil((hi.x() - lo.x()) / h));
  g.ny = static_cast<int>(std::ceil((hi.y() - lo.y()) / h));
  g.nz = static_cast<int>(std::ceil((hi.z() - lo.z()) / h));
  const std::vector<double> f = sampleField(prims, g, blend);
  Mesh mesh;
  const auto cell_vertex = placeCellVertices(f, g, &mesh);
  addEdgeQuads(f, g, cell_vertex, &mesh);
  return mesh;
}

std::vector<std::vector<int>> neighbours(const Mesh& m) {
  std::vector<std::vector<int>> nb(m.vertices.size());
  for (const auto& f : m.faces) {
    for (int e = 0; e < 3; ++e) {
      int a = f[e], b = f[(e + 1) % 3];
      nb[a].push_back(b);
      nb[b].push_back(a);
    }
  }
  for (auto& n : nb) {
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
  }
  return nb;
}

void taubinSmooth(Mesh* m, const std::vector<std::vector<int>>& nb, int iterations, double h) {
  for (int it = 0; it < iterations; ++it) {
    for (double factor : {0.5, -0.53}) {
      std::vector<Vec3> next = m->vertices;
      for (std::size_t v = 0; v < m->vertices.size(); ++v) {
        if (nb[v].empty()) continue;
        Vec3 mean = Vec3::Zero();
        for (int n : nb[v]) mean += m->vertices[n];
        mean /= static_cast<double>(nb[v].size());
        Vec3 p = m->vertices[v] + factor * (mean - m->vertices[v]);
        // Stay inside the vertex's own grid cell: the mesh cannot fold through its neighbours.
        for (int k = 0; k < 3; ++k)
          p[k] = std::clamp(p[k], m->cell_lo[v][k] + 0.02 * h, m->cell_lo[v][k] + 0.98 * h);
        next[v] = p;
      }
      m->vertices.swap(next);
    }
  }
}

// Positions of the mesh vertices under shape parameters q, from their local coordinates on the
// primitives they belong to (weights per primitive).
std::vector<Vec3> deformVertices(
    const Mesh& mesh, const std::vector<Prim>& mean_prims,
    const std::vector<std::vector<std::pair<int, double>>>& vertex_prims,
    const std::array<double, kShapes>& q) {
  std::vector<Prim> prims = mean_prims;
  for (Prim& p : prims) {
    p.a.p = transformPoint(p.a, q);
    p.b.p = transformPoint(p.b, q);
    double s = radiusScale(p.girth, q);
    p.r1 *= s, p.r2 *= s;
    if (!p.cone) p.radii = p.radii.cwiseProduct(ellipsoidScale(p, q));
  }
  std::vector<Vec3> out(mesh.vertices.size(), Vec3::Zero());
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    const Vec3& x = mesh.vertices[v];
    for (const auto& [i, w] : vertex_prims[v]) {
      const Prim& m0 = mean_prims[i];
      const Prim& m1 = prims[i];
      Vec3 moved;
      if (m0.cone) {
        Vec3 ab = m0.b.p - m0.a.p;
        double t = std::clamp((x - m0.a.p).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
        Vec3 axis0 = m0.a.p + t * ab, axis1 = m1.a.p + t * (m1.b.p - m1.a.p);
        double r0 = m0.r1 + t * (m0.r2 - m0.r1), r1 = m1.r1 + t * (m1.r2 - m1.r1);
        moved = axis1 + (x - axis0) * (r1 / r0);
      } else {
        moved = m1.a.p + (x - m0.a.p).cwiseProduct(m1.radii.cwiseQuotient(m0.radii));
      }
      out[v] += w * moved;
    }
  }
  return out;
}

struct MarkerTarget {
  const char* name;  // left-side name (or centre); the right side mirrors x
  double x, y, z;
  bool mirrored;
  bool cmu41, ssm2;
};

// Anatomical landmark targets on the mean body (metres, left side); the marker is the nearest
// vertex. Informed by the MoSh marker descriptions (head markers at the temples above the brows
// and the back of the head, C7 at the base of the neck, heels behind the ankles, ...).
const std::vector<MarkerTarget>& markerTargets() {
  static const std::vector<MarkerTarget> k = {
      {"C7", 0, 1.47, -0.09, false, true, true},
      {"CLAV", 0, 1.41, 0.06, false, true, true},
      {"STRN", 0, 1.27, 0.12, false, true, true},
      {"T8", 0, 1.28, -0.13, false, false, true},
      {"T10", 0, 1.17, -0.12, false, true, false},
      {"MBLLY", 0, 0.99, 0.13, false, false, true},
      {"FHD", 0.045, 1.67, 0.085, true, true, true},
      {"BHD", 0.055, 1.66, -0.085, true, true, true},
      {"CHEECK", 0.045, 1.58, 0.085, true, false, true},
      {"SHO", 0.17, 1.475, -0.01, true, true, true},
      {"UPA", 0.30, 1.46, -0.02, true, true, false},
      {"BCEP", 0.31, 1.42, 0.05, true, false, true},
      {"ELB", 0.445, 1.42, -0.065, true, true, true},
      {"ELBIN", 0.445, 1.40, 0.04, true, false, true},
      {"FRM", 0.54, 1.445, -0.03, true, true, false},
      {"FRM2", 0.58, 1.42, -0.045, true, false, true},
      {"IWR", 0.69, 1.42, 0.03, true, true, true},
      {"OWR", 0.69, 1.42, -0.045, true, true, true},
      {"FIN", 0.85, 1.43, -0.01, true, true, true},
      {"THMB", 0.765, 1.40, 0.065, true, false, true},
      {"BAK", 0.10, 1.33, -0.12, true, false, true},
      {"BSH", 0.16, 1.40, -0.08, true, false, true},
      {"BUST", 0.09, 1.26, 0.12, true, false, true},
      {"FWT", 0.10, 1.00, 0.10, true, true, true},
      {"BWT", 0.08, 1.00, -0.11, true, true, true},
      {"NWST", 0.15, 1.08, 0.0, true, false, true},
      {"BUM", 0.09, 0.86, -0.13, true, false, true},
      {"THI", 0.17, 0.72, 0.0, true, true, true},
      {"FTHI", 0.12, 0.70, 0.08, true, false, true},
      {"FTHIIN", 0.05, 0.64, 0.06, true, false, true},
      {"KNE", 0.145, 0.49, 0.0, true, true, true},
      {"KNI", 0.045, 0.49, 0.0, true, false, true},
      {"SHN", 0.13, 0.32, 0.02, true, true, false},
      {"TIB", 0.13, 0.22, -0.02, true, false, true},
      {"ANK", 0.14, 0.085, -0.025, true, true, true},
      {"HEE", 0.10, 0.035, -0.10, true, true, true},
      {"TOE", 0.11, 0.02, 0.19, true, true, true},
      {"MT1", 0.075, 0.02, 0.11, true, false, true},
      {"MT5", 0.14, 0.02, 0.08, true, true, true},
      {"RSTBEEF", 0.14, 0.02, 0.11, true, false, true},
  };
  return k;
}

// SSM2-67 in MOJO's order and CMU-41 in alphabetical order (the order of formats.md section 4).
const std::vector<std::string>& ssm2Order() {
  static const std::vector<std::string> k = {
      "C7",    "CLAV",     "LANK",  "LFWT",   "LBAK",    "LBCEP", "LBSH",    "LBUM",
      "LBUST", "LCHEECK",  "LELB",  "LELBIN", "LFIN",    "LFRM2", "LFTHI",   "LFTHIIN",
      "LHEE",  "LIWR",     "LKNE",  "LKNI",   "LMT1",    "LMT5",  "LNWST",   "LOWR",
      "LBWT",  "LRSTBEEF", "LSHO",  "LTHI",   "LTHMB",   "LTIB",  "LTOE",    "MBLLY",
      "RANK",  "RFWT",     "RBAK",  "RBCEP",  "RBSH",    "RBUM",  "RBUSTLO", "RCHEECK",
      "RELB",  "RELBIN",   "RFIN",  "RFRM2",  "RFRM2IN", "RFTHI", "RFTHIIN", "RHEE",
      "RKNE",  "RKNI",     "RMT1",  "RMT5",   "RNWST",   "ROWR",  "RBWT",    "RRSTBEEF",
      "RSHO",  "RTHI",     "RTHMB", "RTIB",   "RTOE",    "STRN",  "T8",      "LFHD",
      "LBHD",  "RFHD",     "RBHD"};
  return k;
}

// Primitive influences per vertex (soft-min, 8 mm), kept where they matter (> 1e-3), normalised.
using VertexPrims = std::vector<std::vector<std::pair<int, double>>>;

VertexPrims vertexPrimInfluences(const std::vector<Prim>& prims, const Mesh& mesh) {
  const int V = static_cast<int>(mesh.vertices.size());
  VertexPrims vertex_prims(V);
  std::vector<double> w;
  for (int v = 0; v < V; ++v) {
    field(prims, mesh.vertices[v], 0.008, &w);
    double sum = 0;
    for (std::size_t i = 0; i < w.size(); ++i) {
      if (w[i] > 1e-3) vertex_prims[v].emplace_back(static_cast<int>(i), w[i]), sum += w[i];
    }
    for (auto& [i, x] : vertex_prims[v]) x /= sum;
  }
  return vertex_prims;
}

// Shape directions [V * 3, kShapes] row-major: central differences of the analytic deformation
// at +-1 SD, metres per SD.
std::vector<double> shapeDirections(const Mesh& mesh, const std::vector<Prim>& prims,
                                    const VertexPrims& vertex_prims) {
  const int V = static_cast<int>(mesh.vertices.size());
  std::vector<double> shapedirs(static_cast<std::size_t>(V) * 3 * kShapes, 0.0);
  for (int s = 0; s < kShapes; ++s) {
    std::array<double, kShapes> plus{}, minus{};
    plus[s] = 1, minus[s] = -1;
    auto vp = deformVertices(mesh, prims, vertex_prims, plus);
    auto vm = deformVertices(mesh, prims, vertex_prims, minus);
    for (int v = 0; v < V; ++v) {
      for (int k = 0; k < 3; ++k)
        shapedirs[(static_cast<std::size_t>(v) * 3 + k) * kShapes + s] =
            0.5 * (vp[v][k] - vm[v][k]);
    }
  }
  return shapedirs;
}

// Skinning weights [V, kJoints] row-major: primitive influences summed per owning joint (wider
// soft-min, 14 mm), smoothed over the mesh, the four largest kept and normalised.
std::vector<double> skinningWeights(const std::vector<Prim>& prims, const Mesh& mesh,
                                    const std::vector<std::vector<int>>& nb, int smoothing) {
  const int V = static_cast<int>(mesh.vertices.size());
  std::vector<std::array<double, kJoints>> jw(V);
  std::vector<double> w;
  for (int v = 0; v < V; ++v) {
    jw[v].fill(0.0);
    field(prims, mesh.vertices[v], 0.014, &w);
    for (std::size_t i = 0; i < w.size(); ++i) jw[v][prims[i].owner] += w[i];
  }
  for (int it = 0; it < smoothing; ++it) {
    auto next = jw;
    for (int v = 0; v < V; ++v) {
      for (int j = 0; j < kJoints; ++j) {
        double mean = 0;
        for (int n : nb[v]) mean += jw[n][j];
        next[v][j] = 0.5 * jw[v][j] + 0.5 * mean / std::max<std::size_t>(1, nb[v].size());
      }
    }
    jw.swap(next);
  }
  std::vector<double> weights(static_cast<std::size_t>(V) * kJoints, 0.0);
  for (int v = 0; v < V; ++v) {
    std::array<int, kJoints> order;
    for (int j = 0; j < kJoints; ++j) order[j] = j;
    std::partial_sort(order.begin(), order.begin() + 4, order.end(),
                      [&](int x, int y) { return jw[v][x] > jw[v][y]; });
    double sum = 0;
    for (int k = 0; k < 4; ++k) sum += jw[v][order[k]];
    for (int k = 0; k < 4; ++k) {
      double x = jw[v][order[k]] / sum;
      if (x > 1e-3) weights[static_cast<std::size_t>(v) * kJoints + order[k]] = x;
    }
    double total = 0;
    for (int j = 0; j < kJoints; ++j) total += weights[static_cast<std::size_t>(v) * kJoints + j];
    for (int j = 0; j < kJoints; ++j) weights[static_cast<std::size_t>(v) * kJoints + j] /= total;
  }
  return weights;
}

// One joint's ring of vertices: those skinned to the joint, its parent or its children
// (influence > 0.3), nearest first; at least 8, at most 60. Empty when fewer than 8 exist.
std::vector<int> jointRing(const BodyModelArrays& a, const Mesh& mesh, const Vec3& c, int j,
                           double* dmin) {
  const int V = static_cast<int>(mesh.vertices.size());
  std::vector<std::pair<double, int>> cand;
  for (int v = 0; v < V; ++v) {
    double infl = a.weights[static_cast<std::size_t>(v) * kJoints + j];
    if (a.parents[j] >= 0) infl += a.weights[static_cast<std::size_t>(v) * kJoints + a.parents[j]];
    for (int ch = 0; ch < kJoints; ++ch) {
      if (a.parents[ch] == j) infl += a.weights[static_cast<std::size_t>(v) * kJoints + ch];
    }
    if (infl > 0.3) cand.emplace_back((mesh.vertices[v] - c).norm(), v);
  }
  std::sort(cand.begin(), cand.end());
  if (cand.size() < 8) return {};
  *dmin = cand[0].first;
  std::vector<int> ring;
  for (const auto& [d, v] : cand) {
    if (d < 1.6 * *dmin + 0.015 || ring.size() < 8) ring.push_back(v);
    if (ring.size() >= 60) break;
  }
  return ring;
}

// Joint regressor [kJoints, V] row-major: per joint Gaussian weights over its ring, corrected to
// reproduce the joint exactly (and sum to 1).
Expected<std::vector<double>> jointRegressor(const BodyModelArrays& a, const Mesh& mesh,
                                             const Anatomy& anatomy) {
  const int V = static_cast<int>(mesh.vertices.size());
  std::vector<double> regressor(static_cast<std::size_t>(kJoints) * V, 0.0);
  for (int j = 0; j < kJoints; ++j) {
    const Vec3& c = anatomy.joints[j];
    double dmin = 0;
    const std::vector<int> ring = jointRing(a, mesh, c, j, &dmin);
    if (ring.empty())
      return Error("builtin body: too few vertices around joint " + a.joint_names[j]);
    const int n = static_cast<int>(ring.size());
    Eigen::VectorXd w0(n);
    const double sigma = dmin + 0.01;
    for (int i = 0; i < n; ++i)
      w0[i] = std::exp(-std::pow((mesh.vertices[ring[i]] - c).norm() / sigma, 2));
    w0 /= w0.sum();
    Eigen::MatrixXd A(4, n);
    for (int i = 0; i < n; ++i) A.col(i) << mesh.vertices[ring[i]], 1.0;
    Eigen::Vector4d b(c.x(), c.y(), c.z(), 1.0);
    Eigen::VectorXd wr = w0 + A.transpose() * (A * A.transpose()).ldlt().solve(b - A * w0);
    for (int i = 0; i < n; ++i) regressor[static_cast<std::size_t>(j) * V + ring[i]] = wr[i];
  }
  return regressor;
}

int nearestVertex(const Mesh& mesh, const Vec3& target) {
  int best = 0;
  double bd = 1e9;
  for (int v = 0; v < static_cast<int>(mesh.vertices.size()); ++v) {
    double d = (mesh.vertices[v] - target).squaredNorm();
    if (d < bd) bd = d, best = v;
  }
  return best;
}

// Markers: the vertex nearest to each landmark target, by marker name (L/R prefixed when
// mirrored), plus SSM2's RBUSTLO and RFRM2IN.
std::map<std::string, int> markerVertices(const Mesh& mesh) {
  std::map<std::string, int> marker_vertex;
  for (const MarkerTarget& t : markerTargets()) {
    for (int side : {1, -1}) {
      if (!t.mirrored && side < 0) continue;
      Vec3 target(side * t.x, t.y, t.z);
      std::string name = t.mirrored ? std::string(side > 0 ? "L" : "R") + t.name : t.name;
      marker_vertex[name] = nearestVertex(mesh, target);
    }
  }
  marker_vertex["RBUSTLO"] = marker_vertex["RBUST"];
  marker_vertex["RFRM2IN"] = nearestVertex(mesh, Vec3(-0.58, 1.40, 0.03));
  return marker_vertex;
}

MarkerLayout makeLayout(const std::map<std::string, int>& marker_vertex, const std::string& name,
                        const std::vector<std::string>& order) {
  MarkerLayout l;
  l.name = name;
  l.surface_model_type = "mojo-builtin";
  for (const auto& m : order) {
    l.names.push_back(m);
    l.vertex_ids.push_back(marker_vertex.at(m));
  }
  return l;
}

// CMU-41's marker names in alphabetical order.
std::vector<std::string> cmu41Order() {
  std::vector<std::string> cmu;
  for (const MarkerTarget& t : markerTargets()) {
    if (!t.cmu41) continue;
    if (t.mirrored) {
      cmu.push_back(std::string("L") + t.name);
      cmu.push_back(std::string("R") + t.name);
    } else {
      cmu.push_back(t.name);
    }
  }
  cmu.push_back("RBAK");  // CMU-41 has RBAK (the asymmetric back marker) but no LBAK
  std::sort(cmu.begin(), cmu.end());
  return cmu;
}

std::vector<std::string> buildReport(const BuiltinBody& out, const Mesh& mesh,
                                     const BuiltinBodyOptions& options) {
  std::vector<std::string> report;
  char buf[200];
  std::snprintf(buf, sizeof(buf),
                "mesh: %d vertices, %zu triangles (grid %.4g m, %d smoothing passes)",
                static_cast<int>(mesh.vertices.size()), mesh.faces.size(), options.grid,
                options.smoothing_iterations);
  report.push_back(buf);
  report.push_back("joints: " + std::to_string(kJoints) +
                   " (22 SMPL body joints + thumb1/2, fingers1/2 per hand)");
  report.push_back("shape directions: " + std::to_string(kShapes) + ", markers: CMU41 " +
                   std::to_string(out.cmu41.size()) + ", SSM2_67 " +
                   std::to_string(out.ssm2_67.size()));
  return report;
}
}  // namespace

const std::vector<std::string>& builtinJointNames() {
  static const std::vector<std::string> k = [] {
    std::vector<std::string> n = smplBodyJointNames();
    for (const char* side : {"left", "right"}) {
      for (const char* j : {"thumb1", "thumb2", "fingers1", "fingers2"})
        n.push_back(std::string(side) + "_" + j);
    }
    return n;
  }();
  return k;
}

const std::vector<ShapeParameter>& builtinShapeParameters() {
  static const std::vector<ShapeParameter> k = {
      {"stature", "+4.5 % every length and girth (about +7.7 cm of height)"},
      {"mass", "+10 % girth of torso and limbs"},
      {"shoulder_breadth", "+1.8 cm between the shoulders, +4 % chest width"},
      {"hip_breadth", "+1.6 cm between the hips, +6 % pelvis width"},
      {"arm_length", "+3.5 % upper arm and forearm"},
      {"leg_length", "+4 % thigh and shin (about +3.1 cm of height)"},
      {"torso_length", "+4.5 % pelvis to shoulders (about +2.2 cm of height)"},
      {"head_size", "+6 % head"},
      {"chest_depth", "+10 % chest depth"},
      {"belly", "+15 % abdomen width and depth"},
      {"hand_size", "+7 % hands"},
      {"foot_size", "+7 % feet"},
  };
  return k;
}

Status BuiltinBodyOptions::validate() const {
  if (!(grid >= 0.006 && grid <= 0.03)) return Error("option grid must be 0.006 to 0.03 m");
  if (smoothing_iterations < 0 || smoothing_iterations > 100)
    return Error("option smoothing_iterations must be 0 to 100");
  if (weight_smoothing < 0 || weight_smoothing > 100)
    return Error("option weight_smoothing must be 0 to 100");
  return Status::Ok();
}

Expected<BuiltinBody> buildBuiltinBody(const BuiltinBodyOptions& options) {
  MOJO_RETURN_IF_ERROR(options.validate());
  const Anatomy anatomy = meanAnatomy();
  const std::vector<Prim>& prims = anatomy.prims;
  const double blend = 0.014;  // smooth-union radius, metres
  Mesh mesh = surfaceNets(prims, options.grid, blend);
  auto nb = neighbours(mesh);
  taubinSmooth(&mesh, nb, options.smoothing_iterations, options.grid);
  const int V = static_cast<int>(mesh.vertices.size());
  const VertexPrims vertex_prims = vertexPrimInfluences(prims, mesh);

  BuiltinBody out;
  BodyModelArrays& a = out.arrays;
  a.kind = BodyKind::kBuiltin;
  a.name = "mojo-builtin";
  a.num_vertices = V;
  a.num_joints = kJoints;
  a.num_shapes = kShapes;
  a.joint_names = builtinJointNames();
  a.parents = {-1,      0,          0,       0,        1,       2,         3,       4,
               5,       6,          7,       8,        9,       9,         9,       12,
               13,      14,         16,      17,       18,      19,        kLWrist, kLThumb1,
               kLWrist, kLFingers1, kRWrist, kRThumb1, kRWrist, kRFingers1};
  for (const Vec3& p : mesh.vertices)
    a.v_template.insert(a.v_template.end(), {p.x(), p.y(), p.z()});
  for (const auto& f : mesh.faces) a.faces.insert(a.faces.end(), {f[0], f[1], f[2]});
  a.shapedirs = shapeDirections(mesh, prims, vertex_prims);
  a.weights = skinningWeights(prims, mesh, nb, options.weight_smoothing);
  MOJO_ASSIGN_OR_RETURN(a.j_regressor, jointRegressor(a, mesh, anatomy));

  const std::map<std::string, int> marker_vertex = markerVertices(mesh);
  out.cmu41 = makeLayout(marker_vertex, "CMU41", cmu41Order());
  out.ssm2_67 = makeLayout(marker_vertex, "SSM2_67", ssm2Order());
  out.report = buildReport(out, mesh, options);
  return out;
}

}  // namespace mojo::engine
