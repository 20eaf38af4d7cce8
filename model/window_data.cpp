#include "model/window_data.h"

#include <set>

namespace mojo::model {

using engine::Error;

namespace {

struct Parts {
  bool joints = false;
  int layout = -1;
};

engine::Expected<Parts> parse(const engine::MotionDataset& d, const std::string& rep) {
  Parts p;
  std::string rest = rep;
  if (rep == "joints") {
    p.joints = true;
    return p;
  }
  if (rep.rfind("joints+", 0) == 0) {
    p.joints = true;
    rest = rep.substr(7);
  }
  p.layout = d.layoutIndex(rest);
  if (p.layout < 0) {
    std::string have;
    for (const auto& l : d.layouts) have += (have.empty() ? "" : ", ") + l.name;
    return Error("representation '" + rep + "': the dataset has no marker layout '" + rest +
                 "' (it has " + have + "; or use joints, joints+LAYOUT)");
  }
  return p;
}

}  // namespace

engine::Expected<int> representationDims(const engine::MotionDataset& d, const std::string& rep) {
  MOJO_ASSIGN_OR_RETURN(Parts p, parse(d, rep));
  return (p.joints ? 66 : 0) +
         (p.layout >= 0 ? 3 * static_cast<int>(d.layouts[p.layout].markers.size()) : 0);
}

engine::Expected<WindowData> windowData(const engine::MotionDataset& d, const std::string& rep,
                                        const std::string& split, bool use_mirrored) {
  MOJO_ASSIGN_OR_RETURN(Parts p, parse(d, rep));
  const int s = d.splitIndex(split);
  if (s < 0) return Error("the dataset has no split '" + split + "'");
  const int T = d.windowFrames();
  const int M = p.layout >= 0 ? static_cast<int>(d.layouts[p.layout].markers.size()) : 0;
  WindowData out;
  out.dims = (p.joints ? 66 : 0) + 3 * M;
  if (p.layout >= 0)
    out.layout = d.layouts[p.layout].name, out.marker_names = d.layouts[p.layout].markers;
  std::vector<float> values;
  std::set<int> clips;
  for (int w = 0; w < d.numWindows(); ++w) {
    if (d.window_split[w] != s || (!use_mirrored && d.window_mirrored[w])) continue;
    out.window_index.push_back(w);
    clips.insert(d.window_clip[w]);
    for (int t = 0; t < T; ++t) {
      if (p.joints) {
        const float* j = d.joints.data() + (static_cast<std::size_t>(w) * T + t) * 22 * 3;
        values.insert(values.end(), j, j + 66);
      }
      if (p.layout >= 0) {
        const float* m = d.markers[p.layout].data() + (static_cast<std::size_t>(w) * T + t) * M * 3;
        values.insert(values.end(), m, m + 3 * M);
      }
    }
  }
  const long N = static_cast<long>(out.window_index.size());
  out.windows = torch::from_blob(values.data(), {N, T, out.dims}, torch::kFloat32).clone();
  for (int c : clips) out.clips.push_back(d.clips[c].path);
  return out;
}

}  // namespace mojo::model
