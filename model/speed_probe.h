// Timings of the networks alone for `mojo bench` (torch-free header): a fresh MOJO CVAE of the
// paper's size (CMU-41, D = 123, 1,658,031 parameters; the speed does not depend on the weights)
// on random inputs, on one LibTorch thread, the same computations as
// scripts/python_reference.py times in Python, so the two can be printed side by side.
#pragma once

namespace mojo::model {

// Median seconds of one Adam step at `batch` windows (forward, MOJO loss, backward, update).
double medianTrainStepSeconds(int batch, int repeats);

}  // namespace mojo::model
