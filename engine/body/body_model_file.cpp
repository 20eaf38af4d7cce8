#include "engine/body/body_model_file.h"

#include <algorithm>
#include <cstdint>

namespace mojo::engine {
namespace {

Expected<NpyArray> numeric(const NpzFile& npz, const std::string& key, std::size_t dims) {
  MOJO_ASSIGN_OR_RETURN(NpyArray a, npz.get(key));
  if (!a.isNumeric())
    return Error(npz.name() + ": '" + key + "' must be numeric, found " + dtypeName(a.dtype));
  if (a.shape.size() != dims) {
    return Error(npz.name() + ": '" + key + "' must have " + std::to_string(dims) +
                 " dimensions, found shape " + a.shapeString());
  }
  return a;
}

// v_template (V, 3) and f (F, 3).
Status readMesh(const NpzFile& npz, BodyModelArrays* a) {
  MOJO_ASSIGN_OR_RETURN(NpyArray vt, numeric(npz, "v_template", 2));
  if (vt.shape[1] != 3)
    return Error(a->name + ": 'v_template' must have shape (V, 3), found " + vt.shapeString());
  a->num_vertices = static_cast<int>(vt.shape[0]);
  a->v_template = vt.toDoubles();
  MOJO_ASSIGN_OR_RETURN(NpyArray f, numeric(npz, "f", 2));
  if (f.shape[1] != 3)
    return Error(a->name + ": 'f' must have shape (F, 3), found " + f.shapeString());
  for (std::int64_t v : f.toInt64())
    a->faces.push_back(static_cast<std::int32_t>(std::clamp<std::int64_t>(v, -1, INT32_MAX)));
  return Status::Ok();
}

// kintree_table (2, J): row 1 holds joint ids (normally 0..J-1); row 0 the parent ids, the
// root's as uint32 max.
Status readKinematicTree(const NpzFile& npz, BodyModelArrays* a) {
  MOJO_ASSIGN_OR_RETURN(NpyArray kt, numeric(npz, "kintree_table", 2));
  if (kt.shape[0] != 2)
    return Error(a->name + ": 'kintree_table' must have shape (2, J), found " + kt.shapeString());
  a->num_joints = static_cast<int>(kt.shape[1]);
  auto k = kt.toInt64();
  const std::int64_t J = a->num_joints;
  std::vector<int> id_to_index(J, -1);
  for (std::int64_t i = 0; i < J; ++i) {
    std::int64_t id = k[J + i];
    if (id < 0 || id >= J)
      return Error(a->name + ": 'kintree_table' joint id " + std::to_string(id) + " out of range");
    id_to_index[id] = static_cast<int>(i);
  }
  a->parents.resize(J);
  for (std::int64_t i = 0; i < J; ++i) {
    std::int64_t p = k[i];
    a->parents[i] = (p < 0 || p >= J) ? -1 : id_to_index[p];
  }
  for (std::int64_t i = 1; i < J; ++i) {
    if (a->parents[i] < 0)
      return Error(a->name + ": 'kintree_table' has a second root at joint " + std::to_string(i));
  }
  return Status::Ok();
}

// shapedirs (V, 3, S), the first max_shapes components kept; posedirs (V, 3, 9 (J - 1)) if any.
Status readBlendShapes(const NpzFile& npz, int max_shapes, BodyModelArrays* a) {
  MOJO_ASSIGN_OR_RETURN(NpyArray sd, numeric(npz, "shapedirs", 3));
  if (sd.shape[0] != a->num_vertices || sd.shape[1] != 3) {
    return Error(a->name + ": 'shapedirs' must have shape (" + std::to_string(a->num_vertices) +
                 ", 3, S), found " + sd.shapeString());
  }
  const int s_file = static_cast<int>(sd.shape[2]);
  a->num_shapes = std::min(s_file, max_shapes);
  auto all = sd.toDoubles();
  a->shapedirs.resize(static_cast<std::size_t>(a->num_vertices) * 3 * a->num_shapes);
  for (std::size_t r = 0; r < static_cast<std::size_t>(a->num_vertices) * 3; ++r) {
    std::copy(all.begin() + r * s_file, all.begin() + r * s_file + a->num_shapes,
              a->shapedirs.begin() + r * a->num_shapes);
  }
  if (npz.has("posedirs")) {
    MOJO_ASSIGN_OR_RETURN(NpyArray pd, numeric(npz, "posedirs", 3));
    if (pd.shape[0] != a->num_vertices || pd.shape[1] != 3 ||
        pd.shape[2] != 9 * (a->num_joints - 1)) {
      return Error(a->name + ": 'posedirs' must have shape (" + std::to_string(a->num_vertices) +
                   ", 3, " + std::to_string(9 * (a->num_joints - 1)) + "), found " +
                   pd.shapeString());
    }
    a->posedirs = pd.toDoubles();
  }
  return Status::Ok();
}

// J_regressor (J, V), dense, and weights (V, J).
Status readRegressorAndWeights(const NpzFile& npz, BodyModelArrays* a) {
  MOJO_ASSIGN_OR_RETURN(NpyArray jr, numeric(npz, "J_regressor", 2));
  if (jr.shape[0] != a->num_joints || jr.shape[1] != a->num_vertices) {
    return Error(a->name + ": 'J_regressor' must have shape (" + std::to_string(a->num_joints) +
                 ", " + std::to_string(a->num_vertices) + "), found " + jr.shapeString() +
                 " (a sparse matrix must be densified)");
  }
  a->j_regressor = jr.toDoubles();
  MOJO_ASSIGN_OR_RETURN(NpyArray w, numeric(npz, "weights", 2));
  if (w.shape[0] != a->num_vertices || w.shape[1] != a->num_joints) {
    return Error(a->name + ": 'weights' must have shape (" + std::to_string(a->num_vertices) +
                 ", " + std::to_string(a->num_joints) + "), found " + w.shapeString());
  }
  a->weights = w.toDoubles();
  return Status::Ok();
}

// One hand's PCA (K, 45) and mean (45, zeros when absent), if the file has them.
Status readHandPca(const NpzFile& npz, const std::string& name, const char* comp_key,
                   const char* mean_key, std::vector<double>* comp, std::vector<double>* mean) {
  if (!npz.has(comp_key)) return Status::Ok();
  MOJO_ASSIGN_OR_RETURN(NpyArray c, numeric(npz, comp_key, 2));
  if (c.shape[1] != 45)
    return Error(name + ": '" + comp_key + "' must have shape (K, 45), found " + c.shapeString());
  *comp = c.toDoubles();
  if (npz.has(mean_key)) {
    MOJO_ASSIGN_OR_RETURN(NpyArray m, npz.get(mean_key));
    if (!m.isNumeric() || m.size() != 45)
      return Error(name + ": '" + mean_key + "' must have 45 values");
    *mean = m.toDoubles();
  } else {
    mean->assign(45, 0.0);
  }
  return Status::Ok();
}

// vt (T, 2) and ft (F, 3), both or neither.
Status readTexcoords(const NpzFile& npz, BodyModelArrays* a) {
  if (!npz.has("vt") && !npz.has("ft")) return Status::Ok();
  if (!npz.has("vt") || !npz.has("ft"))
    return Error(a->name + ": texture coordinates need both 'vt' (T, 2) and 'ft' (F, 3)");
  MOJO_ASSIGN_OR_RETURN(NpyArray vt, numeric(npz, "vt", 2));
  MOJO_ASSIGN_OR_RETURN(NpyArray ft, numeric(npz, "ft", 2));
  if (vt.shape[1] != 2)
    return Error(a->name + ": 'vt' must have shape (T, 2), found " + vt.shapeString());
  if (ft.shape[1] != 3 || ft.shape[0] * 3 != static_cast<std::int64_t>(a->faces.size()))
    return Error(a->name + ": 'ft' must have the shape of 'f', found " + ft.shapeString());
  a->uvs = vt.toDoubles();
  for (double t : ft.toDoubles())
    a->uv_faces.push_back(static_cast<std::int32_t>(std::clamp(t, -1.0, 2147483647.0)));
  return Status::Ok();
}

// joint_names and MOJO's body kind, when the file has them.
void readNamesAndKind(const NpzFile& npz, BodyModelArrays* a) {
  if (const NpyArray* names = npz.find("joint_names"); names && names->isString())
    a->joint_names = names->toStrings();
  if (const NpyArray* kind = npz.find("mojo_body_kind");
      kind && kind->isString() && !kind->toStrings().empty()) {
    if (kind->toStrings()[0] == "builtin") a->kind = BodyKind::kBuiltin;
    if (kind->toStrings()[0] == "makehuman") a->kind = BodyKind::kMakeHuman;
  }
}

}  // namespace

const OptionTable<BodyModelLoadOptions>& bodyModelLoadOptionTable() {
  static const OptionTable<BodyModelLoadOptions> table = [] {
    OptionTable<BodyModelLoadOptions> t("body model options");
    t.integer("max_shapes", &BodyModelLoadOptions::max_shapes, 1, 10000, "N",
              "shape directions to keep");
    return t;
  }();
  return table;
}

Status BodyModelLoadOptions::validate() const {
  return bodyModelLoadOptionTable().checkRanges(*this);
}

Expected<BodyModel> bodyModelFromNpz(const NpzFile& npz, const BodyModelLoadOptions& options) {
  MOJO_RETURN_IF_ERROR(options.validate());
  BodyModelArrays a;
  a.name = npz.name();
  MOJO_RETURN_IF_ERROR(readMesh(npz, &a));
  MOJO_RETURN_IF_ERROR(readKinematicTree(npz, &a));
  MOJO_RETURN_IF_ERROR(readBlendShapes(npz, options.max_shapes, &a));
  MOJO_RETURN_IF_ERROR(readRegressorAndWeights(npz, &a));
  MOJO_RETURN_IF_ERROR(readHandPca(npz, a.name, "hands_componentsl", "hands_meanl",
                                   &a.hands_components_left, &a.hands_mean_left));
  MOJO_RETURN_IF_ERROR(readHandPca(npz, a.name, "hands_componentsr", "hands_meanr",
                                   &a.hands_components_right, &a.hands_mean_right));
  MOJO_RETURN_IF_ERROR(readTexcoords(npz, &a));
  readNamesAndKind(npz, &a);
  return BodyModel::fromArrays(std::move(a));
}

Expected<BodyModel> loadBodyModel(const std::string& path, const BodyModelLoadOptions& options) {
  MOJO_ASSIGN_OR_RETURN(NpzFile npz, NpzFile::read(path));
  return bodyModelFromNpz(npz, options);
}

Status saveBodyModel(const BodyModel& model, const std::string& path, bool compress) {
  const BodyModelArrays& a = model.arrays();
  const std::int64_t V = a.num_vertices, J = a.num_joints, S = a.num_shapes;
  NpzFile npz;
  npz.set("v_template", makeNpyArray(a.v_template, {V, 3}));
  npz.set("f", makeNpyArray(std::vector<std::int32_t>(a.faces),
                            {static_cast<std::int64_t>(a.faces.size() / 3), 3}));
  npz.set("shapedirs", makeNpyArray(a.shapedirs, {V, 3, S}));
  if (!a.posedirs.empty()) npz.set("posedirs", makeNpyArray(a.posedirs, {V, 3, 9 * (J - 1)}));
  npz.set("J_regressor", makeNpyArray(a.j_regressor, {J, V}));
  npz.set("weights", makeNpyArray(a.weights, {V, J}));
  std::vector<std::int64_t> kt(2 * J);
  for (std::int64_t j = 0; j < J; ++j) {
    kt[j] = a.parents[j] < 0 ? std::int64_t(4294967295) : a.parents[j];
    kt[J + j] = j;
  }
  npz.set("kintree_table", makeNpyArray(kt, {2, J}));
  if (!a.hands_components_left.empty()) {
    const std::int64_t K = static_cast<std::int64_t>(a.hands_components_left.size() / 45);
    npz.set("hands_componentsl", makeNpyArray(a.hands_components_left, {K, 45}));
    npz.set("hands_componentsr", makeNpyArray(a.hands_components_right, {K, 45}));
    npz.set("hands_meanl", makeNpyArray(a.hands_mean_left, {45}));
    npz.set("hands_meanr", makeNpyArray(a.hands_mean_right, {45}));
  }
  if (!a.uv_faces.empty()) {
    npz.set("vt", makeNpyArray(a.uvs, {static_cast<std::int64_t>(a.uvs.size() / 2), 2}));
    npz.set("ft", makeNpyArray(std::vector<std::int32_t>(a.uv_faces),
                               {static_cast<std::int64_t>(a.uv_faces.size() / 3), 3}));
  }
  npz.set("joint_names", makeNpyStrings(a.joint_names));
  if (a.kind == BodyKind::kBuiltin) npz.set("mojo_body_kind", makeNpyString("builtin"));
  if (a.kind == BodyKind::kMakeHuman) npz.set("mojo_body_kind", makeNpyString("makehuman"));
  return npz.write(path, compress);
}

}  // namespace mojo::engine
