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
    tree->updateNode(octomap::point3d(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())),
                     true,
                     /*lazy_eval=*/true);
  }
  tree->updateInnerOccupancy();
  tree->prune();
  return tree;
}

void writeOctoMap(const octomap::OcTree& tree, const std::string& path) {
  if (!const_cast<octomap::OcTree&>(tree).writeBinary(path))
    throw std::runtime_error(path + ": cannot write the OctoMap");
}

size_t writeSurfaceCloud(const World& world, double spacing, const std::string& path) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  for (const Eigen::Vector3d& p : world.sampleSurfaces(spacing)) {
    cloud.push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
  }
  if (cloud.empty() || pcl::io::savePCDFileBinary(path, cloud) != 0)
    throw std::runtime_error(path + ": cannot write the point cloud");
  return cloud.size();
}

}  // namespace hmcl::sim

#include <cmath>
#include <fstream>
#include <limits>

namespace hmcl::sim {

HeightMap topView(const World& world, double cell, double z_top) {
  HeightMap map;
  const Eigen::AlignedBox3d b = world.bounds();
  map.cell = cell;
  map.x0 = b.min().x();
  map.y0 = b.min().y();
  map.nx = static_cast<int>(std::ceil(b.sizes().x() / cell));
  map.ny = static_cast<int>(std::ceil(b.sizes().y() / cell));
  const double depth = z_top - b.min().z() + 0.1;
  map.height.resize(static_cast<size_t>(map.nx) * static_cast<size_t>(map.ny));
  for (int j = 0; j < map.ny; ++j) {
    for (int i = 0; i < map.nx; ++i) {
      const auto z = world.groundHeight(map.x0 + (i + 0.5) * cell, map.y0 + (j + 0.5) * cell, z_top, depth);
      map.height[static_cast<size_t>(j) * map.nx + i] =
          z ? static_cast<float>(*z) : std::numeric_limits<float>::quiet_NaN();
    }
  }
  return map;
}

void writeHeightMap(const HeightMap& map, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write");
  for (int j = 0; j < map.ny; ++j) {
    for (int i = 0; i < map.nx; ++i) {
      const float h = map.height[static_cast<size_t>(j) * map.nx + i];
      out << map.x0 + (i + 0.5) * map.cell << ' ' << map.y0 + (j + 0.5) * map.cell << ' ';
      if (std::isnan(h)) {
        out << "NaN\n";
      } else {
        out << h << '\n';
      }
    }
    out << '\n';
  }
}

}  // namespace hmcl::sim
