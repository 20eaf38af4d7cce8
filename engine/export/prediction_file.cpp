#include "engine/export/prediction_file.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "engine/io/npz.h"
#include "engine/util/json_reader.h"

namespace mojo::engine {
namespace {

std::string shapeText(const std::vector<std::int64_t>& s) {
  std::string t = "(";
  for (std::size_t i = 0; i < s.size(); ++i) t += (i ? ", " : "") + std::to_string(s[i]);
  return t + (s.size() == 1 ? ",)" : ")");
}

}  // namespace

GltfMotion PredictionBodies::motion() const {
  GltfMotion m;
  m.betas = betas;
  m.history = history;
  m.samples = futures;
  for (int k = 0; k < samples; ++k) m.sample_names.push_back("sample_" + std::to_string(k + 1));
  return m;
}

Expected<PredictionBodies> predictionBodiesFromNpz(const NpzFile& npz, const std::string& name,
                                                   int max_shapes) {
  for (const char* k : {"meta", "poses", "trans", "betas", "history_poses", "history_trans"})
    if (!npz.has(k))
      return Error(name + ": no \"" + k +
                   "\" (a prediction with fitted bodies from mojo predict --projection on is "
                   "needed)");
  PredictionBodies p;
  const NpyArray* meta = npz.find("meta");
  const auto meta_text = meta->toStrings();
  if (!meta->isString() || meta_text.size() != 1)
    return Error(name + ": member 'meta' must be one JSON string");
  p.meta_json = meta_text[0];
  const auto j = nlohmann::json::parse(p.meta_json, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return Error(name + ": member 'meta' is not JSON");
  if (j.contains("body_model_hash")) {
    if (!j["body_model_hash"].is_string())
      return Error(name + ": meta field \"body_model_hash\" is " +
                   jsonValueText(j["body_model_hash"]) + ", expected a string");
    p.body_model_hash = j["body_model_hash"].get<std::string>();
  }
  if (j.contains("fps")) {
    if (!j["fps"].is_number() || !(j["fps"].get<double>() > 0) || j["fps"].get<double>() > 1000)
      return Error(name + ": meta field \"fps\" is " + jsonValueText(j["fps"]) +
                   ", expected a number in (0, 1000]");
    p.fps = j["fps"].get<double>();
  }
  const NpyArray &poses = *npz.find("poses"), &trans = *npz.find("trans"),
                 &betas = *npz.find("betas"), &hposes = *npz.find("history_poses"),
                 &htrans = *npz.find("history_trans");
  const std::pair<const char*, const NpyArray*> arrays[] = {{"poses", &poses},
                                                            {"trans", &trans},
                                                            {"betas", &betas},
                                                            {"history_poses", &hposes},
                                                            {"history_trans", &htrans}};
  for (const auto& [key, a] : arrays)
    if (!a->isNumeric()) return Error(name + ": " + key + " is not a numeric array");
  auto wrong = [&](const char* key, const NpyArray& a, const std::string& want) {
    return Error(name + ": " + key + " has shape " + a.shapeString() + ", expected " + want);
  };
  if (poses.shape.size() != 3 || poses.shape[0] < 1 || poses.shape[1] < 1 || poses.shape[2] < 3 ||
      poses.shape[2] % 3 != 0 || poses.shape[2] > 3 * 1000 || poses.shape[0] > 10000 ||
      poses.shape[1] > 100000)
    return wrong("poses", poses, "(K, F, 3J) with K, F >= 1");
  const std::int64_t K = poses.shape[0], F = poses.shape[1], J3 = poses.shape[2];
  if (trans.shape != std::vector<std::int64_t>{K, F, 3})
    return wrong("trans", trans, shapeText({K, F, 3}) + " (as poses)");
  if (hposes.shape.size() != 2 || hposes.shape[1] != J3 || hposes.shape[0] > 100000)
    return wrong("history_poses", hposes, "(P, " + std::to_string(J3) + ")");
  const std::int64_t P = hposes.shape[0];
  if (htrans.shape != std::vector<std::int64_t>{P, 3})
    return wrong("history_trans", htrans, shapeText({P, 3}) + " (as history_poses)");
  if (betas.shape.size() != 1 || (max_shapes > 0 && betas.shape[0] > max_shapes))
    return wrong("betas", betas,
                 max_shapes > 0 ? "(S,) with S <= " + std::to_string(max_shapes) +
                                      " (the body model's shape components)"
                                : std::string("(S,)"));
  for (const auto& [key, a] : arrays) {
    const auto v = a->toDoubles();
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i]) || std::abs(v[i]) > 1e6)
        return Error(name + ": " + key + " element " + std::to_string(i) + " is " +
                     std::to_string(v[i]) + " (expected finite values under 1e6)");
  }
  p.samples = int(K), p.frames = int(F), p.history_frames = int(P), p.joints = int(J3 / 3);
  p.betas = betas.toDoubles();
  auto posesOf = [&](const std::vector<double>& aa, const std::vector<double>& t, std::size_t first,
                     std::size_t count) {
    std::vector<BodyPose> out;
    for (std::size_t f = first; f < first + count; ++f) {
      BodyPose b;
      b.betas = p.betas;
      b.axis_angles.assign(aa.begin() + f * J3, aa.begin() + (f + 1) * J3);
      b.translation = {t[3 * f], t[3 * f + 1], t[3 * f + 2]};
      out.push_back(b);
    }
    return out;
  };
  p.history = posesOf(hposes.toDoubles(), htrans.toDoubles(), 0, P);
  const auto pa = poses.toDoubles(), ta = trans.toDoubles();
  for (std::int64_t k = 0; k < K; ++k) p.futures.push_back(posesOf(pa, ta, k * F, F));
  return p;
}

Expected<PredictionBodies> readPredictionBodies(const std::string& path, int max_shapes) {
  MOJO_ASSIGN_OR_RETURN(NpzFile npz, NpzFile::read(path));
  return predictionBodiesFromNpz(npz, path, max_shapes);
}

}  // namespace mojo::engine
