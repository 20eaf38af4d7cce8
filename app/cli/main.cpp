// `mojo`: the command-line tool of MOJO Studio. Dispatches to subcommands (see commands.h).
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "app/cli/commands.h"
#include "engine/io/temp_file.h"

#ifndef MOJO_VERSION
#define MOJO_VERSION "unknown"
#endif

namespace mojo::app {

const std::vector<CliCommand>& cliCommands() {
  static const std::vector<CliCommand> kCommands = {
      {"info",
       "summarise motion files (BVH, ASF/AMC, AMASS npz): joints, frames, fps, units, glitches",
       runInfoCommand},
      {"body", "look at body models: info MODEL, export MODEL --out x.obj (markers as spheres)",
       runBodyCommand},
      {"fit", "retarget a clip onto a body model: shape, poses, joints and markers per frame",
       runFitCommand},
      {"prepare",
       "mocap clips -> a MOJO dataset: retargeted markers and joints in canonical windows",
       runPrepareCommand},
      {"prior", "learn the projection's pose prior (Gaussian + joint limits) from a dataset",
       runPriorCommand},
#ifdef MOJO_HAVE_MODEL
      {"train", "train a MOJO CVAE on a prepared dataset (JSON config; resumable)",
       runTrainCommand},
      {"train-dlow", "train DLow's Q network on a trained CVAE's lowest latent bands",
       runTrainDlowCommand},
      {"sample",
       "K futures of a trained model for a dataset window (DLow or N(0, I), no projection)",
       runSampleCommand},
      {"model-info", "a trained model's metadata and latent spectrum", runModelInfoCommand},
      {"calibrate-size", "a copy of a model that records its training bodies' size",
       runCalibrateSizeCommand},
      {"predict", "K futures with recursive projection for a clip frame or a dataset window",
       runPredictCommand},
      {"continue",
       "a take: a clip continued past a frame by chosen futures, chained, towards a goal",
       runContinueCommand},
      {"bench", "time the projection fit, predictions with and without projection, sampling",
       runBenchCommand},
      {"eval", "the paper's metrics for configured runs on a dataset split (markdown + JSON)",
       runEvalCommand},
      {"export",
       "a prediction as glTF 2.0 (skinned body, animation per sample or side by side) or BVH",
       runExportCommand},
#endif
#ifdef MOJO_HAVE_STUDIO
      {"render",
       "draw a Studio state headless: PNG, filmstrip of N poses per sample, frames, video",
       runRenderCommand},
#endif
  };
  return kCommands;
}

}  // namespace mojo::app

namespace {

void printUsage(FILE* out) {
  std::fprintf(out,
               "usage: mojo COMMAND [options] [args]\n\n"
               "MOJO Studio %s: predicting how 3D bodies move (MOJO, CVPR 2021).\n\ncommands:\n",
               MOJO_VERSION);
  for (const auto& c : mojo::app::cliCommands())
    std::fprintf(out, "  %-10s %s\n", c.name, c.summary);
  std::fprintf(out, "\n'mojo COMMAND --help' describes a command.\n");
}

}  // namespace

int main(int argc, char** argv) {
  // Ctrl-C, SIGTERM, SIGHUP: no temporary file is left behind (engine/io/temp_file.h).
  mojo::engine::installTempFileCleanup();
  if (argc < 2) {
    printUsage(stderr);
    return 2;
  }
  std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    printUsage(stdout);
    return 0;
  }
  if (name == "--version") {
    std::printf("mojo %s\n", MOJO_VERSION);
    return 0;
  }
  std::vector<std::string> args(argv + 2, argv + argc);
  for (const auto& c : mojo::app::cliCommands()) {
    if (name != c.name) continue;
    // No input may abort the program: anything a command did not catch becomes a message.
    try {
      return c.run(args);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "mojo %s: error: %s\n", c.name, e.what());
    } catch (...) {
      std::fprintf(stderr, "mojo %s: error: an unexpected failure\n", c.name);
    }
    return 1;
  }
  std::fprintf(stderr, "mojo: unknown command '%s'\n\n", name.c_str());
  printUsage(stderr);
  return 2;
}
