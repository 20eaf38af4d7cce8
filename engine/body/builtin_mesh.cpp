#include "engine/body/builtin_mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace mojo::engine::builtin {
namespace {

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

}  // namespace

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

}  // namespace mojo::engine::builtin
