// `mojo info FILE...`: a summary of each motion file, or a readable error for a bad one.
//
// The steps: the reading options (readInfoOptions) and the body model of --model, then per
// file its summary (fileSummary: amassSummary with amassStature, datasetSummary for a MOJO
// dataset, or clipSummary) printed as JSON or text (printText, printDatasetText).
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "app/cli/command_line.h"
#include "app/cli/commands.h"
#include "engine/body/body_model_file.h"
#include "engine/io/file_io.h"
#include "engine/io/npz.h"
#include "engine/metrics/dataset_categories.h"
#include "engine/motion/amass_reader.h"
#include "engine/motion/clip_loader.h"
#include "engine/motion/forward_kinematics.h"
#include "engine/motion/motion_dataset.h"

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

// A MOJO dataset (mojo prepare's output): what it was made from, its windows per split, its
// clips by motion category and what was left out by reason.
json datasetSummary(const engine::MotionDataset& d, const std::string& path) {
  json j;
  j["file"] = path;
  j["format"] = "MOJO dataset (mojo prepare; motion windows, not a clip)";
  j["body_model"] = d.body_model;
  j["body_model_hash"] = d.body_model_hash;
  j["fps"] = d.fps;
  j["past_frames"] = d.past_frames, j["future_frames"] = d.future_frames, j["stride"] = d.stride;
  j["layouts"] = json::array();
  for (const auto& l : d.layouts)
    j["layouts"].push_back({{"name", l.name}, {"markers", l.markers.size()}});
  j["clips"] = d.clips.size();
  j["skipped"] = d.skipped.size();
  j["windows"] = d.numWindows();
  j["splits"] = json::array();
  for (std::size_t s = 0; s < d.splits.size(); ++s) {
    int windows = 0, mirrored = 0, clips = 0;
    for (int w = 0; w < d.numWindows(); ++w) {
      if (d.window_split[w] == static_cast<int>(s)) ++windows, mirrored += d.window_mirrored[w];
    }
    for (const auto& c : d.clips) clips += c.split == d.splits[s];
    j["splits"].push_back(
        {{"name", d.splits[s]}, {"clips", clips}, {"windows", windows}, {"mirrored", mirrored}});
  }
  // Per split, the clips, unmirrored windows and minutes of each motion category.
  const auto categories = engine::datasetCategories(d);
  for (std::size_t s = 0; s < categories.size(); ++s) {
    json per = json::array();
    for (const auto& c : categories[s])
      per.push_back({{"category", c.category},
                     {"clips", c.clips},
                     {"windows", c.windows},
                     {"minutes", c.minutes}});
    j["splits"][s]["categories"] = per;
  }
  j["skipped_by_reason"] = json::array();
  for (const auto& [kind, n] : engine::skippedByReason(d))
    j["skipped_by_reason"].push_back({{"reason", kind}, {"count", n}});
  long copy_frames = 0;  // frames of the body-shape copies (mojo prepare --shape-copies)
  for (const auto& q : d.sequences) copy_frames += q.shape > 0 ? q.frames : 0;
  j["sequence_minutes"] = (d.sequenceFrames() - copy_frames) / d.fps / 60.0;
  j["shape_copy_minutes"] = copy_frames / d.fps / 60.0;
  j["created_by"] = d.created_by;
  return j;
}

void printDatasetText(const json& j) {
  std::printf("%s\n", j["file"].get<std::string>().c_str());
  auto row = [](const char* k, const std::string& v) { std::printf("  %-10s %s\n", k, v.c_str()); };
  char buf[256];
  row("format", j["format"]);
  row("body", j["body_model"].get<std::string>() + " (hash " +
                  j["body_model_hash"].get<std::string>() + ")");
  std::snprintf(buf, sizeof(buf), "%d past + %d future frames at %g fps, stride %d",
                j["past_frames"].get<int>(), j["future_frames"].get<int>(), j["fps"].get<double>(),
                j["stride"].get<int>());
  row("windows", buf);
  std::string layouts;
  for (const auto& l : j["layouts"])
    layouts += (layouts.empty() ? "" : ", ") + l["name"].get<std::string>() + " (" +
               std::to_string(l["markers"].get<int>()) + " markers)";
  row("layouts", layouts);
  for (const auto& s : j["splits"]) {
    if (s["clips"].get<int>() == 0) continue;
    std::snprintf(buf, sizeof(buf), "%d clips, %d windows (%d mirrored)", s["clips"].get<int>(),
                  s["windows"].get<int>(), s["mirrored"].get<int>());
    row(s["name"].get<std::string>().c_str(), buf);
  }
  std::snprintf(buf, sizeof(buf), "%.1f minutes of whole clips (mirrored copies included)",
                j["sequence_minutes"].get<double>());
  row("sequences", buf);
  if (j["shape_copy_minutes"].get<double>() > 0) {
    std::snprintf(buf, sizeof(buf), "%.1f minutes more: training clips on other performers' bodies",
                  j["shape_copy_minutes"].get<double>());
    row("shapes", buf);
  }
  bool any_clip = false;
  for (const auto& s : j["splits"]) any_clip = any_clip || s["clips"].get<int>() > 0;
  if (any_clip)
    std::printf(
        "  by motion  (clips / unmirrored windows / minutes; categories from the file or "
        "folder names)\n");
  for (const auto& s : j["splits"]) {
    std::string line;
    for (const auto& c : s["categories"]) {
      if (c["clips"].get<int>() == 0) continue;
      std::snprintf(buf, sizeof(buf), "%s%s %d / %d / %.1f", line.empty() ? "" : ", ",
                    c["category"].get<std::string>().c_str(), c["clips"].get<int>(),
                    c["windows"].get<int>(), c["minutes"].get<double>());
      line += buf;
    }
    if (!line.empty())
      std::printf("    %-10s %s\n", s["name"].get<std::string>().c_str(), line.c_str());
  }
  std::snprintf(buf, sizeof(buf), "%zu entries (listed in the file's metadata)",
                j["skipped"].get<std::size_t>());
  std::string skipped = buf;
  for (std::size_t k = 0; k < j["skipped_by_reason"].size(); ++k) {
    const auto& r = j["skipped_by_reason"][k];
    skipped += (k == 0 ? ": " : ", ") + r["reason"].get<std::string>() + " " +
               std::to_string(r["count"].get<int>());
  }
  row("skipped", skipped);
  if (!j["created_by"].get<std::string>().empty()) row("created by", j["created_by"]);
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

CommandLine infoCommandLine() {
  return CommandLine(
      "mojo info [options] FILE...",
      "Prints each motion file's format, joints, frames, true frame rate, duration,\n"
      "units, skeleton height in metres and detected glitches (BVH, ASF/AMC, AMASS npz;\n"
      "any of them gzip-compressed); for a MOJO dataset (mojo prepare's .npz) its body,\n"
      "layouts, frame rate, windows per split, per split the clips, windows and minutes\n"
      "of each motion category, and what mojo prepare left out, by reason. Exits 1 if\n"
      "any file cannot be read.",
      {{"units", "UNIT",
        "length unit of BVH/ASF files: auto, m, cm, mm, inch, cmu or metres per unit", "auto"},
       {"fps", "FPS", "true frame rate, overriding the file and the tables", ""},
       {"asf", "FILE", "ASF skeleton for .amc files (default: found beside them)", ""},
       {"cmu-index", "FILE", "CMU trial index (cmu_trials_index.csv) for true frame rates", ""},
       {"no-fps-lookup", "", "do not consult MANIFEST.csv / the CMU index for frame rates", ""},
       {"model", "MODEL.npz",
        "body model for AMASS files (SMPL-H/SMPL-X npz): their stature for the betas", ""},
       {"json", "", "print one JSON object per line instead of text", ""}});
}

// How the clips are read: --units, --fps, --asf, --cmu-index, --no-fps-lookup.
engine::Expected<engine::ClipLoadOptions> readInfoOptions(const CommandLine& cl) {
  engine::ClipLoadOptions options;
  options.read.units = cl.get("units");
  if (cl.has("fps")) {
    auto fps = cl.getDouble("fps");
    if (!fps.ok()) return fps.error();
    options.read.fps = *fps;
  }
  options.read.asf = cl.get("asf");
  options.read.cmu_index = cl.get("cmu-index");
  options.read.look_up_true_fps = !cl.has("no-fps-lookup");
  if (auto st = options.validate(); !st.ok()) return st.error();
  return options;
}

// The stature of `model` shaped by the motion's betas (feet to the top of the head, model
// frame +Y, metres) into the summary, with the model file as its source.
void amassStature(const engine::BodyModel& model, const engine::AmassMotion& motion,
                  const std::string& model_path, json* summary) {
  engine::BodyPose rest = model.restPose();
  for (std::size_t b = 0; b < rest.betas.size() && b < motion.betas.size(); ++b)
    rest.betas[b] = motion.betas[b];
  auto body = model.evaluate(rest);
  if (!body.ok()) return;
  double lo = 1e9, hi = -1e9;
  for (const auto& v : body->vertices) lo = std::min(lo, v.y()), hi = std::max(hi, v.y());
  (*summary)["height_m"] = hi - lo;
  (*summary)["height_source"] = model_path;
}

// The summary of one file (an AMASS .npz or a skeleton clip), or the error reading it.
engine::Expected<json> fileSummary(const CommandLine& cl, const std::string& path,
                                   const engine::ClipLoadOptions& options,
                                   const std::optional<engine::BodyModel>& model) {
  if (engine::formatExtension(path) == "npz") {
    // A MOJO dataset holds window arrays; anything else is read as an AMASS motion.
    auto npz = engine::NpzFile::read(path);
    if (!npz.ok()) return npz.error();
    if (npz->has("window_clip") && npz->has("meta")) {
      auto dataset = engine::motionDatasetFromNpz(*npz, path);
      if (!dataset.ok()) return dataset.error();
      return datasetSummary(*dataset, path);
    }
    auto motion = engine::parseAmass(*npz);
    if (!motion.ok()) return motion.error();
    json summary = amassSummary(*motion);
    if (model) amassStature(*model, *motion, cl.get("model"), &summary);
    return summary;
  }
  auto loaded = engine::loadClip(path, options);
  if (!loaded.ok()) return loaded.error();
  return clipSummary(*loaded);
}

}  // namespace

int runInfoCommand(const std::vector<std::string>& args) {
  CommandLine cl = infoCommandLine();
  if (auto st = cl.parse(args); !st.ok()) return fail(st.error().message(), 2);
  if (cl.helpRequested()) return std::printf("%s", cl.helpText().c_str()), 0;
  if (cl.positional().empty()) return fail("no input files (see mojo info --help)", 2);
  auto options = readInfoOptions(cl);
  if (!options.ok()) return fail(options.error().message(), 2);
  std::optional<engine::BodyModel> model;
  if (cl.has("model")) {
    auto loaded = engine::loadBodyModel(cl.get("model"));
    if (!loaded.ok()) return fail(loaded.error().message(), 2);
    model = std::move(loaded).value();
  }
  int failures = 0;  // files that could not be read: each reported, then exit 1
  for (const std::string& path : cl.positional()) {
    auto summary = fileSummary(cl, path, *options, model);
    if (!summary.ok()) {
      fail(summary.error().message());
      ++failures;
      continue;
    }
    if (cl.has("json")) {
      std::printf("%s\n",
                  summary->dump(-1, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
    } else if (summary->contains("windows")) {
      printDatasetText(*summary);
    } else {
      printText(*summary);
    }
  }
  return failures ? 1 : 0;
}

}  // namespace mojo::app
