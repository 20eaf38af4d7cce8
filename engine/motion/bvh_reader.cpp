#include "engine/motion/bvh_reader.h"

#include <algorithm>
#include <cmath>

#include "engine/io/file_io.h"
#include "engine/io/text_parser.h"
#include "engine/motion/forward_kinematics.h"
#include "engine/motion/rotation.h"
#include "engine/motion/units.h"

namespace mojo::engine {
namespace {

// No channel or offset of a human take is larger (degrees, or file units: 1e6 cm = 10 km).
constexpr double kMaxMotionValue = 1e6;

constexpr int kMaxJoints = 10000;
constexpr int kMaxDepth = 200;

class BvhParser {
 public:
  BvhParser(const std::string& text, const std::string& name, const MotionReadOptions& options)
      : lines_(text), tokens_(&lines_), name_(name), options_(options) {}

  Expected<Clip> parse() {
    MOJO_RETURN_IF_ERROR(options_.validate());
    std::string_view tok;
    if (!tokens_.next(&tok)) return error(0, "empty file (expected HIERARCHY)");
    if (!iequals(tok, "HIERARCHY")) {
      return error(tokens_.lineNumber(), "expected HIERARCHY, found " + quoteToken(tok));
    }
    if (!tokens_.next(&tok) || !iequals(tok, "ROOT")) {
      return error(tokens_.lineNumber(), "expected ROOT after HIERARCHY");
    }
    MOJO_RETURN_IF_ERROR(parseJoint(-1, false, 0));
    if (!tokens_.next(&tok)) return error(lines_.lineNumber(), "missing MOTION section");
    if (iequals(tok, "ROOT")) {
      return error(tokens_.lineNumber(), "several ROOT hierarchies are not supported");
    }
    if (!iequals(tok, "MOTION")) {
      return error(tokens_.lineNumber(), "expected MOTION, found " + quoteToken(tok));
    }
    return parseMotion();
  }

 private:
  Error error(long line, const std::string& what) const { return fileError(name_, line, what); }

  Status expect(std::string_view want) {
    std::string_view tok;
    if (!tokens_.next(&tok)) {
      return error(lines_.lineNumber(),
                   "unexpected end of file, expected '" + std::string(want) + "'");
    }
    if (!iequals(tok, want)) {
      return error(tokens_.lineNumber(),
                   "expected '" + std::string(want) + "', found " + quoteToken(tok));
    }
    return Status::Ok();
  }

  Status readNumber(double* v, const char* what) {
    std::string_view tok;
    if (!tokens_.next(&tok)) return error(lines_.lineNumber(), std::string("missing ") + what);
    if (!parseDouble(tok, v)) {
      return error(tokens_.lineNumber(), std::string("expected a finite number for ") + what +
                                             ", found " + quoteToken(tok));
    }
    return Status::Ok();
  }

  Status readOffset(Joint* joint) {
    MOJO_RETURN_IF_ERROR(expect("OFFSET"));
    for (int a = 0; a < 3; ++a) {
      MOJO_RETURN_IF_ERROR(readNumber(&joint->offset[a], "OFFSET"));
      if (std::abs(joint->offset[a]) > kMaxMotionValue)
        return error(tokens_.lineNumber(), "OFFSET value " + std::to_string(joint->offset[a]) +
                                               ": expected at most 1e6 file units in size");
    }
    return Status::Ok();
  }

  // CHANNELS n name...: each of X/Y/Z position or rotation at most once.
  Status readChannels(Joint* joint) {
    MOJO_RETURN_IF_ERROR(expect("CHANNELS"));
    double count_d = 0;
    MOJO_RETURN_IF_ERROR(readNumber(&count_d, "the channel count"));
    if (count_d < 0 || count_d > 6 || count_d != std::floor(count_d)) {
      return error(tokens_.lineNumber(), "joint '" + joint->name +
                                             "': channel count must be 0 to 6, found " +
                                             std::to_string(count_d));
    }
    std::string_view tok;
    bool seen[6] = {};
    for (int c = 0; c < static_cast<int>(count_d); ++c) {
      if (!tokens_.next(&tok)) return error(lines_.lineNumber(), "missing channel name");
      static const std::pair<const char*, Channel> kNames[] = {
          {"Xposition", Channel::kXPosition}, {"Yposition", Channel::kYPosition},
          {"Zposition", Channel::kZPosition}, {"Xrotation", Channel::kXRotation},
          {"Yrotation", Channel::kYRotation}, {"Zrotation", Channel::kZRotation}};
      bool found = false;
      for (const auto& [n, ch] : kNames) {
        if (iequals(tok, n)) {
          if (seen[static_cast<int>(ch)]) {
            return error(tokens_.lineNumber(), "joint '" + joint->name + "': channel " +
                                                   quoteToken(tok) + " listed twice");
          }
          seen[static_cast<int>(ch)] = true;
          joint->channels.push_back(ch);
          found = true;
        }
      }
      if (!found) {
        return error(tokens_.lineNumber(), "unknown channel " + quoteToken(tok) +
                                               " (expected X/Y/Z position or rotation)");
      }
    }
    return Status::Ok();
  }

  // The joint's children (JOINT, End Site) up to its closing '}'.
  Status parseChildren(int index, bool end_site, int depth) {
    std::string_view tok;
    for (;;) {
      if (!tokens_.next(&tok)) {
        return error(lines_.lineNumber(), "unexpected end of file inside joint '" +
                                              skeleton_.joint(index).name + "' (missing '}')");
      }
      if (tok == "}") break;
      if (end_site) return error(tokens_.lineNumber(), "End Site must hold only an OFFSET");
      if (iequals(tok, "JOINT")) {
        MOJO_RETURN_IF_ERROR(parseJoint(index, false, depth + 1));
      } else if (iequals(tok, "End")) {
        MOJO_RETURN_IF_ERROR(parseJoint(index, true, depth + 1));
      } else {
        return error(tokens_.lineNumber(),
                     "expected JOINT, End Site or '}', found " + quoteToken(tok));
      }
    }
    return Status::Ok();
  }

  Status parseJoint(int parent, bool end_site, int depth) {
    if (depth > kMaxDepth) {
      return error(tokens_.lineNumber(),
                   "hierarchy nested deeper than " + std::to_string(kMaxDepth) + " levels");
    }
    Joint joint;
    joint.parent = parent;
    joint.end_site = end_site;
    std::string_view tok;
    long name_line = lines_.lineNumber();
    if (end_site) {
      MOJO_RETURN_IF_ERROR(expect("Site"));
      joint.name = (parent >= 0 ? skeleton_.joint(parent).name : std::string("root")) + "_end";
    } else {
      // The name is every token up to '{' (a few exporters put spaces in names).
      std::string name;
      while (tokens_.peek(&tok) && tok != "{") {
        tokens_.next(&tok);
        name += (name.empty() ? "" : " ") + std::string(tok);
      }
      if (name.empty()) return error(tokens_.lineNumber(), "joint without a name");
      joint.name = name;
    }
    name_line = tokens_.lineNumber();
    MOJO_RETURN_IF_ERROR(expect("{"));
    MOJO_RETURN_IF_ERROR(readOffset(&joint));
    if (!end_site) MOJO_RETURN_IF_ERROR(readChannels(&joint));
    if (skeleton_.numJoints() >= kMaxJoints) {
      return error(name_line, "more than " + std::to_string(kMaxJoints) + " joints");
    }
    const int index = skeleton_.addJoint(joint);
    return parseChildren(index, end_site, depth);
  }

  // 'Frames: n' and 'Frame Time: s' (seconds), then the rest of that line dropped.
  Status readMotionHeader(long* frames, double* frame_time) {
    std::string_view tok;
    if (!tokens_.next(&tok) || !iequals(tok, "Frames:")) {
      return error(tokens_.lineNumber(), "expected 'Frames:' after MOTION");
    }
    double frames_d = 0;
    MOJO_RETURN_IF_ERROR(readNumber(&frames_d, "the frame count"));
    long frame_line = tokens_.lineNumber();
    if (frames_d < 0 || frames_d != std::floor(frames_d)) {
      return error(frame_line, "the frame count must be a non-negative integer");
    }
    if (frames_d > static_cast<double>(options_.max_frames)) {
      return error(frame_line, "absurd frame count " + std::to_string(frames_d) + " (limit " +
                                   std::to_string(options_.max_frames) + ")");
    }
    *frames = static_cast<long>(frames_d);
    if (!tokens_.next(&tok) || !iequals(tok, "Frame")) {
      return error(tokens_.lineNumber(), "expected 'Frame Time:'");
    }
    if (!tokens_.next(&tok) || !iequals(tok, "Time:")) {
      return error(tokens_.lineNumber(), "expected 'Frame Time:'");
    }
    MOJO_RETURN_IF_ERROR(readNumber(frame_time, "the frame time"));
    if (!(*frame_time > 1e-5) || *frame_time > 10.0) {
      return error(tokens_.lineNumber(), "frame time must be in (0.00001, 10] seconds, found " +
                                             std::to_string(*frame_time));
    }
    tokens_.dropRestOfLine();
    return Status::Ok();
  }

  // Units: from the options or detected from the rest skeleton's extent; the skeleton's offsets
  // scaled to metres.
  Expected<LengthUnit> applyUnits(Clip* clip) const {
    LengthUnit unit;
    if (options_.units == "auto") {
      // The body's joints only: a reference root whose child's OFFSET holds the take's position
      // would make a skeleton in cm span hundreds of units.
      auto rest = restBodyPositions(clip->skeleton);
      Eigen::Vector3d lo = rest[0], hi = rest[0];
      for (const auto& p : rest) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
      auto detected = detectLengthUnit((hi - lo).maxCoeff());
      if (!detected.ok()) return error(0, detected.error().message());
      unit = *detected;
      unit.name += " (detected)";
    } else {
      unit = *parseLengthUnit(options_.units);
      unit.name += " (given)";
    }
    clip->source.unit_scale = unit.metres_per_unit;
    clip->source.units = unit.name;
    for (int j = 0; j < clip->skeleton.numJoints(); ++j) {
      clip->skeleton.mutableJoint(j).offset *= unit.metres_per_unit;
    }
    return unit;
  }

  // Where each joint's channels are in a frame line.
  struct JointLayout {
    int first = 0;
    AxisOrder rotation_order;
    std::vector<int> rotation_columns;
    int position_column[3] = {-1, -1, -1};
  };

  static std::vector<JointLayout> channelLayout(const Skeleton& skeleton) {
    std::vector<JointLayout> layout(skeleton.numJoints());
    int column = 0;
    for (int j = 0; j < skeleton.numJoints(); ++j) {
      layout[j].first = column;
      for (Channel c : skeleton.joint(j).channels) {
        if (isRotation(c)) {
          layout[j].rotation_order.push_back(channelAxis(c));
          layout[j].rotation_columns.push_back(column);
        } else {
          layout[j].position_column[channelAxis(c)] = column;
        }
        ++column;
      }
    }
    return layout;
  }

  // One frame line's values: one finite number per channel, at most 1e6 in size.
  Status readFrameRow(const std::vector<std::string_view>& values, long line_no, long read,
                      std::vector<double>* row) const {
    const int num_channels = static_cast<int>(row->size());
    if (static_cast<int>(values.size()) != num_channels) {
      return error(line_no, "frame " + std::to_string(read) + " has " +
                                std::to_string(values.size()) + " values, the hierarchy has " +
                                std::to_string(num_channels) + " channels");
    }
    for (int c = 0; c < num_channels; ++c) {
      if (!parseDouble(values[c], &(*row)[c])) {
        return error(line_no, "value " + std::to_string(c + 1) + " of frame " +
                                  std::to_string(read) +
                                  " is not a finite number: " + quoteToken(values[c]));
      }
      if (std::abs((*row)[c]) > kMaxMotionValue) {
        return error(line_no, "value " + std::to_string(c + 1) + " of frame " +
                                  std::to_string(read) + " is " + quoteToken(values[c]) +
                                  ": expected at most 1e6 degrees or file units in size");
      }
    }
    return Status::Ok();
  }

  // One frame's rotations and translations (metres; the offset where no position channel).
  static void appendFrame(const std::vector<JointLayout>& layout, const std::vector<double>& row,
                          double metres_per_unit, Clip* clip) {
    for (int j = 0; j < clip->skeleton.numJoints(); ++j) {
      const Joint& joint = clip->skeleton.joint(j);
      const JointLayout& l = layout[j];
      double angles[3] = {0, 0, 0};
      for (std::size_t r = 0; r < l.rotation_columns.size(); ++r) {
        angles[r] = row[l.rotation_columns[r]] * kDegToRad;
      }
      clip->rotations.push_back(l.rotation_order.empty()
                                    ? Eigen::Quaterniond::Identity()
                                    : eulerToQuaternion(l.rotation_order, angles));
      Eigen::Vector3d t = joint.offset;
      for (int a = 0; a < 3; ++a) {
        if (l.position_column[a] >= 0) t[a] = row[l.position_column[a]] * metres_per_unit;
      }
      clip->translations.push_back(t);
    }
  }

  Expected<Clip> parseMotion() {
    long frames = 0;
    double frame_time = 0;
    MOJO_RETURN_IF_ERROR(readMotionHeader(&frames, &frame_time));
    Clip clip;
    clip.skeleton = skeleton_;
    MOJO_RETURN_IF_ERROR(clip.skeleton.validate());
    clip.up = UpAxis::kY;
    clip.fps = snapFrameRate(1.0 / frame_time);
    clip.source.path = name_;
    clip.source.format = "bvh";
    clip.source.header_fps = clip.fps;
    clip.source.fps_origin = "header";
    MOJO_ASSIGN_OR_RETURN(const LengthUnit unit, applyUnits(&clip));
    const std::vector<JointLayout> layout = channelLayout(clip.skeleton);

    // Reserve no more than the remaining text could hold (guards absurd headers).
    clip.rotations.reserve(static_cast<std::size_t>(std::min<long>(frames, 1 << 16)) *
                           clip.skeleton.numJoints());
    clip.translations.reserve(clip.rotations.capacity());
    std::vector<std::string_view> values;
    std::vector<double> row(clip.skeleton.numChannels());
    long read = 0;
    std::string_view line;
    while (lines_.next(&line)) {
      splitWhitespace(line, &values);
      if (values.empty()) continue;
      long line_no = lines_.lineNumber();
      if (read >= frames) {
        return error(line_no, "more frame lines than the " + std::to_string(frames) +
                                  " declared by 'Frames:'");
      }
      MOJO_RETURN_IF_ERROR(readFrameRow(values, line_no, read, &row));
      appendFrame(layout, row, unit.metres_per_unit, &clip);
      ++read;
    }
    if (read < frames) {
      return error(lines_.lineNumber(), "truncated: 'Frames:' declares " + std::to_string(frames) +
                                            " frames, the file has " + std::to_string(read));
    }
    return clip;
  }

  LineReader lines_;
  TokenStream tokens_;
  const std::string& name_;
  const MotionReadOptions& options_;
  Skeleton skeleton_;
};

}  // namespace

double snapFrameRate(double fps) {
  double r = std::round(fps);
  if (r > 0 && std::abs(fps - r) <= 5e-4 * r) return r;
  return fps;
}

Expected<Clip> parseBvh(const std::string& text, const std::string& name,
                        const MotionReadOptions& options) {
  return BvhParser(text, name, options).parse();
}

Expected<Clip> readBvh(const std::string& path, const MotionReadOptions& options) {
  MOJO_ASSIGN_OR_RETURN(std::string text, readFile(path));
  return parseBvh(text, path, options);
}

}  // namespace mojo::engine
