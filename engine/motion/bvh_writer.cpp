#include "engine/motion/bvh_writer.h"

#include <cmath>
#include <cstdio>
#include <vector>

#include "engine/io/file_io.h"
#include "engine/motion/rotation.h"

namespace mojo::engine {
namespace {

class Writer {
 public:
  Writer(const Clip& clip, double scale, int precision)
      : clip_(clip), inv_scale_(1.0 / scale), precision_(precision) {}

  std::string run() {
    out_ = "HIERARCHY\n";
    order_.clear();
    writeJoint(0, 0);
    out_ += "MOTION\nFrames: " + std::to_string(clip_.numFrames()) + "\n";
    out_ += "Frame Time: " + number(1.0 / clip_.fps) + "\n";
    const Skeleton& s = clip_.skeleton;
    for (int f = 0; f < clip_.numFrames(); ++f) {
      bool first = true;
      // The motion columns follow the hierarchy as written (depth first), whatever the
      // skeleton's own joint order.
      for (int j : order_) {
        const Joint& joint = s.joint(j);
        if (joint.channels.empty()) continue;
        AxisOrder order;
        for (Channel c : joint.channels) {
          if (isRotation(c)) order.push_back(channelAxis(c));
        }
        std::array<double, 3> angles{};
        if (!order.empty())
          angles = quaternionToEuler(completeAxisOrder(order), clip_.rotation(f, j));
        int r = 0;
        for (Channel c : joint.channels) {
          if (!first) out_ += ' ';
          first = false;
          if (isRotation(c)) {
            out_ += number(angles[r++] * kRadToDeg);
          } else {
            out_ += number(clip_.translation(f, j)[channelAxis(c)] * inv_scale_);
          }
        }
      }
      out_ += '\n';
    }
    return std::move(out_);
  }

 private:
  std::string number(double v) const {
    if (std::abs(v) < 1e-12) return "0";  // rounding noise of Euler decomposition
    char buf[40];
    std::snprintf(buf, sizeof(buf), "%.*g", precision_, v);
    return buf;
  }

  void writeJoint(int j, int depth) {
    const Skeleton& s = clip_.skeleton;
    const Joint& joint = s.joint(j);
    order_.push_back(j);
    std::string indent(depth, '\t');
    if (joint.end_site) {
      out_ += indent + "End Site\n";
    } else {
      out_ += indent + (joint.parent < 0 ? "ROOT " : "JOINT ") + joint.name + "\n";
    }
    out_ += indent + "{\n";
    out_ += indent + "\tOFFSET " + number(joint.offset.x() * inv_scale_) + " " +
            number(joint.offset.y() * inv_scale_) + " " + number(joint.offset.z() * inv_scale_) +
            "\n";
    if (!joint.end_site) {
      out_ += indent + "\tCHANNELS " + std::to_string(joint.channels.size());
      for (Channel c : joint.channels) out_ += std::string(" ") + channelName(c);
      out_ += "\n";
    }
    for (int c : s.children(j)) writeJoint(c, depth + 1);
    out_ += indent + "}\n";
  }

  const Clip& clip_;
  double inv_scale_;
  int precision_;
  std::string out_;
  std::vector<int> order_;  // joints in the order the hierarchy lists them
};

}  // namespace

Status BvhWriteOptions::validate() const {
  if (metres_per_unit < 0) return Error("option metres_per_unit must be >= 0");
  if (precision < 3 || precision > 17) return Error("option precision must be 3 to 17");
  return Status::Ok();
}

std::string formatBvh(const Clip& clip, const BvhWriteOptions& options) {
  double scale = options.metres_per_unit > 0  ? options.metres_per_unit
                 : clip.source.unit_scale > 0 ? clip.source.unit_scale
                                              : 1.0;
  return Writer(clip, scale, options.precision).run();
}

Status writeBvh(const Clip& clip, const std::string& path, const BvhWriteOptions& options) {
  MOJO_RETURN_IF_ERROR(options.validate());
  MOJO_RETURN_IF_ERROR(clip.validate());
  for (int j = 1; j < clip.numJoints(); ++j) {
    if (clip.skeleton.joint(j).parent < 0) return Error("BVH needs a single root joint");
  }
  return writeFileAtomic(path, formatBvh(clip, options));
}

}  // namespace mojo::engine
