#include "engine/fit/rigid_alignment.h"

#include <Eigen/Dense>

namespace mojo::engine {

void alignRigidly(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b,
                  const Eigen::Vector3d& p, BodyPose* pose) {
  Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) ca += a[i], cb += b[i];
  ca /= static_cast<double>(a.size()), cb /= static_cast<double>(a.size());
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) h += (a[i] - ca) * (b[i] - cb).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) d(2, 2) = -1;
  const Eigen::Matrix3d r = svd.matrixV() * d * svd.matrixU().transpose();
  // The global orientation turns about the pivot: x = R (x_rest - p) + p + t.
  pose->translation = cb - r * (ca - p) - p;
  const Eigen::AngleAxisd aa(r);
  const Eigen::Vector3d v = aa.angle() * aa.axis();
  for (int k = 0; k < 3; ++k) pose->axis_angles[k] = v[k];
}

}  // namespace mojo::engine
