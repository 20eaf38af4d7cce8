#include "engine/motion/representation.h"

#include "engine/body/smpl_skeleton.h"

namespace mojo::engine {
namespace {

bool validLayoutName(const std::string& s) { return !s.empty(); }

}  // namespace

std::string Representation::name() const {
  if (jointsOnly()) return "joints";
  return joints ? "joints+" + layout : layout;
}

Expected<Representation> Representation::parse(const std::string& name) {
  Representation r;
  std::string rest = name;
  if (name == "joints") {
    r.joints = true;
    return r;
  }
  if (name.rfind("joints+", 0) == 0) r.joints = true, rest = name.substr(7);
  if (!validLayoutName(rest))
    return Error("representation '" + name +
                 "': expected a marker layout's name (e.g. CMU41), joints, or joints+LAYOUT");
  r.layout = rest;
  return r;
}

Representation Representation::named(const std::string& name) {
  auto r = parse(name);
  if (r.ok()) return *r;
  Representation layout;
  layout.layout = name;
  return layout;
}

Expected<int> Representation::layoutIn(const MotionDataset& d) const {
  if (layout.empty()) return -1;
  const int index = d.layoutIndex(layout);
  if (index < 0) {
    std::string have;
    for (const auto& l : d.layouts) have += (have.empty() ? "" : ", ") + l.name;
    return Error("representation '" + name() + "': the dataset has no marker layout '" + layout +
                 "' (it has " + have + "; or use joints, joints+LAYOUT)");
  }
  return index;
}

Expected<int> Representation::dims(const MotionDataset& d) const {
  MOJO_ASSIGN_OR_RETURN(int index, layoutIn(d));
  return (joints ? kBodyJointValues : 0) +
         (index >= 0 ? 3 * static_cast<int>(d.layouts[index].markers.size()) : 0);
}

}  // namespace mojo::engine
