// Simulator speed: ray casting per sensor frame and a whole 5 m walk with all sensors.
#include "sim_fixture.hpp"

#include <benchmark/benchmark.h>

#include <filesystem>

namespace hmcl::sim {
namespace {

class NullSink : public SimSink {
 public:
  void groundTruth(int64_t, const TruthSample&) override {}
  void jointState(int64_t, const JointSample&) override {}
  void imu(int64_t, const ImuSample&) override {}
  void footContact(int64_t, const ContactSample&) override {}
  void laserScan(int64_t, const LaserScan& s) override { benchmark::DoNotOptimize(s.ranges.data()); }
  void depthPoints(int64_t, const std::vector<Eigen::Vector3f>& p) override { benchmark::DoNotOptimize(p.data()); }
};

Eigen::Isometry3d sensorPose() {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = Eigen::Vector3d(2.0, 2.0, 0.6);
  p.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return p;
}

void BM_LaserScanOffice(benchmark::State& state) {
  const auto world = testing::loadWorldFile(testing::sourcePath("config/worlds/office.yaml"));
  LaserParams p;
  Rng rng(1);
  for (auto _ : state) benchmark::DoNotOptimize(simulateLaser(*world, sensorPose(), p, rng));
  state.SetItemsProcessed(state.iterations() * p.beams);
}
BENCHMARK(BM_LaserScanOffice)->Unit(benchmark::kMicrosecond);

void BM_DepthFrameOffice(benchmark::State& state) {
  const auto world = testing::loadWorldFile(testing::sourcePath("config/worlds/office.yaml"));
  DepthParams p;
  Rng rng(1);
  for (auto _ : state) benchmark::DoNotOptimize(simulateDepth(*world, sensorPose(), p, rng));
  state.SetItemsProcessed(state.iterations() * p.width * p.height);
}
BENCHMARK(BM_DepthFrameOffice)->Unit(benchmark::kMillisecond);

void BM_LaserScanGeb079(benchmark::State& state) {
  const std::string bt = std::string(HMCL_SHARED_DATA_DIR) + "/maps/geb079.bt";
  if (!std::filesystem::exists(bt)) {
    state.SkipWithError("geb079.bt not present");
    return;
  }
  OctoMapWorld world(bt, 0.0);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(-4.0, -0.6, 0.6);
  LaserParams p;
  Rng rng(1);
  for (auto _ : state) benchmark::DoNotOptimize(simulateLaser(world, pose, p, rng));
  state.SetItemsProcessed(state.iterations() * p.beams);
}
BENCHMARK(BM_LaserScanGeb079)->Unit(benchmark::kMicrosecond);

// The whole office_5m run (48 s of walking) with every sensor, without writing the log.
void BM_Walk5mOffice(benchmark::State& state) {
  const auto world = testing::loadWorldFile(testing::sourcePath("config/worlds/office.yaml"));
  const testing::Robot robot;
  const SimParams params = testing::defaultParams();
  for (auto _ : state) {
    Simulation sim(*world, *robot.model, robot.config,
                   testing::planFile(testing::sourcePath("config/paths/office_5m.yaml"), *world, params), params, 1);
    NullSink sink;
    benchmark::DoNotOptimize(sim.run(sink));
  }
}
BENCHMARK(BM_Walk5mOffice)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
}  // namespace hmcl::sim

BENCHMARK_MAIN();
