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
  bool contains(const Eigen::Vector3i& c) const { return (c.array() >= 0).all() && (c.array() < size.array()).all(); }
  int64_t index(const Eigen::Vector3i& c) const {
    return c.x() + int64_t(size.x()) * (c.y() + int64_t(size.y()) * c.z());
  }
  Eigen::Vector3f centre(const Eigen::Vector3i& c) const {
    return ((c + min_key).cast<double>().array() + 0.5).cast<float>() * float(resolution);
  }
  // Minimum corner of the grid in the map frame [m].
  Eigen::Vector3d origin() const { return min_key.cast<double>() * resolution; }
};

// Result of casting one ray.
struct RayHit {
  float range;           // distance from the ray origin to where it enters the first occupied cell, or max_range
  bool hit;              // false: nothing occupied within max_range
  Eigen::Vector3i cell;  // grid cell that was hit (valid when hit)
};

// One bit per cell (1 = occupied). 100 m x 100 m x 5 m at 5 cm is 50 MB.
class OccupancyGrid {
 public:
  explicit OccupancyGrid(const OccupancyMap& map, int margin_cells = 1,
                         int64_t cell_distance_max_cells = int64_t(1) << 28);

  const GridGeometry& geometry() const { return geometry_; }
  bool occupied(const Eigen::Vector3i& c) const {
    if (!geometry_.contains(c)) return false;
    const int64_t i = geometry_.index(c);
    return (bits_[size_t(i >> 6)] >> (i & 63)) & 1u;
  }
  bool occupiedAt(const Eigen::Vector3f& p) const { return occupied(geometry_.cellOf(p)); }
  // True when no occupied cell lies within chessboard distance `radius` of cell c, as the
  // caster's distance maps tell (exact up to 14 cells; coarser with the brick map); false when
  // they cannot tell (c outside the grid, or too large a radius).
  bool emptyAround(const Eigen::Vector3i& c, int radius) const;

  // Walks the cells along the ray (Amanatides & Woo 3D DDA). Empty space is skipped with a
  // chessboard distance map: from a cell (or, for grids above `cell_distance_max_cells`, a 4x4x4
  // brick) k cells (bricks) away from the nearest occupied one, the ray leaves the empty cube
  // around it in one jump; a second map within each z layer lets nearly level rays (planar
  // lasers) leave the empty square of their layer instead, which is usually much larger.
  // `direction` must be a unit vector. A ray starting inside an occupied cell hits at range 0.
  RayHit castRay(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float max_range) const;

  // hits[i] = castRay(origins[i], directions[i], max_range) for i < count, the same traversal
  // (ranges may differ from castRay's in the last float bits). With AVX2 and per-cell distances,
  // 8 rays step together, each lane taking the next ray as soon as its own one ends, so the
  // cells' memory latency and the rays' unequal lengths overlap; else one castRay per ray.
  // Thread-safe.
  void castRays(const Eigen::Vector3f* origins, const Eigen::Vector3f* directions, size_t count, float max_range,
                RayHit* hits) const;
  // The same with castRay for every ray (the reference the packets are tested against).
  void castRaysOneByOne(const Eigen::Vector3f* origins, const Eigen::Vector3f* directions, size_t count,
                        float max_range, RayHit* hits) const;

  size_t memoryBytes() const {
    return bits_.size() * sizeof(uint64_t) + brick_distance_.size() + cell_distance_.size();
  }

 private:
  RayHit castRayCells(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float max_range) const;
  size_t brickedIndex(int x, int y, int z) const {
    const size_t brick = size_t((x >> 2) + int64_t(brick_size_.x()) * ((y >> 2) + int64_t(brick_size_.y()) * (z >> 2)));
    return brick * 64 + size_t((x & 3) + 4 * (y & 3) + 16 * (z & 3));
  }

  GridGeometry geometry_;
  std::vector<uint64_t> bits_;
  Eigen::Vector3i brick_size_;           // number of 4x4x4 bricks per axis
  std::vector<uint8_t> brick_distance_;  // chessboard distance (in bricks) to the nearest non-empty brick
  // Per cell, chessboard distance (in cells, capped at 15) to the nearest occupied cell (low
  // nibble) and the same within the cell's z layer (high nibble); empty for very large grids.
  std::vector<uint8_t> cell_distance_;
};

}  // namespace hmcl::map
