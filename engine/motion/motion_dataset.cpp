#include "engine/motion/motion_dataset.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "engine/io/npz.h"
#include "engine/util/json_reader.h"

namespace mojo::engine {
namespace {

using Json = nlohmann::json;

std::vector<std::int64_t> dims(std::initializer_list<long> d) {
  return std::vector<std::int64_t>(d.begin(), d.end());
}

std::string sizeMismatch(const std::string& what, std::size_t got, std::size_t want) {
  return "dataset: " + what + " holds " + std::to_string(got) + " values, expected " +
         std::to_string(want);
}

}  // namespace

int MotionDataset::layoutIndex(const std::string& name) const {
  for (std::size_t i = 0; i < layouts.size(); ++i) {
    if (layouts[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

int MotionDataset::splitIndex(const std::string& name) const {
  for (std::size_t i = 0; i < splits.size(); ++i) {
    if (splits[i] == name) return static_cast<int>(i);
  }
  return -1;
}

Status MotionDataset::validate() const {
  const std::size_t n = window_clip.size(), t = windowFrames();
  if (past_frames < 1 || future_frames < 1) return Error("dataset: window lengths must be >= 1");
  if (!(fps > 0)) return Error("dataset: fps must be positive");
  if (markers.size() != layouts.size())
    return Error("dataset: one marker array per layout expected");
  for (std::size_t l = 0; l < layouts.size(); ++l) {
    const std::size_t want = n * t * layouts[l].markers.size() * 3;
    if (markers[l].size() != want)
      return Error(sizeMismatch("markers_" + layouts[l].name, markers[l].size(), want));
  }
  const std::size_t nj = joint_names.size();
  if (joints.size() != n * t * nj * 3)
    return Error(sizeMismatch("joints", joints.size(), n * t * nj * 3));
  if (canonical_rotation.size() != n * 9 || canonical_origin.size() != n * 3)
    return Error("dataset: canonical_rotation/origin do not match the window count");
  if (betas.size() != n * num_shapes)
    return Error(sizeMismatch("betas", betas.size(), n * num_shapes));
  if (trans.size() != n * t * 3) return Error(sizeMismatch("trans", trans.size(), n * t * 3));
  if (poses.size() != n * t * 3 * num_joints)
    return Error(sizeMismatch("poses", poses.size(), n * t * 3 * num_joints));
  if (window_start.size() != n || window_split.size() != n || window_mirrored.size() != n ||
      window_source_frames.size() != 2 * n || window_max_jump.size() != n ||
      window_max_accel.size() != n)
    return Error("dataset: the window_* arrays do not match the window count");
  for (std::size_t w = 0; w < n; ++w) {
    if (window_clip[w] < 0 || window_clip[w] >= static_cast<int>(clips.size()))
      return Error("dataset: window " + std::to_string(w) + " names clip " +
                   std::to_string(window_clip[w]) + " of " + std::to_string(clips.size()));
    if (window_split[w] < 0 || window_split[w] >= static_cast<int>(splits.size()))
      return Error("dataset: window " + std::to_string(w) + " has an unknown split");
  }
  if (!sequences.empty()) {
    const std::size_t S = sequence_glitch.size();
    if (sequence_markers.size() != layouts.size())
      return Error("dataset: one sequence marker array per layout expected");
    for (std::size_t l = 0; l < layouts.size(); ++l) {
      const std::size_t want = S * layouts[l].markers.size() * 3;
      if (sequence_markers[l].size() != want)
        return Error(
            sizeMismatch("sequence_markers_" + layouts[l].name, sequence_markers[l].size(), want));
    }
    if (sequence_joints.size() != S * nj * 3)
      return Error(sizeMismatch("sequence_joints", sequence_joints.size(), S * nj * 3));
    for (std::size_t q = 0; q < sequences.size(); ++q) {
      const auto& s = sequences[q];
      if (s.first < 0 || s.frames < 1 || static_cast<std::size_t>(s.first) + s.frames > S)
        return Error("dataset: sequence " + std::to_string(q) + " covers frames " +
                     std::to_string(s.first) + " + " + std::to_string(s.frames) + " of " +
                     std::to_string(S));
      if (s.clip < 0 || s.clip >= static_cast<int>(clips.size()))
        return Error("dataset: sequence " + std::to_string(q) + " names clip " +
                     std::to_string(s.clip) + " of " + std::to_string(clips.size()));
      if (s.split < 0 || s.split >= static_cast<int>(splits.size()))
        return Error("dataset: sequence " + std::to_string(q) + " has an unknown split");
      if (s.shape < 0 || s.shape > kMaxShapeCopies)
        return Error("dataset: sequence " + std::to_string(q) + " has shape copy " +
                     std::to_string(s.shape) + " (expected 0 to " +
                     std::to_string(kMaxShapeCopies) + ")");
    }
  } else if (!sequence_glitch.empty() || !sequence_joints.empty()) {
    return Error("dataset: sequence frames without sequences");
  }
  return Status::Ok();
}

std::string fnv1a64Hex(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

namespace {

Json clipMeta(const DatasetClip& c) {
  return {{"path", c.path},
          {"split", c.split},
          {"family", c.family},
          {"skeleton_group", c.skeleton_group},
          {"source_fps", c.source_fps},
          {"source_frames", c.source_frames},
          {"frames", c.frames},
          {"windows", c.windows},
          {"mean_error_m", c.mean_error},
          {"p95_error_m", c.p95_error},
          {"max_error_m", c.max_error},
          {"stature_m", c.stature},
          {"ground_m", c.ground},
          {"refits", c.refits},
          {"spine_bend_p95_deg", c.spine_bend_p95},
          {"spine_bend_max_deg", c.spine_bend_max},
          {"spine_bend_over", c.spine_bend_over},
          {"bone_scales", c.bone_scales}};
}

// The 'meta' member: format, body, rates, frames, layouts, options, clips, skipped clips.
Expected<Json> datasetMeta(const MotionDataset& d) {
  Json meta;
  meta["format"] = "mojo-dataset";
  meta["version"] = MotionDataset::kVersion;
  meta["created_by"] = d.created_by;
  meta["body_model"] = {{"path", d.body_model},
                        {"hash_fnv1a64", d.body_model_hash},
                        {"joints", d.num_joints},
                        {"shapes", d.num_shapes}};
  meta["fps"] = d.fps;
  meta["past_frames"] = d.past_frames;
  meta["future_frames"] = d.future_frames;
  meta["stride"] = d.stride;
  meta["frames"] =
      "canonical: x = horizontal (right hip - left hip) at the window's first frame, "
      "z up, y = z x x (facing +y), origin = pelvis at frame 0 on the ground; metres";
  for (const auto& l : d.layouts)
    meta["layouts"].push_back({{"name", l.name}, {"markers", l.markers}});
  meta["joint_names"] = d.joint_names;
  meta["splits"] = d.splits;
  meta["options"] = Json::parse(d.options_json, nullptr, false);
  if (meta["options"].is_discarded()) return Error("dataset: options_json is not valid JSON");
  meta["clips"] = Json::array();
  for (const auto& c : d.clips) meta["clips"].push_back(clipMeta(c));
  meta["skipped"] = Json::array();
  for (const auto& [clip, reason] : d.skipped)
    meta["skipped"].push_back({{"path", clip}, {"reason", reason}});
  return meta;
}

// The windows' arrays: [N, T, ...] per window frame, [N, ...] per window.
void setWindowArrays(const MotionDataset& d, NpzFile* npz) {
  const long n = d.numWindows(), t = d.windowFrames();
  for (std::size_t l = 0; l < d.layouts.size(); ++l) {
    npz->set("markers_" + d.layouts[l].name,
             makeNpyArray(d.markers[l],
                          dims({n, t, static_cast<long>(d.layouts[l].markers.size()), 3})));
  }
  npz->set("joints",
           makeNpyArray(d.joints, dims({n, t, static_cast<long>(d.joint_names.size()), 3})));
  npz->set("canonical_rotation", makeNpyArray(d.canonical_rotation, dims({n, 3, 3})));
  npz->set("canonical_origin", makeNpyArray(d.canonical_origin, dims({n, 3})));
  npz->set("betas", makeNpyArray(d.betas, dims({n, d.num_shapes})));
  npz->set("trans", makeNpyArray(d.trans, dims({n, t, 3})));
  npz->set("poses", makeNpyArray(d.poses, dims({n, t, 3L * d.num_joints})));
  npz->set("window_clip", makeNpyArray(d.window_clip, dims({n})));
  npz->set("window_start", makeNpyArray(d.window_start, dims({n})));
  npz->set("window_source_frames", makeNpyArray(d.window_source_frames, dims({n, 2})));
  npz->set("window_split", makeNpyArray(d.window_split, dims({n})));
  npz->set("window_mirrored", makeNpyArray(d.window_mirrored, dims({n})));
  npz->set("window_max_jump", makeNpyArray(d.window_max_jump, dims({n})));
  npz->set("window_max_accel", makeNpyArray(d.window_max_accel, dims({n})));
}

// The sequences' arrays: [S, ...] per sequence frame, sequence_info [Q, 5].
void setSequenceArrays(const MotionDataset& d, NpzFile* npz) {
  const long S = d.sequenceFrames(), Q = static_cast<long>(d.sequences.size());
  for (std::size_t l = 0; l < d.layouts.size(); ++l) {
    npz->set("sequence_markers_" + d.layouts[l].name,
             makeNpyArray(d.sequence_markers[l],
                          dims({S, static_cast<long>(d.layouts[l].markers.size()), 3})));
  }
  npz->set("sequence_joints",
           makeNpyArray(d.sequence_joints, dims({S, static_cast<long>(d.joint_names.size()), 3})));
  npz->set("sequence_glitch", makeNpyArray(d.sequence_glitch, dims({S})));
  std::vector<std::int32_t> info;
  for (const auto& q : d.sequences)
    info.insert(info.end(), {q.first, q.frames, q.clip, q.split, q.mirrored ? 1 : 0, q.shape});
  npz->set("sequence_info", makeNpyArray(info, dims({Q, 6})));
}

// The 'meta' member as a JSON object of this format and version.
Expected<Json> readMeta(const NpzFile& npz, const std::string& path) {
  MOJO_ASSIGN_OR_RETURN(NpyArray meta_array, npz.get("meta"));
  auto meta_strings = meta_array.toStrings();
  if (!meta_array.isString() || meta_strings.size() != 1)
    return Error(path + ": member 'meta' must be one JSON string");
  Json meta = Json::parse(meta_strings[0], nullptr, false);
  if (meta.is_discarded() || !meta.is_object())
    return Error(path + ": member 'meta' is not a JSON object");
  if (!jsonStringIs(meta, "format", "mojo-dataset"))
    return Error(path + ": not a MOJO dataset (meta.format must be 'mojo-dataset')");
  if (!jsonIntegerIs(meta, "version", MotionDataset::kVersion))
    return Error(path + ": dataset version " + jsonValueText(jsonFieldOrNull(meta, "version")) +
                 " is not supported (this build reads version " +
                 std::to_string(MotionDataset::kVersion) + "; run mojo prepare again)");
  return meta;
}

// One clip's record (throws on a missing or mistyped required field).
DatasetClip clipFromMeta(const Json& c) {
  DatasetClip clip;
  clip.path = c.at("path").get<std::string>();
  clip.split = c.at("split").get<std::string>();
  clip.family = c.value("family", "");
  clip.skeleton_group = c.value("skeleton_group", 0);
  clip.source_fps = c.value("source_fps", 0.0);
  clip.source_frames = c.value("source_frames", 0);
  clip.frames = c.value("frames", 0);
  clip.windows = c.value("windows", 0);
  clip.mean_error = c.value("mean_error_m", 0.0);
  clip.p95_error = c.value("p95_error_m", 0.0);
  clip.max_error = c.value("max_error_m", 0.0);
  clip.stature = c.value("stature_m", 0.0);
  clip.ground = c.value("ground_m", 0.0);
  clip.refits = c.value("refits", 0);
  auto numbers = [&](const char* key, std::vector<double>* out) {
    if (!c.contains(key) || !c[key].is_array()) return;
    for (const auto& x : c[key]) {
      if (x.is_number()) out->push_back(x.get<double>());
    }
  };
  numbers("spine_bend_p95_deg", &clip.spine_bend_p95);
  numbers("spine_bend_max_deg", &clip.spine_bend_max);
  numbers("spine_bend_over", &clip.spine_bend_over);
  numbers("bone_scales", &clip.bone_scales);
  return clip;
}

// The metadata fields into d (throws on a missing or mistyped required field).
void metadataFromMeta(const Json& meta, MotionDataset* d) {
  d->created_by = meta.value("created_by", "");
  d->body_model = meta.at("body_model").value("path", "");
  d->body_model_hash = meta.at("body_model").value("hash_fnv1a64", "");
  d->num_joints = meta.at("body_model").at("joints").get<int>();
  d->num_shapes = meta.at("body_model").at("shapes").get<int>();
  d->fps = meta.at("fps").get<double>();
  d->past_frames = meta.at("past_frames").get<int>();
  d->future_frames = meta.at("future_frames").get<int>();
  d->stride = meta.at("stride").get<int>();
  for (const auto& l : meta.at("layouts"))
    d->layouts.push_back(
        {l.at("name").get<std::string>(), l.at("markers").get<std::vector<std::string>>()});
  d->joint_names = meta.at("joint_names").get<std::vector<std::string>>();
  d->splits = meta.at("splits").get<std::vector<std::string>>();
  d->options_json = meta.value("options", Json::object())
                        .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  for (const auto& c : meta.at("clips")) d->clips.push_back(clipFromMeta(c));
  for (const auto& s : meta.value("skipped", Json::array()))
    d->skipped.emplace_back(s.at("path").get<std::string>(), s.at("reason").get<std::string>());
}

// Numeric members of the npz, converted, with the file's name in errors.
class NumericMembers {
 public:
  NumericMembers(const NpzFile& npz, const std::string& path) : npz_(npz), path_(path) {}
  Status floats(const std::string& key, std::vector<float>* out) const {
    MOJO_ASSIGN_OR_RETURN(NpyArray a, numeric(key));
    *out = a.toFloats();
    return Status::Ok();
  }
  Status doubles(const std::string& key, std::vector<double>* out) const {
    MOJO_ASSIGN_OR_RETURN(NpyArray a, numeric(key));
    *out = a.toDoubles();
    return Status::Ok();
  }
  // shape: when given, the array's shape.
  Status ints(const std::string& key, std::vector<std::int32_t>* out,
              std::vector<std::int64_t>* shape = nullptr) const {
    MOJO_ASSIGN_OR_RETURN(NpyArray a, numeric(key));
    auto v = a.toInt64();
    out->assign(v.begin(), v.end());
    if (shape) *shape = a.shape;
    return Status::Ok();
  }

 private:
  Expected<NpyArray> numeric(const std::string& key) const {
    MOJO_ASSIGN_OR_RETURN(NpyArray a, npz_.get(key));
    if (!a.isNumeric()) return Error(path_ + ": member '" + key + "' is not numeric");
    return a;
  }
  const NpzFile& npz_;
  const std::string& path_;
};

Status readWindowArrays(const NumericMembers& m, MotionDataset* d) {
  d->markers.resize(d->layouts.size());
  for (std::size_t l = 0; l < d->layouts.size(); ++l)
    MOJO_RETURN_IF_ERROR(m.floats("markers_" + d->layouts[l].name, &d->markers[l]));
  MOJO_RETURN_IF_ERROR(m.floats("joints", &d->joints));
  MOJO_RETURN_IF_ERROR(m.doubles("canonical_rotation", &d->canonical_rotation));
  MOJO_RETURN_IF_ERROR(m.doubles("canonical_origin", &d->canonical_origin));
  MOJO_RETURN_IF_ERROR(m.floats("betas", &d->betas));
  MOJO_RETURN_IF_ERROR(m.floats("trans", &d->trans));
  MOJO_RETURN_IF_ERROR(m.floats("poses", &d->poses));
  MOJO_RETURN_IF_ERROR(m.ints("window_clip", &d->window_clip));
  MOJO_RETURN_IF_ERROR(m.ints("window_start", &d->window_start));
  MOJO_RETURN_IF_ERROR(m.ints("window_source_frames", &d->window_source_frames));
  MOJO_RETURN_IF_ERROR(m.ints("window_split", &d->window_split));
  MOJO_RETURN_IF_ERROR(m.ints("window_mirrored", &d->window_mirrored));
  MOJO_RETURN_IF_ERROR(m.floats("window_max_jump", &d->window_max_jump));
  MOJO_RETURN_IF_ERROR(m.floats("window_max_accel", &d->window_max_accel));
  return Status::Ok();
}

Status readSequenceArrays(const NumericMembers& m, const std::string& path, MotionDataset* d) {
  // [Q, 6]; [Q, 5] in files written before shape copies (every sequence shape 0).
  std::vector<std::int32_t> info;
  std::vector<std::int64_t> shape;
  MOJO_RETURN_IF_ERROR(m.ints("sequence_info", &info, &shape));
  const std::size_t columns = shape.size() == 2 ? static_cast<std::size_t>(shape[1]) : 0;
  if ((columns != 5 && columns != 6) || info.size() % columns != 0)
    return Error(path + ": member 'sequence_info' must have shape [Q, 6] (or [Q, 5])");
  for (std::size_t i = 0; i < info.size(); i += columns)
    d->sequences.push_back({info[i], info[i + 1], info[i + 2], info[i + 3], info[i + 4] != 0,
                            columns == 6 ? info[i + 5] : 0});
  d->sequence_markers.resize(d->layouts.size());
  for (std::size_t l = 0; l < d->layouts.size(); ++l)
    MOJO_RETURN_IF_ERROR(
        m.floats("sequence_markers_" + d->layouts[l].name, &d->sequence_markers[l]));
  MOJO_RETURN_IF_ERROR(m.floats("sequence_joints", &d->sequence_joints));
  MOJO_RETURN_IF_ERROR(m.ints("sequence_glitch", &d->sequence_glitch));
  if (d->sequences.empty()) d->sequence_joints.clear(), d->sequence_glitch.clear();
  return Status::Ok();
}

// Markers finite and under 1e6 m, sequence markers and joints finite.
Status checkFinite(const MotionDataset& d, const std::string& path) {
  for (std::size_t l = 0; l < d.markers.size(); ++l)
    for (std::size_t i = 0; i < d.markers[l].size(); ++i)
      if (!std::isfinite(d.markers[l][i]) || std::abs(d.markers[l][i]) > 1e6f)
        return Error(path + ": member 'markers_" + d.layouts[l].name + "' element " +
                     std::to_string(i) + " is " + std::to_string(d.markers[l][i]) +
                     " (expected finite positions under 1e6 m)");
  for (const auto& a : d.sequence_markers)
    for (float v : a)
      if (!std::isfinite(v))
        return Error(path + ": a sequence_markers member holds a non-finite value");
  for (float v : d.sequence_joints)
    if (!std::isfinite(v))
      return Error(path + ": member 'sequence_joints' holds a non-finite value");
  for (float v : d.joints) {
    if (!std::isfinite(v)) return Error(path + ": member 'joints' holds a non-finite value");
  }
  return Status::Ok();
}

}  // namespace

Status writeMotionDataset(const MotionDataset& d, const std::string& path) {
  MOJO_RETURN_IF_ERROR(d.validate());
  MOJO_ASSIGN_OR_RETURN(const Json meta, datasetMeta(d));
  NpzFile npz;
  npz.set("meta",
          makeNpyString(meta.dump(1, ' ', false, nlohmann::json::error_handler_t::replace)));
  setWindowArrays(d, &npz);
  if (d.hasSequences()) setSequenceArrays(d, &npz);
  return npz.write(path, true);
}

Expected<MotionDataset> readMotionDataset(const std::string& path) {
  MOJO_ASSIGN_OR_RETURN(NpzFile npz, NpzFile::read(path));
  return motionDatasetFromNpz(npz, path);
}

Expected<MotionDataset> motionDatasetFromNpz(const NpzFile& npz, const std::string& path) {
  MOJO_ASSIGN_OR_RETURN(const Json meta, readMeta(npz, path));
  MotionDataset d;
  try {
    metadataFromMeta(meta, &d);
  } catch (const std::exception& e) {
    return Error(path + ": malformed dataset metadata: " + e.what());
  }
  const NumericMembers members(npz, path);
  MOJO_RETURN_IF_ERROR(readWindowArrays(members, &d));
  if (npz.has("sequence_info")) MOJO_RETURN_IF_ERROR(readSequenceArrays(members, path, &d));
  if (auto st = d.validate(); !st.ok()) return Error(path + ": " + st.error().message());
  MOJO_RETURN_IF_ERROR(checkFinite(d, path));
  return d;
}

}  // namespace mojo::engine
