// `mojo info FILE...`: a summary of each motion file, or a readable error for a bad one.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "app/cli/command_line.h"
#include "app/cli/commands.h"
#include "engine/body/body_model_file.h"
#include "engine/io/file_io.h"
#include "engine/motion/amass_reader.h"
#include "engine/motion/clip_loader.h"
#include "engine/motion/forward_kinematics.h"

namespace mojo::app {
namespace {
const CommandFailure fail{"info"};

using nlohmann::json;

json clipSummary(const engine::LoadedClip& loaded) {
  const engine::Clip& c = loaded.clip;
  json j;
  j["file"] = c.source.path;
  j["format"] = c.source.format;
  j["joints"] = c.skeleton.numArticulated();
  j["end_sites"] = c.skeleton.numJoints() - c.skeleton.numArticulated();
  j["channels"] = c.skeleton.numChannels();
  j["frames"] = c.numFrames();
  j["fps"] = c.fps;
  j["header_fps"] = c.source.header_fps;
  j["fps_origin"] = c.source.fps_origin;
  j["duration_s"] = c.duration();
  j["units"] = c.source.units;
  j["metres_per_unit"] = c.source.unit_scale;
  j["up_axis"] = c.up == engine::UpAxis::kY ? "+Y" : "+Z";
  bool upright = true;
  j["height_m"] = engine::restHeight(c, &upright);
  j["rest_upright"] = upright;
  json g = json::array();
  for (const auto& gl : loaded.glitches) {
    g.push_back({{"kind", engine::glitchKindName(gl.kind)},
                 {"first_frame", gl.first_frame},
                 {"last_frame", gl.last_frame},
                 {"description", gl.description}});
  }
  j["glitches"] = g;
  j["notes"] = loaded.notes;
  json names = json::array();
  for (const auto& joint : c.skeleton.joints()) {
    if (!joint.end_site) names.push_back(joint.name);
  }
  j["joint_names"] = names;
  return j;
}

json amassSummary(const engine::AmassMotion& m) {
  json j;
  j["file"] = m.path;
  j["format"] = "amass npz (" + m.model_type + ")";
  j["frames"] = m.num_frames;
  j["fps"] = m.fps;
  j["duration_s"] = m.num_frames > 1 ? (m.num_frames - 1) / m.fps : 0.0;
  j["pose_dims"] = m.pose_dims;
  j["betas"] = m.betas.size();
  j["gender"] = m.gender;
  j["units"] = "m";
  j["up_axis"] = "+Z";
  j["notes"] = m.notes;
  return j;
}

void printText(const json& j) {
  std::printf("%s\n", j["file"].get<std::string>().c_str());
  auto row = [](const char* k, const std::string& v) { std::printf("  %-10s %s\n", k, v.c_str()); };
  char buf[256];
  row("format", j["format"]);
  if (j.contains("joints")) {
    std::snprintf(buf, sizeof(buf), "%d (+%d end sites), %d channels", j["joints"].get<int>(),
                  j["end_sites"].get<int>(), j["channels"].get<int>());
    row("joints", buf);
  } else {
    std::snprintf(buf, sizeof(buf),
                  "22 SMPL body joints (+ hands), %d pose values per frame, %zu betas, gender '%s'",
                  j["pose_dims"].get<int>(), j["betas"].get<std::size_t>(),
                  j["gender"].get<std::string>().c_str());
    row("body", buf);
  }
  row("frames", std::to_string(j["frames"].get<int>()));
  if (j.contains("header_fps") && j["header_fps"].get<double>() > 0) {
    std::snprintf(buf, sizeof(buf), "%.6g (header %.6g; from %s)", j["fps"].get<double>(),
                  j["header_fps"].get<double>(), j["fps_origin"].get<std::string>().c_str());
  } else if (j.contains("header_fps")) {
    std::snprintf(buf, sizeof(buf), "%.6g (the file stores no rate; from %s)",
                  j["fps"].get<double>(), j["fps_origin"].get<std::string>().c_str());
  } else {
    std::snprintf(buf, sizeof(buf), "%.6g", j["fps"].get<double>());
  }
  row("fps", buf);
  std::snprintf(buf, sizeof(buf), "%.3f s", j["duration_s"].get<double>());
  row("duration", buf);
  row("units", j["units"].get<std::string>() + ", up " + j["up_axis"].get<std::string>());
  if (j.contains("height_source")) {
    std::snprintf(buf, sizeof(buf), "%.3f m (body model %s, for these betas)",
                  j["height_m"].get<double>(), j["height_source"].get<std::string>().c_str());
    row("height", buf);
  } else if (j.contains("height_m")) {
    std::snprintf(buf, sizeof(buf), "%.3f m (rest skeleton, %s)", j["height_m"].get<double>(),
                  j.value("rest_upright", true) ? "feet to the top of the head"
                                                : "not upright: its longest extent");
    row("height", buf);
  } else {
    row("height", "needs the body model for these betas (--model MODEL.npz)");
  }
  if (j.contains("glitches")) {
    if (j["glitches"].empty()) row("glitches", "none detected");
    for (const auto& g : j["glitches"]) row("glitch", g["description"].get<std::string>());
  }
  for (const auto& n : j["notes"]) row("note", n.get<std::string>());
}

}  // namespace

int runInfoCommand(const std::vector<std::string>& args) {
  CommandLine cl(
      "mojo info [options] FILE...",
      "Prints each motion file's format, joints, frames, true frame rate, duration,\n"
      "units, skeleton height in metres and detected glitches (BVH, ASF/AMC, AMASS npz;\n"
      "any of them gzip-compressed). Exits 1 if any file cannot be read.",
      {{"units", "UNIT",
        "length unit of BVH/ASF files: auto, m, cm, mm, inch, cmu or metres per unit", "auto"},
       {"fps", "FPS", "true frame rate, overriding the file and the tables", ""},
       {"asf", "FILE", "ASF skeleton for .amc files (default: found beside them)", ""},
       {"cmu-index", "FILE", "CMU trial index (cmu_trials_index.csv) for true frame rates", ""},
       {"no-fps-lookup", "", "do not consult MANIFEST.csv / the CMU index for frame rates", ""},
       {"model", "MODEL.npz",
        "body model for AMASS files (SMPL-H/SMPL-X npz): their stature for the betas", ""},
       {"json", "", "print one JSON object per line instead of text", ""}});
  if (auto st = cl.parse(args); !st.ok()) {
    return fail(st.error().message(), 2);
  }
  if (cl.helpRequested()) {
    std::printf("%s", cl.helpText().c_str());
    return 0;
  }
  if (cl.positional().empty()) {
    return fail("no input files (see mojo info --help)", 2);
  }
  engine::ClipLoadOptions options;
  options.read.units = cl.get("units");
  if (cl.has("fps")) {
    auto fps = cl.getDouble("fps");
    if (!fps.ok()) {
      return fail(fps.error().message(), 2);
    }
    options.read.fps = *fps;
  }
  options.read.asf = cl.get("asf");
  options.read.cmu_index = cl.get("cmu-index");
  options.read.look_up_true_fps = !cl.has("no-fps-lookup");
  if (auto st = options.validate(); !st.ok()) {
    return fail(st.error().message(), 2);
  }
  bool as_json = cl.has("json");
  std::optional<engine::BodyModel> model;
  if (cl.has("model")) {
    auto loaded = engine::loadBodyModel(cl.get("model"));
    if (!loaded.ok()) {
      return fail(loaded.error().message(), 2);
    }
    model = std::move(loaded).value();
  }
  int failures = 0;
  for (const std::string& path : cl.positional()) {
    json summary;
    if (engine::formatExtension(path) == "npz") {
      auto motion = engine::readAmass(path);
      if (!motion.ok()) {
        fail(motion.error().message());
        ++failures;
        continue;
      }
      summary = amassSummary(*motion);
      if (model) {
        // Stature of the shaped template (feet to the top of the head, model frame +Y).
        engine::BodyPose rest = model->restPose();
        for (std::size_t b = 0; b < rest.betas.size() && b < motion->betas.size(); ++b)
          rest.betas[b] = motion->betas[b];
        auto body = model->evaluate(rest);
        if (body.ok()) {
          double lo = 1e9, hi = -1e9;
          for (const auto& v : body->vertices) lo = std::min(lo, v.y()), hi = std::max(hi, v.y());
          summary["height_m"] = hi - lo;
          summary["height_source"] = cl.get("model");
        }
      }
    } else {
      auto loaded = engine::loadClip(path, options);
      if (!loaded.ok()) {
        fail(loaded.error().message());
        ++failures;
        continue;
      }
      summary = clipSummary(*loaded);
    }
    if (as_json) {
      std::printf("%s\n",
                  summary.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
    } else {
      printText(summary);
    }
  }
  return failures ? 1 : 0;
}

}  // namespace mojo::app
