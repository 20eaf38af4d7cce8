// Linear blend skinning templated on the scalar type, so Ceres' automatic differentiation (Jet)
// gives exact derivatives of marker positions with respect to translation, joint rotations and
// shape. The double instantiation is what BodyModel::evaluate uses.
#pragma once

#include <cmath>
#include <vector>

#include "engine/body/body_model.h"

namespace mojo::engine {

// Rodrigues' formula for a templated scalar: axis-angle [3] -> row-major rotation [9]. Near zero
// angle the first-order expansion keeps derivatives exact at the identity.
template <typename T>
void axisAngleToMatrix(const T* aa, T* r) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T theta2 = aa[0] * aa[0] + aa[1] * aa[1] + aa[2] * aa[2];
  if (theta2 > T(1e-16)) {
    const T theta = sqrt(theta2);
    const T wx = aa[0] / theta, wy = aa[1] / theta, wz = aa[2] / theta;
    const T c = cos(theta), s = sin(theta), k = T(1) - c;
    r[0] = c + wx * wx * k;
    r[1] = wx * wy * k - wz * s;
    r[2] = wy * s + wx * wz * k;
    r[3] = wz * s + wx * wy * k;
    r[4] = c + wy * wy * k;
    r[5] = -wx * s + wy * wz * k;
    r[6] = -wy * s + wx * wz * k;
    r[7] = wx * s + wy * wz * k;
    r[8] = c + wz * wz * k;
  } else {
    r[0] = T(1), r[1] = -aa[2], r[2] = aa[1];
    r[3] = aa[2], r[4] = T(1), r[5] = -aa[0];
    r[6] = -aa[1], r[7] = aa[0], r[8] = T(1);
  }
}

// Posed positions of the listed vertices (out_points [n, 3]) and, if out_joints is not null, of
// every joint ([J, 3]). pose: [J, 3] axis-angles; betas: [num_betas] (<= S; the rest are 0).
// Preconditions (checked by BodyModel::checkPose): sizes as stated, ids in range.
template <typename T>
void evaluateBodyPoints(const BodyModel& m, const T* translation, const T* pose, const T* betas,
                        int num_betas, const int* ids, int n, T* out_points, T* out_joints) {
  const BodyModelArrays& a = m.arrays();
  const int J = a.num_joints, S = a.num_shapes;
  const int nb = num_betas < S ? num_betas : S;
  // Shaped joints.
  std::vector<T> joints(3 * J);
  const std::vector<double>& jt = m.jointTemplate();
  const std::vector<double>& js = m.jointShapedirs();
  for (int j = 0; j < 3 * J; ++j) {
    T v = T(jt[j]);
    for (int s = 0; s < nb; ++s) v += T(js[j * S + s]) * betas[s];
    joints[j] = v;
  }
  // Rotations and world transforms G_j = [R_w | t_w].
  std::vector<T> rot(9 * J), gr(9 * J), gt(3 * J);
  for (int j = 0; j < J; ++j) axisAngleToMatrix(pose + 3 * j, &rot[9 * j]);
  for (int j = 0; j < J; ++j) {
    const int p = a.parents[j];
    if (p < 0) {
      for (int k = 0; k < 9; ++k) gr[k + 9 * j] = rot[k + 9 * j];
      for (int k = 0; k < 3; ++k) gt[k + 3 * j] = joints[k + 3 * j];
      continue;
    }
    T rel[3] = {joints[3 * j] - joints[3 * p], joints[3 * j + 1] - joints[3 * p + 1],
                joints[3 * j + 2] - joints[3 * p + 2]};
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        T v = T(0);
        for (int k = 0; k < 3; ++k) v += gr[9 * p + 3 * r + k] * rot[9 * j + 3 * k + c];
        gr[9 * j + 3 * r + c] = v;
      }
      gt[3 * j + r] = gt[3 * p + r] + gr[9 * p + 3 * r] * rel[0] + gr[9 * p + 3 * r + 1] * rel[1] +
                      gr[9 * p + 3 * r + 2] * rel[2];
    }
  }
  if (out_joints) {
    for (int j = 0; j < J; ++j) {
      for (int k = 0; k < 3; ++k) out_joints[3 * j + k] = gt[3 * j + k] + translation[k];
    }
  }
  // Skinning transforms A_j = [R_w | t_w - R_w J_j].
  std::vector<T> at(3 * J);
  for (int j = 0; j < J; ++j) {
    for (int r = 0; r < 3; ++r) {
      at[3 * j + r] = gt[3 * j + r] - (gr[9 * j + 3 * r] * joints[3 * j] +
                                       gr[9 * j + 3 * r + 1] * joints[3 * j + 1] +
                                       gr[9 * j + 3 * r + 2] * joints[3 * j + 2]);
    }
  }
  const bool correctives = !a.posedirs.empty();
  const int P = 9 * (J - 1);
  std::vector<T> feature(correctives ? P : 0);
  if (correctives) {
    for (int j = 1; j < J; ++j) {
      for (int k = 0; k < 9; ++k) {
        feature[9 * (j - 1) + k] = rot[9 * j + k] - T((k == 0 || k == 4 || k == 8) ? 1.0 : 0.0);
      }
    }
  }
  for (int i = 0; i < n; ++i) {
    const int v = ids[i];
    T p[3];
    for (int k = 0; k < 3; ++k) {
      const std::size_t row = static_cast<std::size_t>(v) * 3 + k;
      T value = T(a.v_template[row]);
      const double* sd = a.shapedirs.data() + row * S;
      for (int s = 0; s < nb; ++s) value += T(sd[s]) * betas[s];
      if (correctives) {
        const double* pd = a.posedirs.data() + row * P;
        for (int q = 0; q < P; ++q) {
          if (pd[q] != 0.0) value += T(pd[q]) * feature[q];
        }
      }
      p[k] = value;
    }
    T out[3] = {T(0), T(0), T(0)};
    for (const auto& [j, w] : m.vertexWeights(v)) {
      for (int r = 0; r < 3; ++r) {
        out[r] += T(w) * (gr[9 * j + 3 * r] * p[0] + gr[9 * j + 3 * r + 1] * p[1] +
                          gr[9 * j + 3 * r + 2] * p[2] + at[3 * j + r]);
      }
    }
    for (int r = 0; r < 3; ++r) out_points[3 * i + r] = out[r] + translation[r];
  }
}

}  // namespace mojo::engine
