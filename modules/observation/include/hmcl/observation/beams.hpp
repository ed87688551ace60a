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
  // Weight of each beam's log-likelihood in the scan's (correlatedBeamWeights); empty: all 1.
  std::vector<float> weights;
  size_t size() const { return ranges.size(); }
  float weight(size_t k) const { return weights.empty() ? 1.f : weights[k]; }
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
  // > 0: the beams' errors are taken as correlated over this distance between their endpoints
  // [m], and each beam gets the weight correlatedBeamWeights gives it; 0: every beam weight 1.
  float correlation_length = 0;

  // Reads the `beams:` section of `config` if it has one, else `config` itself is the section.
  // Keys: min_range, max_range, every_kth, max_beams, voxel_size, keep_max_range, correlation_length.
  static BeamFilter fromConfig(const hmcl::Config& config);
};

// Composite-likelihood weights for beams whose errors (a surface a few cm off in the map, an
// unmapped object, glass) are correlated with coefficient exp(-|p_j - p_k| / length) between
// endpoints p = range * direction (sensor frame; max-range readings at max range, correlated only
// with each other): w_k = 1 / sum_j exp(-|p_j - p_k| / length). A beam alone keeps weight 1, n
// beams on one spot share one beam's weight, beams along a surface sampled at spacing s get
// (1 - rho) / (1 + rho), rho = e^(-s / length): the AR(1) factor of docs/localization.md, "Correlated
// beams", but per beam, so the few beams on a door frame or a corner count more than the many on
// one wall. O(n^2) in the beams of one scan (after subsampling).
std::vector<float> correlatedBeamWeights(const Beams& beams, float length);

// A planar scan: beam i at angle rad0 + i * radstep in the sensor's x-y plane.
Beams beamsFromPlanarScan(const std::vector<float>& ranges, float rad0, float radstep, const BeamFilter& filter);
// A depth cloud: one beam per point (sensor frame); non-finite points are invalid.
Beams beamsFromPoints(const std::vector<Eigen::Vector3f>& points_in_sensor, const BeamFilter& filter);

}  // namespace hmcl::observation
