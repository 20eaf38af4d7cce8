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

// The ASF text, line by line: the :units, :root, :bonedata and :hierarchy sections gathered,
// then the bones normalised (unit directions, lengths in metres, axis matrices) and sorted so
// that parents come first.
class AsfParser {
 public:
  AsfParser(const std::string& text, const std::string& name) : lines_(text), name_(name) {}

  Expected<AsfSkeleton> parse() {
    std::vector<std::string_view> t;
    std::string_view line;
    while (lines_.next(&line)) {
      const long ln = lines_.lineNumber();
      splitWhitespace(line, &t);
      if (t.empty() || t[0][0] == '#') continue;
      MOJO_RETURN_IF_ERROR(parseLine(ln, &t));
    }
    if (in_bone_) return err(lines_.lineNumber(), "unexpected end of file inside a bone");
    if (!saw_root_ || !saw_bonedata_)
      return err(0, "not an ASF skeleton (missing :root or :bonedata)");
    if (asf_.bones.empty()) return err(0, "the skeleton has no bones");
    if (asf_.root_order.empty()) asf_.root_order = {"tx", "ty", "tz", "rx", "ry", "rz"};
    MOJO_RETURN_IF_ERROR(normaliseBones());
    setRootTransform();
    MOJO_RETURN_IF_ERROR(sortHierarchy());
    return std::move(asf_);
  }

 private:
  // One non-empty line: a section header, or a line of the current section.
  Status parseLine(long ln, std::vector<std::string_view>* tokens) {
    std::vector<std::string_view>& t = *tokens;
    if (t[0][0] == ':') {
      if (in_bone_)
        return err(ln, "section " + quoteToken(t[0]) + " inside a bone (missing 'end')");
      section_ = toLower(t[0]);
      if (section_ == ":name" && t.size() > 1) asf_.name = std::string(t[1]);
      if (section_ == ":root") saw_root_ = true;
      if (section_ == ":bonedata") saw_bonedata_ = true;
      // ":units" alone starts the block; some writers put one key on the same line.
      if (section_ != ":units" || t.size() <= 1) return Status::Ok();
      t.erase(t.begin());
    }
    if (section_ == ":units") return unitsLine(ln, t);
    if (section_ == ":root") return rootLine(ln, t);
    if (section_ == ":bonedata") return boneDataLine(ln, t);
    if (section_ == ":hierarchy") hierarchyLine(t);
    return Status::Ok();
  }

  Status unitsLine(long ln, const std::vector<std::string_view>& t) {
    if (t.size() < 2) return err(ln, "expected 'key value' in :units");
    std::string key = toLower(t[0]);
    if (key == "length") {
      if (!parseDouble(t[1], &length_unit_) || length_unit_ <= 0) {
        return err(ln, "expected a positive number for :units length");
      }
    } else if (key == "angle") {
      std::string v = toLower(t[1]);
      if (v == "deg")
        asf_.degrees = true;
      else if (v == "rad")
        asf_.degrees = false;
      else
        return err(ln, "expected 'deg' or 'rad' for :units angle");
    }
    return Status::Ok();
  }

  Status rootLine(long ln, const std::vector<std::string_view>& t) {
    std::string key = toLower(t[0]);
    if (key == "order") {
      for (std::size_t i = 1; i < t.size(); ++i) {
        std::string v = toLower(t[i]);
        if (v.size() != 2 || (v[0] != 't' && v[0] != 'r') || axisOfLetter(v[1]) < 0) {
          return err(ln, "root order: expected TX TY TZ RX RY RZ, found " + quoteToken(t[i]));
        }
        asf_.root_order.push_back(v);
      }
    } else if (key == "axis") {
      if (t.size() < 2 || t[1].size() != 3) return err(ln, "root axis: expected e.g. XYZ");
      for (int i = 0; i < 3; ++i) root_axis_order_[i] = axisOfLetter(t[1][i]);
      if (std::count(root_axis_order_.begin(), root_axis_order_.end(), -1)) {
        return err(ln, "root axis: expected three of X, Y, Z");
      }
    } else if (key == "position" || key == "orientation") {
      if (t.size() < 4) return err(ln, "root " + key + ": expected three numbers");
      auto& dst = key == "position" ? root_position_ : root_axis_angles_;
      for (int i = 0; i < 3; ++i) {
        if (!parseDouble(t[i + 1], &dst[i]))
          return err(ln, "root " + key + ": bad number " + quoteToken(t[i + 1]));
      }
    }
    return Status::Ok();
  }

  // :bonedata: 'begin', the bone's keys, 'end' (id, limits, bodymass, cofmass: not needed).
  Status boneDataLine(long ln, const std::vector<std::string_view>& t) {
    std::string key = toLower(t[0]);
    if (key == "begin") {
      if (in_bone_) return err(ln, "'begin' inside a bone");
      in_bone_ = true;
      bone_ = AsfBone();
      bone_axes_.push_back({Eigen::Vector3d::Zero(), {0, 1, 2}});
      return Status::Ok();
    }
    if (!in_bone_) {
      if (key == "limits" || t[0][0] == '(') return Status::Ok();
      return err(ln, "expected 'begin' in :bonedata, found " + quoteToken(t[0]));
    }
    if (key == "end") return endBone(ln);
    return boneKeyLine(ln, key, t);
  }

  Status endBone(long ln) {
    in_bone_ = false;
    if (bone_.name.empty()) return err(ln, "bone without a name");
    if (bone_index_.count(bone_.name) || toLower(bone_.name) == "root") {
      return err(ln, "bone name '" + bone_.name + "' used twice");
    }
    if (asf_.bones.size() >= kMaxBones) return err(ln, "too many bones");
    bone_index_[bone_.name] = static_cast<int>(asf_.bones.size());
    asf_.bones.push_back(bone_);
    return Status::Ok();
  }

  // name, direction, length, axis, dof of the bone being read.
  Status boneKeyLine(long ln, const std::string& key, const std::vector<std::string_view>& t) {
    if (key == "name") {
      if (t.size() < 2) return err(ln, "bone name missing");
      bone_.name = std::string(t[1]);
    } else if (key == "direction") {
      if (t.size() < 4) return err(ln, "direction: expected three numbers");
      for (int i = 0; i < 3; ++i) {
        if (!parseDouble(t[i + 1], &bone_.direction[i]))
          return err(ln, "direction: bad number " + quoteToken(t[i + 1]));
      }
    } else if (key == "length") {
      if (t.size() < 2 || !parseDouble(t[1], &bone_.length) || bone_.length < 0) {
        return err(ln, "length: expected a non-negative number");
      }
    } else if (key == "axis") {
      if (t.size() < 5 || t[4].size() != 3) return err(ln, "axis: expected 'ax ay az XYZ'");
      for (int i = 0; i < 3; ++i) {
        if (!parseDouble(t[i + 1], &bone_axes_.back().first[i]))
          return err(ln, "axis: bad number " + quoteToken(t[i + 1]));
        bone_axes_.back().second[i] = axisOfLetter(t[4][i]);
        if (bone_axes_.back().second[i] < 0) return err(ln, "axis order must use X, Y, Z");
      }
    } else if (key == "dof") {
      for (std::size_t i = 1; i < t.size(); ++i) {
        std::string v = toLower(t[i]);
        if (v != "rx" && v != "ry" && v != "rz" && v != "tx" && v != "ty" && v != "tz" &&
            v != "l") {
          return err(ln, "unknown dof " + quoteToken(t[i]) + " (expected rx ry rz tx ty tz l)");
        }
        bone_.dofs.push_back(v);
      }
    }
    return Status::Ok();
  }

  void hierarchyLine(const std::vector<std::string_view>& t) {
    std::string key = toLower(t[0]);
    if (key == "begin" || key == "end") return;
    for (std::size_t i = 1; i < t.size(); ++i)
      links_.emplace_back(std::string(t[0]), std::string(t[i]));
  }

  double angleUnit() const { return asf_.degrees ? kDegToRad : 1.0; }  // radians per unit

  // Unit directions, lengths in metres, each bone's axis as a matrix.
  Status normaliseBones() {
    const double deg = angleUnit();
    asf_.metres_per_unit = 0.0254 / length_unit_;
    for (std::size_t b = 0; b < asf_.bones.size(); ++b) {
      AsfBone& bn = asf_.bones[b];
      double n = bn.direction.norm();
      if (n < 1e-12 && bn.length > 0) return err(0, "bone '" + bn.name + "' has a zero direction");
      if (n > 0) bn.direction /= n;
      bn.length *= asf_.metres_per_unit;
      double a[3] = {bone_axes_[b].first[0] * deg, bone_axes_[b].first[1] * deg,
                     bone_axes_[b].first[2] * deg};
      // The axis angles are given as x y z; their order letters say in which order to apply them.
      std::vector<int> order = bone_axes_[b].second;
      double ordered[3];
      for (int i = 0; i < 3; ++i) ordered[i] = a[order[i]];
      bn.axis = staticEuler(order, ordered);
    }
    return Status::Ok();
  }

  // The root's axis matrix and position (metres).
  void setRootTransform() {
    const double deg = angleUnit();
    double a[3];
    for (int i = 0; i < 3; ++i) a[i] = root_axis_angles_[root_axis_order_[i]] * deg;
    asf_.root_axis = staticEuler(root_axis_order_, a);
    asf_.root_position = Eigen::Vector3d(root_position_[0], root_position_[1], root_position_[2]) *
                         asf_.metres_per_unit;
  }

  // Parent of each bone from :hierarchy (-1: the root).
  Expected<std::vector<int>> boneParents() const {
    std::vector<int> parent(asf_.bones.size(), -2);
    for (const auto& [p, c] : links_) {
      auto ci = bone_index_.find(c);
      if (ci == bone_index_.end()) return err(0, ":hierarchy names unknown bone '" + c + "'");
      int pi = -1;
      if (toLower(p) != "root") {
        auto it = bone_index_.find(p);
        if (it == bone_index_.end()) return err(0, ":hierarchy names unknown bone '" + p + "'");
        pi = it->second;
      }
      if (parent[ci->second] != -2) return err(0, "bone '" + c + "' has two parents in :hierarchy");
      parent[ci->second] = pi;
    }
    return parent;
  }

  // Hierarchy: parents by name; then the bones reordered so that parents come first.
  Status sortHierarchy() {
    MOJO_ASSIGN_OR_RETURN(std::vector<int> parent, boneParents());
    std::vector<int> order;
    std::vector<int> placed(asf_.bones.size(), -1);
    for (std::size_t pass = 0; pass <= asf_.bones.size() && order.size() < asf_.bones.size();
         ++pass) {
      for (std::size_t b = 0; b < asf_.bones.size(); ++b) {
        if (placed[b] >= 0) continue;
        if (parent[b] == -2)
          return err(0, "bone '" + asf_.bones[b].name + "' is missing from :hierarchy");
        if (parent[b] == -1 || placed[parent[b]] >= 0) {
          placed[b] = static_cast<int>(order.size());
          order.push_back(static_cast<int>(b));
        }
      }
    }
    if (order.size() < asf_.bones.size()) return err(0, ":hierarchy has a cycle");
    std::vector<AsfBone> sorted;
    for (int b : order) {
      AsfBone bn = asf_.bones[b];
      bn.parent = parent[b] < 0 ? -1 : placed[parent[b]];
      sorted.push_back(bn);
    }
    asf_.bones = std::move(sorted);
    return Status::Ok();
  }

  Error err(long line, const std::string& what) const { return fileError(name_, line, what); }

  LineReader lines_;
  const std::string& name_;
  AsfSkeleton asf_;
  double length_unit_ = 1.0;  // Acclaim: 1 unit = 1/length inch
  std::string section_;
  bool in_bone_ = false;
  AsfBone bone_;  // the bone being read
  std::vector<double> root_axis_angles_ = std::vector<double>(3, 0.0);
  std::vector<int> root_axis_order_ = {0, 1, 2};
  std::vector<double> root_position_ = std::vector<double>(3, 0.0);  // file units
  std::map<std::string, int> bone_index_;
  std::vector<std::pair<std::string, std::string>> links_;               // (parent, child)
  std::vector<std::pair<Eigen::Vector3d, std::vector<int>>> bone_axes_;  // angles, axis order
  bool saw_root_ = false, saw_bonedata_ = false;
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

// The clip of an AMC file before any frame: the ASF's skeleton, Y up, the Acclaim default rate.
Clip amcClipHeader(const std::string& name, const AsfSkeleton& asf, std::vector<int>* bone_joint) {
  Clip clip;
  clip.skeleton = clipSkeleton(asf, bone_joint);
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
  return clip;
}

// The AMC text, line by line: a frame number starts a frame, then one line per bone ('root'
// first in practice) with the values its :root order or dof lists.
class AmcParser {
 public:
  AmcParser(const std::string& name, const AsfSkeleton& asf, const MotionReadOptions& options)
      : name_(name), asf_(asf), options_(options), clip_(amcClipHeader(name, asf, &bone_joint_)) {
    for (std::size_t i = 0; i < asf.bones.size(); ++i)
      bones_[asf.bones[i].name] = static_cast<int>(i);
    deg_ = asf.degrees ? kDegToRad : 1.0;
    nj_ = clip_.skeleton.numJoints();
    axis_inv_.resize(asf.bones.size());
    for (std::size_t i = 0; i < asf.bones.size(); ++i) axis_inv_[i] = asf.bones[i].axis.transpose();
    seen_.assign(asf.bones.size() + 1, false);
  }

  Expected<Clip> parse(const std::string& text) {
    LineReader lines(text);
    std::string_view line;
    std::vector<std::string_view> t;
    while (lines.next(&line)) {
      const long ln = lines.lineNumber();
      splitWhitespace(line, &t);
      if (t.empty() || t[0][0] == '#' || t[0][0] == ':') continue;
      long number = 0;
      if (t.size() == 1 && parseLong(t[0], &number)) {
        MOJO_RETURN_IF_ERROR(startFrame(ln, number));
        continue;
      }
      if (frame_number_ < 0) return err(ln, "expected a frame number before " + quoteToken(t[0]));
      const std::string bone(t[0]);
      MOJO_ASSIGN_OR_RETURN(std::vector<double> v, lineValues(ln, bone, t));
      if (bone == "root") {
        MOJO_RETURN_IF_ERROR(rootLine(ln, v));
      } else {
        MOJO_RETURN_IF_ERROR(boneLine(ln, bone, v));
      }
    }
    MOJO_RETURN_IF_ERROR(finishFrame(lines.lineNumber()));
    if (frames_ == 0)
      return err(0, "no frames (expected lines with a frame number, then bone values)");
    return std::move(clip_);
  }

 private:
  // The frame just read had its root and every bone with dofs.
  Status finishFrame(long ln) const {
    if (frame_number_ < 0) return Status::Ok();
    if (!seen_[asf_.bones.size()])
      return err(ln, "frame " + std::to_string(frame_number_) + " has no 'root' line");
    for (std::size_t b = 0; b < asf_.bones.size(); ++b) {
      if (!seen_[b] && !asf_.bones[b].dofs.empty()) {
        return err(ln, "frame " + std::to_string(frame_number_) + " lacks bone '" +
                           asf_.bones[b].name + "'");
      }
    }
    return Status::Ok();
  }

  // A new frame, every joint at rest (its offset, no rotation).
  Status startFrame(long ln, long number) {
    MOJO_RETURN_IF_ERROR(finishFrame(ln));
    if (frame_number_ >= 0 && number != frame_number_ + 1) {
      return err(ln, "frame number " + std::to_string(number) + " follows " +
                         std::to_string(frame_number_));
    }
    if (frames_ >= options_.max_frames) return err(ln, "more frames than the limit");
    frame_number_ = number;
    std::fill(seen_.begin(), seen_.end(), false);
    ++frames_;
    clip_.rotations.resize(static_cast<std::size_t>(frames_) * nj_, Eigen::Quaterniond::Identity());
    clip_.translations.resize(static_cast<std::size_t>(frames_) * nj_);
    for (int j = 0; j < nj_; ++j)
      clip_.translation(frames_ - 1, j) = clip_.skeleton.joint(j).offset;
    return Status::Ok();
  }

  // The values after the bone's name: finite, at most 1e6 in size.
  Expected<std::vector<double>> lineValues(long ln, const std::string& bone,
                                           const std::vector<std::string_view>& t) const {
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
    return v;
  }

  // The root's translation (metres) and rotation, in the :root order's channels.
  Status rootLine(long ln, const std::vector<double>& v) {
    if (v.size() != asf_.root_order.size()) {
      return err(ln, "root has " + std::to_string(v.size()) + " values, :root order lists " +
                         std::to_string(asf_.root_order.size()));
    }
    const int f = frames_ - 1;
    Eigen::Vector3d pos = asf_.root_position;
    std::vector<int> axes;
    std::vector<double> angles;
    for (std::size_t i = 0; i < v.size(); ++i) {
      int a = axisOfLetter(asf_.root_order[i][1]);
      if (asf_.root_order[i][0] == 't')
        pos[a] += v[i] * asf_.metres_per_unit;
      else
        axes.push_back(a), angles.push_back(v[i] * deg_);
    }
    Eigen::Matrix3d m = staticEuler(axes, angles.data());
    clip_.translation(f, 0) = pos;
    clip_.rotation(f, 0) =
        Eigen::Quaterniond(asf_.root_axis * m * asf_.root_axis.transpose()).normalized();
    seen_[asf_.bones.size()] = true;
    return Status::Ok();
  }

  // One bone's rotation (in its axis frame) and translation (metres), in its dof's channels.
  Status boneLine(long ln, const std::string& bone, const std::vector<double>& v) {
    auto it = bones_.find(bone);
    if (it == bones_.end()) return err(ln, "unknown bone '" + bone + "' (not in the ASF skeleton)");
    const AsfBone& b = asf_.bones[it->second];
    if (seen_[it->second])
      return err(ln, "bone '" + bone + "' appears twice in frame " + std::to_string(frame_number_));
    seen_[it->second] = true;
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
        axes.push_back(axisOfLetter(d[1])), angles.push_back(v[i] * deg_);
      else if (d[0] == 't')
        shift[axisOfLetter(d[1])] += v[i] * asf_.metres_per_unit;
      // 'l' (bone stretch) is ignored.
    }
    Eigen::Matrix3d m = staticEuler(axes, angles.data());
    const int f = frames_ - 1;
    const int j = bone_joint_[it->second];
    clip_.rotation(f, j) = Eigen::Quaterniond(b.axis * m * axis_inv_[it->second]).normalized();
    clip_.translation(f, j) += shift;
    return Status::Ok();
  }

  Error err(long line, const std::string& what) const { return fileError(name_, line, what); }

  const std::string& name_;
  const AsfSkeleton& asf_;
  const MotionReadOptions& options_;
  std::vector<int> bone_joint_;  // ASF bone -> clip joint
  Clip clip_;
  std::map<std::string, int> bones_;  // bone name -> ASF bone
  double deg_ = 1.0;                  // radians per angle unit
  int nj_ = 0;
  std::vector<Eigen::Matrix3d> axis_inv_;  // per bone, its axis transposed
  long frame_number_ = -1;
  int frames_ = 0;
  std::vector<bool> seen_;  // per bone, then the root: read in the current frame
};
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
  return AmcParser(name, asf, options).parse(text);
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
