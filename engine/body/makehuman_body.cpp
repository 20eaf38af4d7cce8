#include "engine/body/makehuman_body.h"

#include <Eigen/Core>
#include <algorithm>
#include <filesystem>
#include <map>

#include "engine/body/makehuman_build.h"
#include "engine/body/makehuman_files.h"
#include "engine/io/file_io.h"
#include "engine/motion/amass_reader.h"

namespace mojo::engine {
namespace {

namespace fs = std::filesystem;

using makehuman::groundAndOrientComponents;
using makehuman::Inputs;
using makehuman::jointRegressor;
using makehuman::LinearPoint;
using makehuman::measureRegressorOnHeldOut;
using makehuman::measureShapeSpace;
using makehuman::PhenotypeSamples;
using makehuman::samplePhenotypes;
using makehuman::ShapeSpace;
using makehuman::shapeSpacePca;
using makehuman::TargetBasis;
using makehuman::targetBasis;

// Which default-rig bones drive each of the 52 joints (SOURCE.md 7.4): the joint sits at the
// mean of the drivers' head joints; every other bone gives its weights to its nearest driving
// ancestor.
struct JointDrivers {
  const char* joint;  // SMPL name (fingers: the finger's name; smplhJointNames() has the full one)
  std::vector<std::string> drivers;
};

std::vector<JointDrivers> jointDrivers() {
  std::vector<JointDrivers> d = {
      {"pelvis", {"spine05", "root"}},
      {"left_hip", {"upperleg01.L"}},
      {"right_hip", {"upperleg01.R"}},
      {"spine1", {"spine04"}},
      {"left_knee", {"lowerleg01.L"}},
      {"right_knee", {"lowerleg01.R"}},
      {"spine2", {"spine02"}},
      {"left_ankle", {"foot.L"}},
      {"right_ankle", {"foot.R"}},
      {"spine3", {"spine01"}},
      {"left_foot", {"toe1-1.L", "toe2-1.L", "toe3-1.L", "toe4-1.L", "toe5-1.L"}},
      {"right_foot", {"toe1-1.R", "toe2-1.R", "toe3-1.R", "toe4-1.R", "toe5-1.R"}},
      {"neck", {"neck01"}},
      {"left_collar", {"clavicle.L"}},
      {"right_collar", {"clavicle.R"}},
      {"head", {"head"}},
      {"left_shoulder", {"upperarm01.L"}},
      {"right_shoulder", {"upperarm01.R"}},
      {"left_elbow", {"lowerarm01.L"}},
      {"right_elbow", {"lowerarm01.R"}},
      {"left_wrist", {"wrist.L"}},
      {"right_wrist", {"wrist.R"}},
  };
  // SMPL-H finger order: index, middle, pinky, ring, thumb; MakeHuman fingers 2, 3, 5, 4, 1.
  const std::pair<const char*, int> fingers[] = {
      {"index", 2}, {"middle", 3}, {"pinky", 5}, {"ring", 4}, {"thumb", 1}};
  for (const char* side : {"left", "right"}) {
    const std::string suffix = std::string(side) == "left" ? ".L" : ".R";
    for (const auto& [name, mh] : fingers) {
      for (int k = 1; k <= 3; ++k)
        d.push_back({name, {"finger" + std::to_string(mh) + "-" + std::to_string(k) + suffix}});
    }
  }
  return d;
}

template <typename T>
Expected<T> readParsed(const std::string& path,
                       Expected<T> (*parse)(const std::string&, const std::string&, int), int n) {
  MOJO_ASSIGN_OR_RETURN(std::string text, readFile(path));
  return parse(text, path, n);
}

Expected<Inputs> readInputs(const std::string& dir) {
  Inputs in;
  const std::string obj = dir + "/3dobjs/base.obj.gz";
  MOJO_ASSIGN_OR_RETURN(std::string obj_text, readFile(obj));
  MOJO_ASSIGN_OR_RETURN(in.mesh, parseMakeHumanObj(obj_text, obj));
  const int V = static_cast<int>(in.mesh.vertices.size());
  const std::string groups_path = dir + "/mesh_metadata/basemesh_vertex_groups.json";
  MOJO_ASSIGN_OR_RETURN(std::string groups_text, readFile(groups_path));
  MOJO_ASSIGN_OR_RETURN(MakeHumanVertexGroups groups,
                        parseMakeHumanVertexGroups(groups_text, groups_path));
  auto body = groups.find("body");
  if (body == groups.end() || body->second.size() != 1 || body->second[0].first != 0 ||
      body->second[0].second >= V)
    return Error(groups_path + ": expected one 'body' range starting at vertex 0");
  in.body_vertices = body->second[0].second + 1;
  const std::string skel_path = dir + "/rigs/default/default.mhskel";
  MOJO_ASSIGN_OR_RETURN(in.skeleton,
                        readParsed<MakeHumanSkeleton>(skel_path, parseMakeHumanSkeleton, V));
  std::string weights_path = dir + "/rigs/default/default_weights.mhw.gz";
  if (!fs::exists(weights_path)) weights_path = dir + "/rigs/default/default_weights.mhw";
  MOJO_ASSIGN_OR_RETURN(in.weights,
                        readParsed<MakeHumanWeights>(weights_path, parseMakeHumanWeights, V));
  // Targets: every *.target(.gz) under targets/, sorted by path for a deterministic build.
  const fs::path root = fs::path(dir) / "targets";
  std::error_code ec;
  if (!fs::is_directory(root, ec)) return Error(root.string() + ": no targets folder");
  std::vector<std::string> files;
  for (auto it = fs::recursive_directory_iterator(root, ec); !ec && it != fs::end(it);
       it.increment(ec)) {
    const std::string p = it->path().string();
    if (it->is_regular_file() && (p.size() > 7 && (p.rfind(".target") == p.size() - 7 ||
                                                   p.rfind(".target.gz") == p.size() - 10)))
      files.push_back(p);
  }
  if (ec) return Error(root.string() + ": " + ec.message());
  std::sort(files.begin(), files.end());
  for (const std::string& f : files) {
    MOJO_ASSIGN_OR_RETURN(std::string text, readFile(f));
    MOJO_ASSIGN_OR_RETURN(MakeHumanTarget t, parseMakeHumanTarget(text, f, V));
    t.name = fs::relative(f, root).string();
    in.targets.push_back(std::move(t));
  }
  if (in.targets.empty()) return Error(root.string() + ": no .target files");
  return in;
}

// its nearest driving ancestor) for the skinning weights.
struct JointRig {
  std::vector<LinearPoint> joint_points;  // [J], over the full mesh's vertices
  std::map<std::string, int> bone_joint;  // rig bone -> joint
};

Expected<JointRig> mapJointsToRig(const Inputs& in, const std::string& dir, int J) {
  const std::vector<JointDrivers> drivers = jointDrivers();
  JointRig rig;
  rig.joint_points.resize(J);
  std::map<std::string, int> driven;  // driver bone -> joint
  for (int j = 0; j < J; ++j) {
    int heads = 0;
    for (const std::string& bone : drivers[j].drivers) {
      const int b = in.skeleton.findBone(bone);
      if (b < 0) return Error(dir + "/rigs/default/default.mhskel: no bone '" + bone + "'");
      driven[bone] = j;
      if (bone == "root") continue;  // the pelvis sits at spine05's head, not root's
      ++heads;
    }
    for (const std::string& bone : drivers[j].drivers) {
      if (bone == "root") continue;
      const auto& ids = in.skeleton.joints.at(in.skeleton.bones[in.skeleton.findBone(bone)].head);
      for (int v : ids) rig.joint_points[j].emplace_back(v, 1.0 / (heads * ids.size()));
    }
  }
  for (const auto& bone : in.skeleton.bones) {
    std::string b = bone.name;
    while (!driven.count(b)) {
      b = in.skeleton.bones[in.skeleton.findBone(b)].parent;
      if (b.empty())
        return Error("makehuman build: bone '" + bone.name + "' has no driving ancestor");
    }
    rig.bone_joint[bone.name] = driven[b];
  }
  return rig;
}

// Skinning weights [V, J] row-major: the rig's weights merged per joint over the body vertices,
// normalised, tiny weights (<= 1e-4) dropped.
Expected<std::vector<double>> skinningWeights(const Inputs& in,
                                              const std::map<std::string, int>& bone_joint,
                                              const std::string& dir, int V, int J) {
  std::vector<double> weights(static_cast<std::size_t>(V) * J, 0.0);
  for (const auto& [bone, list] : in.weights) {
    auto it = bone_joint.find(bone);
    if (it == bone_joint.end())
      return Error(dir + "/rigs/default: the weights name bone '" + bone +
                   "', which the skeleton lacks");
    for (const auto& [v, w] : list) {
      if (v < V) weights[static_cast<std::size_t>(v) * J + it->second] += w;
    }
  }
  for (int v = 0; v < V; ++v) {
    double* row = weights.data() + static_cast<std::size_t>(v) * J;
    double sum = 0;
    for (int j = 0; j < J; ++j) sum += row[j];
    if (sum <= 0) {
      row[0] = 1;  // MakeHuman gives unweighted vertices to the root
      continue;
    }
    double kept = 0;
    for (int j = 0; j < J; ++j) {
      row[j] /= sum;
      if (row[j] <= 1e-4) row[j] = 0;
      kept += row[j];
    }
    for (int j = 0; j < J; ++j) row[j] /= kept;
  }
  return weights;
}
// Faces and UVs: body quads split along their 0-2 diagonal; UVs per corner kept.
Status appendBodyFaces(const Inputs& in, const std::string& dir, int V, BodyModelArrays* a) {
  for (std::size_t f = 0; f < in.mesh.faces.size(); ++f) {
    const auto& q = in.mesh.faces[f];
    const auto& t = in.mesh.uv_faces[f];
    if (*std::max_element(q.begin(), q.end()) >= V) continue;
    if (*std::min_element(q.begin(), q.end()) < 0 || *std::min_element(t.begin(), t.end()) < 0)
      return Error(dir + "/3dobjs/base.obj.gz: a body face has no texture coordinates");
    for (std::size_t c = 1; c + 1 < q.size(); ++c) {
      for (std::size_t k : {std::size_t(0), c, c + 1}) {
        a->faces.push_back(q[k]);
        a->uv_faces.push_back(t[k]);
      }
    }
  }
  for (const auto& uv : in.mesh.uvs) a->uvs.push_back(uv.x()), a->uvs.push_back(uv.y());
  return Status();
}

// The shape space into the model's arrays: template [3V], shapedirs [3V, S] row-major.
void storeShapeSpace(const ShapeSpace& sp, int V, BodyModelArrays* a) {
  const int S = static_cast<int>(sp.dirs.cols());
  a->v_template.assign(sp.mean.data(), sp.mean.data() + 3 * V);
  a->shapedirs.resize(static_cast<std::size_t>(3) * V * S);
  for (int r = 0; r < 3 * V; ++r) {
    for (int s = 0; s < S; ++s) a->shapedirs[static_cast<std::size_t>(r) * S + s] = sp.dirs(r, s);
  }
}

// The lines `mojo body build` prints.
std::vector<std::string> buildReport(const MakeHumanBody& out, const MakeHumanBuildOptions& options,
                                     int T_all) {
  const MakeHumanBuildStats& st = out.stats;
  const BodyModelArrays& a = out.arrays;
  const int V = a.num_vertices, J = a.num_joints, S = a.num_shapes;
  const int N = options.samples, C = options.check_samples, T = st.targets_used;
  std::vector<std::string> report;
  auto mm = [](double m) {
    char b[32];
    std::snprintf(b, sizeof b, "%.2f", m * 1000);
    return std::string(b);
  };
  char line[256];
  std::snprintf(line, sizeof line, "%d vertices, %zu triangles, %d joints, %d shape components", V,
                a.faces.size() / 3, J, S);
  report.push_back(line);
  std::snprintf(line, sizeof line,
                "%d adult phenotypes sampled (%.0f-%.0f years), %d of %d targets used", N,
                options.population.min_age_years, options.population.max_age_years, T, T_all);
  report.push_back(line);
  std::snprintf(line, sizeof line,
                "variance explained: %.2f %% (1 component), %.2f %% (%d), %.3f %% (%d)",
                100 * st.variance_explained[0], 100 * st.variance_explained[std::min(S, 10) - 1],
                std::min(S, 10), 100 * st.variance_explained.back(), S);
  report.push_back(line);
  std::snprintf(line, sizeof line,
                "stature: mean %.3f m; component 1 at -3 / +3 SD: %.3f / %.3f m; population p1-p99 "
                "%.3f-%.3f m",
                st.mean_stature, st.stature_minus3[0], st.stature_plus3[0],
                st.population_stature_p1, st.population_stature_p99);
  report.push_back(line);
  report.push_back("joint regressor (" + std::to_string(options.regressor_vertices) +
                   " vertices a joint): RMS over the shape space " +
                   mm(st.regressor_rms_shape_space) + " mm (worst joint " +
                   mm(st.regressor_max_shape_space) + " mm); on " + std::to_string(C) +
                   " held-out phenotypes mean " + mm(st.regressor_mean_phenotypes) + " mm, max " +
                   mm(st.regressor_max_phenotypes) + " mm (" + st.regressor_worst_joint + ")");
  return report;
}

}  // namespace

const std::vector<std::string>& smplhJointNames() {
  static const std::vector<std::string> kNames = [] {
    std::vector<std::string> n = smplBodyJointNames();
    for (const char* side : {"left", "right"}) {
      for (const char* f : {"index", "middle", "pinky", "ring", "thumb"}) {
        for (int k = 1; k <= 3; ++k) n.push_back(std::string(side) + "_" + f + std::to_string(k));
      }
    }
    return n;
  }();
  return kNames;
}

const std::vector<int>& smplhParents() {
  static const std::vector<int> kParents = [] {
    std::vector<int> p = smplBodyParents();
    for (int wrist : {20, 21}) {
      for (int f = 0; f < 5; ++f) {
        const int first = static_cast<int>(p.size());
        p.push_back(wrist), p.push_back(first), p.push_back(first + 1);
      }
    }
    return p;
  }();
  return kParents;
}

const OptionTable<MakeHumanBuildOptions>& makeHumanBuildOptionTable() {
  static const OptionTable<MakeHumanBuildOptions> table = [] {
    using O = MakeHumanBuildOptions;
    OptionTable<O> t("makehuman build");
    t.integer("num_shapes", &O::num_shapes, 1, 64, "N", "shape components kept").withFlag("shapes");
    t.integer("samples", &O::samples, 100, 1000000, "N",
              "adult phenotypes sampled for the shape PCA");
    t.integer("check_samples", &O::check_samples, 1, 100000, "N",
              "further phenotypes to measure the joint regressor on");
    t.integer("seed", &O::seed, "N", "phenotype sampling seed");
    t.integer("regressor_vertices", &O::regressor_vertices, 4, 512, "N",
              "body vertices per joint in the joint regressor");
    t.number("regressor_ridge", &O::regressor_ridge, 0, 1e6, "W",
             "pull of the regressor towards equal weights, m^2");
    return t;
  }();
  return table;
}

Status MakeHumanBuildOptions::validate() const {
  MOJO_RETURN_IF_ERROR(makeHumanBuildOptionTable().checkRanges(*this));
  return population.validate();
}

Expected<MakeHumanBody> buildMakeHumanBody(const std::string& dir,
                                           const MakeHumanBuildOptions& options) {
  MOJO_RETURN_IF_ERROR(options.validate());
  MOJO_ASSIGN_OR_RETURN(Inputs in, readInputs(dir));
  const int V = in.body_vertices, S = options.num_shapes;
  const int N = options.samples, C = options.check_samples;
  const int J = static_cast<int>(smplhJointNames().size());
  const int T_all = static_cast<int>(in.targets.size());

  MOJO_ASSIGN_OR_RETURN(JointRig rig, mapJointsToRig(in, dir, J));
  MOJO_ASSIGN_OR_RETURN(PhenotypeSamples samples, samplePhenotypes(in, options));
  const TargetBasis basis = targetBasis(in, rig.joint_points, samples.used, V);
  MOJO_ASSIGN_OR_RETURN(ShapeSpace space, shapeSpacePca(samples, basis, N, S));
  groundAndOrientComponents(&space, V, J);

  MakeHumanBody out;
  MakeHumanBuildStats& st = out.stats;
  st.targets_used = static_cast<int>(samples.used.size());
  measureShapeSpace(space, basis, V, N, &st);
  MOJO_ASSIGN_OR_RETURN(std::vector<double> weights,
                        skinningWeights(in, rig.bone_joint, dir, V, J));
  MOJO_ASSIGN_OR_RETURN(std::vector<double> regressor,
                        jointRegressor(space, weights, options, V, J, &st));
  measureRegressorOnHeldOut(regressor, samples, basis, N, C, V, J, &st);

  BodyModelArrays& a = out.arrays;
  MOJO_RETURN_IF_ERROR(appendBodyFaces(in, dir, V, &a));
  a.kind = BodyKind::kMakeHuman;
  a.name = "mojo-makehuman";
  a.num_vertices = V;
  a.num_joints = J;
  a.num_shapes = S;
  storeShapeSpace(space, V, &a);
  a.j_regressor = std::move(regressor);
  a.weights = std::move(weights);
  a.parents = smplhParents();
  a.joint_names = smplhJointNames();
  out.report = buildReport(out, options, T_all);
  return out;
}

}  // namespace mojo::engine
