// The built-in body's mesh (engine/body/builtin_body.cpp): surface nets over the anatomy's
// smooth union on a regular grid, and Taubin smoothing that keeps every vertex in its grid cell.
// Metres. Internal to the built-in body's build.
#pragma once

#include <array>
#include <vector>

#include "engine/body/builtin_anatomy.h"

namespace mojo::engine::builtin {

struct Mesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> faces;
  std::vector<Vec3> cell_lo;  // the grid cell of each vertex
};

// Surface nets on a regular grid (h: cell size, blend: the smooth union's radius, metres): one
// vertex per cell crossing the surface, one quad per grid edge crossing it, oriented along the
// field's gradient (outwards).
Mesh surfaceNets(const std::vector<Prim>& prims, double h, double blend);

// Each vertex's neighbours along the faces, sorted, unique.
std::vector<std::vector<int>> neighbours(const Mesh& m);

// Taubin smoothing (lambda 0.5, mu -0.53) of `iterations` passes, every vertex clamped to its
// grid cell of size h.
void taubinSmooth(Mesh* m, const std::vector<std::vector<int>>& nb, int iterations, double h);

}  // namespace mojo::engine::builtin
