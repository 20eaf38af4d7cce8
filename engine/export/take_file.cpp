#include "engine/export/take_file.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "engine/io/npz.h"
#include "engine/util/json_reader.h"

namespace mojo::engine {
namespace {

constexpr double kMaxCoordinate = 1e6;  // metres or radians: anything larger is garbage

Status finite(const std::vector<float>& v, const char* what) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]) || std::abs(v[i]) > kMaxCoordinate)
      return Error(std::string(what) + " holds a non-finite or absurd value at element " +
                   std::to_string(i));
  return Status::Ok();
}

// A member that must exist, be numeric and have `rank` dimensions.
Expected<const NpyArray*> member(const NpzFile& npz, const std::string& name, const char* key,
                                 std::size_t rank) {
  const NpyArray* a = npz.find(key);
  if (!a) return Error(name + ": no member '" + key + "' (is this a take file?)");
  if (!a->isNumeric()) return Error(name + ": " + key + " is not a numeric array");
  if (a->shape.size() != rank)
    return Error(name + ": " + key + " has shape " + a->shapeString() + ", expected " +
                 std::to_string(rank) + " dimensions");
  return a;
}

// The meta object's fields a reader needs: format, version, fps, body_model_hash, layout.
Status readMeta(const NpzFile& npz, const std::string& name, Take* t) {
  const NpyArray* meta = npz.find("meta");
  if (!meta) return Error(name + ": no member 'meta' (is this a take file?)");
  const auto text = meta->toStrings();
  if (!meta->isString() || text.size() != 1)
    return Error(name + ": member 'meta' must be one JSON string");
  const auto j = nlohmann::json::parse(text[0], nullptr, false);
  if (j.is_discarded() || !j.is_object()) return Error(name + ": member 'meta' is not JSON");
  if (!j.contains("format") || !j["format"].is_string() ||
      j["format"].get<std::string>() != "mojo-take")
    return Error(name + ": meta field \"format\" is " +
                 (j.contains("format") ? jsonValueText(j["format"]) : std::string("missing")) +
                 ", expected \"mojo-take\" (a prediction or dataset file?)");
  if (!j.contains("version") || !j["version"].is_number_integer() ||
      j["version"].get<long>() != Take::kVersion)
    return Error(name + ": meta field \"version\" must be " + std::to_string(Take::kVersion));
  if (!j.contains("fps") || !j["fps"].is_number() || !(j["fps"].get<double>() > 0) ||
      j["fps"].get<double>() > 1000)
    return Error(name + ": meta field \"fps\" must be a number in (0, 1000]");
  t->fps = j["fps"].get<double>();
  for (const char* key : {"body_model_hash", "layout"}) {
    if (j.contains(key) && !j[key].is_string())
      return Error(name + ": meta field \"" + key + "\" is " + jsonValueText(j[key]) +
                   ", expected a string");
  }
  t->body_model_hash = j.value("body_model_hash", std::string());
  t->layout = j.value("layout", std::string());
  t->meta_json = text[0];
  return Status::Ok();
}

}  // namespace

BodyPose Take::bodyAt(int f) const {
  BodyPose p;
  const int J3 = 3 * numBodyJoints();
  p.axis_angles.assign(poses.begin() + static_cast<std::size_t>(f) * J3,
                       poses.begin() + static_cast<std::size_t>(f + 1) * J3);
  for (int a = 0; a < 3; ++a) p.translation[a] = trans[static_cast<std::size_t>(f) * 3 + a];
  p.betas = betas;
  return p;
}

void Take::truncate(int frame) {
  const int T = frames();
  if (frame < 0 || frame >= T) return;
  const int J3 = 3 * numBodyJoints(), M = numMarkers();
  joints.resize(static_cast<std::size_t>(frame) * kBodyJointValues);
  markers.resize(static_cast<std::size_t>(frame) * M * 3);
  poses.resize(static_cast<std::size_t>(frame) * J3);
  trans.resize(static_cast<std::size_t>(frame) * 3);
  seams.erase(std::remove_if(seams.begin(), seams.end(), [frame](int s) { return s >= frame; }),
              seams.end());
  source_frames = std::min(source_frames, frame);
}

Status Take::validate() const {
  const std::size_t T = trans.size() / 3;
  if (trans.size() % 3 != 0 || T < 1 || T > static_cast<std::size_t>(kMaxFrames))
    return Error("take: trans must hold 1 to " + std::to_string(kMaxFrames) + " frames x 3");
  if (joints.size() != T * kBodyJointValues)
    return Error("take: joints must be [" + std::to_string(T) + ", 22, 3]");
  if (marker_names.empty() || markers.size() != T * marker_names.size() * 3)
    return Error("take: markers must be [" + std::to_string(T) + ", " +
                 std::to_string(marker_names.size()) + ", 3] with at least one marker");
  if (poses.empty() || poses.size() % (3 * T) != 0 || poses.size() / T > 3 * 1000)
    return Error("take: poses must be [" + std::to_string(T) + ", 3J]");
  if (betas.size() > 10000) return Error("take: betas has more than 10000 values");
  for (double b : betas)
    if (!std::isfinite(b) || std::abs(b) > kMaxCoordinate)
      return Error("take: betas holds a non-finite or absurd value");
  if (!(fps > 0 && fps <= 1000)) return Error("take: fps must be in (0, 1000]");
  if (source_frames < 1 || source_frames > static_cast<int>(T))
    return Error("take: source_frames must be 1 to the take's " + std::to_string(T) + " frames");
  if (seams.empty() != (static_cast<int>(T) == source_frames))
    return Error("take: seams must start at source_frames (" + std::to_string(source_frames) +
                 ") when the take goes on after the clip, and be empty when it does not");
  for (std::size_t i = 0; i < seams.size(); ++i) {
    if (seams[i] < source_frames || seams[i] >= static_cast<int>(T) ||
        (i > 0 && seams[i] <= seams[i - 1]) || (i == 0 && seams[0] != source_frames))
      return Error("take: seams must ascend from source_frames (" + std::to_string(source_frames) +
                   ") inside the take's " + std::to_string(T) + " frames; seam " +
                   std::to_string(i) + " is " + std::to_string(seams[i]));
  }
  MOJO_RETURN_IF_ERROR(finite(joints, "take: joints"));
  MOJO_RETURN_IF_ERROR(finite(markers, "take: markers"));
  MOJO_RETURN_IF_ERROR(finite(poses, "take: poses"));
  return finite(trans, "take: trans");
}

GltfMotion takeMotion(const Take& t) {
  GltfMotion m;
  m.betas = t.betas;
  for (int f = 0; f < t.source_frames && f < t.frames(); ++f) m.history.push_back(t.bodyAt(f));
  if (t.frames() > t.source_frames) {
    m.samples.emplace_back();
    for (int f = t.source_frames; f < t.frames(); ++f) m.samples.back().push_back(t.bodyAt(f));
    m.sample_names = {"take"};
  }
  return m;
}

NpzFile takeNpz(const Take& t) {
  auto meta = nlohmann::json::parse(t.meta_json, nullptr, false);
  if (meta.is_discarded() || !meta.is_object()) meta = nlohmann::json::object();
  meta["format"] = "mojo-take";
  meta["version"] = Take::kVersion;
  meta["fps"] = t.fps;
  meta["body_model_hash"] = t.body_model_hash;
  meta["layout"] = t.layout;
  meta["frames"] = t.frames();
  const std::int64_t T = t.frames(), M = t.numMarkers(), J3 = 3 * t.numBodyJoints();
  NpzFile npz;
  npz.set("meta",
          makeNpyString(meta.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)));
  npz.set("joints", makeNpyArray(t.joints, {T, kBodyJoints, 3}));
  npz.set("markers", makeNpyArray(t.markers, {T, M, 3}));
  npz.set("poses", makeNpyArray(t.poses, {T, J3}));
  npz.set("trans", makeNpyArray(t.trans, {T, 3}));
  npz.set("betas", makeNpyArray(t.betas, {static_cast<std::int64_t>(t.betas.size())}));
  npz.set("source_frames", makeNpyArray(std::vector<std::int32_t>{t.source_frames}, {}));
  std::vector<std::int32_t> seams(t.seams.begin(), t.seams.end());
  npz.set("seams", makeNpyArray(seams, {static_cast<std::int64_t>(seams.size())}));
  npz.set("marker_names", makeNpyStrings(t.marker_names));
  return npz;
}

Status writeTake(const Take& take, const std::string& path) {
  MOJO_RETURN_IF_ERROR(take.validate());
  return takeNpz(take).write(path, true);
}

Expected<Take> takeFromNpz(const NpzFile& npz, const std::string& name) {
  Take t;
  MOJO_RETURN_IF_ERROR(readMeta(npz, name, &t));
  MOJO_ASSIGN_OR_RETURN(const NpyArray* trans, member(npz, name, "trans", 2));
  MOJO_ASSIGN_OR_RETURN(const NpyArray* joints, member(npz, name, "joints", 3));
  MOJO_ASSIGN_OR_RETURN(const NpyArray* markers, member(npz, name, "markers", 3));
  MOJO_ASSIGN_OR_RETURN(const NpyArray* poses, member(npz, name, "poses", 2));
  MOJO_ASSIGN_OR_RETURN(const NpyArray* betas, member(npz, name, "betas", 1));
  MOJO_ASSIGN_OR_RETURN(const NpyArray* source, member(npz, name, "source_frames", 0));
  MOJO_ASSIGN_OR_RETURN(const NpyArray* seams, member(npz, name, "seams", 1));
  const NpyArray* names = npz.find("marker_names");
  if (!names || !names->isString()) return Error(name + ": no member 'marker_names' (strings)");
  const std::int64_t T = trans->shape[0];
  auto wrong = [&](const char* key, const NpyArray& a, const std::string& want) {
    return Error(name + ": " + key + " has shape " + a.shapeString() + ", expected " + want);
  };
  if (trans->shape[1] != 3 || T < 1 || T > Take::kMaxFrames)
    return wrong("trans", *trans, "(T, 3) with 1 <= T <= " + std::to_string(Take::kMaxFrames));
  const std::string Ts = std::to_string(T);
  if (joints->shape != std::vector<std::int64_t>{T, kBodyJoints, 3})
    return wrong("joints", *joints, "(" + Ts + ", 22, 3)");
  t.marker_names = names->toStrings();
  const std::int64_t M = static_cast<std::int64_t>(t.marker_names.size());
  if (markers->shape != std::vector<std::int64_t>{T, M, 3})
    return wrong("markers", *markers, "(" + Ts + ", " + std::to_string(M) + ", 3) (marker_names)");
  if (poses->shape[0] != T || poses->shape[1] < 3 || poses->shape[1] % 3 != 0 ||
      poses->shape[1] > 3000)
    return wrong("poses", *poses, "(" + Ts + ", 3J)");
  if (betas->shape[0] > 10000) return wrong("betas", *betas, "(S,) with S <= 10000");
  if (seams->shape[0] > T) return wrong("seams", *seams, "(N,) with N <= " + Ts);
  t.trans = trans->toFloats(), t.joints = joints->toFloats(), t.markers = markers->toFloats();
  t.poses = poses->toFloats(), t.betas = betas->toDoubles();
  const auto src = source->toDoubles();
  if (src.size() != 1 || src[0] != std::floor(src[0]) || std::abs(src[0]) > 1e9)
    return Error(name + ": source_frames must be one whole number");
  t.source_frames = static_cast<int>(src[0]);
  for (double s : seams->toDoubles()) {
    if (s != std::floor(s) || std::abs(s) > 1e9) return Error(name + ": seams must be frames");
    t.seams.push_back(static_cast<int>(s));
  }
  if (auto st = t.validate(); !st.ok()) return Error(name + ": " + st.error().message());
  return t;
}

bool isTakeFile(const std::string& path) {
  auto npz = NpzFile::read(path);
  if (!npz.ok()) return false;
  const NpyArray* meta = npz->find("meta");
  if (!meta || !meta->isString()) return false;
  const auto text = meta->toStrings();
  const auto j = nlohmann::json::parse(text.empty() ? "" : text[0], nullptr, false);
  return j.is_object() && j.contains("format") && j["format"].is_string() &&
         j["format"].get<std::string>() == "mojo-take";
}

Expected<Take> readTake(const std::string& path) {
  MOJO_ASSIGN_OR_RETURN(auto npz, NpzFile::read(path));
  return takeFromNpz(npz, path);
}

}  // namespace mojo::engine
