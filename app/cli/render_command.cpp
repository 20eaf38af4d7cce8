// `mojo render`: a Studio state drawn headless (OSMesa): a PNG, a filmstrip of N poses per
// sample, an image sequence or a video (ffmpeg). Every Studio setting is a flag (or comes from a
// --settings file), so a picture is reproducible.
#include <cstdio>
#include <cstdlib>

#include "app/cli/command_line.h"
#include "app/cli/commands.h"
#include "app/studio/render_job.h"

namespace mojo::app {
namespace {

const CommandFailure fail{"render"};

const char* kUsage =
    "usage: mojo render CLIP [--settings FILE] [settings flags] --out FILE\n"
    "       [--filmstrip [--poses N] [--tile WxH] | --sequence | --video [--fps F]]\n\n"
    "Draws a MOJO Studio state without a display: loads the model and the clip, predicts K\n"
    "futures (recursive projection as set) and renders them like the Studio does. Writes a PNG\n"
    "(default), a filmstrip (rows = samples, columns = N poses over the prediction), a folder of\n"
    "PNG frames (--sequence: --out is the folder) or a video (--video, .mp4, needs ffmpeg).\n\n"
    "render options:\n"
    "  --out FILE                      the image, folder or video (atomically written)\n"
    "  --settings FILE                 a Studio settings JSON; later flags override it\n"
    "  --filmstrip                     a filmstrip image\n"
    "  --poses N                       filmstrip columns [6]\n"
    "  --tile WxH                      filmstrip tile size in pixels [240x320]\n"
    "  --sequence                      PNG frames frame_0000.png ... into the --out folder\n"
    "  --force                         replace an existing --out (or frames in the folder)\n"
    "  --video                         an .mp4 (ffmpeg)\n"
    "  --fps F                         frames per second of sequences and videos [30]\n"
    "  --turntable S                   with --sequence/--video: orbit the camera once in S "
    "seconds\n"
    "                                  around the shown frame (--frame)\n\n"
    "settings flags (the Studio's):\n";

}  // namespace

int runRenderCommand(const std::vector<std::string>& args) {
  RenderJob job;
  job.settings.frame = 40;
  std::vector<std::string> rest;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](std::string* out) {
      if (i + 1 >= args.size()) return false;
      *out = args[++i];
      return true;
    };
    std::string v;
    if (a == "--help" || a == "-h") {
      std::printf("%s%s", kUsage, settingsFlagsHelp().c_str());
      return 0;
    } else if (a == "--out") {
      if (!value(&job.out)) return fail("--out needs a file", 2);
    } else if (a == "--settings") {
      if (!value(&v)) return fail("--settings needs a file", 2);
      auto loaded = loadSettingsFile(v);
      if (!loaded.ok()) return fail(loaded.error().message(), 2);
      job.settings = *loaded;
    } else if (a == "--force") {
      job.force = true;
    } else if (a == "--filmstrip") {
      job.output = RenderOutput::kFilmstrip;
    } else if (a == "--sequence") {
      job.output = RenderOutput::kSequence;
    } else if (a == "--video") {
      job.output = RenderOutput::kVideo;
    } else if (a == "--poses") {
      if (!value(&v) || std::atoi(v.c_str()) < 1) return fail("--poses: expected a number >= 1", 2);
      job.filmstrip_poses = std::atoi(v.c_str());
    } else if (a == "--tile") {
      int w = 0, h = 0;
      if (!value(&v) || std::sscanf(v.c_str(), "%dx%d", &w, &h) != 2)
        return fail("--tile: expected WxH in pixels, e.g. 240x320", 2);
      job.tile_width = w, job.tile_height = h;
    } else if (a == "--turntable") {
      if (!value(&v)) return fail("--turntable needs seconds", 2);
      job.turntable_seconds = std::atof(v.c_str());
    } else if (a == "--fps") {
      if (!value(&v)) return fail("--fps needs a number", 2);
      job.sequence_fps = std::atof(v.c_str());
    } else {
      rest.push_back(a);
      // A settings flag's value travels with it.
      if (a.rfind("--", 0) == 0 && a.find('=') == std::string::npos && i + 1 < args.size()) {
        for (const auto& f : settingsFields().fields()) {
          if (a == "--" + f.flag && !f.value_name.empty()) {
            rest.push_back(args[++i]);
            break;
          }
        }
      }
    }
  }
  std::vector<std::string> positional;
  if (auto st = applySettingsFlags(rest, &job.settings, &positional); !st.ok())
    return fail(st.error().message(), 2);
  if (positional.size() > 1) return fail("expected one CLIP (see --help)", 2);
  if (positional.size() == 1) job.settings.clip = positional[0];
  if (job.settings.clip.empty()) return fail("expected a CLIP (see --help)", 2);
  if (auto st = job.validate(); !st.ok()) return fail(st.error().message(), 2);
  auto report = runRenderJob(job, [](const std::string& m) { std::printf("%s\n", m.c_str()); });
  if (!report.ok()) return fail(report.error().message(), 1);
  std::printf("rendered with %s in %.2f s (load %.2f s, predict %.2f s)\n",
              report->gl_version.c_str(), report->seconds_render, report->seconds_load,
              report->seconds_predict);
  for (const auto& f : report->files) std::printf("wrote %s\n", f.c_str());
  return 0;
}

}  // namespace mojo::app
