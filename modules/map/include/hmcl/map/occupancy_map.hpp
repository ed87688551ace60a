// The localizer's map: the occupied cells of a 3D map at one resolution, in the map frame.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace octomap {
class OcTree;
}

namespace hmcl::map {

// Any problem with a map file or map data. The message names the file and what is wrong.
class MapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Occupied cells on an axis-aligned grid whose cell boundaries lie at integer multiples of the
// resolution (the OctoMap convention), so cell centres are (k + 0.5) * resolution.
// The map frame is the frame the map file is expressed in (for OctoMaps, the OctoMap's frame).
class OccupancyMap {
 public:
  // .bt / .ot via liboctomap (every occupied leaf, pruned leaves expanded to the finest
  // resolution); .pcd / .ply via PCL, voxelized at `point_cloud_resolution`.
  // Throws MapError for a missing, unreadable, corrupt or empty file or an unknown extension.
  static OccupancyMap load(const std::string& path, double point_cloud_resolution = 0.05);
  // Voxelizes points (map frame) at `resolution`; non-finite points and points beyond ±2^30 cells are skipped.
  static OccupancyMap fromPoints(const std::vector<Eigen::Vector3f>& points, double resolution);

  double resolution() const { return resolution_; }
  // The union of the occupied cells' boxes.
  Eigen::AlignedBox3d bounds() const { return bounds_; }
  // Cell centres, map frame [m], sorted by (z, y, x) cell key, no duplicates.
  const std::vector<Eigen::Vector3f>& occupiedPoints() const { return points_; }
  // Where the map came from (a file path or "<points>"), for messages.
  const std::string& source() const { return source_; }

  // The OctoMap the map was loaded from, or nullptr for point-cloud maps. Kept as the
  // reference for tests and benchmarks (OcTree::castRay).
  std::shared_ptr<const octomap::OcTree> sourceOcTree() const { return octree_; }
  // A fresh OcTree (same resolution) holding exactly the occupied cells.
  std::shared_ptr<octomap::OcTree> toOcTree() const;

 private:
  OccupancyMap() = default;
  static OccupancyMap fromCellKeys(std::vector<Eigen::Vector3i> keys, double resolution, std::string source);

  double resolution_ = 0.05;
  Eigen::AlignedBox3d bounds_;
  std::vector<Eigen::Vector3f> points_;
  std::string source_;
  std::shared_ptr<const octomap::OcTree> octree_;
};

}  // namespace hmcl::map
