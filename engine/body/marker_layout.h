// Marker layouts: named body-surface markers as vertex ids of one body model, in the MoSh/SOMA
// JSON format (formats.md section 4). The order of "indices" is the marker order of MOJO's
// D-vector (D = 3 x markers).
#pragma once

#include <string>
#include <vector>

#include "engine/body/body_model.h"
#include "engine/io/error.h"

namespace mojo::engine {

struct MarkerLayout {
  std::string name;                    // "CMU41", "SSM2_67", or the file name
  std::string surface_model_type;      // "smplx", "smpl", "mojo-builtin", ...
  double distance_from_skin = 0.0095;  // metres (MoSh default)
  double marker_radius = 0.0095;       // metres
  std::vector<std::string> names;      // [M]
  std::vector<int> vertex_ids;         // [M]; 0 is a real vertex id, never "unset"

  int size() const { return static_cast<int>(names.size()); }
  int find(const std::string& marker) const;  // index or -1
  // Every id inside the model, no duplicate names.
  Status validateFor(const BodyModel& model) const;
};

// {"surface_model_type": ..., "markersets": [{"distance_from_skin", "marker_radius", "type",
// "indices": {"C7": 3832, ...}}]}; body markersets are concatenated in file order.
Expected<MarkerLayout> parseMarkerLayout(const std::string& json_text, const std::string& name);
Expected<MarkerLayout> loadMarkerLayout(const std::string& path);
std::string formatMarkerLayout(const MarkerLayout& layout);
Status saveMarkerLayout(const MarkerLayout& layout, const std::string& path);

}  // namespace mojo::engine
