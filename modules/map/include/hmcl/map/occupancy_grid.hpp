// A dense occupancy bit grid over an OccupancyMap, and a fast 3D DDA ray caster on it.
#pragma once

#include "hmcl/map/occupancy_map.hpp"

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <vector>

namespace hmcl::map {

// An axis-aligned block of cells of the map's grid: cell (i, j, k) of the block is the map cell
// with key min_key + (i, j, k); its centre is (key + 0.5) * resolution.
struct GridGeometry {
  double resolution = 0.05;
  Eigen::Vector3i min_key = Eigen::Vector3i::Zero();
  Eigen::Vector3i size = Eigen::Vector3i::Zero();  // cells per axis

  // The map's occupied cells plus `margin_cells` on every side.
  static GridGeometry around(const OccupancyMap& map, int margin_cells);

  int64_t numCells() const { return int64_t(size.x()) * size.y() * size.z(); }
  // Cell of a point (may lie outside the grid).
  Eigen::Vector3i cellOf(const Eigen::Vector3f& p) const {
    return Eigen::Vector3i(int(std::floor(p.x() / resolution)), int(std::floor(p.y() / resolution)),
                           int(std::floor(p.z() / resolution))) -
           min_key;
  }
  bool contains(const Eigen::Vector3i& c) const {
    return (c.array() >= 0).all() && (c.array() < size.array()).all();
  }
  int64_t index(const Eigen::Vector3i& c) const { return c.x() + int64_t(size.x()) * (c.y() + int64_t(size.y()) * c.z()); }
  Eigen::Vector3f centre(const Eigen::Vector3i& c) const {
    return ((c + min_key).cast<double>().array() + 0.5).cast<float>() * float(resolution);
  }
  // Minimum corner of the grid in the map frame [m].
  Eigen::Vector3d origin() const { return min_key.cast<double>() * resolution; }
};

// Result of casting one ray.
struct RayHit {
  float range;            // distance from the ray origin to where it enters the first occupied cell, or max_range
  bool hit;               // false: nothing occupied within max_range
  Eigen::Vector3i cell;   // grid cell that was hit (valid when hit)
};

// One bit per cell (1 = occupied). 100 m x 100 m x 5 m at 5 cm is 50 MB.
class OccupancyGrid {
 public:
  explicit OccupancyGrid(const OccupancyMap& map, int margin_cells = 1);

  const GridGeometry& geometry() const { return geometry_; }
  bool occupied(const Eigen::Vector3i& c) const {
    if (!geometry_.contains(c)) return false;
    const int64_t i = geometry_.index(c);
    return (bits_[size_t(i >> 6)] >> (i & 63)) & 1u;
  }
  bool occupiedAt(const Eigen::Vector3f& p) const { return occupied(geometry_.cellOf(p)); }

  // Walks the cells along the ray (Amanatides & Woo 3D DDA), skipping empty 4x4x4 bricks.
  // `direction` must be a unit vector. A ray starting inside an occupied cell hits at range 0.
  RayHit castRay(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float max_range) const;

  size_t memoryBytes() const { return bits_.size() * sizeof(uint64_t) + bricks_.size() * sizeof(uint64_t); }

 private:
  bool brickOccupied(int bx, int by, int bz) const {
    const int64_t i = bx + int64_t(brick_size_.x()) * (by + int64_t(brick_size_.y()) * bz);
    return (bricks_[size_t(i >> 6)] >> (i & 63)) & 1u;
  }

  GridGeometry geometry_;
  std::vector<uint64_t> bits_;
  Eigen::Vector3i brick_size_;    // number of 4x4x4 bricks per axis
  std::vector<uint64_t> bricks_;  // 1 bit per brick: any cell occupied
};

}  // namespace hmcl::map
