// Penetration of posed bodies: hands and forearms inside the torso (self-penetration, the
// "forearms sunk into the belly" of a future that went wrong) and the body below the floor.
// Measured on a subset of the body's vertices (PenetrationProbe::vertexIds), posed with
// BodyModel::evaluateSubset, body model frame (Y up, metres).
//
// Inside test: a hand or forearm vertex p is inside the torso when its nearest torso vertex q is
// within `search_radius` and p lies more than `inside_depth` behind q's surface normal
// ((p - q) . n_q < -inside_depth). The torso is an open surface (arms, legs and neck cut off), so
// a winding number is not defined; the nearest-vertex normal test is exact for points close to a
// smooth surface and the radius keeps distant points (a hand beside the thigh) from being judged
// by a far normal. Vertices belong to the joint with the largest skinning weight: torso = spine1-3
// (belly, chest, back), limbs = the elbows (forearms), wrists and every finger joint. The pelvis
// is left out: its vertices include the groin and the tops of the thighs, where hanging hands
// rest (on the MakeHuman body's validation ground truth it tripled the rate, 10.4 vs 2.9 % of
// frames, almost all thumbs beside the hips).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "engine/body/body_model.h"
#include "engine/io/error.h"

namespace mojo::engine {

struct PenetrationOptions {
  double inside_depth = 0.01;   // metres behind the torso surface that count as inside
  double search_radius = 0.08;  // metres: farther from every torso vertex counts as outside
  double ground_depth = 0.02;   // metres below the floor that count as ground penetration
  int ground_stride = 4;        // every n-th vertex joins the ground test
  int limb_stride = 1;          // every n-th hand and forearm vertex joins the torso test
  Status validate() const;
};

struct FramePenetration {
  int limb_vertices_inside = 0;  // hand and forearm vertices inside the torso
  double deepest_inside = 0;     // metres, the largest depth behind the torso surface
  double below_floor = 0;        // metres, how far the lowest probed vertex is below the floor
  bool selfPenetrating() const { return limb_vertices_inside > 0; }
};

// A penetration a fit can resolve (engine/fit/marker_fit.h, MarkerFitOptions::contacts): the
// probed vertex and where it would be outside.
struct PenetrationContact {
  enum Kind { kSelf, kGround };
  Kind kind = kSelf;
  int vertex = -1;                                   // body vertex id
  int joint = -1;                                    // its dominant joint
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  // body model frame, metres
  double depth = 0;  // metres behind the torso surface or below the floor
};

class PenetrationProbe {
 public:
  // Errors when the body lacks the SMPL joints named above.
  static Expected<PenetrationProbe> make(const BodyModel& body, const PenetrationOptions& options);

  // The vertices to pose (sorted, unique): torso, limbs and every ground_stride-th vertex.
  const std::vector<int>& vertexIds() const { return ids_; }
  int torsoVertices() const { return static_cast<int>(torso_.size()); }
  int limbVertices() const { return static_cast<int>(limbs_.size()); }

  // points: the posed vertexIds() ([vertexIds().size()]), body model frame; floor_y: the floor's
  // height (model y; 0 in a prediction's canonical frame).
  FramePenetration measure(const std::vector<Eigen::Vector3d>& points, double floor_y) const;

  // The limb vertices behind the torso surface (any depth) and the ground-test vertices below
  // floor_y of `pose`, deepest first, at most max_per_kind of each kind and max_per_joint of
  // one dominant joint; the target of a limb vertex is `margin` metres outside the surface along
  // its nearest torso vertex's normal, that of a ground vertex straight above it at floor_y +
  // margin. Poses only what can touch: vertices of joints whose reach (a bound on their
  // vertices' distance from the posed joint) comes near the floor or the torso. `body` must be
  // the probe's.
  Expected<std::vector<PenetrationContact>> contacts(const BodyModel& body, const BodyPose& pose,
                                                     double floor_y, double margin,
                                                     int max_per_kind, int max_per_joint = 4) const;

 private:
  // Calls inside(limb, nearest torso position, its unit outward normal, depth) for every limb
  // index `limbs` (into points) within search_radius of the posed torso (torso: indices into
  // points, faces: corners as indices into torso).
  template <typename F>
  void forEachNearTorso(const std::vector<Eigen::Vector3d>& points, const std::vector<int>& torso,
                        const std::vector<int>& faces, const std::vector<int>& limbs,
                        F inside) const;

  PenetrationOptions options_;
  std::vector<int> ids_;
  // Indices into ids_: torso vertices, the torso's triangles (corners as indices into torso_),
  // limb vertices and ground-test vertices.
  std::vector<int> torso_, torso_faces_, limbs_, ground_;
  std::vector<int> dominant_;  // [ids_] the joint with the largest skinning weight
  // [J] metres: a bound on how far a posed vertex dominated by joint j is from posed joint j
  // (its rest distance plus its other joints' lever, with slack for other shapes).
  std::vector<double> reach_;
  std::vector<bool> torso_joint_, limb_joint_;  // [J]
};

}  // namespace mojo::engine
