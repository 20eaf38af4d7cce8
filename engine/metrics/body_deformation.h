// Body deformation of a marker sequence (docs/method.md section 7, the reference's definition):
// for each rigid-ish marker group (head {RFHD, LFHD, RBHD, LBHD}, upper torso {RSHO, LSHO, CLAV,
// C7}, lower torso {RFWT, LFWT, LBWT, RBWT}), the sum over the group's 6 marker pairs of the
// standard deviation over frames (ddof 0) of the pair distance. Metres.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "engine/io/error.h"

namespace mojo::engine {

struct BodyDeformation {
  double head = 0, upper_torso = 0, lower_torso = 0;  // metres
};

// Marker indices of the three groups in a layout's marker names; errors name a missing marker.
Expected<std::array<std::array<int, 4>, 3>> deformationGroups(
    const std::vector<std::string>& names);

// frames: [T][M] marker positions (metres, any frame). T >= 1.
BodyDeformation bodyDeformation(const std::vector<std::vector<Eigen::Vector3d>>& frames,
                                const std::array<std::array<int, 4>, 3>& groups);

}  // namespace mojo::engine
