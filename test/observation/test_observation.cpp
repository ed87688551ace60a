// Beams, the endpoint and ray-casting models on synthetic scans of a known map, the height model
// on a staircase, the attitude model.
#include "hmcl/observation/observation.hpp"
#include "synthetic_world.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <octomap/OcTree.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <random>
#include <numeric>

namespace {

using namespace hmcl::observation;
using hmcl::map::OccupancyMap;
using hmcl::testing::BoxWorld;
using hmcl::testing::pose6;

constexpr float kMaxRange = 5.6f;

// ---------------------------------------------------------------- beams

TEST(BeamsTest, InvalidReturnsAreRemovedBeforeSubsampling) {
  const float nan = std::nanf(""), inf = std::numeric_limits<float>::infinity();
  BeamFilter filter;
  filter.min_range = 0.1f, filter.max_range = 5.f, filter.every_kth = 2;
  const std::vector<float> ranges = {nan, 1.f, 0.05f, 2.f, inf, 3.f, 9.f, 4.f, -1.f, 5.f, 4.5f};
  Beams b = beamsFromPlanarScan(ranges, 0.f, 0.1f, filter);
  // valid: 1 (i=1), 2 (3), 3 (5), 4 (7), 4.5 (10) -> every 2nd: 1, 3, 4.5
  ASSERT_EQ(b.size(), 3u);
  EXPECT_EQ(b.ranges, (std::vector<float>{1.f, 3.f, 4.5f}));
  EXPECT_TRUE(b.directions[1].isApprox(Eigen::Vector3f(std::cos(0.5f), std::sin(0.5f), 0)));
  EXPECT_EQ(b.max_range, (std::vector<uint8_t>{0, 0, 0}));

  // A fixed beam count is met exactly although 60 % of the returns are invalid.
  std::vector<float> sparse(1000, nan);
  for (size_t i = 0; i < sparse.size(); i += 5) sparse[i] = 1.f, sparse[i + 1] = 2.f;
  filter.every_kth = 1, filter.max_beams = 100;
  b = beamsFromPlanarScan(sparse, -1.f, 0.002f, filter);
  EXPECT_EQ(b.size(), 100u);
  EXPECT_THAT(b.ranges, ::testing::Each(::testing::AnyOf(1.f, 2.f)));

  // Max-range readings kept, flagged, at max range, for models that use them.
  filter.max_beams = 0, filter.every_kth = 2, filter.keep_max_range = true;
  b = beamsFromPlanarScan(ranges, 0.f, 0.1f, filter);
  // valid now: 1, 2, inf (max), 3, 9 (max), 4, 5 (max: >= max_range), 4.5 -> every 2nd
  EXPECT_EQ(b.ranges, (std::vector<float>{1.f, 5.f, 5.f, 5.f}));
  EXPECT_EQ(b.max_range, (std::vector<uint8_t>{0, 1, 1, 1}));
}

TEST(BeamsTest, KeepMaxRangeFlagsThem) {
  BeamFilter filter;
  filter.min_range = 0.1f, filter.max_range = 5.f, filter.keep_max_range = true;
  const std::vector<float> ranges = {1.f, std::numeric_limits<float>::infinity(), 7.f, std::nanf(""), 2.f};
  const Beams b = beamsFromPlanarScan(ranges, 0.f, 0.1f, filter);
  EXPECT_EQ(b.ranges, (std::vector<float>{1.f, 5.f, 5.f, 2.f}));
  EXPECT_EQ(b.max_range, (std::vector<uint8_t>{0, 1, 1, 0}));
}

TEST(BeamsTest, PointCloudsVoxelGridAndSubsampling) {
  BeamFilter filter;
  filter.min_range = 0.2f, filter.max_range = 5.f, filter.voxel_size = 0.1f;
  std::vector<Eigen::Vector3f> points = {{1.01f, 0.01f, 0.01f}, {1.03f, 0.05f, 0.07f}, {1.09f, 0.09f, 0.03f},
                                         {2.05f, 0.f, 0.f},     {std::nanf(""), 0, 0}, {0.1f, 0.f, 0.f},
                                         {9.f, 0.f, 0.f}};
  Beams b = beamsFromPoints(points, filter);
  ASSERT_EQ(b.size(), 2u);
  const Eigen::Vector3f centroid(1.0433333f, 0.05f, 0.0366667f);
  EXPECT_NEAR(b.ranges[0], centroid.norm(), 1e-5);
  EXPECT_TRUE(b.directions[0].isApprox(centroid.normalized(), 1e-5f));
  EXPECT_NEAR(b.directions[1].norm(), 1.f, 1e-6);
  filter.voxel_size = 0, filter.max_beams = 3;
  b = beamsFromPoints(points, filter);
  EXPECT_EQ(b.size(), 3u);  // of the 4 valid points
}

TEST(BeamsTest, FilterFromConfig) {
  const auto c = hmcl::Config::fromString("beams: {min_range: 0.2, max_range: 4.0, every_kth: 3, max_beams: 50}\n");
  const BeamFilter f = BeamFilter::fromConfig(c);
  EXPECT_FLOAT_EQ(f.min_range, 0.2f);
  EXPECT_FLOAT_EQ(f.max_range, 4.f);
  EXPECT_EQ(f.every_kth, 3);
  EXPECT_EQ(f.max_beams, 50);
  EXPECT_FALSE(f.keep_max_range);
  EXPECT_TRUE(c.unknownKeys().empty());
  EXPECT_THROW(BeamFilter::fromConfig(hmcl::Config::fromString("every_kth: 0\n")), hmcl::ConfigError);
  EXPECT_THROW(EndpointParams::fromConfig(hmcl::Config::fromString("endpoint: {sigma: 0.5, max_distance: 1.0}\n")),
               hmcl::ConfigError);
  const auto p =
      EndpointParams::fromConfig(hmcl::Config::fromString("endpoint: {sigma: 0.1, z_hit: 0.8, z_rand: 0.2}\n"));
  EXPECT_DOUBLE_EQ(p.sigma, 0.1);
  EXPECT_DOUBLE_EQ(p.z_rand, 0.2);
  const auto r = RaycastParams::fromConfig(hmcl::Config::fromString("sigma_hit: 0.1\nz_short: 0\n"));
  EXPECT_DOUBLE_EQ(r.sigma_hit, 0.1);
  EXPECT_DOUBLE_EQ(r.z_short, 0);
}

// ---------------------------------------------------------------- range models on synthetic scans

class RoomTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    world_ = new BoxWorld(BoxWorld::room());
    map_ = new OccupancyMap(world_->surfaceMap(0.025));  // pose grid steps are 2 cells
    endpoint_ = new EndpointModel(*map_, EndpointParams{});
    raycast_ = new RaycastModel(*map_, RaycastParams{});
  }
  static void TearDownTestSuite() { delete raycast_, delete endpoint_, delete map_, delete world_; }

  // Simulated sensor readings: exact ranges to the boxes, inf where nothing is hit in range.
  static std::vector<float> laserScan(const Eigen::Isometry3f& sensor, int n, float rad0, float radstep) {
    std::vector<float> ranges;
    for (int i = 0; i < n; ++i) {
      const float a = rad0 + float(i) * radstep;
      const float r =
          world_->range(sensor.translation(), sensor.linear() * Eigen::Vector3f(std::cos(a), std::sin(a), 0));
      ranges.push_back(r < kMaxRange ? r : std::numeric_limits<float>::infinity());
    }
    return ranges;
  }
  static std::vector<Eigen::Vector3f> depthCloud(const Eigen::Isometry3f& sensor, int w, int h) {
    std::vector<Eigen::Vector3f> points;
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {  // x forward, 58 x 45 degree field of view
        const Eigen::Vector3f d =
            Eigen::Vector3f(1.f, std::tan(0.5f) * (2.f * u / (w - 1) - 1), std::tan(0.39f) * (2.f * v / (h - 1) - 1))
                .normalized();
        const float r = world_->range(sensor.translation(), sensor.linear() * d);
        points.push_back(r < kMaxRange ? Eigen::Vector3f(r * d) : Eigen::Vector3f::Constant(std::nanf("")));
      }
    return points;
  }

  // Evaluates the model on a grid of poses around `truth` (translation steps `step`, yaw steps
  // 0.05 rad); returns the best pose's offset in steps.
  struct Offset {
    int dx, dy, dz, dyaw;
  };
  static Offset argmaxAround(const RangeModel& model, const Eigen::Isometry3f& truth, const Beams& beams, int dz_steps,
                             float step) {
    std::vector<Eigen::Isometry3f> poses;
    std::vector<Offset> offsets;
    for (int dx = -3; dx <= 3; ++dx)
      for (int dy = -3; dy <= 3; ++dy)
        for (int dz = -dz_steps; dz <= dz_steps; ++dz)
          for (int dyaw = -3; dyaw <= 3; ++dyaw) {
            Eigen::Isometry3f p = truth;
            p.translation() += Eigen::Vector3f(step * dx, step * dy, step * dz);
            p.linear() = Eigen::AngleAxisf(0.05f * dyaw, Eigen::Vector3f::UnitZ()) * truth.linear();
            poses.push_back(p);
            offsets.push_back({dx, dy, dz, dyaw});
          }
    std::vector<double> ll(poses.size());
    model.logLikelihoods(poses.data(), poses.size(), beams, ll.data());
    for (double v : ll) EXPECT_TRUE(std::isfinite(v));
    return offsets[size_t(std::max_element(ll.begin(), ll.end()) - ll.begin())];
  }

  static BoxWorld* world_;
  static OccupancyMap* map_;
  static EndpointModel* endpoint_;
  static RaycastModel* raycast_;
};
BoxWorld* RoomTest::world_ = nullptr;
OccupancyMap* RoomTest::map_ = nullptr;
EndpointModel* RoomTest::endpoint_ = nullptr;
RaycastModel* RoomTest::raycast_ = nullptr;

#define EXPECT_AT_TRUTH(o) \
  EXPECT_TRUE(o.dx == 0 && o.dy == 0 && o.dz == 0 && o.dyaw == 0) << o.dx << " " << o.dy << " " << o.dz << " " << o.dyaw

TEST_F(RoomTest, LaserScanPeaksAtTruePose) {
  BeamFilter filter;
  filter.max_range = kMaxRange, filter.keep_max_range = true;
  for (const auto& truth : {pose6(2.f, 1.5f, 0.4f, 0, 0, 0.3f), pose6(3.6f, 2.8f, 0.5f, 0, 0, -2.0f),
                            pose6(1.2f, 1.1f, 0.6f, 0.02f, -0.03f, 1.4f)}) {
    const Beams beams = beamsFromPlanarScan(laserScan(truth, 240, -2.1f, 4.2f / 240), -2.1f, 4.2f / 240, filter);
    ASSERT_GT(beams.size(), 200u);
    EXPECT_AT_TRUTH(argmaxAround(*endpoint_, truth, beams, 0, 0.05f));
    EXPECT_AT_TRUTH(argmaxAround(*raycast_, truth, beams, 0, 0.05f));
  }
}

TEST_F(RoomTest, DepthCloudPeaksAtTruePose) {
  BeamFilter filter;
  filter.max_range = kMaxRange, filter.voxel_size = 0.05f;
  for (const auto& truth : {pose6(2.f, 1.5f, 0.5f, 0, 0.2f, 0.8f), pose6(4.2f, 3.4f, 0.45f, 0, 0.15f, 0.7f)}) {
    const Beams beams = beamsFromPoints(depthCloud(truth, 24, 18), filter);
    ASSERT_GT(beams.size(), 150u);
    EXPECT_AT_TRUTH(argmaxAround(*endpoint_, truth, beams, 1, 0.05f));
    EXPECT_AT_TRUTH(argmaxAround(*raycast_, truth, beams, 1, 0.05f));
  }
}

TEST_F(RoomTest, FastEndpointPathMatchesExactKdTreePath) {
  const Eigen::Isometry3f truth = pose6(2.f, 1.5f, 0.4f, 0, 0, 0.3f);
  BeamFilter filter;
  const Beams beams = beamsFromPlanarScan(laserScan(truth, 100, -2.f, 0.04f), -2.f, 0.04f, filter);
  std::mt19937 rng(1);
  std::normal_distribution<float> n(0, 0.1f);
  std::vector<Eigen::Isometry3f> poses;
  for (int i = 0; i < 200; ++i) poses.push_back(pose6(2.f + n(rng), 1.5f + n(rng), 0.4f, 0, 0, 0.3f + n(rng)));
  std::vector<double> fast(poses.size()), exact(poses.size());
  endpoint_->logLikelihoods(poses.data(), poses.size(), beams, fast.data());
  // Reference: exact KD-tree distances of every endpoint to the map's cell centres.
  const hmcl::map::NearestPoints nearest(map_->surfacePoints());
  size_t scored = 0;
  for (size_t k = 0; k < beams.size(); ++k) scored += !beams.max_range[k];
  for (size_t i = 0; i < poses.size(); ++i) {
    for (size_t k = 0; k < beams.size(); ++k) {
      if (beams.max_range[k]) continue;
      exact[i] += endpoint_->logLikelihoodOfDistance(nearest.distance(poses[i] * (beams.ranges[k] * beams.directions[k])));
    }
    exact[i] *= beamTempering(endpoint_->params().effective_beams, scored);  // the scan's correlated-beam factor
  }
  // Per beam the two differ only by the field's cell size: compare the per-beam mean.
  for (size_t i = 0; i < poses.size(); ++i) EXPECT_NEAR(fast[i] / beams.size(), exact[i] / beams.size(), 0.5) << i;
  // The ranking of poses is preserved: best pose of one is near the top of the other.
  const size_t best_fast = size_t(std::max_element(fast.begin(), fast.end()) - fast.begin());
  const int better = int(std::count_if(exact.begin(), exact.end(), [&](double v) { return v > exact[best_fast]; }));
  EXPECT_LE(better, 5);
  // Splitting particles over calls (as the filter's threads do) gives identical sums.
  std::vector<double> split(poses.size());
  endpoint_->logLikelihoods(poses.data(), 77, beams, split.data());
  endpoint_->logLikelihoods(poses.data() + 77, poses.size() - 77, beams, split.data() + 77);
  EXPECT_EQ(split, fast);
}

TEST_F(RoomTest, EndpointInsideObstacleGetsBestLikelihood) {
  const double best = endpoint_->logLikelihoodOfDistance(0);
  Beams beams;
  beams.add(Eigen::Vector3f::UnitX(), 1.71f, false);  // from x=0.5: ends at x=2.21, in the cell of the table's face
  const Eigen::Isometry3f sensor = pose6(0.5f, 3.6f, 0.3f, 0, 0, 0);
  double ll = 0;
  endpoint_->logLikelihoods(&sensor, 1, beams, &ll);
  EXPECT_DOUBLE_EQ(ll, float(best));
  const Eigen::Isometry3f beyond = pose6(0.95f, 3.6f, 0.3f, 0, 0, 0);
  endpoint_->logLikelihoods(&beyond, 1, beams, &ll);  // ends at x=2.65, 45 cm beyond the table: the floor value
  EXPECT_NEAR(ll, std::log(0.1 / 5.6), 1e-3);
  EXPECT_GT(best, ll + 5);
}

TEST_F(RoomTest, LikelihoodsStayFinite) {
  Beams beams;
  for (int k = 0; k < 50; ++k)
    beams.add(Eigen::Vector3f(std::cos(k * 0.1f), std::sin(k * 0.1f), 0), 0.3f + 0.1f * k, k % 7 == 0);
  const float nan = std::nanf("");
  std::vector<Eigen::Isometry3f> poses = {pose6(100.f, -50.f, 30.f, 0, 0, 0), pose6(0.05f, 0.05f, -0.05f, 0, 0, 0),
                                          pose6(nan, 0, 0, 0, 0, 0), pose6(3.f, 2.f, 0.3f, 3.f, 1.5f, -3.f)};
  std::vector<double> a(poses.size()), b(poses.size());
  endpoint_->logLikelihoods(poses.data(), poses.size(), beams, a.data());
  raycast_->logLikelihoods(poses.data(), poses.size(), beams, b.data());
  for (size_t i = 0; i < poses.size(); ++i) {
    EXPECT_TRUE(std::isfinite(a[i])) << i;
    EXPECT_TRUE(std::isfinite(b[i])) << i;
  }
  RaycastParams no_rand;
  no_rand.z_rand = 0, no_rand.z_short = 0, no_rand.z_max = 0;
  const RaycastModel strict(*map_, no_rand);
  EXPECT_TRUE(std::isfinite(strict.logLikelihoodOfRange(0.5f, false, 5.6f)));
  EXPECT_GT(strict.logLikelihoodOfRange(0.5f, false, 0.5f), strict.logLikelihoodOfRange(0.5f, false, 0.6f));
}

// The model casts many particles' rays together (packets, chunks of particles) and sums the
// mixture 8 beams at a time in float: per particle it must equal the plain double sum over beams
// of logLikelihoodOfRange with castRay's expected ranges. Also for a mixture without floor
// (z_rand = z_max = 0), which takes the double path, and with rays starting inside the floor (range 0).
TEST_F(RoomTest, BatchedRaycastEqualsPerBeamSum) {
  Beams beams;
  for (int k = 0; k < 90; ++k) {  // 90 beams: chunks of particles do not end on packet boundaries
    beams.add(Eigen::Vector3f(std::cos(k * 0.07f), std::sin(k * 0.07f), 0.02f * std::sin(k * 1.3f)).normalized(),
              0.3f + 0.05f * k, k % 11 == 0);
  }
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<Eigen::Isometry3f> poses;
  for (int i = 0; i < 53; ++i) poses.push_back(pose6(2.f + u(rng), 2.f + u(rng), 0.4f + 0.1f * u(rng), 0.05f * u(rng), 0.05f * u(rng), 3.f * u(rng)));
  poses.push_back(pose6(2.f, 2.f, 0.01f, 0.f, 0.f, 0.f));  // inside the floor
  RaycastParams no_floor;
  no_floor.z_rand = 0, no_floor.z_max = 0;
  const RaycastModel strict(*map_, no_floor);
  for (const RaycastModel* model : std::vector<const RaycastModel*>{raycast_, &strict}) {
    std::vector<double> batched(poses.size());
    model->logLikelihoods(poses.data(), poses.size(), beams, batched.data());
    const float max_range = float(model->params().max_range), offset = float(map_->resolution() / 2);
    size_t starts_inside = 0;
    for (size_t i = 0; i < poses.size(); ++i) {
      double sum = 0;
      for (size_t k = 0; k < beams.size(); ++k) {
        const auto hit = model->grid().castRay(poses[i].translation(), poses[i].linear() * beams.directions[k], max_range);
        starts_inside += hit.hit && hit.range == 0;
        const float expected = hit.hit ? std::min(max_range, hit.range + offset) : hit.range;
        sum += model->logLikelihoodOfRange(beams.ranges[k], beams.max_range[k] != 0, expected);
      }
      sum *= beamTempering(model->params().effective_beams, beams.size());  // the scan's correlated-beam factor
      EXPECT_NEAR(batched[i], sum, 1e-6 * std::abs(sum)) << i;
    }
    EXPECT_EQ(starts_inside, beams.size());
  }
}

// consistentBeams skips endpoints far from any surface with the caster's distance map and
// searches the cells around the others nearest first: the count must equal the plain search of
// every cell within reach.
TEST_F(RoomTest, ConsistentBeamsEqualsSearchOfEveryCellInReach) {
  const Eigen::Isometry3f truth = pose6(2.f, 2.f, 0.4f, 0.f, 0.f, 0.3f);
  const std::vector<float> ranges = laserScan(truth, 181, -1.57f, 0.0174f);
  BeamFilter filter;
  filter.max_range = kMaxRange, filter.keep_max_range = true;
  const Beams beams = beamsFromPlanarScan(ranges, -1.57f, 0.0174f, filter);
  const hmcl::map::OccupancyGrid& grid = raycast_->grid();
  const hmcl::map::GridGeometry& g = grid.geometry();
  const float radius = float(3 * raycast_->params().sigma_hit + map_->resolution() / 2);
  const int reach = int(std::ceil(radius / g.resolution));
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1, 1);
  size_t partly = 0, total_consistent = 0;
  for (int i = 0; i < 40; ++i) {
    const float spread = i < 20 ? 0.05f : 0.5f;  // near the truth, then far off
    const Eigen::Isometry3f pose = pose6(2.f + spread * u(rng), 2.f + spread * u(rng), 0.4f + 0.1f * spread * u(rng),
                                         0.02f * u(rng), 0.02f * u(rng), 0.3f + spread * u(rng));
    size_t expected = 0, expected_scored = 0;
    for (size_t k = 0; k < beams.size(); ++k) {
      if (beams.max_range[k]) continue;
      ++expected_scored;
      const Eigen::Vector3f end = pose * (beams.ranges[k] * beams.directions[k]);
      const Eigen::Vector3i c = g.cellOf(end);
      bool near = false;
      for (int dx = -reach; dx <= reach; ++dx)
        for (int dy = -reach; dy <= reach; ++dy)
          for (int dz = -reach; dz <= reach; ++dz) {
            const Eigen::Vector3i n = c + Eigen::Vector3i(dx, dy, dz);
            near = near || (grid.occupied(n) && (g.centre(n) - end).norm() <= radius);
          }
      expected += near;
    }
    size_t scored = 0;
    const size_t consistent = raycast_->consistentBeams(pose, beams, scored);
    EXPECT_EQ(scored, expected_scored) << i;
    EXPECT_EQ(consistent, expected) << i;
    partly += consistent > 0 && consistent < scored;
    total_consistent += consistent;
  }
  EXPECT_GT(partly, 10u);  // the poses give counts between none and all
  size_t scored = 0;
  EXPECT_GT(raycast_->consistentBeams(truth, beams, scored), scored * 95 / 100);
  EXPECT_GT(total_consistent, 0u);
}

// How deep a surface lies behind the first occupied cell's face depends on how the map was made.
// A map whose surfaces grew one cell towards the free side (as maps built from noisy scans do)
// needs a one-cell larger offset; the model learns it from scans at the tracked pose, also when
// that pose is a few centimetres off (the fit separates a translation error from the offset).
TEST_F(RoomTest, RaycastLearnsHowDeepSurfacesLieBehindTheCellFace) {
  constexpr double kRes = 0.05;
  BoxWorld grown = *world_;
  for (auto& b : grown.boxes) b.extend(b.min() - Eigen::Vector3f::Constant(float(kRes))).extend(b.max() + Eigen::Vector3f::Constant(float(kRes)));
  std::vector<Eigen::Vector3f> points = world_->surfacePoints(float(kRes / 4)), outer = grown.surfacePoints(float(kRes / 4));
  points.insert(points.end(), outer.begin(), outer.end());
  const OccupancyMap plain_map = world_->surfaceMap(kRes), grown_map = OccupancyMap::fromPoints(points, kRes);
  BeamFilter filter;
  filter.max_range = kMaxRange;
  const auto learn = [&](const OccupancyMap& map, const Eigen::Vector3f& pose_error, bool enabled) {
    RaycastParams params;
    params.learn_surface_offset = enabled;
    const RaycastModel model(map, params);
    for (int round = 0; round < 6; ++round)
      for (const auto& truth : {pose6(2.f, 1.5f, 0.4f, 0, 0, 0.3f), pose6(3.6f, 2.8f, 0.5f, 0, 0, -2.0f),
                                pose6(1.2f, 1.1f, 0.6f, 0, 0, 1.4f), pose6(4.5f, 3.9f, 0.4f, 0, 0, 2.6f)}) {
        const Beams beams = beamsFromPlanarScan(laserScan(truth, 180, -3.1f, 6.2f / 180), -3.1f, 6.2f / 180, filter);
        Eigen::Isometry3f estimate = truth;
        estimate.translation() += pose_error;
        model.learnAtEstimate(estimate, beams);
      }
    return double(model.surfaceOffset());
  };
  const double plain = learn(plain_map, Eigen::Vector3f::Zero(), true);
  const double grown_offset = learn(grown_map, Eigen::Vector3f::Zero(), true);
  std::printf("learned surface offset: %.4f m (surface map), %.4f m (grown one cell)\n", plain, grown_offset);
  EXPECT_GT(plain, 0.0);
  EXPECT_LT(plain, kRes);
  EXPECT_GE(grown_offset - plain, 0.9 * kRes);  // one cell for perpendicular beams, more for oblique ones
  EXPECT_LE(grown_offset - plain, 1.5 * kRes);
  const double off_pose = learn(grown_map, Eigen::Vector3f(0.03f, -0.02f, 0.f), true);
  std::printf("learned at a pose (3, -2) cm off: %.4f m\n", off_pose);
  EXPECT_NEAR(off_pose, grown_offset, 0.2 * kRes);
  EXPECT_FLOAT_EQ(learn(grown_map, Eigen::Vector3f::Zero(), false), float(kRes / 2));  // off: the half-cell default
}

TEST_F(RoomTest, BeamMixtureMatchesThrun) {
  // Hand-computed mixture for the default parameters.
  const RaycastParams p;
  const double z = 1.0, zs = 1.2;
  const double hit = std::exp(-0.5 * std::pow((z - zs) / p.sigma_hit, 2)) / (std::sqrt(2 * M_PI) * p.sigma_hit);
  const double shrt = p.lambda_short * std::exp(-p.lambda_short * z) / (1 - std::exp(-p.lambda_short * zs));
  EXPECT_NEAR(raycast_->logLikelihoodOfRange(float(z), false, float(zs)),
              std::log(p.z_hit * hit + p.z_short * shrt + p.z_rand / p.max_range), 1e-6);
  EXPECT_NEAR(raycast_->logLikelihoodOfRange(5.6f, true, 5.6f),
              std::log(p.z_hit / (std::sqrt(2 * M_PI) * p.sigma_hit) + p.z_max), 1e-6);
}

TEST(BeamTempering, ScalesToTheEffectiveBeamCountAndNeverAmplifies) {
  EXPECT_DOUBLE_EQ(beamTempering(0, 100), 1.0);   // off
  EXPECT_DOUBLE_EQ(beamTempering(10, 100), 0.1);
  EXPECT_DOUBLE_EQ(beamTempering(10, 40), 0.25);
  EXPECT_DOUBLE_EQ(beamTempering(50, 20), 1.0);   // fewer beams than N_eff: as they are
  EXPECT_DOUBLE_EQ(beamTempering(10, 0), 1.0);
}

TEST_F(RoomTest, EffectiveBeamsScaleBothModelsScanSums) {
  BeamFilter filter;
  filter.max_range = kMaxRange;
  const Eigen::Isometry3f truth = pose6(2.f, 1.5f, 0.4f, 0, 0, 0.3f);
  const Beams beams = beamsFromPlanarScan(laserScan(truth, 240, -2.1f, 4.2f / 240), -2.1f, 4.2f / 240, filter);
  ASSERT_EQ(beams.size(), 240u);  // every beam hits in the closed room
  std::vector<Eigen::Isometry3f> poses{truth, pose6(2.1f, 1.45f, 0.4f, 0, 0, 0.35f)};
  EndpointParams ep;
  ep.effective_beams = 12;
  RaycastParams rp;
  rp.effective_beams = 12;
  const EndpointModel tempered_endpoint(std::shared_ptr<const hmcl::map::DistanceField>(
                                            &endpoint_->field(), [](const hmcl::map::DistanceField*) {}),
                                        ep);
  const RaycastModel tempered_raycast(*map_, rp);
  RaycastParams untempered;
  untempered.effective_beams = 0;
  const RaycastModel plain_raycast(*map_, untempered);
  EndpointParams untempered_endpoint;
  untempered_endpoint.effective_beams = 0;
  const EndpointModel plain_endpoint(std::shared_ptr<const hmcl::map::DistanceField>(
                                         &endpoint_->field(), [](const hmcl::map::DistanceField*) {}),
                                     untempered_endpoint);
  for (const auto& [plain, tempered] : {std::pair<const RangeModel*, const RangeModel*>{&plain_endpoint, &tempered_endpoint},
                                        {&plain_raycast, &tempered_raycast}}) {
    std::vector<double> a(2), b(2);
    plain->logLikelihoods(poses.data(), 2, beams, a.data());
    tempered->logLikelihoods(poses.data(), 2, beams, b.data());
    for (int i = 0; i < 2; ++i) EXPECT_NEAR(b[i], a[i] * 12.0 / 240.0, 1e-9 * std::abs(a[i]));
  }
  EXPECT_DOUBLE_EQ(EndpointParams::fromConfig(hmcl::Config::fromString("effective_beams: 20\n")).effective_beams, 20);
  EXPECT_DOUBLE_EQ(RaycastParams::fromConfig(hmcl::Config::fromString("effective_beams: 20\n")).effective_beams, 20);
  EXPECT_DOUBLE_EQ(RaycastParams{}.effective_beams, 10);  // the default (docs/localization.md)
  EXPECT_DOUBLE_EQ(EndpointParams{}.effective_beams, 0);
}

// Per-beam correlation weights: 1 / sum_j exp(-|p_j - p_k| / length), by hand on small scans.
TEST(BeamWeights, CorrelatedBeamWeightsByHand) {
  Beams beams;
  const float length = 0.2f, s = 0.1f;  // three collinear endpoints s apart, one far away, one max-range
  for (int i = 0; i < 3; ++i) beams.add(Eigen::Vector3f(1.f, float(i) * s, 0).normalized(), Eigen::Vector3f(1.f, float(i) * s, 0).norm(), false);
  beams.add(Eigen::Vector3f(0, 1, 0), 4.f, false);
  beams.add(Eigen::Vector3f(0, -1, 0), 5.6f, true);
  const std::vector<float> w = correlatedBeamWeights(beams, length);
  const double rho = std::exp(-s / length), rho2 = std::exp(-2 * s / length);
  ASSERT_EQ(w.size(), 5u);
  const double far = std::exp(-std::hypot(1.0, 4.0) / length);  // (1, 0) to (0, 4): counts, barely
  EXPECT_NEAR(w[0], 1 / (1 + rho + rho2 + far), 1e-5);
  EXPECT_NEAR(w[1], 1 / (1 + 2 * rho + std::exp(-std::hypot(1.0, 4.0 - s) / length)), 1e-5);
  EXPECT_NEAR(w[3], 1.0, 1e-3);  // alone
  EXPECT_FLOAT_EQ(w[4], 1.f);    // the only max-range reading: correlated with none
  // n beams on one spot share one beam's weight.
  Beams spot;
  for (int i = 0; i < 4; ++i) spot.add(Eigen::Vector3f::UnitX(), 2.f, false);
  for (float v : correlatedBeamWeights(spot, length)) EXPECT_FLOAT_EQ(v, 0.25f);
  // Through the beam filter: sensors.<name>.correlation_length.
  const BeamFilter f = BeamFilter::fromConfig(hmcl::Config::fromString("correlation_length: 0.3\n"));
  EXPECT_FLOAT_EQ(f.correlation_length, 0.3f);
  const std::vector<float> ranges{1.f, 1.f, 1.f};
  const Beams scan = beamsFromPlanarScan(ranges, 0.f, 0.01f, f);
  ASSERT_EQ(scan.weights.size(), 3u);
  EXPECT_LT(scan.weights[1], scan.weights[0]);  // the middle beam shares its error with both others
  EXPECT_TRUE(beamsFromPlanarScan(ranges, 0.f, 0.01f, BeamFilter{}).weights.empty());
}

// Weighted beams: both models score sum_k w_k log p_k (the AVX2 and the scalar paths), and
// effective_beams tempers by N_eff / sum_k w_k.
TEST_F(RoomTest, WeightedBeamsScoreTheWeightedSum) {
  BeamFilter filter;
  filter.max_range = kMaxRange;
  const Eigen::Isometry3f truth = pose6(2.f, 1.5f, 0.4f, 0, 0, 0.3f);
  Beams beams = beamsFromPlanarScan(laserScan(truth, 61, -2.1f, 4.2f / 60), -2.1f, 4.2f / 60, filter);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  for (size_t k = 0; k < beams.size(); ++k) beams.weights.push_back(k % 7 == 0 ? 0.f : u(rng));
  const double weight_sum = std::accumulate(beams.weights.begin(), beams.weights.end(), 0.0);
  std::vector<Eigen::Isometry3f> poses{truth, pose6(2.1f, 1.45f, 0.4f, 0, 0, 0.35f), pose6(1.9f, 1.6f, 0.4f, 0, 0, 0.2f)};
  RaycastParams no_floor;  // the scalar path of the mixture
  no_floor.z_rand = 0, no_floor.z_max = 0;
  const RaycastModel strict(*map_, no_floor);
  for (const RangeModel* model : std::vector<const RangeModel*>{endpoint_, raycast_, &strict}) {
    std::vector<double> weighted(poses.size());
    model->logLikelihoods(poses.data(), poses.size(), beams, weighted.data());
    const double n_eff = model == endpoint_ ? endpoint_->params().effective_beams
                                            : static_cast<const RaycastModel*>(model)->params().effective_beams;
    for (size_t i = 0; i < poses.size(); ++i) {
      double sum = 0;
      for (size_t k = 0; k < beams.size(); ++k) {  // one beam at a time: no tempering (1 <= N_eff)
        Beams one;
        one.add(beams.directions[k], beams.ranges[k], beams.max_range[k]);
        double value = 0;
        model->logLikelihoods(&poses[i], 1, one, &value);
        sum += beams.weights[k] * value;
      }
      EXPECT_NEAR(weighted[i], sum * beamTempering(n_eff, weight_sum), 1e-5 * std::abs(sum)) << i;
    }
  }
}

// ---------------------------------------------------------------- height and attitude

TEST(HeightModelTest, StaircasePicksTheRightLevel) {
  // Floor at z=0 for x<0.3; treads of 0.3 m rising 0.1 m each up to x=1.5; a landing slab at z=2.0..2.05 above x<0.6.
  BoxWorld stairs;
  for (int i = 0; i < 5; ++i) {
    stairs.boxes.emplace_back(Eigen::Vector3f(0.3f * i, 0.f, -0.05f), Eigen::Vector3f(0.3f * (i + 1), 1.f, 0.1f * i));
  }
  stairs.boxes.emplace_back(Eigen::Vector3f(0.f, 0.f, 1.95f), Eigen::Vector3f(0.6f, 1.f, 2.05f));
  const OccupancyMap map = stairs.map(0.05);
  HeightParams params;
  params.hole_fill_radius = 0;
  params.surface_offset = 0;  // the boxes are filled volumes: the top of a cell is the surface
  const HeightModel model(map, params);
  EXPECT_THAT(model.groundLevels(0.15, 0.5),
              ::testing::ElementsAre(::testing::DoubleNear(2.05, 1e-6), ::testing::DoubleNear(0.0, 1e-6)));
  EXPECT_THAT(model.groundLevels(0.45, 0.5),
              ::testing::ElementsAre(::testing::DoubleNear(2.05, 1e-6), ::testing::DoubleNear(0.1, 1e-6)));
  EXPECT_THAT(model.groundLevels(1.35, 0.5), ::testing::ElementsAre(::testing::DoubleNear(0.4, 1e-6)));
  EXPECT_TRUE(model.groundLevels(9.0, 0.5).empty());
  const double torso = 0.33;
  for (int i = 0; i < 5; ++i) {
    const double x = 0.3 * i + 0.15, tread = 0.1 * i;
    // Over each tread the likelihood over torso z peaks at tread + torso height, not at a neighbour's.
    double best_z = 0, best = -1e300;
    for (double z = tread - 0.05; z <= tread + 0.6; z += 0.01) {
      const double ll = model.logLikelihood({x, 0.5, z}, torso);
      ASSERT_TRUE(std::isfinite(ll));
      if (ll > best) best = ll, best_z = z;
    }
    EXPECT_NEAR(best_z, tread + torso, 0.006) << "tread " << i;
    EXPECT_GT(model.logLikelihood({x, 0.5, tread + torso}, torso),
              model.logLikelihood({x, 0.5, tread + torso + 0.1}, torso) + 10);
  }
  // On the landing above: measured from the landing, not the floor below it.
  EXPECT_NEAR(model.logLikelihood({0.15, 0.5, 2.05 + torso}, torso), logGaussian(0, params.sigma), 1e-9);
  // Below all ground: a finite, bad score.
  EXPECT_NEAR(model.logLikelihood({0.15, 0.5, -1.0}, torso), logGaussian(5 * params.sigma, params.sigma), 1e-9);
  EXPECT_TRUE(std::isfinite(model.logLikelihood({std::nan(""), 0.5, 0.3}, torso)));
  // Standable cells: every tread and the landing, but not under the landing with 2.5 m clearance.
  const auto cells = model.standableCells(0.1, 0.5);
  EXPECT_TRUE(
      std::any_of(cells.begin(), cells.end(), [](const Eigen::Vector3d& c) { return std::abs(c.z() - 2.05) < 1e-6; }));
  EXPECT_TRUE(
      std::any_of(cells.begin(), cells.end(), [](const Eigen::Vector3d& c) { return std::abs(c.z() - 0.4) < 1e-6; }));
  const auto tall = model.standableCells(0.1, 2.5);
  EXPECT_FALSE(
      std::any_of(tall.begin(), tall.end(), [](const Eigen::Vector3d& c) { return c.x() < 0.6 && c.z() < 1.0; }));
  EXPECT_TRUE(
      std::any_of(tall.begin(), tall.end(), [](const Eigen::Vector3d& c) { return c.x() > 0.6 && c.z() > 0.15; }));
}

TEST(HeightModelTest, HolesInTheFloorBorrowNearbyGround) {
  BoxWorld floor;
  floor.boxes.emplace_back(Eigen::Vector3f(0, 0, -0.05f), Eigen::Vector3f(2, 2, 0));
  std::vector<Eigen::Vector3f> points;
  for (const auto& p : floor.cellCentres(0.05))
    if ((p - Eigen::Vector3f(1, 1, p.z())).norm() > 0.12f) points.push_back(p);  // a hole of ~12 cm radius
  const OccupancyMap map = OccupancyMap::fromPoints(points, 0.05);
  HeightParams params;
  params.surface_offset = 0;
  const HeightModel model(map, params);
  EXPECT_THAT(model.groundLevels(1.01, 1.01), ::testing::ElementsAre(::testing::DoubleNear(0.0, 1e-6)));
  EXPECT_THAT(HeightModel(map, HeightParams{}).groundLevels(1.01, 1.01),  // default: the cell centre
              ::testing::ElementsAre(::testing::DoubleNear(-0.025, 1e-6)));
  HeightParams no_fill = params;
  no_fill.hole_fill_radius = 0;
  EXPECT_TRUE(HeightModel(map, no_fill).groundLevels(1.01, 1.01).empty());
}

// On the real geb079 OctoMap: a planar scan simulated with liboctomap's castRay (independent of
// hmcl's caster) peaks at the true pose for both range models; the floor is found below it.
TEST(RealMapTest, Geb079ScanPeaksAtTruePose) {
  const std::string path = std::string(HMCL_SHARED_DATA_DIR) + "/maps/geb079.bt";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared test map " << path << " not found";
  const OccupancyMap map = OccupancyMap::load(path);
  const HeightModel height(map, HeightParams{});
  const auto cells = height.standableCells(0.5, 1.0);
  ASSERT_GT(cells.size(), 100u);
  const EndpointModel endpoint(map, EndpointParams{});
  const RaycastModel raycast(map, RaycastParams{});
  const octomap::OcTree& tree = *map.sourceOcTree();
  BeamFilter filter;
  filter.max_range = kMaxRange, filter.max_beams = 180;
  int tested = 0;
  for (size_t c = 0; c < cells.size() && tested < 3; c += cells.size() / 7) {
    const Eigen::Isometry3f truth =
        pose6(float(cells[c].x()), float(cells[c].y()), float(cells[c].z() + 0.5), 0, 0, 0.7f);
    std::vector<float> ranges;
    for (int k = 0; k < 720; ++k) {
      const float a = -3.1f + k * 6.2f / 720;
      const Eigen::Vector3f d = truth.linear() * Eigen::Vector3f(std::cos(a), std::sin(a), 0);
      octomap::point3d end;
      const Eigen::Vector3f o = truth.translation();
      const bool hit = tree.castRay(octomap::point3d(o.x(), o.y(), o.z()), octomap::point3d(d.x(), d.y(), d.z()), end,
                                    true, kMaxRange);
      ranges.push_back(hit ? (Eigen::Vector3f(end.x(), end.y(), end.z()) - o).norm() : std::nanf(""));
    }
    const Beams beams = beamsFromPlanarScan(ranges, -3.1f, 6.2f / 720, filter);
    if (beams.size() < 150) continue;  // too open to constrain the pose
    ++tested;
    for (const RangeModel* model :
         {static_cast<const RangeModel*>(&endpoint), static_cast<const RangeModel*>(&raycast)}) {
      std::vector<Eigen::Isometry3f> poses;
      for (int dx = -2; dx <= 2; ++dx)
        for (int dy = -2; dy <= 2; ++dy)
          for (int dyaw = -2; dyaw <= 2; ++dyaw) {
            Eigen::Isometry3f p = truth;
            p.translation() += Eigen::Vector3f(0.16f * dx, 0.16f * dy, 0);  // two voxels
            p.linear() = Eigen::AngleAxisf(0.05f * dyaw, Eigen::Vector3f::UnitZ()) * truth.linear();
            poses.push_back(p);
          }
      std::vector<double> ll(poses.size());
      model->logLikelihoods(poses.data(), poses.size(), beams, ll.data());
      const size_t best = size_t(std::max_element(ll.begin(), ll.end()) - ll.begin());
      EXPECT_EQ(best, poses.size() / 2) << (model == &endpoint ? "endpoint" : "raycast") << " at cell " << c;
    }
    const auto levels = height.groundLevels(cells[c].x(), cells[c].y());
    ASSERT_FALSE(levels.empty());
    EXPECT_NEAR(height.logLikelihood(truth.translation().cast<double>(), 0.5), logGaussian(0, 0.02), 0.3);
  }
  EXPECT_EQ(tested, 3);
}

TEST(AttitudeModelTest, PeaksAtMeasurementAndWraps) {
  const AttitudeModel model(AttitudeParams{});
  const double best = model.logLikelihood(0.1, -0.2, 0.1, -0.2);
  EXPECT_NEAR(best, 2 * logGaussian(0, 0.05), 1e-12);
  EXPECT_LT(model.logLikelihood(0.15, -0.2, 0.1, -0.2), best);
  EXPECT_NEAR(model.logLikelihood(0.15, -0.2, 0.1, -0.2), logGaussian(0.05, 0.05) + logGaussian(0, 0.05), 1e-9);
  EXPECT_NEAR(model.logLikelihood(M_PI - 0.01, 0, -M_PI + 0.01, 0), logGaussian(0.02, 0.05) + logGaussian(0, 0.05),
              1e-9);
  EXPECT_TRUE(std::isfinite(model.logLikelihood(std::nan(""), 0, 0, 0)));
  EXPECT_TRUE(std::isfinite(model.logLikelihood(1e300, 0, 0, 0)));
}

}  // namespace
