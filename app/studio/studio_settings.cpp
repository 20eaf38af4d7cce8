#include "app/studio/studio_settings.h"

#include <cmath>
#include <cstdlib>
#include <iterator>
#include <nlohmann/json.hpp>

#include "engine/io/file_io.h"
#include "engine/motion/units.h"

namespace mojo::app {
namespace {

using engine::Error;
using engine::Status;

const char* kLayouts[] = {"overlay", "lineup", "grid"};
const char* kLoops[] = {"off", "all", "range"};

Status parseInt(const std::string& key, const std::string& v, int* out) {
  char* end = nullptr;
  const long x = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || x < -1000000 || x > 1000000)
    return Error(key + ": expected a whole number, got \"" + v + "\"");
  *out = static_cast<int>(x);
  return Status();
}
template <typename F>
Status parseFloat(const std::string& key, const std::string& v, F* out) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !std::isfinite(x))
    return Error(key + ": expected a number, got \"" + v + "\"");
  *out = static_cast<F>(x);
  return Status();
}
Status parseBool(const std::string& key, const std::string& v, bool* out) {
  if (v == "true" || v == "on" || v == "1" || v == "yes") return *out = true, Status();
  if (v == "false" || v == "off" || v == "0" || v == "no") return *out = false, Status();
  return Error(key + ": expected true or false (on/off), got \"" + v + "\"");
}
std::string num(double v) {
  nlohmann::json j = v;
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

SettingsField intField(const char* key, const char* vn, const char* help, int StudioSettings::*m) {
  return {key, vn, help,
          [key, m](StudioSettings* s, const std::string& v) { return parseInt(key, v, &(s->*m)); },
          [m](const StudioSettings& s) { return std::to_string(s.*m); }};
}
template <typename F>
SettingsField floatField(const char* key, const char* vn, const char* help, F StudioSettings::*m) {
  return {
      key, vn, help,
      [key, m](StudioSettings* s, const std::string& v) { return parseFloat(key, v, &(s->*m)); },
      [m](const StudioSettings& s) { return num(s.*m); }};
}
SettingsField boolField(const char* key, const char* help, bool StudioSettings::*m) {
  return {key, "", help,
          [key, m](StudioSettings* s, const std::string& v) { return parseBool(key, v, &(s->*m)); },
          [m](const StudioSettings& s) { return std::string(s.*m ? "true" : "false"); }};
}
SettingsField stringField(const char* key, const char* vn, const char* help,
                          std::string StudioSettings::*m) {
  return {key, vn, help,
          [m](StudioSettings* s, const std::string& v) { return s->*m = v, Status(); },
          [m](const StudioSettings& s) { return s.*m; }};
}
SettingsField cameraFloat(const char* key, const char* help, float Camera::*m) {
  return {key, "DEG", help,
          [key, m](StudioSettings* s, const std::string& v) {
            return parseFloat(key, v, &(s->camera.*m));
          },
          [m](const StudioSettings& s) { return num(s.camera.*m); }};
}

// The clip and how it is read (units, frame rate), the window or start frame (15 fps).
std::vector<SettingsField> clipFields() {
  using S = StudioSettings;
  return {
      stringField("clip", "FILE", "mocap clip (BVH, ASF/AMC: the .amc, AMASS .npz) or dataset .npz",
                  &S::clip),
      stringField("amass-model", "FILE", "your SMPL-H/SMPL-X model file for AMASS .npz clips",
                  &S::amass_model),
      stringField("units", "UNIT", "length unit of the clip: auto, m, cm, mm, inch, cmu, or metres",
                  &S::units),
      floatField("source-fps", "FPS", "the clip's true frame rate (0: from the file)",
                 &S::source_fps),
      intField("window", "I", "dataset window (when the clip is a dataset)", &S::window),
      intField("start-frame", "N", "first predicted frame of the clip at 15 fps (-1: middle)",
               &S::start_frame),
  };
}

// The model, the body, the prior and the prediction's options.
std::vector<SettingsField> predictionFields() {
  using S = StudioSettings;
  return {
      stringField("model", "FILE", "trained model (default: the shipped DLow model)", &S::model),
      stringField("body", "FILE", "body model (default: the built-in body)", &S::body),
      stringField("prior", "FILE", "projection pose prior (default: shipped; none)", &S::prior),
      intField("samples", "K", "number of futures, 1 to 50", &S::samples),
      intField("bands", "L", "DLow band threshold (-1: the model's; 0: N(0, I)), up to 45",
               &S::bands),
      boolField("dlow", "DLow sampling (off: N(0, I) in every band)", &S::dlow),
      boolField("projection", "recursive projection", &S::projection),
      boolField("contacts",
                "contacts in the projection fit (hands out of the torso, the body above "
                "the floor)",
                &S::contacts),
      intField("seed", "S", "random seed", &S::seed),
      intField("threads", "N", "fitting threads (0: all cores)", &S::threads),
      {"layout", "overlay|lineup|grid", "how the K futures are placed",
       [](S* s, const std::string& v) {
         for (int i = 0; i < 3; ++i)
           if (v == kLayouts[i]) return s->layout = SampleLayout(i), Status();
         return Status(Error("layout: expected overlay, lineup or grid, got \"" + v + "\""));
       },
       [](const S& s) { return std::string(kLayouts[int(s.layout)]); }},
  };
}

// What is drawn, and how the samples are laid out.
std::vector<SettingsField> viewFields() {
  using S = StudioSettings;
  return {
      intField("solo", "K", "show only sample K (0: all)", &S::solo),
      floatField("frame", "F", "display frame in the window, 0 to 59 (history 0 to 14)", &S::frame),
      boolField("body-mesh", "draw bodies", &S::show_body),
      boolField("markers", "draw markers", &S::show_markers),
      boolField("skeleton", "draw skeletons", &S::show_skeleton),
      boolField("ground-truth", "draw the recorded future (ghost)", &S::show_ground_truth),
      boolField("history", "draw the observed body during the prediction", &S::show_history),
      boolField("ground", "draw the floor", &S::show_ground),
      boolField("error-colors", "colour markers by their distance to the ground truth",
                &S::error_colors),
      boolField("ghosts", "onion skin of earlier frames", &S::ghosts),
      intField("ghost-count", "N", "ghosts per sample", &S::ghost_count),
      intField("ghost-step", "N", "frames between ghosts", &S::ghost_step),
      boolField("trails", "pelvis paths", &S::trails),
      floatField("overlay-alpha", "A", "body opacity in the overlay layout, 0.05 to 1",
                 &S::overlay_alpha),
      floatField("spacing", "M", "metres between samples (line-up, grid)", &S::spacing),
      boolField("auto-frame", "frame the camera on the subject", &S::auto_frame),
  };
}

// The camera (degrees, metres).
std::vector<SettingsField> cameraFields() {
  using S = StudioSettings;
  return {
      cameraFloat("camera-yaw", "orbit yaw, degrees", &Camera::yaw_degrees),
      cameraFloat("camera-pitch", "orbit pitch, degrees", &Camera::pitch_degrees),
      {"camera-distance", "M", "orbit distance, metres",
       [](S* s, const std::string& v) {
         return parseFloat("camera-distance", v, &s->camera.distance);
       },
       [](const S& s) { return num(s.camera.distance); }},
      cameraFloat("camera-fov", "vertical field of view, degrees", &Camera::fov_degrees),
      {"camera-target", "X,Y,Z", "orbit centre, metres (body frame, Y up)",
       [](S* s, const std::string& v) {
         float t[3];
         std::string rest = v;
         for (int i = 0; i < 3; ++i) {
           const auto comma = rest.find(',');
           const std::string part = i < 2 ? rest.substr(0, comma) : rest;
           if ((i < 2 && comma == std::string::npos) ||
               !parseFloat("camera-target", part, &t[i]).ok())
             return Status(Error("camera-target: expected X,Y,Z in metres, got \"" + v + "\""));
           if (i < 2) rest = rest.substr(comma + 1);
         }
         for (int i = 0; i < 3; ++i) s->camera.target[i] = t[i];
         return Status();
       },
       [](const S& s) {
         return num(s.camera.target[0]) + "," + num(s.camera.target[1]) + "," +
                num(s.camera.target[2]);
       }},
      {"ortho", "", "orthographic camera",
       [](S* s, const std::string& v) { return parseBool("ortho", v, &s->camera.orthographic); },
       [](const S& s) { return std::string(s.camera.orthographic ? "true" : "false"); }},
  };
}

// Text, playback, the window or image size (pixels) and the UI.
std::vector<SettingsField> playbackFields() {
  using S = StudioSettings;
  return {
      boolField("text", "settings text in headless renders", &S::show_text),
      floatField("speed", "X", "playback speed ratio, 0.05 to 8", &S::speed),
      {"loop", "off|all|range", "loop mode",
       [](S* s, const std::string& v) {
         for (int i = 0; i < 3; ++i)
           if (v == kLoops[i]) return s->loop = LoopMode(i), Status();
         return Status(Error("loop: expected off, all or range, got \"" + v + "\""));
       },
       [](const S& s) { return std::string(kLoops[int(s.loop)]); }},
      boolField("play", "start playing", &S::playing),
      intField("width", "PX", "window or image width", &S::width),
      intField("height", "PX", "window or image height", &S::height),
      boolField("presentation", "presentation preset: clean background, larger fonts",
                &S::presentation),
      floatField("ui-scale", "X", "UI font scale", &S::ui_scale),
      intField("msaa", "N", "window multisampling: 0, 2, 4, 8 (-1: 4 on a GPU, 0 on llvmpipe)",
               &S::msaa),
  };
}

// Every field, in the order of the help text and the JSON file.
std::vector<SettingsField> makeFields() {
  std::vector<SettingsField> f;
  for (auto group : {&clipFields, &predictionFields, &viewFields, &cameraFields, &playbackFields}) {
    std::vector<SettingsField> g = group();
    f.insert(f.end(), std::make_move_iterator(g.begin()), std::make_move_iterator(g.end()));
  }
  return f;
}

const SettingsField* findField(const std::string& key) {
  for (const auto& f : settingsFields())
    if (f.key == key) return &f;
  return nullptr;
}

}  // namespace

const char* loopModeName(LoopMode l) { return kLoops[int(l)]; }

const std::vector<SettingsField>& settingsFields() {
  static const std::vector<SettingsField> fields = makeFields();
  return fields;
}

Status StudioSettings::validate() const {
  if (samples < 1 || samples > 50)
    return Error("samples: expected 1 to 50, got " + std::to_string(samples));
  if (bands < -1 || bands > 45)
    return Error("bands: expected -1 to 45, got " + std::to_string(bands));
  if (seed < 0) return Error("seed: expected a number >= 0");
  if (units != "auto" && !engine::parseLengthUnit(units).ok())
    return Error("units: expected auto, m, cm, mm, inch, cmu or metres per unit, got '" + units +
                 "'");
  if (!(source_fps == 0 || (source_fps >= 1 && source_fps <= 10000)))
    return Error("source-fps: expected 0 (from the file) or 1 to 10000");
  if (threads < 0 || threads > 256) return Error("threads: expected 0 to 256");
  if (window < 0) return Error("window: expected a window >= 0");
  if (start_frame < -1) return Error("start-frame: expected -1 or a frame >= 15");
  if (solo < 0 || solo > samples)
    return Error("solo: expected 0 (all) to the sample count " + std::to_string(samples));
  if (!(frame >= 0 && frame <= 59)) return Error("frame: expected 0 to 59");
  if (ghost_count < 0 || ghost_count > 20) return Error("ghost-count: expected 0 to 20");
  if (ghost_step < 1 || ghost_step > 30) return Error("ghost-step: expected 1 to 30");
  if (!(overlay_alpha >= 0.05f && overlay_alpha <= 1.0f))
    return Error("overlay-alpha: expected 0.05 to 1");
  if (!(spacing >= 0.1f && spacing <= 5.0f)) return Error("spacing: expected 0.1 to 5 metres");
  if (!(speed >= 0.05f && speed <= 8.0f)) return Error("speed: expected 0.05 to 8");
  if (width < 16 || width > 8192 || height < 16 || height > 8192)
    return Error("width, height: expected 16 to 8192 pixels");
  if (!(ui_scale >= 0.5f && ui_scale <= 4.0f)) return Error("ui-scale: expected 0.5 to 4");
  if (msaa != -1 && msaa != 0 && msaa != 2 && msaa != 4 && msaa != 8)
    return Error("msaa: expected -1 (auto), 0, 2, 4 or 8");
  return camera.validate();
}

std::string settingsToJson(const StudioSettings& s) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const auto& f : settingsFields()) {
    const std::string v = f.get(s);
    if (f.value_name.empty()) {
      j[f.key] = v == "true";
    } else {
      auto parsed = nlohmann::ordered_json::parse(v, nullptr, false);
      const bool numeric = !parsed.is_discarded() && parsed.is_number() && f.key != "camera-target";
      if (numeric)
        j[f.key] = parsed;
      else
        j[f.key] = v;
    }
  }
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

Status applySettingsJson(const std::string& text, StudioSettings* s, const std::string& origin) {
  auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object())
    return Error(origin + ": expected a JSON object of settings (see mojo-studio --help)");
  for (auto it = j.begin(); it != j.end(); ++it) {
    const SettingsField* f = findField(it.key());
    if (!f) return Error(origin + ": unknown setting \"" + it.key() + "\"");
    std::string v;
    if (it->is_string())
      v = it->get<std::string>();
    else if (it->is_boolean())
      v = it->get<bool>() ? "true" : "false";
    else if (it->is_number_integer())
      v = std::to_string(it->get<long long>());
    else if (it->is_number())
      v = num(it->get<double>());
    else
      return Error(origin + ": \"" + it.key() + "\": expected a string, number or boolean");
    if (auto st = f->set(s, v); !st.ok()) return st.error().withContext(origin);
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
    const SettingsField* f = findField(key);
    if (!f && !inline_value && key.rfind("no-", 0) == 0) {
      f = findField(key.substr(3));
      if (f && f->value_name.empty()) {
        if (auto st = f->set(s, "false"); !st.ok()) return st;
        continue;
      }
      f = nullptr;
    }
    if (!f) return Error("unknown option --" + key + " (see --help)");
    if (!inline_value) {
      if (f->value_name.empty()) {
        value = "true";  // a bare boolean flag; "--projection off" (an explicit value) too
        static const char* kWords[] = {"on", "off", "true", "false", "yes", "no"};
        if (i + 1 < args.size())
          for (const char* w : kWords)
            if (args[i + 1] == w) value = args[++i];
      } else {
        if (i + 1 >= args.size())
          return Error("--" + key + " needs a value (" + f->value_name + ")");
        value = args[++i];
      }
    }
    if (auto st = f->set(s, value); !st.ok()) return st;  // the message names the key
  }
  return Status();
}

std::string settingsFlagsHelp() {
  std::string out;
  for (const auto& f : settingsFields()) {
    std::string flag = "  --" + f.key + (f.value_name.empty() ? "" : " " + f.value_name);
    if (f.value_name.empty()) flag += " | --no-" + f.key;
    if (flag.size() < 34)
      flag.resize(34, ' ');
    else
      flag += "\n" + std::string(34, ' ');
    out += flag + f.help + " [" + f.get(StudioSettings()) + "]\n";
  }
  return out;
}

}  // namespace mojo::app
