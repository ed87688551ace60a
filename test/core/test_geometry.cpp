#include "hmcl/geometry/geometry.hpp"

#include <gtest/gtest.h>

namespace hmcl::geometry {
namespace {

Eigen::Matrix3d fromRpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

TEST(Geometry, RollPitchYawInvertsZyxComposition) {
  const Eigen::Vector3d rpy = rollPitchYaw(fromRpy(0.1, -0.2, 2.5));
  EXPECT_NEAR(rpy[0], 0.1, 1e-12);
  EXPECT_NEAR(rpy[1], -0.2, 1e-12);
  EXPECT_NEAR(rpy[2], 2.5, 1e-12);
  const Eigen::Vector2d rp = rollPitch(fromRpy(-0.3, 0.4, -1.0));
  EXPECT_NEAR(rp[0], -0.3, 1e-12);
  EXPECT_NEAR(rp[1], 0.4, 1e-12);
  // Numerically |r(2,0)| may exceed 1 at ±90° pitch; the clamp keeps the result finite.
  Eigen::Matrix3d gimbal = fromRpy(0, M_PI / 2, 0);
  gimbal(2, 0) = -1.0 - 1e-15;
  EXPECT_NEAR(rollPitch(gimbal)[1], M_PI / 2, 1e-12);
}

TEST(Geometry, TorsoAttitudeRemovesTheImuMountRotation) {
  // The IMU is mounted yawed by 90° and pitched by 0.1 rad in the torso; the torso is rolled 0.2.
  const Eigen::Matrix3d imu_in_torso = fromRpy(0, 0.1, M_PI / 2);
  const Eigen::Matrix3d torso_in_world = fromRpy(0.2, -0.05, 0.7);
  const Eigen::Quaterniond imu_in_world(torso_in_world * imu_in_torso);
  const Eigen::Vector2d rp = torsoRollPitchFromImu(Eigen::Quaterniond(imu_in_world.coeffs() * 2.0), imu_in_torso);
  EXPECT_NEAR(rp[0], 0.2, 1e-12);
  EXPECT_NEAR(rp[1], -0.05, 1e-12);
}

TEST(Geometry, PoseConversionsRoundTrip) {
  const mrpt::poses::CPose3D p(1, -2, 0.3, 0.4, -0.1, 0.2);  // x y z yaw pitch roll
  const Eigen::Isometry3d t = toIsometry(p);
  const mrpt::poses::CPose3D back = toPose(t);
  EXPECT_NEAR((back.asVectorVal() - p.asVectorVal()).norm(), 0.0, 1e-12);
  double pos[3], quat[4];
  toArrays(p, pos, quat);
  EXPECT_NEAR(std::hypot(quat[0], std::hypot(quat[1], std::hypot(quat[2], quat[3]))), 1.0, 1e-12);
  const mrpt::poses::CPose3D from_arrays = toPose(pos, quat);
  EXPECT_NEAR((from_arrays.asVectorVal() - p.asVectorVal()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(pos[1], -2.0, 0);
  const Eigen::Vector3d rpy = rollPitchYaw(quaternionOf(p).toRotationMatrix());
  EXPECT_NEAR(rpy[0], 0.2, 1e-12);
  EXPECT_NEAR(rpy[1], -0.1, 1e-12);
  EXPECT_NEAR(rpy[2], 0.4, 1e-12);
}

TEST(Geometry, InterpolationIsLinearInPositionAndSlerpsRotation) {
  const mrpt::poses::CPose3D a(0, 0, 0, 0.2, 0, 0), b(2, 4, -1, 0.8, 0, 0);
  const mrpt::poses::CPose3D m = interpolate(a, b, 0.25);
  EXPECT_NEAR(m.x(), 0.5, 1e-12);
  EXPECT_NEAR(m.y(), 1.0, 1e-12);
  EXPECT_NEAR(m.z(), -0.25, 1e-12);
  EXPECT_NEAR(m.yaw(), 0.35, 1e-12);  // about one axis slerp is linear in angle
  const Eigen::Isometry3d mi = interpolate(toIsometry(a), toIsometry(b), 0.25);
  EXPECT_NEAR((mi.matrix() - toIsometry(m).matrix()).norm(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(timeFraction(100, 300, 150), 0.25);
  EXPECT_DOUBLE_EQ(timeFraction(100, 100, 100), 0.0);
}

}  // namespace
}  // namespace hmcl::geometry
