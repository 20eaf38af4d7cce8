// Readers for the CC0 MakeHuman hm08 data (../shared/data/body/makehuman_cc0, its SOURCE.md):
// the base mesh (OBJ), targets, the .mhskel skeleton, .mhw / MPFB2 weights and the vertex
// groups. Every reader names the file and line (or JSON field) of what it refuses. Coordinates
// stay as stored: decimetres, Y up, +Z front, +X body left.
#pragma once

#include <Eigen/Core>
#include <array>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "engine/io/error.h"

namespace mojo::engine {

// base.obj: vertices, per-corner texture coordinates and quad (or triangle) faces.
struct MakeHumanMesh {
  std::vector<Eigen::Vector3d> vertices;  // [V] decimetres
  std::vector<Eigen::Vector2d> uvs;       // [T] (u, v), OBJ convention (v up)
  // Faces as corner lists (3 or 4 corners): vertex ids and uv ids, 0-based.
  std::vector<std::vector<int>> faces, uv_faces;
};
Expected<MakeHumanMesh> parseMakeHumanObj(const std::string& text, const std::string& name);

// A target: sparse per-vertex offsets (decimetres) to add to the base mesh.
struct MakeHumanTarget {
  std::string name;  // e.g. "height/male-young-averagemuscle-maxweight-maxheight"
  std::vector<std::pair<int, Eigen::Vector3d>> offsets;
};
// Lines "index dx dy dz" (0-based index < num_vertices); '#' lines are comments.
Expected<MakeHumanTarget> parseMakeHumanTarget(const std::string& text, const std::string& name,
                                               int num_vertices);

// The .mhskel skeleton: bones with parents and head joints; joints as vertex lists.
struct MakeHumanBone {
  std::string name, parent;  // parent empty for the root
  std::string head, tail;    // joint names
};
struct MakeHumanSkeleton {
  std::vector<MakeHumanBone> bones;                // file order; parents before children
  std::map<std::string, std::vector<int>> joints;  // joint name -> vertex ids (mean = position)
  int findBone(const std::string& name) const;     // index or -1
};
Expected<MakeHumanSkeleton> parseMakeHumanSkeleton(const std::string& text, const std::string& name,
                                                   int num_vertices);

// Weights {"weights": {bone: [[vertex, weight], ...]}} (.mhw and MPFB2 JSON share the layout).
using MakeHumanWeights = std::map<std::string, std::vector<std::pair<int, double>>>;
Expected<MakeHumanWeights> parseMakeHumanWeights(const std::string& text, const std::string& name,
                                                 int num_vertices);

// basemesh_vertex_groups.json: {group: [[first, last], ...]} with inclusive ranges.
using MakeHumanVertexGroups = std::map<std::string, std::vector<std::pair<int, int>>>;
Expected<MakeHumanVertexGroups> parseMakeHumanVertexGroups(const std::string& text,
                                                           const std::string& name);

// hm08.mirror: line i = "i mirror_of_i side" (side l, r or m). Returns mirror[V].
Expected<std::vector<int>> parseMakeHumanMirror(const std::string& text, const std::string& name,
                                                int num_vertices);

}  // namespace mojo::engine
