#include "engine/body/marker_layout.h"

#include <nlohmann/json.hpp>
#include <set>

#include "engine/io/file_io.h"
#include "engine/util/json_reader.h"

namespace mojo::engine {

using ordered_json = nlohmann::ordered_json;

int MarkerLayout::find(const std::string& marker) const {
  for (int i = 0; i < size(); ++i) {
    if (names[i] == marker) return i;
  }
  return -1;
}

Status MarkerLayout::validateFor(const BodyModel& model) const {
  if (names.size() != vertex_ids.size() || names.empty())
    return Error("marker layout '" + name + "' is empty");
  std::set<std::string> seen;
  for (int i = 0; i < size(); ++i) {
    if (!seen.insert(names[i]).second)
      return Error("marker layout '" + name + "': marker '" + names[i] + "' twice");
    if (vertex_ids[i] < 0 || vertex_ids[i] >= model.numVertices()) {
      return Error("marker layout '" + name + "': marker '" + names[i] + "' has vertex id " +
                   std::to_string(vertex_ids[i]) + ", the body model has " +
                   std::to_string(model.numVertices()) +
                   " vertices (a layout for another body model?)");
    }
  }
  return Status::Ok();
}

Expected<MarkerLayout> parseMarkerLayout(const std::string& text, const std::string& name) {
  ordered_json j = ordered_json::parse(text, nullptr, false);
  if (j.is_discarded()) return fileError(name, 0, "not valid JSON");
  // A marker named twice in one object would be dropped silently by the parser.
  MOJO_RETURN_IF_ERROR(checkDuplicateKeys(text, name));
  if (!j.is_object() || !j.contains("markersets") || !j["markersets"].is_array()) {
    return fileError(name, 0, "expected an object with a 'markersets' array (MoSh marker layout)");
  }
  MarkerLayout layout;
  layout.name = baseNameWithoutGz(name);
  if (j.contains("surface_model_type") && j["surface_model_type"].is_string()) {
    layout.surface_model_type = j["surface_model_type"].get<std::string>();
  }
  if (j.contains("name") && j["name"].is_string()) layout.name = j["name"].get<std::string>();
  int set_index = 0;
  for (const auto& set : j["markersets"]) {
    std::string where = "markersets[" + std::to_string(set_index++) + "]";
    if (!set.is_object() || !set.contains("indices") || !set["indices"].is_object()) {
      return fileError(name, 0, where + ": expected an object with 'indices'");
    }
    if (set.contains("type") && set["type"].is_string() && set["type"] != "body") continue;
    for (const char* key : {"distance_from_skin", "marker_radius"}) {
      if (set.contains(key)) {
        if (!set[key].is_number() || !(set[key].get<double>() >= 0) ||
            set[key].get<double>() > 0.2) {
          return fileError(name, 0,
                           where + "." + key + " is " + jsonValueText(set[key]) +
                               ": expected 0 to 0.2 metres (markers sit within centimetres "
                               "of the skin)");
        }
        (std::string(key) == "marker_radius" ? layout.marker_radius : layout.distance_from_skin) =
            set[key].get<double>();
      }
    }
    for (const auto& [marker, id] : set["indices"].items()) {
      if (!id.is_number_integer() || id.get<long long>() < 0 || id.get<long long>() > (1 << 30)) {
        return fileError(name, 0,
                         where + ".indices." + marker + ": expected a vertex id (integer >= 0)");
      }
      if (layout.find(marker) >= 0)
        return fileError(name, 0, "marker '" + marker + "' appears twice");
      layout.names.push_back(marker);
      layout.vertex_ids.push_back(static_cast<int>(id.get<long long>()));
    }
  }
  if (layout.names.empty()) return fileError(name, 0, "no body markers");
  return layout;
}

Expected<MarkerLayout> loadMarkerLayout(const std::string& path) {
  MOJO_ASSIGN_OR_RETURN(std::string text, readFile(path));
  return parseMarkerLayout(text, path);
}

std::string formatMarkerLayout(const MarkerLayout& layout) {
  ordered_json indices = ordered_json::object();
  for (int i = 0; i < layout.size(); ++i) indices[layout.names[i]] = layout.vertex_ids[i];
  ordered_json j;
  j["name"] = layout.name;
  j["surface_model_type"] = layout.surface_model_type;
  j["markersets"] =
      ordered_json::array({ordered_json{{"distance_from_skin", layout.distance_from_skin},
                                        {"marker_radius", layout.marker_radius},
                                        {"type", "body"},
                                        {"indices", indices}}});
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

Status saveMarkerLayout(const MarkerLayout& layout, const std::string& path) {
  return writeFileAtomic(path, formatMarkerLayout(layout));
}

}  // namespace mojo::engine
