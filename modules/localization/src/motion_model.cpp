#include "hmcl/localization/motion_model.hpp"

#include <cmath>

namespace hmcl::localization {

MotionModelParams MotionModelParams::fromConfig(const Config& c) {
  MotionModelParams p;
  if (c.has("drift_matrix")) p.drift_matrix = c.getMatrix("drift_matrix", 3, 3);
  if (c.has("noise_matrix")) p.noise_matrix = c.getMatrix("noise_matrix", 3, 3);
  if ((p.noise_matrix.array() < 0).any())
    throw ConfigError(c.file() + ": key '" + c.fullKey("noise_matrix") + "': entries must be >= 0");
  p.z_noise_per_m = c.getInRange<double>("z_noise_per_m", 0.0, 1.0, p.z_noise_per_m);
  p.roll_noise_per_m = c.getInRange<double>("roll_noise_per_m", 0.0, 1.0, p.roll_noise_per_m);
  p.pitch_noise_per_m = c.getInRange<double>("pitch_noise_per_m", 0.0, 1.0, p.pitch_noise_per_m);
  return p;
}

MotionModel::MotionModel(const MotionModelParams& params) : params_(params) {}

Eigen::Vector3d MotionModel::planarPart(const mrpt::poses::CPose3D& u) { return {u.x(), u.y(), u.yaw()}; }

Eigen::Vector3d MotionModel::calibratedPlanar(const mrpt::poses::CPose3D& u) const {
  return correction_ * (params_.drift_matrix * planarPart(u));
}

Eigen::Vector3d MotionModel::planarStdDev(const Eigen::Matrix3d& noise_matrix, const Eigen::Vector3d& calibrated) {
  return noise_matrix * calibrated.cwiseAbs();
}

Eigen::Vector3d MotionModel::planarStdDev(const Eigen::Vector3d& calibrated) const {
  return planarStdDev(params_.noise_matrix, calibrated);
}

mrpt::poses::CPose3D MotionModel::calibrated(const mrpt::poses::CPose3D& u) const {
  const Eigen::Vector3d c = calibratedPlanar(u);
  return mrpt::poses::CPose3D(c.x(), c.y(), u.z(), c.z(), u.pitch(), u.roll());
}

MotionModel::Spread MotionModel::spread(const mrpt::poses::CPose3D& u) const {
  const Eigen::Vector3d mean = calibratedPlanar(u);
  const Eigen::Vector3d sigma = planarStdDev(mean);
  const double distance = std::hypot(mean.x(), mean.y());
  return Spread{{mean.x(), mean.y(), u.z(), mean.z(), u.pitch(), u.roll()},
                {sigma.x(), sigma.y(), params_.z_noise_per_m * distance, sigma.z(), params_.pitch_noise_per_m * distance,
                 params_.roll_noise_per_m * distance}};
}

void MotionModel::draw(const Spread& s, mrpt::random::CRandomGenerator& rng, double out[6]) {
  enum { X, Y, Z, YAW, PITCH, ROLL };
  for (const int k : {X, Y, YAW, Z, ROLL, PITCH}) out[k] = s.mean[k] + s.sigma[k] * rng.drawGaussian1D_normalized();
}

mrpt::poses::CPose3D MotionModel::sample(const mrpt::poses::CPose3D& u, mrpt::random::CRandomGenerator& rng) const {
  double v[6];
  draw(spread(u), rng, v);
  return mrpt::poses::CPose3D(v[0], v[1], v[2], v[3], v[4], v[5]);
}

}  // namespace hmcl::localization
