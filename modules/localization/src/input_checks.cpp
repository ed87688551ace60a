#include "hmcl/localization/input_checks.hpp"

#include "hmcl/core/value_checks.hpp"
#include "hmcl/geometry/geometry.hpp"
#include "hmcl/localization/pose_conversions.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include <cmath>

namespace hmcl::localization {

std::optional<mrpt::poses::CPose3D> checkedPose(const double pos[3], const double quat_wxyz[4]) {
  if (!plausiblePosition(pos) || !nearUnitQuaternion(quat_wxyz)) return std::nullopt;
  return toPose(pos, quat_wxyz);
}

std::optional<Eigen::Matrix<double, 6, 6>> checkedCovariance(const double covariance[6][6]) {
  Eigen::Matrix<double, 6, 6> c;
  for (int r = 0; r < 6; ++r)
    for (int k = 0; k < 6; ++k) c(r, k) = covariance[r][k];
  // Every entry within (1000 km)²: standard deviations beyond kMaxPositionMagnitude would draw
  // particles as far out as an absurd position does (an INITIAL_POSE at about 10²⁶² m, found by
  // fuzzing, overflowed cell indices), and a larger entry makes the symmetry test's squared norm
  // overflow to inf, which passes it (an entry of −2·10³⁰⁶ below the diagonal, found by fuzzing,
  // gave a Cholesky factor of inf and NaN, and NaN particles).
  if (!c.allFinite() || !(c.cwiseAbs().maxCoeff() <= kMaxPositionMagnitude * kMaxPositionMagnitude)) return std::nullopt;
  if (!c.isApprox(c.transpose(), 1e-9)) return std::nullopt;
  const Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt(c + 1e-12 * Eigen::Matrix<double, 6, 6>::Identity());
  if (llt.info() != Eigen::Success || !Eigen::Matrix<double, 6, 6>(llt.matrixL()).allFinite()) return std::nullopt;
  return c;
}

std::optional<Eigen::Vector2d> checkedTorsoRollPitch(const double imu_quat_wxyz[4], const Eigen::Matrix3d& imu_in_torso) {
  if (!nearUnitQuaternion(imu_quat_wxyz)) return std::nullopt;
  const Eigen::Quaterniond q(imu_quat_wxyz[0], imu_quat_wxyz[1], imu_quat_wxyz[2], imu_quat_wxyz[3]);
  return geometry::torsoRollPitchFromImu(q, imu_in_torso);
}

std::optional<std::vector<double>> chainJointPositions(const std::vector<std::string>& chain_joints,
                                                       const std::vector<std::string>& names,
                                                       const std::vector<float>& positions) {
  std::vector<double> q(chain_joints.size(), NAN);
  for (size_t k = 0; k < names.size() && k < positions.size(); ++k)
    for (size_t j = 0; j < chain_joints.size(); ++j)
      if (names[k] == chain_joints[j]) q[j] = positions[k];
  for (double v : q)
    if (!std::isfinite(v)) return std::nullopt;
  return q;
}

}  // namespace hmcl::localization
