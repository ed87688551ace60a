// A 360° 3D lidar with a non-repetitive scan pattern (Livox MID-360-like): every ray of the run
// follows a 2D Kronecker (R2 low-discrepancy) sequence over azimuth and elevation, so successive
// frames fill the field of view ever more densely instead of repeating fixed rings. Only every
// `decimation`-th ray of the sensor's native rate is cast and published (a sane message size);
// the published rays are themselves an R2 sequence, so the pattern stays non-repetitive.
#pragma once

#include "hmcl/core/config.hpp"
#include "hmcl/sim/world.hpp"

#include <Eigen/Geometry>

#include <cstdint>
#include <random>
#include <vector>

namespace hmcl::sim {

struct LidarParams {
  bool enabled = false;
  double rate_hz = 10.0;                  // published frames
  double points_per_second = 200000.0;    // the sensor's native rate
  int decimation = 40;                    // publish every n-th point: 500 points per frame at 10 Hz
  double min_elevation_deg = -7.0, max_elevation_deg = 52.0;  // 360° in azimuth
  double min_range = 0.1, max_range = 40.0;
  double range_sigma = 0.02;             // [m] (the MID-360's 2 cm at 10 m) ...
  double range_sigma_per_m = 0.0;        // ... plus this per metre [m/m]
  double dropout_probability = 0.01;     // no return, left out
  void read(const Config& c);
  int pointsPerFrame() const;  // published
};

class Lidar3dScanner {
 public:
  explicit Lidar3dScanner(const LidarParams& p) : p_(p) {}
  // One frame: the hits, in the lidar frame (x forward, y left, z up) [m]; no-return rays left out.
  std::vector<Eigen::Vector3f> scan(const World& world, const Eigen::Isometry3d& lidar_in_map, std::mt19937_64& rng);
  // Unit direction of ray k of the run (lidar frame).
  Eigen::Vector3d direction(uint64_t k) const;

 private:
  LidarParams p_;
  uint64_t next_ray_ = 0;  // native ray index of the run
};

}  // namespace hmcl::sim
