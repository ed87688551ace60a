// Precomputed distance to the closest occupied cell centre, for likelihood-field models.
#pragma once

#include "hmcl/map/occupancy_grid.hpp"
#include "hmcl/map/occupancy_map.hpp"

#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

namespace hmcl::map {

struct DistanceFieldOptions {
  double max_distance = 1.0;                     // distances are stored up to here [m]; beyond: "far"
  int64_t dense_max_bytes = int64_t(256) << 20;  // above this the field is block-sparse
  int threads = 0;                               // 0: all hardware threads
  bool show_progress = false;                    // progress bar on stderr while building
};

// The distance from a cell's centre to the closest occupied cell centre of the map (exactly
// what a KD-tree over OccupancyMap::occupiedPoints() returns there), stored as one byte per cell
// at the map resolution, quantized to max_distance / 255. A query point uses the value of the cell
// it lies in, so an endpoint inside an occupied cell has distance 0.
//
// Built with an exact separable Euclidean distance transform (Felzenszwalb & Huttenlocher) in
// x-y tiles, in parallel. Dense when it fits in dense_max_bytes; otherwise block-sparse: only the
// 8x8x8 blocks within max_distance of an occupied cell are stored, every other block shares one
// "far" block. Cells farther than max_distance have code 255 ("no value"); distance() answers
// those with a PCL KD-tree over the occupied cell centres, built on first use (most users never
// need it, and for large maps it costs more memory and time than the field).
class DistanceField {
 public:
  static constexpr uint8_t kFar = 255;
  static constexpr int kBlock = 8;

  DistanceField(const OccupancyMap& map, const DistanceFieldOptions& options = {});
  ~DistanceField();
  DistanceField(const DistanceField&) = delete;
  DistanceField& operator=(const DistanceField&) = delete;

  // Field distance of the cell containing p [m]; exact KD-tree distance where the field has no value.
  float distance(const Eigen::Vector3f& p) const;
  // Exact distance from p to the closest occupied cell centre (PCL KdTreeFLANN). Thread-safe.
  float exactDistance(const Eigen::Vector3f& p) const;
  // Quantized field code of the cell containing p (kFar outside the field or beyond max_distance).
  uint8_t code(const Eigen::Vector3f& p) const {
    const Eigen::Vector3i c = geometry_.cellOf(p);
    if (!geometry_.contains(c)) return kFar;
    return dense_ ? cells_[size_t(geometry_.index(c))] : sparseCode(c);
  }
  // Distance [m] that a code stands for (max_distance for kFar).
  float codeDistance(uint8_t code) const { return float(code) * quantum_; }
  float quantum() const { return quantum_; }
  double maxDistance() const { return max_distance_; }

  // out[i] = sum_k table[code(poses[i] * points[k])] for i < num_poses: the inner loop of
  // likelihood-field models (one pose transform per particle, compact cells, no KD-tree).
  // `points` holds the num_points points as SoA: x[0..n), y[0..n), z[0..n). Thread-safe.
  void sumTable(const float* table256, const Eigen::Isometry3f* poses, size_t num_poses, const float* xs,
                const float* ys, const float* zs, size_t num_points, double* out) const;

  const GridGeometry& geometry() const { return geometry_; }
  bool isDense() const { return dense_; }
  size_t memoryBytes() const;
  size_t numStoredBlocks() const { return dense_ ? 0 : pool_.size() / (kBlock * kBlock * kBlock) - 1; }
  // Also runs the portable (non-AVX2) inner loop, for tests.
  void sumTablePortable(const float* table256, const Eigen::Isometry3f* poses, size_t num_poses, const float* xs,
                        const float* ys, const float* zs, size_t num_points, double* out) const;
  double buildSeconds() const { return build_seconds_; }

 private:
  uint8_t sparseCode(const Eigen::Vector3i& c) const {
    const int64_t b =
        (c.x() / kBlock) + block_size_.x() * (int64_t(c.y() / kBlock) + block_size_.y() * int64_t(c.z() / kBlock));
    const int local = (c.x() % kBlock) + kBlock * ((c.y() % kBlock) + kBlock * (c.z() % kBlock));
    return pool_[size_t(block_table_[size_t(b)]) * kBlock * kBlock * kBlock + size_t(local)];
  }
  void build(const OccupancyMap& map, const DistanceFieldOptions& options);
  template <bool kDense>
  void sumTableImpl(const float* table256, const Eigen::Isometry3f* poses, size_t num_poses, const float* xs,
                    const float* ys, const float* zs, size_t num_points, double* out) const;

  GridGeometry geometry_;
  double max_distance_;
  float quantum_;
  bool dense_ = true;
  std::vector<uint8_t> cells_;  // dense: one code per cell, plus one kFar cell at the end
  Eigen::Matrix<int64_t, 3, 1> block_size_;
  std::vector<uint32_t> block_table_;  // sparse: block -> index into pool_ (0: the far block), plus one far entry
  std::vector<uint8_t> pool_;          // sparse: 512-byte blocks, block 0 is all kFar
  uint32_t outside_index_ = 0;         // dense: the kFar cell; sparse: the table entry of the far block
  struct KdTree;
  const KdTree& kdtree() const;
  std::vector<Eigen::Vector3f> points_;  // occupied cell centres, for the KD-tree
  mutable std::once_flag kdtree_once_;
  mutable std::unique_ptr<KdTree> kdtree_;
  double build_seconds_ = 0;
};

}  // namespace hmcl::map
