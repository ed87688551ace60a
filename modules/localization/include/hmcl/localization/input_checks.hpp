// Turning untrusted message fields (plain arrays, as decoded) into the filter's inputs: nullopt for
// anything the filter must not see (NaN/inf, a quaternion far from unit norm, a covariance that is
// not a positive definite matrix, a sensor-chain joint that is absent or NaN). The process counts
// the nullopts; the filter never sees them.
#pragma once

#include <mrpt/poses/CPose3D.h>

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace hmcl::localization {

// Position [3] (finite, each coordinate within ±kMaxPositionMagnitude = 1000 km) and quaternion
// w, x, y, z [4] (norm within 0.1 of 1).
std::optional<mrpt::poses::CPose3D> checkedPose(const double pos[3], const double quat_wxyz[4]);

// A 6×6 covariance (x, y, z, roll, pitch, yaw): finite, symmetric, positive definite, variances at
// most kMaxPositionMagnitude².
std::optional<Eigen::Matrix<double, 6, 6>> checkedCovariance(const double covariance[6][6]);

// Gravity roll, pitch [rad] of the torso from an IMU quaternion (w, x, y, z; IMU frame -> world) and
// the IMU's rotation in the torso frame.
std::optional<Eigen::Vector2d> checkedTorsoRollPitch(const double imu_quat_wxyz[4], const Eigen::Matrix3d& imu_in_torso);

// The positions of `chain_joints`, in that order, picked from a joint-state message's names and
// positions; nullopt when one of them is absent or not finite.
std::optional<std::vector<double>> chainJointPositions(const std::vector<std::string>& chain_joints,
                                                       const std::vector<std::string>& names,
                                                       const std::vector<float>& positions);

}  // namespace hmcl::localization
