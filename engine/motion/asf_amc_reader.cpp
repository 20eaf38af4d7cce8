#include "engine/motion/asf_amc_reader.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "engine/io/file_io.h"
#include "engine/io/text_parser.h"
#include "engine/motion/rotation.h"
#include "engine/motion/units.h"

namespace mojo::engine {
namespace {

constexpr std::size_t kMaxBones = 1000;

// Rotations about X, Y, Z applied in the listed order (static axes): R = R_n ... R_1.
Eigen::Matrix3d staticEuler(const std::vector<int>& axes, const double* angles_rad) {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  for (std::size_t i = 0; i < axes.size(); ++i) {
    r = Eigen::AngleAxisd(angles_rad[i], Eigen::Vector3d::Unit(axes[i])).toRotationMatrix() * r;
  }
  return r;
}

int axisOfLetter(char c) {
  c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return c == 'x' ? 0 : c == 'y' ? 1 : c == 'z' ? 2 : -1;
}

class AsfParser {
 public:
  AsfParser(const std::string& text, const std::string& name) : lines_(text), name_(name) {}

  Expected<AsfSkeleton> parse() {
    AsfSkeleton asf;
    double length_unit = 1.0;  // Acclaim: 1 unit = 1/length inch
    std::string section;
    std::vector<std::string_view> t;
    std::string_view line;
    bool in_bone = false;
    AsfBone bone;
    std::vector<double> root_axis_angles(3, 0.0);
    std::vector<int> root_axis_order = {0, 1, 2};
    std::vector<double> root_position(3, 0.0);
    std::map<std::string, int> bone_index;
    std::vector<std::pair<std::string, std::string>> links;  // (parent, child)
    std::vector<std::pair<Eigen::Vector3d, std::vector<int>>> bone_axes;
    bool saw_root = false, saw_bonedata = false;

    while (lines_.next(&line)) {
      long ln = lines_.lineNumber();
      splitWhitespace(line, &t);
      if (t.empty() || t[0][0] == '#') continue;
      if (t[0][0] == ':') {
        if (in_bone)
          return err(ln, "section " + quoteToken(t[0]) + " inside a bone (missing 'end')");
        section = toLower(t[0]);
        if (section == ":name" && t.size() > 1) asf.name = std::string(t[1]);
        if (section == ":root") saw_root = true;
        if (section == ":bonedata") saw_bonedata = true;
        if (section == ":units" && t.size() > 1) {
          // ":units" alone starts the block; some writers put one key on the same line.
          t.erase(t.begin());
        } else {
          continue;
        }
      }
      if (section == ":units") {
        if (t.size() < 2) return err(ln, "expected 'key value' in :units");
        std::string key = toLower(t[0]);
        if (key == "length") {
          if (!parseDouble(t[1], &length_unit) || length_unit <= 0) {
            return err(ln, "expected a positive number for :units length");
          }
        } else if (key == "angle") {
          std::string v = toLower(t[1]);
          if (v == "deg")
            asf.degrees = true;
          else if (v == "rad")
            asf.degrees = false;
          else
            return err(ln, "expected 'deg' or 'rad' for :units angle");
        }
      } else if (section == ":root") {
        std::string key = toLower(t[0]);
        if (key == "order") {
          for (std::size_t i = 1; i < t.size(); ++i) {
            std::string v = toLower(t[i]);
            if (v.size() != 2 || (v[0] != 't' && v[0] != 'r') || axisOfLetter(v[1]) < 0) {
              return err(ln, "root order: expected TX TY TZ RX RY RZ, found " + quoteToken(t[i]));
            }
            asf.root_order.push_back(v);
          }
        } else if (key == "axis") {
          if (t.size() < 2 || t[1].size() != 3) return err(ln, "root axis: expected e.g. XYZ");
          for (int i = 0; i < 3; ++i) root_axis_order[i] = axisOfLetter(t[1][i]);
          if (std::count(root_axis_order.begin(), root_axis_order.end(), -1)) {
            return err(ln, "root axis: expected three of X, Y, Z");
          }
        } else if (key == "position" || key == "orientation") {
          if (t.size() < 4) return err(ln, "root " + key + ": expected three numbers");
          auto& dst = key == "position" ? root_position : root_axis_angles;
          for (int i = 0; i < 3; ++i) {
            if (!parseDouble(t[i + 1], &dst[i]))
              return err(ln, "root " + key + ": bad number " + quoteToken(t[i + 1]));
          }
        }
      } else if (section == ":bonedata") {
        std::string key = toLower(t[0]);
        if (key == "begin") {
          if (in_bone) return err(ln, "'begin' inside a bone");
          in_bone = true;
          bone = AsfBone();
          bone_axes.push_back({Eigen::Vector3d::Zero(), {0, 1, 2}});
          continue;
        }
        if (!in_bone) {
          if (key == "limits" || t[0][0] == '(') continue;
          return err(ln, "expected 'begin' in :bonedata, found " + quoteToken(t[0]));
        }
        if (key == "end") {
          in_bone = false;
          if (bone.name.empty()) return err(ln, "bone without a name");
          if (bone_index.count(bone.name) || toLower(bone.name) == "root") {
            return err(ln, "bone name '" + bone.name + "' used twice");
          }
          if (asf.bones.size() >= kMaxBones) return err(ln, "too many bones");
          bone_index[bone.name] = static_cast<int>(asf.bones.size());
          asf.bones.push_back(bone);
        } else if (key == "name") {
          if (t.size() < 2) return err(ln, "bone name missing");
          bone.name = std::string(t[1]);
        } else if (key == "direction") {
          if (t.size() < 4) return err(ln, "direction: expected three numbers");
          for (int i = 0; i < 3; ++i) {
            if (!parseDouble(t[i + 1], &bone.direction[i]))
              return err(ln, "direction: bad number " + quoteToken(t[i + 1]));
          }
        } else if (key == "length") {
          if (t.size() < 2 || !parseDouble(t[1], &bone.length) || bone.length < 0) {
            return err(ln, "length: expected a non-negative number");
          }
        } else if (key == "axis") {
          if (t.size() < 5 || t[4].size() != 3) return err(ln, "axis: expected 'ax ay az XYZ'");
          for (int i = 0; i < 3; ++i) {
            if (!parseDouble(t[i + 1], &bone_axes.back().first[i]))
              return err(ln, "axis: bad number " + quoteToken(t[i + 1]));
            bone_axes.back().second[i] = axisOfLetter(t[4][i]);
            if (bone_axes.back().second[i] < 0) return err(ln, "axis order must use X, Y, Z");
          }
        } else if (key == "dof") {
          for (std::size_t i = 1; i < t.size(); ++i) {
            std::string v = toLower(t[i]);
            if (v != "rx" && v != "ry" && v != "rz" && v != "tx" && v != "ty" && v != "tz" &&
                v != "l") {
              return err(ln, "unknown dof " + quoteToken(t[i]) + " (expected rx ry rz tx ty tz l)");
            }
            bone.dofs.push_back(v);
          }
        }
        // id, limits, bodymass, cofmass: not needed.
      } else if (section == ":hierarchy") {
        std::string key = toLower(t[0]);
        if (key == "begin" || key == "end") continue;
        for (std::size_t i = 1; i < t.size(); ++i)
          links.emplace_back(std::string(t[0]), std::string(t[i]));
      }
    }
    if (in_bone) return err(lines_.lineNumber(), "unexpected end of file inside a bone");
    if (!saw_root || !saw_bonedata)
      return err(0, "not an ASF skeleton (missing :root or :bonedata)");
    if (asf.bones.empty()) return err(0, "the skeleton has no bones");
    if (asf.root_order.empty()) asf.root_order = {"tx", "ty", "tz", "rx", "ry", "rz"};

    const double deg = asf.degrees ? kDegToRad : 1.0;
    asf.metres_per_unit = 0.0254 / length_unit;
    for (std::size_t b = 0; b < asf.bones.size(); ++b) {
      AsfBone& bn = asf.bones[b];
      double n = bn.direction.norm();
      if (n < 1e-12 && bn.length > 0) return err(0, "bone '" + bn.name + "' has a zero direction");
      if (n > 0) bn.direction /= n;
      bn.length *= asf.metres_per_unit;
      double a[3] = {bone_axes[b].first[0] * deg, bone_axes[b].first[1] * deg,
                     bone_axes[b].first[2] * deg};
      // The axis angles are given as x y z; their order letters say in which order to apply them.
      std::vector<int> order = bone_axes[b].second;
      double ordered[3];
      for (int i = 0; i < 3; ++i) ordered[i] = a[order[i]];
      bn.axis = staticEuler(order, ordered);
    }
    {
      double a[3];
      for (int i = 0; i < 3; ++i) a[i] = root_axis_angles[root_axis_order[i]] * deg;
      asf.root_axis = staticEuler(root_axis_order, a);
      asf.root_position = Eigen::Vector3d(root_position[0], root_position[1], root_position[2]) *
                          asf.metres_per_unit;
    }
    // Hierarchy: parents by name; then reorder bones so parents come first.
    std::vector<int> parent(asf.bones.size(), -2);
    for (const auto& [p, c] : links) {
      auto ci = bone_index.find(c);
      if (ci == bone_index.end()) return err(0, ":hierarchy names unknown bone '" + c + "'");
      int pi = -1;
      if (toLower(p) != "root") {
        auto it = bone_index.find(p);
        if (it == bone_index.end()) return err(0, ":hierarchy names unknown bone '" + p + "'");
        pi = it->second;
      }
      if (parent[ci->second] != -2) return err(0, "bone '" + c + "' has two parents in :hierarchy");
      parent[ci->second] = pi;
    }
    std::vector<int> order;
    std::vector<int> placed(asf.bones.size(), -1);
    for (std::size_t pass = 0; pass <= asf.bones.size() && order.size() < asf.bones.size();
         ++pass) {
      for (std::size_t b = 0; b < asf.bones.size(); ++b) {
        if (placed[b] >= 0) continue;
        if (parent[b] == -2)
          return err(0, "bone '" + asf.bones[b].name + "' is missing from :hierarchy");
        if (parent[b] == -1 || placed[parent[b]] >= 0) {
          placed[b] = static_cast<int>(order.size());
          order.push_back(static_cast<int>(b));
        }
      }
    }
    if (order.size() < asf.bones.size()) return err(0, ":hierarchy has a cycle");
    std::vector<AsfBone> sorted;
    for (int b : order) {
      AsfBone bn = asf.bones[b];
      bn.parent = parent[b] < 0 ? -1 : placed[parent[b]];
      sorted.push_back(bn);
    }
    asf.bones = std::move(sorted);
    return asf;
  }

 private:
  Error err(long line, const std::string& what) const { return fileError(name_, line, what); }
  LineReader lines_;
  const std::string& name_;
};

// Builds the clip skeleton of an ASF: root, one joint per bone at the bone's start, end sites.
Skeleton clipSkeleton(const AsfSkeleton& asf, std::vector<int>* bone_joint) {
  Skeleton s;
  Joint root;
  root.name = "root";
  root.offset = asf.root_position;
  root.channels = {Channel::kXPosition, Channel::kYPosition, Channel::kZPosition,
                   Channel::kZRotation, Channel::kYRotation, Channel::kXRotation};
  s.addJoint(root);
  bone_joint->assign(asf.bones.size(), -1);
  std::vector<bool> has_child(asf.bones.size(), false);
  for (const AsfBone& b : asf.bones) {
    if (b.parent >= 0) has_child[b.parent] = true;
  }
  for (std::size_t i = 0; i < asf.bones.size(); ++i) {
    const AsfBone& b = asf.bones[i];
    Joint j;
    j.name = b.name;
    j.parent = b.parent < 0 ? 0 : (*bone_joint)[b.parent];
    j.offset = b.parent < 0
                   ? Eigen::Vector3d::Zero()
                   : Eigen::Vector3d(asf.bones[b.parent].direction * asf.bones[b.parent].length);
    j.channels = {Channel::kZRotation, Channel::kYRotation, Channel::kXRotation};
    (*bone_joint)[i] = s.addJoint(j);
  }
  // End sites after all joints keep parents-before-children.
  for (std::size_t i = 0; i < asf.bones.size(); ++i) {
    if (has_child[i]) continue;
    Joint e;
    e.name = asf.bones[i].name + "_end";
    e.parent = (*bone_joint)[i];
    e.offset = asf.bones[i].direction * asf.bones[i].length;
    e.end_site = true;
    s.addJoint(e);
  }
  return s;
}

}  // namespace

int AsfSkeleton::findBone(const std::string& n) const {
  for (std::size_t i = 0; i < bones.size(); ++i) {
    if (bones[i].name == n) return static_cast<int>(i);
  }
  return -1;
}

Expected<AsfSkeleton> parseAsf(const std::string& text, const std::string& name,
                               const MotionReadOptions& options) {
  MOJO_ASSIGN_OR_RETURN(AsfSkeleton asf, AsfParser(text, name).parse());
  if (options.units != "auto") {
    MOJO_ASSIGN_OR_RETURN(LengthUnit unit, parseLengthUnit(options.units));
    double k = unit.metres_per_unit / asf.metres_per_unit;
    for (AsfBone& b : asf.bones) b.length *= k;
    asf.root_position *= k;
    asf.metres_per_unit = unit.metres_per_unit;
  }
  return asf;
}

Expected<AsfSkeleton> readAsf(const std::string& path, const MotionReadOptions& options) {
  MOJO_ASSIGN_OR_RETURN(std::string text, readFile(path));
  return parseAsf(text, path, options);
}

Expected<Clip> parseAmc(const std::string& text, const std::string& name, const AsfSkeleton& asf,
                        const MotionReadOptions& options) {
  MOJO_RETURN_IF_ERROR(options.validate());
  auto err = [&](long line, const std::string& what) { return fileError(name, line, what); };
  Clip clip;
  std::vector<int> bone_joint;
  clip.skeleton = clipSkeleton(asf, &bone_joint);
  clip.up = UpAxis::kY;
  clip.fps = 120.0;
  clip.source.path = name;
  clip.source.format = "asf/amc";
  clip.source.header_fps = 0;
  clip.source.fps_origin = "the Acclaim default, 120";
  clip.source.unit_scale = asf.metres_per_unit;
  char unit_name[96];
  std::snprintf(unit_name, sizeof(unit_name), "ASF :units length (%.6g m per unit)",
                asf.metres_per_unit);
  clip.source.units = unit_name;

  std::map<std::string, int> bones;
  for (std::size_t i = 0; i < asf.bones.size(); ++i) bones[asf.bones[i].name] = static_cast<int>(i);
  const double deg = asf.degrees ? kDegToRad : 1.0;
  const int nj = clip.skeleton.numJoints();
  std::vector<Eigen::Matrix3d> axis_inv(asf.bones.size());
  for (std::size_t i = 0; i < asf.bones.size(); ++i) axis_inv[i] = asf.bones[i].axis.transpose();

  LineReader lines(text);
  std::string_view line;
  std::vector<std::string_view> t;
  long frame_number = -1;
  std::vector<bool> seen(asf.bones.size() + 1, false);
  auto finishFrame = [&](long ln) -> Status {
    if (frame_number < 0) return Status::Ok();
    if (!seen[asf.bones.size()])
      return err(ln, "frame " + std::to_string(frame_number) + " has no 'root' line");
    for (std::size_t b = 0; b < asf.bones.size(); ++b) {
      if (!seen[b] && !asf.bones[b].dofs.empty()) {
        return err(ln, "frame " + std::to_string(frame_number) + " lacks bone '" +
                           asf.bones[b].name + "'");
      }
    }
    return Status::Ok();
  };
  int frames = 0;
  while (lines.next(&line)) {
    long ln = lines.lineNumber();
    splitWhitespace(line, &t);
    if (t.empty() || t[0][0] == '#' || t[0][0] == ':') continue;
    long number = 0;
    if (t.size() == 1 && parseLong(t[0], &number)) {
      MOJO_RETURN_IF_ERROR(finishFrame(ln));
      if (frame_number >= 0 && number != frame_number + 1) {
        return err(ln, "frame number " + std::to_string(number) + " follows " +
                           std::to_string(frame_number));
      }
      if (frames >= options.max_frames) return err(ln, "more frames than the limit");
      frame_number = number;
      std::fill(seen.begin(), seen.end(), false);
      ++frames;
      clip.rotations.resize(static_cast<std::size_t>(frames) * nj, Eigen::Quaterniond::Identity());
      clip.translations.resize(static_cast<std::size_t>(frames) * nj);
      for (int j = 0; j < nj; ++j) clip.translation(frames - 1, j) = clip.skeleton.joint(j).offset;
      continue;
    }
    if (frame_number < 0) return err(ln, "expected a frame number before " + quoteToken(t[0]));
    std::string bone(t[0]);
    std::vector<double> v(t.size() - 1);
    for (std::size_t i = 1; i < t.size(); ++i) {
      if (!parseDouble(t[i], &v[i - 1])) {
        return err(ln, "bone '" + bone + "': value " + std::to_string(i) +
                           " is not a finite number: " + quoteToken(t[i]));
      }
      if (std::abs(v[i - 1]) > 1e6) {  // degrees or file units: no human take holds more
        return err(ln, "bone '" + bone + "': value " + std::to_string(i) + " is " +
                           quoteToken(t[i]) + ": expected at most 1e6 in size");
      }
    }
    const int f = frames - 1;
    if (bone == "root") {
      if (v.size() != asf.root_order.size()) {
        return err(ln, "root has " + std::to_string(v.size()) + " values, :root order lists " +
                           std::to_string(asf.root_order.size()));
      }
      Eigen::Vector3d pos = asf.root_position;
      std::vector<int> axes;
      std::vector<double> angles;
      for (std::size_t i = 0; i < v.size(); ++i) {
        int a = axisOfLetter(asf.root_order[i][1]);
        if (asf.root_order[i][0] == 't')
          pos[a] += v[i] * asf.metres_per_unit;
        else
          axes.push_back(a), angles.push_back(v[i] * deg);
      }
      Eigen::Matrix3d m = staticEuler(axes, angles.data());
      clip.translation(f, 0) = pos;
      clip.rotation(f, 0) =
          Eigen::Quaterniond(asf.root_axis * m * asf.root_axis.transpose()).normalized();
      seen[asf.bones.size()] = true;
      continue;
    }
    auto it = bones.find(bone);
    if (it == bones.end()) return err(ln, "unknown bone '" + bone + "' (not in the ASF skeleton)");
    const AsfBone& b = asf.bones[it->second];
    if (seen[it->second])
      return err(ln, "bone '" + bone + "' appears twice in frame " + std::to_string(frame_number));
    seen[it->second] = true;
    if (v.size() != b.dofs.size()) {
      return err(ln, "bone '" + bone + "' has " + std::to_string(v.size()) +
                         " values, its dof lists " + std::to_string(b.dofs.size()));
    }
    std::vector<int> axes;
    std::vector<double> angles;
    Eigen::Vector3d shift = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < v.size(); ++i) {
      const std::string& d = b.dofs[i];
      if (d[0] == 'r')
        axes.push_back(axisOfLetter(d[1])), angles.push_back(v[i] * deg);
      else if (d[0] == 't')
        shift[axisOfLetter(d[1])] += v[i] * asf.metres_per_unit;
      // 'l' (bone stretch) is ignored.
    }
    Eigen::Matrix3d m = staticEuler(axes, angles.data());
    int j = bone_joint[it->second];
    clip.rotation(f, j) = Eigen::Quaterniond(b.axis * m * axis_inv[it->second]).normalized();
    clip.translation(f, j) += shift;
  }
  MOJO_RETURN_IF_ERROR(finishFrame(lines.lineNumber()));
  if (frames == 0)
    return err(0, "no frames (expected lines with a frame number, then bone values)");
  return clip;
}

Expected<std::string> findAsfFor(const std::string& amc_path) {
  namespace fs = std::filesystem;
  fs::path amc(amc_path);
  std::string stem = baseNameWithoutGz(amc_path);
  if (stem.size() > 4) stem.resize(stem.size() - 4);  // ".amc"
  fs::path dir = amc.parent_path().empty() ? fs::path(".") : amc.parent_path();
  for (const char* ext : {".asf", ".asf.gz", ".ASF", ".ASF.gz"}) {
    fs::path p = dir / (stem + ext);
    if (fs::exists(p)) return p.string();
  }
  std::vector<std::string> found;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    std::string n = entry.path().filename().string();
    if (formatExtension(n) != "asf") continue;
    std::string s = baseNameWithoutGz(n);
    s.resize(s.size() - 4);
    if (startsWith(stem, s) && stem.size() > s.size() &&
        (stem[s.size()] == '_' || stem[s.size()] == '-')) {
      found.push_back(entry.path().string());
    }
  }
  if (found.size() == 1) return found[0];
  if (found.empty()) {
    return fileError(amc_path, 0,
                     "no ASF skeleton found beside it (expected " + stem +
                         ".asf or <prefix>.asf in " + dir.string() + "; pass --asf)");
  }
  std::sort(found.begin(), found.end());
  return fileError(amc_path, 0,
                   "several ASF skeletons match (" + found[0] + ", " + found[1] + "); pass --asf");
}

Expected<Clip> readAmc(const std::string& path, const MotionReadOptions& options) {
  std::string asf_path = options.asf;
  if (asf_path.empty()) {
    MOJO_ASSIGN_OR_RETURN(asf_path, findAsfFor(path));
  }
  MOJO_ASSIGN_OR_RETURN(AsfSkeleton asf, readAsf(asf_path, options));
  MOJO_ASSIGN_OR_RETURN(std::string text, readFile(path));
  MOJO_ASSIGN_OR_RETURN(Clip clip, parseAmc(text, path, asf, options));
  clip.source.units += ", skeleton " + asf_path;
  return clip;
}

}  // namespace mojo::engine
