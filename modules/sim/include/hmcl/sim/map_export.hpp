// The maps the localizer gets: an OctoMap built by inserting surface samples of the world and a
// point cloud sampled on the surfaces. Never the world's primitives themselves.
#pragma once

#include "hmcl/sim/world.hpp"

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace octomap {
class OcTree;
}

namespace hmcl::sim {

// Occupied voxels at every surface sample (samples spaced half a voxel apart), pruned.
std::unique_ptr<octomap::OcTree> buildOctoMap(const World& world, double resolution);
// Writes a binary OctoMap; throws std::runtime_error naming the file on failure.
void writeOctoMap(const octomap::OcTree& tree, const std::string& path);
// Surface samples `spacing` apart as a binary PCD (pcl::PointXYZ); returns the number of points.
size_t writeSurfaceCloud(const World& world, double spacing, const std::string& path);

}  // namespace hmcl::sim

namespace hmcl::sim {

// Top view for pictures: height of the first surface below z_top on a grid over the world's
// bounds (NaN where nothing is hit), row-major from (min x, min y), `cell` apart.
struct HeightMap {
  double x0 = 0, y0 = 0, cell = 0.05;
  int nx = 0, ny = 0;
  std::vector<float> height;
};
HeightMap topView(const World& world, double cell, double z_top);
// Writes "x y height" rows for gnuplot (`plot FILE with image`), blank line between grid rows.
void writeHeightMap(const HeightMap& map, const std::string& path);

}  // namespace hmcl::sim
