#include "engine/body/makehuman_files.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>

#include "engine/io/text_parser.h"

namespace mojo::engine {
namespace {

using Json = nlohmann::json;

Expected<Json> parseJson(const std::string& text, const std::string& name) {
  try {
    return Json::parse(text);
  } catch (const std::exception& e) {
    return Error(name + ": not valid JSON (" + e.what() + ")");
  }
}

bool finite3(const Eigen::Vector3d& v) { return v.allFinite(); }

// Parses tok[first .. first + out->size()) into *out (the caller checked the count). Returns
// the first token that is not a number, nothing when all are.
template <class Vector>
std::optional<std::string_view> parseNumbers(const std::vector<std::string_view>& tok,
                                             std::size_t first, Vector* out) {
  for (int k = 0; k < out->size(); ++k) {
    if (!parseDouble(tok[first + k], &(*out)[k])) return tok[first + k];
  }
  return std::nullopt;
}

}  // namespace

Expected<MakeHumanMesh> parseMakeHumanObj(const std::string& text, const std::string& name) {
  MakeHumanMesh mesh;
  LineReader lines(text);
  std::string_view line;
  std::vector<std::string_view> tok;
  while (lines.next(&line)) {
    splitWhitespace(line, &tok);
    if (tok.empty() || tok[0][0] == '#') continue;
    auto bad = [&](const std::string& why) { return fileError(name, lines.lineNumber(), why); };
    if (tok[0] == "v") {
      if (tok.size() < 4) return bad("a vertex needs x y z");
      Eigen::Vector3d p;
      if (auto nan = parseNumbers(tok, 1, &p))
        return bad("'" + std::string(*nan) + "' is not a number");
      if (!finite3(p) || p.cwiseAbs().maxCoeff() > 1e4)
        return bad("vertex coordinates out of range");
      mesh.vertices.push_back(p);
    } else if (tok[0] == "vt") {
      if (tok.size() < 3) return bad("a texture coordinate needs u v");
      Eigen::Vector2d uv;
      if (auto nan = parseNumbers(tok, 1, &uv))
        return bad("'" + std::string(*nan) + "' is not a number");
      mesh.uvs.push_back(uv);
    } else if (tok[0] == "f") {
      if (tok.size() < 4 || tok.size() > 5) return bad("faces must have 3 or 4 corners");
      std::vector<int> f, ft;
      for (std::size_t c = 1; c < tok.size(); ++c) {
        std::string_view corner = tok[c];
        std::size_t slash = corner.find('/');
        long vi = 0, ti = 0;
        if (!parseLong(corner.substr(0, slash), &vi))
          return bad("bad face corner '" + std::string(corner) + "'");
        if (slash != std::string_view::npos) {
          std::string_view rest = corner.substr(slash + 1);
          std::size_t slash2 = rest.find('/');
          if (!parseLong(rest.substr(0, slash2), &ti))
            return bad("bad face corner '" + std::string(corner) + "'");
        }
        if (vi < 1 || vi > static_cast<long>(mesh.vertices.size()))
          return bad("face vertex " + std::to_string(vi) + " is not a vertex defined before it");
        if (ti < 0 || ti > static_cast<long>(mesh.uvs.size()))
          return bad("face texture coordinate " + std::to_string(ti) + " is not defined before it");
        f.push_back(static_cast<int>(vi - 1));
        ft.push_back(static_cast<int>(ti - 1));  // -1: none
      }
      mesh.faces.push_back(std::move(f));
      mesh.uv_faces.push_back(std::move(ft));
    }
  }
  if (mesh.vertices.empty() || mesh.faces.empty()) return Error(name + ": no vertices or faces");
  return mesh;
}

Expected<MakeHumanTarget> parseMakeHumanTarget(const std::string& text, const std::string& name,
                                               int num_vertices) {
  MakeHumanTarget target;
  target.name = name;
  LineReader lines(text);
  std::string_view line;
  std::vector<std::string_view> tok;
  while (lines.next(&line)) {
    splitWhitespace(line, &tok);
    if (tok.empty() || tok[0][0] == '#') continue;
    auto bad = [&](const std::string& why) { return fileError(name, lines.lineNumber(), why); };
    if (tok.size() != 4) return bad("expected 'index dx dy dz'");
    long index = 0;
    Eigen::Vector3d d;
    if (!parseLong(tok[0], &index) || index < 0 || index >= num_vertices)
      return bad("vertex index '" + std::string(tok[0]) + "' is not in [0, " +
                 std::to_string(num_vertices) + ")");
    if (auto nan = parseNumbers(tok, 1, &d))
      return bad("'" + std::string(*nan) + "' is not a number");
    if (!finite3(d) || d.cwiseAbs().maxCoeff() > 100) return bad("offset beyond 100 dm");
    target.offsets.emplace_back(static_cast<int>(index), d);
  }
  return target;
}

int MakeHumanSkeleton::findBone(const std::string& bone) const {
  for (std::size_t i = 0; i < bones.size(); ++i) {
    if (bones[i].name == bone) return static_cast<int>(i);
  }
  return -1;
}

Expected<MakeHumanSkeleton> parseMakeHumanSkeleton(const std::string& text, const std::string& name,
                                                   int num_vertices) {
  MOJO_ASSIGN_OR_RETURN(Json j, parseJson(text, name));
  if (!j.is_object() || !j.contains("bones") || !j["bones"].is_object() || !j.contains("joints") ||
      !j["joints"].is_object())
    return Error(name + ": expected an object with 'bones' and 'joints'");
  MakeHumanSkeleton skel;
  for (auto& [joint, ids] : j["joints"].items()) {
    if (!ids.is_array() || ids.empty())
      return Error(name + ": joints." + joint + " must be a non-empty list of vertex ids");
    std::vector<int> v;
    for (const auto& id : ids) {
      if (!id.is_number_integer() || id.get<long>() < 0 || id.get<long>() >= num_vertices)
        return Error(name + ": joints." + joint + " holds " +
                     id.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) +
                     ", not a vertex id in [0, " + std::to_string(num_vertices) + ")");
      v.push_back(id.get<int>());
    }
    skel.joints[joint] = std::move(v);
  }
  // Bones in an order with parents first (the JSON object order is alphabetical).
  std::map<std::string, MakeHumanBone> all;
  for (auto& [bone, b] : j["bones"].items()) {
    if (!b.is_object() || !b.contains("head") || !b["head"].is_string() || !b.contains("tail") ||
        !b["tail"].is_string())
      return Error(name + ": bones." + bone + " needs string 'head' and 'tail' joints");
    MakeHumanBone out{bone, "", b["head"].get<std::string>(), b["tail"].get<std::string>()};
    if (b.contains("parent") && b["parent"].is_string())
      out.parent = b["parent"].get<std::string>();
    for (const std::string* joint : {&out.head, &out.tail}) {
      if (!skel.joints.count(*joint))
        return Error(name + ": bones." + bone + " names joint '" + *joint +
                     "', which 'joints' lacks");
    }
    all[bone] = out;
  }
  for (const auto& [bone, b] : all) {
    if (!b.parent.empty() && !all.count(b.parent))
      return Error(name + ": bones." + bone + " has parent '" + b.parent +
                   "', which is not a bone");
  }
  std::map<std::string, bool> placed;
  while (skel.bones.size() < all.size()) {
    std::size_t before = skel.bones.size();
    for (const auto& [bone, b] : all) {
      if (placed[bone]) continue;
      if (b.parent.empty() || placed[b.parent]) skel.bones.push_back(b), placed[bone] = true;
    }
    if (skel.bones.size() == before) return Error(name + ": the bones' parents form a cycle");
  }
  int roots = 0;
  for (const auto& b : skel.bones) roots += b.parent.empty();
  if (roots != 1) return Error(name + ": expected one root bone, found " + std::to_string(roots));
  return skel;
}

Expected<MakeHumanWeights> parseMakeHumanWeights(const std::string& text, const std::string& name,
                                                 int num_vertices) {
  MOJO_ASSIGN_OR_RETURN(Json j, parseJson(text, name));
  if (!j.is_object() || !j.contains("weights") || !j["weights"].is_object())
    return Error(name + ": expected an object with 'weights'");
  MakeHumanWeights out;
  for (auto& [bone, list] : j["weights"].items()) {
    if (!list.is_array()) return Error(name + ": weights." + bone + " must be a list");
    auto& w = out[bone];
    for (std::size_t i = 0; i < list.size(); ++i) {
      const Json& p = list[i];
      if (!p.is_array() || p.size() != 2 || !p[0].is_number_integer() || !p[1].is_number())
        return Error(name + ": weights." + bone + "[" + std::to_string(i) +
                     "] must be [vertex, weight]");
      long v = p[0].get<long>();
      double x = p[1].get<double>();
      if (v < 0 || v >= num_vertices)
        return Error(name + ": weights." + bone + "[" + std::to_string(i) + "] names vertex " +
                     std::to_string(v) + ", outside [0, " + std::to_string(num_vertices) + ")");
      if (!std::isfinite(x) || x < 0 || x > 10)
        return Error(name + ": weights." + bone + "[" + std::to_string(i) + "] has weight " +
                     p[1].dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) +
                     ", expected 0 to 1");
      w.emplace_back(static_cast<int>(v), x);
    }
  }
  return out;
}

Expected<MakeHumanVertexGroups> parseMakeHumanVertexGroups(const std::string& text,
                                                           const std::string& name) {
  MOJO_ASSIGN_OR_RETURN(Json j, parseJson(text, name));
  if (!j.is_object()) return Error(name + ": expected an object of groups");
  MakeHumanVertexGroups out;
  for (auto& [group, ranges] : j.items()) {
    if (!ranges.is_array()) return Error(name + ": '" + group + "' must be a list of ranges");
    for (const auto& r : ranges) {
      if (!r.is_array() || r.size() != 2 || !r[0].is_number_integer() ||
          !r[1].is_number_integer() || r[0].get<long>() < 0 || r[1].get<long>() < r[0].get<long>())
        return Error(name + ": '" + group + "' holds " +
                     r.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) +
                     ", expected [first, last]");
      out[group].emplace_back(r[0].get<int>(), r[1].get<int>());
    }
  }
  return out;
}

Expected<std::vector<int>> parseMakeHumanMirror(const std::string& text, const std::string& name,
                                                int num_vertices) {
  std::vector<int> mirror(num_vertices, -1);
  LineReader lines(text);
  std::string_view line;
  std::vector<std::string_view> tok;
  while (lines.next(&line)) {
    splitWhitespace(line, &tok);
    if (tok.empty() || tok[0][0] == '#') continue;
    auto bad = [&](const std::string& why) { return fileError(name, lines.lineNumber(), why); };
    long a = 0, b = 0;
    if (tok.size() < 2 || !parseLong(tok[0], &a) || !parseLong(tok[1], &b) || a < 0 ||
        a >= num_vertices || b < 0 || b >= num_vertices)
      return bad("expected 'vertex mirror side' with vertex ids in [0, " +
                 std::to_string(num_vertices) + ")");
    mirror[a] = static_cast<int>(b);
  }
  for (int v = 0; v < num_vertices; ++v) {
    if (mirror[v] < 0) return Error(name + ": vertex " + std::to_string(v) + " has no mirror line");
    if (mirror[mirror[v]] != v)
      return Error(name + ": the map is not an involution at vertex " + std::to_string(v));
  }
  return mirror;
}

}  // namespace mojo::engine
