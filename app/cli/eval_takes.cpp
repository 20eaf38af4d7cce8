// `mojo eval` of a config with a "takes" object: long-horizon quality (model/take_evaluation.h;
// docs/evaluation.md, "Takes"): report.md with one table per motion category (all clips first)
// and a row per segment of the takes, results.json with every clip's numbers.
#include "app/cli/eval_takes.h"

#include <cstdio>
#include <filesystem>
#include <map>

#include "engine/io/file_io.h"
#include "model/sampling_option_tables.h"

namespace mojo::app {
namespace {

using Json = nlohmann::json;
using engine::Error;

// A field of `object` that must be of `type` when present ("number", "string", ...).
engine::Status checkField(const Json& object, const std::string& where, const char* key,
                          bool (Json::*is)() const, const char* want) {
  if (object.contains(key) && !(object[key].*is)())
    return Error(where + ": \"" + key + "\" must be " + want);
  return engine::Status::Ok();
}

// The config's "takes" object and its model and sampling fields.
engine::Status readTakeConfig(const std::string& file, const Json& cfg, TakeEvalConfig* c) {
  const Json& t = cfg["takes"];
  const std::string where = file + ": takes";
  if (!t.is_object()) return Error(where + " must be an object");
  static const char* kKnown[] = {"clips",   "split", "max_clips",       "from_seconds",
                                 "seconds", "pick",  "segment_seconds", "comment"};
  for (auto it = t.begin(); it != t.end(); ++it)
    if (std::find_if(std::begin(kKnown), std::end(kKnown),
                     [&](const char* k) { return it.key() == k; }) == std::end(kKnown))
      return Error(where + ": unknown field \"" + it.key().substr(0, 60) + "\"");
  if (!t.contains("clips") || !t["clips"].is_array() || t["clips"].empty() ||
      t["clips"].size() > 1000)
    return Error(where + ": \"clips\" must be a list of 1 to 1000 clips, folders or globs");
  const auto base = std::filesystem::path(file).parent_path();
  for (const auto& p : t["clips"]) {
    if (!p.is_string() || p.get<std::string>().empty() || p.get<std::string>().size() > 4096)
      return Error(where + ": every entry of \"clips\" must be a path (at most 4096 characters)");
    const std::filesystem::path path = p.get<std::string>();
    c->takes.inputs.push_back(path.is_absolute() ? path.string() : (base / path).string());
  }
  MOJO_RETURN_IF_ERROR(checkField(t, where, "split", &Json::is_string, "a string"));
  MOJO_RETURN_IF_ERROR(checkField(t, where, "pick", &Json::is_string, "a string"));
  for (const char* k : {"from_seconds", "seconds", "segment_seconds"})
    MOJO_RETURN_IF_ERROR(checkField(t, where, k, &Json::is_number, "a number"));
  MOJO_RETURN_IF_ERROR(
      checkField(t, where, "max_clips", &Json::is_number_unsigned, "a whole number"));
  if (t.contains("max_clips") && t["max_clips"].get<unsigned long>() > 10000)
    return Error(where + ": \"max_clips\" must be 1 to 10000");
  c->takes.split = t.value("split", c->takes.split);
  c->takes.max_clips = t.value("max_clips", c->takes.max_clips);
  c->takes.from_seconds = t.value("from_seconds", c->takes.from_seconds);
  c->takes.seconds = t.value("seconds", c->takes.seconds);
  c->takes.metrics.segment_seconds = t.value("segment_seconds", 5.0);
  c->takes.pick.pick = t.value("pick", std::string("auto"));
  MOJO_RETURN_IF_ERROR(c->takes.validate());
  MOJO_RETURN_IF_ERROR(c->takes.pick.validate(45));
  MOJO_RETURN_IF_ERROR(checkField(cfg, file, "model", &Json::is_string, "a string"));
  if (cfg.contains("model") && !cfg["model"].get<std::string>().empty()) {
    const std::filesystem::path m = cfg["model"].get<std::string>();
    c->model = m.is_absolute() ? m.string() : (base / m).string();
  }
  for (const char* k : {"samples", "seed"})
    MOJO_RETURN_IF_ERROR(checkField(cfg, file, k, &Json::is_number_unsigned, "a whole number"));
  if (cfg.contains("samples") && cfg["samples"].get<unsigned long>() > 50)
    return Error(file + ": \"samples\" must be 1 to 50");
  if (cfg.contains("seed") && cfg["seed"].get<unsigned long>() > 4294967295UL)
    return Error(file + ": \"seed\" must be 0 to 4294967295");
  c->samples = static_cast<int>(cfg.value("samples", 10UL));
  c->seed = cfg.value("seed", 0UL);
  if (c->samples < 1) return Error(file + ": \"samples\" must be 1 to 50");
  return engine::Status::Ok();
}

// Per segment index, the means over clips of the take's and the recording's numbers.
struct SegmentMeans {
  int clips = 0, recorded = 0;  // clips with this segment; of them, with a recording this long
  double head = 0, upright = 0, skating = 0, ground = 0, travel = 0, still = 0;
  double rec_head = 0, rec_skating = 0, rec_travel = 0, rec_still = 0;
};

std::vector<SegmentMeans> segmentMeans(const std::vector<const model::TakeEvalClip*>& clips) {
  std::vector<SegmentMeans> m;
  for (const auto* c : clips) {
    for (std::size_t s = 0; s < c->take.segments.size(); ++s) {
      if (m.size() <= s) m.resize(s + 1);
      const auto& g = c->take.segments[s];
      const double ref = std::max(1e-6, c->take.source_head_height);
      m[s].clips++;
      m[s].head += g.head_height / ref, m[s].upright += g.upright, m[s].skating += g.skating;
      m[s].ground += g.ground_penetration, m[s].travel += g.travel, m[s].still += g.still;
      if (s < c->recording.segments.size() &&
          c->recording.segments[s].frames == g.frames) {  // a whole segment recorded
        const auto& r = c->recording.segments[s];
        m[s].recorded++;
        m[s].rec_head += r.head_height / ref, m[s].rec_skating += r.skating;
        m[s].rec_travel += r.travel, m[s].rec_still += r.still;
      }
    }
  }
  for (auto& s : m) {
    const double n = std::max(1, s.clips), r = std::max(1, s.recorded);
    s.head /= n, s.upright /= n, s.skating /= n, s.ground /= n, s.travel /= n, s.still /= n;
    s.rec_head /= r, s.rec_skating /= r, s.rec_travel /= r, s.rec_still /= r;
  }
  return m;
}

std::string table(const std::string& title, const std::vector<const model::TakeEvalClip*>& clips,
                  double segment_seconds) {
  std::string md = "### " + title + " (" + std::to_string(clips.size()) + " takes)\n\n";
  md +=
      "| seconds | takes | head height / clip's | upright % | skating % | ground mm | travel m | "
      "still % | recording: takes, head, skating %, travel m, still % |\n"
      "|---|---|---|---|---|---|---|---|---|\n";
  const auto means = segmentMeans(clips);
  char row[512];
  for (std::size_t s = 0; s < means.size(); ++s) {
    const auto& m = means[s];
    std::string rec = "-";
    if (m.recorded > 0) {
      char r[160];
      std::snprintf(r, sizeof r, "%d, %.3f, %.1f, %.2f, %.1f", m.recorded, m.rec_head,
                    100 * m.rec_skating, m.rec_travel, 100 * m.rec_still);
      rec = r;
    }
    std::snprintf(row, sizeof row,
                  "| %g-%g | %d | %.3f | %.1f | %.1f | %.1f | %.2f | %.1f | %s |\n",
                  s * segment_seconds, (s + 1) * segment_seconds, m.clips, m.head, 100 * m.upright,
                  100 * m.skating, 1e3 * m.ground, m.travel, 100 * m.still, rec.c_str());
    md += row;
  }
  double worst = 0, ratio = 0;
  int n = 0;
  for (const auto* c : clips) {
    for (double v : c->take.seam_steps) worst = std::max(worst, v);
    for (double v : c->take.seam_steps) ratio += v / std::max(1e-6, c->take.inside_step_p99), ++n;
  }
  std::snprintf(row, sizeof row,
                "\nSeams: largest marker step %.3f m; mean seam step / the take's inside p99 "
                "%.2f (%d seams).\n\n",
                worst, n ? ratio / n : 0.0, n);
  return md + row;
}

Json statsJson(const engine::TakeStats& s) {
  Json segments = Json::array();
  for (const auto& g : s.segments)
    segments.push_back({{"first", g.first},
                        {"frames", g.frames},
                        {"head_height", g.head_height},
                        {"upright", g.upright},
                        {"skating", g.skating},
                        {"ground_penetration", g.ground_penetration},
                        {"travel", g.travel},
                        {"still", g.still}});
  return {{"source_head_height", s.source_head_height},
          {"segments", segments},
          {"seam_steps", s.seam_steps},
          {"seam_accels", s.seam_accels},
          {"inside_step_p99", s.inside_step_p99},
          {"inside_accel_p99", s.inside_accel_p99}};
}

}  // namespace

bool isTakeEvalConfig(const nlohmann::json& config) {
  return config.is_object() && config.contains("takes");
}

engine::Expected<TakeEvalConfig> parseTakeEvalConfig(const std::string& file,
                                                     const nlohmann::json& config) {
  TakeEvalConfig c;
  static const char* kKnown[] = {"takes", "model", "samples", "seed", "comment"};
  for (auto it = config.begin(); it != config.end(); ++it)
    if (std::find_if(std::begin(kKnown), std::end(kKnown),
                     [&](const char* k) { return it.key() == k; }) == std::end(kKnown))
      return Error(file + ": unknown field \"" + it.key().substr(0, 60) +
                   "\" (a takes config has takes, model, samples, seed, comment)");
  MOJO_RETURN_IF_ERROR(readTakeConfig(file, config, &c));
  return c;
}

engine::Expected<std::string> runTakeEvaluation(const TakeEvalConfig& c, const std::string& out) {
  model::PredictionKit kit;
  MOJO_RETURN_IF_ERROR(model::PredictionKit::load({c.model, "", ""}, &kit));
  model::PredictOptions predict = kit.predictOptions();
  predict.samples = c.samples;
  predict.seed = c.seed;
  MOJO_RETURN_IF_ERROR(predict.validate(kit.info()));
  auto result = model::evaluateTakes(kit, predict, c.takes, [](int done, int total) {
    std::fprintf(stderr, "  takes: %d of %d clips\n", done, total);
  });
  if (!result.ok()) return result.error();
  std::map<std::string, std::vector<const model::TakeEvalClip*>> by_category;
  std::vector<const model::TakeEvalClip*> all;
  Json clips = Json::array();
  double seconds = 0;
  for (const auto& clip : result->clips) {
    all.push_back(&clip);
    by_category[clip.category].push_back(&clip);
    seconds += clip.seconds;
    clips.push_back({{"path", clip.path},
                     {"category", clip.category},
                     {"from", clip.from},
                     {"seconds", clip.seconds},
                     {"take", statsJson(clip.take)},
                     {"recording", statsJson(clip.recording)}});
  }
  const double seg = c.takes.metrics.segment_seconds;
  char head[512];
  std::snprintf(head, sizeof head,
                "# Takes: %g s continued from %zu clips of the %s split\n\nModel %s, K = %d per "
                "step, seed %lu, rule %s, each take from %g s into its clip; %.1f s of wall time "
                "per take on average. Heights are the head joint over the lower ankle, divided by "
                "the clip's median over its frames before the take; \"recording\" is the clip's "
                "own continuation where it lasts the whole segment (docs/evaluation.md, "
                "\"Takes\").\n\n",
                c.takes.seconds, result->clips.size(), c.takes.split.c_str(),
                kit.model_path.c_str(), c.samples, c.seed, model::pickRuleName(c.takes.pick.rule()),
                c.takes.from_seconds, all.empty() ? 0.0 : seconds / all.size());
  std::string md = head + table("All clips", all, seg);
  for (const auto& [category, list] : by_category) md += table(category, list, seg);
  if (!result->skipped.empty()) {
    md += "Skipped:\n\n";
    for (const auto& [path, why] : result->skipped) md += "- " + path + ": " + why + "\n";
  }
  Json skipped = Json::array();
  for (const auto& [path, why] : result->skipped) skipped.push_back({{"path", path}, {"why", why}});
  Json results = {{"kind", "takes"},
                  {"model", kit.model_path},
                  {"samples", c.samples},
                  {"seed", c.seed},
                  {"seconds", c.takes.seconds},
                  {"from_seconds", c.takes.from_seconds},
                  {"rule", model::pickRuleName(c.takes.pick.rule())},
                  {"clips", clips},
                  {"skipped", skipped}};
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  MOJO_RETURN_IF_ERROR(engine::writeFileAtomic(out + "/report.md", md));
  MOJO_RETURN_IF_ERROR(engine::writeFileAtomic(
      out + "/results.json",
      results.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n"));
  return md;
}

}  // namespace mojo::app
