// Whole filter updates (predict, weight, resample when due, estimate) against particle count, for
// the endpoint and ray-casting models on 1 and 2 threads, on ../shared/data/maps/geb079.bt (a
// real 3D map) or, when absent, a generated room. The scan is a 683-beam URG-04LX-like scan ray
// cast in that map with liboctomap at a free pose; the filter uses `beams` of its valid beams.
// Each ray-casting case runs with hmcl's model (packet caster) and, as the anchor, the same model
// casting one ray at a time with OccupancyGrid::castRay (the exact caster of commit ebe19e2).
// BM_RealLog replays the real laser recording ../shared/data/real/fr079_first500.lcmlog.
#include "hmcl/core/lcm_log.hpp"
#include "hmcl/localization/localizer.hpp"
#include "hmcl/localization/terms.hpp"
#include "hmcl/observation/observation.hpp"
#include "hmcl/localization/pose_conversions.hpp"
#include "hmcl/map/occupancy_map.hpp"
#include "hmcl/sim/lidar3d.hpp"

#include <hmcl/odometry_t.hpp>
#include <hmcl/planar_lidar_t.hpp>
#include <hmcl/pose_t.hpp>

#include <octomap/OcTree.h>

#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <algorithm>
#include <memory>

namespace {

using namespace hmcl::localization;
using mrpt::poses::CPose3D;

// The ray-casting model as it ran before packets: per particle, per beam, one castRay.
class OneByOneRaycastModel : public hmcl::observation::RangeModel {
 public:
  explicit OneByOneRaycastModel(const hmcl::observation::RaycastModel& model) : model_(model) {}
  void logLikelihoods(const Eigen::Isometry3f* sensor_in_map, size_t num_particles,
                      const hmcl::observation::Beams& beams, double* out) const override {
    const float max_range = static_cast<float>(model_.params().max_range);
    const float offset = static_cast<float>(model_.params().surface_offset >= 0 ? model_.params().surface_offset
                                                                                : model_.grid().geometry().resolution / 2);
    for (size_t i = 0; i < num_particles; ++i) {
      const Eigen::Matrix3f rotation = sensor_in_map[i].linear();
      const Eigen::Vector3f origin = sensor_in_map[i].translation();
      double sum = 0;
      for (size_t k = 0; k < beams.size(); ++k) {
        const hmcl::map::RayHit hit = model_.grid().castRay(origin, rotation * beams.directions[k], max_range);
        const float expected = hit.hit ? std::min(max_range, hit.range + offset) : hit.range;
        sum += model_.logLikelihoodOfRange(beams.ranges[k], beams.max_range[k] != 0, expected);
      }
      out[i] = sum;
    }
  }
  double relativeCostPerBeam() const override { return 100.0; }  // as at ebe19e2

 private:
  const hmcl::observation::RaycastModel& model_;
};

struct Setup {
  std::unique_ptr<hmcl::map::OccupancyMap> map;
  std::shared_ptr<hmcl::observation::EndpointModel> endpoint;
  std::shared_ptr<hmcl::observation::RaycastModel> raycast;
  std::shared_ptr<OneByOneRaycastModel> raycast_one_by_one;
  std::shared_ptr<hmcl::observation::HeightModel> height;
  std::vector<float> ranges;
  CPose3D torso;  // where the scan was taken
  Eigen::Isometry3d laser_in_torso = Eigen::Isometry3d::Identity();
  std::string map_name;
};

const Setup& setup() {
  static Setup s = [] {
    Setup s;
    const std::string geb = std::string(HMCL_SHARED_DATA_DIR) + "/maps/geb079.bt";
    if (std::filesystem::exists(geb)) {
      s.map = std::make_unique<hmcl::map::OccupancyMap>(hmcl::map::OccupancyMap::load(geb));
      s.map_name = "geb079.bt";
    } else {
      std::vector<Eigen::Vector3f> pts;
      for (float a = 0; a < 10; a += 0.025f)
        for (float z = 0; z < 2.5f; z += 0.025f) {
          pts.emplace_back(a, 0, z), pts.emplace_back(a, 8, z), pts.emplace_back(0, a * 0.8f, z),
              pts.emplace_back(10, a * 0.8f, z);
        }
      for (float x = 0; x < 10; x += 0.025f)
        for (float y = 0; y < 8; y += 0.025f) pts.emplace_back(x, y, 0);
      s.map = std::make_unique<hmcl::map::OccupancyMap>(hmcl::map::OccupancyMap::fromPoints(pts, 0.05));
      s.map_name = "generated 10x8 m room";
    }
    const hmcl::Config empty = hmcl::Config::fromString("{}");
    s.endpoint = std::make_shared<hmcl::observation::EndpointModel>(*s.map, hmcl::observation::EndpointParams::fromConfig(empty));
    s.raycast = std::make_shared<hmcl::observation::RaycastModel>(*s.map, hmcl::observation::RaycastParams::fromConfig(empty));
    s.raycast_one_by_one = std::make_shared<OneByOneRaycastModel>(*s.raycast);
    s.height = std::make_shared<hmcl::observation::HeightModel>(*s.map, hmcl::observation::HeightParams::fromConfig(empty));
    // A standable cell with the most free space around it: the scan pose.
    const auto cells = s.height->standableCells(0.5, 1.2);
    const auto octree = s.map->toOcTree();
    s.laser_in_torso.translation() = Eigen::Vector3d(0.02, 0, 0.21);
    size_t best_hits = 0;
    for (size_t c = 0; c < cells.size(); c += std::max<size_t>(1, cells.size() / 200)) {
      const CPose3D torso(cells[c].x(), cells[c].y(), cells[c].z() + 0.33, 0.3, 0, 0);
      std::vector<float> ranges(683);
      size_t hits = 0;
      const Eigen::Vector3d o = Eigen::Vector3d(torso.x(), torso.y(), torso.z()) + s.laser_in_torso.translation();
      for (int i = 0; i < 683; ++i) {
        const double a = 0.3 - 2.0944 + i * (4.18879 / 682);
        octomap::point3d end;
        const bool hit = octree->castRay(octomap::point3d(o.x(), o.y(), o.z()),
                                         octomap::point3d(std::cos(a), std::sin(a), 0), end, true, 5.6);
        ranges[i] = hit ? static_cast<float>((end - octomap::point3d(o.x(), o.y(), o.z())).norm()) : 5.7f;
        hits += hit;
      }
      if (hits > best_hits) best_hits = hits, s.ranges = ranges, s.torso = torso;
    }
    std::fprintf(stderr, "map %s: %zu occupied cells; scan at (%.2f, %.2f, %.2f) with %zu of 683 returns\n",
                 s.map_name.c_str(), s.map->occupiedPoints().size(), s.torso.x(), s.torso.y(), s.torso.z(), best_hits);
    return s;
  }();
  return s;
}

enum class Model { Endpoint, Raycasting, RaycastingOneByOne };

std::shared_ptr<const hmcl::observation::RangeModel> rangeModel(const Setup& s, Model model) {
  switch (model) {
    case Model::Endpoint: return s.endpoint;
    case Model::Raycasting: return s.raycast;
    case Model::RaycastingOneByOne: return s.raycast_one_by_one;
  }
  return nullptr;
}

// A filter of state.range(0) particles on state.range(1) threads around `torso`, updating on every call.
// The range term as the shipped laser configurations set it up (beam skipping on) or without.
std::shared_ptr<const ObservationTerm> rangeTerm(Model model_kind, bool beam_skip) {
  BeamSkipping skipping;
  skipping.enabled = beam_skip;
  return std::make_shared<RangeTerm>(model_kind == Model::Endpoint ? "endpoint" : "raycast", "range",
                                     rangeModel(setup(), model_kind), /*uses_max_range=*/false, skipping);
}

std::unique_ptr<Localizer> benchLocalizer(const benchmark::State& state, Model model_kind, const CPose3D& torso,
                                          bool beam_skip) {
  const Setup& s = setup();
  LocalizerParams p;
  p.num_particles = static_cast<size_t>(state.range(0));
  p.threads = static_cast<int>(state.range(1));
  p.update.min_distance = 0.0;
  p.recovery = false;
  // The terms of the shipped configurations: a range model on the sensor, torso height, IMU attitude.
  auto localizer = std::make_unique<Localizer>(
      p, MotionModel(),
      std::vector<std::shared_ptr<const ObservationTerm>>{
          rangeTerm(model_kind, beam_skip),
          std::make_shared<HeightTerm>(s.height),
          std::make_shared<AttitudeTerm>(hmcl::observation::AttitudeParams::fromConfig(hmcl::Config::fromString("{}")))},
      s.height);
  Matrix6d cov = Matrix6d::Zero();
  cov.diagonal() << 0.01, 0.01, 1e-4, 1e-4, 1e-4, 0.01;
  localizer->initializeGaussian(torso, cov);
  return localizer;
}

void BM_FilterUpdate(benchmark::State& state, Model model_kind, bool beam_skip = false) {
  const Setup& s = setup();
  const size_t particles = static_cast<size_t>(state.range(0));
  const auto localizer = benchLocalizer(state, model_kind, s.torso, beam_skip);
  hmcl::observation::BeamFilter filter = hmcl::observation::BeamFilter::fromConfig(hmcl::Config::fromString("{}"));
  filter.max_beams = static_cast<int>(state.range(2));
  const auto beams = hmcl::observation::beamsFromPlanarScan(s.ranges, 0.3f - 2.0944f, 4.18879f / 682, filter);
  Measurement m;
  m.ranges.push_back({"range", s.laser_in_torso, beams});
  m.torso_height = 0.33;
  m.roll_pitch = Eigen::Vector2d(0, 0);
  int64_t k = 0;
  double predict_ms = 0, weight_ms = 0, rest_ms = 0, estimate_ms = 0, threads_used = 0;
  for (auto _ : state) {
    // Step 2 cm back and forth so that every call is a full update around the scan pose.
    m.utime = ++k * 100000;
    m.odometry = CPose3D((k % 2) * 0.02, 0, 0.33, 0, 0, 0);
    const auto report = localizer->update(m);
    const auto t0 = std::chrono::steady_clock::now();
    const PoseEstimate estimate = localizer->estimate();  // part of every update: it is published
    estimate_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    benchmark::DoNotOptimize(estimate);
    predict_ms += report->predict_ms;
    weight_ms += report->weight_ms;
    rest_ms += report->resample_ms;
    threads_used += report->threads_used;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["predict_ms"] = predict_ms / n;
  state.counters["weight_ms"] = weight_ms / n;
  state.counters["resample_ms"] = rest_ms / n;
  state.counters["estimate_ms"] = estimate_ms / n;
  state.counters["beams"] = static_cast<double>(beams.size());
  state.counters["threads_used"] = threads_used / n;
  state.counters["ns_per_particle_beam"] = benchmark::Counter(
      static_cast<double>(particles * beams.size()), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void particleCounts(benchmark::internal::Benchmark* b) {
  for (int threads : {1, 2})
    for (int n : {100, 500, 1000, 10000, 100000}) b->Args({n, threads, 100});
  b->Unit(benchmark::kMillisecond)->MinTime(0.3)->UseRealTime();
}

BENCHMARK_CAPTURE(BM_FilterUpdate, endpoint, Model::Endpoint)->Apply(particleCounts);
BENCHMARK_CAPTURE(BM_FilterUpdate, raycasting, Model::Raycasting)->Apply(particleCounts);
// The cost of beam skipping (on in the shipped laser configurations): up to 16 particles' agreement tests
// per update; the scan is of the map itself, so nothing is skipped, only tested.
BENCHMARK_CAPTURE(BM_FilterUpdate, endpoint_beam_skip, Model::Endpoint, true)
    ->Args({500, 1, 100})
    ->Args({500, 2, 100})
    ->Args({1000, 1, 100})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(0.3)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_FilterUpdate, raycasting_beam_skip, Model::Raycasting, true)
    ->Args({500, 1, 100})
    ->Args({500, 2, 100})
    ->Args({500, 1, 683})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(0.3)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_FilterUpdate, raycasting_one_by_one, Model::RaycastingOneByOne)
    ->Args({500, 1, 100})
    ->Args({500, 2, 100})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(0.3)
    ->UseRealTime();
// The old ROS humanoid_localization's comparison point: ray casting, 500 particles, full 683-beam scans.
BENCHMARK_CAPTURE(BM_FilterUpdate, raycasting_full_scan, Model::Raycasting)
    ->Args({500, 1, 683})
    ->Args({500, 2, 683})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(0.3)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_FilterUpdate, raycasting_full_scan_one_by_one, Model::RaycastingOneByOne)
    ->Args({500, 1, 683})
    ->Args({500, 2, 683})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(0.3)
    ->UseRealTime();

// The real laser recording: 500 SICK scans in geb079 (laser 0.40 m above the floor, 30 m range,
// no IMU, no joints), ODOMETRY with drift, GROUND_TRUTH from SLAM. One iteration is the whole log,
// every scan a full update (no distance gating), recovery off; ms_per_update is the mean update
// time, xy_median_m / xy_p95_m the estimate's error against GROUND_TRUTH (good to ~0.1 m) over
// the last pass, within_0.3m the fraction of scans whose estimate is within 0.3 m.
struct RealLog {
  std::vector<hmcl::planar_lidar_t> scans;
  std::vector<CPose3D> odometry, truth;  // at each scan
  std::shared_ptr<hmcl::observation::RaycastModel> raycast;
  std::shared_ptr<OneByOneRaycastModel> raycast_one_by_one;
  std::shared_ptr<hmcl::observation::EndpointModel> endpoint;
  bool available = false;
};

const RealLog& realLog() {
  static RealLog r = [] {
    RealLog r;
    const std::string path = std::string(HMCL_SHARED_DATA_DIR) + "/real/fr079_first500.lcmlog";
    if (!std::filesystem::exists(path) || setup().map_name != "geb079.bt") return r;
    constexpr double kLaserHeight = 0.40;  // above the floor (README of the data)
    hmcl::LogReader reader(path);
    CPose3D odometry, truth;
    bool have_odometry = false, have_truth = false;
    while (const lcm::LogEvent* e = reader.next()) {
      const int size = static_cast<int>(e->datalen);
      if (e->channel == "ODOMETRY") {
        hmcl::odometry_t m;
        if (m.decode(e->data, 0, size) < 0) continue;
        odometry = toPose(m.pos, m.orientation), have_odometry = true;
      } else if (e->channel == "GROUND_TRUTH") {
        hmcl::pose_t m;
        if (m.decode(e->data, 0, size) < 0) continue;
        truth = toPose(m.pos, m.orientation), have_truth = true;
      } else if (e->channel == "SCAN" && have_odometry && have_truth) {
        hmcl::planar_lidar_t m;
        if (m.decode(e->data, 0, size) < 0) continue;
        r.scans.push_back(m);
        r.odometry.push_back(odometry);
        r.truth.push_back(CPose3D(truth.x(), truth.y(), kLaserHeight, truth.yaw(), truth.pitch(), truth.roll()));
      }
    }
    const hmcl::Config raycast = hmcl::Config::fromString("{max_range: 30.0}");
    r.raycast = std::make_shared<hmcl::observation::RaycastModel>(*setup().map,
                                                                  hmcl::observation::RaycastParams::fromConfig(raycast));
    r.raycast_one_by_one = std::make_shared<OneByOneRaycastModel>(*r.raycast);
    r.endpoint = std::make_shared<hmcl::observation::EndpointModel>(
        *setup().map, hmcl::observation::EndpointParams::fromConfig(hmcl::Config::fromString("{}")));
    r.available = !r.scans.empty();
    std::fprintf(stderr, "real log %s: %zu scans\n", path.c_str(), r.scans.size());
    return r;
  }();
  return r;
}

void BM_RealLog(benchmark::State& state, Model model_kind, bool beam_skip = false) {
  const RealLog& r = realLog();
  if (!r.available) {
    state.SkipWithError("../shared/data/real/fr079_first500.lcmlog (or geb079.bt) not found");
    return;
  }
  std::shared_ptr<const hmcl::observation::RangeModel> model = r.endpoint;
  if (model_kind == Model::Raycasting) model = r.raycast;
  if (model_kind == Model::RaycastingOneByOne) model = r.raycast_one_by_one;
  BeamSkipping skipping;
  skipping.enabled = beam_skip;
  LocalizerParams p;
  p.num_particles = static_cast<size_t>(state.range(0));
  p.threads = static_cast<int>(state.range(1));
  p.update.min_distance = 0.0;
  p.update.min_rotation = 0.0;
  p.recovery = false;  // range beams only: the base has no IMU and no joints
  p.seed = static_cast<uint32_t>(state.range(3));
  hmcl::observation::BeamFilter filter = hmcl::observation::BeamFilter::fromConfig(hmcl::Config::fromString("{}"));
  filter.max_range = 30.0f;
  filter.max_beams = static_cast<int>(state.range(2));
  std::vector<hmcl::observation::Beams> beams;
  for (const auto& scan : r.scans) {
    beams.push_back(hmcl::observation::beamsFromPlanarScan(scan.ranges, scan.rad0, scan.radstep, filter));
  }
  std::vector<double> errors;
  double update_ms = 0;
  int64_t updates = 0;
  for (auto _ : state) {
    state.PauseTiming();
    Localizer localizer(p, MotionModel(),
                        {std::make_shared<RangeTerm>(model_kind == Model::Endpoint ? "endpoint" : "raycast", "range", model,
                                                     /*uses_max_range=*/false, skipping)});
    Matrix6d cov = Matrix6d::Zero();
    cov.diagonal() << 0.01, 0.01, 1e-6, 1e-6, 1e-6, 0.003;
    localizer.initializeGaussian(r.truth.front(), cov);
    errors.clear();
    state.ResumeTiming();
    for (size_t k = 0; k < r.scans.size(); ++k) {
      Measurement m;
      m.utime = r.scans[k].utime;
      m.odometry = r.odometry[k];
      m.ranges.push_back({"range", Eigen::Isometry3d::Identity(), beams[k]});
      const auto t0 = std::chrono::steady_clock::now();
      localizer.update(m);
      const PoseEstimate estimate = localizer.estimate();
      update_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      ++updates;
      errors.push_back(std::hypot(estimate.mean.x() - r.truth[k].x(), estimate.mean.y() - r.truth[k].y()));
    }
  }
  std::sort(errors.begin(), errors.end());
  state.counters["ms_per_update"] = update_ms / static_cast<double>(std::max<int64_t>(1, updates));
  state.counters["xy_median_m"] = errors[errors.size() / 2];
  state.counters["xy_p95_m"] = errors[errors.size() * 95 / 100];
  state.counters["within_0.3m"] = static_cast<double>(std::lower_bound(errors.begin(), errors.end(), 0.3) - errors.begin()) /
                                  static_cast<double>(errors.size());
  state.counters["beams"] = static_cast<double>(filter.max_beams);
}

// Args: particles, threads, beams, filter seed. Seeds 2-10 (one thread) show how much of an
// accuracy difference is the seed's: the filter is chaotic, float-level differences in the
// expected ranges lead to other resampling draws.
void realLogCases(benchmark::internal::Benchmark* b) {
  for (int threads : {1, 2}) b->Args({500, threads, 100, 1});
  for (int seed = 2; seed <= 10; ++seed) b->Args({500, 1, 100, seed});
  b->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();
}
BENCHMARK_CAPTURE(BM_RealLog, raycasting, Model::Raycasting)->Apply(realLogCases);
BENCHMARK_CAPTURE(BM_RealLog, raycasting_one_by_one, Model::RaycastingOneByOne)->Apply(realLogCases);
BENCHMARK_CAPTURE(BM_RealLog, endpoint, Model::Endpoint)->Apply(realLogCases);
// As shipped (sick_base_laser*.yaml: beam skipping on), seed 1.
BENCHMARK_CAPTURE(BM_RealLog, raycasting_beam_skip, Model::Raycasting, true)
    ->Args({500, 1, 100, 1})->Args({500, 2, 100, 1})->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();
BENCHMARK_CAPTURE(BM_RealLog, endpoint_beam_skip, Model::Endpoint, true)
    ->Args({500, 1, 100, 1})->Args({500, 2, 100, 1})->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

// The G1's Livox MID-360 (config/sim/g1.yaml: 2000 points per frame) at the same place, the pelvis
// 0.72 m up and the lidar 0.46 m above it, subsampled as config/robots/g1/localization_lidar.yaml
// does (25 cm voxel grid, then at most 200 points); args: particles, threads.
struct LidarSetup {
  std::vector<Eigen::Vector3f> cloud;
  hmcl::observation::Beams beams;
  CPose3D torso;
  Eigen::Isometry3d lidar_in_torso = Eigen::Isometry3d::Identity();
};
const LidarSetup& lidarSetup() {
  static LidarSetup l = [] {
    const Setup& s = setup();
    LidarSetup l;
    l.torso = CPose3D(s.torso.x(), s.torso.y(), s.torso.z() - 0.33 + 0.72, s.torso.yaw(), 0, 0);
    l.lidar_in_torso.translation() = Eigen::Vector3d(0, 0, 0.46);
    const auto octree = s.map->toOcTree();
    hmcl::sim::LidarParams params;
    params.decimation = 10;
    const hmcl::sim::Lidar3dScanner scanner(params);
    const Eigen::Vector3d o = Eigen::Vector3d(l.torso.x(), l.torso.y(), l.torso.z()) + l.lidar_in_torso.translation();
    for (int k = 0; k < params.pointsPerFrame(); ++k) {
      const Eigen::Vector3d d = Eigen::AngleAxisd(l.torso.yaw(), Eigen::Vector3d::UnitZ()) * scanner.direction(10u * k);
      octomap::point3d end;
      if (octree->castRay(octomap::point3d(o.x(), o.y(), o.z()), octomap::point3d(d.x(), d.y(), d.z()), end, true, 20.0)) {
        const double r = (end - octomap::point3d(o.x(), o.y(), o.z())).norm();
        l.cloud.push_back((scanner.direction(10u * k) * r).cast<float>());
      }
    }
    const auto filter = hmcl::observation::BeamFilter::fromConfig(hmcl::Config::fromString(
        "beams: {min_range: 0.3, max_range: 20.0, voxel_size: 0.25, max_beams: 200}"));
    l.beams = hmcl::observation::beamsFromPoints(l.cloud, filter);
    std::fprintf(stderr, "MID-360 cloud: %zu of %d rays hit, %zu beams after the voxel grid and max_beams\n",
                 l.cloud.size(), params.pointsPerFrame(), l.beams.size());
    return l;
  }();
  return l;
}

void BM_LidarUpdate(benchmark::State& state, bool raycasting) {
  const LidarSetup& l = lidarSetup();
  const auto localizer = benchLocalizer(state, raycasting ? Model::Raycasting : Model::Endpoint, l.torso, false);
  Measurement m;
  m.ranges.push_back({"range", l.lidar_in_torso, l.beams});
  m.torso_height = 0.72;
  m.roll_pitch = Eigen::Vector2d(0, 0);
  int64_t k = 0;
  for (auto _ : state) {
    m.utime = ++k * 100000;
    m.odometry = CPose3D((k % 2) * 0.02, 0, 0.72, 0, 0, 0);
    benchmark::DoNotOptimize(localizer->update(m));
    benchmark::DoNotOptimize(localizer->estimate());
  }
  state.counters["beams"] = static_cast<double>(l.beams.size());
}

// The subsampling itself: 2000-point cloud -> voxel grid -> 200 beams.
void BM_LidarSubsample(benchmark::State& state) {
  const LidarSetup& l = lidarSetup();
  const auto filter = hmcl::observation::BeamFilter::fromConfig(hmcl::Config::fromString(
      "beams: {min_range: 0.3, max_range: 20.0, voxel_size: 0.25, max_beams: 200}"));
  for (auto _ : state) benchmark::DoNotOptimize(hmcl::observation::beamsFromPoints(l.cloud, filter));
  state.counters["points"] = static_cast<double>(l.cloud.size());
}

BENCHMARK_CAPTURE(BM_LidarUpdate, mid360_endpoint, false)->Args({500, 1})->Args({500, 2})->Unit(benchmark::kMillisecond)->MinTime(0.3)->UseRealTime();
BENCHMARK_CAPTURE(BM_LidarUpdate, mid360_raycasting, true)->Args({500, 1})->Args({500, 2})->Unit(benchmark::kMillisecond)->MinTime(0.3)->UseRealTime();
BENCHMARK(BM_LidarSubsample)->Unit(benchmark::kMicrosecond)->MinTime(0.3);

}  // namespace

BENCHMARK_MAIN();
