// Rotation helpers: Euler angles in any axis order (BVH/ASF), axis-angle (SMPL), quaternions.
// Angles are radians unless a name says degrees.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

namespace mojo::engine {

// Indices of rotation axes: 0 = X, 1 = Y, 2 = Z.
using AxisOrder = std::vector<int>;

// R = R_{order[0]}(angles[0]) * R_{order[1]}(angles[1]) * ... (intrinsic, the BVH convention: the
// first listed channel is the outermost factor). order has 1 to 3 distinct axes.
Eigen::Quaterniond eulerToQuaternion(const AxisOrder& order, const double* angles);

// Inverse of eulerToQuaternion for a full Tait-Bryan order of 3 distinct axes. Angles come back in
// (-pi, pi], the middle one in [-pi/2, pi/2]. At gimbal lock the last angle is 0.
std::array<double, 3> quaternionToEuler(const AxisOrder& order, const Eigen::Quaterniond& q);

// Axis-angle vector (direction = axis, norm = angle in radians) <-> quaternion.
Eigen::Quaterniond axisAngleToQuaternion(const Eigen::Vector3d& aa);
Eigen::Vector3d quaternionToAxisAngle(const Eigen::Quaterniond& q);

// Angle of a rotation in radians, in [0, pi].
double rotationAngle(const Eigen::Quaterniond& q);

// Completes a partial axis order (1 or 2 axes) with the missing axes appended in X, Y, Z order.
AxisOrder completeAxisOrder(const AxisOrder& order);

// "ZYX" style name of an order.
std::string axisOrderName(const AxisOrder& order);

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;
constexpr double kRadToDeg = 180.0 / kPi;

}  // namespace mojo::engine
