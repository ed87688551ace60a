// Map loading and errors, the distance field against the exact KD-tree, the DDA caster against
// OcTree::castRay.
#include "hmcl/map/distance_field.hpp"
#include "hmcl/map/occupancy_grid.hpp"
#include "hmcl/map/occupancy_map.hpp"
#include "hmcl/sim/map_export.hpp"
#include "hmcl/sim/world.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>

namespace {

using hmcl::map::DistanceField;
using hmcl::map::DistanceFieldMethod;
using hmcl::map::DistanceFieldOptions;
using hmcl::map::NearestPoints;
using hmcl::map::MapError;
using hmcl::map::OccupancyGrid;
using hmcl::map::OccupancyMap;
using ::testing::HasSubstr;

const std::string kGeb079 = std::string(HMCL_SHARED_DATA_DIR) + "/maps/geb079.bt";

class MapFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("hmcl_map_test_" + std::to_string(::getpid()) + "_" +
                                                     ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const std::string& bytes) const {
    std::ofstream(path(name), std::ios::binary) << bytes;
    return path(name);
  }
  std::filesystem::path dir_;
};

std::string loadError(const std::string& path) {
  try {
    OccupancyMap::load(path);
  } catch (const MapError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no MapError for " << path;
  return "";
}

const OccupancyMap& geb079() {
  static const OccupancyMap map = OccupancyMap::load(kGeb079);
  return map;
}

#define SKIP_WITHOUT_GEB079() \
  if (!std::filesystem::exists(kGeb079)) GTEST_SKIP() << "shared test map " << kGeb079 << " not found"

TEST(OccupancyMapTest, LoadsRealOctoMap) {
  SKIP_WITHOUT_GEB079();
  const OccupancyMap& map = geb079();
  EXPECT_DOUBLE_EQ(map.resolution(), 0.08);
  EXPECT_EQ(map.occupiedPoints().size(), 185673u);  // every occupied leaf, pruned ones expanded
  ASSERT_NE(map.sourceOcTree(), nullptr);
  // Every cell centre is occupied in the source tree, and lies on the 8 cm grid.
  for (size_t i = 0; i < map.occupiedPoints().size(); i += 997) {
    const Eigen::Vector3f& p = map.occupiedPoints()[i];
    const octomap::OcTreeNode* node = map.sourceOcTree()->search(p.x(), p.y(), p.z());
    ASSERT_NE(node, nullptr);
    EXPECT_TRUE(map.sourceOcTree()->isNodeOccupied(node));
    EXPECT_NEAR(std::fmod(std::abs(p.x()) / 0.08, 1.0), 0.5, 1e-3);
  }
  EXPECT_GT(map.bounds().sizes().x(), 5.0);
  EXPECT_TRUE(map.bounds().contains(map.occupiedPoints().front().cast<double>()));
}

// Found by the map_pcd / map_ply fuzzers: a 1e30 coordinate made the cell index cast undefined.
TEST(OccupancyMapTest, PointsBeyondTheCellIndexRangeAreSkipped) {
  const auto map = OccupancyMap::fromPoints({{1.f, 1.f, 1.f}, {1e30f, 0.f, 0.f}, {-8.3e35f, 1.f, 1.f}}, 0.05);
  EXPECT_EQ(map.occupiedPoints().size(), 1u);
  EXPECT_LT(map.bounds().max().x(), 2.0);
}

TEST_F(MapFileTest, PointCloudFilesAreVoxelized) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  cloud.push_back(pcl::PointXYZ(0.01f, 0.01f, 0.01f));
  cloud.push_back(pcl::PointXYZ(0.02f, 0.03f, 0.04f));  // same 5 cm cell
  cloud.push_back(pcl::PointXYZ(1.01f, -0.02f, 0.49f));
  cloud.push_back(pcl::PointXYZ(std::nanf(""), 0, 0));
  pcl::io::savePCDFileBinary(path("a.pcd"), cloud);
  pcl::io::savePLYFileASCII(path("a.ply"), cloud);
  for (const auto& name : {"a.pcd", "a.ply"}) {
    const OccupancyMap map = OccupancyMap::load(path(name), 0.05);
    ASSERT_EQ(map.occupiedPoints().size(), 2u) << name;
    EXPECT_TRUE(map.occupiedPoints()[0].isApprox(Eigen::Vector3f(1.025f, -0.025f, 0.475f)) ||
                map.occupiedPoints()[1].isApprox(Eigen::Vector3f(1.025f, -0.025f, 0.475f)));
    EXPECT_NEAR(map.bounds().min().y(), -0.05, 1e-9);
    EXPECT_NEAR(map.bounds().max().x(), 1.05, 1e-6);
    EXPECT_EQ(map.sourceOcTree(), nullptr);
  }
}

// Found by the map_ply fuzzer: PCL sizes the cloud by the header's width × height, and a PLY
// camera element's viewport is that size; 10⁵ × 10⁵ made PCL allocate 1.2·10¹¹ bytes.
TEST_F(MapFileTest, APlyWhoseCameraClaimsMorePointsThanItHoldsIsCorrupt) {
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
      "element camera 1\nproperty float view_px\nproperty float view_py\nproperty float view_pz\n"
      "property float x_axisx\nproperty float x_axisy\nproperty float x_axisz\nproperty float y_axisx\n"
      "property float y_axisy\nproperty float y_axisz\nproperty float z_axisx\nproperty float z_axisy\n"
      "property float z_axisz\nproperty float focal\nproperty float scalex\nproperty float scaley\n"
      "property float centerx\nproperty float centery\nproperty int viewportx\nproperty int viewporty\n"
      "property float k1\nproperty float k2\nend_header\n0 0 0\n1 1 1\n"
      "0 0 0 1 0 0 0 1 0 0 0 1 0 0 0 0 0 100000 100000 0 0\n";
  EXPECT_EQ(loadError(write("huge_camera.ply", ply)),
            path("huge_camera.ply") + ": corrupt ply file (its header claims 10000000000 points, its data holds 2)");
  // The same file with the camera of its two points loads.
  std::string fine = ply;
  fine.replace(fine.find("100000 100000"), 13, "2 1");
  EXPECT_EQ(OccupancyMap::load(write("camera.ply", fine), 0.05).occupiedPoints().size(), 2u);
  // A camera of no pixels: no point to read (PCL would index point 0 of an empty cloud).
  std::string none = ply;
  none.replace(none.find("100000 100000"), 13, "0 0");
  EXPECT_EQ(loadError(write("no_camera.ply", none)),
            path("no_camera.ply") + ": map has no occupied cells (nothing to localize against)");
}

// Found by the map_ply fuzzer: PCL's reader allocates an element's items as its header counts them.
TEST_F(MapFileTest, APlyElementCountBeyondTheFileSizeIsCorrupt) {
  const std::string ply = "ply\nformat ascii 1.0\nelement vertex 1000000000\nproperty float x\nproperty float y\n"
                          "property float z\nend_header\n0 0 0\n";
  EXPECT_EQ(loadError(write("many.ply", ply)),
            path("many.ply") + ": corrupt ply file (element 'vertex' claims 1000000000 items in a " +
                std::to_string(ply.size()) + "-byte file)");
}

// Found by the map_pcd fuzzer: PCL's header parser allocates POINTS × the point's bytes.
TEST_F(MapFileTest, APcdClaimingMorePointsThanItsFileHoldsIsCorrupt) {
  const std::string pcd = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                          "WIDTH 1088\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 108800003\nDATA ascii\n0 0 0\n";
  EXPECT_EQ(loadError(write("many.pcd", pcd)), path("many.pcd") + ": corrupt pcd file (its header claims 108800003 points in a " +
                                                  std::to_string(pcd.size()) + "-byte file)");
}

// PCL reads an overlong SIZE as INT_MAX and sized one point 2 GB by it while reading the header
// (found by fuzzing); every number PCL sizes memory by must be a plain, plausible integer.
TEST_F(MapFileTest, APcdHeaderNumberThatIsNotAPlainIntegerIsCorrupt) {
  const std::string head = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\n";
  const std::string tail = "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n0 0 0\n";
  EXPECT_EQ(loadError(write("huge.pcd", head + "SIZE 4" + std::string(80, '9') + " 4 0\nPOINTS 1biPOINTS\n")),
            path("huge.pcd") + ": corrupt pcd file (bad SIZE value '4" + std::string(23, '9') + "')");
  EXPECT_EQ(loadError(write("size16.pcd", head + "SIZE 4 4 16\nTYPE F F F\nCOUNT 1 1 1\n" + tail)),
            path("size16.pcd") + ": corrupt pcd file (bad SIZE value '16')");
  EXPECT_EQ(loadError(write("count0.pcd", head + "SIZE 4 4 4\nTYPE F F F\nCOUNT 1 0 1\n" + tail)),
            path("count0.pcd") + ": corrupt pcd file (bad COUNT value '0')");
  EXPECT_EQ(loadError(write("points.pcd", head + "SIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nPOINTS 1biPOINTSnf\n" + tail)),
            path("points.pcd") + ": corrupt pcd file (bad POINTS value '1biPOINTSnf')");
  // The claim is checked where PCL allocates it, at POINTS, not only once the header ends.
  const std::string wide = head + "SIZE 4 4 8\nTYPE F F F\nCOUNT 1 1 50\nPOINTS 30\n";
  EXPECT_EQ(loadError(write("wide.pcd", wide)),
            path("wide.pcd") + ": corrupt pcd file (its header claims 30 points in a " + std::to_string(wide.size()) + "-byte file)");
  // The same header with honest numbers loads.
  const OccupancyMap map = OccupancyMap::load(write("fine.pcd", head + "SIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n" + tail), 0.1);
  EXPECT_EQ(map.occupiedPoints().size(), 1u);
}

TEST_F(MapFileTest, OtFilesAndOcTreeRoundTrip) {
  const OccupancyMap map = OccupancyMap::fromPoints({{0.1f, 0.2f, 0.3f}, {-1.f, 2.f, 0.f}}, 0.1);
  std::shared_ptr<octomap::OcTree> tree = map.toOcTree();
  ASSERT_TRUE(tree->write(path("m.ot")));
  ASSERT_TRUE(tree->writeBinary(path("m.bt")));
  for (const auto& name : {"m.ot", "m.bt"}) {
    const OccupancyMap loaded = OccupancyMap::load(path(name));
    EXPECT_EQ(loaded.occupiedPoints(), map.occupiedPoints()) << name;
    EXPECT_DOUBLE_EQ(loaded.resolution(), 0.1);
  }
}

TEST_F(MapFileTest, BadFilesGiveClearErrors) {
  EXPECT_EQ(loadError(path("none.bt")), path("none.bt") + ": map file not found");
  EXPECT_EQ(loadError(write("empty.bt", "")), path("empty.bt") + ": map file is empty (0 bytes)");
  EXPECT_THAT(loadError(write("text.bt", "hello world\n")),
              HasSubstr(path("text.bt") + ": not an OctoMap binary (.bt) file"));
  EXPECT_THAT(loadError(write("bad.ot", "garbage\n")), HasSubstr(path("bad.ot") + ": not an OctoMap (.ot) file"));
  EXPECT_THAT(loadError(write("m.xyz", "1 2 3\n")), HasSubstr("unknown map file extension '.xyz'"));
  EXPECT_THAT(loadError(write("bad.pcd", "this is not a pcd\n")),
              HasSubstr(path("bad.pcd") + ": corrupt or unreadable pcd"));
  EXPECT_EQ(loadError(write("bad.ply", "solid cube\n")),
            path("bad.ply") + ": not a PLY file (first line is not 'ply')");
  EXPECT_EQ(loadError(dir_.string() + "/"), dir_.string() + "/: is a directory, not a map file");
  // A .bt with a valid header but no body / a truncated body.
  EXPECT_THAT(loadError(write("trunc.bt", "# Octomap OcTree binary file\nid OcTree\nsize 10\nres 0.1\ndata\n")),
              HasSubstr(path("trunc.bt")));
  // A valid tree with nothing occupied.
  octomap::OcTree free_tree(0.1);
  free_tree.updateNode(octomap::point3d(0, 0, 0), false);
  free_tree.writeBinary(path("free.bt"));
  EXPECT_EQ(loadError(path("free.bt")), path("free.bt") + ": map has no occupied cells (nothing to localize against)");
  pcl::PointCloud<pcl::PointXYZ> nan_cloud;
  nan_cloud.push_back(pcl::PointXYZ(std::nanf(""), 0, 0));
  pcl::io::savePCDFileASCII(path("nan.pcd"), nan_cloud);
  EXPECT_THAT(loadError(path("nan.pcd")), HasSubstr("no occupied cells"));
  if (std::filesystem::exists(kGeb079)) {
    std::ifstream in(kGeb079, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_THAT(loadError(write("cut.bt", bytes.substr(0, bytes.size() / 3))), HasSubstr(path("cut.bt") + ": corrupt"));
  }
}

// Field distances equal exact KD-tree distances; a point differs from its cell's centre by at
// most half the cell diagonal, which bounds the error of a nearest-cell field.
void expectFieldMatchesKdTree(const OccupancyMap& map, const DistanceField& field, int samples) {
  const NearestPoints nearest(map.surfacePoints());
  std::mt19937 rng(42);
  const Eigen::AlignedBox3d box = map.bounds();
  std::uniform_real_distribution<double> ux(box.min().x() - 0.5, box.max().x() + 0.5),
      uy(box.min().y() - 0.5, box.max().y() + 0.5), uz(box.min().z() - 0.5, box.max().z() + 0.5);
  const double res = map.resolution();
  const float half_diagonal = float(0.5 * std::sqrt(3.0) * res);
  int valued = 0, within_half_voxel = 0;
  double max_centre_error = 0;
  for (int i = 0; i < samples; ++i) {
    const Eigen::Vector3f p(float(ux(rng)), float(uy(rng)), float(uz(rng)));
    const float exact = nearest.distance(p);
    const uint8_t code = field.code(p);
    if (code == DistanceField::kFar) {
      EXPECT_GE(exact, field.maxDistance() - half_diagonal - field.quantum()) << p.transpose();
      EXPECT_EQ(field.distance(p), float(field.maxDistance()));  // saturated beyond the band
      continue;
    }
    ++valued;
    ASSERT_NEAR(field.distance(p), exact, half_diagonal + field.quantum() / 2) << p.transpose();
    within_half_voxel += std::abs(field.distance(p) - exact) <= 0.5 * res;
    // At the cell centre the field is the exact KD-tree distance up to quantization.
    const Eigen::Vector3f centre = field.geometry().centre(field.geometry().cellOf(p));
    max_centre_error =
        std::max(max_centre_error, double(std::abs(field.codeDistance(code) - nearest.distance(centre))));
  }
  EXPECT_GT(valued, samples / 10);
  EXPECT_LE(max_centre_error, field.quantum() / 2 + 1e-5);
  // Nearest-cell lookup: ~92 % of random points are within half a voxel edge on geb079.
  EXPECT_GE(within_half_voxel, int(0.9 * valued)) << "of " << valued;
}

TEST(DistanceFieldTest, DenseFieldEqualsKdTreeOnRealMap) {
  SKIP_WITHOUT_GEB079();
  DistanceField field(geb079(), DistanceFieldOptions{1.0});
  EXPECT_TRUE(field.isDense());
  expectFieldMatchesKdTree(geb079(), field, 20000);
}

TEST(DistanceFieldTest, SparseFieldEqualsDenseField) {
  SKIP_WITHOUT_GEB079();
  DistanceFieldOptions sparse_options{0.6};
  sparse_options.dense_max_bytes = 0;
  DistanceField sparse(geb079(), sparse_options);
  DistanceField dense(geb079(), DistanceFieldOptions{0.6});
  ASSERT_FALSE(sparse.isDense());
  EXPECT_LT(sparse.memoryBytes(), dense.memoryBytes());
  std::mt19937 rng(7);
  const Eigen::AlignedBox3d box = geb079().bounds();
  std::uniform_real_distribution<float> u(0, 1);
  for (int i = 0; i < 50000; ++i) {
    const Eigen::Vector3f p =
        (box.min() + (box.sizes().array() * Eigen::Array3d(u(rng), u(rng), u(rng))).matrix()).cast<float>();
    ASSERT_EQ(sparse.code(p), dense.code(p)) << p.transpose();
  }
  expectFieldMatchesKdTree(geb079(), sparse, 5000);
}

TEST(DistanceFieldTest, InsideAnObstacleIsDistanceZero) {
  const OccupancyMap map = OccupancyMap::fromPoints({{0.12f, 0.12f, 0.12f}}, 0.1);
  DistanceField field(map, DistanceFieldOptions{0.5});
  EXPECT_EQ(field.code(Eigen::Vector3f(0.101f, 0.199f, 0.15f)), 0);
  EXPECT_EQ(field.distance(Eigen::Vector3f(0.101f, 0.199f, 0.15f)), 0.f);
  EXPECT_NEAR(field.distance(Eigen::Vector3f(0.45f, 0.15f, 0.15f)), 0.3f, field.quantum());
  EXPECT_EQ(field.distance(Eigen::Vector3f(5.f, 0.15f, 0.15f)), 0.5f);  // saturated at max_distance beyond it
  // sumTable: one pose, three points; table = code.
  float table[256];
  for (int i = 0; i < 256; ++i) table[i] = float(i);
  const Eigen::Isometry3f pose = Eigen::Isometry3f(Eigen::Translation3f(0.1f, 0, 0));
  const float xs[] = {0.05f, 0.25f, 30.f}, ys[] = {0.15f, 0.15f, 0.f}, zs[] = {0.15f, 0.15f, 0.f};
  double sum = 0;
  field.sumTable(table, &pose, 1, xs, ys, zs, 3, &sum);
  EXPECT_DOUBLE_EQ(sum, 0 + field.code(Eigen::Vector3f(0.35f, 0.15f, 0.15f)) + 255);
}

// Exact distance from p to the closest of `points`, by brute force in double precision.
double bruteForceDistance(const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3f& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& q : points) best = std::min(best, (q.cast<double>() - p.cast<double>()).squaredNorm());
  return std::sqrt(best);
}

// A real point cloud: geb079's occupied voxels as points jittered anywhere inside their voxels.
OccupancyMap jitteredGeb079Cloud() {
  std::mt19937 rng(3);
  const float half = float(geb079().resolution() / 2) * 0.999f;
  std::uniform_real_distribution<float> jitter(-half, half);
  std::vector<Eigen::Vector3f> cloud;
  for (const auto& c : geb079().occupiedPoints()) cloud.push_back(c + Eigen::Vector3f(jitter(rng), jitter(rng), jitter(rng)));
  return OccupancyMap::fromPointCloud(cloud, geb079().resolution(), "geb079 jittered");
}

// The field of a point-cloud map is built from the cloud's points by the KD-tree: at 10,000
// sampled cells the KD-tree distance equals brute force to 1e-6 m and the stored code is that
// distance quantized, while a voxel EDT (distances to cell centres) is off by up to half a cell
// diagonal there.
TEST(DistanceFieldTest, KdTreeFieldIsExactOnPointCloud) {
  SKIP_WITHOUT_GEB079();
  const OccupancyMap cloud = jitteredGeb079Cloud();
  ASSERT_TRUE(cloud.isPointCloud());
  ASSERT_EQ(cloud.surfacePoints().size(), geb079().occupiedPoints().size());
  DistanceFieldOptions options{0.5};
  const DistanceField field(cloud, options);
  ASSERT_EQ(field.method(), DistanceFieldMethod::KdTree);  // Auto on a point cloud
  EXPECT_FALSE(field.toCellCentres());
  options.method = DistanceFieldMethod::Edt;
  const DistanceField edt(cloud, options);
  EXPECT_TRUE(edt.toCellCentres());

  const NearestPoints nearest(cloud.surfacePoints());
  const auto& g = field.geometry();
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> ux(0, g.size.x() - 1), uy(0, g.size.y() - 1), uz(0, g.size.z() - 1);
  double max_kd_error = 0, max_code_error = 0, max_edt_error = 0;
  int in_band = 0, ties = 0;
  for (int sampled = 0; sampled < 10000;) {
    // Half the samples uniform over the grid, half next to a surface (in the band).
    Eigen::Vector3i c(ux(rng), uy(rng), uz(rng));
    if (sampled % 2) c = g.cellOf(cloud.surfacePoints()[size_t(rng() % cloud.surfacePoints().size())]) +
                         Eigen::Vector3i(int(rng() % 9) - 4, int(rng() % 9) - 4, int(rng() % 9) - 4);
    if (!g.contains(c)) continue;
    ++sampled;
    const Eigen::Vector3f centre = g.centre(c);
    const double exact = bruteForceDistance(cloud.surfacePoints(), centre);
    max_kd_error = std::max(max_kd_error, std::abs(double(nearest.distance(centre)) - exact));
    const uint8_t code = field.code(centre);
    if (exact > field.maxDistance() + 1e-6) {
      EXPECT_EQ(code, DistanceField::kFar) << c.transpose();
      continue;
    }
    if (exact < field.maxDistance() - 1e-6) {
      ASSERT_NE(code, DistanceField::kFar) << c.transpose() << " at " << exact;
    }
    ++in_band;
    const double steps = exact / field.quantum();
    if (std::abs(steps - std::floor(steps) - 0.5) < 1e-4) {
      ++ties;  // a rounding tie: either neighbour code is exact
    } else {
      EXPECT_EQ(code, field.quantize(exact)) << c.transpose() << " at " << exact;
    }
    max_code_error = std::max(max_code_error, std::abs(double(field.codeDistance(code)) - exact));
    if (edt.code(centre) != DistanceField::kFar)
      max_edt_error = std::max(max_edt_error, std::abs(double(edt.codeDistance(edt.code(centre))) - exact));
  }
  EXPECT_LE(max_kd_error, 1e-6);
  EXPECT_GT(in_band, 4000);
  EXPECT_LE(ties, 5);
  EXPECT_LE(max_code_error, field.quantum() / 2 + 1e-6);
  // The voxel EDT measures to cell centres: errors up to half the cell diagonal.
  EXPECT_GT(max_edt_error, 0.25 * geb079().resolution());
  std::cout << "[ info ] 10000 sampled cells, " << in_band << " in the band; KD-tree vs brute force max " << max_kd_error
            << " m; field code max " << max_code_error << " m (quantum " << field.quantum() << "); voxel EDT max "
            << max_edt_error << " m\n";
}

// On an OctoMap the surface points are the cell centres, and the voxel EDT (the fast path) gives
// the same field as the KD-tree: every cell's code equal, except at exact rounding ties.
TEST(DistanceFieldTest, EdtEqualsKdTreeOnOctoMap) {
  SKIP_WITHOUT_GEB079();
  DistanceFieldOptions options{0.6};
  const DistanceField edt(geb079(), options);
  ASSERT_EQ(edt.method(), DistanceFieldMethod::Edt);  // Auto on a voxel map
  options.method = DistanceFieldMethod::KdTree;
  const DistanceField kd(geb079(), options);
  ASSERT_EQ(kd.geometry().size, edt.geometry().size);
  const NearestPoints nearest(geb079().surfacePoints());
  const auto& g = edt.geometry();
  int64_t valued = 0, differ = 0;
  for (int z = 0; z < g.size.z(); ++z)
    for (int y = 0; y < g.size.y(); ++y)
      for (int x = 0; x < g.size.x(); ++x) {
        const Eigen::Vector3f centre = g.centre(Eigen::Vector3i(x, y, z));
        const uint8_t a = edt.code(centre), b = kd.code(centre);
        valued += a != DistanceField::kFar;
        if (a == b) continue;
        ++differ;
        // Only a tie may round either way: the exact distance lies on a code boundary (or on max_distance).
        const double steps = nearest.distance(centre) / edt.quantum();
        ASSERT_LT(std::abs(steps - std::floor(steps) - 0.5) * (a != DistanceField::kFar && b != DistanceField::kFar) +
                      (a == DistanceField::kFar || b == DistanceField::kFar) * std::abs(steps - 254),
                  1e-3)
            << "cell " << x << " " << y << " " << z << ": EDT " << int(a) << " vs KD-tree " << int(b);
        ASSERT_LE(std::abs(int(a) - int(b)) * (a != DistanceField::kFar && b != DistanceField::kFar), 1);
      }
  EXPECT_GT(valued, 1000000);
  EXPECT_LE(differ, valued / 10000);
  std::cout << "[ info ] geb079 field (0.6 m): " << valued << " valued cells, " << differ
            << " differ at rounding ties; build EDT " << edt.buildSeconds() << " s, KD-tree " << kd.buildSeconds()
            << " s\n";
}

// `count` random points in a 4 x 4 x 2 m box as a 10 cm map (the sum-loop tests' map).
OccupancyMap randomPointMap(std::mt19937& rng, int count) {
  std::uniform_real_distribution<float> u(0, 4);
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < count; ++i) points.emplace_back(u(rng), u(rng), 0.5f * u(rng));
  return OccupancyMap::fromPoints(points, 0.1);
}

// Weighted sums: sum_k w[k] table[code], SIMD and portable, with a tail past the 8-wide steps.
TEST(DistanceFieldTest, WeightedSumsWeighEachPoint) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0, 4);
  const OccupancyMap map = randomPointMap(rng, 2000);
  float table[256];
  for (int i = 0; i < 256; ++i) table[i] = -0.02f * float(i % 50) - 0.1f;
  std::vector<float> xs, ys, zs, ws;
  for (int k = 0; k < 37; ++k) xs.push_back(u(rng)), ys.push_back(u(rng)), zs.push_back(0.5f * u(rng)), ws.push_back(0.25f * u(rng));
  const Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
  for (int64_t dense_max : {int64_t(1) << 30, int64_t(0)}) {
    DistanceFieldOptions options{0.8};
    options.dense_max_bytes = dense_max;
    const DistanceField field(map, options);
    double fast = 0, portable = 0, expected = 0;
    field.sumTable(table, &pose, 1, xs.data(), ys.data(), zs.data(), xs.size(), &fast, ws.data());
    field.sumTablePortable(table, &pose, 1, xs.data(), ys.data(), zs.data(), xs.size(), &portable, ws.data());
    for (size_t k = 0; k < xs.size(); ++k) expected += double(ws[k]) * table[field.code(Eigen::Vector3f(xs[k], ys[k], zs[k]))];
    EXPECT_NEAR(fast, expected, 1e-5 * std::abs(expected));
    EXPECT_NEAR(portable, expected, 1e-9 * std::abs(expected) + 1e-9);
  }
}

// The SIMD inner loop (used when the CPU has AVX2) and the portable one give the same sums.
TEST(DistanceFieldTest, SimdAndPortableSumsAgree) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0, 4);
  const OccupancyMap map = randomPointMap(rng, 3000);
  float table[256];
  for (int i = 0; i < 256; ++i) table[i] = -0.01f * float(i * i % 97) - 0.5f;
  std::vector<float> xs, ys, zs;
  std::normal_distribution<float> n(0, 2);
  for (int k = 0; k < 101; ++k) xs.push_back(n(rng)), ys.push_back(n(rng)), zs.push_back(n(rng));  // odd: a tail
  std::vector<Eigen::Isometry3f> poses;
  for (int i = 0; i < 64; ++i) {
    Eigen::Isometry3f p = Eigen::Isometry3f::Identity();
    p.translation() = Eigen::Vector3f(u(rng), u(rng), u(rng)) - Eigen::Vector3f(0, 0, 1);  // some outside
    p.linear() = Eigen::AngleAxisf(u(rng), Eigen::Vector3f(n(rng), n(rng), n(rng)).normalized()).toRotationMatrix();
    poses.push_back(p);
  }
  for (int64_t dense_max : {int64_t(1) << 30, int64_t(0)}) {
    DistanceFieldOptions options{0.8};
    options.dense_max_bytes = dense_max;
    const DistanceField field(map, options);
    std::vector<double> fast(poses.size()), portable(poses.size());
    field.sumTable(table, poses.data(), poses.size(), xs.data(), ys.data(), zs.data(), xs.size(), fast.data());
    field.sumTablePortable(table, poses.data(), poses.size(), xs.data(), ys.data(), zs.data(), xs.size(),
                           portable.data());
    for (size_t i = 0; i < poses.size(); ++i) {
      ASSERT_NEAR(fast[i], portable[i], 1e-4 * std::abs(portable[i])) << i << (field.isDense() ? " dense" : " sparse");
    }
    // And each equals the per-point sum through code().
    double expected = 0;
    for (size_t k = 0; k < xs.size(); ++k)
      expected += table[field.code(poses[0] * Eigen::Vector3f(xs[k], ys[k], zs[k]))];
    EXPECT_NEAR(portable[0], expected, 1e-9);
  }
}

class CasterTest : public ::testing::TestWithParam<bool> {};

// Random rays from free cells of `map`: random 3D directions, and as many nearly level ones (a
// planar laser on a walking robot), cast with OcTree::castRay, castRay and castRays (packets).
// Both casters must agree with the OctoMap within one voxel on >= 99.9 % of rays.
void expectAgreementWithOctoMap(const OccupancyMap& map, const octomap::OcTree& tree, const OccupancyGrid& grid,
                                float max_range, int num_rays) {
  std::mt19937 rng(3);
  const Eigen::AlignedBox3d box = map.bounds();
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<float> n(0, 1);
  std::vector<Eigen::Vector3f> origins, directions;
  while (int(origins.size()) < num_rays) {
    const Eigen::Vector3f o =
        (box.min() + (box.sizes().array() * Eigen::Array3d(u(rng), u(rng), u(rng))).matrix()).cast<float>();
    if (grid.occupiedAt(o)) continue;
    const float dz = origins.size() % 2 ? n(rng) : 0.03f * n(rng);
    origins.push_back(o);
    directions.push_back(Eigen::Vector3f(n(rng), n(rng), dz).normalized());
  }
  std::vector<hmcl::map::RayHit> packets(origins.size());
  grid.castRays(origins.data(), directions.data(), origins.size(), max_range, packets.data());
  int agree = 0, agree_packets = 0, hits = 0, same = 0;
  for (size_t i = 0; i < origins.size(); ++i) {
    const Eigen::Vector3f& o = origins[i];
    const Eigen::Vector3f& d = directions[i];
    octomap::point3d end;
    const bool ref_hit = tree.castRay(octomap::point3d(o.x(), o.y(), o.z()), octomap::point3d(d.x(), d.y(), d.z()),
                                      end, true, max_range);
    const Eigen::Vector3i ref_cell = grid.geometry().cellOf(Eigen::Vector3f(end.x(), end.y(), end.z()));
    // A hit in the last voxel before max range may fall on either side of it.
    const bool ref_near_max = std::abs((Eigen::Vector3f(end.x(), end.y(), end.z()) - o).norm() - max_range) <
                              2 * map.resolution();
    const auto agrees = [&](const hmcl::map::RayHit& hit) {
      if (ref_hit != hit.hit) return ref_near_max;
      return !hit.hit || (ref_cell - hit.cell).cwiseAbs().maxCoeff() <= 1;
    };
    const hmcl::map::RayHit hit = grid.castRay(o, d, max_range);
    agree += agrees(hit);
    agree_packets += agrees(packets[i]);
    same += hit.hit == packets[i].hit && (!hit.hit || hit.cell == packets[i].cell);
    if (!packets[i].hit) {
      EXPECT_EQ(packets[i].range, max_range);
      continue;
    }
    ++hits;
    EXPECT_TRUE(grid.occupied(packets[i].cell));
    // The range is where the ray enters the hit cell: that point lies on the cell's box.
    for (const hmcl::map::RayHit* h : std::initializer_list<const hmcl::map::RayHit*>{&hit, &packets[i]}) {
      if (!h->hit) continue;
      const Eigen::Vector3f offset = (o + h->range * d - grid.geometry().centre(h->cell)).cwiseAbs();
      EXPECT_LE(offset.maxCoeff(), 0.5f * map.resolution() + 1e-4) << i;
    }
  }
  const int rays = int(origins.size());
  EXPECT_GT(hits, rays / 4);
  EXPECT_GE(agree, int(0.999 * rays)) << "castRay agrees on " << agree << " of " << rays;
  EXPECT_GE(agree_packets, int(0.999 * rays)) << "castRays agrees on " << agree_packets << " of " << rays;
  EXPECT_GE(same, int(0.999 * rays)) << "castRays and castRay give the same cell on " << same << " of " << rays;
  std::cout << "agreement with castRay within one voxel: castRay " << agree << ", castRays " << agree_packets
            << " of " << rays << " rays (" << hits << " hits); same cell in both " << same << "\n";
}

// Per-cell skipping (default) and the 4x4x4-brick skipping used for very large grids.
TEST_P(CasterTest, AgreesWithOctoMapCastRay) {
  SKIP_WITHOUT_GEB079();
  const OccupancyMap& map = geb079();
  const OccupancyGrid grid(map, 1, GetParam() ? 0 : int64_t(1) << 28);
  expectAgreementWithOctoMap(map, *map.sourceOcTree(), grid, 5.6f, 20000);
  expectAgreementWithOctoMap(map, *map.sourceOcTree(), grid, 30.f, 4000);  // the real laser's range
}

// The simulator worlds' maps, as hmcl-sim exports them (5 cm); built once for both parameters.
const OccupancyMap& simWorldMap(const std::string& world_name) {
  static std::map<std::string, OccupancyMap> maps;
  const auto it = maps.find(world_name);
  if (it != maps.end()) return it->second;
  const std::string file = std::string(HMCL_SOURCE_DIR) + "/config/worlds/" + world_name + ".yaml";
  const auto world = hmcl::sim::loadWorld(hmcl::Config::load(file));
  const auto tree = hmcl::sim::buildOctoMap(*world, 0.05);
  const std::string bt = (std::filesystem::temp_directory_path() /
                          ("hmcl_test_map_" + std::to_string(::getpid()) + "_" + world_name + ".bt"))
                             .string();
  tree->writeBinary(bt);
  OccupancyMap map = OccupancyMap::load(bt);
  std::filesystem::remove(bt);
  return maps.emplace(world_name, std::move(map)).first->second;
}

TEST_P(CasterTest, AgreesWithOctoMapCastRayOnSimWorlds) {
  for (const std::string world_name : {"office", "two_level", "large_floor"}) {
    SCOPED_TRACE(world_name);
    const OccupancyMap& map = simWorldMap(world_name);
    const OccupancyGrid grid(map, 1, GetParam() ? 0 : int64_t(1) << 28);
    expectAgreementWithOctoMap(map, *map.sourceOcTree(), grid, 5.6f, 10000);
  }
}

TEST_P(CasterTest, AxisAlignedAndDegenerateRays) {
  const OccupancyMap map = OccupancyMap::fromPoints({{1.05f, 0.05f, 0.05f}, {0.05f, 0.05f, 2.05f}}, 0.1);
  const OccupancyGrid grid(map, 1, GetParam() ? 0 : int64_t(1) << 28);
  const auto hit = grid.castRay({0.05f, 0.05f, 0.05f}, {1, 0, 0}, 5.f);
  EXPECT_TRUE(hit.hit);
  EXPECT_NEAR(hit.range, 0.95f, 1e-5);
  EXPECT_NEAR(grid.castRay({0.05f, 0.05f, 0.05f}, {0, 0, 1}, 5.f).range, 1.95f, 1e-5);
  EXPECT_FALSE(grid.castRay({0.05f, 0.05f, 0.05f}, {0, 0, 1}, 1.5f).hit);
  EXPECT_FLOAT_EQ(grid.castRay({0.05f, 0.05f, 0.05f}, {0, 1, 0}, 5.f).range, 5.f);
  EXPECT_FALSE(grid.castRay({0.05f, 0.05f, 0.05f}, {-1, 0, 0}, 5.f).hit);
  EXPECT_FALSE(grid.castRay({std::nanf(""), 0.05f, 0.05f}, {1, 0, 0}, 5.f).hit);
  // From outside the grid, towards it.
  const auto outside = grid.castRay({-3.05f, 0.05f, 0.05f}, {1, 0, 0}, 5.f);
  EXPECT_TRUE(outside.hit);
  EXPECT_NEAR(outside.range, 4.05f, 1e-4);
  // Starting inside an occupied cell.
  EXPECT_FLOAT_EQ(grid.castRay({1.04f, 0.05f, 0.05f}, {0, 1, 0}, 5.f).range, 0.f);

  // The same rays (and a few more, 11 in all: one packet and a part) in packets.
  const std::vector<Eigen::Vector3f> origins = {
      {0.05f, 0.05f, 0.05f}, {0.05f, 0.05f, 0.05f},       {0.05f, 0.05f, 0.05f}, {0.05f, 0.05f, 0.05f},
      {std::nanf(""), 0.05f, 0.05f}, {-3.05f, 0.05f, 0.05f}, {1.04f, 0.05f, 0.05f}, {0.05f, 0.05f, 0.05f},
      {0.05f, 0.05f, 0.05f}, {0.55f, 0.05f, 1.05f},       {-0.0f, 0.05f, 0.05f}};
  const std::vector<Eigen::Vector3f> directions = {
      {1, 0, 0}, {0, 0, 1}, {0, 1, 0}, {-1, 0, 0}, {1, 0, 0}, {1, 0, 0}, {0, 1, 0},
      Eigen::Vector3f(1, 0, 2).normalized(), {-0.f, -0.f, 1}, Eigen::Vector3f(-1, 0, 2).normalized(), {1, -0.f, 0}};
  std::vector<hmcl::map::RayHit> packets(origins.size());
  grid.castRays(origins.data(), directions.data(), origins.size(), 5.f, packets.data());
  for (size_t i = 0; i < origins.size(); ++i) {
    const auto one = grid.castRay(origins[i], directions[i], 5.f);
    EXPECT_EQ(packets[i].hit, one.hit) << i;
    EXPECT_NEAR(packets[i].range, one.range, 1e-5) << i;
    if (one.hit) {
      EXPECT_EQ(packets[i].cell, one.cell) << i;
    }
  }
  EXPECT_NEAR(packets[0].range, 0.95f, 1e-5);
  EXPECT_FALSE(packets[4].hit);
}

// emptyAround (the consistency check's shortcut) against a search of the cube: whenever it says
// empty, no occupied cell lies within the radius; with per-cell distances it also says so for
// every cell where that holds, up to 14 cells.
TEST_P(CasterTest, EmptyAroundMatchesASearchOfTheCube) {
  const OccupancyMap& map = simWorldMap("office");
  const OccupancyGrid grid(map, 1, GetParam() ? 0 : int64_t(1) << 28);
  const hmcl::map::GridGeometry& g = grid.geometry();
  std::mt19937 rng(3);
  size_t empty = 0, exact = 0, cases = 0;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3i c(int(rng() % unsigned(g.size.x() + 4)) - 2, int(rng() % unsigned(g.size.y() + 4)) - 2,
                            int(rng() % unsigned(g.size.z() + 4)) - 2);
    const int radius = int(rng() % 17);
    bool none = true;
    for (int dz = -radius; dz <= radius && none; ++dz)
      for (int dy = -radius; dy <= radius && none; ++dy)
        for (int dx = -radius; dx <= radius && none; ++dx) none = !grid.occupied(c + Eigen::Vector3i(dx, dy, dz));
    const bool said = grid.emptyAround(c, radius);
    ++cases;
    if (said) {
      EXPECT_TRUE(none) << c.transpose() << " radius " << radius;
      ++empty;
    }
    if (!GetParam() && g.contains(c) && radius < 15) {
      EXPECT_EQ(said, none) << c.transpose() << " radius " << radius;
      ++exact;
    }
  }
  EXPECT_GT(empty, cases / 10);
  if (!GetParam()) {
    EXPECT_GT(exact, cases / 2);
  }
}

INSTANTIATE_TEST_SUITE_P(SkipLevels, CasterTest, ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? "Bricks" : "Cells"; });

}  // namespace
