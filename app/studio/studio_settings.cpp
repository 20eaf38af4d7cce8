#include "app/studio/studio_settings.h"

#include <nlohmann/json.hpp>
#include <string_view>

#include "engine/io/file_io.h"
#include "engine/io/text_parser.h"
#include "engine/motion/units.h"

namespace mojo::app {
namespace {

using engine::Error;
using engine::OptionSlot;
using engine::Status;

const char* kLoops[] = {"off", "all", "range"};

// A float as the settings file writes it (JSON, e.g. "0.8999999761581421").
std::string num(double v) {
  nlohmann::json j = v;
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

// "end", "middle", -1 or a frame number (15 fps).
Status parseStartFrame(StudioSettings& s, const std::string& v, const std::string& name) {
  if (v == "end") return s.start_frame = StudioSettings::kStartAtEnd, Status::Ok();
  if (v == "middle") return s.start_frame = -1, Status::Ok();
  long n = 0;
  if (!engine::parseLong(v, &n) || n < -1 || n > 100000000)
    return Error(name + ": expected a frame number (15 fps), -1 (the middle) or end, got \"" +
                 v.substr(0, 40) + "\"");
  s.start_frame = static_cast<int>(n);
  return Status::Ok();
}

std::string printStartFrame(const StudioSettings& s) {
  return s.start_frame == StudioSettings::kStartAtEnd ? "end" : std::to_string(s.start_frame);
}

// "X,Y,Z" in metres.
Status parseTarget(StudioSettings& s, const std::string& v, const std::string& name) {
  float t[3];
  std::size_t start = 0;
  for (int i = 0; i < 3; ++i) {
    const std::size_t comma = i < 2 ? v.find(',', start) : v.size();
    double x = 0;
    if (comma == std::string::npos ||
        !engine::parseDouble(engine::trim(std::string_view(v).substr(start, comma - start)), &x))
      return Error(name + ": expected X,Y,Z in metres, got \"" + v + "\"");
    t[i] = static_cast<float>(x);
    start = comma + 1;
  }
  for (int i = 0; i < 3; ++i) s.camera.target[i] = t[i];
  return Status();
}
std::string printTarget(const StudioSettings& s) {
  return num(s.camera.target[0]) + "," + num(s.camera.target[1]) + "," + num(s.camera.target[2]);
}

// Every setting, in the order of the help text and the JSON file. The ranges are validate()'s.
SettingsTable makeTable() {
  using S = StudioSettings;
  SettingsTable t;
  // The clip and how it is read (units, frame rate), the window or start frame (15 fps).
  t.text("clip", &S::clip, "FILE",
         "mocap clip (BVH, ASF/AMC: the .amc, AMASS .npz) or dataset .npz");
  t.text("amass-model", &S::amass_model, "FILE",
         "your SMPL-H/SMPL-X model file for AMASS .npz clips");
  t.text("units", &S::units, "UNIT",
         "length unit of the clip: auto, m, cm, mm, inch, cmu, or metres");
  t.number("source-fps", &S::source_fps, "FPS", "the clip's true frame rate (0: from the file)");
  t.integer("window", &S::window, "I", "dataset window (when the clip is a dataset)");
  t.custom("start-frame", parseStartFrame, printStartFrame, "N|end",
           "first predicted frame of the clip at 15 fps (-1: middle; end: after its last frame)");
  // The model, the body, the prior and the prediction's options.
  t.text("model", &S::model, "FILE", "trained model (default: the shipped DLow model)");
  t.text("body", &S::body, "FILE", "body model (default: the built-in body)");
  t.text("prior", &S::prior, "FILE", "projection pose prior (default: shipped; none)");
  t.integer("samples", &S::samples, 1, 50, "K", "number of futures, 1 to 50");
  t.integer("bands", &S::bands, -1, 45, "L",
            "DLow band threshold (-1: the model's; 0: N(0, I)), up to 45");
  t.boolean("dlow", &S::dlow, "DLow sampling (off: N(0, I) in every band)");
  t.boolean("projection", &S::projection, "recursive projection");
  t.boolean("contacts", &S::contacts,
            "contacts in the projection fit (hands out of the torso, the body above the floor)");
  t.boolean("normalize-size", &S::normalize_size,
            "the network sees the history at its training body size (models with a size "
            "reference)");
  t.boolean("observed-bodies", &S::observed_bodies,
            "predict from the clip's retargeted bodies (their shape and last pose), so a kept "
            "future continues them");
  t.integer("seed", &S::seed, "S", "random seed");
  t.integer("threads", &S::threads, 0, 256, "N", "fitting threads (0: all cores)");
  t.enumeration("layout", &S::layout,
                {{"overlay", SampleLayout::kOverlay},
                 {"lineup", SampleLayout::kLineUp},
                 {"grid", SampleLayout::kGrid}},
                "", "how the K futures are placed");
  // What is drawn, and how the samples are laid out.
  t.integer("solo", &S::solo, "K", "show only sample K (0: all)");
  t.number("frame", &S::frame, 0, 59, "F",
           "display frame in the window, 0 to 59 (history 0 to 14)");
  t.boolean("body-mesh", &S::show_body, "draw bodies");
  t.boolean("markers", &S::show_markers, "draw markers");
  t.boolean("skeleton", &S::show_skeleton, "draw skeletons");
  t.boolean("ground-truth", &S::show_ground_truth, "draw the recorded future (ghost)");
  t.boolean("history", &S::show_history, "draw the observed body during the prediction");
  t.boolean("ground", &S::show_ground, "draw the floor");
  t.boolean("error-colors", &S::error_colors,
            "colour markers by their distance to the ground truth");
  t.boolean("ghosts", &S::ghosts, "onion skin of earlier frames");
  t.integer("ghost-count", &S::ghost_count, 0, 20, "N", "ghosts per sample");
  t.integer("ghost-step", &S::ghost_step, 1, 30, "N", "frames between ghosts");
  t.boolean("trails", &S::trails, "pelvis paths");
  t.number("overlay-alpha", &S::overlay_alpha, 0.05, 1, "A",
           "body opacity in the overlay layout, 0.05 to 1");
  t.number("spacing", &S::spacing, 0.1, 5, "M", "metres between samples (line-up, grid)");
  t.boolean("auto-frame", &S::auto_frame, "frame the camera on the subject");
  // The camera (degrees, metres): its ranges are Camera::validate()'s.
  t.number(
      "camera-yaw", [](S& s) { return OptionSlot(&s.camera.yaw_degrees); }, "DEG",
      "orbit yaw, degrees");
  t.number(
      "camera-pitch", [](S& s) { return OptionSlot(&s.camera.pitch_degrees); }, "DEG",
      "orbit pitch, degrees");
  t.number(
      "camera-distance", [](S& s) { return OptionSlot(&s.camera.distance); }, "M",
      "orbit distance, metres");
  t.number(
      "camera-fov", [](S& s) { return OptionSlot(&s.camera.fov_degrees); }, "DEG",
      "vertical field of view, degrees");
  t.custom("camera-target", parseTarget, printTarget, "X,Y,Z",
           "orbit centre, metres (body frame, Y up)");
  t.boolean(
      "ortho", [](S& s) { return OptionSlot(&s.camera.orthographic); }, "orthographic camera");
  // Text, playback, the window or image size (pixels) and the UI.
  t.boolean("text", &S::show_text, "settings text in headless renders");
  t.number("speed", &S::speed, 0.05, 8, "X", "playback speed ratio, 0.05 to 8");
  t.enumeration(
      "loop", &S::loop,
      {{kLoops[0], LoopMode::kOff}, {kLoops[1], LoopMode::kAll}, {kLoops[2], LoopMode::kRange}}, "",
      "loop mode");
  t.boolean("play", &S::playing, "start playing");
  t.integer("width", &S::width, 16, 8192, "PX", "window or image width");
  t.integer("height", &S::height, 16, 8192, "PX", "window or image height");
  t.boolean("presentation", &S::presentation,
            "presentation preset: clean background, larger fonts");
  t.number("ui-scale", &S::ui_scale, 0.5, 4, "X", "UI font scale");
  t.integer("msaa", &S::msaa, "N",
            "window multisampling: 0, 2, 4, 8 (-1: 4 on a GPU, 0 on llvmpipe)");
  return t;
}

bool isSwitch(const SettingsTable::Field& f) { return f.type == engine::OptionType::kBool; }

}  // namespace

const char* loopModeName(LoopMode l) { return kLoops[int(l)]; }

const SettingsTable& settingsFields() {
  static const SettingsTable table = makeTable();
  return table;
}

// The ranges of single fields are the table's (checkRanges: "samples: expected 1 to 50, got 51").
Status StudioSettings::validate() const {
  MOJO_RETURN_IF_ERROR(settingsFields().checkRanges(*this));
  if (seed < 0) return Error("seed: expected a number >= 0");
  if (units != "auto" && !engine::parseLengthUnit(units).ok())
    return Error("units: expected auto, m, cm, mm, inch, cmu or metres per unit, got '" + units +
                 "'");
  if (!(source_fps == 0 || (source_fps >= 1 && source_fps <= 10000)))
    return Error("source-fps: expected 0 (from the file) or 1 to 10000");
  if (window < 0) return Error("window: expected a window >= 0");
  if (start_frame < -1 && start_frame != kStartAtEnd)
    return Error("start-frame: expected -1 (the middle), end or a frame >= 15");
  if (solo < 0 || solo > samples)
    return Error("solo: expected 0 (all) to the sample count " + std::to_string(samples));
  if (msaa != -1 && msaa != 0 && msaa != 2 && msaa != 4 && msaa != 8)
    return Error("msaa: expected -1 (auto), 0, 2, 4 or 8");
  return camera.validate();
}

std::string settingsToJson(const StudioSettings& s) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  settingsFields().writeJson(s, &j);
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

Status applySettingsJson(const std::string& text, StudioSettings* s, const std::string& origin) {
  auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object())
    return Error(origin + ": expected a JSON object of settings (see mojo-studio --help)");
  const SettingsTable& table = settingsFields();
  for (auto it = j.begin(); it != j.end(); ++it) {
    const SettingsTable::Field* f = table.find(it.key());
    if (!f) return Error(origin + ": unknown setting \"" + it.key() + "\"");
    if (auto st = table.setJson(*f, *it, s); !st.ok()) return st.error().withContext(origin);
  }
  return Status();
}

engine::Expected<StudioSettings> loadSettingsFile(const std::string& path) {
  auto bytes = engine::readFile(path);
  if (!bytes.ok()) return bytes.error();
  StudioSettings s;
  MOJO_RETURN_IF_ERROR(applySettingsJson(*bytes, &s, path));
  if (auto st = s.validate(); !st.ok()) return st.error().withContext(path);
  return s;
}

Status saveSettingsFile(const std::string& path, const StudioSettings& s) {
  return engine::writeFileAtomic(path, settingsToJson(s));
}

Status applySettingsFlags(const std::vector<std::string>& args, StudioSettings* s,
                          std::vector<std::string>* positional) {
  const SettingsTable& table = settingsFields();
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.rfind("--", 0) != 0) {
      if (positional) positional->push_back(a);
      continue;
    }
    std::string key = a.substr(2), value;
    const auto eq = key.find('=');
    const bool inline_value = eq != std::string::npos;
    if (inline_value) value = key.substr(eq + 1), key = key.substr(0, eq);
    const SettingsTable::Field* f = table.findFlag(key);
    if (!f && !inline_value && key.rfind("no-", 0) == 0) {
      f = table.findFlag(key.substr(3));
      if (f && isSwitch(*f)) {
        if (auto st = table.setText(*f, "false", s, f->key); !st.ok()) return st;
        continue;
      }
      f = nullptr;
    }
    if (!f) return Error("unknown option --" + key + " (see --help)");
    if (!inline_value) {
      if (isSwitch(*f)) {
        value = "true";  // a bare boolean flag; "--projection off" (an explicit value) too
        static const char* kWords[] = {"on", "off", "true", "false", "yes", "no"};
        if (i + 1 < args.size())
          for (const char* w : kWords)
            if (args[i + 1] == w) {
              value = args[++i];
              break;
            }
      } else {
        if (i + 1 >= args.size())
          return Error("--" + key + " needs a value (" + f->value_name + ")");
        value = args[++i];
      }
    }
    if (auto st = table.setText(*f, value, s, f->key); !st.ok()) return st;  // names the key
  }
  return Status();
}

std::string settingsFlagsHelp() {
  const SettingsTable& table = settingsFields();
  const StudioSettings defaults;
  std::string out;
  for (const auto& f : table.fields()) {
    std::string flag = "  --" + f.flag + (isSwitch(f) ? "" : " " + f.value_name);
    if (isSwitch(f)) flag += " | --no-" + f.flag;
    if (flag.size() < 34)
      flag.resize(34, ' ');
    else
      flag += "\n" + std::string(34, ' ');
    out += flag + f.help + " [" + table.jsonText(f, defaults) + "]\n";
  }
  return out;
}

}  // namespace mojo::app
