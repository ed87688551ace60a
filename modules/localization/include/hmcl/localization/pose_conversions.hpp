// Conversions between MRPT poses, Eigen transforms and LCM-style arrays (quaternion w, x, y, z).
#pragma once

#include <mrpt/poses/CPose3D.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace hmcl::localization {

inline Eigen::Isometry3d toIsometry(const mrpt::poses::CPose3D& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = p.getRotationMatrix().asEigen();
  t.translation() = Eigen::Vector3d(p.x(), p.y(), p.z());
  return t;
}

inline mrpt::poses::CPose3D toPose(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation) {
  mrpt::math::CMatrixDouble33 rot;
  rot.asEigen() = rotation;
  return mrpt::poses::CPose3D(rot, mrpt::math::CVectorFixedDouble<3>(translation));
}

// From position [3] and quaternion w, x, y, z [4].
inline mrpt::poses::CPose3D toPose(const double pos[3], const double quat_wxyz[4]) {
  const Eigen::Quaterniond q(quat_wxyz[0], quat_wxyz[1], quat_wxyz[2], quat_wxyz[3]);
  return toPose(q.normalized().toRotationMatrix(), Eigen::Vector3d(pos[0], pos[1], pos[2]));
}

inline void toArrays(const mrpt::poses::CPose3D& p, double pos[3], double quat_wxyz[4]) {
  const Eigen::Quaterniond q(p.getRotationMatrix().asEigen());
  pos[0] = p.x(), pos[1] = p.y(), pos[2] = p.z();
  quat_wxyz[0] = q.w(), quat_wxyz[1] = q.x(), quat_wxyz[2] = q.y(), quat_wxyz[3] = q.z();
}

// Roll and pitch of R = Rz(yaw) Ry(pitch) Rx(roll), without computing yaw.
inline Eigen::Vector2d rollPitch(const Eigen::Matrix3d& r) {
  return {std::atan2(r(2, 1), r(2, 2)), std::asin(std::clamp(-r(2, 0), -1.0, 1.0))};
}

}  // namespace hmcl::localization
