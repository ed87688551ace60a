// Observation-model benchmarks: identical inputs for every contender, on the real geb079 OctoMap
// when present (else the synthetic room). One core. Prints ns per particle-beam / per ray and the
// ratios to the anchors of issue 5 (from CPU time, the machine being shared). Runs in well
// under 2 minutes.
#include "../observation/synthetic_world.hpp"
#include "hmcl/map/distance_field.hpp"
#include "hmcl/map/occupancy_grid.hpp"
#include "hmcl/observation/observation.hpp"

#include <benchmark/benchmark.h>
#include <mrpt/maps/CSimplePointsMap.h>
#include <octomap/OcTree.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <random>
#include <set>

namespace {

using namespace hmcl;
using hmcl::testing::pose6;

constexpr float kMaxRange = 5.6f;
constexpr int kParticles = 1000;
constexpr int kBeams = 100;

struct Inputs {
  std::string map_name;
  std::unique_ptr<map::OccupancyMap> map;
  std::shared_ptr<const map::DistanceField> dense_field, sparse_field;
  std::unique_ptr<observation::EndpointModel> endpoint, endpoint_sparse;
  std::unique_ptr<observation::RaycastModel> raycast;
  std::shared_ptr<const octomap::OcTree> octree;
  pcl::KdTreeFLANN<pcl::PointXYZ> pcl_tree;
  mrpt::maps::CSimplePointsMap mrpt_points;
  observation::Beams beams;                         // kBeams beams of one scan at the true pose
  std::vector<Eigen::Isometry3f> tracking, global;  // kParticles sensor poses each
  std::vector<Eigen::Vector3f> ray_origins, ray_directions;
  double mean_ray_hit_range = 0;
  double field_build_s = 0, sparse_build_s = 0;
};

Inputs& inputs() {
  static Inputs in = [] {
    Inputs in;
    const std::string path = std::string(HMCL_SHARED_DATA_DIR) + "/maps/geb079.bt";
    if (std::filesystem::exists(path)) {
      in.map = std::make_unique<map::OccupancyMap>(map::OccupancyMap::load(path));
      in.map_name = "geb079.bt";
      in.octree = in.map->sourceOcTree();
    } else {
      in.map = std::make_unique<map::OccupancyMap>(testing::BoxWorld::room().surfaceMap(0.08));
      in.map_name = "synthetic room (geb079.bt not found)";
      in.octree = in.map->toOcTree();
    }
    const map::OccupancyMap& m = *in.map;
    map::DistanceFieldOptions dense{1.0};
    dense.threads = 1;
    in.dense_field = std::make_shared<const map::DistanceField>(m, dense);
    map::DistanceFieldOptions sparse = dense;
    sparse.dense_max_bytes = 0;
    in.sparse_field = std::make_shared<const map::DistanceField>(m, sparse);
    in.field_build_s = in.dense_field->buildSeconds(), in.sparse_build_s = in.sparse_field->buildSeconds();
    in.endpoint = std::make_unique<observation::EndpointModel>(in.dense_field, observation::EndpointParams{});
    in.endpoint_sparse = std::make_unique<observation::EndpointModel>(in.sparse_field, observation::EndpointParams{});
    in.raycast = std::make_unique<observation::RaycastModel>(m, observation::RaycastParams{});
    auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    for (const auto& p : m.occupiedPoints()) {
      cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
      in.mrpt_points.insertPoint(p.x(), p.y(), p.z());
    }
    in.pcl_tree.setInputCloud(cloud);
    float x, y, z, d2;
    in.mrpt_points.kdTreeClosestPoint3D(0.f, 0.f, 0.f, x, y, z, d2);  // builds MRPT's KD-tree now

    // Robot poses: standable cells, sensor 0.5 m above the ground. The true pose is the standable
    // cell whose scan sees the most returns.
    const observation::HeightModel height(m, observation::HeightParams{});
    std::vector<Eigen::Vector3d> cells = height.standableCells(0.25, 1.0);
    std::mt19937 rng(5);
    std::shuffle(cells.begin(), cells.end(), rng);
    const map::OccupancyGrid& grid = in.raycast->grid();
    observation::BeamFilter filter;
    filter.max_range = kMaxRange, filter.max_beams = kBeams;
    Eigen::Isometry3f truth = Eigen::Isometry3f::Identity();
    size_t best_hits = 0;
    for (size_t i = 0; i < std::min<size_t>(cells.size(), 200); ++i) {
      const Eigen::Isometry3f pose =
          pose6(float(cells[i].x()), float(cells[i].y()), float(cells[i].z() + 0.5), 0, 0, 1.0f);
      std::vector<float> ranges;
      for (int k = 0; k < 1081; ++k) {
        const float a = -2.356f + k * 0.004363f;
        ranges.push_back(
            grid.castRay(pose.translation(), pose.linear() * Eigen::Vector3f(std::cos(a), std::sin(a), 0), kMaxRange)
                .range);
      }
      observation::Beams beams = observation::beamsFromPlanarScan(ranges, -2.356f, 0.004363f, filter);
      if (beams.size() > best_hits) best_hits = beams.size(), in.beams = beams, truth = pose;
      if (best_hits == size_t(kBeams) && i > 20) break;
    }
    std::normal_distribution<float> n(0, 1);
    for (int i = 0; i < kParticles; ++i) {  // tracking: a cloud of ~10 cm, ~3 degrees
      in.tracking.push_back(
          truth * pose6(0.1f * n(rng), 0.1f * n(rng), 0.01f * n(rng), 0.01f * n(rng), 0.01f * n(rng), 0.05f * n(rng)));
    }
    std::uniform_real_distribution<float> yaw(-float(M_PI), float(M_PI));
    for (int i = 0; i < kParticles; ++i) {  // global: uniform over the standable cells
      const Eigen::Vector3d& c = cells[size_t(rng()) % cells.size()];
      in.global.push_back(pose6(float(c.x()), float(c.y()), float(c.z() + 0.5), 0, 0, yaw(rng)));
    }
    // Rays for the casters: from the global poses, random 3D directions.
    double hit_sum = 0;
    int hits = 0;
    for (int i = 0; i < 4096; ++i) {
      in.ray_origins.push_back(in.global[size_t(i) % in.global.size()].translation());
      in.ray_directions.push_back(Eigen::Vector3f(n(rng), n(rng), 0.5f * n(rng)).normalized());
      const map::RayHit hit = grid.castRay(in.ray_origins.back(), in.ray_directions.back(), kMaxRange);
      if (hit.hit) hit_sum += hit.range, ++hits;
    }
    in.mean_ray_hit_range = hits ? hit_sum / hits : 0;
    return in;
  }();
  return in;
}

// Beam endpoints in the sensor frame.
std::vector<Eigen::Vector3f> endpoints(const observation::Beams& beams) {
  std::vector<Eigen::Vector3f> e;
  for (size_t k = 0; k < beams.size(); ++k) e.push_back(beams.ranges[k] * beams.directions[k]);
  return e;
}

const std::vector<Eigen::Isometry3f>& poses(const Inputs& in, bool global) { return global ? in.global : in.tracking; }

// KD-tree contenders: the same 6D transform per particle-beam, then one nearest-neighbour query.
void BM_PclKdTree(benchmark::State& state) {
  Inputs& in = inputs();
  const auto e = endpoints(in.beams);
  const auto& ps = poses(in, state.range(0));
  pcl::Indices index(1);
  std::vector<float> d2(1);
  const int particles = 50;  // a subset: ~1 us per query
  for (auto _ : state) {
    double sum = 0;
    for (int i = 0; i < particles; ++i)
      for (const auto& p : e) {
        const Eigen::Vector3f q = ps[size_t(i)] * p;
        in.pcl_tree.nearestKSearch(pcl::PointXYZ(q.x(), q.y(), q.z()), 1, index, d2);
        sum += d2[0];
      }
    benchmark::DoNotOptimize(sum);
  }
  state.counters["items"] = double(particles) * double(e.size());
}

void BM_MrptNanoflann(benchmark::State& state) {
  Inputs& in = inputs();
  const auto e = endpoints(in.beams);
  const auto& ps = poses(in, state.range(0));
  const int particles = 50;
  for (auto _ : state) {
    double sum = 0;
    for (int i = 0; i < particles; ++i)
      for (const auto& p : e) {
        const Eigen::Vector3f q = ps[size_t(i)] * p;
        float x, y, z, d2;
        in.mrpt_points.kdTreeClosestPoint3D(q.x(), q.y(), q.z(), x, y, z, d2);
        sum += d2;
      }
    benchmark::DoNotOptimize(sum);
  }
  state.counters["items"] = double(particles) * double(e.size());
}

// hmcl's endpoint model: the whole scan for 1000 particles (includes the 6D transform).
void BM_HmclEndpoint(benchmark::State& state) {
  Inputs& in = inputs();
  const auto& ps = poses(in, state.range(0));
  const observation::EndpointModel& model = state.range(1) ? *in.endpoint_sparse : *in.endpoint;
  std::vector<double> out(ps.size());
  for (auto _ : state) {
    model.logLikelihoods(ps.data(), ps.size(), in.beams, out.data());
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["items"] = double(ps.size()) * double(in.beams.size());
}

// Ray casting on the same rays: liboctomap's castRay (reference) and hmcl's DDA.
void BM_OctomapCastRay(benchmark::State& state) {
  Inputs& in = inputs();
  const size_t rays = 1024;
  for (auto _ : state) {
    double sum = 0;
    for (size_t i = 0; i < rays; ++i) {
      octomap::point3d end;
      const auto& o = in.ray_origins[i];
      const auto& d = in.ray_directions[i];
      sum += in.octree->castRay(octomap::point3d(o.x(), o.y(), o.z()), octomap::point3d(d.x(), d.y(), d.z()), end, true,
                                kMaxRange);
    }
    benchmark::DoNotOptimize(sum);
  }
  state.counters["items"] = double(rays);
}

void BM_HmclCastRay(benchmark::State& state) {
  Inputs& in = inputs();
  const map::OccupancyGrid& grid = in.raycast->grid();
  for (auto _ : state) {
    double sum = 0;
    for (size_t i = 0; i < in.ray_origins.size(); ++i)
      sum += grid.castRay(in.ray_origins[i], in.ray_directions[i], kMaxRange).range;
    benchmark::DoNotOptimize(sum);
  }
  state.counters["items"] = double(in.ray_origins.size());
}

// The same rays through the packet caster (8 rays per AVX2 step, lanes refilled as rays end).
void BM_HmclCastRays(benchmark::State& state) {
  Inputs& in = inputs();
  const map::OccupancyGrid& grid = in.raycast->grid();
  std::vector<map::RayHit> hits(in.ray_origins.size());
  for (auto _ : state) {
    grid.castRays(in.ray_origins.data(), in.ray_directions.data(), in.ray_origins.size(), kMaxRange, hits.data());
    benchmark::DoNotOptimize(hits.data());
  }
  state.counters["items"] = double(in.ray_origins.size());
}

void BM_HmclRaycastModel(benchmark::State& state) {
  Inputs& in = inputs();
  const auto& ps = poses(in, state.range(0));
  std::vector<double> out(ps.size());
  for (auto _ : state) {
    in.raycast->logLikelihoods(ps.data(), ps.size(), in.beams, out.data());
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["items"] = double(ps.size()) * double(in.beams.size());
}

map::DistanceFieldMethod fieldMethod(int64_t arg) {
  return arg ? map::DistanceFieldMethod::KdTree : map::DistanceFieldMethod::Edt;
}

// The 1 m field of geb079 (all threads) by the voxel EDT (method 0) and by the PCL KD-tree (1).
void BM_Geb079FieldBuild(benchmark::State& state) {
  const map::OccupancyMap& m = *inputs().map;
  for (auto _ : state) {
    map::DistanceFieldOptions options{1.0};
    options.method = fieldMethod(state.range(0));
    const map::DistanceField field(m, options);
    state.counters["build_s"] = field.buildSeconds();
    state.counters["MiB"] = double(field.memoryBytes()) / (1 << 20);
  }
}

// A 100 m x 100 m x 5 m building at 5 cm: floor, ceiling, walls every 10 m with doors; field by
// the voxel EDT (method 0, what OctoMaps get) or the PCL KD-tree (method 1, point clouds).
void BM_LargeBuildingField(benchmark::State& state) {
  testing::BoxWorld building;
  building.boxes.emplace_back(Eigen::Vector3f(0, 0, -0.05f), Eigen::Vector3f(100, 100, 0));
  building.boxes.emplace_back(Eigen::Vector3f(0, 0, 5.f), Eigen::Vector3f(100, 100, 5.05f));
  for (int w = 0; w <= 10; ++w)
    for (int seg = 0; seg < 10; ++seg) {  // 10 m wall segments with a 1 m door in each
      const float a = 10.f * w, b0 = 10.f * seg + 1.f, b1 = 10.f * (seg + 1);
      building.boxes.emplace_back(Eigen::Vector3f(a, b0, 0), Eigen::Vector3f(a + 0.05f, b1, 5));
      building.boxes.emplace_back(Eigen::Vector3f(b0, a, 0), Eigen::Vector3f(b1, a + 0.05f, 5));
    }
  const map::OccupancyMap m = building.map(0.05);
  for (auto _ : state) {
    map::DistanceFieldOptions options{1.0};
    options.show_progress = true;
    options.method = fieldMethod(state.range(0));
    const map::DistanceField field(m, options);
    state.counters["build_s"] = field.buildSeconds();
    state.counters["MiB"] = double(field.memoryBytes()) / (1 << 20);
    state.counters["dense"] = field.isDense();
    state.counters["cells"] = double(m.occupiedPoints().size());
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  state.counters["peak_rss_MiB"] = double(usage.ru_maxrss) / 1024;
}

BENCHMARK(BM_PclKdTree)->ArgName("global")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond)->MinTime(0.3);
BENCHMARK(BM_MrptNanoflann)->ArgName("global")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond)->MinTime(0.3);
BENCHMARK(BM_HmclEndpoint)
    ->ArgNames({"global", "sparse"})
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({0, 1})
    ->Args({1, 1})
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(0.5);
BENCHMARK(BM_OctomapCastRay)->Unit(benchmark::kMicrosecond)->MinTime(0.3);
BENCHMARK(BM_HmclCastRay)->Unit(benchmark::kMicrosecond)->MinTime(0.5);
BENCHMARK(BM_HmclCastRays)->Unit(benchmark::kMicrosecond)->MinTime(0.5);
BENCHMARK(BM_HmclRaycastModel)->ArgName("global")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(0.5);
BENCHMARK(BM_Geb079FieldBuild)->ArgName("method")->Arg(0)->Arg(1)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK(BM_LargeBuildingField)->ArgName("method")->Arg(0)->Arg(1)->Unit(benchmark::kSecond)->Iterations(1);

// Collects ns per item for the summary: per benchmark the median over repetitions when there are
// several (--benchmark_repetitions; with --benchmark_report_aggregates_only only the aggregates
// arrive), else the single run. Mean, stddev and cv aggregates are not per-item times.
class SummaryReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const auto& run : runs) {
      const auto it = run.counters.find("items");
      if (it == run.counters.end() || it->second.value <= 0) continue;
      const bool aggregate = run.run_type == Run::RT_Aggregate;
      if (aggregate && run.aggregate_name != "median") continue;
      if (run.iterations == 0) continue;
      std::string name = run.run_name.function_name + (run.run_name.args.empty() ? "" : "/" + run.run_name.args);
      if (!aggregate && medians_.count(name)) continue;  // the median of this benchmark came already
      // CPU time: the machine is shared, and these are single-threaded loops. (An aggregate's
      // accumulated time is scaled to its `iterations` like a run's.)
      const double seconds = run.cpu_accumulated_time / double(run.iterations);
      if (aggregate) medians_.insert(name);
      ns_per_item[name] = 1e9 * seconds / it->second.value;
      ms_per_iteration[name] = 1e3 * seconds;
    }
  }
  std::set<std::string> medians_;
  std::map<std::string, double> ns_per_item, ms_per_iteration;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  const auto start = std::chrono::steady_clock::now();
  Inputs& in = inputs();
  std::printf(
      "map %s: %zu occupied cells at %.2f m; distance field (1 m) %s %.1f MiB built in %.2f s, block-sparse %.1f MiB "
      "in %.2f s (1 thread)\n",
      in.map_name.c_str(), in.map->occupiedPoints().size(), in.map->resolution(),
      in.dense_field->isDense() ? "dense" : "sparse", in.dense_field->memoryBytes() / 1048576.0, in.field_build_s,
      in.sparse_field->memoryBytes() / 1048576.0, in.sparse_build_s);
  std::printf("scan: %zu beams; rays: %zu, %.1f m max range, mean hit range %.2f m\n", in.beams.size(),
              in.ray_origins.size(), kMaxRange, in.mean_ray_hit_range);
  SummaryReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const auto ns = [&](const std::string& name) {
    const auto it = reporter.ns_per_item.find(name);
    return it == reporter.ns_per_item.end() ? 0.0 : it->second;
  };
  const double pcl = ns("BM_PclKdTree/global:0"), nano = ns("BM_MrptNanoflann/global:0");
  const double track = ns("BM_HmclEndpoint/global:0/sparse:0"), glob = ns("BM_HmclEndpoint/global:1/sparse:0");
  const double track_sparse = ns("BM_HmclEndpoint/global:0/sparse:1"),
               glob_sparse = ns("BM_HmclEndpoint/global:1/sparse:1");
  const double octo = ns("BM_OctomapCastRay"), dda = ns("BM_HmclCastRay"), packets = ns("BM_HmclCastRays");
  const double beam_track = ns("BM_HmclRaycastModel/global:0"), beam_global = ns("BM_HmclRaycastModel/global:1");
  // A row whose benchmark did not run (--benchmark_filter, --benchmark_list_tests) says so rather
  // than printing 0 and a verdict; a ratio needs both of its benchmarks.
  const auto value = [](double v, const char* format) {
    if (v <= 0) return std::string("not run");
    char text[32];
    std::snprintf(text, sizeof text, format, v);
    return std::string(text);
  };
  const auto ratio = [&](double a, double b) { return a > 0 && b > 0 ? value(a / b, "%.1fx") : std::string("-"); };
  const auto verdict = [](double v, double target) { return v <= 0 ? "not run" : v <= target ? "MET" : "MISSED"; };
  const double ms_track = reporter.ms_per_iteration["BM_HmclEndpoint/global:0/sparse:0"];
  const double ms_global = reporter.ms_per_iteration["BM_HmclEndpoint/global:1/sparse:0"];
  std::printf("\n=== summary (one core) ===\n");
  std::printf("endpoint, ns per particle-beam incl. 6D transform:\n");
  std::printf("  PCL KdTreeFLANN query   %10s   (issue anchor ~890 ns)\n", value(pcl, "%.1f ns").c_str());
  std::printf("  MRPT nanoflann query    %10s   (issue anchor ~480 ns)\n", value(nano, "%.1f ns").c_str());
  std::printf("  hmcl field, tracking    %10s   target <= 5 ns: %s; %s faster than PCL, %s than nanoflann\n",
              value(track, "%.2f ns").c_str(), verdict(track, 5), ratio(pcl, track).c_str(), ratio(nano, track).c_str());
  std::printf("  hmcl field, global      %10s   (spread-out particles)\n", value(glob, "%.2f ns").c_str());
  std::printf("  hmcl sparse field       %10s tracking, %s global\n", value(track_sparse, "%.2f ns").c_str(),
              value(glob_sparse, "%.2f ns").c_str());
  std::printf("  vs beluga 2D likelihood field 6.2-6.6 ns: %s; vs MRPT CMonteCarloLocalization3D 190 ns: %s; "
              "vs dense grid anchor 12-19 ns: %s\n",
              ratio(6.4, track).c_str(), ratio(190, track).c_str(), ratio(15.5, track).c_str());
  std::printf("  1000 particles x %zu beams: %s tracking (target <= 0.5 ms: %s), %s global\n", in.beams.size(),
              value(ms_track, "%.3f ms").c_str(), verdict(ms_track, 0.5), value(ms_global, "%.3f ms").c_str());
  std::printf("ray casting, ns per ray (%.1f m max range, mean hit range %.2f m):\n", kMaxRange, in.mean_ray_hit_range);
  std::printf("  octomap OcTree::castRay %10s   (issue anchor 1800-2400 ns)\n", value(octo, "%.1f ns").c_str());
  std::printf("  hmcl DDA, one by one    %10s   (the exact caster of ebe19e2); %s faster than castRay\n",
              value(dda, "%.1f ns").c_str(), ratio(octo, dda).c_str());
  std::printf("  hmcl DDA, packets       %10s   target <= 100 ns: %s; %s faster than castRay, %s than one by one\n",
              value(packets, "%.1f ns").c_str(), verdict(packets, 100), ratio(octo, packets).c_str(),
              ratio(dda, packets).c_str());
  std::printf("  hmcl beam model         %10s per particle-beam tracking, %s global (vs beluga beam model 344 ns: %s)\n",
              value(beam_track, "%.1f ns").c_str(), value(beam_global, "%.1f ns").c_str(), ratio(344, beam_track).c_str());
  std::printf("total benchmark time %.1f s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  benchmark::Shutdown();
  return 0;
}
