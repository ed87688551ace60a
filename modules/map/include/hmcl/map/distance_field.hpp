// Precomputed distance to the closest map surface point, for likelihood-field models.
#pragma once

#include "hmcl/map/occupancy_grid.hpp"
#include "hmcl/map/occupancy_map.hpp"

#include <Eigen/Geometry>

#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

namespace hmcl::map {

// Exact nearest-neighbour distances to a point set (PCL KdTreeFLANN, eps = 0). Thread-safe queries.
class NearestPoints {
 public:
  explicit NearestPoints(const std::vector<Eigen::Vector3f>& points);
  ~NearestPoints();
  NearestPoints(const NearestPoints&) = delete;
  NearestPoints& operator=(const NearestPoints&) = delete;
  // Distance [m] from p to the closest point; +inf when none lies within `radius` [m].
  float distance(const Eigen::Vector3f& p, float radius = std::numeric_limits<float>::infinity()) const;
  // The points within `radius` of p, nearest first: their coordinates and distances [m].
  void within(const Eigen::Vector3f& p, float radius, std::vector<Eigen::Vector3f>& points,
              std::vector<float>& distances) const;

 private:
  struct Tree;
  std::unique_ptr<Tree> tree_;
};

enum class DistanceFieldMethod {
  Auto,    // KdTree for point-cloud maps, Edt for voxel maps (both give the same field there)
  KdTree,  // the nearest surface point of each cell in the band, by NearestPoints, in parallel
  Edt,     // exact Euclidean distance transform over the occupied cell centres
};

struct DistanceFieldOptions {
  double max_distance = 1.0;                     // distances are stored up to here [m]; beyond: "far"
  int64_t dense_max_bytes = int64_t(256) << 20;  // above this the field is block-sparse
  int threads = 0;                               // 0: all hardware threads
  bool show_progress = false;                    // progress bar on stderr while building
  DistanceFieldMethod method = DistanceFieldMethod::Auto;
};

// The distance from a cell's centre to the closest surface point of the map
// (OccupancyMap::surfacePoints(): the cloud's points for point-cloud maps, the occupied cell
// centres for voxel maps), stored as one byte per cell at the map resolution, quantized to
// max_distance / 254. A query point uses the value of the cell it lies in. Cells farther than
// max_distance hold code 255 (kFar): their distance saturates at max_distance, which is where the
// likelihood's Gaussian part has vanished.
//
// Point-cloud maps: PCL KdTreeFLANN over the surface points, for every cell of the 8x8x8 blocks
// within reach of an occupied cell, in parallel (OpenMP): per 4x4x4 sub-block one nearest-point
// query at its centre bounds where any of its cells' nearest points can lie, one radius query
// returns those candidates (sorted), and each cell takes the exact minimum over them — exact to
// the point, inside a cell too. Voxel maps (OctoMaps): the surface points are
// the cell centres, where an exact separable Euclidean distance transform (Felzenszwalb &
// Huttenlocher, x-y tiles in parallel) gives the same distances several times faster
// (test/map: DistanceFieldTest.EdtEqualsKdTreeOnOctoMap). Dense when it fits in dense_max_bytes;
// otherwise block-sparse: only the blocks within max_distance of an occupied cell are stored,
// every other block shares one "far" block.
class DistanceField {
 public:
  static constexpr uint8_t kFar = 255;
  static constexpr int kBlock = 8;

  DistanceField(const OccupancyMap& map, const DistanceFieldOptions& options = {});
  ~DistanceField();
  DistanceField(const DistanceField&) = delete;
  DistanceField& operator=(const DistanceField&) = delete;

  // Field distance of the cell containing p [m]; max_distance beyond the field (saturated).
  float distance(const Eigen::Vector3f& p) const { return codeDistance(code(p)); }
  // Quantized field code of the cell containing p (kFar outside the field or beyond max_distance).
  uint8_t code(const Eigen::Vector3f& p) const {
    const Eigen::Vector3i c = geometry_.cellOf(p);
    if (!geometry_.contains(c)) return kFar;
    return dense_ ? cells_[size_t(geometry_.index(c))] : sparseCode(c);
  }
  // Distance [m] that a code stands for (max_distance for kFar: 255 · max_distance / 254 rounds to it).
  float codeDistance(uint8_t code) const { return code == kFar ? float(max_distance_) : float(code) * quantum_; }
  // The code of a distance d >= 0 [m]: round(d / quantum), kFar beyond max_distance.
  uint8_t quantize(double d) const;
  float quantum() const { return quantum_; }
  double maxDistance() const { return max_distance_; }

  // out[i] = sum_k w[k] table[code(poses[i] * points[k])] for i < num_poses: the inner loop of
  // likelihood-field models (one pose transform per particle, compact cells, no KD-tree).
  // `points` holds the num_points points as SoA: x[0..n), y[0..n), z[0..n); `weights` w[0..n),
  // or nullptr for all 1. Thread-safe.
  void sumTable(const float* table256, const Eigen::Isometry3f* poses, size_t num_poses, const float* xs,
                const float* ys, const float* zs, size_t num_points, double* out,
                const float* weights = nullptr) const;

  const GridGeometry& geometry() const { return geometry_; }
  bool isDense() const { return dense_; }
  size_t memoryBytes() const;
  size_t numStoredBlocks() const { return dense_ ? 0 : pool_.size() / (kBlock * kBlock * kBlock) - 1; }
  // Also runs the portable (non-AVX2) inner loop, for tests.
  void sumTablePortable(const float* table256, const Eigen::Isometry3f* poses, size_t num_poses, const float* xs,
                        const float* ys, const float* zs, size_t num_points, double* out,
                        const float* weights = nullptr) const;
  double buildSeconds() const { return build_seconds_; }
  // How the field was built (Auto resolved), and whether its distances are to cell centres
  // (voxel maps) rather than to measured surface points (point-cloud maps).
  DistanceFieldMethod method() const { return method_; }
  bool toCellCentres() const { return to_cell_centres_; }

 private:
  uint8_t sparseCode(const Eigen::Vector3i& c) const {
    const int64_t b =
        (c.x() / kBlock) + block_size_.x() * (int64_t(c.y() / kBlock) + block_size_.y() * int64_t(c.z() / kBlock));
    const int local = (c.x() % kBlock) + kBlock * ((c.y() % kBlock) + kBlock * (c.z() % kBlock));
    return pool_[size_t(block_table_[size_t(b)]) * kBlock * kBlock * kBlock + size_t(local)];
  }
  void build(const OccupancyMap& map, const DistanceFieldOptions& options);
  std::vector<uint8_t> nearBlocks(const OccupancyMap& map, int margin) const;
  template <bool kDense>
  void sumTableImpl(const float* table256, const Eigen::Isometry3f* poses, size_t num_poses, const float* xs,
                    const float* ys, const float* zs, const float* weights, size_t num_points, double* out) const;

  GridGeometry geometry_;
  double max_distance_;
  float quantum_;
  bool dense_ = true;
  std::vector<uint8_t> cells_;  // dense: one code per cell, plus one kFar cell at the end
  Eigen::Matrix<int64_t, 3, 1> block_size_;
  std::vector<uint32_t> block_table_;  // sparse: block -> index into pool_ (0: the far block), plus one far entry
  std::vector<uint8_t> pool_;          // sparse: 512-byte blocks, block 0 is all kFar
  uint32_t outside_index_ = 0;         // dense: the kFar cell; sparse: the table entry of the far block
  DistanceFieldMethod method_ = DistanceFieldMethod::Edt;
  bool to_cell_centres_ = true;
  double build_seconds_ = 0;
};

}  // namespace hmcl::map
