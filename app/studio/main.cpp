// mojo-studio: the desktop application (GLFW window), or with --headless the same application in
// an OSMesa context that writes a screenshot of the state and exits.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "app/studio/studio_app.h"
#include "app/studio/studio_model.h"
#include "engine/io/temp_file.h"
#include "engine/io/text_parser.h"

namespace {

const char* kUsage =
    "usage: mojo-studio [CLIP] [--settings FILE] [settings flags]\n"
    "       mojo-studio --headless [CLIP] [--screenshot OUT.png] [--ui] [--frames N] [flags]\n\n"
    "MOJO Studio: K diverse futures of a mocap clip's body with MOJO and recursive projection.\n"
    "Opens the clip (BVH, ASF/AMC, or a dataset .npz from mojo prepare) with the shipped model;\n"
    "without a CLIP, the demo clip. Settings persist in ~/.config/mojo-studio/settings.json\n"
    "(--settings picks another file, --no-save leaves it untouched); flags override them.\n\n"
    "app options:\n"
    "  --headless            no window: run the app in OSMesa, write --screenshot, exit\n"
    "  --screenshot FILE     headless: the PNG to write [mojo-studio-headless.png]\n"
    "  --ui                  headless: draw the UI into the screenshot too\n"
    "  --export FILE         headless: export the prediction as the Export dialog does, by the\n"
    "                        name: .glb/.gltf (layout: overlay = an animation per sample, else\n"
    "                        side by side), .bvh (sample: --solo or 1), .mp4, .png (filmstrip)\n"
    "  --face-z              with --export: the last observed body faces +Z above the origin\n"
    "  --keep-samples K,...  headless: keep sample K of each prediction in turn (as Ctrl+K), each\n"
    "                        predicted from the end of the last one kept\n"
    "  --save-take FILE      headless: then write the take (a take file; not over an existing "
    "one)\n"
    "  --frames N            headless: draw at least N frames (it always waits for the work)\n"
    "  --timeout S           headless: give up waiting after S seconds [120]\n"
    "  --log FILE            write the log panel's lines to FILE at exit\n"
    "  --quit-after S        window: quit S seconds after launch (with --screenshot: write it)\n"
    "  --frame-delay MS      window: sleep MS after every frame (a slow machine, for tests)\n"
    "  --settings FILE       the settings file to read and save\n"
    "  --no-save             do not save the settings at exit\n"
    "  --defaults            ignore the saved settings (start from the defaults)\n\n"
    "settings flags:\n";

}  // namespace

namespace {

using mojo::app::StudioRunOptions;
using mojo::app::StudioSettings;

// The app's own options; the settings flags are left in `rest` for applySettingsFlags.
struct AppOptions {
  StudioRunOptions run;
  bool defaults = false;
  std::vector<std::string> rest;
};

// Reads the app options of `args` into *o. Returns an exit code when the program should stop
// there (--help: 0; a bad value: 2), nothing to go on. A flag without its value exits 2.
std::optional<int> parseAppOptions(const std::vector<std::string>& args, AppOptions* o) {
  StudioRunOptions& run = o->run;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto next = [&](std::string* out) {
      if (i + 1 >= args.size()) {
        std::fprintf(stderr, "mojo-studio: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      *out = args[++i];
    };
    std::string v;
    if (a == "--help" || a == "-h") {
      std::printf("%s%s", kUsage, mojo::app::settingsFlagsHelp().c_str());
      return 0;
    } else if (a == "--headless") {
      run.headless = true;
    } else if (a == "--screenshot") {
      next(&run.screenshot);
    } else if (a == "--export") {
      next(&run.export_path);
    } else if (a == "--face-z") {
      run.export_face_z = true;
    } else if (a == "--keep-samples") {
      next(&v);
      std::size_t start = 0;
      while (start <= v.size()) {
        const std::size_t comma = std::min(v.find(',', start), v.size());
        long k = 0;
        if (!mojo::engine::parseLong(v.substr(start, comma - start), &k) || k < 1 || k > 50 ||
            run.keep_samples.size() >= 1000) {
          std::fprintf(stderr,
                       "mojo-studio: --keep-samples: expected samples 1 to 50 separated by "
                       "commas (at most 1000), got \"%s\"\n",
                       v.substr(0, 80).c_str());
          return 2;
        }
        run.keep_samples.push_back(static_cast<int>(k));
        start = comma + 1;
      }
    } else if (a == "--save-take") {
      next(&run.save_take);
    } else if (a == "--ui") {
      run.screenshot_ui = true;
    } else if (a == "--frames") {
      next(&v);
      run.headless_frames = std::atoi(v.c_str());
    } else if (a == "--timeout") {
      next(&v);
      run.headless_timeout = std::atof(v.c_str());
    } else if (a == "--frame-delay") {
      next(&v);
      run.frame_delay_ms = std::atoi(v.c_str());
      if (run.frame_delay_ms < 0 || run.frame_delay_ms > 5000) {
        std::fprintf(stderr, "mojo-studio: --frame-delay: expected 0 to 5000 ms\n");
        return 2;
      }
    } else if (a == "--quit-after") {
      next(&v);
      run.quit_after = std::atof(v.c_str());
    } else if (a == "--log") {
      next(&run.log_path);
    } else if (a == "--settings") {
      next(&run.settings_path);
    } else if (a == "--no-save") {
      run.save_settings = false;
      run.settings_failed = true;  // a headless run then exits 1 (it did not run as asked)
    } else if (a == "--defaults") {
      o->defaults = true;
    } else {
      o->rest.push_back(a);
      for (const auto& f : mojo::app::settingsFields().fields())
        if (a == "--" + f.flag && !f.value_name.empty() && i + 1 < args.size())
          o->rest.push_back(args[++i]);
    }
  }
  return std::nullopt;
}

// The settings file's settings, or the defaults: headless runs are reproducible, they start
// from the defaults unless --settings is given. A file that cannot be read is left as it is and
// this session's settings are not saved.
StudioSettings startingSettings(const std::vector<std::string>& args, AppOptions* o) {
  StudioSettings s;
  StudioRunOptions& run = o->run;
  const bool explicit_settings = std::find(args.begin(), args.end(), "--settings") != args.end();
  if (!o->defaults && !run.settings_path.empty() && std::filesystem::exists(run.settings_path) &&
      (!run.headless || explicit_settings)) {
    auto loaded = mojo::app::loadSettingsFile(run.settings_path);
    if (loaded.ok()) {
      s = *loaded;
    } else {
      // The file is the user's: never overwrite what could not be read.
      std::fprintf(stderr,
                   "mojo-studio: %s (using the defaults; the file is left as it is and this "
                   "session's settings are not saved)\n",
                   loaded.error().message().c_str());
      run.save_settings = false;
      run.settings_failed = true;  // a headless run then exits 1 (it did not run as asked)
    }
  }
  return s;
}

// The settings flags and the CLIP (the demo clip without one) over *s; 2 on a bad one.
std::optional<int> applyFlagsAndClip(const std::vector<std::string>& rest, StudioSettings* s) {
  std::vector<std::string> positional;
  if (auto st = mojo::app::applySettingsFlags(rest, s, &positional); !st.ok()) {
    std::fprintf(stderr, "mojo-studio: %s\n", st.error().message().c_str());
    return 2;
  }
  if (positional.size() > 1) {
    std::fprintf(stderr, "mojo-studio: expected at most one CLIP (see --help)\n");
    return 2;
  }
  if (!positional.empty()) s->clip = positional[0];
  if (s->clip.empty()) s->clip = mojo::app::assetsDir() + "/demo/demo_walk.bvh";
  if (auto st = s->validate(); !st.ok()) {
    std::fprintf(stderr, "mojo-studio: %s\n", st.error().message().c_str());
    return 2;
  }
  return std::nullopt;
}

// Without a display the same state renders headless; headless defaults (the screenshot's name,
// the timeout in seconds) and never saves the settings.
void settleHeadless(StudioRunOptions* run) {
  if (!run->headless && !std::getenv("DISPLAY") && !std::getenv("WAYLAND_DISPLAY")) {
    std::printf(
        "mojo-studio: no display (DISPLAY is not set): rendering the same state headless\n");
    run->headless = true;
  }
  if (run->headless && run->screenshot.empty() && run->export_path.empty() &&
      run->save_take.empty())
    run->screenshot = "mojo-studio-headless.png";
  if (run->headless && run->headless_timeout <= 0) run->headless_timeout = 120;
  if (run->headless) run->save_settings = false;
}

int studioMain(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  AppOptions o;
  const char* home = std::getenv("HOME");
  o.run.settings_path = home ? std::string(home) + "/.config/mojo-studio/settings.json" : "";
  if (auto code = parseAppOptions(args, &o)) return *code;
  StudioSettings s = startingSettings(args, &o);
  s.playing = false;
  if (auto code = applyFlagsAndClip(o.rest, &s)) return *code;
  settleHeadless(&o.run);
  mojo::app::StudioApp app(s, o.run);
  return app.run();
}

}  // namespace

int main(int argc, char** argv) {
  mojo::engine::installTempFileCleanup();  // no temporary file left behind on Ctrl-C / SIGTERM
  // No input may abort the app: anything not caught below becomes a message and exit 1.
  try {
    return studioMain(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mojo-studio: error: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "mojo-studio: error: an unexpected failure\n");
  }
  return 1;
}
