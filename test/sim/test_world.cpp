// Worlds, ray casting, sensors against known geometry, exported maps.
#include "sim_fixture.hpp"

#include "hmcl/sim/map_export.hpp"
#include "hmcl/sim/sensors.hpp"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <pcl/io/pcd_io.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#include <cmath>
#include <random>

namespace hmcl::sim {
namespace {

using testing::kKnownRoomYaml;
using testing::loadWorldFile;
using testing::sourcePath;
using testing::writeTemp;

// testing::kKnownRoomYaml.
std::unique_ptr<World> knownRoom() {
  const std::string path = writeTemp("room.yaml", kKnownRoomYaml);
  return loadWorldFile(path);
}

Eigen::Isometry3d poseAt(double x, double y, double z, double yaw) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = Eigen::Vector3d(x, y, z);
  p.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return p;
}

TEST(SimWorld, BvhRayCastingEqualsBruteForceOverAllBoxes) {
  const auto world = loadWorldFile(sourcePath("config/worlds/office.yaml"));
  const auto& boxes = dynamic_cast<const BoxWorld&>(*world).boxes();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> ux(0.2, 7.8), uy(0.2, 5.8), uz(0.05, 2.0), ua(-M_PI, M_PI), ue(-1.2, 1.2);
  int hits = 0;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d o(ux(rng), uy(rng), uz(rng));
    const double a = ua(rng), e = ue(rng);
    const Eigen::Vector3d d(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
    double brute = kNoHit;
    for (const Box& b : boxes) brute = std::min(brute, b.intersect(o, d, 10.0));
    const double bvh = world->castRay(o, d, 10.0);
    if (brute == kNoHit) {
      EXPECT_EQ(bvh, kNoHit);
    } else {
      ++hits;
      EXPECT_NEAR(bvh, brute, 1e-12);
    }
  }
  EXPECT_GT(hits, 2000);  // walls and floor (no ceiling): most rays hit something
}

TEST(SimWorld, StaircaseStepsHaveTheConfiguredRiseAndRun) {
  const auto world = loadWorldFile(sourcePath("config/worlds/two_level.yaml"));
  // Step i (1..8) spans x in [2.0 + (i-1)·0.14, 2.0 + i·0.14], top at i·0.04.
  for (int i = 1; i <= 8; ++i) {
    const double x = 2.0 + (i - 0.5) * 0.14;
    const auto z = world->groundHeight(x, 2.5, 1.0);
    ASSERT_TRUE(z);
    EXPECT_NEAR(*z, 0.04 * i, 1e-9) << "step " << i;
  }
  EXPECT_NEAR(*world->groundHeight(1.0, 2.5, 1.0), 0.0, 1e-9);
  EXPECT_NEAR(*world->groundHeight(5.0, 2.5, 1.0), 0.32, 1e-9);
}

TEST(SimLaser, MeasuresTheKnownWallDistancesWithinNoise) {
  const auto room = knownRoom();
  LaserParams p;  // defaults: 683 beams over 240 deg, sigma 1 cm + 0.5 %/m, 1 % dropouts
  Rng rng(3);
  // Laser at (1, 1, 0.5), facing +x: walls at 3 m ahead (beam 0 deg), 2 m left (+90), 1 m right (-90).
  const LaserScan scan = simulateLaser(*room, poseAt(1.0, 1.0, 0.5, 0.0), p, rng);
  ASSERT_EQ(scan.ranges.size(), 683u);
  EXPECT_NEAR(scan.angle0, -120.0 * M_PI / 180.0, 1e-12);
  EXPECT_NEAR(scan.angle0 + 682 * scan.angle_step, 120.0 * M_PI / 180.0, 1e-12);
  int checked = 0, dropouts = 0;
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    const double a = scan.angle0 + i * scan.angle_step, c = std::cos(a), s = std::sin(a);
    // Distance to the first wall along the beam in the horizontal plane.
    double expected = 1e9;
    if (c > 1e-9) expected = std::min(expected, 3.0 / c);
    if (c < -1e-9) expected = std::min(expected, -1.0 / c);
    if (s > 1e-9) expected = std::min(expected, 2.0 / s);
    if (s < -1e-9) expected = std::min(expected, -1.0 / s);
    const float r = scan.ranges[i];
    if (r == 0.0f) {
      ++dropouts;
      continue;
    }
    if (expected > p.max_range || r == static_cast<float>(p.max_range)) continue;  // no return / spurious max
    const double sigma = p.range_sigma + p.range_sigma_per_m * expected;
    EXPECT_NEAR(r, expected, 4.5 * sigma) << "beam " << i;
    ++checked;
  }
  EXPECT_GT(checked, 640);
  EXPECT_LT(dropouts, 25);  // 1 % of 683 expected
  // The three principal directions, beam by beam.
  const size_t ahead = 341, left = 341 + 256, right = 341 - 256;  // 0, +90, -90 deg (682 steps over 240 deg)
  EXPECT_NEAR(scan.angle0 + ahead * scan.angle_step, 0.0, 1e-9);
  for (auto [beam, d] : {std::pair<size_t, double>{ahead, 3.0}, {left, 2.0}, {right, 1.0}}) {
    if (scan.ranges[beam] > 0) {
      EXPECT_NEAR(scan.ranges[beam], d, 4.5 * (0.01 + 0.005 * d));
    }
  }
}

TEST(SimLaser, BeyondMaxRangeGivesMaxRangeAndTooCloseGivesNoReturn) {
  const auto room = knownRoom();
  LaserParams p;
  p.dropout_probability = 0;
  p.max_range_probability = 0;
  p.max_range = 1.5;
  Rng rng(5);
  const LaserScan scan = simulateLaser(*room, poseAt(1.0, 1.0, 0.5, 0.0), p, rng);
  EXPECT_FLOAT_EQ(scan.ranges[341], 1.5f);  // the wall ahead is 3 m away
  p.min_range = 1.2;                        // the wall on the right (1 m) is now too close
  const LaserScan close = simulateLaser(*room, poseAt(1.0, 1.0, 0.5, 0.0), p, rng);
  EXPECT_FLOAT_EQ(close.ranges[341 - 256], 0.0f);
}

double distanceToNearestBoxSurface(const BoxWorld& world, const Eigen::Vector3d& p) {
  double best = 1e9;
  for (const Box& b : world.boxes()) {
    const double c = std::cos(b.yaw), s = std::sin(b.yaw);
    const Eigen::Vector3d d = p - b.center;
    const Eigen::Vector3d local(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
    const Eigen::Vector3d q = local.cwiseAbs() - b.half_size;
    const double outside = q.cwiseMax(0.0).norm(), inside = std::min(q.maxCoeff(), 0.0);
    best = std::min(best, std::abs(outside + inside));
  }
  return best;
}

TEST(SimDepth, PointsLieOnTheSurfaces) {
  const auto world = loadWorldFile(sourcePath("config/worlds/office.yaml"));
  const auto& boxes = dynamic_cast<const BoxWorld&>(*world);
  // Camera at head height near the table, looking at it and the far wall, slightly down.
  Eigen::Isometry3d camera = poseAt(2.0, 2.0, 0.6, 0.3);
  camera.linear() = camera.linear() * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix();
  DepthParams p;
  p.dropout_probability = 0.0;
  p.depth_sigma_per_m2 = 0.0;
  Rng rng(1);
  const auto exact = simulateDepth(*world, camera, p, rng);
  ASSERT_GT(exact.size(), 160u * 120u * 7 / 10);  // the rest is beyond 4.5 m
  for (const auto& q : exact) {
    const Eigen::Vector3d in_map = camera * q.cast<double>();
    ASSERT_LT(distanceToNearestBoxSurface(boxes, in_map), 1e-5) << in_map.transpose();
    ASSERT_GE(q.x(), p.min_depth - 1e-6);
    ASSERT_LE(q.x(), p.max_depth + 1e-6);
  }
  // With the default noise, points stay within 4.5 sigma(depth) = 4.5 · k · depth² of the surface.
  DepthParams noisy;
  const auto measured = simulateDepth(*world, camera, noisy, rng);
  EXPECT_NEAR(static_cast<double>(measured.size()) / exact.size(), 0.99, 0.01);
  for (const auto& q : measured) {
    const double depth = q.x();
    const Eigen::Vector3d in_map = camera * q.cast<double>();
    ASSERT_LT(distanceToNearestBoxSurface(boxes, in_map), 4.5 * noisy.depth_sigma_per_m2 * depth * depth * 1.2 + 1e-4);
  }
}

TEST(SimMaps, OctoMapAndCloudCoverEverySurfaceSample) {
  const auto world = loadWorldFile(sourcePath("config/worlds/office.yaml"));
  const double resolution = 0.05;
  const auto tree = buildOctoMap(*world, resolution);
  EXPECT_DOUBLE_EQ(tree->getResolution(), resolution);
  const std::string bt = testing::tempPath("office.bt");
  writeOctoMap(*tree, bt);
  octomap::OcTree loaded(bt);
  // Samples on another grid than the one the map was built from.
  const auto samples = world->sampleSurfaces(0.037);
  ASSERT_GT(samples.size(), 100000u);
  for (const auto& s : samples) {
    // The sample's voxel or one of its 26 neighbours (by key: coordinates on voxel boundaries are
    // assigned by float rounding either way).
    const octomap::OcTreeKey key = loaded.coordToKey(octomap::point3d(s.x(), s.y(), s.z()));
    bool covered = false;
    for (int dx = -1; dx <= 1 && !covered; ++dx)
      for (int dy = -1; dy <= 1 && !covered; ++dy)
        for (int dz = -1; dz <= 1 && !covered; ++dz) {
          const octomap::OcTreeKey k(key[0] + dx, key[1] + dy, key[2] + dz);
          const octomap::OcTreeNode* n = loaded.search(k);
          covered = n && loaded.isNodeOccupied(n);
        }
    ASSERT_TRUE(covered) << "surface sample " << s.transpose() << " has no occupied voxel within one voxel";
  }
  // Nothing occupied far from the surfaces: every occupied voxel centre is within a voxel diagonal of one.
  const auto& boxes = dynamic_cast<const BoxWorld&>(*world);
  int occupied = 0;
  for (auto it = loaded.begin_leafs(); it != loaded.end_leafs(); ++it) {
    if (!loaded.isNodeOccupied(*it)) continue;
    ++occupied;
    const Eigen::Vector3d c(it.getX(), it.getY(), it.getZ());
    ASSERT_LT(distanceToNearestBoxSurface(boxes, c), 0.5 * std::sqrt(3.0) * it.getSize() + 1e-6);
  }
  EXPECT_GT(occupied, 10000);

  const std::string pcd = testing::tempPath("office.pcd");
  const size_t n = writeSurfaceCloud(*world, 0.05, pcd);
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  ASSERT_EQ(pcl::io::loadPCDFile(pcd, *cloud), 0);
  ASSERT_EQ(cloud->size(), n);
  pcl::KdTreeFLANN<pcl::PointXYZ> kdtree;
  kdtree.setInputCloud(cloud);
  std::vector<int> index(1);
  std::vector<float> sq(1);
  for (size_t i = 0; i < samples.size(); i += 7) {
    const pcl::PointXYZ q(samples[i].x(), samples[i].y(), samples[i].z());
    ASSERT_EQ(kdtree.nearestKSearch(q, 1, index, sq), 1);
    ASSERT_LT(std::sqrt(sq[0]), 0.05) << samples[i].transpose();
  }
}

TEST(SimMaps, ExistingOctoMapWorldCastsRaysOnItsVoxels) {
  const std::string bt = std::string(HMCL_SHARED_DATA_DIR) + "/maps/geb079.bt";
  if (!std::filesystem::exists(bt)) GTEST_SKIP() << "third-party map " << bt << " not present";
  const auto world = loadWorldFile(sourcePath("config/worlds/geb079.yaml"));
  const auto& tree = dynamic_cast<const OctoMapWorld&>(*world).tree();
  EXPECT_NEAR(tree.getResolution(), 0.08, 1e-6);
  // Rays along the corridor end on occupied voxels, on their faces (entry point within the voxel).
  int hits = 0;
  for (double a = -1.0; a <= 1.0; a += 0.05) {
    const Eigen::Vector3d o(-5.0, -0.6, 0.6), d(std::cos(a), std::sin(a), 0.0);
    const double r = world->castRay(o, d, 30.0);
    if (r == kNoHit) continue;
    ++hits;
    const Eigen::Vector3d p = o + d * (r + 1e-4);
    const octomap::OcTreeNode* n = tree.search(p.x(), p.y(), p.z());
    ASSERT_TRUE(n && tree.isNodeOccupied(n));
    const Eigen::Vector3d before = o + d * (r - 0.01);
    const octomap::OcTreeNode* m = tree.search(before.x(), before.y(), before.z());
    EXPECT_FALSE(m && tree.isNodeOccupied(m));
  }
  EXPECT_GT(hits, 35);
  EXPECT_NEAR(*world->groundHeight(-4.0, -0.6, 0.5), 0.0, 1e-9);  // the configured floor plane
}

TEST(SimConfig, ErrorsNameTheFileAndKey) {
  const std::string bad = writeTemp("bad_world.yaml", R"(
world:
  name: bad
  walls:
    - {from: [0, 0], to: [1, 0], hieght: 2.0}
)");
  try {
    loadWorldFile(bad);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bad_world.yaml:5"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("world.walls[0].hieght"), std::string::npos) << e.what();
  }
  const std::string short_vector =
      writeTemp("bad_world2.yaml", "world:\n  name: b\n  boxes:\n    - {center: [1, 2], size: [1, 1, 1]}\n");
  try {
    loadWorldFile(short_vector);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("world.boxes[0].center"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hmcl::sim
