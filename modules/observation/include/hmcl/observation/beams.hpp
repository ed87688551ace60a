// Range beams from 2D scans and depth clouds: invalid returns removed, THEN subsampled.
#pragma once

#include "hmcl/core/config.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace hmcl::observation {

// Beams in the sensor frame.
struct Beams {
  std::vector<Eigen::Vector3f> directions;  // unit vectors, sensor frame
  std::vector<float> ranges;                // measured range [m]; for a max-range reading: max range
  std::vector<uint8_t> max_range;           // 1 if the beam returned nothing (kept only for models that use it)
  size_t size() const { return ranges.size(); }
  void add(const Eigen::Vector3f& direction, float range, bool is_max_range) {
    directions.push_back(direction), ranges.push_back(range), max_range.push_back(is_max_range ? 1 : 0);
  }
};

// Which returns become beams. Order of operations: drop NaN and r <= min_range; readings at or
// beyond max_range (and +inf) are dropped too, or kept flagged as max-range readings when
// keep_max_range; then voxel_size (clouds only), every_kth and max_beams pick from the valid ones.
struct BeamFilter {
  float min_range = 0.05f;  // [m]
  float max_range = 5.6f;   // [m]
  int every_kth = 1;        // keep every k-th valid beam
  int max_beams = 0;        // then at most this many, evenly spaced; 0: all
  float voxel_size = 0;     // clouds: one beam per voxel (centroid) of this size [m]; 0: off
  bool keep_max_range = false;

  // Reads the `beams:` section of `config` if it has one, else `config` itself is the section.
  // Keys: min_range, max_range, every_kth, max_beams, voxel_size, keep_max_range.
  static BeamFilter fromConfig(const hmcl::Config& config);
};

// A planar scan: beam i at angle rad0 + i * radstep in the sensor's x-y plane.
Beams beamsFromPlanarScan(const std::vector<float>& ranges, float rad0, float radstep, const BeamFilter& filter);
// A depth cloud: one beam per point (sensor frame); non-finite points are invalid.
Beams beamsFromPoints(const std::vector<Eigen::Vector3f>& points_in_sensor, const BeamFilter& filter);

}  // namespace hmcl::observation
