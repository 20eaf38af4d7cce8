// Anatomy checks for a marker layout on a rest-pose (T or A) body mesh in the SMPL frame
// (Y up, +Z forward, +X = body left): every marker on the side and body part its name says.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "engine/body/marker_layout.h"
#include "engine/export/obj_mesh.h"

namespace mojo::engine {

// Returns one line per marker that is not where its name says.
inline std::vector<std::string> anatomyViolations(const MarkerLayout& layout,
                                                  const TriangleMesh& mesh) {
  std::vector<std::string> bad;
  auto check = [&](bool ok, const std::string& why) {
    if (!ok) bad.push_back(why);
  };
  double lo = 1e9, hi = -1e9;
  for (const auto& v : mesh.vertices) lo = std::min(lo, v.y()), hi = std::max(hi, v.y());
  const double stature = hi - lo;
  std::map<std::string, Eigen::Vector3d> p;
  for (int m = 0; m < layout.size(); ++m) {
    if (layout.vertex_ids[m] >= static_cast<int>(mesh.vertices.size()))
      return {"vertex id out of range"};
    Eigen::Vector3d v = mesh.vertices[layout.vertex_ids[m]];
    v.y() = (v.y() - lo) / stature;  // height as a fraction of stature
    p[layout.names[m]] = v;
  }
  auto has = [&](const std::string& n) { return p.count(n) > 0; };
  for (const auto& [name, v] : p) {
    bool left = name[0] == 'L' && has("R" + name.substr(1));
    bool right = name[0] == 'R' && (has("L" + name.substr(1)) || name == "RBUSTLO" ||
                                    name == "RFRM2IN" || name == "RIWR");
    if (left) {
      check((v.x()) > (0.01), name);
    }
    if (right) {
      check((v.x()) < (-0.01), name);
    }
    if (name == "C7" || name == "CLAV" || name == "STRN" || name == "T8" || name == "T10" ||
        name == "MBLLY") {
      check((std::abs(v.x())) < (0.03), name);
    }
    std::string part = (left || right) ? name.substr(1) : name;
    if (part == "FHD" || part == "BHD") {
      check((v.y()) > (0.88), name);
    }
    if (part == "CHEECK") {
      check((v.y()) > (0.84), name);
    }
    if (part == "HEE" || part == "TOE" || part == "MT1" || part == "MT5") {
      check((v.y()) < (0.06), name);
    }
    if (part == "ANK") {
      check((v.y()) < (0.09), name);
    }
    if (part == "KNE" || part == "KNI") {
      check(std::abs((v.y()) - (0.29)) <= 0.06, name);
    }
    if (part == "SHO") {
      check((v.y()) > (0.78), name);
    }
    if (part == "FWT" || part == "BWT") {
      check(std::abs((v.y()) - (0.58)) <= 0.07, name);
    }
  }
  for (const char* side : {"L", "R"}) {
    std::string s = side;
    if (has(s + "HEE") && has(s + "ANK"))
      check((p[s + "HEE"].z()) < (p[s + "ANK"].z()), s + "HEE behind " + s + "ANK");
    if (has(s + "TOE") && has(s + "ANK"))
      check((p[s + "TOE"].z()) > (p[s + "ANK"].z()), s + "TOE in front of " + s + "ANK");
    if (has(s + "FHD") && has(s + "BHD"))
      check((p[s + "FHD"].z()) > (p[s + "BHD"].z()), s + "FHD in front of " + s + "BHD");
    if (has(s + "FWT") && has(s + "BWT"))
      check((p[s + "FWT"].z()) > (p[s + "BWT"].z()), s + "FWT in front of " + s + "BWT");
    // Rest pose T/A: elbow, wrist and finger markers lie outside the shoulder, in that order.
    if (has(s + "SHO") && has(s + "ELB") && has(s + "FIN")) {
      double sho = std::abs(p[s + "SHO"].x()), elb = std::abs(p[s + "ELB"].x()),
             fin = std::abs(p[s + "FIN"].x());
      check(sho < elb, s + "ELB outside " + s + "SHO");
      check(elb < fin, s + "FIN outside " + s + "ELB");
    }
  }
  check((p["C7"].z()) < (p["CLAV"].z()), "C7 behind CLAV");
  check(p["C7"].y() > p["STRN"].y(), "C7 above STRN");
  return bad;
}

}  // namespace mojo::engine
