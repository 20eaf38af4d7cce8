#include "engine/export/prediction_file.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "engine/export/body_motion.h"
#include "engine/io/npz.h"
#include "engine/util/json_reader.h"

namespace mojo::engine {
namespace {

std::string shapeText(const std::vector<std::int64_t>& s) {
  std::string t = "(";
  for (std::size_t i = 0; i < s.size(); ++i) t += (i ? ", " : "") + std::to_string(s[i]);
  return t + (s.size() == 1 ? ",)" : ")");
}

// The 'meta' member: one JSON object, its body_model_hash and fps (frames per second) checked.
Status readPredictionMeta(const NpzFile& npz, const std::string& name, PredictionBodies* p) {
  const NpyArray* meta = npz.find("meta");
  const auto meta_text = meta->toStrings();
  if (!meta->isString() || meta_text.size() != 1)
    return Error(name + ": member 'meta' must be one JSON string");
  p->meta_json = meta_text[0];
  const auto j = nlohmann::json::parse(p->meta_json, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return Error(name + ": member 'meta' is not JSON");
  if (j.contains("body_model_hash")) {
    if (!j["body_model_hash"].is_string())
      return Error(name + ": meta field \"body_model_hash\" is " +
                   jsonValueText(j["body_model_hash"]) + ", expected a string");
    p->body_model_hash = j["body_model_hash"].get<std::string>();
  }
  if (j.contains("fps")) {
    if (!j["fps"].is_number() || !(j["fps"].get<double>() > 0) || j["fps"].get<double>() > 1000)
      return Error(name + ": meta field \"fps\" is " + jsonValueText(j["fps"]) +
                   ", expected a number in (0, 1000]");
    p->fps = j["fps"].get<double>();
  }
  return Status::Ok();
}

// The pose arrays: poses [K, F, 3J], trans [K, F, 3], betas [S], history_poses [P, 3J],
// history_trans [P, 3].
struct PoseArrays {
  const NpyArray &poses, &trans, &betas, &hposes, &htrans;
  std::vector<std::pair<const char*, const NpyArray*>> all() const {
    return {{"poses", &poses},
            {"trans", &trans},
            {"betas", &betas},
            {"history_poses", &hposes},
            {"history_trans", &htrans}};
  }
};

// Numeric, of the shapes above (S <= max_shapes when positive), finite and under 1e6.
Status checkPoseArrays(const PoseArrays& a, const std::string& name, int max_shapes) {
  for (const auto& [key, x] : a.all())
    if (!x->isNumeric()) return Error(name + ": " + key + " is not a numeric array");
  auto wrong = [&](const char* key, const NpyArray& x, const std::string& want) {
    return Error(name + ": " + key + " has shape " + x.shapeString() + ", expected " + want);
  };
  const NpyArray &poses = a.poses, &trans = a.trans, &betas = a.betas, &hposes = a.hposes,
                 &htrans = a.htrans;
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
  for (const auto& [key, x] : a.all()) {
    const auto v = x->toDoubles();
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i]) || std::abs(v[i]) > 1e6)
        return Error(name + ": " + key + " element " + std::to_string(i) + " is " +
                     std::to_string(v[i]) + " (expected finite values under 1e6)");
  }
  return Status::Ok();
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
  MOJO_RETURN_IF_ERROR(readPredictionMeta(npz, name, &p));
  const PoseArrays a{*npz.find("poses"), *npz.find("trans"), *npz.find("betas"),
                     *npz.find("history_poses"), *npz.find("history_trans")};
  MOJO_RETURN_IF_ERROR(checkPoseArrays(a, name, max_shapes));
  const std::int64_t K = a.poses.shape[0], F = a.poses.shape[1], J3 = a.poses.shape[2];
  const std::int64_t P = a.hposes.shape[0];
  p.samples = int(K), p.frames = int(F), p.history_frames = int(P), p.joints = int(J3 / 3);
  p.betas = a.betas.toDoubles();
  p.history = posesFromArrays(a.hposes.toDoubles(), a.htrans.toDoubles(), 0, P, J3, p.betas);
  const auto pa = a.poses.toDoubles(), ta = a.trans.toDoubles();
  for (std::int64_t k = 0; k < K; ++k)
    p.futures.push_back(posesFromArrays(pa, ta, k * F, F, J3, p.betas));
  return p;
}

Expected<PredictionBodies> readPredictionBodies(const std::string& path, int max_shapes) {
  MOJO_ASSIGN_OR_RETURN(NpzFile npz, NpzFile::read(path));
  return predictionBodiesFromNpz(npz, path, max_shapes);
}

}  // namespace mojo::engine
