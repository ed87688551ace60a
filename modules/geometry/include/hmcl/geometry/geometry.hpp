// Rotation angles, pose interpolation and conversions between Eigen, MRPT poses and LCM-style
// arrays (position [3], quaternion w, x, y, z [4]) that several modules need. Header-only.
#pragma once

#include <mrpt/poses/CPose3D.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace hmcl::geometry {

// Roll and pitch of R = Rz(yaw) Ry(pitch) Rx(roll) [rad], without computing yaw.
inline Eigen::Vector2d rollPitch(const Eigen::Matrix3d& r) {
  return {std::atan2(r(2, 1), r(2, 2)), std::asin(std::clamp(-r(2, 0), -1.0, 1.0))};
}

// Roll, pitch and yaw of R = Rz(yaw) Ry(pitch) Rx(roll) [rad].
inline Eigen::Vector3d rollPitchYaw(const Eigen::Matrix3d& r) {
  const Eigen::Vector2d rp = rollPitch(r);
  return {rp.x(), rp.y(), std::atan2(r(1, 0), r(0, 0))};
}

// Roll and pitch of the torso in the world from an IMU's attitude quaternion (IMU in world) and
// the IMU's fixed rotation in the torso: R_world_torso = R_world_imu · R_torso_imuᵀ.
inline Eigen::Vector2d torsoRollPitchFromImu(const Eigen::Quaterniond& imu_in_world, const Eigen::Matrix3d& imu_in_torso) {
  return rollPitch(imu_in_world.normalized().toRotationMatrix() * imu_in_torso.transpose());
}

// The unit quaternion of R = Rz(yaw) Ry(pitch) Rx(roll), from half angles: three sincos and no
// rotation matrix (the motion model builds one per particle and update).
inline Eigen::Quaterniond quaternionFromYawPitchRoll(double yaw, double pitch, double roll) {
  const double cy = std::cos(0.5 * yaw), sy = std::sin(0.5 * yaw);
  const double cp = std::cos(0.5 * pitch), sp = std::sin(0.5 * pitch);
  const double cr = std::cos(0.5 * roll), sr = std::sin(0.5 * roll);
  return Eigen::Quaterniond(cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
                            cr * cp * sy - sr * sp * cy);
}

inline Eigen::Isometry3d toIsometry(const mrpt::poses::CPose3D& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = p.getRotationMatrix().asEigen();
  t.translation() = Eigen::Vector3d(p.x(), p.y(), p.z());
  return t;
}

inline Eigen::Quaterniond quaternionOf(const mrpt::poses::CPose3D& p) {
  return Eigen::Quaterniond(p.getRotationMatrix().asEigen());
}

inline mrpt::poses::CPose3D toPose(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation) {
  mrpt::math::CMatrixDouble33 rot;
  rot.asEigen() = rotation;
  return mrpt::poses::CPose3D(rot, mrpt::math::CVectorFixedDouble<3>(translation));
}

// The quaternion need not be unit: it is normalised.
inline mrpt::poses::CPose3D toPose(const Eigen::Quaterniond& rotation, const Eigen::Vector3d& translation) {
  return toPose(rotation.normalized().toRotationMatrix(), translation);
}

inline mrpt::poses::CPose3D toPose(const Eigen::Isometry3d& t) { return toPose(Eigen::Matrix3d(t.linear()), t.translation()); }

// From position [3] and quaternion w, x, y, z [4] (normalised).
inline mrpt::poses::CPose3D toPose(const double pos[3], const double quat_wxyz[4]) {
  return toPose(Eigen::Quaterniond(quat_wxyz[0], quat_wxyz[1], quat_wxyz[2], quat_wxyz[3]),
                Eigen::Vector3d(pos[0], pos[1], pos[2]));
}

inline void toArrays(const mrpt::poses::CPose3D& p, double pos[3], double quat_wxyz[4]) {
  const Eigen::Quaterniond q = quaternionOf(p);
  pos[0] = p.x(), pos[1] = p.y(), pos[2] = p.z();
  quat_wxyz[0] = q.w(), quat_wxyz[1] = q.x(), quat_wxyz[2] = q.y(), quat_wxyz[3] = q.z();
}

// floor(v) as a cell or bin index, saturated at ±2³⁰ (NaN: 0): the conversion is defined for any
// double, and neighbour arithmetic (±1) on the result cannot overflow.
inline int32_t saturatedFloor(double v) {
  if (std::isnan(v)) return 0;
  return static_cast<int32_t>(std::clamp(std::floor(v), -1073741824.0, 1073741824.0));
}

// Where `t` lies between t0 and t1: 0 at t0, 1 at t1 (0 when t0 == t1).
inline double timeFraction(int64_t t0, int64_t t1, int64_t t) {
  // 128-bit differences: any two int64 utimes, also from damaged inputs, without overflow.
  return t1 == t0 ? 0.0
                  : static_cast<double>(static_cast<__int128>(t) - t0) / static_cast<double>(static_cast<__int128>(t1) - t0);
}

// The pose a fraction `s` of the way from a to b: position linear, rotation slerped.
inline Eigen::Isometry3d interpolate(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double s) {
  const Eigen::Quaterniond qa(a.linear()), qb(b.linear());
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = qa.slerp(s, qb).normalized().toRotationMatrix();
  t.translation() = a.translation() + s * (b.translation() - a.translation());
  return t;
}

inline mrpt::poses::CPose3D interpolate(const mrpt::poses::CPose3D& a, const mrpt::poses::CPose3D& b, double s) {
  const Eigen::Vector3d ta(a.x(), a.y(), a.z()), tb(b.x(), b.y(), b.z());
  return toPose(quaternionOf(a).slerp(s, quaternionOf(b)), ta + s * (tb - ta));
}

}  // namespace hmcl::geometry
