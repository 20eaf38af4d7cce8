// Left/right mirroring of a posed body about the world plane x = 0 of the body model frame (a
// vertical plane: the model frame is Y up): joint j takes the mirrored rotation of its left/right
// counterpart, axis-angle (a, b, c) -> (a, -b, -c); the global orientation R becomes S R S with
// S = diag(-1, 1, 1); the translation keeps the pelvis on the mirrored pelvis. Exact for a body
// model that is symmetric about its x = 0 plane (the built-in body and SMPL are, to mesh
// precision); markers and joints of the mirrored body are evaluated from the mirrored pose.
#pragma once

#include <vector>

#include "engine/body/body_model.h"
#include "engine/io/error.h"

namespace mojo::engine {

// counterpart[j]: the joint named with left/right swapped ("left_hip" <-> "right_hip", also
// "l_"/"r_" and "L"/"R" prefixes), j itself for midline joints. Fails when a side has no match.
Expected<std::vector<int>> mirrorJointMap(const BodyModel& model);

// The mirrored pose (same betas). `counterpart` from mirrorJointMap.
BodyPose mirrorPose(const BodyModel& model, const std::vector<int>& counterpart,
                    const BodyPose& pose);

}  // namespace mojo::engine
