#include "hmcl/sim/map_export.hpp"

#include <octomap/OcTree.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <stdexcept>

namespace hmcl::sim {

std::unique_ptr<octomap::OcTree> buildOctoMap(const World& world, double resolution) {
  auto tree = std::make_unique<octomap::OcTree>(resolution);
  for (const Eigen::Vector3d& p : world.sampleSurfaces(0.5 * resolution)) {
    tree->updateNode(octomap::point3d(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())), true,
                     /*lazy_eval=*/true);
  }
  tree->updateInnerOccupancy();
  tree->prune();
  return tree;
}

void writeOctoMap(const octomap::OcTree& tree, const std::string& path) {
  if (!const_cast<octomap::OcTree&>(tree).writeBinary(path)) throw std::runtime_error(path + ": cannot write the OctoMap");
}

size_t writeSurfaceCloud(const World& world, double spacing, const std::string& path) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  for (const Eigen::Vector3d& p : world.sampleSurfaces(spacing)) {
    cloud.push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
  }
  if (cloud.empty() || pcl::io::savePCDFileBinary(path, cloud) != 0) throw std::runtime_error(path + ": cannot write the point cloud");
  return cloud.size();
}

}  // namespace hmcl::sim
