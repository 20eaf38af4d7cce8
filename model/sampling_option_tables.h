// The option tables (engine/util/option_table.h) of the sampling and prediction options:
// SampleOptions (model/sampler.h) and PredictOptions (model/predictor.h), each field's key,
// flag, type and help once; the defaults are the structs'. `mojo sample`, `mojo predict` and
// `mojo bench` take their flags from them. Torch-free.
#pragma once

#include "engine/util/option_table.h"
#include "model/predictor.h"
#include "model/sampler.h"

namespace mojo::model {

// Ranges: samples and bands (the upper bounds against the model: SampleOptions::validate).
const engine::OptionTable<SampleOptions>& sampleOptionTable();
// No ranges: PredictOptions::validate (predictor.cpp) checks them against the model.
const engine::OptionTable<PredictOptions>& predictOptionTable();

}  // namespace mojo::model
