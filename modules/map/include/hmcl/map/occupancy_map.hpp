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
  // resolution); .pcd / .ply via PCL, as fromPointCloud at `point_cloud_resolution`.
  // Throws MapError for a missing, unreadable, corrupt or empty file or an unknown extension.
  static OccupancyMap load(const std::string& path, double point_cloud_resolution = 0.05);
  // Voxelizes points (map frame) at `resolution`; non-finite points and points beyond ±2^30 cells are
  // skipped. A voxel map: its surface points are the cell centres.
  static OccupancyMap fromPoints(const std::vector<Eigen::Vector3f>& points, double resolution);
  // A measured point cloud: voxelized like fromPoints, and the finite points are kept as the
  // surface points, so distance fields measure to them (sub-voxel exact), not to cell centres.
  static OccupancyMap fromPointCloud(const std::vector<Eigen::Vector3f>& points, double resolution,
                                     std::string source = "<cloud>");

  double resolution() const { return resolution_; }
  // The union of the occupied cells' boxes.
  Eigen::AlignedBox3d bounds() const { return bounds_; }
  // Cell centres, map frame [m], sorted by (z, y, x) cell key, no duplicates.
  const std::vector<Eigen::Vector3f>& occupiedPoints() const { return points_; }
  // Where the surfaces are, map frame [m]: the cloud's points for point-cloud maps, else the
  // occupied cell centres.
  const std::vector<Eigen::Vector3f>& surfacePoints() const { return cloud_points_.empty() ? points_ : cloud_points_; }
  // True for maps from point clouds (.pcd, .ply, fromPointCloud), whose surface points lie
  // anywhere inside their cells.
  bool isPointCloud() const { return !cloud_points_.empty(); }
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
  std::vector<Eigen::Vector3f> cloud_points_;  // finite input points of point-cloud maps
  std::string source_;
  std::shared_ptr<const octomap::OcTree> octree_;
};

}  // namespace hmcl::map
