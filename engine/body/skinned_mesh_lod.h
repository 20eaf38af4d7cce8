// A coarse display mesh of a skinned mesh (the Studio's overlaid samples: on software rendering
// the vertex and triangle work of K full bodies per frame bounds the frame rate).
//
// Quadric edge collapses (Garland and Heckbert 1997) onto one of the edge's endpoints, so every
// kept vertex keeps its own rest position, normal and skinning weights: the coarse body deforms
// with the same skin. An edge costs its quadric error plus weight_penalty times the squared
// difference of its endpoints' skinning weights (detail stays where joints bend); collapses
// that would fold a triangle over, pinch the surface (more than two common neighbours) or move
// a boundary vertex (the eye and mouth rims of an open body) are refused.
#pragma once

#include "engine/body/skinned_mesh.h"
#include "engine/io/error.h"

namespace mojo::engine {

struct MeshLodOptions {
  int target_vertices = 1500;    // stop at this many (or when no collapse is allowed)
  double weight_penalty = 1e-4;  // m^2 per unit of squared skinning-weight difference
  Status validate() const;
};

// Which vertices a coarse mesh keeps and its triangles over them. The kept vertices keep their
// own data, so one plan (made once per body model, on any shape) serves every shape's mesh: the
// connectivity does not change with the shape.
struct MeshLod {
  std::vector<int> vertices;           // kept vertices of the full mesh, ascending
  std::vector<std::uint32_t> indices;  // [F', 3] into `vertices`
};

// The plan of a coarse version of `mesh`. Errors: invalid options or a mesh whose arrays do not
// match its vertex count.
Expected<MeshLod> planMeshLod(const SkinnedMesh& mesh, const MeshLodOptions& options = {});

// The coarse mesh of a plan: the kept vertices' positions, normals and weights. Errors: a plan
// that names vertices the mesh does not have.
Expected<SkinnedMesh> applyMeshLod(const SkinnedMesh& mesh, const MeshLod& lod);

}  // namespace mojo::engine
