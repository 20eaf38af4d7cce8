#include "engine/motion/rotation.h"

#include <cmath>

#include "engine/io/error.h"

namespace mojo::engine {

Eigen::Quaterniond eulerToQuaternion(const AxisOrder& order, const double* angles) {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (std::size_t i = 0; i < order.size(); ++i) {
    Eigen::Vector3d axis = Eigen::Vector3d::Unit(order[i]);
    q = q * Eigen::Quaterniond(Eigen::AngleAxisd(angles[i], axis));
  }
  return q.normalized();
}

std::array<double, 3> quaternionToEuler(const AxisOrder& order, const Eigen::Quaterniond& q) {
  MOJO_CHECK(order.size() == 3);
  const int i = order[0], j = order[1], k = order[2];
  MOJO_CHECK(i != j && j != k && i != k);
  // s = +1 for cyclic orders (XYZ, YZX, ZXY), -1 otherwise.
  const double s = ((j - i + 3) % 3 == 1) ? 1.0 : -1.0;
  Eigen::Matrix3d r = q.normalized().toRotationMatrix();
  double sb = std::clamp(s * r(i, k), -1.0, 1.0);
  std::array<double, 3> out{};
  out[1] = std::asin(sb);
  if (std::abs(sb) < 1.0 - 1e-12) {
    out[0] = std::atan2(-s * r(j, k), r(k, k));
    out[2] = std::atan2(-s * r(i, j), r(i, i));
  } else {
    out[0] = std::atan2(s * r(k, j), r(j, j));
    out[2] = 0.0;
  }
  return out;
}

Eigen::Quaterniond axisAngleToQuaternion(const Eigen::Vector3d& aa) {
  double angle = aa.norm();
  if (angle < 1e-12) {
    // First-order: q = (1, aa/2), normalised.
    return Eigen::Quaterniond(1.0, 0.5 * aa.x(), 0.5 * aa.y(), 0.5 * aa.z()).normalized();
  }
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, aa / angle));
}

Eigen::Vector3d quaternionToAxisAngle(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in.normalized();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  double s = q.vec().norm();
  if (s < 1e-12) return 2.0 * q.vec();
  double angle = 2.0 * std::atan2(s, q.w());
  return q.vec() / s * angle;
}

double rotationAngle(const Eigen::Quaterniond& q) {
  Eigen::Quaterniond n = q.normalized();
  return 2.0 * std::atan2(n.vec().norm(), std::abs(n.w()));
}

AxisOrder completeAxisOrder(const AxisOrder& order) {
  AxisOrder out = order;
  for (int a = 0; a < 3 && out.size() < 3; ++a) {
    bool present = false;
    for (int b : out) present |= (a == b);
    if (!present) out.push_back(a);
  }
  return out;
}

std::string axisOrderName(const AxisOrder& order) {
  std::string s;
  for (int a : order) s += "XYZ"[a];
  return s;
}

}  // namespace mojo::engine
