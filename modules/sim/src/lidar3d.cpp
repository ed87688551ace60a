#include "hmcl/sim/lidar3d.hpp"

#include <cmath>

namespace hmcl::sim {

namespace {
constexpr double kDeg = M_PI / 180.0;
// R2 sequence (Roberts 2018): x_k = frac(0.5 + k·(1/g, 1/g²)), g the plastic number.
constexpr double kPlastic = 1.32471795724474602596;
constexpr double kAlpha1 = 1.0 / kPlastic, kAlpha2 = 1.0 / (kPlastic * kPlastic);
double frac(double x) { return x - std::floor(x); }
}  // namespace

void LidarParams::read(const Config& c) {
  enabled = c.get<bool>("enabled", enabled);
  rate_hz = c.getInRange<double>("rate_hz", 0.1, 100.0, rate_hz);
  points_per_second = c.getInRange<double>("points_per_second", 1.0, 1e7, points_per_second);
  decimation = c.getInRange<int>("decimation", 1, 1000000, decimation);
  min_elevation_deg = c.getInRange<double>("min_elevation_deg", -90.0, 90.0, min_elevation_deg);
  max_elevation_deg = c.getInRange<double>("max_elevation_deg", min_elevation_deg, 90.0, max_elevation_deg);
  min_range = c.getInRange<double>("min_range", 0.0, 100.0, min_range);
  max_range = c.getInRange<double>("max_range", min_range, 1000.0, max_range);
  range_sigma = c.getInRange<double>("range_sigma", 0.0, 1.0, range_sigma);
  range_sigma_per_m = c.getInRange<double>("range_sigma_per_m", 0.0, 1.0, range_sigma_per_m);
  dropout_probability = c.getInRange<double>("dropout_probability", 0.0, 1.0, dropout_probability);
  if (pointsPerFrame() < 1) {
    throw ConfigError(c.fullKey("decimation") + ": fewer than one point per frame (points_per_second / rate_hz / decimation)");
  }
}

int LidarParams::pointsPerFrame() const {
  return static_cast<int>(std::floor(points_per_second / rate_hz / decimation));
}

Eigen::Vector3d Lidar3dScanner::direction(uint64_t k) const {
  const double kd = static_cast<double>(k);
  const double azimuth = 2 * M_PI * frac(0.5 + kd * kAlpha1);
  // Uniform in sin(elevation): equal density per solid angle.
  const double s0 = std::sin(p_.min_elevation_deg * kDeg), s1 = std::sin(p_.max_elevation_deg * kDeg);
  const double z = s0 + (s1 - s0) * frac(0.5 + kd * kAlpha2);
  const double horizontal = std::sqrt(std::max(0.0, 1.0 - z * z));
  return {horizontal * std::cos(azimuth), horizontal * std::sin(azimuth), z};
}

std::vector<Eigen::Vector3f> Lidar3dScanner::scan(const World& world, const Eigen::Isometry3d& lidar_in_map,
                                                  std::mt19937_64& rng) {
  const int n = p_.pointsPerFrame();
  std::vector<Eigen::Vector3f> points;
  points.reserve(static_cast<size_t>(n));
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::Vector3d origin = lidar_in_map.translation();
  for (int i = 0; i < n; ++i, next_ray_ += static_cast<uint64_t>(p_.decimation)) {
    const Eigen::Vector3d dir = direction(next_ray_);
    const double truth = world.castRay(origin, lidar_in_map.linear() * dir, p_.max_range);
    const double noise = gauss(rng), u_drop = unit(rng);  // drawn for every ray: outcomes never shift others
    if (truth == kNoHit || u_drop < p_.dropout_probability) continue;
    const double r = truth + (p_.range_sigma + p_.range_sigma_per_m * truth) * noise;
    if (r < p_.min_range || r > p_.max_range) continue;
    points.push_back((dir * r).cast<float>());
  }
  return points;
}

}  // namespace hmcl::sim
