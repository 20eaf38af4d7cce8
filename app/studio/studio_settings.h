// Every option of the Studio in one struct: the settings file (JSON), the command-line flags of
// mojo-studio and `mojo render`, the UI's sliders and the golden-image states all read and write
// it through one table of fields (settingsFields(), an engine::OptionTable), so a state is
// reproducible anywhere.
#pragma once

#include <string>
#include <vector>

#include "app/render/camera.h"
#include "engine/io/error.h"
#include "engine/util/option_table.h"

namespace mojo::app {

enum class SampleLayout { kOverlay, kLineUp, kGrid };
enum class LoopMode { kOff, kAll, kRange };
const char* loopModeName(LoopMode l);

struct StudioSettings {
  // What to predict.
  std::string clip;            // BVH, ASF/AMC (the .amc), AMASS .npz, or a dataset .npz; "": none
  std::string units = "auto";  // length unit of the clip (mojo info --units)
  double source_fps = 0;       // > 0: the clip's true frame rate (mojo info --fps)
  std::string amass_model;     // the SMPL-H/SMPL-X file AMASS .npz clips are evaluated with
  int window = 0;              // dataset window (clip = dataset .npz)
  // First predicted frame of the clip at 15 fps: -1 the middle, kStartAtEnd after its last frame.
  int start_frame = -1;
  static constexpr int kStartAtEnd = -2;
  std::string model;       // trained model (empty: engine::defaultModelPath())
  std::string body;        // body model (empty: assets/body/mojo_body.npz)
  std::string prior;       // projection pose prior (empty: the shipped one; "none": isotropic)
  int samples = 10;        // K, 1..50
  int bands = -1;          // L (-1: the model's; 0: N(0, I) everywhere), 0..45
  bool dlow = true;        // DLow sampling on the lowest L bands
  bool projection = true;  // recursive projection
  bool contacts = true;    // projection fits keep hands out of the torso, the body above the floor
  bool normalize_size = true;  // the network at its training body size (model/body_size.h)
  // Predict from the clip's (or take's) retargeted bodies: their shape and last pose start the
  // projection, so a kept future continues them (model/predictor.h ObservedBodies); off: the
  // shape estimated from the history's markers, as `mojo predict` and the paper. Clips only.
  bool observed_bodies = true;
  int seed = 0;
  int threads = 0;  // fitting threads (0: all cores)
  // What to show.
  SampleLayout layout = SampleLayout::kOverlay;
  int solo = 0;       // 0: all samples; k >= 1: sample k only
  double frame = 30;  // display frame in the window (0..59; history 0..14), 15 fps units
  bool show_body = true, show_markers = false, show_skeleton = false;
  bool show_ground_truth = true, show_history = true, show_ground = true;
  bool error_colors = false;            // markers coloured by distance to the ground truth
  bool ghosts = false;                  // onion skin of earlier frames
  int ghost_count = 3, ghost_step = 5;  // frames between ghosts (15 fps)
  bool trails = false;                  // pelvis paths
  float overlay_alpha = 0.45f;          // body opacity in the overlay layout with K > 1
  float spacing = 1.0f;                 // metres between samples in line-up and grid layouts
  bool auto_frame = true;               // frame the camera on the subject on load
  Camera camera;
  bool show_text = false;  // frame and settings text in headless renders
  // Playback and window.
  float speed = 1.0f;  // ratio to real time (1 = 15 model frames per second)
  LoopMode loop = LoopMode::kAll;
  bool playing = false;
  int width = 1280, height = 720;  // window, or image in headless renders
  bool presentation = false;       // clean background, larger fonts
  float ui_scale = 1.0f;
  // Window multisampling: 0, 2, 4 or 8 samples per pixel; -1 = auto: 4 on a GPU, 0 on a software
  // renderer (llvmpipe: 4x costs 5x the frame time, measured in benchmarks/RESULTS.md).
  int msaa = -1;

  engine::Status validate() const;
};

// The table of every setting (engine/util/option_table.h): each field's key (= the --flag), type,
// default (StudioSettings' initialiser), range, value name ("" for booleans: a bare --flag sets
// true) and help, in the order of the help text and the JSON file.
using SettingsTable = engine::OptionTable<StudioSettings>;
const SettingsTable& settingsFields();

// JSON: an object of fields; unknown keys and wrong types are errors naming the key. Lenient:
// each value is read as the text its flag would take ("7" and 7 for samples, "on" and true).
std::string settingsToJson(const StudioSettings& s);
engine::Status applySettingsJson(const std::string& json_text, StudioSettings* s,
                                 const std::string& origin = "settings");
engine::Expected<StudioSettings> loadSettingsFile(const std::string& path);
engine::Status saveSettingsFile(const std::string& path, const StudioSettings& s);

// Flags "--samples 10", "--samples=10", "--markers" (booleans), "--no-markers"; unknown flags
// are errors. Non-flag arguments go to *positional.
engine::Status applySettingsFlags(const std::vector<std::string>& args, StudioSettings* s,
                                  std::vector<std::string>* positional);
std::string settingsFlagsHelp();

}  // namespace mojo::app
