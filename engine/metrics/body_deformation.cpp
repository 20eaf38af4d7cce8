#include "engine/metrics/body_deformation.h"

#include <algorithm>
#include <cmath>

namespace mojo::engine {

Expected<std::array<std::array<int, 4>, 3>> deformationGroups(
    const std::vector<std::string>& names) {
  static const char* kGroups[3][4] = {{"RFHD", "LFHD", "RBHD", "LBHD"},
                                      {"RSHO", "LSHO", "CLAV", "C7"},
                                      {"RFWT", "LFWT", "LBWT", "RBWT"}};
  std::array<std::array<int, 4>, 3> out{};
  for (int g = 0; g < 3; ++g) {
    for (int k = 0; k < 4; ++k) {
      int found = -1;
      for (std::size_t i = 0; i < names.size(); ++i) {
        if (names[i] == kGroups[g][k]) found = static_cast<int>(i);
      }
      if (found < 0)
        return Error(std::string("body deformation: the layout has no marker ") + kGroups[g][k]);
      out[g][k] = found;
    }
  }
  return out;
}

BodyDeformation bodyDeformation(const std::vector<std::vector<Eigen::Vector3d>>& frames,
                                const std::array<std::array<int, 4>, 3>& groups) {
  double sums[3] = {0, 0, 0};
  const double t = static_cast<double>(frames.size());
  for (int g = 0; g < 3; ++g) {
    for (int a = 0; a < 4; ++a) {
      for (int b = a + 1; b < 4; ++b) {
        double mean = 0, var = 0;  // two passes: the spread is tiny next to the distance
        for (const auto& f : frames) mean += (f[groups[g][a]] - f[groups[g][b]]).norm();
        mean /= t;
        for (const auto& f : frames) {
          const double e = (f[groups[g][a]] - f[groups[g][b]]).norm() - mean;
          var += e * e;
        }
        sums[g] += std::sqrt(var / t);
      }
    }
  }
  return {sums[0], sums[1], sums[2]};
}

}  // namespace mojo::engine
