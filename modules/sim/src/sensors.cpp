#include "hmcl/sim/sensors.hpp"

#include "hmcl/geometry/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace hmcl::sim {

namespace {
constexpr double kDeg = M_PI / 180.0;
}

void LaserParams::read(const Config& c) {
  enabled = c.get<bool>("enabled", enabled);
  rate_hz = c.getInRange<double>("rate_hz", 0.1, 100.0, rate_hz);
  beams = c.getInRange<int>("beams", 2, 100000, beams);
  fov_deg = c.getInRange<double>("fov_deg", 1.0, 360.0, fov_deg);
  min_range = c.getInRange<double>("min_range", 0.0, 10.0, min_range);
  max_range = c.getInRange<double>("max_range", min_range, 100.0, max_range);
  range_sigma = c.getInRange<double>("range_sigma", 0.0, 1.0, range_sigma);
  range_sigma_per_m = c.getInRange<double>("range_sigma_per_m", 0.0, 1.0, range_sigma_per_m);
  dropout_probability = c.getInRange<double>("dropout_probability", 0.0, 1.0, dropout_probability);
  max_range_probability = c.getInRange<double>("max_range_probability", 0.0, 1.0, max_range_probability);
}

LaserScan simulateLaser(const World& world, const Eigen::Isometry3d& laser_in_map, const LaserParams& p, Rng& rng) {
  LaserScan scan;
  scan.angle_step = p.fov_deg * kDeg / (p.beams - 1);
  scan.angle0 = -0.5 * p.fov_deg * kDeg;
  scan.ranges.resize(static_cast<size_t>(p.beams));
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::Vector3d origin = laser_in_map.translation();
  for (int i = 0; i < p.beams; ++i) {
    const double a = scan.angle0 + i * scan.angle_step;
    const Eigen::Vector3d dir = laser_in_map.linear() * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
    const double truth = world.castRay(origin, dir, p.max_range);
    // Draw every random number for every beam, so that one beam's outcome never shifts the others.
    const double noise = gauss(rng), u_drop = unit(rng), u_max = unit(rng);
    double r = p.max_range;
    if (truth != kNoHit) r = std::min(p.max_range, truth + (p.range_sigma + p.range_sigma_per_m * truth) * noise);
    if (u_max < p.max_range_probability) r = p.max_range;
    if (u_drop < p.dropout_probability || r < p.min_range) r = 0.0;
    scan.ranges[static_cast<size_t>(i)] = static_cast<float>(r);
  }
  return scan;
}

void DepthParams::read(const Config& c) {
  enabled = c.get<bool>("enabled", enabled);
  rate_hz = c.getInRange<double>("rate_hz", 0.1, 100.0, rate_hz);
  width = c.getInRange<int>("width", 1, 4096, width);
  height = c.getInRange<int>("height", 1, 4096, height);
  hfov_deg = c.getInRange<double>("hfov_deg", 1.0, 170.0, hfov_deg);
  vfov_deg = c.getInRange<double>("vfov_deg", 1.0, 170.0, vfov_deg);
  min_depth = c.getInRange<double>("min_depth", 0.0, 100.0, min_depth);
  max_depth = c.getInRange<double>("max_depth", min_depth, 100.0, max_depth);
  depth_sigma_per_m2 = c.getInRange<double>("depth_sigma_per_m2", 0.0, 1.0, depth_sigma_per_m2);
  dropout_probability = c.getInRange<double>("dropout_probability", 0.0, 1.0, dropout_probability);
}

std::vector<Eigen::Vector3f> simulateDepth(const World& world, const Eigen::Isometry3d& camera_in_map,
                                           const DepthParams& p, Rng& rng) {
  std::vector<Eigen::Vector3f> points;
  points.reserve(static_cast<size_t>(p.width * p.height));
  const double fx = 0.5 * p.width / std::tan(0.5 * p.hfov_deg * kDeg);
  const double fy = 0.5 * p.height / std::tan(0.5 * p.vfov_deg * kDeg);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::Vector3d origin = camera_in_map.translation();
  for (int v = 0; v < p.height; ++v) {
    for (int u = 0; u < p.width; ++u) {
      // Pinhole ray through the pixel centre; depth is the distance along the camera's x axis.
      const Eigen::Vector3d ray(1.0, -(u + 0.5 - 0.5 * p.width) / fx, -(v + 0.5 - 0.5 * p.height) / fy);
      const double norm = ray.norm();
      const double range = world.castRay(origin, camera_in_map.linear() * (ray / norm), p.max_depth * norm);
      const double noise = gauss(rng), u_drop = unit(rng);
      if (range == kNoHit || u_drop < p.dropout_probability) continue;
      const double depth = range / norm;
      if (depth < p.min_depth || depth > p.max_depth) continue;
      const double measured = depth + p.depth_sigma_per_m2 * depth * depth * noise;
      points.push_back((ray * measured).cast<float>());
    }
  }
  return points;
}

void ImuParams::read(const Config& c) {
  roll_pitch_sigma_deg = c.getInRange<double>("roll_pitch_sigma_deg", 0.0, 10.0, roll_pitch_sigma_deg);
  roll_pitch_bias_sigma_deg = c.getInRange<double>("roll_pitch_bias_sigma_deg", 0.0, 10.0, roll_pitch_bias_sigma_deg);
  yaw_random_walk_deg = c.getInRange<double>("yaw_random_walk_deg", 0.0, 10.0, yaw_random_walk_deg);
  gyro_sigma = c.getInRange<double>("gyro_sigma", 0.0, 1.0, gyro_sigma);
  gyro_bias_sigma = c.getInRange<double>("gyro_bias_sigma", 0.0, 1.0, gyro_bias_sigma);
  accel_sigma = c.getInRange<double>("accel_sigma", 0.0, 10.0, accel_sigma);
}

ImuModel::ImuModel(const ImuParams& p, Rng& rng) : p_(p) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  roll_bias_ = p.roll_pitch_bias_sigma_deg * kDeg * gauss(rng);
  pitch_bias_ = p.roll_pitch_bias_sigma_deg * kDeg * gauss(rng);
  gyro_bias_ = Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)) * p.gyro_bias_sigma;
}

ImuSample ImuModel::sample(const Eigen::Isometry3d& now, const Eigen::Isometry3d& previous,
                           const Eigen::Isometry3d& before, double dt, Rng& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  ImuSample s;
  const Eigen::Matrix3d& r = now.linear();
  // Z-Y-X (yaw, pitch, roll) decomposition of the true attitude.
  const Eigen::Vector3d rpy = geometry::rollPitchYaw(r);
  const double roll = rpy[0], pitch = rpy[1], yaw = rpy[2];
  yaw_drift_ += p_.yaw_random_walk_deg * kDeg * std::sqrt(dt) * gauss(rng);
  const double sigma = p_.roll_pitch_sigma_deg * kDeg;
  s.orientation = Eigen::AngleAxisd(yaw + yaw_drift_, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(pitch + pitch_bias_ + sigma * gauss(rng), Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(roll + roll_bias_ + sigma * gauss(rng), Eigen::Vector3d::UnitX());
  const Eigen::AngleAxisd delta(previous.linear().transpose() * now.linear());
  s.gyro = delta.axis() * delta.angle() / dt + gyro_bias_ +
           p_.gyro_sigma * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
  const Eigen::Vector3d accel_map =
      (now.translation() - 2.0 * previous.translation() + before.translation()) / (dt * dt) +
      Eigen::Vector3d(0, 0, 9.81);
  s.accel = r.transpose() * accel_map + p_.accel_sigma * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
  return s;
}

void EncoderParams::read(const Config& c) {
  sigma_deg = c.getInRange<double>("sigma_deg", 0.0, 10.0, sigma_deg);
  backlash_deg = c.getInRange<double>("backlash_deg", 0.0, 10.0, backlash_deg);
  resolution_deg = c.getInRange<double>("resolution_deg", 0.0, 10.0, resolution_deg);
}

double EncoderModel::read(const std::string& joint, double true_position, Rng& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double half_play = 0.5 * p_.backlash_deg * kDeg;
  auto it = played_.find(joint);
  if (it == played_.end()) it = played_.emplace(joint, true_position).first;
  it->second = std::clamp(it->second, true_position - half_play, true_position + half_play);
  double value = it->second + p_.sigma_deg * kDeg * gauss(rng);
  if (p_.resolution_deg > 0.0) {
    const double step = p_.resolution_deg * kDeg;
    value = std::round(value / step) * step;
  }
  return value;
}

void ContactParams::read(const Config& c) {
  mass_kg = c.getInRange<double>("mass_kg", 0.1, 500.0, mass_kg);
  force_sigma = c.getInRange<double>("force_sigma", 0.0, 100.0, force_sigma);
  threshold = c.getInRange<double>("threshold", 0.0, 1000.0, threshold);
}

void MocapParams::read(const Config& c) {
  position_sigma = c.getInRange<double>("position_sigma", 0.0, 1.0, position_sigma);
  rotation_sigma_deg = c.getInRange<double>("rotation_sigma_deg", 0.0, 10.0, rotation_sigma_deg);
}

Eigen::Isometry3d noisyPose(const Eigen::Isometry3d& pose, double position_sigma, double rotation_sigma, Rng& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  Eigen::Isometry3d out = pose;
  out.translation() += position_sigma * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
  const Eigen::Vector3d w = rotation_sigma * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
  if (w.norm() > 0) out.linear() = pose.linear() * Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
  return out;
}

}  // namespace hmcl::sim
