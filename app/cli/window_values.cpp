#include "app/cli/window_values.h"

#include <string>

#include "engine/body/smpl_skeleton.h"

namespace mojo::app {

engine::Expected<std::vector<float>> windowValues(const engine::MotionDataset& d, int w,
                                                  const model::ModelInfo& info) {
  const int T = d.windowFrames();
  bool joints = info.representation == "joints" || info.representation.rfind("joints+", 0) == 0;
  int layout = info.layout.empty() ? -1 : d.layoutIndex(info.layout);
  if (!info.layout.empty() && layout < 0)
    return engine::Error("the dataset has no '" + info.layout + "' markers (the model's layout)");
  const int M = layout >= 0 ? static_cast<int>(d.layouts[layout].markers.size()) : 0;
  std::vector<float> v;
  for (int t = 0; t < T; ++t) {
    if (joints) {
      const float* j =
          d.joints.data() + (static_cast<std::size_t>(w) * T + t) * engine::kBodyJointValues;
      v.insert(v.end(), j, j + engine::kBodyJointValues);
    }
    if (layout >= 0) {
      const float* m = d.markers[layout].data() + (static_cast<std::size_t>(w) * T + t) * M * 3;
      v.insert(v.end(), m, m + 3 * M);
    }
  }
  if (static_cast<int>(v.size()) != T * info.dims)
    return engine::Error("the dataset's frames have " + std::to_string(v.size() / T) +
                         " values, the model expects " + std::to_string(info.dims));
  return v;
}

}  // namespace mojo::app
