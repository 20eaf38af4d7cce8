// Wavefront OBJ: triangle meshes in and out (positions and triangular faces; other statements
// are ignored on read). Used to look at bodies in any mesh viewer and to read reference meshes.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "engine/io/error.h"

namespace mojo::engine {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> faces;  // 0-based
};

// Polygons are fan-triangulated; negative (relative) indices are resolved; errors give the line.
Expected<TriangleMesh> parseObj(const std::string& text, const std::string& name);
Expected<TriangleMesh> readObj(const std::string& path);

struct ObjObject {
  std::string name;  // "o NAME"
  TriangleMesh mesh;
};
// Several named objects in one file (e.g. the body and its markers), written atomically.
Status writeObj(const std::vector<ObjObject>& objects, const std::string& path);

// A sphere of radius r (metres) at c: an icosahedron subdivided `levels` times.
TriangleMesh makeSphere(const Eigen::Vector3d& c, double r, int levels = 1);

}  // namespace mojo::engine
