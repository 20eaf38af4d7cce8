// `mojo body info MODEL` and `mojo body export MODEL --out x.obj`: look at a body model and its
// markers (SMPL, SMPL-H, SMPL-X .npz files of the user's, or the built-in body).
#include <cstdio>
#include <sstream>

#include "app/cli/command_line.h"
#include "app/cli/commands.h"
#include "engine/body/body_model_file.h"
#include "engine/body/builtin_body.h"
#include "engine/body/makehuman_body.h"
#include "engine/body/marker_layout.h"
#include "engine/body/marker_transfer.h"
#include "engine/export/obj_mesh.h"
#include "engine/io/file_io.h"
#include "engine/io/text_parser.h"

namespace mojo::app {
namespace {

using engine::Error;
using engine::Expected;

Expected<std::vector<double>> parseList(const std::string& text, const std::string& what) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    double v = 0;
    if (!engine::parseDouble(engine::trim(item), &v))
      return Error(what + ": '" + item + "' is not a number");
    out.push_back(v);
  }
  return out;
}

// "left_elbow=0,0,-1.5;right_knee=1.2,0,0" (axis-angle, radians) into the pose.
engine::Status applyPoseSpec(const engine::BodyModel& model, const std::string& spec, bool degrees,
                             engine::BodyPose* pose) {
  std::stringstream ss(spec);
  std::string item;
  while (std::getline(ss, item, ';')) {
    if (engine::trim(item).empty()) continue;
    std::size_t eq = item.find('=');
    if (eq == std::string::npos) return Error("--pose: expected JOINT=x,y,z, found '" + item + "'");
    std::string joint(engine::trim(std::string_view(item).substr(0, eq)));
    const auto& names = model.arrays().joint_names;
    int j = -1;
    for (std::size_t k = 0; k < names.size(); ++k) {
      if (names[k] == joint) j = static_cast<int>(k);
    }
    if (j < 0) {
      std::string all;
      for (const auto& n : names) all += (all.empty() ? "" : ", ") + n;
      return Error("--pose: the model has no joint '" + joint + "' (joints: " + all + ")");
    }
    MOJO_ASSIGN_OR_RETURN(auto v, parseList(item.substr(eq + 1), "--pose " + joint));
    if (v.size() != 3) return Error("--pose " + joint + ": expected 3 axis-angle values");
    for (int k = 0; k < 3; ++k)
      pose->axis_angles[3 * j + k] = v[k] * (degrees ? 3.14159265358979323846 / 180 : 1.0);
  }
  return engine::Status::Ok();
}

const CommandFailure fail{"body"};

// The OBJ of mojo body export.
struct BodyExportOptions {
  double marker_radius = 0.012;  // metres
};

const engine::OptionTable<BodyExportOptions>& bodyExportOptionTable() {
  static const engine::OptionTable<BodyExportOptions> table = [] {
    engine::OptionTable<BodyExportOptions> t;
    t.number("marker_radius", &BodyExportOptions::marker_radius, 1e-6, 1, "M",
             "sphere radius in metres");
    return t;
  }();
  return table;
}

// --max-shapes of the body model's loading.
engine::Expected<engine::BodyModelLoadOptions> readLoadOptions(const CommandLine& cl) {
  engine::BodyModelLoadOptions options;
  MOJO_RETURN_IF_ERROR(applyOptions(cl, engine::bodyModelLoadOptionTable(), &options));
  MOJO_RETURN_IF_ERROR(options.validate());
  return options;
}

int runBodyInfo(const std::vector<std::string>& args) {
  CommandLine cl(
      "mojo body info [options] MODEL.npz",
      "Summarises a body model file: kind, vertices, faces, joints with their parents,\n"
      "shape directions, pose correctives, hand PCA and the rest-pose stature.",
      joinSpecs({optionSpecs(engine::bodyModelLoadOptionTable()),
                 {{"joints", "", "list every joint with its parent and rest position", ""}}}));
  if (auto st = cl.parse(args); !st.ok()) return fail(st.error().message(), 2);
  if (cl.helpRequested()) return std::printf("%s", cl.helpText().c_str()), 0;
  if (cl.positional().size() != 1)
    return fail("expected one model file (see mojo body info --help)", 2);
  auto options = readLoadOptions(cl);
  if (!options.ok()) return fail(options.error().message(), 2);
  auto model = engine::loadBodyModel(cl.positional()[0], *options);
  if (!model.ok()) return fail(model.error().message());
  const auto& a = model->arrays();
  double lo = 1e9, hi = -1e9;
  for (int v = 0; v < model->numVertices(); ++v)
    lo = std::min(lo, a.v_template[3 * v + 1]), hi = std::max(hi, a.v_template[3 * v + 1]);
  std::printf("%s\n", cl.positional()[0].c_str());
  std::printf("  kind       %s\n", engine::bodyKindName(model->kind()));
  std::printf("  mesh       %d vertices, %d triangles\n", model->numVertices(), model->numFaces());
  std::printf("  joints     %d\n", model->numJoints());
  std::printf("  shapes     %d directions\n", model->numShapes());
  std::printf("  correctives %s\n", model->hasPoseCorrectives() ? "yes (posedirs)" : "no");
  std::printf(
      "  hands      %s\n",
      model->hasHandPca()
          ? (std::to_string(model->handPcaComponents()) + " PCA components per hand").c_str()
          : "no hand PCA");
  std::printf("  stature    %.3f m (template, along +Y)\n", hi - lo);
  if (cl.has("joints")) {
    auto rest = model->restJoints({});
    for (int j = 0; j < model->numJoints(); ++j) {
      std::printf("  %3d %-18s parent %3d  (%.3f, %.3f, %.3f)\n", j, a.joint_names[j].c_str(),
                  a.parents[j], rest[j].x(), rest[j].y(), rest[j].z());
    }
  }
  return 0;
}

int runBodyExport(const std::vector<std::string>& args) {
  CommandLine cl(
      "mojo body export [options] MODEL.npz --out FILE.obj",
      "Writes the posed body as an OBJ mesh (metres, Y up), with the markers of a layout\n"
      "as small spheres in a second object, to look at in any mesh viewer.",
      joinSpecs(
          {{{"out", "FILE", "the OBJ to write (atomically)", ""},
            {"betas", "B1,B2,...", "shape coefficients", ""},
            {"pose", "SPEC",
             "joint rotations, 'left_elbow=0,0,-1.5;right_knee=1,0,0' (axis-angle, radians)", ""},
            {"degrees", "", "--pose angles are degrees", ""},
            {"markers", "LAYOUT.json", "marker layout (MoSh JSON) to show as spheres", ""}},
           optionSpecs(bodyExportOptionTable()),
           optionSpecs(engine::bodyModelLoadOptionTable())}));
  if (auto st = cl.parse(args); !st.ok()) return fail(st.error().message(), 2);
  if (cl.helpRequested()) return std::printf("%s", cl.helpText().c_str()), 0;
  if (cl.positional().size() != 1 || !cl.has("out"))
    return fail("expected MODEL and --out FILE.obj (see --help)", 2);
  auto options = readLoadOptions(cl);
  if (!options.ok()) return fail(options.error().message(), 2);
  BodyExportOptions shown;
  if (auto st = applyOptions(cl, bodyExportOptionTable(), &shown); !st.ok())
    return fail(st.error().message(), 2);
  if (auto st = bodyExportOptionTable().checkRanges(shown); !st.ok())
    return fail(st.error().message(), 2);
  auto model = engine::loadBodyModel(cl.positional()[0], *options);
  if (!model.ok()) return fail(model.error().message());
  engine::BodyPose pose = model->restPose();
  if (cl.has("betas")) {
    auto betas = parseList(cl.get("betas"), "--betas");
    if (!betas.ok()) return fail(betas.error().message(), 2);
    if (static_cast<int>(betas->size()) > model->numShapes()) {
      return fail("--betas: " + std::to_string(betas->size()) + " values, the model has " +
                      std::to_string(model->numShapes()) + " shape directions",
                  2);
    }
    std::copy(betas->begin(), betas->end(), pose.betas.begin());
  }
  if (auto st = applyPoseSpec(*model, cl.get("pose"), cl.has("degrees"), &pose); !st.ok())
    return fail(st.error().message(), 2);
  auto out = model->evaluate(pose);
  if (!out.ok()) return fail(out.error().message());
  std::vector<engine::ObjObject> objects(1);
  objects[0].name = "body";
  objects[0].mesh.vertices = out->vertices;
  const auto& f = model->arrays().faces;
  for (std::size_t i = 0; i + 2 < f.size(); i += 3)
    objects[0].mesh.faces.emplace_back(f[i], f[i + 1], f[i + 2]);
  if (cl.has("markers")) {
    auto layout = engine::loadMarkerLayout(cl.get("markers"));
    if (!layout.ok()) return fail(layout.error().message());
    if (auto st = layout->validateFor(*model); !st.ok()) return fail(st.error().message());
    engine::ObjObject markers;
    markers.name = "markers_" + layout->name;
    for (int m = 0; m < layout->size(); ++m) {
      auto sphere =
          engine::makeSphere(out->vertices[layout->vertex_ids[m]], shown.marker_radius, 1);
      int base = static_cast<int>(markers.mesh.vertices.size());
      markers.mesh.vertices.insert(markers.mesh.vertices.end(), sphere.vertices.begin(),
                                   sphere.vertices.end());
      for (auto t : sphere.faces) markers.mesh.faces.push_back(t + Eigen::Vector3i::Constant(base));
    }
    objects.push_back(markers);
  }
  if (auto st = engine::writeObj(objects, cl.get("out")); !st.ok())
    return fail(st.error().message());
  std::printf("wrote %s (%d vertices%s)\n", cl.get("out").c_str(), model->numVertices(),
              objects.size() > 1 ? ", markers as spheres in object 2" : "");
  return 0;
}

int runBodyLayout(const std::vector<std::string>& args) {
  CommandLine cl(
      "mojo body layout [options] LAYOUT.json",
      "Reads a MoSh/SOMA marker layout, checks it (against a body model with --model),\n"
      "lists its markers, and writes it in MOJO Studio's layout format with --out.",
      {{"model", "MODEL.npz", "check every vertex id against this body model", ""},
       {"name", "NAME", "layout name to store (default: from the file)", ""},
       {"surface", "TYPE", "surface_model_type to store (smplx, smpl, mojo-builtin)", ""},
       {"out", "FILE", "write the layout here (atomically)", ""}});
  if (auto st = cl.parse(args); !st.ok()) return fail(st.error().message(), 2);
  if (cl.helpRequested()) return std::printf("%s", cl.helpText().c_str()), 0;
  if (cl.positional().size() != 1) return fail("expected one layout file (see --help)", 2);
  auto layout = engine::loadMarkerLayout(cl.positional()[0]);
  if (!layout.ok()) return fail(layout.error().message());
  if (cl.has("name")) layout->name = cl.get("name");
  if (cl.has("surface")) layout->surface_model_type = cl.get("surface");
  if (cl.has("model")) {
    auto model = engine::loadBodyModel(cl.get("model"));
    if (!model.ok()) return fail(model.error().message());
    if (auto st = layout->validateFor(*model); !st.ok()) return fail(st.error().message());
  }
  std::printf("%s: %d markers on '%s'\n ", layout->name.c_str(), layout->size(),
              layout->surface_model_type.c_str());
  for (int m = 0; m < layout->size(); ++m)
    std::printf(" %s=%d", layout->names[m].c_str(), layout->vertex_ids[m]);
  std::printf("\n");
  if (cl.has("out")) {
    if (auto st = engine::saveMarkerLayout(*layout, cl.get("out")); !st.ok())
      return fail(st.error().message());
    std::printf("wrote %s\n", cl.get("out").c_str());
  }
  return 0;
}

// Writes the model and its marker layouts (BODY_CMU41.json, BODY_SSM2_67.json beside it or in
// markers_dir), then the report.
int writeBuiltBody(const engine::BodyModelArrays& arrays,
                   const std::vector<const engine::MarkerLayout*>& layouts,
                   const std::vector<std::string>& report, const std::string& out,
                   const std::string& dir, bool force) {
  auto model = engine::BodyModel::fromArrays(arrays);
  if (!model.ok())
    return fail("internal: the generated body is invalid: " + model.error().message());
  std::string stem = out.size() > 4 && out.compare(out.size() - 4, 4, ".npz") == 0
                         ? out.substr(0, out.size() - 4)
                         : out;
  std::string base =
      stem.substr(stem.find_last_of('/') == std::string::npos ? 0 : stem.find_last_of('/') + 1);
  std::string prefix = dir.empty() ? stem : dir + "/" + base;
  for (const engine::MarkerLayout* layout : layouts) {  // nothing is written if one exists
    if (auto why = refuseExistingOutput(prefix + "_" + layout->name + ".json", force); !why.empty())
      return fail(why, 2);
  }
  if (auto st = engine::saveBodyModel(*model, out, true); !st.ok())
    return fail(st.error().message());
  for (const engine::MarkerLayout* layout : layouts) {
    if (auto st = layout->validateFor(*model); !st.ok()) return fail(st.error().message());
    std::string path = prefix + "_" + layout->name + ".json";
    if (auto st = engine::saveMarkerLayout(*layout, path); !st.ok())
      return fail(st.error().message());
    std::printf("wrote %s\n", path.c_str());
  }
  for (const auto& line : report) std::printf("  %s\n", line.c_str());
  std::printf("wrote %s\n", out.c_str());
  return 0;
}

// The options of the MakeHuman conversion and of the built-in body on the command line, each help
// starting with the body it is for.
const std::vector<std::string> kMakeHumanFlags = {"num_shapes", "samples", "seed",
                                                  "regressor_vertices"};
const std::vector<std::string> kBuiltinFlags = {"grid", "smoothing_iterations"};

std::vector<OptionSpec> prefixed(std::vector<OptionSpec> specs, const std::string& prefix) {
  for (auto& s : specs) s.help = prefix + s.help;
  return specs;
}

CommandLine bodyBuildCommandLine() {
  return CommandLine(
      "mojo body build [options] --out BODY.npz",
      "Generates a body model in the SMPL npz layout and its CMU-41 and SSM2-67 marker\n"
      "layouts beside it (BODY_CMU41.json, BODY_SSM2_67.json, or in --markers-dir):\n"
      "with --makehuman DIR, the CC0 MakeHuman hm08 body converted from DIR (the\n"
      "makehuman_cc0 folder: mesh, macro targets, default rig and weights); otherwise the\n"
      "implicit built-in body (deterministic either way).",
      joinSpecs(
          {{{"out", "FILE", "the body model to write (deflate npz, atomically)", ""},
            forceOption(),
            {"markers-dir", "DIR", "folder for the two marker layouts (default: beside --out)", ""},
            {"makehuman", "DIR", "convert the MakeHuman data in DIR", ""},
            {"markers-from", "MESH.obj",
             "MakeHuman: transfer the CMU-41 and SSM2-67 layouts from this SMPL-X rest mesh\n"
             "(e.g. ../shared/reference/smpl-template-meshes/human_neutral.obj) and\n"
             "assets/markers/smplx_*.json; without it no layouts are written",
             ""}},
           prefixed(optionSpecs(engine::makeHumanBuildOptionTable(), kMakeHumanFlags),
                    "MakeHuman: "),
           prefixed(optionSpecs(engine::builtinBodyOptionTable(), kBuiltinFlags), "built-in: ")}));
}

// --shapes, --samples, --seed and --regressor-vertices of the MakeHuman conversion.
engine::Expected<engine::MakeHumanBuildOptions> readMakeHumanOptions(const CommandLine& cl) {
  engine::MakeHumanBuildOptions options;
  MOJO_RETURN_IF_ERROR(
      applyOptions(cl, engine::makeHumanBuildOptionTable(), &options, kMakeHumanFlags));
  if (auto st = options.validate(); !st.ok()) return st.error();
  return options;
}

// The SMPL-X layout `name` (assets/markers/smplx_NAME.json) moved onto `model` from the SMPL-X
// rest mesh `mesh` (--markers-from); `report` gets a line with the residuals in mm.
int transferLayout(const CommandLine& cl, const engine::TriangleMesh& mesh, const char* name,
                   const engine::BodyModel& model, std::vector<std::string>* report,
                   std::vector<engine::MarkerLayout>* layouts) {
  auto src =
      engine::loadMarkerLayout(std::string(MOJO_ASSETS_DIR) + "/markers/smplx_" + name + ".json");
  if (!src.ok()) return fail(src.error().message());
  auto moved = engine::transferMarkers(mesh.vertices, *src, model);
  if (!moved.ok()) return fail(cl.get("markers-from") + ": " + moved.error().message());
  moved->layout.name = name;
  double mean = 0, worst = 0;  // metres
  std::string worst_name;
  for (int m = 0; m < moved->layout.size(); ++m) {
    mean += moved->residuals[m] / moved->layout.size();
    if (moved->residuals[m] > worst)
      worst = moved->residuals[m], worst_name = moved->layout.names[m];
  }
  char line[200];
  std::snprintf(line, sizeof line,
                "%s markers from %s: alignment RMS %.1f mm, marker residuals mean %.1f mm, "
                "max %.1f mm (%s)",
                name, engine::baseNameWithoutGz(cl.get("markers-from")).c_str(),
                1000 * moved->icp_rms, 1000 * mean, 1000 * worst, worst_name.c_str());
  report->push_back(line);
  layouts->push_back(std::move(moved->layout));
  return 0;
}

// --makehuman DIR: the MakeHuman body converted, with --markers-from its two layouts.
int buildMakeHuman(const CommandLine& cl) {
  auto options = readMakeHumanOptions(cl);
  if (!options.ok()) return fail(options.error().message(), 2);
  auto body = engine::buildMakeHumanBody(cl.get("makehuman"), *options);
  if (!body.ok()) return fail(body.error().message());
  std::vector<engine::MarkerLayout> layouts;
  if (cl.has("markers-from")) {
    auto model = engine::BodyModel::fromArrays(body->arrays);
    if (!model.ok())
      return fail("internal: the converted body is invalid: " + model.error().message());
    auto mesh = engine::readObj(cl.get("markers-from"));
    if (!mesh.ok()) return fail(mesh.error().message());
    for (const char* name : {"CMU41", "SSM2_67"}) {
      if (int rc = transferLayout(cl, *mesh, name, *model, &body->report, &layouts)) return rc;
    }
  }
  std::vector<const engine::MarkerLayout*> pointers;
  for (const auto& l : layouts) pointers.push_back(&l);
  return writeBuiltBody(body->arrays, pointers, body->report, cl.get("out"), cl.get("markers-dir"),
                        cl.has("force"));
}

// The implicit built-in body of --grid and --smoothing, with its two layouts.
int buildBuiltin(const CommandLine& cl) {
  engine::BuiltinBodyOptions options;
  if (auto st = applyOptions(cl, engine::builtinBodyOptionTable(), &options, kBuiltinFlags);
      !st.ok())
    return fail(st.error().message(), 2);
  if (auto st = options.validate(); !st.ok()) return fail(st.error().message(), 2);
  auto body = engine::buildBuiltinBody(options);
  if (!body.ok()) return fail(body.error().message());
  return writeBuiltBody(body->arrays, {&body->cmu41, &body->ssm2_67}, body->report, cl.get("out"),
                        cl.get("markers-dir"), cl.has("force"));
}

int runBodyBuild(const std::vector<std::string>& args) {
  CommandLine cl = bodyBuildCommandLine();
  if (auto st = cl.parse(args); !st.ok()) return fail(st.error().message(), 2);
  if (cl.helpRequested()) return std::printf("%s", cl.helpText().c_str()), 0;
  if (!cl.has("out") || !cl.positional().empty())
    return fail("expected --out BODY.npz (see --help)", 2);
  if (auto why = refuseExistingOutput(cl.get("out"), cl.has("force")); !why.empty())
    return fail(why, 2);
  return cl.has("makehuman") ? buildMakeHuman(cl) : buildBuiltin(cl);
}

}  // namespace

int runBodyCommand(const std::vector<std::string>& args) {
  const char* usage =
      "usage: mojo body SUBCOMMAND [options]\n\n"
      "  info MODEL.npz            summarise a body model file\n"
      "  export MODEL.npz --out X  write the posed body (and markers) as OBJ\n"
      "  layout LAYOUT.json        check, list and convert a marker layout\n"
      "  build --out BODY.npz      generate the built-in open body model and its markers\n\n"
      "'mojo body SUBCOMMAND --help' describes each.\n";
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    std::printf("%s", usage);
    return args.empty() ? 2 : 0;
  }
  std::vector<std::string> rest(args.begin() + 1, args.end());
  if (args[0] == "info") return runBodyInfo(rest);
  if (args[0] == "export") return runBodyExport(rest);
  if (args[0] == "layout") return runBodyLayout(rest);
  if (args[0] == "build") return runBodyBuild(rest);
  std::fprintf(stderr, "mojo body: unknown subcommand '%s'\n\n%s", args[0].c_str(), usage);
  return 2;
}

}  // namespace mojo::app
