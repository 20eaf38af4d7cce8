// Where the shipped assets live and how they are named. Every body has a stem (its file name
// without .npz) that names its companions:
//   assets/body/<stem>.npz                 the body model
//   assets/markers/<stem>_<LAYOUT>.json    its marker layouts (CMU41, SSM2_67)
//   assets/prior/<stem>_pose_prior.json    its learned pose prior
// The default body is the MakeHuman body (mojo_makehuman); models record the hash of the body
// they were trained on, and shippedBodyWithHash finds it among the shipped bodies.
#pragma once

#include <string>
#include <vector>

#include "engine/io/error.h"

namespace mojo::engine {

// $MOJO_ASSETS if set, else the folder compiled in (the source tree's assets/).
std::string assetsDir();
// assets/body/mojo_makehuman.npz
std::string defaultBodyPath();
// The model `mojo predict`, `mojo render` and the Studio use when none is given:
// assets/models/dlow_makehuman_kl4_dance025_loop3_walk3_cmu41.pt (a DLow file, which carries its
// CVAE; on the default body; assets/README.md).
std::string defaultModelPath();
// "mojo_makehuman" for ".../mojo_makehuman.npz".
std::string bodyStem(const std::string& body_path);
// The layout file of a body: a name (CMU41) becomes assets/markers/<stem>_<NAME>.json; a
// path (containing '/' or ending in .json) is returned as it is.
std::string markerLayoutPath(const std::string& body_path, const std::string& layout);
// assets/prior/<stem>_pose_prior.json (which may not exist).
std::string posePriorPath(const std::string& body_path);
// The shipped bodies (assets/body/*.npz), sorted.
std::vector<std::string> shippedBodies();
// The shipped body whose file's FNV-1a 64 hash (hex) is `hash`; an error names the hash and
// the bodies looked at.
Expected<std::string> shippedBodyWithHash(const std::string& hash);

// The body a model (or a prediction, a dataset) belongs to: `explicit_body` when given, else the
// shipped body whose hash is `recorded_hash`, else (nothing recorded) the default body.
Expected<std::string> bodyFor(const std::string& explicit_body, const std::string& recorded_hash);

}  // namespace mojo::engine
