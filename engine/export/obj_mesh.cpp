#include "engine/export/obj_mesh.h"

#include <cstdio>
#include <map>

#include "engine/io/file_io.h"
#include "engine/io/text_parser.h"

namespace mojo::engine {

Expected<TriangleMesh> parseObj(const std::string& text, const std::string& name) {
  TriangleMesh mesh;
  LineReader lines(text);
  std::string_view line;
  std::vector<std::string_view> t;
  while (lines.next(&line)) {
    splitWhitespace(line, &t);
    if (t.empty() || t[0][0] == '#') continue;
    long ln = lines.lineNumber();
    if (t[0] == "v") {
      if (t.size() < 4) return fileError(name, ln, "a vertex needs three coordinates");
      Eigen::Vector3d p;
      for (int k = 0; k < 3; ++k) {
        if (!parseDouble(t[k + 1], &p[k]))
          return fileError(name, ln, "bad vertex coordinate " + quoteToken(t[k + 1]));
      }
      mesh.vertices.push_back(p);
    } else if (t[0] == "f") {
      if (t.size() < 4) return fileError(name, ln, "a face needs at least three vertices");
      std::vector<int> idx;
      for (std::size_t k = 1; k < t.size(); ++k) {
        std::string_view s = t[k].substr(0, t[k].find('/'));
        long i = 0;
        if (!parseLong(s, &i) || i == 0)
          return fileError(name, ln, "bad face index " + quoteToken(t[k]));
        long n = static_cast<long>(mesh.vertices.size());
        long resolved = i > 0 ? i - 1 : n + i;
        if (resolved < 0 || resolved >= n) {
          return fileError(
              name, ln, "face index " + std::to_string(i) + " refers to a vertex not yet defined");
        }
        idx.push_back(static_cast<int>(resolved));
      }
      for (std::size_t k = 1; k + 1 < idx.size(); ++k)
        mesh.faces.emplace_back(idx[0], idx[k], idx[k + 1]);
    }
  }
  if (mesh.vertices.empty()) return fileError(name, 0, "no vertices");
  return mesh;
}

Expected<TriangleMesh> readObj(const std::string& path) {
  MOJO_ASSIGN_OR_RETURN(std::string text, readFile(path));
  return parseObj(text, path);
}

Status writeObj(const std::vector<ObjObject>& objects, const std::string& path) {
  std::string out = "# written by MOJO Studio (metres)\n";
  std::size_t base = 1;
  char buf[128];
  for (const ObjObject& o : objects) {
    out += "o " + o.name + "\n";
    for (const auto& v : o.mesh.vertices) {
      std::snprintf(buf, sizeof(buf), "v %.6f %.6f %.6f\n", v.x(), v.y(), v.z());
      out += buf;
    }
    for (const auto& f : o.mesh.faces) {
      std::snprintf(buf, sizeof(buf), "f %zu %zu %zu\n", f[0] + base, f[1] + base, f[2] + base);
      out += buf;
    }
    base += o.mesh.vertices.size();
  }
  return writeFileAtomic(path, out);
}

TriangleMesh makeSphere(const Eigen::Vector3d& c, double r, int levels) {
  const double g = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> v = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0},
                                    {0, -1, g}, {0, 1, g}, {0, -1, -g}, {0, 1, -g},
                                    {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
  std::vector<Eigen::Vector3i> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                    {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                    {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                    {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (auto& p : v) p.normalize();
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      return mid[key] = static_cast<int>(v.size()) - 1;
    };
    std::vector<Eigen::Vector3i> next;
    for (const auto& t : f) {
      int a = midpoint(t[0], t[1]), b = midpoint(t[1], t[2]), cc = midpoint(t[2], t[0]);
      next.insert(next.end(), {{t[0], a, cc}, {t[1], b, a}, {t[2], cc, b}, {a, b, cc}});
    }
    f.swap(next);
  }
  TriangleMesh m;
  for (const auto& p : v) m.vertices.push_back(c + r * p);
  m.faces = f;
  return m;
}

}  // namespace mojo::engine
