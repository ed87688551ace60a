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
