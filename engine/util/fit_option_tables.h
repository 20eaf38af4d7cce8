// The option tables (engine/util/option_table.h) of engine/fit's options structs, kept outside
// engine/fit: each field's key, flag, type and help, its default the struct's own. Their ranges
// stay in the structs' validate() (engine/fit/*.cpp), so these tables declare none: a value read
// through them is typed, and validate() decides whether it is in range. A new field of one of
// these structs that a command or a config should reach is one more line here.
#pragma once

#include "engine/fit/dataset_builder.h"
#include "engine/fit/marker_fit.h"
#include "engine/fit/pose_prior.h"
#include "engine/util/option_table.h"

namespace mojo::engine {

// The projection fit's weights (mojo predict --prior-weight, --limit-weight).
const OptionTable<MarkerFitOptions>& markerFitOptionTable();
// `mojo prepare`'s options (the retargeting's shape_frames among them).
const OptionTable<PrepareOptions>& prepareOptionTable();
// `mojo prior`'s options.
const OptionTable<PosePriorLearnOptions>& posePriorLearnOptionTable();

}  // namespace mojo::engine
